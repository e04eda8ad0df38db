#include "planning/follower/follower_config.hpp"

namespace traverse::planning::follower {

namespace {

constexpr rcs::Param<VehicleShape> kVehicleParams[] = {
    rcs::param<&VehicleShape::width_m>("width_m", "m", 0.1, 3.0,
                                       "footprint width swept along each trajectory"),
    rcs::param<&VehicleShape::length_m>("length_m", "m", 0.1, 5.0,
                                        "footprint length; the pose is its centre"),
};

// One row table for both trajectory sets, [trajectories] and [corridor].
constexpr rcs::Param<TrajectorySetConfig> kSetParams[] = {
    rcs::param<&TrajectorySetConfig::curvature_count>(
        "curvature_count", "", 1, 95, "arcs over [-max, max], finer near straight; odd"),
    rcs::param<&TrajectorySetConfig::max_curvature>("max_curvature", "1/m", 0.0, 20.0,
                                                    "sharpest arc"),
    rcs::param<&TrajectorySetConfig::speed_count>("speed_count", "", 1, 8, "speeds max/n ... max"),
    rcs::param<&TrajectorySetConfig::max_speed_mps>("max_speed_mps", "m/s", 0.05, 5.0,
                                                    "fastest arc"),
    rcs::param<&TrajectorySetConfig::horizon_s>("horizon_s", "s", 0.1, 20.0,
                                                "arcs are checked this long at their speed..."),
    rcs::param<&TrajectorySetConfig::min_length_m>("min_length_m", "m", 0.1, 20.0,
                                                   "...but never shorter than this"),
    rcs::param<&TrajectorySetConfig::turn_in_place_rad_s>("turn_in_place_rad_s", "rad/s", 0.0, 5.0,
                                                          "the two turns in place; 0 drops them"),
};

constexpr rcs::Param<ScoringConfig> kScoringParams[] = {
    rcs::param<&ScoringConfig::progress_weight>("progress_weight", "", 0.0, 100.0,
                                                "per metre closer to the goal point"),
    rcs::param<&ScoringConfig::clearance_weight>("clearance_weight", "", 0.0, 100.0,
                                                 "x (radius - gap) / radius"),
    rcs::param<&ScoringConfig::cost_weight>("cost_weight", "", 0.0, 100.0,
                                            "x mean footprint cost / 250"),
    rcs::param<&ScoringConfig::turn_weight>("turn_weight", "", 0.0, 100.0, "per rad/s of turning"),
    rcs::param<&ScoringConfig::speed_weight>("speed_weight", "", 0.0, 100.0, "x speed / max speed"),
    rcs::param<&ScoringConfig::clearance_radius_m>("clearance_radius_m", "m", 0.0, 5.0,
                                                   "gaps wider than this cost nothing"),
    rcs::param<&ScoringConfig::clearance_cost>("clearance_cost", "cost", 1, mapping::kCostLethal,
                                               "cells at or above this are obstacles for "
                                               "clearance"),
    rcs::param<&ScoringConfig::reject_unknown>(
        "reject_unknown", "unknown ground under the footprint rejects the arc"),
    rcs::param<&ScoringConfig::unknown_cost>("unknown_cost", "cost", 0.0,
                                             mapping::kCostMaxTraversable,
                                             "otherwise unknown ground is priced as this cost"),
    rcs::param<&ScoringConfig::progress_stop_cost>(
        "progress_stop_cost", "cost", 0, mapping::kCostMaxTraversable,
        "progress counts only up to the first pose over a cell this costly; 0: off"),
};

constexpr rcs::Param<SpeedConfig> kSpeedParams[] = {
    rcs::param<&SpeedConfig::slow_cost_start>("slow_cost_start", "cost", 0.0, 250.0,
                                              "mean footprint cost where slowing starts"),
    rcs::param<&SpeedConfig::slow_cost_full>("slow_cost_full", "cost", 0.0, 250.0,
                                             "and where it reaches min_speed_factor"),
    rcs::param<&SpeedConfig::min_speed_factor>("min_speed_factor", "", 0.0, 1.0,
                                               "slowest fraction of the arc's speed"),
    rcs::param<&SpeedConfig::slow_clearance_m>(
        "slow_clearance_m", "m", 0.0, 5.0,
        "an arc passing nearer an obstacle than this slows too; 0: off"),
};

constexpr rcs::Param<GoalConfig> kGoalParams[] = {
    rcs::param<&GoalConfig::lookahead_m>("lookahead_m", "m", 0.5, 40.0,
                                         "the goal point is never further than this"),
    rcs::param<&GoalConfig::turn_threshold_rad>("turn_threshold_rad", "rad", 0.05, 3.2,
                                                "heading change that makes a major turn"),
    rcs::param<&GoalConfig::min_distance_m>("min_distance_m", "m", 0.0, 20.0,
                                            "turns nearer than this do not count"),
};

constexpr rcs::Param<PerceptionConfig> kPerceptionParams[] = {
    rcs::param<&PerceptionConfig::max_pair_age_s>(
        "max_pair_age_s", "s", 0.0, 10.0,
        "no fresh stereo pair from either eye for longer: slow to a stop; 0: off"),
};

bool check_set(const TrajectorySetConfig& s, const FollowerConfig&, const rcs::ConfigTable& t,
               rcs::ConfigError& error) {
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
  return true;
}

// [scoring] is read before: the clearance is measured no further than its clearance_radius_m.
bool check_speed(const SpeedConfig& s, const FollowerConfig& c, const rcs::ConfigTable& t,
                 rcs::ConfigError& error) {
  if (s.slow_cost_full <= s.slow_cost_start) {
    error = t.error_at("slow_cost_full", "must be above slow_cost_start");
    return false;
  }
  if (s.slow_clearance_m > c.scoring.clearance_radius_m) {
    error = t.error_at("slow_clearance_m",
                       "must not be above [scoring] clearance_radius_m (gaps are measured no "
                       "further, so every arc would be slowed)");
    return false;
  }
  return true;
}

constexpr rcs::Section<FollowerConfig> kFollowerParams[] = {
    rcs::section<&FollowerConfig::vehicle>("vehicle", kVehicleParams),
    rcs::section<&FollowerConfig::normal, check_set>("trajectories", kSetParams),
    rcs::section<&FollowerConfig::corridor, check_set>("corridor", kSetParams),
    rcs::section<&FollowerConfig::scoring>("scoring", kScoringParams),
    rcs::section<&FollowerConfig::speed, check_speed>("speed", kSpeedParams),
    rcs::section<&FollowerConfig::goal>("goal", kGoalParams),
    rcs::section<&FollowerConfig::perception>("perception", kPerceptionParams),
};

}  // namespace

std::span<const rcs::Section<FollowerConfig>> follower_params() {
  return kFollowerParams;
}

bool load_follower_config(const std::string& path, FollowerConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, follower_params(), out, error);
}

bool parse_follower_config(std::string_view text, const std::string& source_name,
                           FollowerConfig& out, rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, follower_params(), out, error);
}

}  // namespace traverse::planning::follower
