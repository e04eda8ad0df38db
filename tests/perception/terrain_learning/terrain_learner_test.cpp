// SP2's TerrainLearner (paper section 3.2) on synthetic labelled points: pure cells become
// examples of models of their own label, learning by experience moves a model's traversability
// (and with it every cell of that model, driven over or not) by the documented formula, nothing
// goes out until experience has moved a model (what the points alone say, stereo sends), the
// output is sent once per change, nearest first and in batches, the map scrolls and forgets, the
// pool is bounded, a cycle allocates nothing, and the saved models file round-trips and refuses
// damage. Known answers are worked out in the comments.
#include "perception/terrain_learning/terrain_learner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "firmware_like/rcs/wire.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

constexpr std::uint8_t kGroundRgb[3] = {70, 120, 45};  // the simulator's short grass
constexpr std::uint8_t kGrassRgb[3] = {120, 140, 60};  // its tall grass

struct Region {
  int col0, col1, row0, row1;  // 0.2 m cells [col0, col1) x [row0, row1), pose at the origin
  const std::uint8_t* rgb;
  msg::PointLabel label;
  int points_per_cell = 32;
};

// One frame taken at the origin facing +x (vehicle frame = local frame).
std::unique_ptr<msg::LabelledPoints> frame(std::initializer_list<Region> regions) {
  auto out = std::make_unique<msg::LabelledPoints>();
  out->has_colour = 1;
  for (const Region& r : regions) {
    for (int col = r.col0; col < r.col1; ++col) {
      for (int row = r.row0; row < r.row1; ++row) {
        for (int k = 0; k < r.points_per_cell; ++k) {
          if (out->count >= msg::kLabelledPointCapacity) {
            ADD_FAILURE() << "more points than one frame holds";
            return out;
          }
          msg::LabelledPoint& p = out->points[out->count++];
          p.x_m = static_cast<float>((col + 0.5) * kTerrainCellM);
          p.y_m = static_cast<float>((row + 0.5) * kTerrainCellM);
          p.r = r.rgb[0];
          p.g = r.rgb[1];
          p.b = r.rgb[2];
          p.label = r.label;
        }
      }
    }
  }
  return out;
}

const TerrainCell& cell_at(const TerrainLearner& l, int col, int row) {
  const TerrainCell* c = l.map().cell(col, row);
  EXPECT_NE(c, nullptr);
  static const TerrainCell kNone;
  return c != nullptr ? *c : kNone;
}

// The value sent for the cell at (col, row), or -1 when the batch does not have it.
int sent_value(const msg::CostCellBatch& batch, int col, int row) {
  for (std::uint16_t i = 0; i < batch.count; ++i) {
    const msg::CostCell& c = batch.cells[i];
    if (std::floor(c.x_m / kTerrainCellM) == col && std::floor(c.y_m / kTerrainCellM) == row)
      return c.cost;
  }
  return -1;
}

TEST(TerrainLearner, PureCellsFoundOneModelPerLabelAndAppearance) {
  TerrainLearner learner{TerrainLearnerParams{}};
  const auto points = frame({{5, 10, -2, 3, kGroundRgb, msg::PointLabel::kGround},
                             {20, 25, -2, 3, kGrassRgb, msg::PointLabel::kObstacle}});
  const TerrainFrameReport r = learner.learn(*points, true);
  EXPECT_TRUE(r.learned);
  EXPECT_EQ(r.points, 2 * 25 * 32);
  EXPECT_EQ(r.examples, 50);
  EXPECT_EQ(r.new_models, 2);
  const TerrainModelSet& set = learner.models();
  ASSERT_EQ(set.count, 2);
  EXPECT_FALSE(set.models[0].obstacle_class);
  EXPECT_FLOAT_EQ(set.models[0].examples, 25.0f);
  EXPECT_FLOAT_EQ(set.models[0].ground, 25.0f * 32.0f);
  EXPECT_TRUE(set.models[1].obstacle_class);
  EXPECT_FLOAT_EQ(set.models[1].obstacle, 25.0f * 32.0f);
  EXPECT_EQ(model_cost(set.models[0], learner.params()), 0);
  EXPECT_EQ(model_cost(set.models[1], learner.params()), 250);
  EXPECT_EQ(cell_at(learner, 7, 0).model, 0);
  EXPECT_EQ(cell_at(learner, 22, 0).model, 1);

  // No experience yet: the models say what the points say, and stereo has sent that.
  auto batch = std::make_unique<msg::CostCellBatch>();
  EXPECT_EQ(learner.publish(42, *batch), 0);
  EXPECT_EQ(batch->stamp_ns, 42);
}

TEST(TerrainLearner, AMixedCellIsNoExampleAndSendsNothing) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // 24 GROUND + 8 OBSTACLE points: 75 % < 95 %: no example, no model.
  const auto points = frame({{5, 6, 0, 1, kGroundRgb, msg::PointLabel::kGround, 24},
                             {5, 6, 0, 1, kGroundRgb, msg::PointLabel::kObstacle, 8}});
  const TerrainFrameReport r = learner.learn(*points, true);
  EXPECT_EQ(r.examples, 0);
  EXPECT_EQ(learner.models().count, 0);
  EXPECT_EQ(cell_at(learner, 5, 0).model, -1);
  EXPECT_EQ(learner.cell_value(cell_at(learner, 5, 0)), TerrainCell::kNotSent);
  auto batch = std::make_unique<msg::CostCellBatch>();
  EXPECT_EQ(learner.publish(0, *batch), 0);
}

TEST(TerrainLearner, AMixedCellIsLookedAtAgainAsItsPointsDouble) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // At 32 points 24 / 32 are ground (75 %), at 64 56 / 64 (87.5 %), at 128 120 / 128 (93.8 %),
  // at 256 248 / 256 (96.9 %): an example at last.
  learner.learn(*frame({{5, 6, 0, 1, kGroundRgb, msg::PointLabel::kGround, 24},
                        {5, 6, 0, 1, kGroundRgb, msg::PointLabel::kObstacle, 8}}),
                true);
  const int more[3] = {32, 64, 128};
  const int want_model[3] = {-1, -1, 0};
  for (int k = 0; k < 3; ++k) {
    learner.learn(*frame({{5, 6, 0, 1, kGroundRgb, msg::PointLabel::kGround, more[k]}}), true);
    EXPECT_EQ(cell_at(learner, 5, 0).model, want_model[k]) << k;
  }
  EXPECT_FLOAT_EQ(learner.models().models[0].ground, 248.0f);
  EXPECT_FLOAT_EQ(learner.models().models[0].obstacle, 8.0f);
}

TEST(TerrainLearner, ModelCountsAreHalvedTogetherBeforeAFloatStopsCounting) {
  TerrainLearner learner{TerrainLearnerParams{}};
  learner.learn(*frame({{5, 6, 0, 1, kGroundRgb, msg::PointLabel::kGround}}), true);
  TerrainModel& m = learner.models().models[0];
  m.ground = kModelLabelCap - 31.0f;  // the 32 points below take it past the cap
  m.obstacle = 20.0f;
  const float share = m.obstacle / (m.ground + m.obstacle);
  learner.learn(*frame({{5, 6, 0, 1, kGroundRgb, msg::PointLabel::kGround}}), true);
  EXPECT_LT(m.ground + m.obstacle, kModelLabelCap);
  EXPECT_FLOAT_EQ(m.obstacle, 10.0f);
  EXPECT_NEAR(m.obstacle / (m.ground + m.obstacle), share, 1e-6);
}

TEST(TerrainLearner, AnObstacleThatLooksLikeTheGroundGetsAModelOfItsOwn) {
  TerrainLearner learner{TerrainLearnerParams{}};
  const auto points = frame({{5, 8, 0, 3, kGroundRgb, msg::PointLabel::kGround},
                             {10, 13, 0, 3, kGroundRgb, msg::PointLabel::kObstacle}});
  learner.learn(*points, true);
  ASSERT_EQ(learner.models().count, 2);
  EXPECT_EQ(cell_at(learner, 6, 1).model, 0);
  EXPECT_EQ(cell_at(learner, 11, 1).model, 1);
  EXPECT_EQ(model_cost(learner.models().models[1], learner.params()), 250);
}

TEST(TerrainLearner, WhatTheVehicleLearnsInOnePlaceReachesEveryCellThatLooksAlike) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // Tall grass round the vehicle (x 0..6 m, y -1.2..1.2 m) and a patch far off (x 12..13 m):
  // one obstacle model.
  const auto points = frame({{0, 30, -6, 6, kGrassRgb, msg::PointLabel::kObstacle},
                             {60, 65, 0, 5, kGrassRgb, msg::PointLabel::kObstacle}});
  learner.learn(*points, true);
  ASSERT_EQ(learner.models().count, 1);
  auto batch = std::make_unique<msg::CostCellBatch>();
  EXPECT_EQ(learner.publish(0, *batch), 0);
  // Ten passes (0.35 m apart, past min_travel_m) with the whole footprint on it: driven = 10. Cost
  // = 250 * ((1 - t) * 1 + t * 0) with trust t = 10 / (10 + 20) = 1/3: 166.7 -> 167.
  for (int k = 0; k < 10; ++k)
    learner.drive(1.0 + 0.35 * k, 0.0, 0.0);
  EXPECT_FLOAT_EQ(learner.models().models[0].driven, 10.0f);
  EXPECT_EQ(learner.counters().passes, 10u);
  EXPECT_EQ(model_cost(learner.models().models[0], learner.params()), 167);
  EXPECT_EQ(geometry_cost(learner.models().models[0]), 250) << "the points alone still say 250";
  // 167 is 83 below the points' 250: all 360 + 25 cells of the model go out.
  ASSERT_EQ(learner.publish(1, *batch), 385);
  EXPECT_EQ(batch->source, msg::CostSource::kTerrainLearning);
  EXPECT_EQ(batch->frame, msg::MapFrame::kLocal);
  EXPECT_EQ(batch->stamp_ns, 1);
  EXPECT_EQ(batch->cells[0].evidence, 32);
  EXPECT_EQ(sent_value(*batch, 62, 2), 167) << "a cell never driven over hears it too";
  EXPECT_EQ(learner.publish(2, *batch), 0) << "nothing changed: nothing goes out again";
  // Trust stops at max_trust (0.8): after 1000 passes the cost is 250 * 0.2 = 50.
  learner.models().models[0].driven = 1000.0f;
  EXPECT_EQ(model_cost(learner.models().models[0], learner.params()), 50);
}

TEST(TerrainLearner, ABumpCountsAgainstTheObstacleModelOfItsCell) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // Grass the vehicle drives into (obstacle class), ground beyond it (x 6..8 m).
  const auto points = frame({{0, 30, -6, 6, kGrassRgb, msg::PointLabel::kObstacle},
                             {30, 40, -6, 6, kGroundRgb, msg::PointLabel::kGround}});
  learner.learn(*points, true);
  ASSERT_EQ(learner.models().count, 2);
  for (int k = 0; k < 10; ++k)
    learner.drive(1.0 + 0.35 * k, 0.0, 0.0);
  learner.bump(4.1, 0.1);
  learner.bump(4.1, 0.5);
  // driven 10, bumped 2 x 10 = 20: trust 30 / 50 = 0.6, found 20 / 30; geometry 1:
  // 250 * (0.4 * 1 + 0.6 * 2/3) = 200.
  EXPECT_FLOAT_EQ(learner.models().models[0].bumped, 20.0f);
  EXPECT_EQ(model_cost(learner.models().models[0], learner.params()), 200);
  // SPc repeats its bumper cells every cycle the bumper is pressed: within min_travel_m (0.3 m)
  // of the last counted one they count once.
  for (int k = 0; k < 20; ++k)
    learner.bump(4.1, 0.6);
  EXPECT_FLOAT_EQ(learner.models().models[0].bumped, 20.0f);
  // A bumper cell on the ground (the foot of what was hit) does not make all that ground
  // expensive; WM's contact source marks the cell.
  learner.bump(7.1, 0.1);
  EXPECT_FLOAT_EQ(learner.models().models[1].bumped, 0.0f);
  learner.bump(9.0, 0.0);   // in the map, no model there: nothing
  learner.bump(30.0, 0.0);  // off the map: nothing
  learner.bump(NAN, 0.0);   // not a position: nothing
  EXPECT_EQ(learner.counters().bump_cells, 2u);
}

TEST(TerrainLearner, ACornerOfTheFootprintTeachesNothing) {
  // The footprint at (1, 0) facing +x covers cell centres x 0.7..1.3, y -0.3..0.3: columns 3..6,
  // rows -2..1, 16 cells. Two of them (column 6, rows 0 and 1) are an obstacle model: 2 / 16 =
  // 12.5 % < 25 %. The ground model has the other 14: a pass worth 14 / 16.
  TerrainLearner learner{TerrainLearnerParams{}};
  const auto points = frame({{0, 6, -5, 5, kGroundRgb, msg::PointLabel::kGround},
                             {7, 10, -5, 5, kGroundRgb, msg::PointLabel::kGround},
                             {6, 7, -5, 0, kGroundRgb, msg::PointLabel::kGround},
                             {6, 7, 2, 5, kGroundRgb, msg::PointLabel::kGround},
                             {6, 7, 0, 2, kGrassRgb, msg::PointLabel::kObstacle}});
  learner.learn(*points, true);
  ASSERT_EQ(learner.models().count, 2);
  learner.drive(1.0, 0.0, 0.0);
  EXPECT_FLOAT_EQ(learner.models().models[0].driven, 14.0f / 16.0f);
  EXPECT_FLOAT_EQ(learner.models().models[1].driven, 0.0f);
  // The share is of all 16 cells under the footprint, modelled or not: the same two obstacle
  // cells with nothing known round them still teach nothing.
  TerrainLearner alone{TerrainLearnerParams{}};
  alone.learn(*frame({{6, 7, 0, 2, kGrassRgb, msg::PointLabel::kObstacle}}), true);
  ASSERT_EQ(alone.models().count, 1);
  alone.drive(1.0, 0.0, 0.0);
  EXPECT_FLOAT_EQ(alone.models().models[0].driven, 0.0f);
}

TEST(TerrainLearner, StandingStillOrTurningLearnsNothing) {
  TerrainLearner learner{TerrainLearnerParams{}};
  const auto points = frame({{5, 10, -2, 3, kGroundRgb, msg::PointLabel::kGround}});
  const TerrainFrameReport r = learner.learn(*points, false);
  EXPECT_FALSE(r.learned);
  EXPECT_EQ(r.points, 0);
  EXPECT_EQ(learner.models().count, 0);
  EXPECT_EQ(learner.counters().frames_not_learned, 1u);
  // A vehicle standing still passes once, not every cycle.
  learner.learn(*points, true);
  for (int k = 0; k < 5; ++k)
    learner.drive(1.5, 0.0, 0.0);
  EXPECT_EQ(learner.counters().passes, 1u);
}

TEST(TerrainLearner, AChangeGoesOutOnceItReachesSendDelta) {
  TerrainLearnerParams p;
  p.send_delta = 11;
  TerrainLearner learner{p};
  const auto points = frame({{0, 30, -6, 6, kGrassRgb, msg::PointLabel::kObstacle}});
  learner.learn(*points, true);
  auto batch = std::make_unique<msg::CostCellBatch>();
  ASSERT_EQ(learner.publish(0, *batch), 0);  // 250 each, as the points say
  // Pass k: cost 250 * 20 / (20 + k): 238 (12 below the points' 250), 227, 217, 208.
  const int want_cost[4] = {238, 227, 217, 208};
  const int want_sent[4] = {360, 360, 0, 360};  // 217 is only 10 below the 227 last sent
  for (int k = 0; k < 4; ++k) {
    learner.drive(1.0 + 0.35 * k, 0.0, 0.0);
    EXPECT_EQ(model_cost(learner.models().models[0], p), want_cost[k]) << k;
    EXPECT_EQ(learner.publish(k + 1, *batch), want_sent[k]) << k;
  }
  EXPECT_EQ(batch->cells[0].cost, 208);
  // Once sent, a cell follows its model even back to within send_delta of the points' 250: 76
  // bumps' worth (bumped 76, driven 4) give 250 (1 - 4 / (24 + 76)) = 240, 10 from 250, 32 from
  // the 208 sent.
  learner.models().models[0].bumped = 76.0f;
  EXPECT_EQ(model_cost(learner.models().models[0], p), 240);
  EXPECT_EQ(learner.publish(5, *batch), 360);
  EXPECT_EQ(batch->cells[0].cost, 240);
}

TEST(TerrainLearner, WhatDoesNotFitOneBatchFollowsNearestFirst) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // Grass 250 cells 1..2 m ahead (inside the 8 m round the vehicle that goes first) and 2500 cells
  // 10..20 m ahead, driven through elsewhere (cost 50): 2750 changed cells, 2048 a batch.
  learner.learn(*frame({{5, 10, -25, 25, kGrassRgb, msg::PointLabel::kObstacle}}), true);
  for (int col = 50; col < 100; col += 10)  // 500 cells, 16000 points a frame
    learner.learn(*frame({{col, col + 10, -25, 25, kGrassRgb, msg::PointLabel::kObstacle}}), true);
  ASSERT_EQ(learner.models().count, 1);
  learner.models().models[0].driven = 1000.0f;
  learner.drive(0.0, 0.0, 0.0);
  auto batch = std::make_unique<msg::CostCellBatch>();
  ASSERT_EQ(learner.publish(0, *batch), static_cast<int>(msg::kCostCellBatchCapacity));
  EXPECT_EQ(learner.counters().cells_deferred, 2750u - msg::kCostCellBatchCapacity);
  for (int row = -25; row < 25; ++row)
    EXPECT_EQ(sent_value(*batch, 7, row), 50) << "every near cell in the first batch, row " << row;
  // In square rings from the vehicle's cell (0, 0), ring r >= 50 holds the far cells of column r
  // (50 of them): the 1798 places left take rings 50..85 but for two cells of column 85.
  EXPECT_EQ(sent_value(*batch, 84, 24), 50);
  EXPECT_EQ(sent_value(*batch, 86, 0), -1);
  EXPECT_EQ(sent_value(*batch, 99, -25), -1);
  ASSERT_EQ(learner.publish(1, *batch), static_cast<int>(2750 - msg::kCostCellBatchCapacity));
  EXPECT_EQ(sent_value(*batch, 7, 0), -1);
  EXPECT_EQ(sent_value(*batch, 99, -25), 50);
  EXPECT_EQ(learner.publish(2, *batch), 0);
}

TEST(TerrainLearner, ThePoolHoldsKMaxTerrainModels) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // 36 colours, each R/G and R/B bin pair different (distance at least 2 > match_distance 1):
  // with R = 50, G = B = 217, 110, 64, 39, 23, 12 fall in ratio bins 1..6.
  const std::uint8_t channel[6] = {217, 110, 64, 39, 23, 12};
  std::uint8_t rgb[36][3];
  auto out = std::make_unique<msg::LabelledPoints>();
  out->has_colour = 1;
  for (int i = 0; i < 36; ++i) {
    rgb[i][0] = 50;
    rgb[i][1] = channel[i / 6];
    rgb[i][2] = channel[i % 6];
    for (int k = 0; k < 32; ++k) {
      msg::LabelledPoint& p = out->points[out->count++];
      p.x_m = static_cast<float>((i + 0.5) * kTerrainCellM);
      p.y_m = 0.1f;
      p.r = rgb[i][0];
      p.g = rgb[i][1];
      p.b = rgb[i][2];
      p.label = msg::PointLabel::kGround;
    }
  }
  const TerrainFrameReport r = learner.learn(*out, true);
  EXPECT_EQ(learner.models().count, kMaxTerrainModels);
  EXPECT_EQ(r.new_models, kMaxTerrainModels);
  EXPECT_EQ(r.pool_full, 36 - kMaxTerrainModels);
  EXPECT_EQ(cell_at(learner, 35, 0).model, -1) << "no room: it has no model and sends nothing";
}

TEST(TerrainLearner, TheMapScrollsWithTheVehicleAndForgetsWhatItLeaves) {
  TerrainLearner learner{TerrainLearnerParams{}};
  // Grass the vehicle has learnt to drive (cost 50): its 25 cells would go out...
  const auto points = frame({{5, 10, -2, 3, kGrassRgb, msg::PointLabel::kObstacle}});
  learner.learn(*points, true);
  learner.models().models[0].driven = 1000.0f;
  EXPECT_NE(learner.map().cell(7, 0), nullptr);
  learner.drive(30.0, 0.0, 0.0);  // the map now spans x 10..50 m
  EXPECT_EQ(learner.map().cell(7, 0), nullptr);
  auto batch = std::make_unique<msg::CostCellBatch>();
  EXPECT_EQ(learner.publish(0, *batch), 0) << "...but the map has forgotten them";
  EXPECT_EQ(learner.models().count, 1) << "the models stay";
  // Points beyond the map are counted and left out.
  const TerrainFrameReport r = learner.learn(*points, true);
  EXPECT_EQ(r.outside, 25 * 32);
}

TEST(TerrainLearner, ACycleAllocatesNothing) {
  TerrainLearner learner{TerrainLearnerParams{}};
  const auto points = frame({{0, 30, -4, 4, kGrassRgb, msg::PointLabel::kObstacle},
                             {30, 60, -4, 4, kGroundRgb, msg::PointLabel::kGround}});
  auto batch = std::make_unique<msg::CostCellBatch>();
  double x = 0.0;
  const std::uint64_t allocations = test::allocations_in_steady_state(3, 30, [&] {
    learner.learn(*points, true);
    learner.drive(x, 0.0, 0.0);
    learner.bump(x + 0.6, 0.0);
    learner.publish(0, *batch);
    x += 0.35;
  });
  EXPECT_EQ(allocations, 0u);
}

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / name).string();
}

TEST(TerrainModels, SavedAndLoadedBackExactly) {
  TerrainLearner learner{TerrainLearnerParams{}};
  const auto points = frame({{5, 10, -2, 3, kGroundRgb, msg::PointLabel::kGround},
                             {20, 25, -2, 3, kGrassRgb, msg::PointLabel::kObstacle}});
  learner.learn(*points, true);
  learner.drive(1.0, 0.0, 0.0);
  learner.models().models[1].bumped = 3.5f;
  const std::string path = temp_path("terrain_models_test.trvs");
  ASSERT_TRUE(save_terrain_models(path, learner.models()).ok());
  TerrainModelSet loaded;
  const rcs::SavedResult r = load_terrain_models(path, loaded);
  ASSERT_TRUE(r.ok()) << r.what();
  ASSERT_EQ(loaded.count, 2);
  for (int m = 0; m < 2; ++m) {
    const TerrainModel& a = learner.models().models[static_cast<std::size_t>(m)];
    const TerrainModel& b = loaded.models[static_cast<std::size_t>(m)];
    EXPECT_EQ(a.obstacle_class, b.obstacle_class);
    EXPECT_EQ(a.appearance.p, b.appearance.p);
    EXPECT_EQ(a.appearance.contrast, b.appearance.contrast);
    EXPECT_EQ(a.examples, b.examples);
    EXPECT_EQ(a.ground, b.ground);
    EXPECT_EQ(a.obstacle, b.obstacle);
    EXPECT_EQ(a.driven, b.driven);
    EXPECT_EQ(a.bumped, b.bumped);
  }
  std::filesystem::remove(path);
}

TEST(TerrainModels, ADamagedFileIsRefusedByNameAndChangesNothing) {
  TerrainModelSet set;
  set.count = 1;
  set.models[0].ground = 5.0f;
  const std::string path = temp_path("terrain_models_damaged.trvs");
  ASSERT_TRUE(save_terrain_models(path, set).ok());
  {  // flip a payload byte: the checksum catches it
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(rcs::kSavedHeaderSize + 10));
    f.put('\x55');
  }
  TerrainModelSet out;
  out.count = 7;  // must survive
  rcs::SavedResult r = load_terrain_models(path, out);
  EXPECT_EQ(r.error, rcs::SavedError::kPayloadChecksum);
  EXPECT_NE(std::string(r.what()).find(path), std::string::npos) << r.what();
  EXPECT_EQ(out.count, 7);

  // A well-formed file whose content is wrong: a class of 2.
  std::vector<std::byte> payload(4 + 4 * (kTerrainFeatureBins + 7));
  rcs::store_le16(payload.data(), 1);
  float two = 2.0f;
  std::memcpy(payload.data() + 4 + 4 * (kTerrainFeatureBins + 1), &two, 4);
  ASSERT_TRUE(rcs::save_file(path, rcs::SavedKind::kTerrainModels, 1, payload).ok());
  r = load_terrain_models(path, out);
  EXPECT_EQ(r.error, rcs::SavedError::kBadPayload);
  EXPECT_NE(std::string(r.what()).find("neither ground"), std::string::npos) << r.what();
  EXPECT_EQ(out.count, 7);
  // A colour-model file is no terrain model file.
  ASSERT_TRUE(rcs::save_file(path, rcs::SavedKind::kColourModels, 1, payload).ok());
  EXPECT_EQ(load_terrain_models(path, out).error, rcs::SavedError::kWrongKind);
  std::filesystem::remove(path);
  EXPECT_EQ(load_terrain_models(path, out).error, rcs::SavedError::kMissing);
}

}  // namespace
}  // namespace traverse::perception
