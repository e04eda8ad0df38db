#include "planning/follower/follower_config.hpp"

namespace traverse::planning::follower {

namespace {

constexpr std::string_view kTopKeys[] = {"vehicle", "trajectories", "corridor",
                                         "scoring", "speed",        "goal"};
constexpr std::string_view kVehicleKeys[] = {"width_m", "length_m"};
constexpr std::string_view kSetKeys[] = {"curvature_count",    "max_curvature", "speed_count",
                                         "max_speed_mps",      "horizon_s",     "min_length_m",
                                         "turn_in_place_rad_s"};
constexpr std::string_view kScoringKeys[] = {
    "progress_weight", "clearance_weight",   "cost_weight",    "turn_weight",
    "speed_weight",    "clearance_radius_m", "clearance_cost", "reject_unknown",
    "unknown_cost",    "progress_stop_cost"};
constexpr std::string_view kSpeedKeys[] = {"slow_cost_start", "slow_cost_full", "min_speed_factor",
                                           "slow_clearance_m"};
constexpr std::string_view kGoalKeys[] = {"lookahead_m", "turn_threshold_rad", "min_distance_m"};

bool read_set(const rcs::ConfigTable& t, TrajectorySetConfig& c, rcs::ConfigError& error) {
  TrajectorySetConfig s = c;
  if (!t.check_keys(kSetKeys, error) ||
      !t.optional_integer<int>("curvature_count", 1, 95, s.curvature_count, error) ||
      !t.optional_number("max_curvature", 0.0, 20.0, s.max_curvature, error) ||
      !t.optional_integer<int>("speed_count", 1, 8, s.speed_count, error) ||
      !t.optional_number("max_speed_mps", 0.05, 5.0, s.max_speed_mps, error) ||
      !t.optional_number("horizon_s", 0.1, 20.0, s.horizon_s, error) ||
      !t.optional_number("min_length_m", 0.1, 20.0, s.min_length_m, error) ||
      !t.optional_number("turn_in_place_rad_s", 0.0, 5.0, s.turn_in_place_rad_s, error)) {
    return false;
  }
  // Odd, so that straight ahead is one of them.
  if (s.curvature_count % 2 == 0) {
    error = t.error_at("curvature_count", "must be odd (straight ahead is the middle one)");
    return false;
  }
  if (trajectory_count(s) > kMaxTrajectories) {
    error = t.error_at("speed_count", "curvature_count x speed_count (+2 turns in place) exceeds " +
                                          std::to_string(kMaxTrajectories) + " trajectories");
    return false;
  }
  c = s;
  return true;
}

bool read_scoring(const rcs::ConfigTable& t, ScoringConfig& s, rcs::ConfigError& error) {
  return t.check_keys(kScoringKeys, error) &&
         t.optional_number("progress_weight", 0.0, 100.0, s.progress_weight, error) &&
         t.optional_number("clearance_weight", 0.0, 100.0, s.clearance_weight, error) &&
         t.optional_number("cost_weight", 0.0, 100.0, s.cost_weight, error) &&
         t.optional_number("turn_weight", 0.0, 100.0, s.turn_weight, error) &&
         t.optional_number("speed_weight", 0.0, 100.0, s.speed_weight, error) &&
         t.optional_number("clearance_radius_m", 0.0, 5.0, s.clearance_radius_m, error) &&
         t.optional_integer<mapping::Cost>("clearance_cost", 1, mapping::kCostLethal,
                                           s.clearance_cost, error) &&
         t.optional_bool("reject_unknown", s.reject_unknown, error) &&
         t.optional_number("unknown_cost", 0.0, mapping::kCostMaxTraversable, s.unknown_cost,
                           error) &&
         t.optional_integer<mapping::Cost>("progress_stop_cost", 0, mapping::kCostMaxTraversable,
                                           s.progress_stop_cost, error);
}

// `clearance_radius_m` is [scoring]'s, read before: the clearance is measured no further.
bool read_speed(const rcs::ConfigTable& t, SpeedConfig& s, double clearance_radius_m,
                rcs::ConfigError& error) {
  if (!t.check_keys(kSpeedKeys, error) ||
      !t.optional_number("slow_cost_start", 0.0, 250.0, s.slow_cost_start, error) ||
      !t.optional_number("slow_cost_full", 0.0, 250.0, s.slow_cost_full, error) ||
      !t.optional_number("min_speed_factor", 0.0, 1.0, s.min_speed_factor, error) ||
      !t.optional_number("slow_clearance_m", 0.0, 5.0, s.slow_clearance_m, error)) {
    return false;
  }
  if (s.slow_cost_full <= s.slow_cost_start) {
    error = t.error_at("slow_cost_full", "must be above slow_cost_start");
    return false;
  }
  if (s.slow_clearance_m > clearance_radius_m) {
    error = t.error_at("slow_clearance_m",
                       "must not be above [scoring] clearance_radius_m (gaps are measured no "
                       "further, so every arc would be slowed)");
    return false;
  }
  return true;
}

bool read_config(const rcs::ConfigTable& root, FollowerConfig& out, rcs::ConfigError& error) {
  FollowerConfig c = out;
  rcs::ConfigTable t;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("vehicle") &&
      (!root.required_table("vehicle", t, error) || !t.check_keys(kVehicleKeys, error) ||
       !t.optional_number("width_m", 0.1, 3.0, c.vehicle.width_m, error) ||
       !t.optional_number("length_m", 0.1, 5.0, c.vehicle.length_m, error))) {
    return false;
  }
  if (root.has("trajectories") &&
      (!root.required_table("trajectories", t, error) || !read_set(t, c.normal, error))) {
    return false;
  }
  if (root.has("corridor") &&
      (!root.required_table("corridor", t, error) || !read_set(t, c.corridor, error))) {
    return false;
  }
  if (root.has("scoring") &&
      (!root.required_table("scoring", t, error) || !read_scoring(t, c.scoring, error))) {
    return false;
  }
  if (root.has("speed") && (!root.required_table("speed", t, error) ||
                            !read_speed(t, c.speed, c.scoring.clearance_radius_m, error))) {
    return false;
  }
  if (root.has("goal") &&
      (!root.required_table("goal", t, error) || !t.check_keys(kGoalKeys, error) ||
       !t.optional_number("lookahead_m", 0.5, 40.0, c.goal.lookahead_m, error) ||
       !t.optional_number("turn_threshold_rad", 0.05, 3.2, c.goal.turn_threshold_rad, error) ||
       !t.optional_number("min_distance_m", 0.0, 20.0, c.goal.min_distance_m, error))) {
    return false;
  }
  out = c;
  return true;
}

}  // namespace

bool load_follower_config(const std::string& path, FollowerConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_follower_config(std::string_view text, const std::string& source_name,
                           FollowerConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::planning::follower
