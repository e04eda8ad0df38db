#include "planning/behaviours/behaviours_config.hpp"

#include <cstdint>

namespace traverse::planning::behaviours {

namespace {

constexpr std::string_view kTopKeys[] = {"reverse_from_bumper", "slipping", "hill_climb",
                                         "aggressive", "narrow_corridor"};
constexpr std::string_view kReverseKeys[] = {"speed_mps", "distance_m", "timeout_s", "wedged_s",
                                             "escape_turn_rad_s"};
constexpr std::string_view kSlipKeys[] = {"mismatch_mps",      "min_wheel_mps", "current_a",
                                          "detect_s",          "reverse_s",     "reverse_speed_mps",
                                          "random_steps",      "step_s",        "random_speed_mps",
                                          "random_turn_rad_s", "clear_s",       "seed"};
constexpr std::string_view kHillKeys[] = {"current_a", "pitch_rad", "exit_pitch_rad",
                                          "min_speed_mps"};
constexpr std::string_view kAggressiveKeys[] = {"no_progress_s", "progress_m", "noisy_fraction",
                                                "burst_s",       "speed_mps",  "turn_gain",
                                                "max_turn_rad_s"};
constexpr std::string_view kCorridorKeys[] = {"enter_m", "exit_m", "max_speed_mps"};

bool read_reverse(const rcs::ConfigTable& t, ReverseConfig& r, rcs::ConfigError& error) {
  return t.check_keys(kReverseKeys, error) &&
         t.optional_number("speed_mps", 0.05, 2.0, r.speed_mps, error) &&
         t.optional_number("distance_m", 0.05, 5.0, r.distance_m, error) &&
         t.optional_number("timeout_s", 0.1, 30.0, r.timeout_s, error) &&
         t.optional_number("wedged_s", 0.0, 30.0, r.wedged_s, error) &&
         t.optional_number("escape_turn_rad_s", 0.0, 3.0, r.escape_turn_rad_s, error);
}

bool read_slip(const rcs::ConfigTable& t, SlipConfig& s, rcs::ConfigError& error) {
  // TOML integers are signed 64-bit: the seed is taken as a non-negative one.
  std::int64_t seed = static_cast<std::int64_t>(s.seed & 0x7fffffffffffffffull);
  if (!t.check_keys(kSlipKeys, error) ||
      !t.optional_number("mismatch_mps", 0.01, 5.0, s.mismatch_mps, error) ||
      !t.optional_number("min_wheel_mps", 0.0, 5.0, s.min_wheel_mps, error) ||
      !t.optional_number("current_a", 0.1, 200.0, s.current_a, error) ||
      !t.optional_number("detect_s", 0.0, 30.0, s.detect_s, error) ||
      !t.optional_number("reverse_s", 0.0, 30.0, s.reverse_s, error) ||
      !t.optional_number("reverse_speed_mps", 0.0, 2.0, s.reverse_speed_mps, error) ||
      !t.optional_integer<int>("random_steps", 0, 100, s.random_steps, error) ||
      !t.optional_number("step_s", 0.05, 30.0, s.step_s, error) ||
      !t.optional_number("random_speed_mps", 0.0, 2.0, s.random_speed_mps, error) ||
      !t.optional_number("random_turn_rad_s", 0.0, 5.0, s.random_turn_rad_s, error) ||
      !t.optional_number("clear_s", 0.0, 30.0, s.clear_s, error) ||
      !t.optional_integer<std::int64_t>("seed", 0, INT64_MAX, seed, error)) {
    return false;
  }
  s.seed = static_cast<std::uint64_t>(seed);
  return true;
}

bool read_hill(const rcs::ConfigTable& t, HillConfig& h, rcs::ConfigError& error) {
  if (!t.check_keys(kHillKeys, error) ||
      !t.optional_number("current_a", 0.1, 200.0, h.current_a, error) ||
      !t.optional_number("pitch_rad", 0.01, 1.0, h.pitch_rad, error) ||
      !t.optional_number("exit_pitch_rad", 0.0, 1.0, h.exit_pitch_rad, error) ||
      !t.optional_number("min_speed_mps", 0.0, 2.0, h.min_speed_mps, error)) {
    return false;
  }
  if (h.exit_pitch_rad > h.pitch_rad) {
    error = t.error_at("exit_pitch_rad", "must not be above pitch_rad (hysteresis)");
    return false;
  }
  return true;
}

bool read_aggressive(const rcs::ConfigTable& t, AggressiveConfig& a, rcs::ConfigError& error) {
  return t.check_keys(kAggressiveKeys, error) &&
         t.optional_number("no_progress_s", 0.5, 600.0, a.no_progress_s, error) &&
         t.optional_number("progress_m", 0.01, 50.0, a.progress_m, error) &&
         t.optional_number("noisy_fraction", 0.0, 1.0, a.noisy_fraction, error) &&
         t.optional_number("burst_s", 0.1, 60.0, a.burst_s, error) &&
         t.optional_number("speed_mps", 0.0, 2.0, a.speed_mps, error) &&
         t.optional_number("turn_gain", 0.0, 10.0, a.turn_gain, error) &&
         t.optional_number("max_turn_rad_s", 0.0, 5.0, a.max_turn_rad_s, error);
}

bool read_corridor(const rcs::ConfigTable& t, CorridorConfig& c, rcs::ConfigError& error) {
  if (!t.check_keys(kCorridorKeys, error) ||
      !t.optional_number("enter_m", 0.0, 5.0, c.enter_m, error) ||
      !t.optional_number("exit_m", 0.0, 5.0, c.exit_m, error) ||
      !t.optional_number("max_speed_mps", 0.05, 2.0, c.max_speed_mps, error)) {
    return false;
  }
  if (c.exit_m < c.enter_m) {
    error = t.error_at("exit_m", "must not be below enter_m (hysteresis)");
    return false;
  }
  return true;
}

template <class T, class Fn>
bool section(const rcs::ConfigTable& root, std::string_view key, T& value, Fn read,
             rcs::ConfigError& error) {
  if (!root.has(key))
    return true;
  rcs::ConfigTable t;
  return root.required_table(key, t, error) && read(t, value, error);
}

bool read_config(const rcs::ConfigTable& root, BehaviourConfig& out, rcs::ConfigError& error) {
  BehaviourConfig c = out;
  if (!root.check_keys(kTopKeys, error) ||
      !section(root, "reverse_from_bumper", c.reverse, read_reverse, error) ||
      !section(root, "slipping", c.slip, read_slip, error) ||
      !section(root, "hill_climb", c.hill, read_hill, error) ||
      !section(root, "aggressive", c.aggressive, read_aggressive, error) ||
      !section(root, "narrow_corridor", c.corridor, read_corridor, error)) {
    return false;
  }
  out = c;
  return true;
}

}  // namespace

bool load_behaviours_config(const std::string& path, BehaviourConfig& out,
                            rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_behaviours_config(std::string_view text, const std::string& source_name,
                             BehaviourConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::planning::behaviours
