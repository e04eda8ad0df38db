#include "mapping/pose_estimation/pose_config.hpp"

#include <string>
#include <vector>

namespace traverse::mapping {

namespace {

// Ranges a small ground robot and its sensors can have; anything outside is a typo. Noises must be
// positive: a zero noise makes a filter believe one sensor absolutely. Noises are standard
// deviations.
constexpr rcs::Param<LocalPoseConfig> kLocalParams[] = {
    rcs::param<&LocalPoseConfig::wheel_track_m>("wheel_track_m", "m", 0.05, 5.0,
                                                "between the wheel contact lines"),
    rcs::param<&LocalPoseConfig::ticks_per_metre>("ticks_per_metre", "1/m", 1.0, 1e7,
                                                  "encoder ticks per metre of wheel travel"),
    rcs::param<&LocalPoseConfig::max_dt_s>("max_dt_s", "s", 0.001, 2.0,
                                           "longer gaps between cycles are refused"),
    rcs::param<&LocalPoseConfig::accel_noise_mps2>("accel_noise_mps2", "m/s^2", 1e-4, 100.0,
                                                   "process: unmodelled acceleration"),
    rcs::param<&LocalPoseConfig::yaw_accel_noise_rad_s2>(
        "yaw_accel_noise_rad_s2", "rad/s^2", 1e-4, 100.0, "process: unmodelled yaw acceleration"),
    rcs::param<&LocalPoseConfig::encoder_speed_noise_mps>("encoder_speed_noise_mps", "m/s", 1e-5,
                                                          10.0, "speed from the two wheels"),
    rcs::param<&LocalPoseConfig::encoder_yaw_rate_noise_rad_s>(
        "encoder_yaw_rate_noise_rad_s", "rad/s", 1e-5, 10.0, "yaw rate from the wheel difference"),
    rcs::param<&LocalPoseConfig::gyro_yaw_rate_noise_rad_s>("gyro_yaw_rate_noise_rad_s", "rad/s",
                                                            1e-5, 10.0, "IMU gyro, z axis"),
    rcs::param<&LocalPoseConfig::accel_speed_noise_mps>(
        "accel_speed_noise_mps", "m/s", 1e-5, 10.0,
        "accelerometer-integrated speed, used while slipping"),
    rcs::param<&LocalPoseConfig::accel_speed_time_constant_s>(
        "accel_speed_time_constant_s", "s", 0.01, 100.0,
        "it follows the filter's speed when not slipping"),
    rcs::param<&LocalPoseConfig::gravity_compensation>(
        "gravity_compensation", "take g sin(pitch) out of the forward accelerometer"),
    rcs::param<&LocalPoseConfig::bound_slip_speed>(
        "bound_slip_speed", "slipping, the ground speed lies between 0 and the wheels'"),
    rcs::param<&LocalPoseConfig::pitch_time_constant_s>(
        "pitch_time_constant_s", "s", 0.01, 100.0,
        "gyro pitch pulled towards the accelerometer's gravity..."),
    rcs::param<&LocalPoseConfig::pitch_gate_rad>("pitch_gate_rad", "rad", 0.001, 1.0,
                                                 "...only where they differ by less than this"),
};

constexpr rcs::Param<SlipConfig> kSlipParams[] = {
    rcs::param<&SlipConfig::yaw_rate_threshold_rad_s>(
        "yaw_rate_threshold_rad_s", "rad/s", 0.001, 10.0,
        "|encoder yaw rate - gyro| above this is slip"),
    rcs::param<&SlipConfig::speed_threshold_mps>("speed_threshold_mps", "m/s", 0.001, 10.0,
                                                 "|encoder speed - accelerometer speed| too"),
    rcs::param<&SlipConfig::detect_cycles>("detect_cycles", "cycles", 1, 1000,
                                           "in a row before slip is flagged"),
    rcs::param<&SlipConfig::clear_cycles>("clear_cycles", "cycles", 1, 1000,
                                          "clean ones in a row before it is cleared"),
    rcs::param<&SlipConfig::max_slip_cycles>("max_slip_cycles", "cycles", 1, 100000,
                                             "slip this long ends by trusting the wheels again"),
    rcs::param<&SlipConfig::encoder_noise_inflation>("encoder_noise_inflation", "", 1.0, 1e6,
                                                     "encoder noises times this while slipping"),
};

// [slip] fills local.slip, a member of a member, which rcs::section cannot name: its read,
// describe and keys functions are written here over the rows.
bool read_slip(const rcs::Section<PoseConfig>&, const rcs::ConfigTable& t, PoseConfig& c,
               rcs::ConfigError& error) {
  for (const rcs::Param<SlipConfig>& row : kSlipParams) {
    if (!row.read(row, t, c.local.slip, error))
      return false;
  }
  return true;
}

void describe_slip(const rcs::Section<PoseConfig>& section, const PoseConfig& c,
                   std::vector<rcs::ParamDoc>& out) {
  for (const rcs::Param<SlipConfig>& row : kSlipParams) {
    out.push_back(rcs::ParamDoc{std::string(section.name) + "." + std::string(row.key),
                                std::string(row.unit), row.range_text(row),
                                row.value_text(row, c.local.slip), std::string(row.meaning)});
  }
}

void slip_keys(const rcs::Section<PoseConfig>&, std::vector<std::string_view>& out) {
  for (const rcs::Param<SlipConfig>& row : kSlipParams)
    out.push_back(row.key);
}

// The hemisphere is the bool `north` written as "north" or "south"; a choice row needs the
// member's value to be the name's index, so this one row has its own read and text functions.
constexpr std::string_view kHemispheres[] = {"north", "south"};

bool read_hemisphere(const rcs::Param<GlobalPoseConfig>& row, const rcs::ConfigTable& t,
                     GlobalPoseConfig& c, rcs::ConfigError& error) {
  std::size_t hemisphere = c.north ? 0 : 1;
  if (!t.optional_choice(row.key, row.choices, hemisphere, error))
    return false;
  c.north = hemisphere == 0;
  return true;
}

std::string hemisphere_value(const rcs::Param<GlobalPoseConfig>& row, const GlobalPoseConfig& c) {
  return rcs::quoted(row.choices[c.north ? 0 : 1]);
}

std::string hemisphere_range(const rcs::Param<GlobalPoseConfig>& row) {
  return rcs::quoted(row.choices[0]) + ", " + rcs::quoted(row.choices[1]);
}

constexpr rcs::Param<GlobalPoseConfig> hemisphere_param(std::string_view key,
                                                        std::string_view meaning) {
  rcs::Param<GlobalPoseConfig> p{};
  p.key = key;
  p.meaning = meaning;
  p.choices = kHemispheres;
  p.read = &read_hemisphere;
  p.value_text = &hemisphere_value;
  p.range_text = &hemisphere_range;
  return p;
}

// Odometry noises are random walks (variance grows linearly): the standard deviation after 1 m
// driven, 1 rad turned, 1 s elapsed.
constexpr rcs::Param<GlobalPoseConfig> kGlobalParams[] = {
    rcs::param<&GlobalPoseConfig::utm_zone>("utm_zone", "", 0, 60,
                                            "1..60: the course origin's zone; 0: the first fix's"),
    hemisphere_param("hemisphere", "of a fixed utm_zone"),
    rcs::param<&GlobalPoseConfig::gps_sigma_m>("gps_sigma_m", "m", 0.01, 100.0,
                                               "horizontal, when a fix does not state it"),
    rcs::param<&GlobalPoseConfig::position_gate_chi2>("position_gate_chi2", "", 0.1, 1000.0,
                                                      "chi-square gate on GPS position, 2 dof"),
    rcs::param<&GlobalPoseConfig::course_gate_chi2>("course_gate_chi2", "", 0.1, 1000.0,
                                                    "chi-square gate on GPS course, 1 dof"),
    rcs::param<&GlobalPoseConfig::max_consecutive_rejections>(
        "max_consecutive_rejections", "fixes", 1, 10000, "then the position is reset to GPS"),
    rcs::param<&GlobalPoseConfig::odom_xy_noise_per_sqrt_m>(
        "odom_xy_noise_per_sqrt_m", "m/sqrt(m)", 1e-5, 1.0, "position, per metre driven"),
    rcs::param<&GlobalPoseConfig::odom_yaw_noise_per_sqrt_m>(
        "odom_yaw_noise_per_sqrt_m", "rad/sqrt(m)", 1e-6, 1.0, "heading, per metre driven"),
    rcs::param<&GlobalPoseConfig::odom_yaw_noise_per_sqrt_rad>(
        "odom_yaw_noise_per_sqrt_rad", "rad/sqrt(rad)", 1e-6, 1.0, "heading, per radian turned"),
    rcs::param<&GlobalPoseConfig::xy_noise_per_sqrt_s>("xy_noise_per_sqrt_s", "m/sqrt(s)", 1e-6,
                                                       10.0, "position, per second"),
    rcs::param<&GlobalPoseConfig::yaw_noise_per_sqrt_s>("yaw_noise_per_sqrt_s", "rad/sqrt(s)", 1e-7,
                                                        1.0, "heading, per second"),
    rcs::param<&GlobalPoseConfig::heading_min_speed_mps>("heading_min_speed_mps", "m/s", 0.05, 20.0,
                                                         "GPS course is used above this speed"),
    rcs::param<&GlobalPoseConfig::course_noise_rad_mps>(
        "course_noise_rad_mps", "rad m/s", 1e-4, 10.0,
        "course noise at 1 m/s; divided by the speed"),
    rcs::param<&GlobalPoseConfig::heading_init_distance_m>(
        "heading_init_distance_m", "m", 0.5, 1000.0, "else heading from two fixes this far apart"),
    rcs::param<&GlobalPoseConfig::compass_sigma_rad>(
        "compass_sigma_rad", "rad", 0.001, 3.2,
        "an IMU magnetometer heading starts tracking at rest"),
};

bool check_global(const GlobalPoseConfig& c, const PoseConfig&, const rcs::ConfigTable& t,
                  rcs::ConfigError& error) {
  if (t.has("hemisphere") && c.utm_zone == 0) {
    error = t.error_at("hemisphere", "needs utm_zone (with utm_zone = 0 the first fix decides)");
    return false;
  }
  return true;
}

constexpr rcs::Section<PoseConfig> kPoseParams[] = {
    rcs::section<&PoseConfig::local>("local", kLocalParams),
    rcs::Section<PoseConfig>{"slip", kSlipParams, std::size(kSlipParams), &read_slip,
                             &describe_slip, &slip_keys},
    rcs::section<&PoseConfig::global, check_global>("global", kGlobalParams),
};

}  // namespace

std::span<const rcs::Section<PoseConfig>> pose_params() {
  return kPoseParams;
}

bool load_pose_config(const std::string& path, PoseConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, pose_params(), out, error);
}

bool parse_pose_config(std::string_view text, const std::string& source_name, PoseConfig& out,
                       rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, pose_params(), out, error);
}

}  // namespace traverse::mapping
