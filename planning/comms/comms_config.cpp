#include "planning/comms/comms_config.hpp"

namespace traverse::planning::comms {

namespace {

// Ranges a small ground robot can have; anything outside is a typo, not a vehicle.
constexpr rcs::Param<DriveLimits> kLimitParams[] = {
    rcs::param<&DriveLimits::max_speed_mps>("max_speed_mps", "m/s", 0.01, 10.0,
                                            "forward speed and each wheel's speed"),
    rcs::param<&DriveLimits::max_turn_rate_rad_s>("max_turn_rate_rad_s", "rad/s", 0.01, 20.0,
                                                  "turn rate"),
    rcs::param<&DriveLimits::max_accel_mps2>("max_accel_mps2", "m/s^2", 0.01, 20.0,
                                             "a wheel speeding up"),
    rcs::param<&DriveLimits::max_decel_mps2>("max_decel_mps2", "m/s^2", 0.01, 50.0,
                                             "a wheel slowing down, and the stop ramp"),
    rcs::param<&DriveLimits::max_jerk_mps3>("max_jerk_mps3", "m/s^3", 0.0, 1000.0,
                                            "change of acceleration; 0 turns the limit off"),
    rcs::param<&DriveLimits::wheel_track_m>("wheel_track_m", "m", 0.05, 5.0,
                                            "between the wheel contact lines"),
};

// At least two 20 ms cycles, or one late frame would stop the vehicle.
constexpr rcs::Param<CommsConfig> kTimeoutParams[] = {
    rcs::param<&CommsConfig::command_timeout>("command_ms", "ms", 40, 10'000,
                                              "no drive command for longer: ramp to zero",
                                              rcs::kNanosPerMilli),
    rcs::param<&CommsConfig::status_timeout>("status_ms", "ms", 40, 10'000,
                                             "no frame from the drive base for longer: stop",
                                             rcs::kNanosPerMilli),
};

constexpr rcs::Section<CommsConfig> kCommsParams[] = {
    rcs::section<&CommsConfig::limits>("limits", kLimitParams),
    rcs::section<CommsConfig>("timeouts", kTimeoutParams),
};

}  // namespace

std::span<const rcs::Section<CommsConfig>> comms_params() {
  return kCommsParams;
}

bool load_comms_config(const std::string& path, CommsConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, comms_params(), out, error);
}

bool parse_comms_config(std::string_view text, const std::string& source_name, CommsConfig& out,
                        rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, comms_params(), out, error);
}

}  // namespace traverse::planning::comms
