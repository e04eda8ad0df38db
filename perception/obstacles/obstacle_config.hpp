// The SP1 obstacle detection config file, config/obstacles.toml (paper section 3.1.1; DESIGN.md
// sections 1 and 3): the labeler's thresholds, the negative-obstacle ground map and the cost cells.
// Start-up code only; mistakes come back as file:line:column: key errors (docs/obstacles.md).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "perception/obstacles/cost_cells.hpp"
#include "perception/obstacles/negative_obstacles.hpp"
#include "perception/obstacles/obstacle_labeler.hpp"

namespace traverse::perception {

struct ObstacleConfig {
  ObstacleParams labeler;
  NegativeObstacleParams negative;
  CostCellParams cells;
};

// The descriptor rows of config/obstacles.toml (docs/config.md).
std::span<const rcs::Section<ObstacleConfig>> obstacle_params();

// On failure `out` is unchanged.
bool load_obstacle_config(const std::string& path, ObstacleConfig& out, rcs::ConfigError& error);
bool parse_obstacle_config(std::string_view text, const std::string& source_name,
                           ObstacleConfig& out, rcs::ConfigError& error);

}  // namespace traverse::perception
