// Confidence-based mapping and cost fusion for one map cell (paper section 4, after Oskard;
// DESIGN.md section 6). Cycle path: no allocation, no exceptions. See docs/world-model.md.
//
// Per source, an observation is a vote for a cost class. A vote that agrees with what the source
// already believes (costs within agree_band) adds `vote` to its confidence and pulls the cost
// towards the new value, weighted by confidence (temporal fusion). A contrary vote removes
// `contrary`; when the old belief is left less sure than the new vote, the new class wins and
// replaces it (the label with the highest confidence wins). Confidences stay in [0, max].
//
// The fused cost is the weighted mean of the sources that have evidence, with the weights W_s
// renormalised over those sources, clamped to 0..250; no evidence leaves kCostUnknown, and a lethal
// contact (bumper) vote makes the cell lethal. A source with a floor_confidence that its evidence
// reaches sets the least fused cost: its cost (a ditch seen again and again is not averaged away
// by the ground at its edge).
#pragma once

#include <cstdint>

#include "mapping/cells/fusion_params.hpp"
#include "mapping/cells/map_cell.hpp"

namespace traverse::mapping::cells {

// One vote of `cost` (0..250 or kCostLethal) into a source's evidence.
void observe(SourceEvidence& evidence, Cost cost, std::uint8_t vote, std::uint8_t contrary,
             const FusionParams& params);

// An observation of `cost` by `source`, with that source's vote and contrary constants. Costs
// 251..254 carry no evidence and are refused (false); only contact may say lethal, the others'
// lethal is their worst traversable cost.
bool observe(MapCell& cell, Source source, Cost cost, const FusionParams& params);

// `source` looked at the cell and no longer sees what it reported: its confidence drops by its
// `contrary`, and at 0 its evidence is gone (a detector of hazards, such as the negative-obstacle
// one, takes back a false alarm this way without voting that the cell is free). False for an
// unknown source.
bool withdraw(MapCell& cell, Source source, const FusionParams& params);

// The vehicle's footprint covered this cell: a free vote for contact (learning by experience).
void driven_over(MapCell& cell, const FusionParams& params);

// A height sample of a point labelled ground or obstacle.
void add_height(MapCell& cell, float z, bool obstacle, const FusionParams& params);

// The fused cost of a cell from its per-source evidence (does not store it).
Cost fuse_cell(const MapCell& cell, const FusionParams& params);

}  // namespace traverse::mapping::cells
