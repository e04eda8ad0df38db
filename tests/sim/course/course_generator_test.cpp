// The generated course families (sim/course/course_generator.hpp; docs/courses.md "Generated
// families"): each file loads with the real loader and writes back to the same text, the goal
// lies 80-150 m away at bearings that vary with the seed, a (family, seed) always gives the same
// file, and each family has the feature it is named for. The floor is checked in
// course_generate_floor_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "sim/course/course.hpp"
#include "sim/course/course_generator.hpp"

namespace traverse::sim {
namespace {

namespace g = generated;

constexpr std::uint64_t kSeeds[] = {0, 1, 2, 10000};

struct Point {
  double x, y;
};

double cross(Point o, Point a, Point b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double point_segment(Point p, Point a, Point b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

// Distance between segments a-b and c-d (0 when they cross).
double segment_segment(Point a, Point b, Point c, Point d) {
  const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
  if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)))
    return 0.0;
  return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b),
                   point_segment(d, a, b)});
}

Point start_of(const Course& c) {
  return {c.start_x, c.start_y};
}
Point goal_of(const Course& c) {
  return {c.goal_x, c.goal_y};
}
Point end0(const Feature& f) {
  return {f.x0, f.y0};
}
Point end1(const Feature& f) {
  return {f.x1, f.y1};
}

// Distance from the straight start-goal segment to the feature's segment.
double off_line(const Course& c, const Feature& f) {
  return segment_segment(start_of(c), goal_of(c), end0(f), end1(f));
}

std::vector<Feature> of_kind(const Course& c, FeatureKind kind) {
  std::vector<Feature> out;
  for (const Feature& f : c.world.features)
    if (f.kind == kind)
      out.push_back(f);
  return out;
}

GeneratedCourse generate(CourseFamily family, std::uint64_t seed, int attempt = 0) {
  GeneratedCourse generated;
  std::string error;
  EXPECT_TRUE(generate_course(family, seed, attempt, generated, error)) << error;
  return generated;
}

std::vector<CourseFamily> all_families() {
  std::vector<CourseFamily> out;
  for (int i = 0; i < static_cast<int>(CourseFamily::kCount); ++i)
    out.push_back(static_cast<CourseFamily>(i));
  return out;
}

TEST(CourseToml, ShippedCoursesWriteBackToTheSameCourse) {
  const std::filesystem::path dir = std::filesystem::path(TRAVERSE_SOURCE_DIR) / "config/courses";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    Course shipped;
    rcs::ConfigError error;
    ASSERT_TRUE(load_course(entry.path().string(), shipped, error)) << error.to_string();
    const std::string text = course_toml(shipped);
    Course again;
    ASSERT_TRUE(parse_course(text, "again.toml", again, error)) << error.to_string();
    EXPECT_EQ(course_toml(again), text) << entry.path();
    EXPECT_EQ(again.name, shipped.name);
    EXPECT_EQ(again.stereo, shipped.stereo);
    EXPECT_EQ(again.time_limit_s, shipped.time_limit_s);
    EXPECT_EQ(again.start_x, shipped.start_x);
    EXPECT_EQ(again.start_yaw_rad, shipped.start_yaw_rad);
    EXPECT_EQ(again.goal_x, shipped.goal_x);
    EXPECT_EQ(again.goal_y, shipped.goal_y);
    EXPECT_EQ(again.world.seed, shipped.world.seed);
    EXPECT_EQ(again.world.width, shipped.world.width);
    EXPECT_EQ(again.world.hill_amplitude_m, shipped.world.hill_amplitude_m);
    EXPECT_EQ(again.world.patch_fraction, shipped.world.patch_fraction);
    EXPECT_EQ(again.world.sky.sun_elevation_deg, shipped.world.sky.sun_elevation_deg);
    EXPECT_EQ(again.gps.bias_m, shipped.gps.bias_m);
    ASSERT_EQ(again.world.features.size(), shipped.world.features.size());
    for (std::size_t i = 0; i < shipped.world.features.size(); ++i) {
      const Feature &a = again.world.features[i], &s = shipped.world.features[i];
      EXPECT_EQ(a.kind, s.kind);
      EXPECT_EQ(a.x0, s.x0);
      EXPECT_EQ(a.y1, s.y1);
      EXPECT_EQ(a.x, s.x);
      EXPECT_EQ(a.radius, s.radius);
      EXPECT_EQ(a.height, s.height);
      EXPECT_EQ(a.width, s.width);
      EXPECT_EQ(a.gap_at, s.gap_at);
      EXPECT_EQ(a.spacing, s.spacing);
      EXPECT_EQ(a.material, s.material);
      EXPECT_EQ(a.object, s.object);
      EXPECT_EQ(a.count, s.count);
    }
    ++files;
  }
  EXPECT_GE(files, 8);
}

TEST(CourseToml, AnotherWorldSeedIsTheOnlyChange) {
  Course trap;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_course(std::string(TRAVERSE_SOURCE_DIR) + "/config/courses/trap.toml", trap, error));
  const std::string before = course_toml(trap);
  trap.world.seed = 4242;
  const std::string after = course_toml(trap);
  EXPECT_NE(before, after);
  Course again;
  ASSERT_TRUE(parse_course(after, "trap_4242.toml", again, error)) << error.to_string();
  EXPECT_EQ(again.world.seed, 4242u);
  EXPECT_EQ(again.world.features.size(), trap.world.features.size());
}

TEST(CourseGenerator, FamilyNamesRoundTrip) {
  ASSERT_EQ(course_family_names().size(), static_cast<std::size_t>(CourseFamily::kCount));
  for (const CourseFamily family : all_families()) {
    CourseFamily back = CourseFamily::kCount;
    ASSERT_TRUE(course_family_of(course_family_name(family), back));
    EXPECT_EQ(back, family);
  }
  CourseFamily unknown = CourseFamily::kPocket;
  EXPECT_FALSE(course_family_of("swamp", unknown));
}

TEST(CourseGenerator, EveryFamilyLoadsWithTheGoalInRange) {
  for (const CourseFamily family : all_families()) {
    for (const std::uint64_t seed : kSeeds) {
      const GeneratedCourse gen = generate(family, seed);
      SCOPED_TRACE(gen.course.name);
      EXPECT_EQ(gen.course.name,
                std::string(course_family_name(family)) + "_" + std::to_string(seed));
      // The text, read by the real loader, is the course; written again, the same text.
      Course loaded;
      rcs::ConfigError error;
      ASSERT_TRUE(parse_course(gen.text, "generated.toml", loaded, error)) << error.to_string();
      EXPECT_EQ(course_toml(loaded), gen.text);
      const double distance =
          std::hypot(loaded.goal_x - loaded.start_x, loaded.goal_y - loaded.start_y);
      EXPECT_NEAR(distance, gen.goal_distance_m, 1e-6);
      EXPECT_GE(distance, g::kGoalDistance_m.min - 0.02);
      EXPECT_LE(distance, g::kGoalDistance_m.max + 0.02);
      // The start faces roughly toward the goal.
      const double bearing =
          std::atan2(loaded.goal_y - loaded.start_y, loaded.goal_x - loaded.start_x);
      double off = (loaded.start_yaw_rad - bearing) * 180.0 / std::numbers::pi;
      off = std::remainder(off, 360.0);
      EXPECT_LE(std::abs(off), g::kStartYawOffset_deg.max + 0.02);
      // Start and goal lie kWorldMargin_m inside the world.
      const WorldSpec& w = loaded.world;
      for (const Point p : {start_of(loaded), goal_of(loaded)}) {
        EXPECT_GE(p.x - w.x_min, g::kWorldMargin_m);
        EXPECT_GE(w.x_min + w.width - p.x, g::kWorldMargin_m);
        EXPECT_GE(p.y - w.y_min, g::kWorldMargin_m);
        EXPECT_GE(w.y_min + w.depth - p.y, g::kWorldMargin_m);
      }
      EXPECT_EQ(loaded.time_limit_s, g::kDefaultTimeLimit_s);
    }
  }
}

TEST(CourseGenerator, BearingVariesAcrossSeeds) {
  for (const CourseFamily family : all_families()) {
    double low = 180.0, high = -180.0;
    int near_east = 0;
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      const double bearing = generate(family, seed).goal_bearing_deg;
      low = std::min(low, bearing);
      high = std::max(high, bearing);
      near_east += std::abs(bearing) < 10.0 ? 1 : 0;
    }
    EXPECT_GT(high - low, 120.0) << course_family_name(family);
    EXPECT_LT(near_east, 4) << course_family_name(family);
  }
}

TEST(CourseGenerator, SameSeedSameFileOtherSeedOtherFile) {
  for (const CourseFamily family : all_families()) {
    const std::string a = generate(family, 7).text;
    EXPECT_EQ(generate(family, 7).text, a);
    EXPECT_NE(generate(family, 8).text, a);
    EXPECT_NE(generate(family, 7, 1).text, a);  // a redraw is another course
  }
  // Families do not share draws: seed 7 of two families differ beyond their names.
  EXPECT_NE(generate(CourseFamily::kFence, 7).course.start_x,
            generate(CourseFamily::kDitch, 7).course.start_x);
}

// What each family is named for, on a loaded course of family `drawn`.
void expect_defining_feature(CourseFamily drawn, const Course& c) {
  SCOPED_TRACE(c.name + ": " + c.description);
  switch (drawn) {
    case CourseFamily::kPocket: {
      // Touching hedges, one of them across the straight line.
      const auto hedges = of_kind(c, FeatureKind::kHedge);
      ASSERT_GE(hedges.size(), 2u);
      double nearest = 1e9;
      for (const Feature& f : hedges) {
        EXPECT_EQ(f.spacing, f.radius);
        nearest = std::min(nearest, off_line(c, f));
      }
      EXPECT_LT(nearest, g::kPocketHedgeRadius_m.min);
      break;
    }
    case CourseFamily::kPath: {
      const auto legs = of_kind(c, FeatureKind::kPath);
      ASSERT_GE(legs.size(), 4u);  // 3 legs and a dead end at least
      for (const Feature& f : legs)
        EXPECT_TRUE(f.material == Material::kDirtRoad || f.material == Material::kLimePath ||
                    f.material == Material::kMulchPath);
      // It joins start and goal, and some leg ends where no other leg, start or goal is.
      auto near = [](Point a, Point b) { return std::hypot(a.x - b.x, a.y - b.y) < 0.05; };
      bool from_start = false, to_goal = false;
      int dead_ends = 0;
      for (std::size_t i = 0; i < legs.size(); ++i) {
        from_start = from_start || near(end0(legs[i]), start_of(c));
        to_goal = to_goal || near(end1(legs[i]), goal_of(c));
        bool shared = near(end1(legs[i]), goal_of(c));
        for (std::size_t j = 0; j < legs.size(); ++j)
          shared = shared || (j != i && (near(end1(legs[i]), end0(legs[j])) ||
                                         near(end1(legs[i]), end1(legs[j]))));
        dead_ends += shared ? 0 : 1;
      }
      EXPECT_TRUE(from_start);
      EXPECT_TRUE(to_goal);
      EXPECT_GE(dead_ends, 1);
      const auto cover = of_kind(c, FeatureKind::kScatter);
      ASSERT_EQ(cover.size(), 1u);
      EXPECT_GT(cover[0].count, 200);
      break;
    }
    case CourseFamily::kGrass: {
      const auto bands = of_kind(c, FeatureKind::kPath);
      ASSERT_EQ(bands.size(), 1u);
      EXPECT_EQ(bands[0].material, Material::kTallGrass);
      EXPECT_EQ(off_line(c, bands[0]), 0.0);  // across the line
      EXPECT_GE(bands[0].width, g::kGrassBandDepth_m.min - 0.01);
      EXPECT_LE(bands[0].width, g::kGrassBandDepth_m.max + 0.01);
      break;
    }
    case CourseFamily::kForest: {
      int low_canopies = 0;
      for (const Feature& f : of_kind(c, FeatureKind::kTree))
        low_canopies += f.canopy_base < 1.5 ? 1 : 0;
      EXPECT_GE(low_canopies, 5);
      EXPECT_GE(of_kind(c, FeatureKind::kBush).size(), 1u);
      EXPECT_GE(of_kind(c, FeatureKind::kRock).size(), 1u);
      break;
    }
    case CourseFamily::kFence: {
      const auto fences = of_kind(c, FeatureKind::kFence);
      ASSERT_GE(fences.size(), 1u);
      for (const Feature& f : fences) {
        EXPECT_EQ(off_line(c, f), 0.0);
        EXPECT_GE(f.gap_width, g::kFenceGap_m.min - 0.01);
        // The gap is off the line: where the line crosses, the fence stands.
        const double length = std::hypot(f.x1 - f.x0, f.y1 - f.y0);
        const double gx = f.x0 + (f.x1 - f.x0) * f.gap_at / length,
                     gy = f.y0 + (f.y1 - f.y0) * f.gap_at / length;
        EXPECT_GT(point_segment({gx, gy}, start_of(c), goal_of(c)), f.gap_width * 0.5);
      }
      break;
    }
    case CourseFamily::kDitch: {
      const auto ditches = of_kind(c, FeatureKind::kDitch);
      ASSERT_GE(ditches.size(), 2u);
      ASSERT_EQ(ditches.size() % 2, 0u);
      int crossing = 0;
      for (std::size_t i = 0; i < ditches.size(); i += 2) {
        const Feature &a = ditches[i], &b = ditches[i + 1];
        crossing += std::min(off_line(c, a), off_line(c, b)) == 0.0 ? 1 : 0;
        // The bridge: undisturbed ground between the rims of the two halves.
        const double bridge = std::hypot(b.x0 - a.x1, b.y0 - a.y1) - a.width;
        EXPECT_GE(bridge, g::kDitchBridge_m.min - 0.05);
        EXPECT_LE(bridge, g::kDitchBridge_m.max + 0.05);
        EXPECT_GT(a.depth / (a.width / 4.0), 0.6);  // banks steeper than the lethal slope
      }
      EXPECT_GE(crossing, 1);
      break;
    }
    case CourseFamily::kSlope: {
      const double tilt = std::hypot(c.world.tilt_x, c.world.tilt_y);
      EXPECT_GE(tilt, g::kTilt.min - 1e-3);
      EXPECT_LE(tilt, g::kTilt.max + 1e-3);
      EXPECT_GE(of_kind(c, FeatureKind::kHill).size(), 2u);
      int mud = 0;
      for (const Feature& f : of_kind(c, FeatureKind::kPath))
        mud += f.material == Material::kMud ? 1 : 0;
      EXPECT_GE(mud, 1);
      break;
    }
    case CourseFamily::kDusk:
      EXPECT_FALSE(c.stereo);
      EXPECT_LE(c.world.sky.ambient, g::kDuskAmbient.max);
      EXPECT_LE(c.world.sky.sun_intensity, g::kDuskSunIntensity.max);
      EXPECT_LE(c.world.sky.sun_elevation_deg, g::kDuskSunElevation_deg.max);
      break;
    case CourseFamily::kMixed:
    case CourseFamily::kCount:
      ADD_FAILURE() << "not a drawn family";
      break;
  }
  if (drawn != CourseFamily::kDusk) {
    EXPECT_TRUE(c.stereo);
    EXPECT_GE(c.world.sky.sun_elevation_deg, g::kSunElevation_deg.min);
  }
}

TEST(CourseGenerator, EachFamilyHasWhatItIsNamedFor) {
  for (const CourseFamily family : all_families()) {
    if (family == CourseFamily::kMixed)
      continue;
    for (const std::uint64_t seed : kSeeds) {
      const GeneratedCourse gen = generate(family, seed);
      EXPECT_EQ(gen.drawn, family);
      expect_defining_feature(family, gen.course);
    }
  }
}

TEST(CourseGenerator, MixedDrawsTheOtherFamilies) {
  std::set<CourseFamily> drawn;
  for (std::uint64_t seed = 0; seed < 24; ++seed) {
    const GeneratedCourse gen = generate(CourseFamily::kMixed, seed);
    ASSERT_NE(gen.drawn, CourseFamily::kMixed);
    expect_defining_feature(gen.drawn, gen.course);
    // Not the family's own course of that seed: mixed has draws of its own.
    EXPECT_NE(generate(gen.drawn, seed).course.start_x, gen.course.start_x);
    drawn.insert(gen.drawn);
  }
  EXPECT_GE(drawn.size(), 6u);
}

TEST(CourseGenerator, PocketShapesAllAppear) {
  std::set<std::string> shapes;
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    const std::string d = generate(CourseFamily::kPocket, seed).course.description;
    for (const char* shape : {": U pocket", ": V pocket", ": arc pocket"})
      if (d.find(shape) != std::string::npos)
        shapes.insert(shape);
  }
  EXPECT_EQ(shapes.size(), 3u);
}

}  // namespace
}  // namespace traverse::sim
