#include "planning/cost_table/planner_config.hpp"

namespace traverse::planning::cost_table {

namespace {

// Below 1 the whole traversable range would span more than 250x, drowning distance entirely.
constexpr rcs::Param<CostTableConfig> kTableParams[] = {
    rcs::param<&CostTableConfig::cost_scale>("cost_scale", "cost", 1.0, 10'000.0,
                                             "step multiplier = 1 + cost / cost_scale"),
    rcs::param<&CostTableConfig::unknown_cost>("unknown_cost", "cost", 0,
                                               mapping::kCostMaxTraversable,
                                               "unknown cells are planned as this cost"),
    rcs::param<&CostTableConfig::blocked_cost>(
        "blocked_cost", "cost", 1, mapping::kCostMaxTraversable + 1,
        "costs at or above this are blocked like lethal ones; 251: none"),
    rcs::param<&CostTableConfig::near_blocked_cost>(
        "near_blocked_cost", "cost", 0, mapping::kCostMaxTraversable,
        "a passable cell next to a blocked one costs at least this; 0: off"),
    rcs::param<&CostTableConfig::unblock_if_no_path>(
        "unblock_if_no_path", "no path: plan again with only lethal cells blocked"),
};

constexpr rcs::Param<CostTableConfig> kBiasParams[] = {
    rcs::param<&CostTableConfig::bias_radius_cells>(
        "radius_cells", "cells", 0, 100, "window around the vehicle; 0 turns the bias off"),
    rcs::param<&CostTableConfig::ahead_half_angle_deg>("ahead_half_angle_deg", "deg", 0.0, 90.0,
                                                       "cells within this angle of the heading..."),
    rcs::param<&CostTableConfig::ahead_scale>("ahead_scale", "", 0.1, 1.0,
                                              "...cost this much less"),
    rcs::param<&CostTableConfig::behind_half_angle_deg>(
        "behind_half_angle_deg", "deg", 0.0, 90.0, "cells within this angle of straight behind..."),
    rcs::param<&CostTableConfig::behind_scale>("behind_scale", "", 1.0, 10.0,
                                               "...cost this much more"),
};

constexpr rcs::Param<CostTableConfig> kPathParams[] = {
    rcs::param<&CostTableConfig::taut_path>(
        "taut", "pull the A* path taut: straight wherever that costs no more"),
};

constexpr rcs::Section<CostTableConfig> kPlannerParams[] = {
    rcs::section<CostTableConfig>("cost_table", kTableParams),
    rcs::section<CostTableConfig>("heading_bias", kBiasParams),
    rcs::section<CostTableConfig>("path", kPathParams),
};

}  // namespace

std::span<const rcs::Section<CostTableConfig>> planner_params() {
  return kPlannerParams;
}

bool load_planner_config(const std::string& path, CostTableConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, planner_params(), out, error);
}

bool parse_planner_config(std::string_view text, const std::string& source_name,
                          CostTableConfig& out, rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, planner_params(), out, error);
}

}  // namespace traverse::planning::cost_table
