#include "sim/course/course_generator.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace traverse::sim {
namespace {

namespace g = generated;

constexpr std::string_view kFamilyNames[] = {"pocket", "path",  "grass", "forest", "fence",
                                             "ditch",  "slope", "dusk",  "mixed"};
static_assert(std::size(kFamilyNames) == static_cast<std::size_t>(CourseFamily::kCount));
constexpr std::string_view kScatterObjectNames[] = {"tree", "bush", "rock"};

// Near NIST, Gaithersburg MD, like the shipped courses.
constexpr UtmPoint kOrigin{18, true, 308000.0, 4333500.0};
constexpr double kDegToRad = std::numbers::pi / 180.0;

// splitmix64: spreads (family, seed, attempt) into the generator's state.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// xoshiro256** (Blackman and Vigna), with its own uniform and integer draws so the sequence is
// the same with every standard library.
class Draw {
 public:
  Draw(CourseFamily family, std::uint64_t seed, int attempt) {
    std::uint64_t s = seed ^ (static_cast<std::uint64_t>(family) << 56) ^
                      (static_cast<std::uint64_t>(attempt) * 0xD1B54A32D192ED03ull);
    for (std::uint64_t& word : state_)
      word = splitmix64(s);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double within(Range r) { return r.min + (r.max - r.min) * unit(); }
  // An integer in [r.min, r.max], both ends included.
  int count(Range r) {
    const auto lo = static_cast<std::int64_t>(r.min), hi = static_cast<std::int64_t>(r.max);
    return static_cast<int>(
        lo + static_cast<std::int64_t>(next() % static_cast<std::uint64_t>(hi - lo + 1)));
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  double sign() { return (next() & 1u) != 0u ? 1.0 : -1.0; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> state_{};
};

// Centimetres: what a course file needs, and short numbers in the text.
double cm(double v) {
  return std::round(v * 100.0) / 100.0;
}

// The start-goal line: u metres from the start toward the goal, v metres to its left.
struct LineFrame {
  double start_x, start_y, cos_b, sin_b;
  std::array<double, 2> at(double u, double v) const {
    return {cm(start_x + u * cos_b - v * sin_b), cm(start_y + u * sin_b + v * cos_b)};
  }
  // A direction `deg` counter-clockwise from the line's.
  std::array<double, 2> direction(double deg) const {
    const double a = std::atan2(sin_b, cos_b) + deg * kDegToRad;
    return {std::cos(a), std::sin(a)};
  }
};

// What the path family's cover is (drawn with the path, scattered once the world is sized).
enum class PathCover : std::uint8_t { kNone, kBushes, kGrassAndBushes, kTrees };

struct Builder {
  Course& course;
  LineFrame line;
  double distance;
  std::string summary;  // what was drawn, for the description
  PathCover cover = PathCover::kNone;

  Feature& add(FeatureKind kind) {
    Feature f;
    f.kind = kind;
    course.world.features.push_back(f);
    return course.world.features.back();
  }
  // A segment feature between two line-frame points.
  Feature& segment(FeatureKind kind, double u0, double v0, double u1, double v1) {
    Feature& f = add(kind);
    const auto a = line.at(u0, v0), b = line.at(u1, v1);
    f.x0 = a[0];
    f.y0 = a[1];
    f.x1 = b[0];
    f.y1 = b[1];
    return f;
  }
  Feature& point(FeatureKind kind, double u, double v) {
    Feature& f = add(kind);
    const auto p = line.at(u, v);
    f.x = p[0];
    f.y = p[1];
    return f;
  }
  // A segment of `length` centred on the line at u, turned `angle_deg` off square to the line;
  // its end points in the line frame.
  std::array<double, 4> across(double u, double length, double angle_deg) const {
    const double a = (90.0 + angle_deg) * kDegToRad;
    const double du = std::cos(a) * length * 0.5, dv = std::sin(a) * length * 0.5;
    return {u - du, -dv, u + du, dv};
  }
};

void append(std::string& s, const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[160];
  std::snprintf(text, sizeof(text), format, a, b, c);
  s += text;
}

void hedge(Builder& b, double u0, double v0, double u1, double v1, double radius, double height) {
  Feature& f = b.segment(FeatureKind::kHedge, u0, v0, u1, v1);
  f.radius = cm(radius);
  f.height = cm(height);
  f.spacing = f.radius;  // touching bushes: no gap the vehicle fits
}

void pocket(Builder& b, Draw& d) {
  const double end_u = d.within(g::kPocketClosedEnd_u) * b.distance;
  const double depth = d.within(g::kPocketDepth_m), width = d.within(g::kPocketWidth_m);
  const double turn = d.within({-1.0, 1.0});
  const double radius = d.within(g::kPocketHedgeRadius_m),
               height = d.within(g::kPocketHedgeHeight_m);
  const int shape = d.below(3);
  // The axis (from the closed end to the mouth, off the line back to the start): the straight
  // line from the start still enters the mouth, so the pocket traps whoever drives straight.
  const double graze = std::atan2(width * 0.5, depth);
  const double axis =
      turn * std::min(g::kPocketAxis_deg.max * kDegToRad, g::kPocketMouthFraction * graze);
  // Pocket frame: along the axis from the closed end (toward the start), and across it.
  const double au = -std::cos(axis), av = -std::sin(axis);  // toward the mouth
  const double cu = -av, cv = au;                           // across
  auto at = [&](double along, double side) {
    return std::array<double, 2>{end_u + along * au + side * cu, along * av + side * cv};
  };
  auto wall = [&](std::array<double, 2> p, std::array<double, 2> q) {
    hedge(b, p[0], p[1], q[0], q[1], radius, height);
  };
  const double half = width * 0.5;
  const char* shape_name = "U";
  if (shape == 0) {  // U: a back wall across the line and two side walls toward the start
    wall(at(0.0, -half), at(0.0, half));
    wall(at(0.0, -half), at(depth, -half));
    wall(at(0.0, half), at(depth, half));
  } else if (shape == 1) {  // V: two walls meeting on the line
    shape_name = "V";
    wall(at(0.0, 0.0), at(depth, -half));
    wall(at(0.0, 0.0), at(depth, half));
  } else {  // arc: half an ellipse through the closed end, in six walls
    shape_name = "arc";
    constexpr int kWalls = 6;
    for (int i = 0; i < kWalls; ++i) {
      const double a0 = std::numbers::pi * i / kWalls, a1 = std::numbers::pi * (i + 1) / kWalls;
      wall(at(depth * (1.0 - std::sin(a0)), -half * std::cos(a0)),
           at(depth * (1.0 - std::sin(a1)), -half * std::cos(a1)));
    }
  }
  b.summary = shape_name;
  append(b.summary, " pocket %.0f m deep, %.0f m wide, axis %.0f deg off the line", depth, width,
         axis / kDegToRad);
}

void path_leg(Builder& b, std::array<double, 2> p, std::array<double, 2> q, double width,
              Material material) {
  Feature& f = b.segment(FeatureKind::kPath, p[0], p[1], q[0], q[1]);
  f.width = cm(width);
  f.material = material;
}

void path(Builder& b, Draw& d) {
  const int kind = d.below(3);
  const Material material = kind == 0   ? Material::kDirtRoad
                            : kind == 1 ? Material::kLimePath
                                        : Material::kMulchPath;
  const double width = d.within(kind == 0 ? g::kRoadWidth_m : g::kFootpathWidth_m);
  const int legs = d.count(g::kPathLegs);
  std::vector<std::array<double, 2>> vertices{{0.0, 0.0}};
  double side = d.sign();
  for (int i = 1; i < legs; ++i) {
    vertices.push_back({b.distance * i / legs, side * d.within(g::kPathDetour_m)});
    if (d.unit() < 0.7)
      side = -side;
  }
  vertices.push_back({b.distance, 0.0});
  for (std::size_t i = 0; i + 1 < vertices.size(); ++i)
    path_leg(b, vertices[i], vertices[i + 1], width, material);
  // Dead ends from the turns: straight on past the turn, or toward the goal; each stops in the
  // cover at least 10 m short of the goal.
  const int dead_ends = d.count(g::kPathDeadEnds);
  for (int k = 0; k < dead_ends; ++k) {
    const auto& turn = vertices[1 + d.below(legs - 1)];
    const std::size_t i = &turn - vertices.data();
    double du = 0.0, dv = 0.0;
    if (d.unit() < 0.5) {
      du = turn[0] - vertices[i - 1][0];
      dv = turn[1] - vertices[i - 1][1];
    } else {
      du = b.distance - turn[0];
      dv = -turn[1];
    }
    const double norm = std::hypot(du, dv);
    const double to_goal = std::hypot(b.distance - turn[0], turn[1]);
    const double length = std::min(d.within(g::kDeadEndLength_m), to_goal - 10.0);
    if (length < 3.0)
      continue;
    path_leg(b, turn, {turn[0] + du / norm * length, turn[1] + dv / norm * length}, width,
             material);
  }
  static constexpr PathCover kCovers[] = {PathCover::kBushes, PathCover::kGrassAndBushes,
                                          PathCover::kTrees};
  static constexpr const char* kCoverNames[] = {"dense bushes", "tall grass and bushes", "trees"};
  const int cover = d.below(3);
  b.cover = kCovers[cover];
  b.summary = std::string(material_names()[static_cast<std::size_t>(material)]) + " in " +
              std::to_string(legs) + " legs with " + std::to_string(dead_ends) +
              " dead ends through " + kCoverNames[cover];
}

// The cover of the path family, over the whole world once its extent is known.
void path_cover(Course& c, PathCover cover, Draw& d) {
  const WorldSpec& w = c.world;
  const double area = w.width * w.depth;
  auto scatter = [&](ObjectKind object, double density) {
    Feature f;
    f.kind = FeatureKind::kScatter;
    f.object = object;
    f.count = std::min(10000, static_cast<int>(area * density));
    f.x0 = w.x_min;
    f.y0 = w.y_min;
    f.x1 = w.x_min + w.width;
    f.y1 = w.y_min + w.depth;
    c.world.features.push_back(f);
  };
  if (cover == PathCover::kTrees) {
    scatter(ObjectKind::kTree, d.within(g::kPathTreeDensity_per_m2));
  } else if (cover == PathCover::kGrassAndBushes) {
    c.world.base_material = Material::kTallGrass;  // the path paints over it
    scatter(ObjectKind::kBush, 0.5 * d.within(g::kBrushDensity_per_m2));
  } else {
    scatter(ObjectKind::kBush, d.within(g::kBrushDensity_per_m2));
  }
}

void grass(Builder& b, Draw& d) {
  const double u = d.within(g::kBandCentre_u) * b.distance;
  const double depth = d.within(g::kGrassBandDepth_m), length = d.within(g::kGrassBandLength_m);
  const double angle = d.within(g::kBandAngle_deg);
  const auto s = b.across(u, length, angle);
  // A path of tall grass as wide as the band is deep: a band at any angle (patches are
  // axis-aligned), with round ends.
  Feature& f = b.segment(FeatureKind::kPath, s[0], s[1], s[2], s[3]);
  f.width = cm(depth);
  f.material = Material::kTallGrass;
  b.course.world.patch_material = Material::kTallGrass;
  b.course.world.patch_fraction = cm(d.within(g::kGrassPatchFraction));
  b.summary.clear();
  append(b.summary, "a band of tall grass %.0f m deep, %.0f m long, %.0f deg off square", depth,
         length, angle);
}

void forest(Builder& b, Draw& d) {
  const double u = d.within(g::kBandCentre_u) * b.distance;
  const double depth = d.within(g::kForestBandDepth_m), length = d.within(g::kForestBandLength_m);
  const double angle = d.within(g::kBandAngle_deg);
  // Band frame: along the band (across the line) and through it (along the line, roughly).
  const double a = (90.0 + angle) * kDegToRad;
  auto place = [&](FeatureKind kind) -> Feature& {
    const double along = (d.unit() - 0.5) * length, through = (d.unit() - 0.5) * depth;
    return b.point(kind, u + along * std::cos(a) + through * std::sin(a),
                   along * std::sin(a) - through * std::cos(a));
  };
  const double area = depth * length;
  const int trees = static_cast<int>(area * d.within(g::kForestTreeDensity_per_m2));
  const int bushes = std::max(1, static_cast<int>(area * d.within(g::kForestBushDensity_per_m2)));
  const int rocks = std::max(1, static_cast<int>(area * d.within(g::kForestRockDensity_per_m2)));
  for (int i = 0; i < trees; ++i) {
    Feature& f = place(FeatureKind::kTree);
    f.trunk_radius = cm(d.within(g::kForestTrunkRadius_m));
    f.canopy_radius = cm(d.within(g::kForestCanopyRadius_m));
    f.canopy_base = cm(d.within(g::kForestCanopyBase_m));
    f.height = cm(d.within(g::kForestTreeHeight_m));
  }
  for (int i = 0; i < bushes; ++i) {
    Feature& f = place(FeatureKind::kBush);
    f.radius = cm(d.within(g::kForestBushRadius_m));
    f.height = cm(d.within(g::kForestBushHeight_m));
  }
  for (int i = 0; i < rocks; ++i) {
    Feature& f = place(FeatureKind::kRock);
    f.radius = cm(d.within(g::kForestRockRadius_m));
    f.height = cm(d.within(g::kForestRockHeight_m));
  }
  b.summary.clear();
  append(b.summary, "a forest band %.0f m deep, %.0f m long", depth, length);
  append(b.summary, ": %.0f trees, %.0f bushes, %.0f rocks", trees, bushes, rocks);
}

// One or two barriers across the line, each with one gap off the line; `make` writes one.
template <typename Make>
int barriers(Builder& b, Draw& d, Range length_range, Range angle_range, Make make) {
  const int n = d.count(g::kBarrierCount);
  const double span = g::kBarrier_u.max - g::kBarrier_u.min;
  for (int i = 0; i < n; ++i) {
    const double u = (g::kBarrier_u.min + span * (i + d.unit()) / n) * b.distance;
    const double length = d.within(length_range), angle = d.within(angle_range);
    const double offset = d.sign() * d.within(g::kBarrierGapOffset_m);
    make(b.across(u, length, angle), length, length * 0.5 + offset);
  }
  return n;
}

void fence(Builder& b, Draw& d) {
  const double height = cm(d.within(g::kFenceHeight_m));
  const int n = barriers(b, d, g::kFenceLength_m, g::kFenceAngle_deg,
                         [&](std::array<double, 4> s, double length, double gap_centre) {
                           const double gap = cm(d.within(g::kFenceGap_m));
                           Feature& f = b.segment(FeatureKind::kFence, s[0], s[1], s[2], s[3]);
                           // The written ends are rounded: keep the gap inside the fence.
                           const double written = std::hypot(f.x1 - f.x0, f.y1 - f.y0);
                           f.height = height;
                           f.gap_width = gap;
                           f.gap_at =
                               cm(std::clamp(gap_centre, gap, std::min(length, written) - gap));
                         });
  b.summary.clear();
  append(b.summary, "%.0f fence(s) across the line, %.1f m high, one gap each", n, height);
}

void ditch(Builder& b, Draw& d) {
  const double width = cm(d.within(g::kDitchWidth_m)), depth = cm(d.within(g::kDitchDepth_m));
  const int n = barriers(
      b, d, g::kDitchLength_m, g::kDitchAngle_deg,
      [&](std::array<double, 4> s, double length, double gap_centre) {
        // Two halves whose rims stand `bridge` apart at the gap.
        const double bridge = d.within(g::kDitchBridge_m);
        const double gap = bridge + width;
        const double centre = std::clamp(gap_centre, gap, length - gap);
        const double t0 = (centre - gap * 0.5) / length, t1 = (centre + gap * 0.5) / length;
        auto lerp = [&](double t, int k) { return s[k] + t * (s[k + 2] - s[k]); };
        for (const auto [ta, tb] : {std::array{0.0, t0}, std::array{t1, 1.0}}) {
          Feature& f =
              b.segment(FeatureKind::kDitch, lerp(ta, 0), lerp(ta, 1), lerp(tb, 0), lerp(tb, 1));
          f.width = width;
          f.depth = depth;
        }
      });
  b.summary.clear();
  append(b.summary, "%.0f ditch(es) %.1f m deep, %.1f m wide, one bridge each", n, depth, width);
}

void slope(Builder& b, Draw& d) {
  WorldSpec& w = b.course.world;
  const double tilt = d.within(g::kTilt), direction = d.within({0.0, 360.0}) * kDegToRad;
  w.tilt_x = std::round(tilt * std::cos(direction) * 1e4) / 1e4;
  w.tilt_y = std::round(tilt * std::sin(direction) * 1e4) / 1e4;
  w.hill_amplitude_m = cm(d.within(g::kSlopeHillAmplitude_m));
  w.hill_scale_m = cm(d.within(g::kSlopeHillScale_m));
  const int hills = d.count(g::kSlopeHills);
  for (int i = 0; i < hills; ++i) {
    Feature& f = b.point(FeatureKind::kHill, d.within(g::kFeature_u) * b.distance,
                         d.within(g::kFeatureSide_m));
    f.radius = cm(d.within(g::kSlopeHillRadius_m));
    f.height = cm(d.within(g::kSlopeHillHeight_m));
  }
  const int mud = d.count(g::kMudStrips);
  for (int i = 0; i < mud; ++i) {
    const double u = d.within(g::kFeature_u) * b.distance, v = 0.5 * d.within(g::kFeatureSide_m);
    const double length = d.within(g::kMudLength_m), angle = d.within({0.0, 180.0}) * kDegToRad;
    const double du = std::cos(angle) * length * 0.5, dv = std::sin(angle) * length * 0.5;
    Feature& f = b.segment(FeatureKind::kPath, u - du, v - dv, u + du, v + dv);
    f.width = cm(d.within(g::kMudWidth_m));
    f.material = Material::kMud;
  }
  b.summary.clear();
  append(b.summary, "tilt %.0f %% toward %.0f deg, %.0f hills", tilt * 100.0, direction / kDegToRad,
         hills);
  append(b.summary, ", %.0f mud strips", mud);
}

void dusk(Builder& b, Draw& d) {
  Course& c = b.course;
  c.stereo = false;
  SkyLighting& sky = c.world.sky;
  sky.sun_elevation_deg = cm(d.within(g::kDuskSunElevation_deg));
  sky.ambient = cm(d.within(g::kDuskAmbient));
  sky.sun_intensity = cm(d.within(g::kDuskSunIntensity));
  // Between a deep evening blue and a sunset orange.
  const double t = d.unit();
  auto mix = [&](double lo, double hi) { return static_cast<std::uint8_t>(lo + t * (hi - lo)); };
  sky.sky_colour = Rgb{mix(58, 192), mix(63, 120), mix(92, 80)};
  c.world.patch_material = Material::kTallGrass;
  c.world.patch_fraction = cm(d.within(g::kDuskPatchFraction));
  Feature& hill = b.point(FeatureKind::kHill, d.within(g::kFeature_u) * b.distance,
                          0.25 * d.within(g::kFeatureSide_m));
  hill.radius = cm(d.within(g::kDuskHillRadius_m));
  hill.height = cm(d.within(g::kDuskHillHeight_m));
  b.summary.clear();
  append(b.summary, "dusk without stereo: sun %.0f deg up, ambient %.2f, intensity %.2f",
         sky.sun_elevation_deg, sky.ambient, sky.sun_intensity);
}

// The world: the box around start, goal and every feature, kWorldMargin_m wider on each side.
void size_world(Course& c) {
  double x0 = std::min(c.start_x, c.goal_x), x1 = std::max(c.start_x, c.goal_x);
  double y0 = std::min(c.start_y, c.goal_y), y1 = std::max(c.start_y, c.goal_y);
  auto grow = [&](double x, double y, double pad) {
    x0 = std::min(x0, x - pad);
    x1 = std::max(x1, x + pad);
    y0 = std::min(y0, y - pad);
    y1 = std::max(y1, y + pad);
  };
  for (const Feature& f : c.world.features) {
    switch (f.kind) {
      case FeatureKind::kHill:
      case FeatureKind::kTree:
      case FeatureKind::kBush:
      case FeatureKind::kRock:
        grow(f.x, f.y, std::max(f.radius, 0.0));
        break;
      default:
        grow(f.x0, f.y0, f.width * 0.5);
        grow(f.x1, f.y1, f.width * 0.5);
        break;
    }
  }
  c.world.x_min = std::floor(x0 - g::kWorldMargin_m);
  c.world.y_min = std::floor(y0 - g::kWorldMargin_m);
  c.world.width = std::ceil(x1 + g::kWorldMargin_m) - c.world.x_min;
  c.world.depth = std::ceil(y1 + g::kWorldMargin_m) - c.world.y_min;
}

void scatter_everywhere(Course& c, ObjectKind object, int count) {
  Feature f;
  f.kind = FeatureKind::kScatter;
  f.object = object;
  f.count = count;
  f.x0 = c.world.x_min + 5.0;
  f.y0 = c.world.y_min + 5.0;
  f.x1 = c.world.x_min + c.world.width - 5.0;
  f.y1 = c.world.y_min + c.world.depth - 5.0;
  c.world.features.push_back(f);
}

void draw_family(CourseFamily family, Draw& d, Course& c) {
  const double distance = cm(d.within(g::kGoalDistance_m));
  const double bearing = cm(d.within(g::kGoalBearing_deg));
  const double cb = std::cos(bearing * kDegToRad), sb = std::sin(bearing * kDegToRad);
  // The midpoint of start and goal at local (0, 0), as in the shipped courses.
  c.start_x = cm(-0.5 * distance * cb);
  c.start_y = cm(-0.5 * distance * sb);
  c.goal_x = cm(0.5 * distance * cb);
  c.goal_y = cm(0.5 * distance * sb);
  c.origin = kOrigin;
  c.goal = kOrigin;
  c.goal.easting = kOrigin.easting + c.goal_x;
  c.goal.northing = kOrigin.northing + c.goal_y;
  c.goal_radius_m = g::kGoalRadius_m;
  double yaw = bearing + cm(d.within(g::kStartYawOffset_deg));
  yaw = yaw > 180.0 ? yaw - 360.0 : yaw < -180.0 ? yaw + 360.0 : yaw;
  c.start_yaw_rad = cm(yaw) * kDegToRad;
  WorldSpec& w = c.world;
  w.cell = 0.1;
  w.seed = static_cast<std::uint32_t>(d.next() >> 32);
  w.roughness_m = cm(d.within(g::kRoughness_m));
  w.hill_amplitude_m = cm(d.within(g::kHillAmplitude_m));
  w.sky.sun_azimuth_deg = cm(d.within(g::kSunAzimuth_deg));
  w.sky.sun_elevation_deg = cm(d.within(g::kSunElevation_deg));
  const int background_trees = d.count(g::kBackgroundTrees);

  const double len = std::hypot(c.goal_x - c.start_x, c.goal_y - c.start_y);
  Builder b{c,
            {c.start_x, c.start_y, (c.goal_x - c.start_x) / len, (c.goal_y - c.start_y) / len},
            len,
            {}};
  switch (family) {
    case CourseFamily::kPocket:
      pocket(b, d);
      break;
    case CourseFamily::kPath:
      path(b, d);
      break;
    case CourseFamily::kGrass:
      grass(b, d);
      break;
    case CourseFamily::kForest:
      forest(b, d);
      break;
    case CourseFamily::kFence:
      fence(b, d);
      break;
    case CourseFamily::kDitch:
      ditch(b, d);
      break;
    case CourseFamily::kSlope:
      slope(b, d);
      break;
    case CourseFamily::kDusk:
      dusk(b, d);
      break;
    case CourseFamily::kMixed:
    case CourseFamily::kCount:
      break;
  }
  size_world(c);
  if (family == CourseFamily::kPath)
    path_cover(c, b.cover, d);
  if (family == CourseFamily::kDusk) {
    scatter_everywhere(c, ObjectKind::kTree, d.count(g::kDuskTrees));
    scatter_everywhere(c, ObjectKind::kBush, d.count(g::kDuskBushes));
  } else if (family != CourseFamily::kPath) {
    scatter_everywhere(c, ObjectKind::kTree, background_trees);
  }
  c.description = b.summary;
}

void number(std::string& s, std::string_view key, double v) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof(text), v, std::chars_format::fixed);
  std::string_view written(text, static_cast<std::size_t>(result.ptr - text));
  s += key;
  s += " = ";
  s += written;
  if (written.find('.') == std::string_view::npos)
    s += ".0";  // a TOML float, as the format documents these keys
  s += '\n';
}

void integer(std::string& s, std::string_view key, long long v) {
  s += key;
  s += " = ";
  s += std::to_string(v);
  s += '\n';
}

void quoted(std::string& s, std::string_view key, std::string_view v) {
  s += key;
  s += " = \"";
  for (const char ch : v) {
    if (ch == '"' || ch == '\\')
      s += '\\';
    s += ch;
  }
  s += "\"\n";
}

void utm(std::string& s, const UtmPoint& p) {
  integer(s, "zone", p.zone);
  quoted(s, "hemisphere", p.north ? "north" : "south");
  number(s, "easting", p.easting);
  number(s, "northing", p.northing);
}

std::string_view material_name(Material m) {
  return material_names()[static_cast<std::size_t>(m)];
}

void feature_toml(std::string& s, const Feature& f) {
  static constexpr std::string_view kKinds[] = {"hill",  "ditch", "tree",  "bush",    "rock",
                                                "fence", "path",  "patch", "scatter", "hedge"};
  s += "\n[[feature]]\n";
  quoted(s, "kind", kKinds[static_cast<std::size_t>(f.kind)]);
  auto ends = [&] {
    number(s, "x0", f.x0);
    number(s, "y0", f.y0);
    number(s, "x1", f.x1);
    number(s, "y1", f.y1);
  };
  auto centre = [&] {
    number(s, "x", f.x);
    number(s, "y", f.y);
  };
  switch (f.kind) {
    case FeatureKind::kHill:
      centre();
      number(s, "radius", f.radius);
      number(s, "height", f.height);
      break;
    case FeatureKind::kDitch:
      ends();
      number(s, "width", f.width);
      number(s, "depth", f.depth);
      break;
    case FeatureKind::kTree:
      centre();
      number(s, "trunk_radius", f.trunk_radius);
      number(s, "canopy_radius", f.canopy_radius);
      number(s, "canopy_base", f.canopy_base);
      number(s, "height", f.height);
      break;
    case FeatureKind::kBush:
    case FeatureKind::kRock:
      centre();
      number(s, "radius", f.radius);
      number(s, "height", f.height);
      break;
    case FeatureKind::kFence:
      ends();
      number(s, "height", f.height);
      number(s, "gap_at", f.gap_at);
      number(s, "gap_width", f.gap_width);
      break;
    case FeatureKind::kPath:
      ends();
      number(s, "width", f.width);
      quoted(s, "material", material_name(f.material));
      break;
    case FeatureKind::kPatch:
      ends();
      quoted(s, "material", material_name(f.material));
      break;
    case FeatureKind::kScatter:
      quoted(s, "object",
             kScatterObjectNames[f.object == ObjectKind::kTree   ? 0
                                 : f.object == ObjectKind::kBush ? 1
                                                                 : 2]);
      integer(s, "count", f.count);
      ends();
      break;
    case FeatureKind::kHedge:
      ends();
      number(s, "radius", f.radius);
      number(s, "height", f.height);
      number(s, "spacing", f.spacing);
      break;
    case FeatureKind::kCount:
      break;
  }
}

}  // namespace

std::span<const std::string_view> course_family_names() {
  return kFamilyNames;
}

bool course_family_of(std::string_view name, CourseFamily& out) {
  for (std::size_t i = 0; i < std::size(kFamilyNames); ++i)
    if (kFamilyNames[i] == name) {
      out = static_cast<CourseFamily>(i);
      return true;
    }
  return false;
}

std::string_view course_family_name(CourseFamily family) {
  return kFamilyNames[static_cast<std::size_t>(family)];
}

std::string course_toml(const Course& c) {
  std::string s;
  quoted(s, "name", c.name);
  quoted(s, "description", c.description);
  number(s, "time_limit_s", c.time_limit_s);
  s += c.stereo ? "stereo = true\n" : "stereo = false\n";
  s += "\n[start]\n";
  number(s, "x", c.start_x);
  number(s, "y", c.start_y);
  // Micro-degrees: the file's degrees survive the trip through radians and back.
  number(s, "yaw_deg", std::round(c.start_yaw_rad / kDegToRad * 1e6) / 1e6);
  s += "\n[origin]\n";
  utm(s, c.origin);
  s += "\n[goal]\n";
  utm(s, c.goal);
  number(s, "radius", c.goal_radius_m);
  const WorldSpec& w = c.world;
  s += "\n[world]\n";
  number(s, "x_min", w.x_min);
  number(s, "y_min", w.y_min);
  number(s, "width", w.width);
  number(s, "depth", w.depth);
  number(s, "cell", w.cell);
  integer(s, "seed", w.seed);
  quoted(s, "base_material", material_name(w.base_material));
  number(s, "roughness_m", w.roughness_m);
  number(s, "roughness_scale_m", w.roughness_scale_m);
  number(s, "hill_amplitude_m", w.hill_amplitude_m);
  number(s, "hill_scale_m", w.hill_scale_m);
  number(s, "tilt_x", w.tilt_x);
  number(s, "tilt_y", w.tilt_y);
  quoted(s, "patch_material", material_name(w.patch_material));
  number(s, "patch_fraction", w.patch_fraction);
  number(s, "patch_scale_m", w.patch_scale_m);
  number(s, "keep_clear_m", w.keep_clear_m);
  s += "\n[sky]\n";
  number(s, "sun_azimuth_deg", w.sky.sun_azimuth_deg);
  number(s, "sun_elevation_deg", w.sky.sun_elevation_deg);
  char colour[16];
  std::snprintf(colour, sizeof(colour), "#%02x%02x%02x", w.sky.sky_colour.r, w.sky.sky_colour.g,
                w.sky.sky_colour.b);
  quoted(s, "sky_colour", colour);
  number(s, "ambient", w.sky.ambient);
  number(s, "sun_intensity", w.sky.sun_intensity);
  number(s, "change_period_s", w.sky.change_period_s);
  number(s, "change_amplitude", w.sky.change_amplitude);
  s += "\n[gps]\n";
  number(s, "rate_hz", c.gps.rate_hz);
  number(s, "noise_m", c.gps.noise_m);
  number(s, "bias_m", c.gps.bias_m);
  number(s, "bias_tau_s", c.gps.bias_tau_s);
  number(s, "altitude_noise_m", c.gps.altitude_noise_m);
  number(s, "dropout_start_s", c.gps.dropout_start_s);
  number(s, "dropout_length_s", c.gps.dropout_length_s);
  integer(s, "seed", c.gps.seed);
  for (const Feature& f : w.features)
    feature_toml(s, f);
  return s;
}

bool generate_course(CourseFamily family, std::uint64_t seed, int attempt, GeneratedCourse& out,
                     std::string& error) {
  GeneratedCourse generated;
  generated.family = family;
  generated.seed = seed;
  generated.attempt = attempt;
  Draw d(family, seed, attempt);
  CourseFamily drawn = family;
  if (family == CourseFamily::kMixed || family == CourseFamily::kCount)
    drawn = static_cast<CourseFamily>(d.below(static_cast<int>(CourseFamily::kMixed)));
  generated.drawn = drawn;
  Course c;
  c.name = std::string(course_family_name(family)) + "_" + std::to_string(seed);
  c.time_limit_s = g::kDefaultTimeLimit_s;
  draw_family(drawn, d, c);
  std::string prefix = "generated " + std::string(course_family_name(family));
  if (family == CourseFamily::kMixed)
    prefix += " (" + std::string(course_family_name(drawn)) + ")";
  prefix += " seed " + std::to_string(seed);
  if (attempt > 0)
    prefix += " draw " + std::to_string(attempt + 1);
  c.description = prefix + ": " + c.description;
  generated.text = course_toml(c);
  rcs::ConfigError config_error;
  if (!parse_course(generated.text, c.name + ".toml", generated.course, config_error)) {
    error = "generated course does not load: " + config_error.to_string();
    return false;
  }
  const Course& loaded = generated.course;
  generated.goal_distance_m =
      std::hypot(loaded.goal_x - loaded.start_x, loaded.goal_y - loaded.start_y);
  generated.goal_bearing_deg =
      std::atan2(loaded.goal_y - loaded.start_y, loaded.goal_x - loaded.start_x) / kDegToRad;
  out = std::move(generated);
  return true;
}

void set_time_limit(GeneratedCourse& generated, double time_limit_s) {
  generated.course.time_limit_s = time_limit_s;
  generated.text = course_toml(generated.course);
}

}  // namespace traverse::sim
