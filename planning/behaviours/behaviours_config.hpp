// The behaviour table's thresholds from config/behaviours.toml (BG1 behaviours, paper section 5;
// DESIGN.md section 7). Start-up only.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "planning/behaviours/behaviour_table.hpp"

namespace traverse::planning::behaviours {

// The descriptor rows of config/behaviours.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<BehaviourConfig>> behaviours_params();

// Keys left out keep the values `out` already holds (the defaults in BehaviourConfig). On a
// mistake `out` is untouched and `error` names the file, line and key.
bool load_behaviours_config(const std::string& path, BehaviourConfig& out, rcs::ConfigError& error);
bool parse_behaviours_config(std::string_view text, const std::string& source_name,
                             BehaviourConfig& out, rcs::ConfigError& error);

}  // namespace traverse::planning::behaviours
