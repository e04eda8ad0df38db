// Confidence-based mapping and cost fusion of one cell (paper section 4; DESIGN.md section 6), with
// values worked out by hand from the default constants (docs/world-model.md has the same
// example), and the Welford height statistics against a direct two-pass computation.
#include "mapping/cells/fusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <random>
#include <utility>
#include <vector>

namespace traverse::mapping::cells {
namespace {

// The defaults: stereo vote 40, contrary 20; max 200; agree band 25.
const FusionParams kParams;

TEST(Confidence, FirstVoteAgreeingVotesAndTheCeiling) {
  SourceEvidence e;
  observe(e, 100, 40, 20, kParams);
  EXPECT_EQ(e.cost, 100);
  EXPECT_EQ(e.confidence, 40);
  observe(e, 110, 40, 20, kParams);  // agrees: (100*40 + 110*40 + 40) / 80 = 105 (rounded)
  EXPECT_EQ(e.cost, 105);
  EXPECT_EQ(e.confidence, 80);
  const int expected[] = {120, 160, 200, 200, 200};  // +40 each, clamped at max = 200
  for (int c : expected) {
    observe(e, 105, 40, 20, kParams);
    EXPECT_EQ(e.confidence, c);
  }
  EXPECT_EQ(e.cost, 105);
}

TEST(Confidence, ContraryVotesLowerItUntilTheNewClassWins) {
  SourceEvidence e{105, 200};
  // 220 is 115 away from 105 (band 25): each vote removes 20. Eight leave 40, which still holds
  // against a fresh vote of 40; the ninth leaves 20 < 40 and the new class takes the cell.
  for (int k = 1; k <= 8; ++k) {
    observe(e, 220, 40, 20, kParams);
    EXPECT_EQ(e.cost, 105) << k;
    EXPECT_EQ(e.confidence, 200 - 20 * k) << k;
  }
  observe(e, 220, 40, 20, kParams);
  EXPECT_EQ(e.cost, 220);
  EXPECT_EQ(e.confidence, 40);
}

TEST(Confidence, ClampsAtZeroWithoutWrapping) {
  SourceEvidence e{100, 30};
  observe(e, 200, 10, 50, kParams);  // 30 - 50 clamps to 0 (a uint8 wrap would give 236)
  EXPECT_EQ(e.cost, 200);
  EXPECT_EQ(e.confidence, 10);
  SourceEvidence big{0, 0};
  observe(big, 0, 255, 0, kParams);  // a vote above max enters at max
  EXPECT_EQ(big.confidence, 200);
}

TEST(Confidence, LethalIsItsOwnClass) {
  SourceEvidence e{kCostMaxTraversable, 100};
  observe(e, kCostLethal, 100, 50, kParams);  // 250 vs lethal: contrary, 100 - 50 = 50 < 100
  EXPECT_EQ(e.cost, kCostLethal);
  EXPECT_EQ(e.confidence, 100);
  observe(e, kCostLethal, 100, 50, kParams);
  EXPECT_EQ(e.cost, kCostLethal);
  EXPECT_EQ(e.confidence, 200);
}

TEST(Observe, RefusesCostsWithoutEvidenceAndKeepsLethalForContact) {
  MapCell cell;
  EXPECT_FALSE(observe(cell, Source::kStereo, kCostUnknown, kParams));
  EXPECT_FALSE(observe(cell, Source::kStereo, 251, kParams));
  EXPECT_FALSE(observe(cell, static_cast<Source>(7), 10, kParams));
  EXPECT_EQ(cell.evidence(Source::kStereo).confidence, 0);
  EXPECT_TRUE(observe(cell, Source::kStereo, kCostLethal, kParams));
  EXPECT_EQ(cell.evidence(Source::kStereo).cost, kCostMaxTraversable);  // only contact is lethal
  EXPECT_EQ(cell.evidence(Source::kStereo).confidence, 40);
  EXPECT_TRUE(observe(cell, Source::kContact, kCostLethal, kParams));
  EXPECT_EQ(cell.evidence(Source::kContact).cost, kCostLethal);
  EXPECT_EQ(cell.evidence(Source::kContact).confidence, 100);
}

TEST(Observe, ObstacleContraryGuardsAnObstacleBeliefAgainstGroundVotesOnly) {
  FusionParams p;
  p.sources[index_of(Source::kStereo)].obstacle_contrary = 10;
  // A fence seen head-on five times: stereo believes 250 at the ceiling, 200.
  MapCell fence;
  for (int k = 0; k < 5; ++k)
    ASSERT_TRUE(observe(fence, Source::kStereo, 250, p));
  ASSERT_EQ(fence.evidence(Source::kStereo).confidence, 200);
  // Seen edge-on, the same cell shows ground: each vote removes 10, not 20. Sixteen leave 40,
  // which still holds; the seventeenth (30 < 40) lets ground take the cell. With contrary alone
  // the ninth did (Confidence.ContraryVotesLowerItUntilTheNewClassWins).
  for (int k = 1; k <= 16; ++k) {
    ASSERT_TRUE(observe(fence, Source::kStereo, 0, p));
    EXPECT_EQ(fence.evidence(Source::kStereo).cost, 250) << k;
    EXPECT_EQ(fence.evidence(Source::kStereo).confidence, 200 - 10 * k) << k;
    EXPECT_EQ(fuse_cell(fence, p), 250) << k;
  }
  ASSERT_TRUE(observe(fence, Source::kStereo, 0, p));
  EXPECT_EQ(fence.evidence(Source::kStereo).cost, 0);
  EXPECT_EQ(fence.evidence(Source::kStereo).confidence, 40);

  // The other way round keeps `contrary`: ground believed at 200 gives way to an obstacle after
  // nine votes, as before.
  MapCell ground;
  for (int k = 0; k < 5; ++k)
    ASSERT_TRUE(observe(ground, Source::kStereo, 0, p));
  for (int k = 1; k <= 8; ++k) {
    ASSERT_TRUE(observe(ground, Source::kStereo, 250, p));
    EXPECT_EQ(ground.evidence(Source::kStereo).confidence, 200 - 20 * k) << k;
  }
  ASSERT_TRUE(observe(ground, Source::kStereo, 250, p));
  EXPECT_EQ(ground.evidence(Source::kStereo).cost, 250);

  // Rough ground (below kObstacleClassCost) is not an obstacle belief: a free vote removes 20.
  MapCell rough;
  rough.evidence(Source::kStereo) = {100, 200};
  ASSERT_TRUE(observe(rough, Source::kStereo, 0, p));
  EXPECT_EQ(rough.evidence(Source::kStereo).confidence, 180);
  // Nor does another source inherit it: colour's obstacle_contrary is 0, so its contrary (10).
  MapCell coloured;
  coloured.evidence(Source::kColour) = {250, 200};
  ASSERT_TRUE(observe(coloured, Source::kColour, 0, p));
  EXPECT_EQ(coloured.evidence(Source::kColour).confidence, 190);
}

MapCell cell_with(std::initializer_list<std::pair<Source, Cost>> evidence) {
  MapCell cell;
  for (auto [s, c] : evidence)
    cell.evidence(s) = {c, 50};
  return cell;
}

TEST(Fuse, NoEvidenceIsUnknown) {
  EXPECT_EQ(fuse_cell(MapCell{}, kParams), kCostUnknown);
}

TEST(Fuse, HandComputedWeightMixes) {
  // Weights: stereo 1, negative obstacle 1, colour 0.5, terrain learning 1, contact 3; every
  // source a plain weighted one, as shipped (RaiseOnlyAppearance covers raise_only).
  const FusionParams& mix = kParams;
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 100}}), mix), 100);
  // (100*1 + 40*0.5) / 1.5 = 80: colour alone would be 40, renormalising keeps the scale.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 100}, {Source::kColour, 40}}), mix), 80);
  // (200 + 100 + 0.5*50 + 0) / 3.5 = 92.86 -> 93
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 200},
                                 {Source::kNegativeObstacle, 100},
                                 {Source::kColour, 50},
                                 {Source::kTerrainLearning, 0}}),
                      mix),
            93);
  // The same with contact 0 (driven over): 325 / 6.5 = 50.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 200},
                                 {Source::kNegativeObstacle, 100},
                                 {Source::kColour, 50},
                                 {Source::kTerrainLearning, 0},
                                 {Source::kContact, 0}}),
                      mix),
            50);
  // (101 + 0.5*100) / 1.5 = 100.67 -> 101
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 101}, {Source::kColour, 100}}), mix), 101);
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 250}, {Source::kContact, 250}}), mix), 250);
}

TEST(Fuse, RaiseOnlyAppearance) {
  FusionParams p;
  p.sources[index_of(Source::kColour)].raise_only = true;
  // Colour, raise-only, cannot pull a stereo obstacle down: a green hedge that looks
  // like grass stays a hedge. Mixed in, it would be (250 + 0.5 * 20) / 1.5 = 173, below the
  // planner's blocked_cost of 200.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 250}, {Source::kColour, 20}}), p), 250);
  // It still raises: (100 + 0.5 * 250) / 1.5 = 150.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 100}, {Source::kColour, 250}}), p), 150);
  // Alone (beyond stereo range) it is the cost.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kColour, 20}}), p), 20);
  // Geometry that lowers still does: driving over it (contact 0, weight 3): (250 + 0) / 4 = 62.5,
  // with colour 20 as well (250 + 10 + 0) / 4.5 = 57.8, and the raise-only rule keeps 62.5 -> 63.
  EXPECT_EQ(
      fuse_cell(cell_with({{Source::kStereo, 250}, {Source::kColour, 20}, {Source::kContact, 0}}),
                p),
      63);
}

TEST(Fuse, FillOnlyColourCountsOnlyWhereNothingElseKnowsTheCell) {
  FusionParams p;
  p.sources[index_of(Source::kColour)].fill_only = true;
  // Beyond stereo range colour is the cost.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kColour, 20}}), p), 20);
  // Where stereo knows the cell colour is left out, whichever way it would pull: a ditch's floor
  // that looks like ground stays the negative obstacle it is, tall grass stays stereo's.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kNegativeObstacle, 250}, {Source::kColour, 0}}), p), 250);
  EXPECT_EQ(fuse_cell(cell_with({{Source::kStereo, 150}, {Source::kColour, 250}}), p), 150);
  // Driving over a cell (contact 0) is firm evidence too.
  EXPECT_EQ(fuse_cell(cell_with({{Source::kContact, 0}, {Source::kColour, 200}}), p), 0);
}

TEST(Fuse, EvidenceThresholdAndZeroWeights) {
  FusionParams p;
  p.min_evidence = 60;
  MapCell cell = cell_with({{Source::kStereo, 100}});  // confidence 50 < 60
  EXPECT_EQ(fuse_cell(cell, p), kCostUnknown);
  cell.evidence(Source::kStereo).confidence = 60;
  EXPECT_EQ(fuse_cell(cell, p), 100);
  p = FusionParams{};
  p.sources[index_of(Source::kColour)].weight = 0.0f;
  EXPECT_EQ(fuse_cell(cell_with({{Source::kColour, 30}}), p), kCostUnknown);
  EXPECT_EQ(fuse_cell(cell_with({{Source::kColour, 30}, {Source::kStereo, 90}}), p), 90);
}

TEST(Fuse, BumperMakesLethalAndDrivingOverUnlearnsIt) {
  MapCell cell = cell_with({{Source::kStereo, 0}});
  ASSERT_TRUE(observe(cell, Source::kContact, kCostLethal, kParams));
  ASSERT_TRUE(observe(cell, Source::kContact, kCostLethal, kParams));  // hit twice: 200
  EXPECT_EQ(fuse_cell(cell, kParams), kCostLethal);
  // Each footprint pass is a contrary vote of 50 against lethal: 150, 100, 50 < 60 -> free.
  driven_over(cell, kParams);
  driven_over(cell, kParams);
  EXPECT_EQ(fuse_cell(cell, kParams), kCostLethal);
  driven_over(cell, kParams);
  EXPECT_EQ(cell.evidence(Source::kContact).cost, kCostFree);
  EXPECT_EQ(cell.evidence(Source::kContact).confidence, 60);
  EXPECT_EQ(fuse_cell(cell, kParams), 0);
}

TEST(Fuse, DrivingThroughWhatStereoCallsAnObstacleLowersItsCost) {
  // Tall grass: stereo says 200. After one pass, (200*1 + 0*3) / 4 = 50.
  MapCell cell = cell_with({{Source::kStereo, 200}});
  EXPECT_EQ(fuse_cell(cell, kParams), 200);
  driven_over(cell, kParams);
  EXPECT_EQ(fuse_cell(cell, kParams), 50);
  driven_over(cell, kParams);
  EXPECT_EQ(cell.evidence(Source::kContact).confidence, 120);  // raised by experience
}

TEST(Fuse, ARepeatedNegativeBorderIsAFloorAndAWithdrawnOneFades) {
  FusionParams p;
  p.sources[index_of(Source::kNegativeObstacle)].floor_confidence = 120;  // 3 votes of 40
  // A ditch's edge: stereo sees ground there (0).
  MapCell edge = cell_with({{Source::kStereo, 0}});
  ASSERT_TRUE(observe(edge, Source::kNegativeObstacle, 250, p));
  EXPECT_EQ(fuse_cell(edge, p), 125);  // (0 + 250) / 2: one report is averaged
  ASSERT_TRUE(observe(edge, Source::kNegativeObstacle, 250, p));
  EXPECT_EQ(fuse_cell(edge, p), 125);  // confidence 80 < 120
  ASSERT_TRUE(observe(edge, Source::kNegativeObstacle, 250, p));
  EXPECT_EQ(edge.evidence(Source::kNegativeObstacle).confidence, 120);
  EXPECT_EQ(fuse_cell(edge, p), 250);  // the floor: above the planner's blocked_cost of 200
  // One look without the border takes back the contrary 20: 100 < 120, averaged again.
  ASSERT_TRUE(withdraw(edge, Source::kNegativeObstacle, p));
  EXPECT_EQ(edge.evidence(Source::kNegativeObstacle).confidence, 100);
  EXPECT_EQ(edge.evidence(Source::kNegativeObstacle).cost, 250);
  EXPECT_EQ(fuse_cell(edge, p), 125);

  // A stereo mismatch's one-frame drop: 40, then two withdrawals (20, then gone). The cell is
  // stereo's alone again; withdrawing what is not there changes nothing.
  MapCell grass = cell_with({{Source::kStereo, 10}});
  ASSERT_TRUE(observe(grass, Source::kNegativeObstacle, 250, p));
  EXPECT_EQ(fuse_cell(grass, p), 130);
  ASSERT_TRUE(withdraw(grass, Source::kNegativeObstacle, p));
  EXPECT_EQ(grass.evidence(Source::kNegativeObstacle).confidence, 20);
  ASSERT_TRUE(withdraw(grass, Source::kNegativeObstacle, p));
  EXPECT_EQ(grass.evidence(Source::kNegativeObstacle).confidence, 0);
  EXPECT_EQ(grass.evidence(Source::kNegativeObstacle).cost, kCostUnknown);
  EXPECT_EQ(fuse_cell(grass, p), 10);
  ASSERT_TRUE(withdraw(grass, Source::kNegativeObstacle, p));
  EXPECT_EQ(fuse_cell(grass, p), 10);

  // Without a floor (the default) the same three reports stay averaged; a bumper stays lethal.
  MapCell plain = cell_with({{Source::kStereo, 0}, {Source::kNegativeObstacle, 250}});
  plain.evidence(Source::kNegativeObstacle).confidence = 200;
  EXPECT_EQ(fuse_cell(plain, kParams), 125);
  EXPECT_EQ(fuse_cell(plain, p), 250);
  ASSERT_TRUE(observe(plain, Source::kContact, kCostLethal, p));
  EXPECT_EQ(fuse_cell(plain, p), kCostLethal);
}

TEST(HeightStats, SmallExactCase) {
  HeightStats h;
  for (float z : {1.0f, 2.0f, 3.0f, 4.0f})
    h.add(z);
  EXPECT_EQ(h.count, 4);
  EXPECT_FLOAT_EQ(h.mean, 2.5f);
  EXPECT_FLOAT_EQ(h.variance(), 1.25f);  // ((1.5^2 + 0.5^2) * 2) / 4
  EXPECT_FLOAT_EQ(h.min, 1.0f);
  EXPECT_FLOAT_EQ(h.max, 4.0f);
  HeightStats one;
  one.add(-0.3f);
  EXPECT_FLOAT_EQ(one.variance(), 0.0f);
  EXPECT_FLOAT_EQ(one.min, -0.3f);
  EXPECT_FLOAT_EQ(one.max, -0.3f);
}

TEST(HeightStats, WelfordMatchesTwoPass) {
  std::mt19937 rng(7);
  std::normal_distribution<float> z(12.0f, 0.15f);  // a large offset: where naive sums fail
  HeightStats h;
  std::vector<double> samples;
  for (int i = 0; i < 5000; ++i) {
    samples.push_back(z(rng));
    h.add(static_cast<float>(samples.back()));
  }
  double mean = 0.0;
  for (double s : samples)
    mean += s;
  mean /= static_cast<double>(samples.size());
  double ss = 0.0, lo = samples[0], hi = samples[0];
  for (double s : samples) {
    ss += (s - mean) * (s - mean);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  const double variance = ss / static_cast<double>(samples.size());
  EXPECT_NEAR(h.mean, mean, 1e-4);
  EXPECT_NEAR(h.variance(), variance, variance * 1e-3);
  EXPECT_FLOAT_EQ(h.min, static_cast<float>(lo));
  EXPECT_FLOAT_EQ(h.max, static_cast<float>(hi));
}

TEST(HeightStats, SaturatedCountKeepsFollowing) {
  HeightStats h;
  for (int i = 0; i < 70000; ++i)
    h.add(i % 2 == 0 ? 0.0f : 1.0f);
  EXPECT_EQ(h.count, HeightStats::kMaxCount);
  EXPECT_NEAR(h.mean, 0.5f, 1e-3);
  EXPECT_NEAR(h.variance(), 0.25f, 5e-3);  // bounded, not growing past saturation
}

TEST(HeightStats, CellKeepsGroundAndObstacleApartWithConfidence) {
  MapCell cell;
  add_height(cell, 0.1f, false, kParams);
  add_height(cell, 0.5f, true, kParams);
  add_height(cell, 0.7f, true, kParams);
  EXPECT_EQ(cell.ground.count, 1);
  EXPECT_EQ(cell.obstacle.count, 2);
  EXPECT_FLOAT_EQ(cell.obstacle.mean, 0.6f);
  EXPECT_EQ(cell.elevation_confidence, 12);  // 3 samples x vote 4
}

}  // namespace
}  // namespace traverse::mapping::cells
