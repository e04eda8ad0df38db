#include "planning/mission/supervisor_config.hpp"

namespace traverse::planning::supervisor {

namespace {

constexpr rcs::Param<SupervisorConfig> kStuckParams[] = {
    rcs::param<&SupervisorConfig::stuck_window_s>("window_s", "s", 1.0, 3600.0,
                                                  "no progress over this long fails as stuck"),
    rcs::param<&SupervisorConfig::stuck_min_progress_m>(
        "min_progress_m", "m", 0.0, 100.0, "progress: the distance to the goal fell this much"),
    rcs::param<&SupervisorConfig::stuck_min_travel_m>(
        "min_travel_m", "m", 0.0, 1000.0,
        "or the vehicle moved this far from where the window began; 0: not counted"),
};

// At least one 1 Hz supervisor cycle, or every missed message would count.
constexpr rcs::Param<SupervisorConfig> kHealthParams[] = {
    rcs::param<&SupervisorConfig::gps_stale_s>("gps_stale_s", "s", 0.5, 600.0,
                                               "no GPS fix for longer: continue on local pose"),
    rcs::param<&SupervisorConfig::module_stale_s>("module_stale_s", "s", 1.0, 600.0,
                                                  "no status from a module for longer: stale"),
};

constexpr rcs::Param<SupervisorConfig> kMapParams[] = {
    rcs::param<&SupervisorConfig::clear_maps_at_start>("clear_at_start",
                                                       "forget remembered maps at start"),
    rcs::param<&SupervisorConfig::save_maps_on_failure>(
        "save_on_failure", "save WM2's map (not the route) after a time-out or stuck too"),
};

constexpr rcs::Section<SupervisorConfig> kSupervisorParams[] = {
    rcs::section<SupervisorConfig>("stuck", kStuckParams),
    rcs::section<SupervisorConfig>("health", kHealthParams),
    rcs::section<SupervisorConfig>("maps", kMapParams),
};

}  // namespace

std::span<const rcs::Section<SupervisorConfig>> supervisor_params() {
  return kSupervisorParams;
}

bool load_supervisor_config(const std::string& path, SupervisorConfig& out,
                            rcs::ConfigError& error) {
  return rcs::load_params(path, supervisor_params(), out, error);
}

bool parse_supervisor_config(std::string_view text, const std::string& source_name,
                             SupervisorConfig& out, rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, supervisor_params(), out, error);
}

}  // namespace traverse::planning::supervisor
