// A course is a data file (arrays of feature tables), not a parameter set: ConfigTable getters.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "sim/course/course.hpp"

namespace traverse::sim {
namespace {

using rcs::ConfigDocument;
using rcs::ConfigError;
using rcs::ConfigTable;

constexpr double kCoordLimit = 10000.0;
constexpr double kMaxWorldCells = 4001.0;  // nodes per side: 400 m at 0.1 m

constexpr std::string_view kTopKeys[] = {"name",  "description", "stereo", "time_limit_s",
                                         "start", "origin",      "goal",   "world",
                                         "sky",   "gps",         "feature"};
constexpr std::string_view kStartKeys[] = {"x", "y", "yaw_deg"};
constexpr std::string_view kOriginKeys[] = {"zone", "hemisphere", "easting", "northing"};
constexpr std::string_view kGoalKeys[] = {"zone", "hemisphere", "easting", "northing", "radius"};
constexpr std::string_view kWorldKeys[] = {"x_min",
                                           "y_min",
                                           "width",
                                           "depth",
                                           "cell",
                                           "seed",
                                           "base_material",
                                           "roughness_m",
                                           "roughness_scale_m",
                                           "hill_amplitude_m",
                                           "hill_scale_m",
                                           "tilt_x",
                                           "tilt_y",
                                           "patch_material",
                                           "patch_fraction",
                                           "patch_scale_m",
                                           "keep_clear_m"};
constexpr std::string_view kSkyKeys[] = {"sun_azimuth_deg", "sun_elevation_deg", "sky_colour",
                                         "ambient",         "sun_intensity",     "change_period_s",
                                         "change_amplitude"};
constexpr std::string_view kGpsKeys[] = {
    "rate_hz",          "noise_m",         "bias_m",           "bias_tau_s",
    "altitude_noise_m", "dropout_start_s", "dropout_length_s", "seed"};
constexpr std::string_view kHemispheres[] = {"north", "south"};
constexpr std::string_view kFeatureKinds[] = {"hill", "ditch", "tree",    "bush", "rock", "fence",
                                              "path", "patch", "scatter", "hedge"};  // FeatureKind
constexpr std::string_view kScatterObjects[] = {"tree", "bush", "rock"};

constexpr std::string_view kHillKeys[] = {"kind", "x", "y", "radius", "height"};
constexpr std::string_view kDitchKeys[] = {"kind", "x0", "y0", "x1", "y1", "width", "depth"};
constexpr std::string_view kTreeKeys[] = {"kind",          "x",           "y",     "trunk_radius",
                                          "canopy_radius", "canopy_base", "height"};
constexpr std::string_view kRoundKeys[] = {"kind", "x", "y", "radius", "height"};
constexpr std::string_view kFenceKeys[] = {"kind", "x0",     "y0",     "x1",
                                           "y1",   "height", "gap_at", "gap_width"};
constexpr std::string_view kPathKeys[] = {"kind", "x0", "y0", "x1", "y1", "width", "material"};
constexpr std::string_view kPatchKeys[] = {"kind", "x0", "y0", "x1", "y1", "material"};
constexpr std::string_view kHedgeKeys[] = {"kind", "x0",     "y0",     "x1",
                                           "y1",   "radius", "height", "spacing"};
constexpr std::string_view kScatterKeys[] = {"kind", "object", "count", "x0", "y0", "x1", "y1"};

bool material_key(const ConfigTable& t, std::string_view key, bool required, Material& out,
                  ConfigError& error) {
  std::size_t index = static_cast<std::size_t>(out);
  const bool ok = required ? t.required_choice(key, material_names(), index, error)
                           : t.optional_choice(key, material_names(), index, error);
  out = static_cast<Material>(index);
  return ok;
}

bool utm_point(const ConfigTable& t, UtmPoint& p, ConfigError& error) {
  std::size_t hemisphere = 0;
  if (!t.required_integer<int>("zone", 1, 60, p.zone, error) ||
      !t.required_choice("hemisphere", kHemispheres, hemisphere, error) ||
      !t.required_number("easting", 100000.0, 900000.0, p.easting, error) ||
      !t.required_number("northing", 0.0, 10000000.0, p.northing, error))
    return false;
  p.north = hemisphere == 0;
  return true;
}

bool hex_colour(const ConfigTable& t, std::string_view key, Rgb& out, ConfigError& error) {
  if (!t.has(key))
    return true;
  std::string text;
  if (!t.optional_string(key, text, error))
    return false;
  auto hex = [](char c) {
    if (c >= '0' && c <= '9')
      return c - '0';
    if (c >= 'a' && c <= 'f')
      return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
      return c - 'A' + 10;
    return -1;
  };
  bool ok = text.size() == 7 && text[0] == '#';
  int v[6] = {};
  for (std::size_t i = 0; ok && i < 6; ++i) {
    v[i] = hex(text[i + 1]);
    ok = v[i] >= 0;
  }
  if (!ok) {
    error = t.error_at(key, "must be a colour written \"#rrggbb\" (got \"" + text + "\")");
    return false;
  }
  out =
      Rgb{static_cast<std::uint8_t>(v[0] * 16 + v[1]), static_cast<std::uint8_t>(v[2] * 16 + v[3]),
          static_cast<std::uint8_t>(v[4] * 16 + v[5])};
  return true;
}

bool coord(const ConfigTable& t, std::string_view key, double& out, ConfigError& error) {
  return t.required_number(key, -kCoordLimit, kCoordLimit, out, error);
}

bool segment(const ConfigTable& t, Feature& f, ConfigError& error) {
  return coord(t, "x0", f.x0, error) && coord(t, "y0", f.y0, error) &&
         coord(t, "x1", f.x1, error) && coord(t, "y1", f.y1, error);
}

bool feature(const ConfigTable& t, Feature& f, ConfigError& error) {
  std::size_t kind = 0;
  if (!t.required_choice("kind", kFeatureKinds, kind, error))
    return false;
  f.kind = static_cast<FeatureKind>(kind);
  f.line = t.line();
  switch (f.kind) {
    case FeatureKind::kHill:
      return t.check_keys(kHillKeys, error) && coord(t, "x", f.x, error) &&
             coord(t, "y", f.y, error) &&
             t.required_number("radius", 0.1, 500.0, f.radius, error) &&
             t.required_number("height", -50.0, 50.0, f.height, error);
    case FeatureKind::kDitch:
      return t.check_keys(kDitchKeys, error) && segment(t, f, error) &&
             t.required_number("width", 0.2, 50.0, f.width, error) &&
             t.required_number("depth", 0.05, 10.0, f.depth, error);
    case FeatureKind::kTree:
      f.height = 6.0;
      if (!t.check_keys(kTreeKeys, error) || !coord(t, "x", f.x, error) ||
          !coord(t, "y", f.y, error) ||
          !t.optional_number("trunk_radius", 0.02, 2.0, f.trunk_radius, error) ||
          !t.optional_number("canopy_radius", 0.0, 20.0, f.canopy_radius, error) ||
          !t.optional_number("canopy_base", 0.0, 40.0, f.canopy_base, error) ||
          !t.optional_number("height", 0.5, 50.0, f.height, error))
        return false;
      if (f.canopy_base >= f.height) {
        error = t.error_at("canopy_base",
                           "must be below the tree's height (" + std::to_string(f.height) + " m)");
        return false;
      }
      return true;
    case FeatureKind::kBush:
    case FeatureKind::kRock:
      f.radius = f.kind == FeatureKind::kBush ? 0.8 : 0.3;
      f.height = f.kind == FeatureKind::kBush ? 1.5 : 0.4;
      return t.check_keys(kRoundKeys, error) && coord(t, "x", f.x, error) &&
             coord(t, "y", f.y, error) &&
             t.optional_number("radius", 0.05, 20.0, f.radius, error) &&
             t.optional_number("height", 0.05, 20.0, f.height, error);
    case FeatureKind::kFence: {
      f.height = 1.0;
      if (!t.check_keys(kFenceKeys, error) || !segment(t, f, error) ||
          !t.optional_number("height", 0.1, 5.0, f.height, error) ||
          !t.optional_number("gap_at", 0.0, 2.0 * kCoordLimit, f.gap_at, error) ||
          !t.optional_number("gap_width", 0.0, 100.0, f.gap_width, error))
        return false;
      const double length = std::hypot(f.x1 - f.x0, f.y1 - f.y0);
      if (f.gap_width > 0.0 &&
          (f.gap_at - f.gap_width * 0.5 < 0.0 || f.gap_at + f.gap_width * 0.5 > length)) {
        error = t.error_at("gap_at", "the gap must lie within the fence (length " +
                                         std::to_string(length) + " m)");
        return false;
      }
      return true;
    }
    case FeatureKind::kPath:
      return t.check_keys(kPathKeys, error) && segment(t, f, error) &&
             t.required_number("width", 0.1, 50.0, f.width, error) &&
             material_key(t, "material", true, f.material, error);
    case FeatureKind::kPatch:
      if (!t.check_keys(kPatchKeys, error) || !segment(t, f, error) ||
          !material_key(t, "material", true, f.material, error))
        return false;
      if (f.x1 <= f.x0 || f.y1 <= f.y0) {
        error = t.error_at(f.x1 <= f.x0 ? "x1" : "y1", "must be greater than its x0/y0");
        return false;
      }
      return true;
    case FeatureKind::kScatter: {
      std::size_t object = 0;
      if (!t.check_keys(kScatterKeys, error) ||
          !t.required_choice("object", kScatterObjects, object, error) ||
          !t.required_integer<int>("count", 0, 10000, f.count, error) || !segment(t, f, error))
        return false;
      f.object = object == 0   ? ObjectKind::kTree
                 : object == 1 ? ObjectKind::kBush
                               : ObjectKind::kRock;
      return true;
    }
    case FeatureKind::kHedge:
      f.radius = 0.8;
      f.height = 1.5;
      if (!t.check_keys(kHedgeKeys, error) || !segment(t, f, error) ||
          !t.optional_number("radius", 0.1, 5.0, f.radius, error) ||
          !t.optional_number("height", 0.1, 10.0, f.height, error))
        return false;
      f.spacing = f.radius;
      return t.optional_number("spacing", 0.1, 20.0, f.spacing, error);
    case FeatureKind::kCount:
      break;
  }
  return false;
}

bool world_table(const ConfigTable& t, WorldSpec& w, ConfigError& error) {
  if (!t.check_keys(kWorldKeys, error) || !coord(t, "x_min", w.x_min, error) ||
      !coord(t, "y_min", w.y_min, error) ||
      !t.optional_number("width", 1.0, 400.0, w.width, error) ||
      !t.optional_number("depth", 1.0, 400.0, w.depth, error) ||
      !t.optional_number("cell", 0.05, 1.0, w.cell, error) ||
      !t.required_integer<std::uint32_t>("seed", 0, 0xFFFFFFFFu, w.seed, error) ||
      !material_key(t, "base_material", false, w.base_material, error) ||
      !t.optional_number("roughness_m", 0.0, 1.0, w.roughness_m, error) ||
      !t.optional_number("roughness_scale_m", 0.2, 100.0, w.roughness_scale_m, error) ||
      !t.optional_number("hill_amplitude_m", 0.0, 20.0, w.hill_amplitude_m, error) ||
      !t.optional_number("hill_scale_m", 1.0, 1000.0, w.hill_scale_m, error) ||
      !t.optional_number("tilt_x", -1.0, 1.0, w.tilt_x, error) ||
      !t.optional_number("tilt_y", -1.0, 1.0, w.tilt_y, error) ||
      !material_key(t, "patch_material", false, w.patch_material, error) ||
      !t.optional_number("patch_fraction", 0.0, 1.0, w.patch_fraction, error) ||
      !t.optional_number("patch_scale_m", 1.0, 500.0, w.patch_scale_m, error) ||
      !t.optional_number("keep_clear_m", 0.0, 50.0, w.keep_clear_m, error))
    return false;
  if (std::max(w.width, w.depth) / w.cell + 1.0 > kMaxWorldCells) {
    error = t.error_at("cell", "too fine for the world's size: at most " +
                                   std::to_string(static_cast<int>(kMaxWorldCells)) +
                                   " nodes per side");
    return false;
  }
  return true;
}

bool sky_table(const ConfigTable& t, SkyLighting& s, ConfigError& error) {
  return t.check_keys(kSkyKeys, error) &&
         t.optional_number("sun_azimuth_deg", 0.0, 360.0, s.sun_azimuth_deg, error) &&
         t.optional_number("sun_elevation_deg", 0.0, 90.0, s.sun_elevation_deg, error) &&
         hex_colour(t, "sky_colour", s.sky_colour, error) &&
         t.optional_number("ambient", 0.0, 1.0, s.ambient, error) &&
         t.optional_number("sun_intensity", 0.0, 1.0, s.sun_intensity, error) &&
         t.optional_number("change_period_s", 0.0, 3600.0, s.change_period_s, error) &&
         t.optional_number("change_amplitude", 0.0, 1.0, s.change_amplitude, error);
}

bool gps_table(const ConfigTable& t, GpsSpec& g, ConfigError& error) {
  return t.check_keys(kGpsKeys, error) &&
         t.optional_number("rate_hz", 0.5, 20.0, g.rate_hz, error) &&
         t.optional_number("noise_m", 0.0, 50.0, g.noise_m, error) &&
         t.optional_number("bias_m", 0.0, 50.0, g.bias_m, error) &&
         t.optional_number("bias_tau_s", 0.1, 100000.0, g.bias_tau_s, error) &&
         t.optional_number("altitude_noise_m", 0.0, 50.0, g.altitude_noise_m, error) &&
         t.optional_number("dropout_start_s", -1.0, 100000.0, g.dropout_start_s, error) &&
         t.optional_number("dropout_length_s", 0.0, 100000.0, g.dropout_length_s, error) &&
         t.optional_integer<std::uint32_t>("seed", 0, 0xFFFFFFFFu, g.seed, error);
}

bool inside(const WorldSpec& w, double x, double y) {
  return x >= w.x_min && y >= w.y_min && x <= w.x_min + w.width && y <= w.y_min + w.depth;
}

std::string world_box(const WorldSpec& w) {
  char text[128];
  std::snprintf(text, sizeof(text), "[%g..%g] x [%g..%g]", w.x_min, w.x_min + w.width, w.y_min,
                w.y_min + w.depth);
  return text;
}

bool read_course(const ConfigTable& root, Course& c, ConfigError& error) {
  ConfigTable start, origin, goal, world, sky, gps;
  double yaw_deg = 0.0;
  if (!root.check_keys(kTopKeys, error) || !root.required_string("name", c.name, error) ||
      !root.optional_string("description", c.description, error) ||
      !root.optional_bool("stereo", c.stereo, error) ||
      !root.optional_number("time_limit_s", 1.0, 3600.0, c.time_limit_s, error) ||
      !root.required_table("start", start, error) || !start.check_keys(kStartKeys, error) ||
      !coord(start, "x", c.start_x, error) || !coord(start, "y", c.start_y, error) ||
      !start.optional_number("yaw_deg", -360.0, 360.0, yaw_deg, error) ||
      !root.required_table("origin", origin, error) || !origin.check_keys(kOriginKeys, error) ||
      !utm_point(origin, c.origin, error) || !root.required_table("goal", goal, error) ||
      !goal.check_keys(kGoalKeys, error) || !utm_point(goal, c.goal, error) ||
      !goal.optional_number("radius", 0.1, 50.0, c.goal_radius_m, error) ||
      !root.required_table("world", world, error) || !world_table(world, c.world, error))
    return false;
  if (root.has("sky") &&
      (!root.required_table("sky", sky, error) || !sky_table(sky, c.world.sky, error)))
    return false;
  if (root.has("gps") && (!root.required_table("gps", gps, error) || !gps_table(gps, c.gps, error)))
    return false;
  c.start_yaw_rad = yaw_deg * std::numbers::pi / 180.0;

  if (c.goal.zone != c.origin.zone || c.goal.north != c.origin.north) {
    error = goal.error_at(c.goal.zone != c.origin.zone ? "zone" : "hemisphere",
                          "must be the same UTM zone and hemisphere as [origin]");
    return false;
  }
  GeoFrame(c.origin).utm_to_local(c.goal, c.goal_x, c.goal_y);
  if (!inside(c.world, c.start_x, c.start_y)) {
    error = start.error_at("x", "the start lies outside the world " + world_box(c.world));
    return false;
  }
  if (!inside(c.world, c.goal_x, c.goal_y)) {
    char where[96];
    std::snprintf(where, sizeof(where), "the goal (local %g, %g) lies outside the world ", c.goal_x,
                  c.goal_y);
    error = goal.error_at("easting", where + world_box(c.world));
    return false;
  }
  std::vector<ConfigTable> features;
  if (!root.table_array("feature", features, error))
    return false;
  c.world.features.clear();
  for (const ConfigTable& t : features) {
    Feature f;
    if (!feature(t, f, error))
      return false;
    c.world.features.push_back(f);
  }
  c.world.keep_clear_points = {{c.start_x, c.start_y}, {c.goal_x, c.goal_y}};
  return true;
}

}  // namespace

bool parse_course(std::string_view text, const std::string& source_name, Course& out,
                  ConfigError& error) {
  ConfigDocument document;
  if (!document.parse(text, source_name, error))
    return false;
  Course course;
  course.file = source_name;
  if (!read_course(document.root(), course, error))
    return false;
  out = std::move(course);
  return true;
}

bool load_course(const std::string& path, Course& out, ConfigError& error) {
  ConfigDocument document;
  if (!document.load_file(path, error))
    return false;
  Course course;
  course.file = path;
  if (!read_course(document.root(), course, error))
    return false;
  out = std::move(course);
  return true;
}

}  // namespace traverse::sim
