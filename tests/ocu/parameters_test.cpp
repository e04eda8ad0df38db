// The controller's config as read-only Foxglove parameters (ocu/parameters.hpp).
#include "ocu/parameters.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace traverse::ocu {
namespace {

TEST(Parameters, TomlKeysBecomeNamedJsonValues) {
  std::vector<ParameterValue> out;
  std::string error;
  ASSERT_TRUE(
      toml_parameters("rate_hz = 5.0\nname = \"a\\\"b\"\n[limits]\nmax = 3\nflags = [true, false]\n"
                      "[[board]]\nnodes = [\"wm1\"]\n[[board]]\nnodes = []\n",
                      "planner", out, error))
      << error;
  const auto value = [&](const std::string& name) {
    const auto it = std::find_if(out.begin(), out.end(),
                                 [&](const ParameterValue& p) { return p.name == name; });
    return it == out.end() ? std::string("<none>") : it->value_json;
  };
  EXPECT_EQ(value("/planner/rate_hz"), "5.0");
  EXPECT_EQ(value("/planner/name"), "\"a\\\"b\"");
  EXPECT_EQ(value("/planner/limits.max"), "3");
  EXPECT_EQ(value("/planner/limits.flags"), "[true,false]");
  EXPECT_EQ(value("/planner/board[0].nodes"), "[\"wm1\"]");
  EXPECT_EQ(value("/planner/board[1].nodes"), "[]");
  EXPECT_EQ(out.size(), 6u);
}

TEST(Parameters, ABadFileIsAnErrorWithItsLine) {
  std::vector<ParameterValue> out;
  std::string error;
  EXPECT_FALSE(toml_parameters("a = 1\nb = \n", "x", out, error));
  EXPECT_NE(error.find("line 2"), std::string::npos) << error;
}

TEST(Parameters, TheShippedConfigFolderReadsWhole) {
  std::vector<std::string> warnings;
  const std::vector<ParameterValue> all =
      load_config_parameters(TRAVERSE_SOURCE_DIR "/config", warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_GT(all.size(), 50u);
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end(),
                             [](const auto& a, const auto& b) { return a.name < b.name; }));
  EXPECT_TRUE(std::any_of(all.begin(), all.end(), [](const ParameterValue& p) {
    return p.name.starts_with("/controller/channels/channel[0].name");
  }));
}

}  // namespace
}  // namespace traverse::ocu
