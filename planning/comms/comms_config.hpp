// The comms interface's settings from a TOML file (config/comms.toml): drive limits, wheel track
// and the two safety timeouts (BG0, DESIGN.md sections 1 and 5). Start-up only.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "planning/comms/comms_interface.hpp"

namespace traverse::planning::comms {

// The descriptor rows of config/comms.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<CommsConfig>> comms_params();

// Keys left out keep the values `out` already holds (the defaults in CommsConfig). On a mistake
// `out` is untouched and `error` names the file, line and key.
bool load_comms_config(const std::string& path, CommsConfig& out, rcs::ConfigError& error);
bool parse_comms_config(std::string_view text, const std::string& source_name, CommsConfig& out,
                        rcs::ConfigError& error);

}  // namespace traverse::planning::comms
