// Messages of world modelling (DESIGN.md sections 1 and 6; paper section 4): cost cells from the
// sensory-processing modules to WM1 and WM2, the local grid WM1 gives the follower, and the
// enumerated terrain grid WM2 gives the planner. Grids are north-up rasters with the orientation
// of mapping/grid/grid_view.hpp (x east, y north, row 0 south, row-major).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

// The source of evidence in a cost cell; the same order as mapping's per-source layers.
enum class CostSource : std::uint8_t {
  kStereo = 0,
  kNegativeObstacle = 1,
  kColour = 2,
  kTerrainLearning = 3,
  kContact = 4,
};

enum class MapFrame : std::uint8_t { kLocal = 0, kGlobal = 1 };

struct CostCell {
  float x_m = 0.0f;  // cell centre, in the batch's frame
  float y_m = 0.0f;
  float height_m = 0.0f;      // mean height of the points in the cell (0 when not measured)
  std::uint8_t cost = 0;      // 0..250, or mapping::kCostLethal
  std::uint8_t evidence = 0;  // points behind the value (saturating), 0 for a clearing vote
  // 1: the source looked and no longer sees what it reported here (the negative-obstacle
  // detector's ground without a drop); takes back confidence instead of voting for `cost`.
  std::uint8_t withdraw = 0;
  std::uint8_t reserved = 0;
};
static_assert(sizeof(CostCell) == 16);

template <>
struct MessageFields<CostCell> {
  static constexpr const char* kName = "CostCell";
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(CostCell, x_m, "m", "cell centre in the batch frame"),
      TRAVERSE_MSG_FIELD(CostCell, y_m, "m", "cell centre in the batch frame"),
      TRAVERSE_MSG_FIELD(CostCell, height_m, "m",
                         "mean height of the points in the cell, 0 when not measured"),
      TRAVERSE_MSG_FIELD(CostCell, cost, "", "0 free .. 250 least traversable, or lethal"),
      TRAVERSE_MSG_FIELD(CostCell, evidence, "count",
                         "points behind the value (saturating), 0 for a clearing vote"),
      TRAVERSE_MSG_FIELD(CostCell, withdraw, "",
                         "1: take back confidence instead of voting for cost"),
      TRAVERSE_MSG_FIELD(CostCell, reserved, "", "zero"),
  };
};
static_assert(layout_complete<CostCell>());

// One module's cells of one cycle (SP1 stereo writes 0.2 m cells; SPc writes contact cells).
struct CostCellBatch {
  static constexpr std::uint16_t kTypeId = 130;
  static constexpr const char* kTypeName = "CostCellBatch";
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence = 0;
  CostSource source = CostSource::kStereo;
  MapFrame frame = MapFrame::kLocal;
  std::uint16_t count = 0;
  std::uint32_t dropped = 0;  // cells that did not fit this batch
  CostCell cells[kCostCellBatchCapacity] = {};
};
static_assert(sizeof(CostCellBatch) == 24 + 16 * kCostCellBatchCapacity);

template <>
struct MessageFields<CostCellBatch> {
  static constexpr const char* kName = CostCellBatch::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(CostCellBatch, stamp_ns, "ns", "cycle of the module that wrote it"),
      TRAVERSE_MSG_FIELD(CostCellBatch, sequence, "", "increments with every batch"),
      TRAVERSE_MSG_FIELD(
          CostCellBatch, source, "",
          "CostSource: 0 stereo, 1 negative obstacle, 2 colour, 3 terrain learning, 4 contact"),
      TRAVERSE_MSG_FIELD(CostCellBatch, frame, "", "MapFrame: 0 local, 1 global"),
      TRAVERSE_MSG_FIELD(CostCellBatch, count, "count", "cells in use at the front of cells"),
      TRAVERSE_MSG_FIELD(CostCellBatch, dropped, "count", "cells that did not fit this batch"),
      TRAVERSE_MSG_FIELD(CostCellBatch, cells, "", "the cost cells"),
  };
};
static_assert(layout_complete<CostCellBatch>());

// WM1's fused costs for the follower, in the local (odometry) frame.
struct LocalCostGrid {
  static constexpr std::uint16_t kTypeId = 131;
  static constexpr const char* kTypeName = "LocalCostGrid";
  std::int64_t stamp_ns = 0;
  std::uint64_t generation = 0;  // increments when the content changes
  double origin_x_m = 0.0;       // western edge of column 0
  double origin_y_m = 0.0;       // southern edge of row 0
  double cell_size_m = 0.2;
  std::uint8_t cells[kLocalGridSize * kLocalGridSize] = {};
};

template <>
struct MessageFields<LocalCostGrid> {
  static constexpr const char* kName = LocalCostGrid::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(LocalCostGrid, stamp_ns, "ns", "cycle of WM1 that wrote it"),
      TRAVERSE_MSG_FIELD(LocalCostGrid, generation, "", "increments when the content changes"),
      TRAVERSE_MSG_FIELD(LocalCostGrid, origin_x_m, "m", "western edge of column 0, local frame"),
      TRAVERSE_MSG_FIELD(LocalCostGrid, origin_y_m, "m", "southern edge of row 0, local frame"),
      TRAVERSE_MSG_FIELD(LocalCostGrid, cell_size_m, "m", "cell side"),
      TRAVERSE_MSG_FIELD(LocalCostGrid, cells, "", "fused cost, 200 x 200 row-major, row 0 south"),
  };
};
static_assert(layout_complete<LocalCostGrid>());

// WM2's enumerated terrain grid for the planner, in the global (UTM) frame, centred on the vehicle.
struct PlannerGrid {
  static constexpr std::uint16_t kTypeId = 132;
  static constexpr const char* kTypeName = "PlannerGrid";
  std::int64_t stamp_ns = 0;
  std::uint64_t generation = 0;
  double origin_x_m = 0.0;  // easting of the western edge of column 0
  double origin_y_m = 0.0;  // northing of the southern edge of row 0
  double cell_size_m = 0.6;
  std::uint8_t utm_zone = 0;
  std::uint8_t north = 1;
  std::uint8_t reserved[6] = {};
  std::uint8_t cells[kPlannerGridSize * kPlannerGridSize] = {};
};

template <>
struct MessageFields<PlannerGrid> {
  static constexpr const char* kName = PlannerGrid::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(PlannerGrid, stamp_ns, "ns", "cycle of WM2 that wrote it"),
      TRAVERSE_MSG_FIELD(PlannerGrid, generation, "", "increments when the content changes"),
      TRAVERSE_MSG_FIELD(PlannerGrid, origin_x_m, "m", "easting of the western edge of column 0"),
      TRAVERSE_MSG_FIELD(PlannerGrid, origin_y_m, "m", "northing of the southern edge of row 0"),
      TRAVERSE_MSG_FIELD(PlannerGrid, cell_size_m, "m", "cell side"),
      TRAVERSE_MSG_FIELD(PlannerGrid, utm_zone, "", "UTM zone 1..60"),
      TRAVERSE_MSG_FIELD(PlannerGrid, north, "", "1 northern hemisphere, 0 southern"),
      TRAVERSE_MSG_FIELD(PlannerGrid, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(PlannerGrid, cells, "",
                         "enumerated terrain, 201 x 201 row-major, row 0 south"),
  };
};
static_assert(layout_complete<PlannerGrid>());

// Which world model a MapLayers message comes from.
enum class MapLevel : std::uint8_t { kWm1 = 1, kWm2 = 2 };

// Layers of MapLayers::cells: the fused cost, then one per source in CostSource order (a source's
// layer is unknown where that source has given no evidence); kMapLayerCount is in capacities.hpp.
constexpr int kMapLayerFused = 0;
constexpr int map_layer_of(CostSource source) {
  return 1 + static_cast<int>(source);
}

// The fused and per-source layers of WM1 or WM2 for the operator display (paper section 6), at a
// low rate: 200 x 200 cells per layer, the orientation of the other grids.
struct MapLayers {
  static constexpr std::uint16_t kTypeId = 133;
  static constexpr const char* kTypeName = "MapLayers";
  std::int64_t stamp_ns = 0;
  std::uint64_t generation = 0;  // increments with every message
  double origin_x_m = 0.0;       // western edge of column 0 (easting for WM2)
  double origin_y_m = 0.0;       // southern edge of row 0 (northing for WM2)
  double cell_size_m = 0.0;
  MapLevel level = MapLevel::kWm1;
  MapFrame frame = MapFrame::kLocal;
  std::uint8_t utm_zone = 0;  // WM2 only
  std::uint8_t north = 1;
  std::uint8_t reserved[4] = {};
  std::uint8_t cells[kMapLayerCount][kLocalGridSize * kLocalGridSize] = {};
};

template <>
struct MessageFields<MapLayers> {
  static constexpr const char* kName = MapLayers::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(MapLayers, stamp_ns, "ns", "cycle of the world model that wrote it"),
      TRAVERSE_MSG_FIELD(MapLayers, generation, "", "increments with every message"),
      TRAVERSE_MSG_FIELD(MapLayers, origin_x_m, "m", "western edge of column 0 (easting for WM2)"),
      TRAVERSE_MSG_FIELD(MapLayers, origin_y_m, "m", "southern edge of row 0 (northing for WM2)"),
      TRAVERSE_MSG_FIELD(MapLayers, cell_size_m, "m", "cell side"),
      TRAVERSE_MSG_FIELD(MapLayers, level, "", "MapLevel: 1 WM1, 2 WM2"),
      TRAVERSE_MSG_FIELD(MapLayers, frame, "", "MapFrame: 0 local, 1 global"),
      TRAVERSE_MSG_FIELD(MapLayers, utm_zone, "", "UTM zone 1..60, WM2 only"),
      TRAVERSE_MSG_FIELD(MapLayers, north, "", "1 northern hemisphere, 0 southern"),
      TRAVERSE_MSG_FIELD(MapLayers, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(MapLayers, cells, "",
                         "6 layers (fused, then one per CostSource) of 200 x 200 row-major cells"),
  };
};
static_assert(layout_complete<MapLayers>());

// What MapLayers leaves out, for the operator (paper section 6; issue 27): per cell the fused
// confidence and the ground elevation of WM1 or WM2, written with each MapLayers message (same
// generation, stamp and origin) on the sibling channel ("wm1.surface" beside "wm1.layers").
constexpr std::int16_t kElevationUnknown = -32768;  // MapSurface::elevation_cm: no ground seen

struct MapSurface {
  static constexpr std::uint16_t kTypeId = 173;
  static constexpr const char* kTypeName = "MapSurface";
  std::int64_t stamp_ns = 0;
  std::uint64_t generation = 0;  // the MapLayers message written with it
  double origin_x_m = 0.0;       // western edge of column 0 (easting for WM2)
  double origin_y_m = 0.0;       // southern edge of row 0 (northing for WM2)
  double cell_size_m = 0.0;
  MapLevel level = MapLevel::kWm1;
  MapFrame frame = MapFrame::kLocal;
  std::uint8_t utm_zone = 0;  // WM2 only
  std::uint8_t north = 1;
  std::uint8_t reserved[4] = {};
  // The firmest evidence in the cell: the highest confidence of any source (0 none .. the fusion
  // parameters' max_confidence, at most 255).
  std::uint8_t confidence[kLocalGridSize * kLocalGridSize] = {};
  // Mean height of the ground points in the cell, centimetres in the map's frame (clamped to
  // +-32767), or kElevationUnknown.
  std::int16_t elevation_cm[kLocalGridSize * kLocalGridSize] = {};
};

template <>
struct MessageFields<MapSurface> {
  static constexpr const char* kName = MapSurface::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(MapSurface, stamp_ns, "ns", "cycle of the world model that wrote it"),
      TRAVERSE_MSG_FIELD(MapSurface, generation, "", "the MapLayers message written with it"),
      TRAVERSE_MSG_FIELD(MapSurface, origin_x_m, "m", "western edge of column 0 (easting for WM2)"),
      TRAVERSE_MSG_FIELD(MapSurface, origin_y_m, "m", "southern edge of row 0 (northing for WM2)"),
      TRAVERSE_MSG_FIELD(MapSurface, cell_size_m, "m", "cell side"),
      TRAVERSE_MSG_FIELD(MapSurface, level, "", "MapLevel: 1 WM1, 2 WM2"),
      TRAVERSE_MSG_FIELD(MapSurface, frame, "", "MapFrame: 0 local, 1 global"),
      TRAVERSE_MSG_FIELD(MapSurface, utm_zone, "", "UTM zone 1..60, WM2 only"),
      TRAVERSE_MSG_FIELD(MapSurface, north, "", "1 northern hemisphere, 0 southern"),
      TRAVERSE_MSG_FIELD(MapSurface, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(MapSurface, confidence, "",
                         "highest source confidence per cell (0 none), 200 x 200 row-major"),
      TRAVERSE_MSG_FIELD(MapSurface, elevation_cm, "cm",
                         "mean ground height per cell, -32768 unknown, 200 x 200 row-major"),
  };
};
static_assert(layout_complete<MapSurface>());

}  // namespace traverse::msg
