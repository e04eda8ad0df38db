// Wm1Node in lockstep (paper section 4; DESIGN.md sections 1, 3 and 6): an obstacle batch lands in
// LocalCostGrid at the right cell with the fused cost computed by hand, a pose change scrolls the
// grid while the obstacle stays at its world position, the footprint lowers the cost where the
// vehicle drove, global-frame batches are refused and counted, clear-map forgets, and a cycle with
// batches arriving allocates nothing.
#include "mapping/wm1/wm1_node.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "mapping/grid/grid_view.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::mapping::wm {
namespace {

constexpr rcs::Nanos kStep = 100 * rcs::kNanosPerMilli;  // 10 Hz

struct Cell {
  float x;
  float y;
  Cost cost;
};

class Wm1Lockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    node_ = std::make_unique<Wm1Node>(WmCommonConfig{}, cells::FusionParams{});
    node_->bind_command(commands_.reader());
    node_->bind(pose_.reader(), grid_.writer());
    node_->bind_layers(layers_.writer(), 1);  // every cycle, so the allocation test covers it
    node_->bind_surface(surface_.writer());
    ASSERT_TRUE(node_->add_batch_input(stereo_.reader()));
    ASSERT_TRUE(node_->add_batch_input(colour_.reader()));
    grid_reader_ = grid_.reader();
    command(rcs::CommandVerb::kStart);
  }

  void command(rcs::CommandVerb verb) { commands_.writer().write({++serial_, verb, 0, {}}); }

  void set_pose(double x, double y, double yaw) {
    msg::LocalPose p;
    p.stamp_ns = now_;
    p.x_m = x;
    p.y_m = y;
    p.yaw_rad = yaw;
    p.valid = 1;
    pose_.writer().write(p);
  }

  static void send(test::LocalChannel<msg::CostCellBatch>& channel, msg::CostSource source,
                   std::initializer_list<Cell> cells, msg::MapFrame frame = msg::MapFrame::kLocal) {
    auto batch = std::make_unique<msg::CostCellBatch>();
    batch->source = source;
    batch->frame = frame;
    for (const Cell& c : cells) {
      msg::CostCell& out = batch->cells[batch->count++];
      out.x_m = c.x;
      out.y_m = c.y;
      out.cost = c.cost;
      out.evidence = 5;
    }
    channel.writer().write(*batch);
  }

  void cycle() {
    node_->run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_++});
    now_ += kStep;
  }

  // The grid as the follower sees it.
  CostGridView view() {
    grid_reader_.read(*received_);
    return CostGridView{received_->cells,       kLocalGridSideForTest, kLocalGridSideForTest,
                        received_->cell_size_m, received_->origin_x_m, received_->origin_y_m};
  }
  static constexpr int kLocalGridSideForTest = msg::kLocalGridSize;

  std::unique_ptr<Wm1Node> node_;
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::LocalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> stereo_{rcs::ChannelMode::kQueued, 8};
  test::LocalChannel<msg::CostCellBatch> colour_{rcs::ChannelMode::kQueued, 8};
  test::LocalChannel<msg::LocalCostGrid> grid_;
  test::LocalChannel<msg::MapLayers> layers_;
  test::LocalChannel<msg::MapSurface> surface_;
  rcs::ChannelReader<msg::LocalCostGrid> grid_reader_;
  std::unique_ptr<msg::LocalCostGrid> received_ = std::make_unique<msg::LocalCostGrid>();
  rcs::Nanos now_ = rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
  std::uint32_t serial_ = 0;
};

TEST_F(Wm1Lockstep, WaitsForPoseAndDropsEarlyBatches) {
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}});
  cycle();
  EXPECT_EQ(node_->counters().cycles_without_pose, 1u);
  EXPECT_EQ(node_->counters().batches_without_pose, 1u);
  EXPECT_EQ(node_->counters().grids_published, 0u);
  set_pose(0.1, 0.1, 0.0);
  cycle();
  const CostGridView v = view();
  EXPECT_EQ(v.at_point(5.1, 0.1), kCostUnknown);  // the early batch was not inserted late
}

TEST_F(Wm1Lockstep, ObstacleLandsAtItsCellWithHandFusedCost) {
  set_pose(0.1, 0.1, 0.0);  // vehicle cell (0, 0): window columns -100..99
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}});
  cycle();
  CostGridView v = view();
  EXPECT_DOUBLE_EQ(v.origin_x, -20.0);
  EXPECT_DOUBLE_EQ(v.origin_y, -20.0);
  EXPECT_DOUBLE_EQ(v.cell_size_m, 0.2);
  // World cell 25 -> raster column 125, row 100. One stereo vote: cost 200.
  EXPECT_EQ(v.at(125, 100), 200);
  EXPECT_EQ(v.at(124, 100), kCostUnknown);
  EXPECT_EQ(v.at(126, 100), kCostUnknown);
  EXPECT_EQ(v.at(125, 101), kCostUnknown);
  const std::uint64_t g1 = received_->generation;
  EXPECT_GE(g1, 1u);

  // Agreeing stereo vote (|200 - 180| <= 25): (200*40 + 180*40 + 40) / 80 = 190. Colour 250 with
  // weight 0.5: (1 * 190 + 0.5 * 250) / 1.5 = 210.
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 180}});
  send(colour_, msg::CostSource::kColour, {{5.1f, 0.1f, 250}});
  cycle();
  v = view();
  EXPECT_EQ(v.at(125, 100), 210);
  EXPECT_GT(received_->generation, g1);
  EXPECT_EQ(node_->counters().batches, 3u);
  EXPECT_EQ(node_->counters().cells_inserted, 3u);

  // Nothing new: same generation.
  const std::uint64_t g2 = received_->generation;
  cycle();
  view();
  EXPECT_EQ(received_->generation, g2);
}

TEST_F(Wm1Lockstep, OperatorLayersShowEachSourceApart) {
  set_pose(0.1, 0.1, 0.0);
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}});
  send(colour_, msg::CostSource::kColour, {{-3.1f, 0.1f, 40}});
  cycle();
  auto layers = std::make_unique<msg::MapLayers>();
  ASSERT_TRUE(layers_.reader().read(*layers).is_new());
  EXPECT_EQ(layers->level, msg::MapLevel::kWm1);
  EXPECT_EQ(layers->frame, msg::MapFrame::kLocal);
  EXPECT_DOUBLE_EQ(layers->origin_x_m, -20.0);
  EXPECT_DOUBLE_EQ(layers->cell_size_m, 0.2);
  const auto at = [&](int layer, int col, int row) {
    return layers->cells[layer][row * msg::kLocalGridSize + col];
  };
  const int stereo = msg::map_layer_of(msg::CostSource::kStereo);
  const int colour = msg::map_layer_of(msg::CostSource::kColour);
  // Stereo's obstacle at world cell 25 -> column 125; colour's cell at world cell -16 -> 84.
  EXPECT_EQ(at(stereo, 125, 100), 200);
  EXPECT_EQ(at(colour, 125, 100), kCostUnknown);
  EXPECT_EQ(at(colour, 84, 100), 40);
  EXPECT_EQ(at(stereo, 84, 100), kCostUnknown);
  // The fused layer is what the follower gets.
  const CostGridView v = view();
  EXPECT_EQ(at(msg::kMapLayerFused, 125, 100), v.at(125, 100));
  EXPECT_EQ(at(msg::kMapLayerFused, 84, 100), v.at(84, 100));
  EXPECT_EQ(at(msg::map_layer_of(msg::CostSource::kContact), 125, 100), kCostUnknown);
}

TEST_F(Wm1Lockstep, OperatorSurfaceShowsConfidenceAndGroundElevation) {
  set_pose(0.1, 0.1, 0.0);
  const auto send_heights = [&](std::initializer_list<msg::CostCell> cells) {
    auto batch = std::make_unique<msg::CostCellBatch>();
    batch->source = msg::CostSource::kStereo;
    for (const msg::CostCell& c : cells)
      batch->cells[batch->count++] = c;
    stereo_.writer().write(*batch);
  };
  // Ground (cost 10 < height_obstacle_cost 128) 0.37 m high at world cell 25; an obstacle cell
  // (cost 200) 0.5 m high at world cell 26: its points are obstacle heights, not ground.
  send_heights({{5.1f, 0.1f, 0.37f, 10, 5, 0, 0}, {5.3f, 0.1f, 0.5f, 200, 5, 0, 0}});
  cycle();
  auto surface = std::make_unique<msg::MapSurface>();
  ASSERT_TRUE(surface_.reader().read(*surface).is_new());
  auto layers = std::make_unique<msg::MapLayers>();
  ASSERT_TRUE(layers_.reader().read(*layers).is_new());
  EXPECT_EQ(surface->generation, layers->generation);
  EXPECT_EQ(surface->stamp_ns, layers->stamp_ns);
  EXPECT_EQ(surface->level, msg::MapLevel::kWm1);
  EXPECT_DOUBLE_EQ(surface->origin_x_m, -20.0);
  const auto at = [](const auto& layer, int col, int row) {
    return layer[row * msg::kLocalGridSize + col];
  };
  // One stereo vote: confidence 40 (FusionParams::vote) in both cells, none beside them.
  EXPECT_EQ(at(surface->confidence, 125, 100), 40);
  EXPECT_EQ(at(surface->confidence, 126, 100), 40);
  EXPECT_EQ(at(surface->confidence, 127, 100), 0);
  EXPECT_EQ(at(surface->elevation_cm, 125, 100), 37);
  EXPECT_EQ(at(surface->elevation_cm, 126, 100), msg::kElevationUnknown);
  EXPECT_EQ(at(surface->elevation_cm, 127, 100), msg::kElevationUnknown);

  // A second agreeing vote 0.41 m high: confidence 80, mean ground height 0.39 m.
  send_heights({{5.1f, 0.1f, 0.41f, 20, 5, 0, 0}});
  cycle();
  ASSERT_TRUE(surface_.reader().read(*surface).is_new());
  EXPECT_EQ(at(surface->confidence, 125, 100), 80);
  EXPECT_EQ(at(surface->elevation_cm, 125, 100), 39);
}

TEST_F(Wm1Lockstep, ScrollKeepsObstacleAtItsWorldPosition) {
  set_pose(0.1, 0.1, 0.0);
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}});
  cycle();
  set_pose(3.1, -1.9, 0.0);  // vehicle cell (15, -10): window origin (-85, -110)
  cycle();
  const CostGridView v = view();
  EXPECT_DOUBLE_EQ(v.origin_x, -17.0);
  EXPECT_DOUBLE_EQ(v.origin_y, -22.0);
  EXPECT_EQ(v.at(110, 110), 200);  // world cell (25, 0)
  EXPECT_EQ(v.at_point(5.1, 0.1), 200);
  EXPECT_EQ(v.at(125, 100), kCostUnknown);
}

TEST_F(Wm1Lockstep, FootprintLowersCostWhereDriven) {
  set_pose(0.1, 0.1, 0.0);
  send(stereo_, msg::CostSource::kStereo, {{2.1f, 0.1f, 200}, {2.1f, 1.1f, 200}});
  cycle();
  EXPECT_EQ(view().at_point(2.1, 0.1), 200);
  // The vehicle under the vehicle is free: contact 0, weight 3.
  EXPECT_EQ(view().at_point(0.1, 0.1), 0);
  set_pose(2.1, 0.1, 0.0);  // drive onto it: the footprint covers (2.1, 0.1) but not (2.1, 1.1)
  cycle();
  const CostGridView v = view();
  // Stereo 200 (weight 1) with contact 0 (weight 3): 200 / 4 = 50.
  EXPECT_EQ(v.at_point(2.1, 0.1), 50);
  EXPECT_EQ(v.at_point(2.1, 1.1), 200);
  // 0.9 x 0.7 m at yaw 0 covers 5 x 3 cell centres.
  EXPECT_EQ(node_->counters().footprint_cells, 30u);
}

TEST_F(Wm1Lockstep, GlobalFrameBatchesAreRefusedAndCounted) {
  set_pose(0.1, 0.1, 0.0);
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}}, msg::MapFrame::kGlobal);
  cycle();
  EXPECT_EQ(node_->counters().batches_refused, 1u);
  EXPECT_EQ(node_->counters().batches, 0u);
  EXPECT_EQ(view().at_point(5.1, 0.1), kCostUnknown);
}

TEST_F(Wm1Lockstep, BadCellsAreCountedNotTrusted) {
  set_pose(0.1, 0.1, 0.0);
  // Off the map, a cost that carries no evidence, an unknown source.
  send(stereo_, msg::CostSource::kStereo, {{500.0f, 0.1f, 200}, {1.1f, 0.1f, 252}});
  send(colour_, static_cast<msg::CostSource>(9), {{1.1f, 0.1f, 10}});
  cycle();
  EXPECT_EQ(node_->counters().cells_outside, 1u);
  EXPECT_EQ(node_->counters().cells_rejected, 2u);
  EXPECT_EQ(view().at_point(1.1, 0.1), kCostUnknown);
}

TEST_F(Wm1Lockstep, ClearMapForgetsButKeepsRunning) {
  set_pose(0.1, 0.1, 0.0);
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}});
  cycle();
  command(msg::kClearMap);
  cycle();
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kDone);
  EXPECT_EQ(view().at_point(5.1, 0.1), kCostUnknown);
  send(stereo_, msg::CostSource::kStereo, {{5.1f, 0.1f, 200}});
  cycle();
  EXPECT_EQ(view().at_point(5.1, 0.1), 200);
  command(msg::kSaveMap);  // WM1 keeps no memory
  cycle();
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(node_->last_status().error_code,
            static_cast<std::uint32_t>(msg::WmError::kNotSupported));
}

TEST_F(Wm1Lockstep, SteadyStateCycleAllocatesNothing) {
  ASSERT_TRUE(traverse::test::allocation_counting_active());  // so a zero below means something
  auto batch = std::make_unique<msg::CostCellBatch>();
  batch->source = msg::CostSource::kStereo;
  batch->count = 600;
  for (int i = 0; i < batch->count; ++i) {
    batch->cells[i].x_m = 1.0f + 0.05f * static_cast<float>(i % 200);
    batch->cells[i].y_m = -3.0f + 0.3f * static_cast<float>(i / 200);
    batch->cells[i].cost = static_cast<Cost>(i % 250);
    batch->cells[i].height_m = 0.3f;
    batch->cells[i].evidence = 3;
  }
  double x = 0.0;
  const auto step = [&] {
    x += 0.15;
    set_pose(x, 0.5 * x, 0.3);
    for (msg::CostCell& c : batch->cells)
      c.x_m += 0.15f;
    stereo_.writer().write(*batch);
    stereo_.writer().write(*batch);
    cycle();
  };
  EXPECT_EQ(traverse::test::allocations_in_steady_state(10, 200, step), 0u);
  EXPECT_EQ(node_->counters().batches, 420u);
  EXPECT_GT(node_->counters().heights_inserted, 0u);
  EXPECT_EQ(node_->counters().batches_missed, 0u);
}

}  // namespace
}  // namespace traverse::mapping::wm
