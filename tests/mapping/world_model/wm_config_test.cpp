// The loader of config/world_model.toml (DESIGN.md section 6): the shipped file loads with the
// values it states, left-out keys keep their defaults, and each mistake is refused with the file,
// line and key, leaving the config untouched.
#include "mapping/world_model/wm_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace traverse::mapping::wm {
namespace {

TEST(WmConfig, ShippedFileLoads) {
  WorldModelConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(load_world_model_config(std::string(TRAVERSE_SOURCE_DIR) + "/config/world_model.toml",
                                      c, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(c.wm1.footprint.length_m, 0.9);
  EXPECT_DOUBLE_EQ(c.wm2.footprint.width_m, 0.7);
  EXPECT_DOUBLE_EQ(c.wm2.footprint.min_travel_m, 0.3);
  EXPECT_EQ(c.wm1.max_batches_per_input, 8);
  EXPECT_EQ(c.wm2.height_obstacle_cost, 128);
  EXPECT_EQ(c.memory.map_file, "maps/wm2_memory.trvs");
  EXPECT_TRUE(c.memory.a_priori_map.empty());
  EXPECT_DOUBLE_EQ(c.memory.prior_confidence_scale, 0.5);
  EXPECT_EQ(c.wm1.stereo_obstacle_contrary, 0);  // WM1 follows stereo as it is
  EXPECT_EQ(c.wm2.stereo_obstacle_contrary, 0);  // measured, off (docs/main-job.md, session 13)
}

TEST(WmConfig, TheStereoOverrideReplacesOnlyStereosObstacleContrary) {
  cells::FusionParams fusion;
  fusion.sources[cells::index_of(cells::Source::kColour)].obstacle_contrary = 3;
  WmCommonConfig node;
  const cells::FusionParams same = fusion_for(node, fusion);
  EXPECT_EQ(same.of(cells::Source::kStereo).obstacle_contrary, 0);
  node.stereo_obstacle_contrary = 10;
  const cells::FusionParams p = fusion_for(node, fusion);
  EXPECT_EQ(p.of(cells::Source::kStereo).obstacle_contrary, 10);
  EXPECT_EQ(p.of(cells::Source::kStereo).contrary, fusion.of(cells::Source::kStereo).contrary);
  EXPECT_EQ(p.of(cells::Source::kColour).obstacle_contrary, 3);
}

TEST(WmConfig, LeftOutKeysKeepDefaults) {
  WorldModelConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(
      parse_world_model_config("[footprint]\nlength_m = 1.2\n[wm2]\nmax_batches_per_input = 3\n"
                               "[memory]\na_priori_map = \"course.trvs\"\n",
                               "wm.toml", c, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(c.wm1.footprint.length_m, 1.2);
  EXPECT_DOUBLE_EQ(c.wm2.footprint.length_m, 1.2);
  EXPECT_DOUBLE_EQ(c.wm1.footprint.width_m, 0.7);
  EXPECT_EQ(c.wm1.max_batches_per_input, 8);
  EXPECT_EQ(c.wm2.max_batches_per_input, 3);
  EXPECT_EQ(c.memory.a_priori_map, "course.trvs");
  EXPECT_TRUE(c.memory.map_file.empty());
}

struct Bad {
  const char* text;
  int line;
  const char* key;
  const char* reason_part;
};

TEST(WmConfig, MistakesNameFileLineAndKey) {
  const Bad cases[] = {
      {"[footprint]\nlength_m = 0.0\n", 2, "length_m", ""},
      {"[footprint]\nwidth_m = \"wide\"\n", 2, "width_m", ""},
      {"[wm1]\nmax_batches_per_input = 0\n", 2, "max_batches_per_input", ""},
      {"[wm1]\nheight_obstacle_cost = 251\n", 2, "height_obstacle_cost", ""},
      {"[wm2]\nstereo_obstacle_contrary = 256\n", 2, "stereo_obstacle_contrary", ""},
      {"[wm1]\n\nfootprint_m = 1\n", 3, "footprint_m", ""},
      {"[memory]\nprior_confidence_scale = 0.0\n", 2, "prior_confidence_scale", "above 0"},
      {"[memory]\nprior_confidence_scale = 1.5\n", 2, "prior_confidence_scale", ""},
      {"[memory]\nmap_file = 3\n", 2, "map_file", ""},
      {"[memroy]\nmap_file = \"x\"\n", 1, "memroy", ""},
  };
  for (const Bad& b : cases) {
    WorldModelConfig c;
    c.memory.map_file = "unchanged";
    rcs::ConfigError error;
    EXPECT_FALSE(parse_world_model_config(b.text, "wm.toml", c, error)) << b.text;
    EXPECT_EQ(error.file, "wm.toml");
    EXPECT_EQ(error.line, b.line) << b.text << " -> " << error.to_string();
    EXPECT_EQ(error.key, b.key) << b.text << " -> " << error.to_string();
    EXPECT_NE(error.reason.find(b.reason_part), std::string::npos) << error.to_string();
    EXPECT_EQ(c.memory.map_file, "unchanged");
    EXPECT_EQ(c.wm1.max_batches_per_input, 8);
  }
}

TEST(WmConfig, MissingFileIsAnErrorAtLineZero) {
  WorldModelConfig c;
  rcs::ConfigError error;
  EXPECT_FALSE(load_world_model_config("/nonexistent/world_model.toml", c, error));
  EXPECT_EQ(error.line, 0);
  EXPECT_NE(error.to_string().find("world_model.toml"), std::string::npos);
}

}  // namespace
}  // namespace traverse::mapping::wm
