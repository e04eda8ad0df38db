// The follower's settings from config/follower.toml: vehicle footprint, the two trajectory sets,
// scoring weights, slowing on poor ground and the goal selection (BG1, DESIGN.md section 7).
// Start-up only.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "planning/follower/follower.hpp"

namespace traverse::planning::follower {

// The descriptor rows of config/follower.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<FollowerConfig>> follower_params();

// Keys left out keep the values `out` already holds. On a mistake `out` is untouched and `error`
// names the file, line and key. Trajectory sets that would not fit kMaxTrajectories are errors.
bool load_follower_config(const std::string& path, FollowerConfig& out, rcs::ConfigError& error);
bool parse_follower_config(std::string_view text, const std::string& source_name,
                           FollowerConfig& out, rcs::ConfigError& error);

}  // namespace traverse::planning::follower
