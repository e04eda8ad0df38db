#include "mapping/pose_estimation/pose_config.hpp"

namespace traverse::mapping {

namespace {

constexpr std::string_view kTopKeys[] = {"local", "slip", "global"};
constexpr std::string_view kLocalKeys[] = {"wheel_track_m",
                                           "ticks_per_metre",
                                           "max_dt_s",
                                           "accel_noise_mps2",
                                           "yaw_accel_noise_rad_s2",
                                           "encoder_speed_noise_mps",
                                           "encoder_yaw_rate_noise_rad_s",
                                           "gyro_yaw_rate_noise_rad_s",
                                           "accel_speed_noise_mps",
                                           "accel_speed_time_constant_s",
                                           "gravity_compensation",
                                           "bound_slip_speed",
                                           "pitch_time_constant_s",
                                           "pitch_gate_rad"};
constexpr std::string_view kSlipKeys[] = {
    "yaw_rate_threshold_rad_s", "speed_threshold_mps",    "detect_cycles", "clear_cycles",
    "max_slip_cycles",          "encoder_noise_inflation"};
constexpr std::string_view kGlobalKeys[] = {"utm_zone",
                                            "hemisphere",
                                            "gps_sigma_m",
                                            "position_gate_chi2",
                                            "course_gate_chi2",
                                            "max_consecutive_rejections",
                                            "odom_xy_noise_per_sqrt_m",
                                            "odom_yaw_noise_per_sqrt_m",
                                            "odom_yaw_noise_per_sqrt_rad",
                                            "xy_noise_per_sqrt_s",
                                            "yaw_noise_per_sqrt_s",
                                            "heading_min_speed_mps",
                                            "course_noise_rad_mps",
                                            "heading_init_distance_m",
                                            "compass_sigma_rad"};
constexpr std::string_view kHemispheres[] = {"north", "south"};

// Ranges a small ground robot and its sensors can have; anything outside is a typo. Noises must be
// positive: a zero noise makes a filter believe one sensor absolutely.
bool read_local(const rcs::ConfigTable& t, LocalPoseConfig& c, rcs::ConfigError& error) {
  return t.check_keys(kLocalKeys, error) &&
         t.optional_number("wheel_track_m", 0.05, 5.0, c.wheel_track_m, error) &&
         t.optional_number("ticks_per_metre", 1.0, 1e7, c.ticks_per_metre, error) &&
         t.optional_number("max_dt_s", 0.001, 2.0, c.max_dt_s, error) &&
         t.optional_number("accel_noise_mps2", 1e-4, 100.0, c.accel_noise_mps2, error) &&
         t.optional_number("yaw_accel_noise_rad_s2", 1e-4, 100.0, c.yaw_accel_noise_rad_s2,
                           error) &&
         t.optional_number("encoder_speed_noise_mps", 1e-5, 10.0, c.encoder_speed_noise_mps,
                           error) &&
         t.optional_number("encoder_yaw_rate_noise_rad_s", 1e-5, 10.0,
                           c.encoder_yaw_rate_noise_rad_s, error) &&
         t.optional_number("gyro_yaw_rate_noise_rad_s", 1e-5, 10.0, c.gyro_yaw_rate_noise_rad_s,
                           error) &&
         t.optional_number("accel_speed_noise_mps", 1e-5, 10.0, c.accel_speed_noise_mps, error) &&
         t.optional_number("accel_speed_time_constant_s", 0.01, 100.0,
                           c.accel_speed_time_constant_s, error) &&
         t.optional_bool("gravity_compensation", c.gravity_compensation, error) &&
         t.optional_bool("bound_slip_speed", c.bound_slip_speed, error) &&
         t.optional_number("pitch_time_constant_s", 0.01, 100.0, c.pitch_time_constant_s, error) &&
         t.optional_number("pitch_gate_rad", 0.001, 1.0, c.pitch_gate_rad, error);
}

bool read_slip(const rcs::ConfigTable& t, SlipConfig& c, rcs::ConfigError& error) {
  return t.check_keys(kSlipKeys, error) &&
         t.optional_number("yaw_rate_threshold_rad_s", 0.001, 10.0, c.yaw_rate_threshold_rad_s,
                           error) &&
         t.optional_number("speed_threshold_mps", 0.001, 10.0, c.speed_threshold_mps, error) &&
         t.optional_integer<int>("detect_cycles", 1, 1000, c.detect_cycles, error) &&
         t.optional_integer<int>("clear_cycles", 1, 1000, c.clear_cycles, error) &&
         t.optional_integer<int>("max_slip_cycles", 1, 100000, c.max_slip_cycles, error) &&
         t.optional_number("encoder_noise_inflation", 1.0, 1e6, c.encoder_noise_inflation, error);
}

bool read_global(const rcs::ConfigTable& t, GlobalPoseConfig& c, rcs::ConfigError& error) {
  std::size_t hemisphere = c.north ? 0 : 1;
  if (!t.check_keys(kGlobalKeys, error) ||
      !t.optional_integer<int>("utm_zone", 0, 60, c.utm_zone, error) ||
      !t.optional_choice("hemisphere", kHemispheres, hemisphere, error) ||
      !t.optional_number("gps_sigma_m", 0.01, 100.0, c.gps_sigma_m, error) ||
      !t.optional_number("position_gate_chi2", 0.1, 1000.0, c.position_gate_chi2, error) ||
      !t.optional_number("course_gate_chi2", 0.1, 1000.0, c.course_gate_chi2, error) ||
      !t.optional_integer<int>("max_consecutive_rejections", 1, 10000, c.max_consecutive_rejections,
                               error) ||
      !t.optional_number("odom_xy_noise_per_sqrt_m", 1e-5, 1.0, c.odom_xy_noise_per_sqrt_m,
                         error) ||
      !t.optional_number("odom_yaw_noise_per_sqrt_m", 1e-6, 1.0, c.odom_yaw_noise_per_sqrt_m,
                         error) ||
      !t.optional_number("odom_yaw_noise_per_sqrt_rad", 1e-6, 1.0, c.odom_yaw_noise_per_sqrt_rad,
                         error) ||
      !t.optional_number("xy_noise_per_sqrt_s", 1e-6, 10.0, c.xy_noise_per_sqrt_s, error) ||
      !t.optional_number("yaw_noise_per_sqrt_s", 1e-7, 1.0, c.yaw_noise_per_sqrt_s, error) ||
      !t.optional_number("heading_min_speed_mps", 0.05, 20.0, c.heading_min_speed_mps, error) ||
      !t.optional_number("course_noise_rad_mps", 1e-4, 10.0, c.course_noise_rad_mps, error) ||
      !t.optional_number("heading_init_distance_m", 0.5, 1000.0, c.heading_init_distance_m,
                         error) ||
      !t.optional_number("compass_sigma_rad", 0.001, 3.2, c.compass_sigma_rad, error)) {
    return false;
  }
  if (t.has("hemisphere") && c.utm_zone == 0) {
    error = t.error_at("hemisphere", "needs utm_zone (with utm_zone = 0 the first fix decides)");
    return false;
  }
  c.north = hemisphere == 0;
  return true;
}

bool read_config(const rcs::ConfigTable& root, PoseConfig& out, rcs::ConfigError& error) {
  PoseConfig config = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("local") &&
      (!root.required_table("local", table, error) || !read_local(table, config.local, error))) {
    return false;
  }
  if (root.has("slip") &&
      (!root.required_table("slip", table, error) || !read_slip(table, config.local.slip, error))) {
    return false;
  }
  if (root.has("global") &&
      (!root.required_table("global", table, error) || !read_global(table, config.global, error))) {
    return false;
  }
  out = config;
  return true;
}

}  // namespace

bool load_pose_config(const std::string& path, PoseConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_pose_config(std::string_view text, const std::string& source_name, PoseConfig& out,
                       rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::mapping
