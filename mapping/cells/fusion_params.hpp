// The constants of confidence-based mapping and cost fusion (paper section 4, after Oskard; the
// value-judgement weights W_s of the fused-cost equation). Plain values read on the cycle path;
// loaded at start-up from config/mapping.toml by fusion_config.hpp. See docs/world-model.md.
#pragma once

#include <array>
#include <cstdint>

#include "mapping/cells/map_cell.hpp"

namespace traverse::mapping::cells {

struct SourceParams {
  float weight = 1.0f;         // W_s in the fused cost
  std::uint8_t vote = 40;      // confidence added by an agreeing observation
  std::uint8_t contrary = 20;  // confidence removed by a disagreeing one
  // Appearance, not geometry: where another source has evidence this one may raise the fused
  // cost but never lower it (a green hedge must not look like grass to the planner).
  bool raise_only = false;
  // Counts only where no source without fill_only has evidence: colour extends the map beyond
  // stereo range (paper section 3.1.2) and leaves the cells stereo, contact and the negative-
  // obstacle detector know to them.
  bool fill_only = false;
  // From this confidence on, the source's cost is the least the fused cost can be (0: never).
  // For a detector whose single reports may be false but whose repeated ones are not.
  std::uint8_t floor_confidence = 0;
  // Removed instead of `contrary` when the source believes in an obstacle (cost from
  // kObstacleClassCost) and votes below it (0: `contrary`). A thin obstacle seen edge-on or from
  // the side yields few obstacle points but the ground beside it in the same cell; such views must
  // not wear away what the frontal views saw (fence_gap, docs/world-model.md).
  std::uint8_t obstacle_contrary = 0;
};

struct FusionParams {
  // In Source order: stereo, negative obstacle, colour, terrain learning, contact.
  std::array<SourceParams, kSourceCount> sources = {{
      {1.0f, 40, 20},
      {1.0f, 40, 20},
      {0.5f, 20, 10},
      {1.0f, 30, 15},
      {3.0f, 100, 50},
  }};
  std::uint8_t max_confidence = 200;  // confidences are clamped to [0, max_confidence]
  std::uint8_t min_evidence = 1;      // a source counts in the fusion from this confidence on
  std::uint8_t agree_band = 25;       // costs this close are votes for the same class
  std::uint8_t drive_vote = 60;       // free-confidence gained per footprint pass (contact)
  std::uint8_t elevation_vote = 4;    // elevation confidence gained per height sample

  const SourceParams& of(Source s) const { return sources[index_of(s)]; }
};

}  // namespace traverse::mapping::cells
