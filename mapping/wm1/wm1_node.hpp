// WM1, the level-1 world model node (paper section 4; DESIGN.md sections 1 and 6): a 200 x 200
// map of 0.2 m cells (40 m) in the local (odometry) frame, kept centred on the vehicle by
// LocalPose. Each 10 Hz cycle it scrolls, drains every bound CostCellBatch input (queued channels,
// local frame), marks the vehicle's footprint as driven over (learning by experience), fuses the
// touched cells and publishes the north-up LocalCostGrid for the follower. Start-up may allocate;
// run_cycle does not. Commands: kStart begins the upkeep, kStop ends it, kClearMap
// (firmware_like/msg/command_verbs.hpp) forgets the map without stopping it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/command_verbs.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "mapping/cells/fusion_params.hpp"
#include "mapping/cells/map_update.hpp"
#include "mapping/world_model/map_layers.hpp"
#include "mapping/world_model/wm_config.hpp"

namespace traverse::mapping::wm {

constexpr int kWm1Size = msg::kLocalGridSize;  // 200
constexpr double kWm1CellSize = 0.2;
// Bound CostCellBatch inputs at most (SP1 left, SP1 right, SP2, SPc and room to spare).
constexpr int kMaxBatchInputs = msg::kMaxBatchInputs;

using Wm1Grid = cells::CellGrid<kWm1Size>;

struct WmCounters {
  std::uint64_t batches = 0;               // batches inserted
  std::uint64_t batches_refused = 0;       // in the wrong frame for this map
  std::uint64_t batches_missed = 0;        // overwritten in their queue before this node read them
  std::uint64_t batches_without_pose = 0;  // arrived before the pose was known: dropped
  std::uint64_t cells_inserted = 0;
  std::uint64_t heights_inserted = 0;
  std::uint64_t cells_outside = 0;
  std::uint64_t cells_rejected = 0;
  std::uint64_t footprint_cells = 0;
  std::uint64_t cycles_without_pose = 0;
  std::uint64_t grids_published = 0;
};

class Wm1Node : public rcs::Node {
 public:
  Wm1Node(const WmCommonConfig& config, const cells::FusionParams& fusion);

  // Start-up.
  void bind(rcs::ChannelReader<msg::LocalPose> pose, rcs::ChannelWriter<msg::LocalCostGrid> grid);
  // Optional: the fused and per-source layers for the operator, every `every_n_cycles` cycles.
  void bind_layers(rcs::ChannelWriter<msg::MapLayers> layers, int every_n_cycles) {
    layers_.bind(layers, every_n_cycles, msg::MapLevel::kWm1, msg::MapFrame::kLocal);
  }
  // Optional, after bind_layers(): the fused confidence and ground elevation with every layers
  // message (msg::MapSurface, the sibling channel "wm1.surface").
  void bind_surface(rcs::ChannelWriter<msg::MapSurface> surface) { layers_.bind_surface(surface); }
  // False when kMaxBatchInputs are already bound or the reader is not bound to a channel.
  bool add_batch_input(rcs::ChannelReader<msg::CostCellBatch> batches);

  const Wm1Grid& grid() const { return *grid_; }
  const WmCounters& counters() const { return counters_; }
  const msg::LocalCostGrid& last_grid() const { return *out_; }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  // The map upkeep runs here while started, so that a map verb's DONE does not stop it.
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext&) override { return rcs::NodeState::kExec; }
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  WmCommonConfig config_;
  cells::FusionParams fusion_;
  std::unique_ptr<Wm1Grid> grid_;
  std::unique_ptr<msg::CostCellBatch> batch_;  // read buffer (32 KiB: not on the stack)
  std::unique_ptr<msg::LocalCostGrid> out_;
  std::unique_ptr<std::array<Cost, Wm1Grid::kCells>> raster_;
  rcs::ChannelReader<msg::LocalPose> pose_in_;
  rcs::ChannelWriter<msg::LocalCostGrid> grid_out_;
  LayerPublisher layers_;
  std::array<rcs::ChannelReader<msg::CostCellBatch>, kMaxBatchInputs> inputs_{};
  int input_count_ = 0;
  msg::LocalPose pose_;
  bool have_pose_ = false;
  cells::FootprintGate footprint_gate_;
  bool first_publish_ = true;
  bool running_ = false;
  WmCounters counters_;
};

}  // namespace traverse::mapping::wm
