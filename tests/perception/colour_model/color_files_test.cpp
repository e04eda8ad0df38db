// Colour model files and the config (paper section 3.1.2: a priori models of mulch, white lime and
// orange fences; DESIGN.md section 6: versioned, checksummed files, a damaged one refused with its
// message): the committed a priori files load and are what the documented generator makes, damaged
// files are refused, learned models survive a save and a load, and config mistakes are reported
// with file:line and key.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>

#include "perception/colour_model/colour_classifier.hpp"
#include "perception/colour_model/colour_model_config.hpp"
#include "perception/colour_model/model_set.hpp"
#include "tests/perception/colour_model/color_scene.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::perception {
namespace {

const std::string kSource = TRAVERSE_SOURCE_DIR;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int peak_bin(const ColourHistogram& h) {
  int best = 0;
  for (int i = 1; i < kColourBinCount; ++i)
    best = h[i] > h[best] ? i : best;
  return best;
}

// The generator's parameters for the committed files (docs/color-model.md lists the commands).
struct PriorSpec {
  const char* file;
  const char* name;
  ModelClass model_class;
  int b, g, r;
  std::uint64_t seed;
};
constexpr PriorSpec kPriors[] = {
    {"mulch.trvs", "mulch", ModelClass::kGround, 40, 60, 90, 1},
    {"white_lime.trvs", "white_lime", ModelClass::kGround, 225, 230, 230, 2},
    {"orange_fence.trvs", "orange_fence", ModelClass::kObstacle, 30, 110, 240, 3},
};

TEST(PriorFiles, CommittedFilesLoadAndMatchTheGenerator) {
  test::TempDir dir;
  for (const PriorSpec& spec : kPriors) {
    const std::string path = kSource + "/config/color_models/" + spec.file;
    PriorModel model;
    const rcs::SavedResult r = load_prior_model(path, model);
    ASSERT_TRUE(r.ok()) << r.what();
    EXPECT_STREQ(model.name.data(), spec.name);
    EXPECT_EQ(model.model_class, spec.model_class);
    EXPECT_EQ(model.samples, 20000U);
    EXPECT_NEAR(model.histogram.total(), 1.0F, 1e-4F);
    // The mode is at (or next to) the mean colour's bin.
    const int peak = peak_bin(model.histogram),
              mean =
                  colour_bin(static_cast<std::uint8_t>(spec.r), static_cast<std::uint8_t>(spec.g));
    EXPECT_LE(std::abs(peak / kColourBins - mean / kColourBins), 1) << spec.name;
    EXPECT_LE(std::abs(peak % kColourBins - mean % kColourBins), 1) << spec.name;
    // Regenerated with the documented parameters: the same bytes.
    const PriorModel again = make_synthetic_prior(spec.name, spec.model_class, spec.b, spec.g,
                                                  spec.r, 10, 20000, spec.seed);
    const std::string copy = (dir.path() / spec.file).string();
    ASSERT_TRUE(save_prior_model(copy, again).ok());
    EXPECT_EQ(read_all(copy), read_all(path)) << spec.file;
  }
}

TEST(PriorFiles, DamagedFilesAreRefusedWithTheirMessage) {
  test::TempDir dir;
  const std::string good = read_all(kSource + "/config/color_models/mulch.trvs");
  ASSERT_GT(good.size(), rcs::kSavedHeaderSize + 100);
  PriorModel model;
  model.samples = 99;  // failure leaves it untouched

  std::string flipped = good;
  flipped[rcs::kSavedHeaderSize + 100] ^= 0x10;
  const std::string flipped_path = dir.write("flipped.trvs", flipped);
  rcs::SavedResult r = load_prior_model(flipped_path, model);
  EXPECT_EQ(r.error, rcs::SavedError::kPayloadChecksum);
  EXPECT_NE(std::strstr(r.what(), "flipped.trvs"), nullptr) << r.what();
  EXPECT_EQ(model.samples, 99U);

  const std::string truncated_path = dir.write("short.trvs", good.substr(0, good.size() - 10));
  r = load_prior_model(truncated_path, model);
  EXPECT_EQ(r.error, rcs::SavedError::kTruncated);
  EXPECT_NE(std::strstr(r.what(), "short.trvs"), nullptr) << r.what();

  std::string header = good;
  header[2] = 'X';
  r = load_prior_model(dir.write("magic.trvs", header), model);
  EXPECT_EQ(r.error, rcs::SavedError::kBadMagic);

  r = load_prior_model((dir.path() / "none.trvs").string(), model);
  EXPECT_EQ(r.error, rcs::SavedError::kMissing);

  // Checksums fine but the content is wrong: a negative bin.
  PriorModel bad = make_synthetic_prior("bad", ModelClass::kGround, 1, 2, 3, 4, 100, 1);
  bad.histogram[0] = -0.5F;
  const std::string bad_path = (dir.path() / "bad.trvs").string();
  ASSERT_TRUE(save_prior_model(bad_path, bad).ok());
  r = load_prior_model(bad_path, model);
  EXPECT_EQ(r.error, rcs::SavedError::kBadPayload);
  EXPECT_NE(std::strstr(r.what(), "bad.trvs"), nullptr) << r.what();
  EXPECT_EQ(model.samples, 99U);
}

TEST(ModelSetFile, ModelsOfOneRunAreLoadedAtTheNext) {
  using namespace test_scene;
  test::TempDir dir;
  const std::string path = (dir.path() / "color_models.trvs").string();
  ColourModelConfig config = scene_config();
  config.saved_models = path;
  config.prior_files = {kSource + "/config/color_models/mulch.trvs",
                        kSource + "/config/color_models/orange_fence.trvs",
                        (dir.path() / "missing.trvs").string()};
  auto first = std::make_unique<ColourClassifier>(config);
  ModelLoadReport report = load_configured_models(config, first->models());
  EXPECT_EQ(report.priors_loaded, 2);
  EXPECT_FALSE(report.saved_loaded);  // first run: no file yet, and that is not an error
  ASSERT_EQ(report.messages.size(), 1U);
  EXPECT_NE(report.messages[0].find("missing.trvs"), std::string::npos);

  auto batch = std::make_unique<msg::CostCellBatch>();
  msg::LocalPose pose;
  pose.speed_mps = 1.0;
  for (int t : {0, 10, 10, 10, 10})
    first->process(ground_scene(kGrass, kDirt, t).view(), pose, false, 0, *batch);
  ASSERT_EQ(first->models().ground_count, 2);
  ASSERT_TRUE(save_model_set(path, first->models()).ok());

  auto second = std::make_unique<ColourClassifier>(config);
  report = load_configured_models(config, second->models());
  EXPECT_TRUE(report.saved_loaded);
  EXPECT_EQ(report.priors_loaded, 2);
  const ModelSet& a = first->models();
  const ModelSet& b = second->models();
  ASSERT_EQ(b.ground_count, a.ground_count);
  for (int i = 0; i < a.ground_count; ++i) {
    EXPECT_EQ(b.ground[i].uses, a.ground[i].uses);
    EXPECT_EQ(b.ground[i].weight, a.ground[i].weight);
    EXPECT_EQ(std::memcmp(b.ground[i].histogram.bins().data(), a.ground[i].histogram.bins().data(),
                          sizeof(float) * kColourBinCount),
              0);
  }
  EXPECT_EQ(std::memcmp(b.background.histogram.bins().data(), a.background.histogram.bins().data(),
                        sizeof(float) * kColourBinCount),
            0);

  // A damaged saved file is reported and ignored: the models stay as they were.
  std::string bytes = read_all(path);
  bytes[bytes.size() / 2] ^= 0x01;
  std::ofstream(path, std::ios::binary) << bytes;
  auto third = std::make_unique<ColourClassifier>(config);
  report = load_configured_models(config, third->models());
  EXPECT_FALSE(report.saved_loaded);
  EXPECT_EQ(third->models().ground_count, 0);
  ASSERT_EQ(report.messages.size(), 2U);
  EXPECT_NE(report.messages[1].find("checksum"), std::string::npos) << report.messages[1];

  // A model set is not an a priori model.
  PriorModel prior;
  ASSERT_TRUE(save_model_set(path, first->models()).ok());
  EXPECT_EQ(load_prior_model(path, prior).error, rcs::SavedError::kWrongKind);
}

TEST(Config, TheShippedFileLoads) {
  ColourModelConfig c;
  rcs::ConfigError error;
  ASSERT_TRUE(load_colour_model_config(kSource + "/config/color_model.toml", c, error))
      << error.to_string();
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_NEAR(c.camera.pitch_rad, 15.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(c.max_turn_rate_rad_s, 10.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_EQ(c.max_ground_models, 4);
  EXPECT_DOUBLE_EQ(c.max_range_m, 10.0);
  EXPECT_EQ(c.obstacle_cost, 0);  // upright placement off (docs/main-job.md, session 11)
  ASSERT_EQ(c.prior_files.size(), 3U);
  for (const std::string& f : c.prior_files) {
    PriorModel prior;
    EXPECT_TRUE(load_prior_model(f, prior).ok()) << f;
  }
  EXPECT_NE(c.saved_models.find("maps/color_models.trvs"), std::string::npos);
}

TEST(Config, MistakesNameTheLineAndKey) {
  const std::string camera =
      "[camera]\nwidth = 640\nheight = 480\nfocal_px = 400\ncx = 319.5\ncy = 239.5\nz_m = 1\n";
  struct Case {
    std::string text;
    int line;
    const char* key;
  };
  const Case cases[] = {
      {camera + "[learning]\nmax_ground_models = 9\n", 9, "max_ground_models"},
      {camera + "[learning]\nmatch_distanse = 0.3\n", 9, "match_distanse"},
      {camera + "[fusion]\nw_max = -1\n", 9, "w_max"},
      {"[camera]\nwidth = 64\n", 2, "width"},
      {camera + "[learning]\nmodel_c = 5\nmodel_w_max = 2\n", 8, "learning"},
      {camera + "[cells]\nobstacle_cost = 251\n", 9, "obstacle_cost"},
  };
  for (const Case& c : cases) {
    ColourModelConfig out;
    rcs::ConfigError error;
    EXPECT_FALSE(parse_colour_model_config(c.text, "colour.toml", out, error)) << c.text;
    EXPECT_EQ(error.line, c.line) << error.to_string();
    EXPECT_EQ(error.key, c.key) << error.to_string();
    EXPECT_NE(error.to_string().find("colour.toml:"), std::string::npos);
  }
  ColourModelConfig out;
  rcs::ConfigError error;
  EXPECT_FALSE(parse_colour_model_config("[ground_area]\nnear_m = 1\n", "x.toml", out, error));
  EXPECT_NE(error.to_string().find("camera"), std::string::npos) << error.to_string();
  ASSERT_TRUE(
      parse_colour_model_config(camera + "[[prior]]\nfile = \"a.trvs\"\n", "x.toml", out, error))
      << error.to_string();
  ASSERT_EQ(out.prior_files.size(), 1U);
  EXPECT_EQ(out.prior_files[0], "a.trvs");
}

}  // namespace
}  // namespace traverse::perception
