// Each mapping config struct's descriptor rows against config/<file>.toml and docs/config.md: the
// shipped file loads and writes every parameter it is meant to (an unknown key fails the load),
// and the docs block for the struct is exactly the table the rows render (defaults and shipped
// values). A parameter missing from the file or the docs, or a changed default, fails here.
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "mapping/cells/fusion_config.hpp"
#include "mapping/pose_estimation/pose_config.hpp"
#include "mapping/world_model/wm_config.hpp"

#include "tests/support/shipped_params.hpp"

namespace traverse::mapping {
namespace {

struct Case {
  const char* stem;
  std::string (*problems)();
  // Parameters the shipped file leaves at their defaults, in row order: the only problems
  // expected. Writing one into the file means removing it here.
  std::vector<std::string> left_out;
};

const Case kCases[] = {
    {"mapping",
     [] { return test::shipped_file_problems(cells::fusion_params(), "mapping"); },
     {"sources.stereo.raise_only", "sources.stereo.fill_only", "sources.stereo.floor_confidence",
      "sources.negative_obstacle.obstacle_contrary", "sources.negative_obstacle.raise_only",
      "sources.negative_obstacle.fill_only", "sources.colour.obstacle_contrary",
      "sources.colour.floor_confidence", "sources.terrain_learning.obstacle_contrary",
      "sources.terrain_learning.raise_only", "sources.terrain_learning.fill_only",
      "sources.terrain_learning.floor_confidence", "sources.contact.obstacle_contrary",
      "sources.contact.raise_only", "sources.contact.fill_only",
      "sources.contact.floor_confidence"}},
    // WM1 follows stereo as it is; a map given with a course is shown commented out.
    {"world_model",
     [] { return test::shipped_file_problems(wm::world_model_params(), "world_model"); },
     {"wm1.stereo_obstacle_contrary", "memory.a_priori_map"}},
    // The hemisphere may only be written with a fixed utm_zone; the file takes the first fix's.
    {"pose",
     [] { return test::shipped_file_problems(pose_params(), "pose"); },
     {"global.hemisphere"}},
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.stem;
}

class MappingParams : public ::testing::TestWithParam<Case> {};

TEST_P(MappingParams, ShippedFileAndDocsMatchTheRows) {
  std::string expected;
  for (const std::string& key : GetParam().left_out)
    expected +=
        test::shipped_config_path(GetParam().stem) + ": no value for parameter '" + key + "'\n";
  EXPECT_EQ(GetParam().problems(), expected);
}

INSTANTIATE_TEST_SUITE_P(ConfigFiles, MappingParams, ::testing::ValuesIn(kCases),
                         [](const auto& test) { return std::string(test.param.stem); });

// The check reaches into [sources.<name>] tables: a source key the file writes is not reported,
// one it leaves out is, under its full name.
TEST(MappingParams, NestedSourceKeysAreFoundInTheirTables) {
  rcs::ConfigDocument document;
  rcs::ConfigError error;
  ASSERT_TRUE(document.parse("[sources.colour]\nweight = 0.5\n", "m.toml", error))
      << error.to_string();
  const std::vector<rcs::ParamDoc> rows = {{"sources.colour.weight", "", "", "", ""},
                                           {"sources.colour.vote", "", "", "", ""},
                                           {"sources.stereo.weight", "", "", "", ""}};
  const std::vector<std::string> absent = rcs::absent_keys(document.root(), rows);
  EXPECT_EQ(absent, (std::vector<std::string>{"sources.colour.vote", "sources.stereo.weight"}));
}

}  // namespace
}  // namespace traverse::mapping
