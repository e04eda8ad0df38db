// The planner's settings from config/planner.toml: the cost table, the heading bias and the taut
// path post-pass (BG2, paper section 5; DESIGN.md section 7). Start-up only.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "planning/cost_table/cost_table.hpp"

namespace traverse::planning::cost_table {

// The descriptor rows of config/planner.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<CostTableConfig>> planner_params();

// Keys left out keep the values `out` already holds (the defaults in CostTableConfig). On a
// mistake `out` is untouched and `error` names the file, line and key.
bool load_planner_config(const std::string& path, CostTableConfig& out, rcs::ConfigError& error);
bool parse_planner_config(std::string_view text, const std::string& source_name,
                          CostTableConfig& out, rcs::ConfigError& error);

}  // namespace traverse::planning::cost_table
