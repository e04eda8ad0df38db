// The colour classifier (paper section 3.1.2): the fusion equations and the cost exactly, P_ground
// for hand-built histograms, learning mode's entry, extension and exit with exact frame counts,
// learning switched off by obstacles, turning and standing still, the pool's replacement rule, a
// synthetic scene's classification accuracy, and no allocation per frame.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <numbers>

#include "perception/colour_model/colour_classifier.hpp"
#include "tests/perception/colour_model/color_scene.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

using namespace test_scene;

msg::LocalPose moving() {
  msg::LocalPose p;
  p.speed_mps = 1.0;
  p.valid = 1;
  return p;
}

int bin_of(Bgr c) {
  return colour_bin(c[2], c[1]);
}

TEST(Fusion, CostIsRoundedFromOneMinusP) {
  EXPECT_EQ(colour_cost(1.0F), 0);
  EXPECT_EQ(colour_cost(0.0F), 250);
  EXPECT_EQ(colour_cost(0.5F), 125);
  EXPECT_EQ(colour_cost(0.75F), 63);    // 62.5 rounds away from zero
  EXPECT_EQ(colour_cost(0.301F), 175);  // 174.75
  EXPECT_EQ(colour_cost(0.303F), 174);  // 174.25
  EXPECT_EQ(colour_cost(1.2F), 0);      // clamped
  EXPECT_EQ(colour_cost(-0.5F), 250);
}

TEST(Fusion, WeightGrowsByCUpToWMax) {
  EXPECT_FLOAT_EQ(next_fusion_weight(0.0F, 1.0F, 3.0F), 1.0F);
  EXPECT_FLOAT_EQ(next_fusion_weight(2.0F, 1.0F, 3.0F), 3.0F);
  EXPECT_FLOAT_EQ(next_fusion_weight(3.0F, 1.0F, 3.0F), 3.0F);
  EXPECT_FLOAT_EQ(next_fusion_weight(4.0F, 2.0F, 5.0F), 5.0F);  // capped, not 6
  EXPECT_FLOAT_EQ(fuse_probability(0.8F, 0.2F, 1.0F, 1.0F), 0.5F);
  EXPECT_FLOAT_EQ(fuse_probability(0.5F, 1.0F, 3.0F, 1.0F), 0.625F);
  EXPECT_FLOAT_EQ(fuse_probability(0.9F, 0.1F, 0.0F, 2.0F), 0.1F);  // w = 0: the new P
}

// The classifier's P_t over five frames of one colour whose P_ground is set by hand each frame
// (c = 1, w_max = 3; background sampling off and learning blocked so the models stay put).
TEST(Fusion, ClassifierFollowsTheHandComputedSequence) {
  ColourModelConfig config = scene_config();
  config.background_samples = 0;
  config.fusion_c = 1.0F;
  config.fusion_w_max = 3.0F;
  auto classifier = std::make_unique<ColourClassifier>(config);
  const Image image = paint([](int, int) { return kGrass; }, 0, 1);
  const int bin = bin_of(kGrass);
  ModelSet& m = classifier->models();
  m.ground_count = 1;
  const float p_in[5] = {0.8F, 0.2F, 0.5F, 1.0F, 0.0F};
  // P1 = 0.8 (w 0 -> 1); P2 = (0.8 + 0.2) / 2 = 0.5 (w -> 2); P3 = (2 * 0.5 + 0.5) / 3 = 0.5
  // (w -> 3); P4 = (3 * 0.5 + 1) / 4 = 0.625 (w stays 3); P5 = 3 * 0.625 / 4 = 0.46875.
  const float p_expect[5] = {0.8F, 0.5F, 0.5F, 0.625F, 0.46875F};
  const float w_expect[5] = {1.0F, 2.0F, 3.0F, 3.0F, 3.0F};
  const int cost_expect[5] = {50, 125, 125, 94, 133};  // 93.75 and 132.8125 rounded
  auto batch = std::make_unique<msg::CostCellBatch>();
  msg::LocalPose still;  // stationary: learning is off
  for (int f = 0; f < 5; ++f) {
    m.ground[0].histogram.clear();
    m.background.histogram.clear();
    m.ground[0].histogram[bin] = p_in[f];
    m.background.histogram[bin] = 1.0F - p_in[f];
    const ColourFrameReport r = classifier->process(image.view(), still, false, 0, *batch);
    ASSERT_TRUE(r.ok);
    EXPECT_EQ(r.blocked, kBlockedStationary);
    EXPECT_FLOAT_EQ(classifier->probabilities()[0], p_expect[f]) << "frame " << f + 1;
    EXPECT_FLOAT_EQ(classifier->probabilities()[kReducedPixels - 1], p_expect[f]);
    EXPECT_FLOAT_EQ(classifier->fusion_weight(), w_expect[f]);
    EXPECT_EQ(classifier->costs()[5000], cost_expect[f]);
    ASSERT_GT(batch->count, 0);
    for (int i = 0; i < batch->count; ++i)
      ASSERT_EQ(batch->cells[i].cost, cost_expect[f]);
  }
}

TEST(GroundProbability, HandBuiltHistograms) {
  ModelSet m;
  const int b1 = colour_bin(10, 10), b2 = colour_bin(100, 10), b3 = colour_bin(10, 100),
            b4 = colour_bin(200, 200), b5 = colour_bin(250, 10);
  m.ground_count = 2;
  m.ground[0].histogram[b1] = 0.6F;
  m.ground[0].histogram[b2] = 0.4F;
  m.ground[1].histogram[b1] = 0.2F;
  m.ground[1].histogram[b3] = 0.8F;
  m.background.histogram[b1] = 0.2F;
  m.background.histogram[b2] = 0.6F;
  m.background.histogram[b4] = 0.2F;
  EXPECT_FLOAT_EQ(ground_probability(m, 10, 10, 0.5F), 0.75F);  // max(0.6/0.8, 0.2/0.4)
  EXPECT_FLOAT_EQ(ground_probability(m, 100, 10, 0.5F), 0.4F);  // max(0.4/1.0, 0/0.6)
  EXPECT_FLOAT_EQ(ground_probability(m, 10, 100, 0.5F), 1.0F);  // 0.8/0.8
  EXPECT_FLOAT_EQ(ground_probability(m, 200, 200, 0.5F), 0.0F);
  EXPECT_FLOAT_EQ(ground_probability(m, 250, 10, 0.5F), 0.5F);  // no model knows it
  EXPECT_FLOAT_EQ(ground_probability(m, 250, 10, 0.25F), 0.25F);
  // An a priori obstacle model raises N_background where it is larger; a ground prior competes.
  m.prior_count = 2;
  m.priors[0].model_class = ModelClass::kObstacle;
  m.priors[0].histogram[b1] = 0.6F;
  m.priors[1].model_class = ModelClass::kGround;
  m.priors[1].histogram[b5] = 1.0F;
  EXPECT_FLOAT_EQ(ground_probability(m, 10, 10, 0.5F), 0.5F);  // max(0.6/1.2, 0.2/0.8)
  EXPECT_FLOAT_EQ(ground_probability(m, 250, 10, 0.5F), 1.0F);
  EXPECT_FLOAT_EQ(ground_probability_bin(0.0F, 0.0F, 0.3F), 0.3F);
}

TEST(Histogram, DistanceAndFusion) {
  ColourHistogram a, b;
  a.add(60, 140);
  b.add(120, 70);
  ASSERT_TRUE(a.normalise());
  ASSERT_TRUE(b.normalise());
  EXPECT_DOUBLE_EQ(histogram_distance(a, a), 0.0);
  EXPECT_DOUBLE_EQ(histogram_distance(a, b), 1.0);
  ColourHistogram mix;
  for (int i = 0; i < 7; ++i)
    mix.add(60, 140);
  for (int i = 0; i < 3; ++i)
    mix.add(120, 70);
  mix.normalise();
  EXPECT_NEAR(histogram_distance(a, mix), std::sqrt(1.0 - std::sqrt(0.7)), 1e-6);
  float w = 1.0F;
  ColourHistogram model = a;
  fuse_histogram(model, w, b, 1.0F, 20.0F);
  EXPECT_FLOAT_EQ(model[colour_bin(60, 140)], 0.5F);
  EXPECT_FLOAT_EQ(model[colour_bin(120, 70)], 0.5F);
  EXPECT_FLOAT_EQ(w, 2.0F);
  ColourHistogram empty;
  EXPECT_FALSE(empty.normalise());
}

class Learning : public ::testing::Test {
 protected:
  void SetUp() override {
    classifier_ = std::make_unique<ColourClassifier>(scene_config());
    batch_ = std::make_unique<msg::CostCellBatch>();
  }
  ColourFrameReport frame(const Image& image, msg::LocalPose pose = moving(),
                          bool obstacles = false) {
    const ColourFrameReport r = classifier_->process(image.view(), pose, obstacles, 0, *batch_);
    EXPECT_TRUE(r.ok);
    return r;
  }
  std::unique_ptr<ColourClassifier> classifier_;
  std::unique_ptr<msg::CostCellBatch> batch_;
};

// Ground turns from green grass to brown dirt over three frames (30 %, 60 %, 100 % dirt in a
// dither): learning mode starts at the first, is extended by each more different histogram, and
// ends learning_frames (3) frames after the last extension with a model of the pure dirt.
TEST_F(Learning, GrassToDirtEntryExtensionExit) {
  const Image grass = ground_scene(kGrass, kDirt, 0);
  const Image dirt30 = ground_scene(kGrass, kDirt, 3);
  const Image dirt60 = ground_scene(kGrass, kDirt, 6);
  const Image dirt = ground_scene(kGrass, kDirt, 10);

  ColourFrameReport r = frame(grass);  // frame 1
  EXPECT_EQ(r.update, GroundUpdate::kFirstModel);
  EXPECT_GT(r.trapezoid_pixels, 5000);
  EXPECT_FALSE(r.background_from_labels);
  for (int f = 2; f <= 3; ++f) {
    r = frame(grass);
    EXPECT_EQ(r.update, GroundUpdate::kUpdated) << f;
    EXPECT_EQ(r.model, 0);
    EXPECT_NEAR(r.distance, 0.0, 1e-3);
    EXPECT_TRUE(r.background_from_labels);  // the sky was labelled background
  }
  r = frame(dirt30);  // frame 4
  EXPECT_EQ(r.update, GroundUpdate::kLearningStarted);
  EXPECT_NEAR(r.distance, std::sqrt(1.0 - std::sqrt(0.7)), 0.03);
  EXPECT_TRUE(r.learning);
  EXPECT_EQ(r.learning_frames_left, 3);
  r = frame(dirt60);  // frame 5
  EXPECT_EQ(r.update, GroundUpdate::kLearningExtended);
  EXPECT_EQ(r.learning_frames_left, 3);
  r = frame(dirt);  // frame 6
  EXPECT_EQ(r.update, GroundUpdate::kLearningExtended);
  EXPECT_NEAR(r.distance, 1.0, 1e-6);
  r = frame(dirt);  // frame 7: as different, not more
  EXPECT_EQ(r.update, GroundUpdate::kLearningContinued);
  EXPECT_EQ(r.learning_frames_left, 2);
  r = frame(dirt);  // frame 8
  EXPECT_EQ(r.update, GroundUpdate::kLearningContinued);
  EXPECT_EQ(r.learning_frames_left, 1);
  EXPECT_EQ(classifier_->models().ground_count, 1);
  r = frame(dirt);  // frame 9: learning mode ends
  EXPECT_EQ(r.update, GroundUpdate::kModelCreated);
  EXPECT_EQ(r.model, 1);
  EXPECT_FALSE(r.learning);
  ASSERT_EQ(classifier_->models().ground_count, 2);
  // The new model is the most different histogram: all dirt.
  EXPECT_FLOAT_EQ(classifier_->models().ground[1].histogram[bin_of(kDirt)], 1.0F);
  r = frame(dirt);  // frame 10: dirt now matches its own model
  EXPECT_EQ(r.update, GroundUpdate::kUpdated);
  EXPECT_EQ(r.model, 1);
  // Dirt in the trapezoid is ground now.
  EXPECT_GT(classifier_->probabilities()[90 * kReducedWidth + 64], 0.5F);
}

// Without extensions the candidate is the first non-matching histogram, and matching frames in
// between count down learning mode too.
TEST_F(Learning, EndsWithTheFirstCandidateWhenNothingIsMoreDifferent) {
  const Image grass = ground_scene(kGrass, kDirt, 0);
  const Image dirt30 = ground_scene(kGrass, kDirt, 3);
  frame(grass);
  EXPECT_EQ(frame(dirt30).update, GroundUpdate::kLearningStarted);
  EXPECT_EQ(frame(grass).update, GroundUpdate::kUpdated);
  EXPECT_EQ(frame(grass).update, GroundUpdate::kUpdated);
  const ColourFrameReport r = frame(grass);
  EXPECT_EQ(r.update, GroundUpdate::kModelCreated);
  ASSERT_EQ(classifier_->models().ground_count, 2);
  EXPECT_NEAR(classifier_->models().ground[1].histogram[bin_of(kDirt)], 0.3F, 0.02F);
}

TEST_F(Learning, OffForObstaclesTurningAndStandingStill) {
  const Image grass = ground_scene(kGrass, kDirt, 0);
  const Image dirt = ground_scene(kGrass, kDirt, 10);
  frame(grass);
  const ColourHistogram before = classifier_->models().ground[0].histogram;

  msg::LocalPose turning = moving();
  turning.yaw_rate_rad_s = 11.0 * std::numbers::pi / 180.0;
  msg::LocalPose turning_back = turning;
  turning_back.yaw_rate_rad_s = -turning.yaw_rate_rad_s;
  msg::LocalPose still = moving();
  still.speed_mps = 0.0;
  struct Case {
    msg::LocalPose pose;
    bool obstacles;
    std::uint8_t expect;
  };
  const Case cases[] = {{moving(), true, kBlockedObstacles},
                        {turning, false, kBlockedTurning},
                        {turning_back, false, kBlockedTurning},
                        {still, false, kBlockedStationary},
                        {still, true, kBlockedStationary | kBlockedObstacles}};
  for (const Case& c : cases) {
    const ColourFrameReport r = frame(dirt, c.pose, c.obstacles);
    EXPECT_EQ(r.blocked, c.expect);
    EXPECT_EQ(r.update, GroundUpdate::kNone);
    EXPECT_FALSE(r.learning);
    EXPECT_EQ(classifier_->models().ground_count, 1);
    for (int b = 0; b < kColourBinCount; ++b)
      ASSERT_EQ(classifier_->models().ground[0].histogram[b], before[b]);
  }
  // 9 degrees per second is below the limit: learning mode starts.
  msg::LocalPose gentle = moving();
  gentle.yaw_rate_rad_s = 9.0 * std::numbers::pi / 180.0;
  ColourFrameReport r = frame(dirt, gentle);
  EXPECT_EQ(r.blocked, kLearningAllowed);
  EXPECT_EQ(r.update, GroundUpdate::kLearningStarted);
  // Blocked frames pause learning mode: no count-down.
  r = frame(dirt, still);
  EXPECT_TRUE(r.learning);
  EXPECT_EQ(r.learning_frames_left, 3);
  r = frame(dirt, moving(), true);
  EXPECT_EQ(r.learning_frames_left, 3);
  EXPECT_EQ(frame(dirt).learning_frames_left, 2);
}

TEST(LearningPool, FullPoolReplacesTheLeastUsedModel) {
  for (const bool replace : {true, false}) {
    ColourModelConfig config = scene_config();
    config.max_ground_models = 2;
    config.learning_frames = 1;
    config.replace_when_full = replace;
    auto classifier = std::make_unique<ColourClassifier>(config);
    auto batch = std::make_unique<msg::CostCellBatch>();
    auto run = [&](const Image& image) {
      return classifier->process(image.view(), moving(), false, 0, *batch);
    };
    const Image grass = ground_scene(kGrass, kDirt, 0);
    const Image dirt = ground_scene(kGrass, kDirt, 10);
    const Image lime = ground_scene(kLime, kDirt, 0);
    EXPECT_EQ(run(grass).update, GroundUpdate::kFirstModel);
    EXPECT_EQ(run(dirt).update, GroundUpdate::kLearningStarted);
    EXPECT_EQ(run(dirt).update, GroundUpdate::kModelCreated);
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(run(grass).update, GroundUpdate::kUpdated);  // grass: 4 uses, dirt: 1
    if (replace) {
      EXPECT_EQ(run(lime).update, GroundUpdate::kLearningStarted);
      const ColourFrameReport r = run(lime);
      EXPECT_EQ(r.update, GroundUpdate::kModelReplaced);
      EXPECT_EQ(r.model, 1);
      EXPECT_FLOAT_EQ(classifier->models().ground[1].histogram[bin_of(kLime)], 1.0F);
      EXPECT_FLOAT_EQ(classifier->models().ground[0].histogram[bin_of(kGrass)], 1.0F);
    } else {
      EXPECT_EQ(run(lime).update, GroundUpdate::kNone);  // the paper's rule
      EXPECT_FALSE(classifier->learning());
    }
    EXPECT_EQ(classifier->models().ground_count, 2);
  }
}

// Ground colour A (grass) below the horizon, background colour B (sky) above it, a mulch path C
// to the right that only the a priori mulch model knows, and an orange fence on the left known
// from the a priori fence model. Region edges fall inside 5 x 5 blocks, so some reduced pixels
// mix two colours. Labels are judged at each reduced pixel's block centre; an unknown colour
// (P = 0.5) counts as wrong either way.
Image labelled_scene(std::uint64_t seed) {
  return paint(
      [](int u, int v) {
        if (v < kHorizon)
          return kSky;
        if (u >= 22 && u < 143 && v >= 152 && v < 298)
          return kOrange;
        if (u >= 443 && u < 598 && v >= 201)
          return kMulch;
        return kGrass;
      },
      8, seed);
}

bool is_ground_at(int u, int v) {
  if (v < kHorizon)
    return false;
  return !(u >= 22 && u < 143 && v >= 152 && v < 298);
}

TEST(Scene, ClassificationAccuracyOnKnownLabels) {
  auto classifier = std::make_unique<ColourClassifier>(scene_config());
  ModelSet& m = classifier->models();
  m.priors[0] = make_synthetic_prior("mulch", ModelClass::kGround, 40, 60, 90, 10, 20000, 1);
  m.priors[1] =
      make_synthetic_prior("orange_fence", ModelClass::kObstacle, 30, 110, 240, 10, 20000, 3);
  m.prior_count = 2;
  auto batch = std::make_unique<msg::CostCellBatch>();
  for (std::uint64_t f = 1; f <= 6; ++f) {
    const Image image = labelled_scene(f);
    ASSERT_TRUE(classifier->process(image.view(), moving(), false, 0, *batch).ok);
  }
  int correct = 0, ground = 0, ground_correct = 0, background_correct = 0;
  for (int v = 0; v < kReducedHeight; ++v) {
    for (int u = 0; u < kReducedWidth; ++u) {
      const bool truth = is_ground_at(5 * u + 2, 5 * v + 2);
      const float p = classifier->probabilities()[v * kReducedWidth + u];
      const bool said = p > 0.5F;
      correct += (truth && p > 0.5F) || (!truth && p < 0.5F) ? 1 : 0;
      ground += truth ? 1 : 0;
      ground_correct += truth && said ? 1 : 0;
      background_correct += !truth && p < 0.5F ? 1 : 0;
    }
  }
  const double accuracy = static_cast<double>(correct) / kReducedPixels;
  std::printf("colour classification accuracy %.4f (ground %.4f, background %.4f), %d cells\n",
              accuracy, static_cast<double>(ground_correct) / ground,
              static_cast<double>(background_correct) / (kReducedPixels - ground), batch->count);
  EXPECT_GE(accuracy, 0.95);
  // The mulch path is ground (a priori), the fence and sky are not.
  EXPECT_GT(classifier->probabilities()[80 * kReducedWidth + 104], 0.5F);  // path
  EXPECT_LT(classifier->probabilities()[40 * kReducedWidth + 16], 0.5F);   // fence
  EXPECT_LT(classifier->probabilities()[5 * kReducedWidth + 64], 0.5F);    // sky
  EXPECT_GT(batch->count, 100);
}

TEST(Scene, NoAllocationPerFrame) {
  ASSERT_TRUE(test::allocation_counting_active());
  ColourModelConfig config = scene_config();
  config.obstacle_cost = 150;  // upright placement's per-column runs too
  auto classifier = std::make_unique<ColourClassifier>(config);
  auto batch = std::make_unique<msg::CostCellBatch>();
  const Image images[3] = {labelled_scene(1), ground_scene(kGrass, kDirt, 6),
                           ground_scene(kGrass, kDirt, 10)};
  int i = 0;
  msg::LocalPose pose = moving();
  const std::uint64_t allocations = test::allocations_in_steady_state(3, 12, [&] {
    pose.x_m += 0.2;
    pose.yaw_rad += 0.01;
    classifier->process(images[i++ % 3].view(), pose, false, 0, *batch);
  });
  EXPECT_EQ(allocations, 0U);
  EXPECT_GE(classifier->models().ground_count, 2);  // learning paths ran too
}

TEST(Scene, WrongImageSizeIsAnErrorValue) {
  auto classifier = std::make_unique<ColourClassifier>(scene_config());
  auto batch = std::make_unique<msg::CostCellBatch>();
  std::vector<std::uint8_t> small(320 * 240 * 3);
  const ColourFrameReport r =
      classifier->process(BgrView{small.data(), 320, 240, 960}, moving(), false, 0, *batch);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(batch->count, 0);
}

}  // namespace
}  // namespace traverse::perception
