#include "perception/stereo/stereo_config.hpp"

#include <cstddef>
#include <numbers>

namespace traverse::perception {

namespace {

constexpr std::string_view kTopKeys[] = {"matcher", "mount", "range", "calibration"};
constexpr std::string_view kMatcherKeys[] = {
    "min_disparity",    "num_disparities", "window_size", "prefilter_cap", "texture_threshold",
    "uniqueness_ratio", "lr_max_diff",     "subpixel",    "kernel"};
constexpr std::string_view kMountKeys[] = {"x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"};
constexpr std::string_view kRangeKeys[] = {"max_m"};
constexpr std::string_view kCalibrationKeys[] = {"file"};
constexpr std::string_view kKernels[] = {"scalar", "vector"};
constexpr std::string_view kFits[] = {"none", "parabola", "equiangular"};

bool read_matcher(const rcs::ConfigTable& t, MatcherParams& m, rcs::ConfigError& error) {
  std::size_t kernel = m.kernel == MatcherKernel::kScalar ? 0 : 1;
  std::size_t fit = static_cast<std::size_t>(m.subpixel);
  if (!t.check_keys(kMatcherKeys, error) ||
      !t.optional_integer<int>("min_disparity", 0, 1024, m.min_disparity, error) ||
      !t.optional_integer<int>("num_disparities", 16, 256, m.num_disparities, error) ||
      !t.optional_integer<int>("window_size", 5, 21, m.window_size, error) ||
      !t.optional_integer<int>("prefilter_cap", 1, 63, m.prefilter_cap, error) ||
      !t.optional_integer<int>("texture_threshold", 0, 1'000'000, m.texture_threshold, error) ||
      !t.optional_integer<int>("uniqueness_ratio", 0, 100, m.uniqueness_ratio, error) ||
      !t.optional_integer<int>("lr_max_diff", -1, 256, m.lr_max_diff, error) ||
      !t.optional_choice("subpixel", kFits, fit, error) ||
      !t.optional_choice("kernel", kKernels, kernel, error)) {
    return false;
  }
  m.kernel = kernel == 0 ? MatcherKernel::kScalar : MatcherKernel::kVector;
  m.subpixel = static_cast<SubpixelFit>(fit);
  // Rules between fields, reported at the field a reader would change.
  if (m.num_disparities % 16 != 0) {
    error = t.error_at("num_disparities", "must be a multiple of 16");
    return false;
  }
  if (m.window_size % 2 == 0) {
    error = t.error_at("window_size", "must be odd");
    return false;
  }
  // 2 * cap * window^2 <= 2 * 63 * 21^2 = 55566: the ranges above keep costs in 16 bits.
  return true;
}

bool read_mount(const rcs::ConfigTable& t, MountingPose& p, rcs::ConfigError& error) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  double roll = p.roll_rad / kDeg, pitch = p.pitch_rad / kDeg, yaw = p.yaw_rad / kDeg;
  if (!t.check_keys(kMountKeys, error) || !t.required_number("x_m", -5.0, 5.0, p.x_m, error) ||
      !t.required_number("y_m", -5.0, 5.0, p.y_m, error) ||
      !t.required_number("z_m", -5.0, 5.0, p.z_m, error) ||
      !t.optional_number("roll_deg", -180.0, 180.0, roll, error) ||
      !t.optional_number("pitch_deg", -90.0, 90.0, pitch, error) ||
      !t.optional_number("yaw_deg", -180.0, 180.0, yaw, error)) {
    return false;
  }
  p.roll_rad = roll * kDeg;
  p.pitch_rad = pitch * kDeg;
  p.yaw_rad = yaw * kDeg;
  return true;
}

bool read_config(const rcs::ConfigTable& root, StereoConfig& out, rcs::ConfigError& error) {
  StereoConfig config = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("matcher") && (!root.required_table("matcher", table, error) ||
                              !read_matcher(table, config.matcher, error))) {
    return false;
  }
  if (root.has("mount") &&
      (!root.required_table("mount", table, error) || !read_mount(table, config.mount, error))) {
    return false;
  }
  if (root.has("range") &&
      (!root.required_table("range", table, error) || !table.check_keys(kRangeKeys, error) ||
       !table.optional_number("max_m", 0.5, 200.0, config.max_range_m, error))) {
    return false;
  }
  if (root.has("calibration") && (!root.required_table("calibration", table, error) ||
                                  !table.check_keys(kCalibrationKeys, error) ||
                                  !table.required_string("file", config.calibration, error))) {
    return false;
  }
  out = config;
  return true;
}

}  // namespace

bool load_stereo_config(const std::string& path, StereoConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_stereo_config(std::string_view text, const std::string& source_name, StereoConfig& out,
                         rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::perception
