#include "planning/comms/comms_config.hpp"

namespace traverse::planning::comms {

namespace {

constexpr std::string_view kTopKeys[] = {"limits", "timeouts"};
constexpr std::string_view kLimitKeys[] = {"max_speed_mps",  "max_turn_rate_rad_s",
                                           "max_accel_mps2", "max_decel_mps2",
                                           "max_jerk_mps3",  "wheel_track_m"};
constexpr std::string_view kTimeoutKeys[] = {"command_ms", "status_ms"};

bool read_limits(const rcs::ConfigTable& t, DriveLimits& l, rcs::ConfigError& error) {
  // Ranges a small ground robot can have; anything outside is a typo, not a vehicle.
  return t.check_keys(kLimitKeys, error) &&
         t.optional_number("max_speed_mps", 0.01, 10.0, l.max_speed_mps, error) &&
         t.optional_number("max_turn_rate_rad_s", 0.01, 20.0, l.max_turn_rate_rad_s, error) &&
         t.optional_number("max_accel_mps2", 0.01, 20.0, l.max_accel_mps2, error) &&
         t.optional_number("max_decel_mps2", 0.01, 50.0, l.max_decel_mps2, error) &&
         t.optional_number("max_jerk_mps3", 0.0, 1000.0, l.max_jerk_mps3, error) &&
         t.optional_number("wheel_track_m", 0.05, 5.0, l.wheel_track_m, error);
}

bool read_timeouts(const rcs::ConfigTable& t, CommsConfig& c, rcs::ConfigError& error) {
  std::int64_t command_ms = c.command_timeout / rcs::kNanosPerMilli;
  std::int64_t status_ms = c.status_timeout / rcs::kNanosPerMilli;
  // At least two 20 ms cycles, or one late frame would stop the vehicle.
  if (!t.check_keys(kTimeoutKeys, error) ||
      !t.optional_integer<std::int64_t>("command_ms", 40, 10'000, command_ms, error) ||
      !t.optional_integer<std::int64_t>("status_ms", 40, 10'000, status_ms, error)) {
    return false;
  }
  c.command_timeout = command_ms * rcs::kNanosPerMilli;
  c.status_timeout = status_ms * rcs::kNanosPerMilli;
  return true;
}

bool read_config(const rcs::ConfigTable& root, CommsConfig& out, rcs::ConfigError& error) {
  CommsConfig config = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("limits") &&
      (!root.required_table("limits", table, error) || !read_limits(table, config.limits, error))) {
    return false;
  }
  if (root.has("timeouts") &&
      (!root.required_table("timeouts", table, error) || !read_timeouts(table, config, error))) {
    return false;
  }
  out = config;
  return true;
}

}  // namespace

bool load_comms_config(const std::string& path, CommsConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_comms_config(std::string_view text, const std::string& source_name, CommsConfig& out,
                        rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::planning::comms
