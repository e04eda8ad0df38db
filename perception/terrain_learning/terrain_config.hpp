// The SP2 terrain-learning config file, config/terrain_learning.toml (paper section 3.2;
// docs/terrain-learning.md). Every key is optional. Start-up code only; mistakes come back as
// file:line:column: key errors.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "perception/terrain_learning/terrain_learner.hpp"

namespace traverse::perception {

struct TerrainConfig {
  bool enabled = true;  // false: the controller runs without SP2
  TerrainLearnerParams params;
};

// The descriptor rows of config/terrain_learning.toml (docs/config.md).
std::span<const rcs::Section<TerrainConfig>> terrain_params();

// Angles are in degrees in the file. On failure `out` is unchanged.
bool load_terrain_config(const std::string& path, TerrainConfig& out, rcs::ConfigError& error);
bool parse_terrain_config(std::string_view text, const std::string& source_name, TerrainConfig& out,
                          rcs::ConfigError& error);

}  // namespace traverse::perception
