// The fusion constants' config file: the shipped file loads with its documented values, keys
// left out keep the defaults, and each mistake names the file, line and key and changes nothing.
#include "mapping/cells/fusion_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace traverse::mapping::cells {
namespace {

TEST(FusionConfig, ShippedFileLoads) {
  FusionParams p;
  p.max_confidence = 1;  // must be overwritten by the file
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_fusion_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/mapping.toml", p, error))
      << error.to_string();
  EXPECT_EQ(p.max_confidence, 200);
  EXPECT_EQ(p.min_evidence, 1);
  EXPECT_EQ(p.agree_band, 25);
  EXPECT_EQ(p.drive_vote, 60);
  EXPECT_EQ(p.elevation_vote, 4);
  EXPECT_FLOAT_EQ(p.of(Source::kStereo).weight, 1.0f);
  EXPECT_FLOAT_EQ(p.of(Source::kColour).weight, 0.5f);
  EXPECT_EQ(p.of(Source::kColour).vote, 20);
  EXPECT_FALSE(p.of(Source::kColour).raise_only);
  EXPECT_TRUE(p.of(Source::kColour).fill_only);
  EXPECT_FALSE(p.of(Source::kStereo).fill_only);
  EXPECT_FALSE(p.of(Source::kStereo).raise_only);
  EXPECT_EQ(p.of(Source::kStereo).contrary, 20);
  EXPECT_EQ(p.of(Source::kStereo).obstacle_contrary, 0);  // measured, off (main-job.md, session 13)
  EXPECT_EQ(p.of(Source::kNegativeObstacle).obstacle_contrary, 0);
  EXPECT_EQ(p.of(Source::kTerrainLearning).contrary, 15);
  EXPECT_FLOAT_EQ(p.of(Source::kContact).weight, 3.0f);
  EXPECT_EQ(p.of(Source::kContact).vote, 100);
  EXPECT_EQ(p.of(Source::kNegativeObstacle).contrary, 20);
  EXPECT_EQ(p.of(Source::kNegativeObstacle).floor_confidence, 200);  // measured (main-job.md)
  ASSERT_TRUE(parse_fusion_config("[sources.negative_obstacle]\nfloor_confidence = 120\n", "m.toml",
                                  p, error))
      << error.to_string();
  EXPECT_EQ(p.of(Source::kNegativeObstacle).floor_confidence, 120);
}

TEST(FusionConfig, KeysLeftOutKeepTheDefaults) {
  FusionParams p;
  const FusionParams defaults;
  rcs::ConfigError error;
  ASSERT_TRUE(parse_fusion_config("[sources.colour]\nweight = 2\n", "m.toml", p, error))
      << error.to_string();
  EXPECT_FLOAT_EQ(p.of(Source::kColour).weight, 2.0f);
  EXPECT_EQ(p.of(Source::kColour).vote, defaults.of(Source::kColour).vote);
  EXPECT_FLOAT_EQ(p.of(Source::kStereo).weight, defaults.of(Source::kStereo).weight);
  EXPECT_EQ(p.max_confidence, defaults.max_confidence);
  ASSERT_TRUE(parse_fusion_config("", "empty.toml", p, error));
}

void expect_error(const char* text, const std::string& message) {
  FusionParams p;
  p.agree_band = 77;  // a marker that must survive the failed load
  rcs::ConfigError error;
  EXPECT_FALSE(parse_fusion_config(text, "m.toml", p, error)) << text;
  EXPECT_EQ(error.to_string(), message) << text;
  EXPECT_EQ(p.agree_band, 77);
}

TEST(FusionConfig, UnknownTopLevelKey) {
  expect_error("[fusion]\nmax = 3\n",
               "m.toml:1:2: key 'fusion': unknown key (allowed: confidence, experience, "
               "elevation, sources)");
}

TEST(FusionConfig, UnknownSource) {
  expect_error("[sources.sonar]\nweight = 1\n",
               "m.toml:1:10: key 'sonar': unknown key (allowed: stereo, negative_obstacle, "
               "colour, terrain_learning, contact)");
}

TEST(FusionConfig, UnknownSourceKey) {
  expect_error("[sources.stereo]\nweigth = 1\n",
               "m.toml:2:1: key 'weigth': unknown key (allowed: weight, vote, contrary, "
               "obstacle_contrary, raise_only, fill_only, floor_confidence)");
}

TEST(FusionConfig, NegativeWeight) {
  expect_error("[sources.stereo]\nweight = -1.0\n",
               "m.toml:2:10: key 'weight': must be in 0..100 (got -1)");
}

TEST(FusionConfig, WeightNotANumber) {
  expect_error("[sources.contact]\nweight = \"high\"\n",
               "m.toml:2:10: key 'weight': must be a number (got string)");
}

TEST(FusionConfig, ZeroVote) {
  expect_error("[sources.colour]\nvote = 0\n", "m.toml:2:8: key 'vote': must be in 1..255 (got 0)");
}

TEST(FusionConfig, FractionalVote) {
  expect_error("[experience]\ndrive_vote = 2.5\n",
               "m.toml:2:14: key 'drive_vote': must be an integer (got floating-point number)");
}

TEST(FusionConfig, ConfidenceMaxOutOfRange) {
  expect_error("[confidence]\nmax = 300\n", "m.toml:2:7: key 'max': must be in 1..255 (got 300)");
}

TEST(FusionConfig, VoteAboveMax) {
  expect_error("[confidence]\nmax = 50\n[sources.stereo]\nvote = 60\n",
               "m.toml:4:8: key 'vote': must not exceed confidence.max (50)");
}

TEST(FusionConfig, ObstacleContraryOutOfRange) {
  expect_error("[sources.stereo]\nobstacle_contrary = 256\n",
               "m.toml:2:21: key 'obstacle_contrary': must be in 0..255 (got 256)");
}

TEST(FusionConfig, FloorConfidenceAboveMax) {
  // Confidences never pass max, so such a floor would never apply: say so.
  expect_error("[sources.negative_obstacle]\nfloor_confidence = 201\n",
               "m.toml:2:20: key 'floor_confidence': must not exceed confidence.max (200)");
}

TEST(FusionConfig, MinEvidenceAboveMax) {
  expect_error("[confidence]\nmin_evidence = 250\n",
               "m.toml:2:16: key 'min_evidence': must not exceed confidence.max (200)");
}

TEST(FusionConfig, MaxBelowADefaultVote) {
  // Contact's default vote is 100.
  expect_error("[confidence]\nmax = 80\n", "m.toml:2:7: key 'max': is below a default vote (100)");
}

TEST(FusionConfig, AgreeBandOutOfRange) {
  expect_error("[confidence]\nagree_band = 251\n",
               "m.toml:2:14: key 'agree_band': must be in 0..250 (got 251)");
}

TEST(FusionConfig, AllWeightsZero) {
  expect_error(
      "[sources.stereo]\nweight = 0\n[sources.negative_obstacle]\nweight = 0\n"
      "[sources.colour]\nweight = 0\n[sources.terrain_learning]\nweight = 0\n"
      "[sources.contact]\nweight = 0\n",
      "m.toml:1:1: at least one source weight must be above 0");
}

TEST(FusionConfig, SourceIsNotATable) {
  expect_error("[sources]\nstereo = 3\n",
               "m.toml:2:10: key 'stereo': must be a table (got integer)");
}

TEST(FusionConfig, SyntaxErrorHasALine) {
  FusionParams p;
  rcs::ConfigError error;
  EXPECT_FALSE(parse_fusion_config("[confidence]\nmax = = 3\n", "m.toml", p, error));
  EXPECT_EQ(error.file, "m.toml");
  EXPECT_EQ(error.line, 2);
}

TEST(FusionConfig, MissingFileIsAnErrorAtLineZero) {
  FusionParams p;
  rcs::ConfigError error;
  EXPECT_FALSE(load_fusion_config("/nonexistent/mapping.toml", p, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_EQ(error.file, "/nonexistent/mapping.toml");
}

}  // namespace
}  // namespace traverse::mapping::cells
