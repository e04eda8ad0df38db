// WM2, the level-2 world model node (paper section 4; DESIGN.md sections 1 and 6): a 200 x 200
// map of 0.6 m cells (120 m) in the global (UTM) frame, centred on the vehicle by GlobalPose.
// Batches in the local frame are moved to UTM with GlobalPose's local-to-global transform. The
// strips that enter the window are filled from the remembered map (MapMemory) and the cells that
// leave it are stored back, so the map learned in one run guides the next ("learning in the world
// model takes the form of remembering maps"). Each 5 Hz cycle publishes the 201 x 201 PlannerGrid
// centred on the vehicle's cell. With a background saver (use_saver; the board always gives one) a
// save or a periodic checkpoint only copies the map memory into the saver's buffer in the cycle and
// its result is reported in a later cycle; without one (tests, tools) kSaveMap writes the file in
// the cycle. Start-up may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "firmware_like/msg/command_verbs.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/background_saver.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "firmware_like/rcs/save_job.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "mapping/cells/fusion_params.hpp"
#include "mapping/cells/map_update.hpp"
#include "mapping/memory/map_memory.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"
#include "mapping/wm1/wm1_node.hpp"
#include "mapping/world_model/batch_insert.hpp"
#include "mapping/world_model/map_layers.hpp"
#include "mapping/world_model/wm_config.hpp"

namespace traverse::mapping::wm {

constexpr int kWm2Size = 200;
constexpr double kWm2CellSize = memory::kMapMemoryCellSize;  // 0.6
static_assert(kWm2Size < msg::kPlannerGridSize, "the planner grid holds the whole WM2 window");

using Wm2Grid = cells::CellGrid<kWm2Size>;

// Fills a cell entering WM2's window from the remembered map: the remembered fused cost becomes
// the evidence of one source (terrain learning; contact for a remembered lethal cell) with the
// remembered confidence times prior_confidence_scale, so new observations soon outweigh it.
class MemoryFiller final : public StripFiller<cells::MapCell> {
 public:
  MemoryFiller(const memory::MapMemory& memory, const cells::FusionParams& fusion, double scale)
      : memory_(memory), fusion_(fusion), scale_(scale) {}
  void fill(int world_col, int world_row, cells::MapCell& cell) override;
  std::uint64_t filled() const { return filled_; }

 private:
  const memory::MapMemory& memory_;
  const cells::FusionParams& fusion_;
  double scale_;
  std::uint64_t filled_ = 0;
};

struct Wm2Counters : WmCounters {
  std::uint64_t cells_filled = 0;  // entering cells that had a remembered value
  std::uint64_t cells_stored = 0;  // cells written into the map memory
  std::uint32_t load_failures = 0;
  std::uint32_t saves = 0;
  std::uint32_t save_failures = 0;
  std::uint32_t checkpoints = 0;          // written
  std::uint32_t checkpoint_failures = 0;  // the write failed
  std::uint32_t checkpoints_skipped = 0;  // the last one was still being written
  std::uint32_t saves_withheld = 0;       // not written over a map of another place
};

class Wm2Node : public rcs::Node {
 public:
  Wm2Node(const WmCommonConfig& config, const Wm2Config& memory_config,
          const cells::FusionParams& fusion);

  // Start-up.
  void bind(rcs::ChannelReader<msg::GlobalPose> pose, rcs::ChannelWriter<msg::PlannerGrid> grid);
  // Optional: the fused and per-source layers for the operator, every `every_n_cycles` cycles.
  void bind_layers(rcs::ChannelWriter<msg::MapLayers> layers, int every_n_cycles) {
    layers_.bind(layers, every_n_cycles, msg::MapLevel::kWm2, msg::MapFrame::kGlobal);
  }
  // Optional, after bind_layers(): the fused confidence and ground elevation with every layers
  // message (msg::MapSurface, the sibling channel "wm2.surface").
  void bind_surface(rcs::ChannelWriter<msg::MapSurface> surface) { layers_.bind_surface(surface); }
  bool add_batch_input(rcs::ChannelReader<msg::CostCellBatch> batches);
  // Start-up, before saver.start(): saves and checkpoints go through `saver` (two slots of the
  // map memory's payload size). False when the saver has no slot left.
  bool use_saver(rcs::BackgroundSaver& saver);

  const Wm2Grid& grid() const { return *grid_; }
  const memory::MapMemory& map_memory() const { return *memory_; }
  const Wm2Counters& counters() const { return counters_; }
  const msg::PlannerGrid& last_grid() const { return *out_; }
  // False until the first valid global pose has placed the map (and the remembered map loaded).
  bool placed() const { return placed_; }
  // Of the load (read at start-up, placed at the first valid pose): ok, or which file was refused
  // and why (the board reports it; a refused file leaves an empty map and the run goes on). With
  // an a priori map configured and the remembered one refused, this is the a priori map's result
  // and remembered_load() the other. A map of another place fails here once placed.
  const rcs::SavedResult& last_load() const { return *load_; }
  const rcs::SavedResult& remembered_load() const { return *remembered_load_; }
  // Of the last commanded save (with a saver: once the thread has written it).
  const rcs::SavedResult& last_save() const { return save_.result(); }
  // Of the last checkpoint written, at map_file + ".checkpoint".
  const rcs::SavedResult& last_checkpoint() const { return checkpoint_.result(); }
  // A commanded save is queued or waiting for its slot.
  bool save_in_flight() const { return save_.in_flight(); }
  // The remembered map overlaps nothing around the vehicle: it is left as it is on disk, and
  // saves and checkpoints are withheld (WmError::kMapOfAnotherPlace).
  bool map_of_another_place() const { return map_of_another_place_; }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext&) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  void load_remembered();
  void place(const msg::GlobalPose& pose);
  void store_cell(int col, int row, const cells::MapCell& cell);
  void store_leaving(const CellRect& next);
  void publish(rcs::Nanos now, bool changed);
  rcs::NodeState save_map();
  void store_window(memory::MapMemory& into);
  // The saver's encoders: the commanded save stores the window into the memory as the synchronous
  // save does; the checkpoint stores it into a copy.
  std::size_t encode_save(std::span<std::byte> buffer);
  std::size_t encode_checkpoint(std::span<std::byte> buffer);
  void count_saves(const rcs::SaveTally& tally);
  void count_checkpoints(const rcs::SaveTally& tally);
  void checkpoint(rcs::Nanos now);

  WmCommonConfig config_;
  Wm2Config memory_config_;
  cells::FusionParams fusion_;
  std::unique_ptr<Wm2Grid> grid_;
  std::unique_ptr<memory::MapMemory> memory_;
  MemoryFiller filler_;
  std::unique_ptr<msg::CostCellBatch> batch_;
  std::unique_ptr<CellMaxMerge> merge_;  // obstacle costs: the highest per 0.6 m cell per batch
  std::unique_ptr<msg::PlannerGrid> out_;
  std::unique_ptr<std::array<Cost, Wm2Grid::kCells>> raster_;
  std::unique_ptr<rcs::SavedResult> load_;
  std::unique_ptr<rcs::SavedResult> remembered_load_;
  std::unique_ptr<memory::MapMemory> loaded_;  // the files as read at start-up, in their placement
  bool have_loaded_ = false;
  bool map_of_another_place_ = false;
  // The checkpoint's copy of the memory with the window's cells stored in, so that a checkpoint
  // leaves memory_ (and so what the run computes) exactly as it was.
  std::unique_ptr<memory::MapMemory> checkpoint_memory_;
  rcs::CommandedSave save_;       // attached by use_saver; its result also the synchronous save's
  rcs::PeriodicSave checkpoint_;  // to map_file + ".checkpoint"
  rcs::ChannelReader<msg::GlobalPose> pose_in_;
  rcs::ChannelWriter<msg::PlannerGrid> grid_out_;
  LayerPublisher layers_;
  std::array<rcs::ChannelReader<msg::CostCellBatch>, kMaxBatchInputs> inputs_{};
  int input_count_ = 0;
  msg::GlobalPose pose_;
  FrameTransform transform_;
  bool have_pose_ = false;
  cells::FootprintGate footprint_gate_;
  bool placed_ = false;
  bool running_ = false;
  bool dirty_ = true;  // publish a new generation at the next cycle
  Wm2Counters counters_;
};

}  // namespace traverse::mapping::wm
