// The map cell of WM1 and WM2 (paper section 4; DESIGN.md section 6): cost and confidence kept
// separately for each input source, elevation statistics for ground and obstacle points, and the
// fused cost that the planner and follower read. Kept small: 200x200 cells per map.
#pragma once

#include <array>
#include <cstdint>

#include "mapping/cells/height_stats.hpp"
#include "mapping/cost/cost.hpp"

namespace traverse::mapping::cells {

// The sources a cell keeps apart. kContact carries both bumper hits (lethal) and the vehicle's own
// footprint (free: learning by experience).
enum class Source : std::uint8_t {
  kStereo,
  kNegativeObstacle,
  kColour,
  kTerrainLearning,
  kContact
};
inline constexpr int kSourceCount = 5;

constexpr int index_of(Source s) {
  return static_cast<int>(s);
}

// One source's belief about a cell: the cost it reports and how sure it is (0 = no evidence).
struct SourceEvidence {
  Cost cost = kCostUnknown;
  std::uint8_t confidence = 0;
};

struct MapCell {
  HeightStats ground;    // heights of points labelled GROUND
  HeightStats obstacle;  // heights of points labelled OBSTACLE
  std::array<SourceEvidence, kSourceCount> sources{};
  std::uint8_t elevation_confidence = 0;  // the "goodness" of the elevation data
  Cost fused = kCostUnknown;

  const SourceEvidence& evidence(Source s) const { return sources[index_of(s)]; }
  SourceEvidence& evidence(Source s) { return sources[index_of(s)]; }
};

// 2 x 20 bytes of statistics + 5 x 2 of evidence + 2: 52 bytes, 2.1 MB for a 200x200 map.
static_assert(sizeof(HeightStats) == 20);
static_assert(sizeof(MapCell) == 52, "MapCell grew: check the map memory budget");

}  // namespace traverse::mapping::cells
