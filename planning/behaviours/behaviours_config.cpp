#include "planning/behaviours/behaviours_config.hpp"

#include <cstdint>

namespace traverse::planning::behaviours {

namespace {

constexpr rcs::Param<ReverseConfig> kReverseParams[] = {
    rcs::param<&ReverseConfig::speed_mps>("speed_mps", "m/s", 0.05, 2.0, "backing-up speed"),
    rcs::param<&ReverseConfig::distance_m>("distance_m", "m", 0.05, 5.0,
                                           "back up this far, measured by ground speed"),
    rcs::param<&ReverseConfig::timeout_s>("timeout_s", "s", 0.1, 30.0,
                                          "or stop trying after this long"),
    rcs::param<&ReverseConfig::wedged_s>(
        "wedged_s", "s", 0.0, 30.0,
        "wheels still this long while backing: the next escape move; 0: straight only"),
    rcs::param<&ReverseConfig::escape_turn_rad_s>("escape_turn_rad_s", "rad/s", 0.0, 3.0,
                                                  "turn rate of the escape moves"),
};

constexpr rcs::Param<SlipConfig> kSlipParams[] = {
    rcs::param<&SlipConfig::mismatch_mps>("mismatch_mps", "m/s", 0.01, 5.0,
                                          "|mean wheel speed| - |ground speed| above this is slip"),
    rcs::param<&SlipConfig::min_wheel_mps>("min_wheel_mps", "m/s", 0.0, 5.0,
                                           "only when the wheels turn at least this fast"),
    rcs::param<&SlipConfig::current_a>("current_a", "A", 0.1, 200.0,
                                       "mean motor current above this, not on a hill, also counts"),
    rcs::param<&SlipConfig::detect_s>("detect_s", "s", 0.0, 30.0,
                                      "the condition must last this long"),
    rcs::param<&SlipConfig::reverse_s>("reverse_s", "s", 0.0, 30.0, "first back up for this long"),
    rcs::param<&SlipConfig::reverse_speed_mps>("reverse_speed_mps", "m/s", 0.0, 2.0,
                                               "at this speed"),
    rcs::param<&SlipConfig::random_steps>("random_steps", "", 0, 100,
                                          "then this many random commands"),
    rcs::param<&SlipConfig::step_s>("step_s", "s", 0.05, 30.0, "each held this long"),
    rcs::param<&SlipConfig::random_speed_mps>("random_speed_mps", "m/s", 0.0, 2.0,
                                              "speeds drawn from [-this, this]"),
    rcs::param<&SlipConfig::random_turn_rad_s>("random_turn_rad_s", "rad/s", 0.0, 5.0,
                                               "turn rates drawn from [-this, this]"),
    rcs::param<&SlipConfig::clear_s>("clear_s", "s", 0.0, 30.0,
                                     "moving without slip this long ends it early"),
    // TOML integers are signed 64-bit: the seed is taken as a non-negative one.
    rcs::param<&SlipConfig::seed>("seed", "", 0, INT64_MAX,
                                  "the generator's fixed seed: runs repeat exactly"),
};

constexpr rcs::Param<HillConfig> kHillParams[] = {
    rcs::param<&HillConfig::current_a>("current_a", "A", 0.1, 200.0,
                                       "mean motor current at least this..."),
    rcs::param<&HillConfig::pitch_rad>("pitch_rad", "rad", 0.01, 1.0,
                                       "...and nose up at least this: a hill"),
    rcs::param<&HillConfig::exit_pitch_rad>("exit_pitch_rad", "rad", 0.0, 1.0,
                                            "the climb ends below this pitch"),
    rcs::param<&HillConfig::min_speed_mps>("min_speed_mps", "m/s", 0.0, 2.0,
                                           "never slower than this on the hill"),
};

constexpr rcs::Param<AggressiveConfig> kAggressiveParams[] = {
    rcs::param<&AggressiveConfig::no_progress_s>("no_progress_s", "s", 0.5, 600.0,
                                                 "no progress toward the goal for this long..."),
    rcs::param<&AggressiveConfig::progress_m>(
        "progress_m", "m", 0.01, 50.0, "(progress: the distance to the goal fell this much)"),
    rcs::param<&AggressiveConfig::noisy_fraction>(
        "noisy_fraction", "", 0.0, 1.0, "...while the follower rejects this fraction of its arcs"),
    rcs::param<&AggressiveConfig::burst_s>("burst_s", "s", 0.1, 60.0, "length of one burst"),
    rcs::param<&AggressiveConfig::speed_mps>("speed_mps", "m/s", 0.0, 2.0, "burst speed"),
    rcs::param<&AggressiveConfig::turn_gain>("turn_gain", "1/s", 0.0, 10.0,
                                             "rad/s per rad of bearing to the goal"),
    rcs::param<&AggressiveConfig::max_turn_rad_s>("max_turn_rad_s", "rad/s", 0.0, 5.0,
                                                  "burst turn rate cap"),
};

constexpr rcs::Param<CorridorConfig> kCorridorParams[] = {
    rcs::param<&CorridorConfig::enter_m>("enter_m", "m", 0.0, 5.0,
                                         "obstacles nearer than this on both sides enter it"),
    rcs::param<&CorridorConfig::exit_m>("exit_m", "m", 0.0, 5.0,
                                        "either side wider than this leaves it"),
    rcs::param<&CorridorConfig::max_speed_mps>(
        "max_speed_mps", "m/s", 0.05, 2.0, "speed cap, with the follower's corridor trajectories"),
};

bool check_hill(const HillConfig& h, const BehaviourConfig&, const rcs::ConfigTable& t,
                rcs::ConfigError& error) {
  if (h.exit_pitch_rad > h.pitch_rad) {
    error = t.error_at("exit_pitch_rad", "must not be above pitch_rad (hysteresis)");
    return false;
  }
  return true;
}

bool check_corridor(const CorridorConfig& c, const BehaviourConfig&, const rcs::ConfigTable& t,
                    rcs::ConfigError& error) {
  if (c.exit_m < c.enter_m) {
    error = t.error_at("exit_m", "must not be below enter_m (hysteresis)");
    return false;
  }
  return true;
}

constexpr rcs::Section<BehaviourConfig> kBehaviourParams[] = {
    rcs::section<&BehaviourConfig::reverse>("reverse_from_bumper", kReverseParams),
    rcs::section<&BehaviourConfig::slip>("slipping", kSlipParams),
    rcs::section<&BehaviourConfig::hill, check_hill>("hill_climb", kHillParams),
    rcs::section<&BehaviourConfig::aggressive>("aggressive", kAggressiveParams),
    rcs::section<&BehaviourConfig::corridor, check_corridor>("narrow_corridor", kCorridorParams),
};

}  // namespace

std::span<const rcs::Section<BehaviourConfig>> behaviours_params() {
  return kBehaviourParams;
}

bool load_behaviours_config(const std::string& path, BehaviourConfig& out,
                            rcs::ConfigError& error) {
  return rcs::load_params(path, behaviours_params(), out, error);
}

bool parse_behaviours_config(std::string_view text, const std::string& source_name,
                             BehaviourConfig& out, rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, behaviours_params(), out, error);
}

}  // namespace traverse::planning::behaviours
