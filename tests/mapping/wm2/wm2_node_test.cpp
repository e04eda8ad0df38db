// Wm2Node in lockstep (paper section 4; DESIGN.md sections 1, 3 and 6): local batches land at the
// UTM cells a rotated local-to-global transform gives (computed by hand), the PlannerGrid is
// centred on the vehicle's cell, cells leaving the window are remembered and come back when they
// re-enter, a saved map is loaded by a fresh node and fills the strips entering its window, a
// damaged or missing file is reported and the node runs on with an empty map, clear-map forgets,
// and a cycle allocates nothing. Through the background saver: the goal's save is the synchronous
// save byte for byte and is reported in a later cycle, a failure is reported and counted, periodic
// checkpoints hold the map as it was when they were taken and change nothing the node computes.
#include "mapping/wm2/wm2_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "mapping/grid/grid_view.hpp"
#include "mapping/world_model/wm_status.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::mapping::wm {
namespace {

constexpr rcs::Nanos kStep = 200 * rcs::kNanosPerMilli;  // 5 Hz
// The vehicle at the start: world cell (833333, 6666667) of 0.6 m.
constexpr double kEast = 500000.3;
constexpr double kNorth = 4000000.3;
constexpr int kCol = 833333;
constexpr int kRow = 6666667;
constexpr double kPi = 3.14159265358979323846;

struct Cell {
  float x;
  float y;
  Cost cost;
  bool withdraw = false;
};

class Harness {
 public:
  explicit Harness(Wm2Config memory = {}, const cells::FusionParams& fusion = {},
                   rcs::BackgroundSaver* saver = nullptr) {
    node_ = std::make_unique<Wm2Node>(WmCommonConfig{}, memory, fusion);
    if (saver != nullptr) {
      EXPECT_TRUE(node_->use_saver(*saver));
    }
    node_->bind_command(commands_.reader());
    node_->bind(pose_.reader(), grid_.writer());
    EXPECT_TRUE(node_->add_batch_input(batches_.reader()));
    grid_reader_ = grid_.reader();
    command(rcs::CommandVerb::kStart);
  }

  void command(rcs::CommandVerb verb) { commands_.writer().write({++serial_, verb, 0, {}}); }

  // The vehicle at (east, north) heading north; the odometry frame's origin is where the vehicle
  // stands and its x axis points north (transform yaw pi/2), unless given.
  void set_pose(double east, double north, double tx = kEast, double ty = kNorth,
                double tyaw = kPi / 2) {
    msg::GlobalPose p;
    p.stamp_ns = now_;
    p.easting_m = east;
    p.northing_m = north;
    p.yaw_rad = kPi / 2;
    p.transform_x_m = tx;
    p.transform_y_m = ty;
    p.transform_yaw_rad = tyaw;
    p.utm_zone = 31;
    p.north = 1;
    p.valid = 1;
    p.gps_ok = 1;
    pose_.writer().write(p);
  }

  void send(std::initializer_list<Cell> cells, msg::MapFrame frame = msg::MapFrame::kLocal,
            msg::CostSource source = msg::CostSource::kStereo) {
    auto batch = std::make_unique<msg::CostCellBatch>();
    batch->source = source;
    batch->frame = frame;
    for (const Cell& c : cells) {
      msg::CostCell& out = batch->cells[batch->count++];
      out.x_m = c.x;
      out.y_m = c.y;
      out.cost = c.cost;
      out.evidence = c.withdraw ? 0 : 5;
      out.withdraw = c.withdraw ? 1 : 0;
    }
    batches_.writer().write(*batch);
  }

  void send_batch(const msg::CostCellBatch& batch) { batches_.writer().write(batch); }

  void cycle() {
    node_->run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_++});
    now_ += kStep;
  }

  rcs::Nanos now() const { return now_; }
  const msg::PlannerGrid& grid() {
    grid_reader_.read(*received_);
    return *received_;
  }
  CostGridView view() {
    const msg::PlannerGrid& g = grid();
    return CostGridView{g.cells,       msg::kPlannerGridSize, msg::kPlannerGridSize,
                        g.cell_size_m, g.origin_x_m,          g.origin_y_m};
  }
  Wm2Node& node() { return *node_; }

 private:
  std::unique_ptr<Wm2Node> node_;
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::GlobalPose> pose_;
  test::LocalChannel<msg::CostCellBatch> batches_{rcs::ChannelMode::kQueued, 8};
  test::LocalChannel<msg::PlannerGrid> grid_;
  rcs::ChannelReader<msg::PlannerGrid> grid_reader_;
  std::unique_ptr<msg::PlannerGrid> received_ = std::make_unique<msg::PlannerGrid>();
  rcs::Nanos now_ = rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
  std::uint32_t serial_ = 0;
};

TEST(Wm2Node, WaitsForGlobalPose) {
  Harness h;
  h.send({{6.0f, 0.0f, 200}});
  h.cycle();
  h.cycle();
  EXPECT_EQ(h.node().counters().cycles_without_pose, 2u);
  EXPECT_EQ(h.node().counters().batches_without_pose, 1u);
  EXPECT_FALSE(h.node().placed());
  EXPECT_EQ(h.node().counters().grids_published, 0u);
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kExec);
}

TEST(Wm2Node, LocalBatchesLandAtRotatedUtmCells) {
  Harness h;
  h.set_pose(kEast, kNorth);
  // Local x points north (yaw pi/2): (6, 0) -> (500000.3, 4000006.3), world cell (kCol, kRow+10);
  // (0, 3) -> (499997.3, 4000000.3), cell (kCol-5, kRow).
  h.send({{6.0f, 0.0f, 200}, {0.0f, 3.0f, 150}});
  h.cycle();
  const CostGridView v = h.view();
  ASSERT_TRUE(h.node().placed());
  // Centred on the vehicle's cell: column 0 is world column kCol - 100.
  EXPECT_NEAR(v.origin_x, (kCol - 100) * 0.6, 1e-6);
  EXPECT_NEAR(v.origin_y, (kRow - 100) * 0.6, 1e-6);
  EXPECT_EQ(h.grid().utm_zone, 31);
  EXPECT_EQ(v.at(100, 110), 200);
  EXPECT_EQ(v.at(95, 100), 150);
  EXPECT_EQ(v.at(110, 100), kCostUnknown);  // where an unrotated (6, 0) would have gone
  EXPECT_EQ(v.at(100, 95), kCostUnknown);
  EXPECT_EQ(v.at(100, 100), 0);  // the vehicle's own cell: driven over
  EXPECT_EQ(v.at_point(kEast, kNorth), 0);
  // The 201st row and column lie outside WM2.
  for (int i = 0; i < msg::kPlannerGridSize; ++i) {
    EXPECT_EQ(v.at(200, i), kCostUnknown);
    EXPECT_EQ(v.at(i, 200), kCostUnknown);
  }
  // A global batch is taken as it is.
  h.send({{static_cast<float>(kEast + 3.0), static_cast<float>(kNorth - 3.0), 100}},
         msg::MapFrame::kGlobal);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast + 3.0, kNorth - 3.0), 100);
  EXPECT_EQ(h.node().counters().batches, 2u);
}

TEST(Wm2Node, AWallSeenHeadOnOutlastsEdgeOnGroundViewsWithTheStereoOverride) {
  // Five frames see a wall 6 m north (stereo 250, confidence 200), then frames that show only the
  // ground in that cell. With mapping.toml's contrary 20 the ninth ground frame takes it
  // (200 - 8 x 20 = 40 holds, 20 < 40 does not); with [wm2] stereo_obstacle_contrary = 10 the wall
  // holds for sixteen and goes at the seventeenth.
  WmCommonConfig override_config;
  override_config.stereo_obstacle_contrary = 10;
  for (const bool with_override : {false, true}) {
    Harness h({}, with_override ? fusion_for(override_config, cells::FusionParams{})
                                : cells::FusionParams{});
    h.set_pose(kEast, kNorth);
    for (int k = 0; k < 5; ++k) {
      h.send({{6.0f, 0.0f, 250}});
      h.cycle();
    }
    const int holds = with_override ? 16 : 8;
    for (int k = 1; k <= holds; ++k) {
      h.send({{6.0f, 0.0f, 0}});
      h.cycle();
      EXPECT_EQ(h.view().at(100, 110), 250) << with_override << " frame " << k;
    }
    h.send({{6.0f, 0.0f, 0}});
    h.cycle();
    EXPECT_EQ(h.view().at(100, 110), 0) << with_override;
  }
}

TEST(Wm2Node, AThinObstacleIsNotAveragedAwayInACoarseCell) {
  // Three of SP1's 0.2 m cells in one 0.6 m WM2 cell (local x north: northings 4000006.3 to .5,
  // row kRow + 10): a wall between two ground cells. Stereo keeps the wall; colour, which is not
  // an obstacle source, is fused cell by cell as it comes (here the last one wins).
  Harness h;
  h.set_pose(kEast, kNorth);
  h.send({{6.0f, 0.0f, 0}, {6.1f, 0.0f, 250}, {6.2f, 0.0f, 0}});
  h.send({{6.0f, 3.0f, 0}, {6.1f, 3.0f, 250}, {6.2f, 3.0f, 0}}, msg::MapFrame::kLocal,
         msg::CostSource::kColour);
  h.cycle();
  const CostGridView v = h.view();
  EXPECT_EQ(v.at(100, 110), 250);
  EXPECT_EQ(v.at(95, 110), 0);
  EXPECT_EQ(h.node().counters().cells_inserted, 1u + 3u);  // one merged stereo cell, 3 colour
}

TEST(Wm2Node, LeavingCellsAreRememberedAndComeBack) {
  Harness h;
  h.set_pose(kEast, kNorth);
  h.send({{6.0f, 0.0f, 200}});
  h.cycle();
  // 130 m south: the obstacle's row leaves the window and is stored.
  h.set_pose(kEast, kNorth - 130.0);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), kCostUnknown);
  const memory::RememberedCell r = h.node().map_memory().lookup(kCol, kRow + 10);
  EXPECT_EQ(r.cost, 200);
  EXPECT_EQ(r.confidence, 40);  // one stereo vote
  // Back: it re-enters from memory as terrain-learning evidence of confidence 40 * 0.5.
  h.set_pose(kEast, kNorth);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 200);
  EXPECT_EQ(
      h.node().grid().cell(kCol, kRow + 10)->evidence(cells::Source::kTerrainLearning).confidence,
      20);
  EXPECT_GT(h.node().counters().cells_filled, 0u);
}

TEST(Wm2Node, SavedMapIsLoadedByAFreshNodeAndFillsEnteringStrips) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "wm2.trvs").string();
  {
    Harness a(config);
    a.set_pose(kEast, kNorth);
    a.send({{6.0f, 0.0f, 200}});
    a.cycle();
    EXPECT_EQ(a.node().last_load().error, rcs::SavedError::kMissing);  // first run
    a.command(msg::kSaveMap);
    a.cycle();
    EXPECT_EQ(a.node().last_status().state, rcs::NodeState::kDone) << a.node().last_save().what();
    EXPECT_EQ(a.node().counters().saves, 1u);
  }
  ASSERT_TRUE(std::filesystem::exists(config.map_file));

  Harness b(config);
  b.set_pose(kEast, kNorth - 60.0);  // 100 rows south: the obstacle (row +10) is outside
  b.cycle();
  ASSERT_TRUE(b.node().last_load().ok()) << b.node().last_load().what();
  EXPECT_EQ(b.node().counters().load_failures, 0u);
  EXPECT_EQ(b.view().at_point(kEast, kNorth + 6.0), kCostUnknown);
  EXPECT_EQ(b.node().map_memory().lookup(kCol, kRow + 10).cost, 200);
  b.set_pose(kEast, kNorth - 48.0);  // 20 rows north: rows up to kRow + 19 enter
  b.cycle();
  EXPECT_EQ(b.view().at_point(kEast, kNorth + 6.0), 200);
  EXPECT_EQ(b.view().at_point(kEast, kNorth), 0);  // A drove over its start cell
}

TEST(Wm2Node, APrioriMapIsUsedWhenTheRememberedOneIsMissing) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "course.trvs").string();
  {
    Harness a(config);
    a.set_pose(kEast, kNorth);
    a.send({{6.0f, 0.0f, 200}});
    a.cycle();
    a.command(msg::kSaveMap);
    a.cycle();
  }
  Wm2Config c;
  c.map_file = (dir.path() / "none.trvs").string();
  c.a_priori_map = config.map_file;
  Harness h(c);
  h.set_pose(kEast, kNorth);
  h.cycle();
  EXPECT_EQ(h.node().remembered_load().error, rcs::SavedError::kMissing);
  EXPECT_TRUE(h.node().last_load().ok()) << h.node().last_load().what();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 200);  // the whole first window is filled
}

// Issue 29 item 5: a remembered map of another place is not adopted (WM2 could never write into
// it, and would save the foreign origin again): it is reported, unused, and left as it is on
// disk. One that only partly overlaps is re-centred on the vehicle and used where it overlaps.
TEST(Wm2Node, AMapOfAnotherPlaceIsReportedUnusedAndNeverSavedOver) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "wm2.trvs").string();
  {
    Harness a(config);
    a.set_pose(kEast + 5000.0, kNorth, kEast + 5000.0, kNorth);  // 5 km east
    a.send({{6.0f, 0.0f, 200}});
    a.cycle();
    a.command(msg::kSaveMap);
    a.cycle();
    ASSERT_EQ(a.node().last_status().state, rcs::NodeState::kDone) << a.node().last_save().what();
  }
  const std::string before = test::read_text(config.map_file);
  Harness b(config);
  b.set_pose(kEast, kNorth);
  b.cycle();
  EXPECT_TRUE(b.node().remembered_load().ok());  // a good file...
  EXPECT_FALSE(b.node().last_load().ok());       // ...of another place
  EXPECT_TRUE(b.node().map_of_another_place());
  EXPECT_NE(std::string(b.node().last_load().what()).find(config.map_file + ": a map of another"),
            std::string::npos)
      << b.node().last_load().what();
  EXPECT_EQ(b.node().map_memory().known_cells(), 0u);
  EXPECT_EQ(b.node().map_memory().origin().utm_zone, 31);  // placed here, not there
  // It still maps here, and its goal's save is withheld, not written over the other place's.
  b.send({{6.0f, 0.0f, 150}});
  b.cycle();
  EXPECT_EQ(b.view().at_point(kEast, kNorth + 6.0), 150);
  b.command(msg::kSaveMap);
  b.cycle();
  EXPECT_EQ(b.node().last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(b.node().last_status().error_code,
            static_cast<std::uint32_t>(msg::WmError::kMapOfAnotherPlace));
  EXPECT_EQ(b.node().counters().saves_withheld, 1u);
  EXPECT_EQ(test::read_text(config.map_file), before);

  // 120 m east: the rasters (307 m) overlap; the new one is centred here and keeps the overlap.
  Harness c(config);
  c.set_pose(kEast + 4880.0, kNorth, kEast + 4880.0, kNorth);
  c.cycle();
  ASSERT_TRUE(c.node().last_load().ok()) << c.node().last_load().what();
  EXPECT_FALSE(c.node().map_of_another_place());
  EXPECT_EQ(c.node().map_memory().lookup(memory::world_cell(kEast + 5000.0, 0.6), kRow + 10).cost,
            200);
  EXPECT_EQ(c.node().map_memory().origin().origin_col,
            memory::world_cell(kEast + 4880.0, 0.6) - memory::kMapMemoryCols / 2);
}

TEST(Wm2Node, DamagedMapFileIsReportedAndTheRunGoesOn) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = dir.write("wm2.trvs", std::string(3000, 'x'));
  Harness h(config);
  h.set_pose(kEast, kNorth);
  h.cycle();
  EXPECT_FALSE(h.node().last_load().ok());
  EXPECT_EQ(h.node().last_load().error, rcs::SavedError::kBadMagic);
  EXPECT_NE(std::string(h.node().last_load().what()).find("wm2.trvs"), std::string::npos)
      << h.node().last_load().what();
  EXPECT_EQ(h.node().counters().load_failures, 1u);
  EXPECT_EQ(h.node().map_memory().known_cells(), 0u);
  const rcs::NodeStatus& s = h.node().last_status();
  EXPECT_EQ(rcs::load_le32(reinterpret_cast<const std::byte*>(s.module + kStatusMemoryError)),
            static_cast<std::uint32_t>(rcs::SavedError::kBadMagic));
  EXPECT_EQ(rcs::load_le32(reinterpret_cast<const std::byte*>(s.module + kStatusLoadFailures)), 1u);
  // Still mapping.
  h.send({{6.0f, 0.0f, 200}});
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 200);
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kExec);
  // And a save replaces the damaged file with a good one.
  h.command(msg::kSaveMap);
  h.cycle();
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kDone) << h.node().last_save().what();
  memory::MapMemory check(memory::map_origin_centred_on(31, true, 0.6, kEast, kNorth));
  EXPECT_TRUE(check.load(config.map_file).ok());
  EXPECT_EQ(check.lookup(kCol, kRow + 10).cost, 200);
}

TEST(Wm2Node, SaveIsRefusedWithoutFileOrPose) {
  Harness none;
  none.command(msg::kSaveMap);
  none.cycle();
  EXPECT_EQ(none.node().last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(none.node().last_status().error_code,
            static_cast<std::uint32_t>(msg::WmError::kNoMapFile));

  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "wm2.trvs").string();
  Harness early(config);
  early.command(msg::kSaveMap);
  early.cycle();
  EXPECT_EQ(early.node().last_status().error_code,
            static_cast<std::uint32_t>(msg::WmError::kNoPoseYet));
  EXPECT_FALSE(std::filesystem::exists(config.map_file));

  Wm2Config bad;
  bad.map_file = (dir.path() / "no_such_dir" / "wm2.trvs").string();
  Harness h(bad);
  h.set_pose(kEast, kNorth);
  h.cycle();
  h.command(msg::kSaveMap);
  h.cycle();
  EXPECT_EQ(h.node().last_status().error_code,
            static_cast<std::uint32_t>(msg::WmError::kSaveFailed));
  EXPECT_EQ(h.node().counters().save_failures, 1u);
  EXPECT_NE(std::string(h.node().last_save().what()).find("no_such_dir"), std::string::npos);
}

TEST(Wm2Node, ClearMapEmptiesMapAndMemory) {
  Harness h;
  h.set_pose(kEast, kNorth);
  h.send({{6.0f, 0.0f, 200}});
  h.cycle();
  h.set_pose(kEast, kNorth - 130.0);  // stores the obstacle in memory
  h.cycle();
  ASSERT_GT(h.node().map_memory().known_cells(), 0u);
  const std::uint64_t generation = h.grid().generation;
  h.command(msg::kClearMap);
  h.cycle();
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kDone);
  EXPECT_GT(h.grid().generation, generation);
  EXPECT_EQ(h.node().map_memory().known_cells(), 0u);
  h.set_pose(kEast, kNorth);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), kCostUnknown);
  // Map upkeep goes on after the verb.
  h.send({{6.0f, 0.0f, 120}});
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 120);
}

TEST(Wm2Node, ANegativeBorderOutweighsWithdrawalsBesideItAndFadesWhenTakenBack) {
  Harness h;
  h.set_pose(kEast, kNorth);
  h.send({{6.0f, 0.0f, 0}});  // stereo: ground in the WM2 cell of local x 5.9..6.5
  h.cycle();
  ASSERT_EQ(h.view().at_point(kEast, kNorth + 6.0), 0);
  // One SP1 cell of it holds a border, its neighbours were seen as ground without one: the
  // border is what the batch says about the coarse cell ((0 + 250) / 2 = 125).
  const auto negative = msg::CostSource::kNegativeObstacle;
  h.send({{6.2f, 0.0f, 0, true}, {6.0f, 0.0f, 250}, {6.4f, 0.0f, 0, true}}, msg::MapFrame::kLocal,
         negative);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 125);
  // Looked at again and no border: confidence 40 - 20 = 20, still there; then gone.
  h.send({{6.0f, 0.0f, 0, true}, {6.2f, 0.0f, 0, true}}, msg::MapFrame::kLocal, negative);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 125);
  h.send({{6.0f, 0.0f, 0, true}}, msg::MapFrame::kLocal, negative);
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 0);
}

TEST(Wm2Node, StereosGroundLeftOutOverAHoleIsNotVotedBackByTheGroundBesideIt) {
  Harness h;
  h.set_pose(kEast, kNorth);
  // Stereo saw ground in the WM2 cell of local x 5.9..6.5, and the negative detector a border.
  h.send({{6.0f, 0.0f, 0}});
  h.send({{6.2f, 0.0f, 250}}, msg::MapFrame::kLocal, msg::CostSource::kNegativeObstacle);
  h.cycle();
  ASSERT_EQ(h.view().at_point(kEast, kNorth + 6.0), 125);
  // Then stereo's batch has ground in one SP1 cell of it and, over the hole, a withdrawal in
  // another (holes_override_stereo): the withdrawal is what the batch says about the coarse
  // cell, so stereo's free vote goes (confidence 40 - 20, then 0) and the border alone is left.
  for (int i = 0; i < 2; ++i) {
    h.send({{6.0f, 0.0f, 0}, {6.2f, 0.0f, 0, true}});
    h.cycle();
  }
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 250);
  // An obstacle stereo reports in the coarse cell still outranks a withdrawal beside it.
  h.send({{6.0f, 0.0f, 200}, {6.2f, 0.0f, 0, true}});
  h.cycle();
  EXPECT_EQ(h.view().at_point(kEast, kNorth + 6.0), 225);
}

TEST(Wm2Node, SteadyStateCycleAllocatesNothing) {
  ASSERT_TRUE(traverse::test::allocation_counting_active());  // so a zero below means something
  Harness h;
  auto batch = std::make_unique<msg::CostCellBatch>();
  batch->count = 500;
  for (int i = 0; i < batch->count; ++i) {
    batch->cells[i].x_m = 2.0f + 0.1f * static_cast<float>(i % 100);
    batch->cells[i].y_m = -2.0f + 0.8f * static_cast<float>(i / 100);
    batch->cells[i].cost = static_cast<Cost>((i * 7) % 251);
    batch->cells[i].height_m = 0.2f;
    batch->cells[i].evidence = 2;
  }
  double d = 0.0;
  int i = 0;
  const auto step = [&] {
    // About one cell per cycle, 70 m out and back: every cycle scrolls, the cells seen first
    // leave the window (and are stored) after 60 m, and on the way back they are filled again.
    d += i++ < 100 ? 0.7 : -0.7;
    h.set_pose(kEast + 0.6 * d, kNorth + d, kEast + 0.6 * d, kNorth + d, 0.4);
    h.send_batch(*batch);
    h.cycle();
  };
  EXPECT_EQ(traverse::test::allocations_in_steady_state(5, 200, step), 0u);
  EXPECT_EQ(h.node().counters().batches, 205u);
  // Stereo cells are merged to one per 0.6 m cell per batch (CellMaxMerge): the 500 points of
  // 0.1 x 0.8 m spacing cover about 100 WM2 cells.
  EXPECT_GT(h.node().counters().cells_inserted, 15000u);
  EXPECT_GT(h.node().counters().cells_stored, 0u);
  EXPECT_GT(h.node().counters().cells_filled, 0u);
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t status_u32(const rcs::NodeStatus& s, std::size_t offset) {
  return rcs::load_le32(reinterpret_cast<const std::byte*>(s.module + offset));
}

constexpr rcs::Nanos kFlushWait = 20 * rcs::kNanosPerSecond;

// A little run: an obstacle seen, 70 m south (its rows leave the window and are stored), back,
// another obstacle: so the saved memory holds stored cells and the window cells not yet stored.
void drive(Harness& h) {
  h.set_pose(kEast, kNorth);
  h.send({{6.0f, 0.0f, 200}, {0.0f, 3.0f, 150}});
  h.cycle();
  h.set_pose(kEast, kNorth - 70.0);
  h.cycle();
  h.set_pose(kEast, kNorth - 10.0);
  // World cell (kCol - 15, kRow - 17), in the window since it was seen.
  h.send({{static_cast<float>(kEast - 9.0), static_cast<float>(kNorth - 10.0), 90}},
         msg::MapFrame::kGlobal);
  h.cycle();
}

TEST(Wm2Node, TheSaversFileIsTheSynchronousSaveByteForByte) {
  test::TempDir dir;
  Wm2Config sync_config;
  sync_config.map_file = (dir.path() / "sync.trvs").string();
  sync_config.checkpoint_period_s = 0.0;
  Wm2Config bg_config = sync_config;
  bg_config.map_file = (dir.path() / "bg.trvs").string();
  rcs::BackgroundSaver saver;
  Harness sync(sync_config);
  Harness bg(bg_config, {}, &saver);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  drive(sync);
  drive(bg);
  sync.command(msg::kSaveMap);
  bg.command(msg::kSaveMap);
  sync.cycle();
  bg.cycle();
  EXPECT_EQ(sync.node().last_status().state, rcs::NodeState::kDone);
  // Queued in the command's cycle; reported in the first cycle after the thread wrote it.
  EXPECT_EQ(bg.node().last_status().state, rcs::NodeState::kExec);
  EXPECT_TRUE(bg.node().save_in_flight());
  ASSERT_TRUE(saver.flush(kFlushWait));
  bg.cycle();
  sync.cycle();
  EXPECT_EQ(bg.node().last_status().state, rcs::NodeState::kDone) << bg.node().last_save().what();
  EXPECT_EQ(bg.node().counters().saves, 1u);
  EXPECT_EQ(status_u32(bg.node().last_status(), kStatusSaves), 1u);
  EXPECT_FALSE(bg.node().save_in_flight());
  const std::vector<char> a = read_all(sync_config.map_file);
  ASSERT_EQ(a.size(), rcs::kSavedHeaderSize + memory::kMapMemoryPayloadSize);
  EXPECT_TRUE(a == read_all(bg_config.map_file));
  // And the node computed the same map.
  EXPECT_EQ(std::memcmp(sync.grid().cells, bg.grid().cells, sizeof sync.grid().cells), 0);
}

TEST(Wm2Node, ASaveFailureThroughTheSaverIsReportedInALaterCycle) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "no_such_dir" / "wm2.trvs").string();
  config.checkpoint_period_s = 0.0;
  rcs::BackgroundSaver saver;
  Harness h(config, {}, &saver);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  h.set_pose(kEast, kNorth);
  h.cycle();
  h.command(msg::kSaveMap);
  h.cycle();
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kExec);
  ASSERT_TRUE(saver.flush(kFlushWait));
  h.cycle();
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(h.node().last_status().error_code,
            static_cast<std::uint32_t>(msg::WmError::kSaveFailed));
  EXPECT_EQ(h.node().counters().save_failures, 1u);
  EXPECT_EQ(status_u32(h.node().last_status(), kStatusSaveFailures), 1u);
  EXPECT_EQ(status_u32(h.node().last_status(), kStatusMemoryError),
            static_cast<std::uint32_t>(rcs::SavedError::kWriteFailed));
  EXPECT_NE(std::string(h.node().last_save().what()).find("no_such_dir"), std::string::npos);
}

TEST(Wm2Node, ASaveCommandedWhileTheLastIsBeingWrittenWaitsForIt) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "wm2.trvs").string();
  config.checkpoint_period_s = 0.0;
  rcs::BackgroundSaver saver;  // not started yet: the first save stays queued
  Harness h(config, {}, &saver);
  h.set_pose(kEast, kNorth);
  h.cycle();
  h.command(msg::kSaveMap);
  h.cycle();
  h.send({{6.0f, 0.0f, 200}});
  h.command(msg::kSaveMap);  // the slot is busy: this one waits
  h.cycle();
  EXPECT_TRUE(h.node().save_in_flight());
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  ASSERT_TRUE(saver.flush(kFlushWait));
  h.cycle();  // takes the first result (not this command's), submits the second
  EXPECT_EQ(h.node().counters().saves, 1u);
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kExec);
  ASSERT_TRUE(saver.flush(kFlushWait));
  h.cycle();
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kDone) << h.node().last_save().what();
  EXPECT_EQ(h.node().counters().saves, 2u);
  memory::MapMemory check(memory::map_origin_centred_on(31, true, 0.6, kEast, kNorth));
  ASSERT_TRUE(check.load(config.map_file).ok());
  EXPECT_EQ(check.lookup(kCol, kRow + 10).cost, 200) << "the second save has the new obstacle";
}

// The bound a killed controller gets: a checkpoint written mid-run loads back and holds what the
// map was when it was taken (exactly what the goal's save would have written then: the memory
// plus the window), not what came after; taking it changes nothing the node computes or stores.
TEST(Wm2Node, ACheckpointHoldsTheMapAtItsTimeAndChangesNothing) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "wm2.trvs").string();
  config.checkpoint_period_s = 1.0;
  Wm2Config plain = config;
  plain.map_file = (dir.path() / "plain.trvs").string();
  Wm2Config snap_config = config;
  snap_config.map_file = (dir.path() / "snapshot.trvs").string();
  rcs::BackgroundSaver saver;
  Harness h(config, {}, &saver);
  Harness reference(plain);       // no saver: no checkpoints
  Harness snapshot(snap_config);  // saves synchronously when the checkpoint is taken
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  const rcs::SaverSlot checkpoint_slot{1};  // the node's second slot
  const std::string checkpoint_file = config.map_file + ".checkpoint";
  Harness* all[] = {&h, &reference, &snapshot};

  for (Harness* x : all)
    drive(*x);  // placed at t = 1 s: the first checkpoint is due at 2 s
  while (saver.counters(checkpoint_slot).queued == 0) {
    ASSERT_LT(h.now(), 3 * rcs::kNanosPerSecond) << "no checkpoint";
    for (Harness* x : all)
      x->cycle();
  }
  snapshot.command(msg::kSaveMap);  // the state the checkpoint was taken from
  // After it was taken: another obstacle, at world cell (kCol + 15, kRow - 17).
  for (Harness* x : all) {
    x->send({{static_cast<float>(kEast + 9.0), static_cast<float>(kNorth - 10.0), 222}},
            msg::MapFrame::kGlobal);
    x->cycle();
  }
  ASSERT_EQ(snapshot.node().last_status().state, rcs::NodeState::kDone);
  ASSERT_TRUE(saver.flush(kFlushWait));
  for (Harness* x : all)
    x->cycle();
  EXPECT_EQ(h.node().counters().checkpoints, 1u) << h.node().last_checkpoint().what();
  EXPECT_EQ(status_u32(h.node().last_status(), kStatusCheckpoints), 1u);
  EXPECT_EQ(saver.counters(checkpoint_slot).queued, 1u) << "one period not over yet";

  const std::vector<char> checkpoint_bytes = read_all(checkpoint_file);
  ASSERT_EQ(checkpoint_bytes.size(), rcs::kSavedHeaderSize + memory::kMapMemoryPayloadSize);
  EXPECT_TRUE(checkpoint_bytes == read_all(snap_config.map_file));
  memory::MapMemory loaded(memory::map_origin_centred_on(31, true, 0.6, kEast, kNorth));
  const rcs::SavedResult r = loaded.load(checkpoint_file);
  ASSERT_TRUE(r.ok()) << r.what();
  EXPECT_EQ(loaded.lookup(kCol, kRow + 10).cost, 200);      // stored when it left the window
  EXPECT_EQ(loaded.lookup(kCol - 15, kRow - 17).cost, 90);  // in the window, not yet stored
  EXPECT_EQ(loaded.lookup(kCol + 15, kRow - 17).cost, kCostUnknown) << "seen after it";
  EXPECT_EQ(h.view().at_point(kEast + 9.0, kNorth - 10.0), 222);
  // The node's own memory did not take the window's cells: only leaving cells are stored.
  EXPECT_EQ(h.node().map_memory().lookup(kCol - 15, kRow - 17).cost, kCostUnknown);
  EXPECT_EQ(h.node().counters().cells_stored, reference.node().counters().cells_stored);
  EXPECT_EQ(std::memcmp(h.grid().cells, reference.grid().cells, sizeof h.grid().cells), 0);
  EXPECT_FALSE(std::filesystem::exists(config.map_file)) << "the map file is the goal's alone";
  EXPECT_EQ(h.node().last_status().state, rcs::NodeState::kExec);

  // A crash in the middle of the next checkpoint's write leaves a partial .tmp: the last
  // checkpoint is what loads, and the partial file is refused.
  std::ofstream(checkpoint_file + ".tmp", std::ios::binary)
      .write(checkpoint_bytes.data(), static_cast<std::streamsize>(checkpoint_bytes.size() / 3));
  memory::MapMemory after_crash(memory::map_origin_centred_on(31, true, 0.6, kEast, kNorth));
  ASSERT_TRUE(after_crash.load(checkpoint_file).ok());
  EXPECT_EQ(after_crash.lookup(kCol - 15, kRow - 17).cost, 90);
  EXPECT_EQ(after_crash.load(checkpoint_file + ".tmp").error, rcs::SavedError::kTruncated);
}

TEST(Wm2Node, ACheckpointFailureIsCountedAndNamedAndTheRunGoesOn) {
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "no_such_dir" / "wm2.trvs").string();
  config.checkpoint_period_s = 0.2;
  rcs::BackgroundSaver saver;
  Harness h(config, {}, &saver);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  h.set_pose(kEast, kNorth);
  h.cycle();
  h.cycle();  // due: queued
  ASSERT_TRUE(saver.flush(kFlushWait));
  h.cycle();
  EXPECT_EQ(h.node().counters().checkpoint_failures, 1u);
  EXPECT_EQ(h.node().last_checkpoint().error, rcs::SavedError::kWriteFailed);
  EXPECT_NE(std::string(h.node().last_checkpoint().what()).find("wm2.trvs.checkpoint"),
            std::string::npos)
      << h.node().last_checkpoint().what();
  const rcs::NodeStatus& s = h.node().last_status();
  EXPECT_GE(status_u32(s, kStatusCheckpointFailures), 1u);
  EXPECT_EQ(status_u32(s, kStatusMemoryError),
            static_cast<std::uint32_t>(rcs::SavedError::kWriteFailed));
  // Not a fault of the map: still executing, no error code for the supervisor to act on.
  EXPECT_EQ(s.state, rcs::NodeState::kExec);
  EXPECT_EQ(s.error_code, 0u);
}

TEST(Wm2Node, CyclesWithTheSaverAndACheckpointEveryCycleAllocateNothing) {
  ASSERT_TRUE(traverse::test::allocation_counting_active());
  test::TempDir dir;
  Wm2Config config;
  config.map_file = (dir.path() / "wm2.trvs").string();
  config.checkpoint_period_s = 0.2;  // every 5 Hz cycle
  rcs::BackgroundSaver saver;
  Harness h(config, {}, &saver);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  auto batch = std::make_unique<msg::CostCellBatch>();
  batch->count = 1;
  batch->cells[0].x_m = 6.0f;
  batch->cells[0].cost = 200;
  batch->cells[0].evidence = 5;
  int i = 0;
  const auto step = [&] {
    h.set_pose(kEast + 0.7 * i, kNorth);
    h.send_batch(*batch);
    if (i % 10 == 5)
      h.command(msg::kSaveMap);
    h.cycle();
    ++i;
    EXPECT_TRUE(saver.flush(kFlushWait));  // the cycles that pass while the thread writes
  };
  EXPECT_EQ(traverse::test::allocations_in_steady_state(3, 30, step), 0u);
  EXPECT_GE(h.node().counters().checkpoints, 25u);
  EXPECT_EQ(h.node().counters().saves, 3u);
  EXPECT_EQ(h.node().counters().checkpoint_failures, 0u);
}

}  // namespace
}  // namespace traverse::mapping::wm
