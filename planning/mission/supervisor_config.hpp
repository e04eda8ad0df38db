// The BG2 supervisor's settings from config/supervisor.toml: stuck detection, staleness limits
// and the map policy (DESIGN.md sections 1 and 7). Start-up only.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "planning/mission/mission_supervisor.hpp"

namespace traverse::planning::supervisor {

// The descriptor rows of config/supervisor.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<SupervisorConfig>> supervisor_params();

// Keys left out keep the values `out` already holds. On a mistake `out` is untouched and `error`
// names the file, line and key.
bool load_supervisor_config(const std::string& path, SupervisorConfig& out,
                            rcs::ConfigError& error);
bool parse_supervisor_config(std::string_view text, const std::string& source_name,
                             SupervisorConfig& out, rcs::ConfigError& error);

}  // namespace traverse::planning::supervisor
