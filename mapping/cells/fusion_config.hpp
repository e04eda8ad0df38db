// The fusion constants from a TOML file (config/mapping.toml): per-source weights W_s and
// confidence votes, the confidence limits, the learning-by-experience vote and the elevation vote
// (paper section 4; DESIGN.md section 6). Start-up only. Keys: docs/config.md (how they are used:
// docs/world-model.md).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "mapping/cells/fusion_params.hpp"

namespace traverse::mapping::cells {

// The names of the [sources.<name>] tables, in Source order.
inline constexpr std::string_view kSourceNames[kSourceCount] = {
    "stereo", "negative_obstacle", "colour", "terrain_learning", "contact"};

// The descriptor rows of config/mapping.toml (docs/config.md shows them as a table); the
// [sources.<name>] tables are one section, one row table for each source.
std::span<const rcs::Section<FusionParams>> fusion_params();

// Keys left out keep the values `out` already holds (the defaults in FusionParams). On a mistake
// `out` is untouched and `error` names the file, line and key.
bool load_fusion_config(const std::string& path, FusionParams& out, rcs::ConfigError& error);
bool parse_fusion_config(std::string_view text, const std::string& source_name, FusionParams& out,
                         rcs::ConfigError& error);

}  // namespace traverse::mapping::cells
