// The settings of the WM1 and WM2 nodes from a TOML file (config/world_model.toml): the vehicle
// footprint for learning by experience, how many batches a node takes per input per cycle, which
// heights count as obstacle heights, and WM2's remembered-map files and how strongly a remembered
// cell is believed (paper section 4; DESIGN.md sections 1 and 6). Start-up only. Keys:
// docs/config.md; their use: docs/world-model.md, "WM1 and WM2 nodes".
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "mapping/cells/map_update.hpp"
#include "mapping/cost/cost.hpp"

namespace traverse::mapping::wm {

// Shared by WM1 and WM2.
struct WmCommonConfig {
  cells::Footprint footprint;
  // Batches taken from each bound input per cycle; the rest wait for the next cycle (bounded
  // time: a flooding producer cannot hold the cycle).
  int max_batches_per_input = 8;
  // A measured height (height_m != 0, evidence > 0) of a cell whose cost is at least this is an
  // obstacle height; below it a ground height.
  Cost height_obstacle_cost = 128;
  // Replaces config/mapping.toml's stereo obstacle_contrary for this node when above 0, so that
  // WM2's coarse cells can keep an obstacle that edge-on views no longer show while WM1 follows
  // stereo as it is (measured and off as shipped: docs/world-model.md).
  std::uint8_t stereo_obstacle_contrary = 0;
};

// `fusion` with `node`'s override applied.
cells::FusionParams fusion_for(const WmCommonConfig& node, const cells::FusionParams& fusion);

struct Wm2Config {
  // Where the remembered map is loaded from at the first valid global pose and saved to on
  // kSaveMap. Empty: no remembered map (nothing loaded, saving refused).
  std::string map_file;
  // Loaded instead when map_file cannot be loaded (a map given with a course). Empty: none.
  std::string a_priori_map;
  // A remembered confidence enters the cell scaled by this (0..1], so fresh observations soon
  // outweigh an old map.
  double prior_confidence_scale = 0.5;
  // While running, the map memory (with the window's cells) goes to map_file + ".checkpoint" this
  // often, written by the background saver, so a controller that is killed loses at most this much
  // of what it learnt; the board hands the same period to the BG2 planner for its route. The
  // checkpoint is a separate file because a failed run's map or route must not replace the last
  // good one (docs/map-memory.md, "Checkpoints"). 0: no checkpoints.
  double checkpoint_period_s = 30.0;
};

struct WorldModelConfig {
  WmCommonConfig wm1;
  WmCommonConfig wm2;
  Wm2Config memory;
};

// The descriptor rows of config/world_model.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<WorldModelConfig>> world_model_params();

// Keys left out keep the values `out` already holds. On a mistake `out` is untouched and `error`
// names the file, line and key. Relative map paths are kept as written (relative to the working
// directory of the program).
bool load_world_model_config(const std::string& path, WorldModelConfig& out,
                             rcs::ConfigError& error);
bool parse_world_model_config(std::string_view text, const std::string& source_name,
                              WorldModelConfig& out, rcs::ConfigError& error);

}  // namespace traverse::mapping::wm
