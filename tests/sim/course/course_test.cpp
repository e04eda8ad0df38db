// Course files (DESIGN.md section 8; docs/courses.md): all shipped courses load with the values
// they state, the local frame converts to lat/lon and back, and each mistake is reported with
// the file, line, column and key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "sim/course/course.hpp"
#include "sim/course/geo_frame.hpp"
#include "sim/world/world_builder.hpp"

namespace traverse::sim {
namespace {

const std::string kCourses = std::string(TRAVERSE_SOURCE_DIR) + "/config/courses/";

TEST(Course, EveryShippedCourseLoads) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(kCourses)) {
    if (entry.path().extension() != ".toml")
      continue;
    Course course;
    rcs::ConfigError error;
    ASSERT_TRUE(load_course(entry.path().string(), course, error)) << error.to_string();
    EXPECT_EQ(course.name, entry.path().stem().string());
    names.insert(course.name);
    const double distance =
        std::hypot(course.goal_x - course.start_x, course.goal_y - course.start_y);
    if (course.name == "smoke") {
      EXPECT_NEAR(distance, 20.0, 1e-9);
    } else {
      EXPECT_NEAR(distance, 100.0, 1e-9) << course.name;
      EXPECT_DOUBLE_EQ(course.time_limit_s, 240.0) << course.name;
    }
    EXPECT_EQ(course.stereo, course.name != "no_stereo") << course.name;
    EXPECT_FALSE(course.world.features.empty()) << course.name;
  }
  const std::set<std::string> expected = {"open_field", "trap",  "lime_path", "tall_grass",
                                          "fence_gap",  "ditch", "no_stereo", "smoke"};
  EXPECT_EQ(names, expected);
}

TEST(Course, OpenFieldValues) {
  Course course;
  rcs::ConfigError error;
  ASSERT_TRUE(load_course(kCourses + "open_field.toml", course, error)) << error.to_string();
  EXPECT_EQ(course.origin.zone, 18);
  EXPECT_TRUE(course.origin.north);
  EXPECT_DOUBLE_EQ(course.goal_x, 50.0);
  EXPECT_DOUBLE_EQ(course.goal_y, 0.0);
  EXPECT_DOUBLE_EQ(course.start_x, -50.0);
  EXPECT_DOUBLE_EQ(course.start_yaw_rad, 0.0);
  EXPECT_DOUBLE_EQ(course.goal_radius_m, 2.0);
  EXPECT_EQ(course.world.seed, 11u);
  EXPECT_DOUBLE_EQ(course.world.sky.sun_azimuth_deg, 150.0);
  EXPECT_EQ(course.world.sky.sky_colour.r, 0x87);
  EXPECT_EQ(course.world.sky.sky_colour.b, 0xe6);
  ASSERT_EQ(course.world.features.size(), 5u);
  EXPECT_EQ(course.world.features[0].kind, FeatureKind::kHill);
  EXPECT_EQ(course.world.features[0].line, 44);
  EXPECT_EQ(course.world.features[3].kind, FeatureKind::kTree);
  EXPECT_DOUBLE_EQ(course.world.features[3].trunk_radius, 0.25);
  EXPECT_EQ(course.world.keep_clear_points.size(), 2u);
}

TEST(Course, SmokeCourseBuildsItsWorld) {
  Course course;
  rcs::ConfigError error;
  ASSERT_TRUE(load_course(kCourses + "smoke.toml", course, error)) << error.to_string();
  World world;
  build_world(course.world, world);
  EXPECT_EQ(world.geometry().cols, 401u);
  EXPECT_EQ(world.geometry().rows, 301u);
  ASSERT_EQ(world.trees().size(), 1u);
  ASSERT_EQ(world.bushes().size(), 1u);
  EXPECT_DOUBLE_EQ(world.trees()[0].trunk_radius, 0.2);
  EXPECT_DOUBLE_EQ(world.bushes()[0].height, 1.5);  // the default
  EXPECT_LT(std::abs(world.height(course.goal_x, course.goal_y)), 0.03);
}

TEST(Course, TrapHasNoOutletTowardTheGoal) {
  Course course;
  rcs::ConfigError error;
  ASSERT_TRUE(load_course(kCourses + "trap.toml", course, error)) << error.to_string();
  World world;
  build_world(course.world, world);
  // Walking east from inside the U along any line between its arms meets a bush before x = 23.
  for (double y = -11.0; y <= 11.0; y += 0.25) {
    ObjectContact contact;
    ASSERT_TRUE(world.horizontal_ray(5.0, y, 0.0, 0.3, 30.0, contact)) << y;
    EXPECT_LT(5.0 + contact.distance, 23.0) << y;
  }
  // ...and it is open toward the start.
  ObjectContact contact;
  EXPECT_FALSE(world.horizontal_ray(5.0, 0.0, std::numbers::pi, 0.3, 40.0, contact));
}

TEST(Course, GeoFrameRoundTrip) {
  const GeoFrame frame(UtmPoint{18, true, 308000.0, 4333500.0});
  double lat = 0.0;
  double lon = 0.0;
  frame.local_to_lat_lon(0.0, 0.0, lat, lon);
  // Gaithersburg, MD: about 39.13 N, 77.22 W.
  EXPECT_NEAR(lat, 39.13, 0.02);
  EXPECT_NEAR(lon, -77.22, 0.02);
  double x = 0.0;
  double y = 0.0;
  frame.local_to_lat_lon(50.0, -30.0, lat, lon);
  frame.lat_lon_to_local(lat, lon, x, y);
  EXPECT_NEAR(x, 50.0, 1e-6);
  EXPECT_NEAR(y, -30.0, 1e-6);
}

// A valid course; each mistake below replaces one line of it.
const std::string kValid =
    "name = \"t\"\n"            // 1
    "[start]\n"                 // 2
    "x = 0.0\n"                 // 3
    "y = 0.0\n"                 // 4
    "[origin]\n"                // 5
    "zone = 18\n"               // 6
    "hemisphere = \"north\"\n"  // 7
    "easting = 308000.0\n"      // 8
    "northing = 4333500.0\n"    // 9
    "[goal]\n"                  // 10
    "zone = 18\n"               // 11
    "hemisphere = \"north\"\n"  // 12
    "easting = 308020.0\n"      // 13
    "northing = 4333500.0\n"    // 14
    "[world]\n"                 // 15
    "x_min = -10.0\n"           // 16
    "y_min = -10.0\n"           // 17
    "width = 40.0\n"            // 18
    "depth = 20.0\n"            // 19
    "seed = 1\n"                // 20
    "[[feature]]\n"             // 21
    "kind = \"tree\"\n"         // 22
    "x = 5.0\n"                 // 23
    "y = 1.0\n";                // 24

std::string replace_line(const std::string& text, int line, const std::string& with) {
  std::size_t begin = 0;
  for (int i = 1; i < line; ++i)
    begin = text.find('\n', begin) + 1;
  const std::size_t end = text.find('\n', begin);
  return text.substr(0, begin) + with + text.substr(end);
}

TEST(Course, ValidTextParses) {
  Course course;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_course(kValid, "c.toml", course, error)) << error.to_string();
  EXPECT_DOUBLE_EQ(course.goal_x, 20.0);
  EXPECT_DOUBLE_EQ(course.time_limit_s, 240.0);
  EXPECT_TRUE(course.stereo);
  ASSERT_EQ(course.world.features.size(), 1u);
  EXPECT_EQ(course.world.features[0].line, 21);
  EXPECT_DOUBLE_EQ(course.world.features[0].height, 6.0);
}

struct Mistake {
  const char* what;
  int line;
  std::string with;
  std::string message;
};

class CourseMistake : public ::testing::TestWithParam<Mistake> {};

TEST_P(CourseMistake, IsReportedWithFileLineAndKey) {
  const Mistake& m = GetParam();
  const std::string text = m.line > 0 ? replace_line(kValid, m.line, m.with) : kValid + m.with;
  Course course;
  course.name = "untouched";
  rcs::ConfigError error;
  ASSERT_FALSE(parse_course(text, "c.toml", course, error)) << m.what;
  EXPECT_EQ(error.to_string(), m.message) << m.what;
  EXPECT_EQ(course.name, "untouched");
}

INSTANTIATE_TEST_SUITE_P(
    Each, CourseMistake,
    ::testing::Values(
        Mistake{"missing name", 1, "description = \"x\"",
                "c.toml:1:1: key 'name': missing required key"},
        Mistake{"unknown top-level key", 1, "name = \"t\"\ncolour = 3",
                "c.toml:2:1: key 'colour': unknown key (allowed: name, description, stereo, "
                "time_limit_s, start, origin, goal, world, sky, gps, feature)"},
        Mistake{"zone out of range", 6, "zone = 61",
                "c.toml:6:8: key 'zone': must be in 1..60 (got 61)"},
        Mistake{"bad hemisphere", 12, "hemisphere = \"up\"",
                "c.toml:12:14: key 'hemisphere': must be one of \"north\", \"south\" (got \"up\")"},
        Mistake{"goal in another zone", 11, "zone = 17",
                "c.toml:11:8: key 'zone': must be the same UTM zone and hemisphere as [origin]"},
        Mistake{"goal outside the world", 13, "easting = 308100.0",
                "c.toml:13:11: key 'easting': the goal (local 100, 0) lies outside the world "
                "[-10..30] x [-10..10]"},
        Mistake{"start outside the world", 3, "x = -20.0",
                "c.toml:3:5: key 'x': the start lies outside the world [-10..30] x [-10..10]"},
        Mistake{"missing seed", 20, "cell = 0.1", "c.toml:15:1: key 'seed': missing required key"},
        Mistake{"width out of range", 18, "width = 500.0",
                "c.toml:18:9: key 'width': must be in 1..400 (got 500)"},
        Mistake{"cell too fine", 18, "width = 400.0\ncell = 0.05",
                "c.toml:19:8: key 'cell': too fine for the world's size: at most 4001 nodes per "
                "side"},
        Mistake{"unknown material", 20, "seed = 1\nbase_material = \"sand\"",
                "c.toml:21:17: key 'base_material': must be one of \"short_grass\", "
                "\"tall_grass\", \"dirt_road\", \"mulch_path\", \"lime_path\", \"mud\" (got "
                "\"sand\")"},
        Mistake{"unknown feature kind", 22, "kind = \"pond\"",
                "c.toml:22:8: key 'kind': must be one of \"hill\", \"ditch\", \"tree\", \"bush\", "
                "\"rock\", \"fence\", \"path\", \"patch\", \"scatter\", \"hedge\" (got \"pond\")"},
        Mistake{"key of another kind", 24, "y = 1.0\nwidth = 2.0",
                "c.toml:25:1: key 'width': unknown key (allowed: kind, x, y, trunk_radius, "
                "canopy_radius, canopy_base, height)"},
        Mistake{"canopy above the top", 24, "y = 1.0\nheight = 1.0",
                "c.toml:21:1: key 'canopy_base': must be below the tree's height (1.000000 m)"},
        Mistake{"hill without radius", 0,
                "[[feature]]\nkind = \"hill\"\nx = 1.0\ny = 1.0\nheight = 2.0\n",
                "c.toml:25:1: key 'radius': missing required key"},
        Mistake{
            "fence gap beyond its end", 0,
            "[[feature]]\nkind = \"fence\"\nx0 = 0.0\ny0 = 0.0\nx1 = 0.0\ny1 = 5.0\n"
            "gap_at = 4.5\ngap_width = 2.0\n",
            "c.toml:31:10: key 'gap_at': the gap must lie within the fence (length 5.000000 m)"},
        Mistake{"patch upside down", 0,
                "[[feature]]\nkind = \"patch\"\nx0 = 2.0\ny0 = 0.0\nx1 = 1.0\ny1 = 5.0\n"
                "material = \"mud\"\n",
                "c.toml:29:6: key 'x1': must be greater than its x0/y0"},
        Mistake{"bad sky colour", 0, "[sky]\nsky_colour = \"blue\"\n",
                "c.toml:26:14: key 'sky_colour': must be a colour written \"#rrggbb\" (got "
                "\"blue\")"},
        Mistake{"number where a string belongs", 1, "name = 3",
                "c.toml:1:8: key 'name': must be a string (got integer)"},
        Mistake{"syntax error", 3, "x = = 0",
                "c.toml:3:5: Error while parsing value: could not determine value type"}));

TEST(Course, MissingFileIsLineZero) {
  Course course;
  rcs::ConfigError error;
  ASSERT_FALSE(load_course(kCourses + "no_such_course.toml", course, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.file, kCourses + "no_such_course.toml");
  EXPECT_NE(error.reason.find("cannot open file"), std::string::npos);
}

}  // namespace
}  // namespace traverse::sim

namespace traverse::sim {
namespace {

// What each course is for, checked on its built world.
void check_landmarks(const Course& course, const World& world) {
  ObjectContact contact;
  if (course.name == "lime_path") {
    // Along every leg the path is lime and 1.6 m of it is clear of bushes.
    const double legs[][4] = {
        {-50, 0, -10, 0}, {-10, 0, -10, 15}, {-10, 15, 30, 15}, {30, 15, 30, 0}, {30, 0, 50, 0}};
    for (const auto& l : legs) {
      for (double t = 0.0; t <= 1.0; t += 0.02) {
        const double x = l[0] + t * (l[2] - l[0]);
        const double y = l[1] + t * (l[3] - l[1]);
        EXPECT_EQ(world.material_at(x, y), Material::kLimePath) << x << "," << y;
        EXPECT_FALSE(world.disc_contact(x, y, 0.8, contact)) << x << "," << y;
      }
    }
    EXPECT_GT(world.bushes().size(), 1500u);
  } else if (course.name == "tall_grass") {
    EXPECT_EQ(world.material_at(0.0, 0.0), Material::kTallGrass);
    EXPECT_GE(world.vegetation_height(0.0, 0.0), 0.6);
    EXPECT_EQ(world.material_at(-30.0, 0.0), Material::kShortGrass);
  } else if (course.name == "fence_gap") {
    EXPECT_TRUE(world.horizontal_ray(-10.0, 0.0, 0.0, 0.3, 20.0, contact));
    EXPECT_EQ(contact.kind, ObjectKind::kFence);
    EXPECT_NEAR(contact.distance, 10.0, 1e-9);
    EXPECT_FALSE(world.disc_contact(0.0, 15.0, 1.4, contact));  // the 3 m gap at y = 15
    EXPECT_TRUE(world.disc_contact(0.0, 13.0, 0.1, contact));
  } else if (course.name == "ditch") {
    EXPECT_NEAR(world.height(0.0, 0.0) - world.height(3.0, 0.0), -0.8, 0.1);
    EXPECT_EQ(world.true_cost(1.0, 0.0), mapping::kCostLethal);
    EXPECT_LT(world.true_cost(0.0, 20.0), mapping::kCostMaxTraversable);  // the bridge
  } else if (course.name == "open_field" || course.name == "no_stereo") {
    EXPECT_GT(world.height(5.0, 4.0), 1.0);  // the hill
    EXPECT_GE(world.trees().size(), 35u);
  }
}

// Every shipped course builds, and its start and goal are clear for the vehicle's body.
TEST(Course, EveryCourseBuildsWithStartAndGoalClear) {
  for (const auto& entry : std::filesystem::directory_iterator(kCourses)) {
    if (entry.path().extension() != ".toml")
      continue;
    Course course;
    rcs::ConfigError error;
    ASSERT_TRUE(load_course(entry.path().string(), course, error)) << error.to_string();
    World world;
    build_world(course.world, world);
    ObjectContact contact;
    EXPECT_FALSE(world.disc_contact(course.start_x, course.start_y, 1.0, contact))
        << course.name << " start blocked by " << to_string(contact.kind);
    EXPECT_FALSE(world.disc_contact(course.goal_x, course.goal_y, 1.0, contact))
        << course.name << " goal blocked by " << to_string(contact.kind);
    EXPECT_LT(world.true_cost(course.start_x, course.start_y), mapping::kCostMaxTraversable)
        << course.name;
    EXPECT_LT(world.true_cost(course.goal_x, course.goal_y), mapping::kCostMaxTraversable)
        << course.name;
    check_landmarks(course, world);
  }
}

}  // namespace
}  // namespace traverse::sim
