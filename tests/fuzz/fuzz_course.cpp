// Fuzzes the course loader (sim/course/course_loader; config/courses/*.toml, docs/courses.md). Any
// text is either refused with "file:line:column: key: reason" (a line inside the text, a
// non-empty reason) or accepted as a course whose numbers are all finite, whose world has a size
// and whose time limit, goal radius, GPS rate and UTM zone make sense.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "sim/course/course.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

const std::string kSource = "fuzz_course.toml";

bool finite(std::initializer_list<double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace sim = traverse::sim;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  sim::Course course;
  traverse::rcs::ConfigError error;
  if (!sim::parse_course(text, kSource, course, error)) {
    TRAVERSE_FUZZ_REQUIRE(!error.reason.empty() && error.file == kSource);
    const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    TRAVERSE_FUZZ_REQUIRE(error.line >= 1 && error.line <= lines);
    return 0;
  }
  TRAVERSE_FUZZ_REQUIRE(
      finite({course.start_x, course.start_y, course.start_yaw_rad, course.goal_x, course.goal_y,
              course.goal_radius_m, course.time_limit_s, course.origin.easting,
              course.origin.northing, course.goal.easting, course.goal.northing}));
  TRAVERSE_FUZZ_REQUIRE(course.goal_radius_m > 0.0 && course.time_limit_s > 0.0);
  TRAVERSE_FUZZ_REQUIRE(course.origin.zone >= 1 && course.origin.zone <= 60);
  TRAVERSE_FUZZ_REQUIRE(course.goal.zone >= 1 && course.goal.zone <= 60);
  const sim::GpsSpec& g = course.gps;
  TRAVERSE_FUZZ_REQUIRE(finite({g.rate_hz, g.noise_m, g.bias_m, g.bias_tau_s, g.altitude_noise_m,
                                g.dropout_start_s, g.dropout_length_s}));
  TRAVERSE_FUZZ_REQUIRE(g.rate_hz > 0.0 && g.noise_m >= 0.0 && g.bias_m >= 0.0);
  const sim::WorldSpec& w = course.world;
  TRAVERSE_FUZZ_REQUIRE(finite({w.x_min, w.y_min, w.width, w.depth, w.cell, w.roughness_m,
                                w.roughness_scale_m, w.hill_amplitude_m, w.hill_scale_m, w.tilt_x,
                                w.tilt_y, w.patch_fraction, w.patch_scale_m, w.keep_clear_m}));
  TRAVERSE_FUZZ_REQUIRE(w.width > 0.0 && w.depth > 0.0 && w.cell > 0.0);
  for (const auto& [x, y] : w.keep_clear_points)
    TRAVERSE_FUZZ_REQUIRE(finite({x, y}));
  for (const sim::Feature& f : w.features) {
    TRAVERSE_FUZZ_REQUIRE(
        finite({f.x, f.y, f.x0, f.y0, f.x1, f.y1, f.radius, f.height, f.width, f.depth,
                f.trunk_radius, f.canopy_radius, f.canopy_base, f.gap_at, f.gap_width, f.spacing}));
    TRAVERSE_FUZZ_REQUIRE(f.count >= 0);
  }
  return 0;
}
