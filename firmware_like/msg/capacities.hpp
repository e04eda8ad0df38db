// The fixed capacities that size messages and the pools behind them, all in one place (DESIGN.md
// section 3: "Pool sizes (ground colour models, terrain models, trajectories, waypoints, queue
// lengths) are constants in one place"; paper sections 3 to 5 give the grid sizes). The modules
// name them under their own namespaces (perception::kMaxGroundModels = msg::kMaxGroundModels), so
// a capacity is changed here and nowhere else. Constants internal to one algorithm stay with it.
#pragma once

#include <cstddef>

namespace traverse::msg {

// Messages.
constexpr std::size_t kCostCellBatchCapacity = 2048;  // CostCellBatch::cells
// LabelledPoints::points: 16384 points (384 KiB) hold every labelled point of a 128 x 96 frame
// and of most 256 x 192 frames; larger frames are decimated evenly (stride).
constexpr std::size_t kLabelledPointCapacity = 16384;
constexpr std::size_t kWaypointCapacity = 512;  // WaypointList::points, 0.6 m apart: about 300 m
constexpr int kLocalGridSize = 200;             // WM1: 200 x 200 cells of 0.2 m
constexpr int kPlannerGridSize = 201;  // WM2's enumerated grid for A*: 201 x 201 cells of 0.6 m
constexpr int kMapLayerCount = 6;      // MapLayers: the fused cost and one layer per cost source
// CameraImage::pixels: the operator's view of one eye, RGB8 up to 640 x 480 (900 KiB); larger
// frames are decimated by a whole factor to fit.
constexpr int kCameraImageMaxWidth = 640;
constexpr int kCameraImageMaxHeight = 480;
// CameraPair::pixels: one eye's raw pair as grabbed, for the recorder, left then right, each up
// to 640 x 480 BGR8 (1800 KiB both); SP1 refuses at start-up to record larger frames.
constexpr int kCameraPairMaxWidth = 640;
constexpr int kCameraPairMaxHeight = 480;
// PoseHistory::samples: 32 poses at POSE's 50 Hz cover 0.64 s, three times the oldest pair SP1
// can take at 5 Hz (a 0.2 s cycle plus a camera's exposure-to-dequeue delay of up to 0.1 s).
constexpr std::size_t kPoseHistoryLength = 32;
constexpr std::size_t kTimingGroups = 8;  // ExecutiveTiming: rcs::Executive::kMaxGroups
constexpr std::size_t kTimingNodes = 16;  // ExecutiveTiming: the controller board's nodes

// Pools.
constexpr int kMaxGroundModels =
    8;                              // SP1 colour models learned; config's max_ground_models <= this
constexpr int kMaxPriorModels = 4;  // SP1 colour models loaded from the prior file
constexpr int kMaxTerrainModels = 32;         // SP2's terrain models (sent down to SP1)
constexpr std::size_t kMaxTrajectories = 96;  // BG1 preset trajectories, per set (normal, corridor)
constexpr std::size_t kPosesPerTrajectory = 16;
constexpr std::size_t kMaxFootprintSamples = 128;  // BG1's footprint sample points
// The waypoint generator's list is the message's: 512 x 0.6 m is 307 m, more than any path
// across the 120 m WM2 map.
constexpr std::size_t kMaxWaypoints = kWaypointCapacity;
// BG2's recorded route: 4096 points at 0.6 m is about 2.4 km of driving, ten times a LAGR
// course, loops included.
constexpr std::size_t kRouteCapacity = 4096;
// CostCellBatch input queues a world model binds (SP1 left, SP1 right, SP2, SPc and spare).
constexpr int kMaxBatchInputs = 8;

}  // namespace traverse::msg
