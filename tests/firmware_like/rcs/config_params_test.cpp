// The parameter descriptor rows (config_params.hpp) on a test-only config: the generic reader's
// rules and messages, the docs table it renders, and the check that catches a struct, TOML file
// and docs page out of step.
#include "firmware_like/rcs/config_params.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {
namespace {

enum class Fit : std::uint8_t { kNone = 0, kParabola = 1 };
constexpr std::string_view kFitNames[] = {"none", "parabola"};

struct Arcs {
  int count = 5;
  double speed_mps = 1.0;
};

struct TestConfig {
  Arcs normal;
  Arcs slow{.count = 9, .speed_mps = 0.5};  // the same type, other defaults
  float gain = 0.25F;
  std::uint8_t cost = 100;
  std::uint64_t seed = 7;
  bool enabled = false;
  Fit fit = Fit::kParabola;
  std::string name = "a";
  Nanos timeout = 100 * kNanosPerMilli;
};

constexpr Param<Arcs> kArcParams[] = {
    param<&Arcs::count>("count", "", 1, 21, "arcs in the set"),
    param<&Arcs::speed_mps>("speed_mps", "m/s", 0.1, 2.0, "fastest arc"),
};

bool check_arcs(const Arcs& a, const TestConfig&, const ConfigTable& t, ConfigError& error) {
  if (a.count % 2 == 0) {
    error = t.error_at("count", "must be odd");
    return false;
  }
  return true;
}

constexpr Param<TestConfig> kTopParams[] = {
    param<&TestConfig::gain>("gain", "", 0.0, 1.0, "a float member"),
    param<&TestConfig::name>("name", "a string member"),
};

constexpr Param<TestConfig> kMiscParams[] = {
    param<&TestConfig::cost>("cost", "cost", 0, 250, "a uint8 member"),
    param<&TestConfig::seed>("seed", "", 0, INT64_MAX, "a uint64 member"),
    param<&TestConfig::enabled>("enabled", "a bool member"),
    param<&TestConfig::fit>("fit", kFitNames, "an enum member"),
    param<&TestConfig::timeout>("timeout_ms", "ms", 40, 1000, "nanoseconds written in ms",
                                kNanosPerMilli),
};

constexpr Section<TestConfig> kTestParams[] = {
    section<TestConfig>("", kTopParams),
    section<&TestConfig::normal, check_arcs>("normal", kArcParams),
    section<&TestConfig::slow, check_arcs>("slow", kArcParams),
    section<TestConfig>("misc", kMiscParams),
};

constexpr const char* kFullToml = R"(gain = 0.5
name = "b"
[normal]
count = 7
speed_mps = 1.5
[slow]
count = 3
speed_mps = 0.25
[misc]
cost = 200
seed = 9
enabled = true
fit = "none"
timeout_ms = 250
)";

bool parse(std::string_view text, TestConfig& out, ConfigError& error) {
  return parse_params(text, "t.toml", std::span(kTestParams), out, error);
}

TEST(ConfigParams, ReadsEveryKindOfMember) {
  TestConfig c;
  ConfigError error;
  ASSERT_TRUE(parse(kFullToml, c, error)) << error.to_string();
  EXPECT_FLOAT_EQ(c.gain, 0.5F);
  EXPECT_EQ(c.name, "b");
  EXPECT_EQ(c.normal.count, 7);
  EXPECT_DOUBLE_EQ(c.normal.speed_mps, 1.5);
  EXPECT_EQ(c.slow.count, 3);
  EXPECT_DOUBLE_EQ(c.slow.speed_mps, 0.25);
  EXPECT_EQ(c.cost, 200);
  EXPECT_EQ(c.seed, 9U);
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.fit, Fit::kNone);
  EXPECT_EQ(c.timeout, 250 * kNanosPerMilli);
}

TEST(ConfigParams, AbsentKeysKeepWhatOutHolds) {
  TestConfig c;
  c.slow.count = 11;  // not the struct default: the reader must not reset it
  ConfigError error;
  ASSERT_TRUE(parse("[normal]\nspeed_mps = 2\n", c, error)) << error.to_string();
  EXPECT_DOUBLE_EQ(c.normal.speed_mps, 2.0);
  EXPECT_EQ(c.normal.count, 5);
  EXPECT_EQ(c.slow.count, 11);
  EXPECT_EQ(c.timeout, 100 * kNanosPerMilli);
}

TEST(ConfigParams, MistakesKeepTheMessageFormAndLeaveOutUntouched) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"[normal]\nspeed_mps = 3\n", "t.toml:2:13: key 'speed_mps': must be in 0.1..2 (got 3)"},
      {"[misc]\ncost = 251\n", "t.toml:2:8: key 'cost': must be in 0..250 (got 251)"},
      {"[misc]\ntimeout_ms = 20\n", "t.toml:2:14: key 'timeout_ms': must be in 40..1000 (got 20)"},
      {"[misc]\nfit = \"cubic\"\n",
       "t.toml:2:7: key 'fit': must be one of \"none\", \"parabola\" (got \"cubic\")"},
      {"[misc]\nenabled = 1\n", "t.toml:2:11: key 'enabled': must be true or false (got integer)"},
      {"[slow]\nspeed = 1\n", "t.toml:2:1: key 'speed': unknown key (allowed: count, speed_mps)"},
      {"gian = 1\n",
       "t.toml:1:1: key 'gian': unknown key (allowed: gain, name, normal, slow, misc)"},
      {"[slow]\ncount = 4\n", "t.toml:2:9: key 'count': must be odd"},  // the check, on [slow]
      {"misc = 3\n", "t.toml:1:8: key 'misc': must be a table (got integer)"},
  };
  for (const Case& k : cases) {
    TestConfig c;
    c.normal.count = 13;
    ConfigError error;
    EXPECT_FALSE(parse(k.text, c, error)) << k.text;
    EXPECT_EQ(error.to_string(), k.message);
    EXPECT_EQ(c.normal.count, 13) << k.text;
  }
  // A valid first table followed by a bad one: nothing of the first is kept.
  TestConfig c;
  ConfigError error;
  EXPECT_FALSE(parse("gain = 0.75\n[normal]\ncount = 2\n", c, error));
  EXPECT_FLOAT_EQ(c.gain, 0.25F);
}

TEST(ConfigParams, RendersTheDocsTableFromDefaultsAndShippedValues) {
  TestConfig shipped;
  ConfigError error;
  ASSERT_TRUE(parse("[slow]\ncount = 3\n[misc]\nfit = \"none\"\n", shipped, error));
  const std::string table = params_markdown(describe_params(std::span(kTestParams), TestConfig{}),
                                            describe_params(std::span(kTestParams), shipped));
  EXPECT_EQ(
      table,
      "| key | unit | range | default | shipped | meaning |\n"
      "|---|---|---|---|---|---|\n"
      "| `gain` | - | 0..1 | 0.25 | = | a float member |\n"
      "| `name` | - | text | \"a\" | = | a string member |\n"
      "| `normal.count` | - | 1..21 | 5 | = | arcs in the set |\n"
      "| `normal.speed_mps` | m/s | 0.1..2 | 1.0 | = | fastest arc |\n"
      "| `slow.count` | - | 1..21 | 9 | 3 | arcs in the set |\n"
      "| `slow.speed_mps` | m/s | 0.1..2 | 0.5 | = | fastest arc |\n"
      "| `misc.cost` | cost | 0..250 | 100 | = | a uint8 member |\n"
      "| `misc.seed` | - | 0..9223372036854775807 | 7 | = | a uint64 member |\n"
      "| `misc.enabled` | - | true, false | false | = | a bool member |\n"
      "| `misc.fit` | - | \"none\", \"parabola\" | \"parabola\" | \"none\" | an enum member |\n"
      "| `misc.timeout_ms` | ms | 40..1000 | 100 | = | nanoseconds written in ms |\n");
  EXPECT_EQ(param_keys(std::span(kTestParams)).size(), 11U);
  EXPECT_EQ(param_keys(std::span(kTestParams))[4], "slow.count");
}

// The check every shipped config file gets: one docs page holding the right table for kFullToml.
std::string docs_for(std::string_view toml) {
  TestConfig shipped;
  ConfigError error;
  EXPECT_TRUE(parse(toml, shipped, error)) << error.to_string();
  return "# Page\n\n<!-- params:test begin -->\n" +
         params_markdown(describe_params(std::span(kTestParams), TestConfig{}),
                         describe_params(std::span(kTestParams), shipped)) +
         "<!-- params:test end -->\n";
}

TEST(ConfigParams, AgreeingRowsFileAndDocsHaveNoProblems) {
  EXPECT_EQ(
      param_file_problems(std::span(kTestParams), kFullToml, "t.toml", docs_for(kFullToml), "test"),
      "");
}

TEST(ConfigParams, AKeyMissingFromTheFileIsCaught) {
  std::string toml = kFullToml;
  toml.erase(toml.find("seed = 9\n"), 9);
  const std::string found =
      param_file_problems(std::span(kTestParams), toml, "t.toml", docs_for(toml), "test");
  EXPECT_EQ(found, "t.toml: no value for parameter 'misc.seed'\n");
}

TEST(ConfigParams, AKeyWithoutARowIsCaught) {
  const std::string toml = std::string(kFullToml) + "extra = 1\n";
  const std::string found =
      param_file_problems(std::span(kTestParams), toml, "t.toml", docs_for(kFullToml), "test");
  // Appended after [misc], so it is a key of that table.
  EXPECT_EQ(found,
            "t.toml:15:1: key 'extra': unknown key (allowed: cost, seed, enabled, fit, "
            "timeout_ms)\n");
}

TEST(ConfigParams, AMissingOrStaleDocsRowIsCaught) {
  std::string docs = docs_for(kFullToml);
  const std::size_t row = docs.find("| `misc.enabled`");
  docs.erase(row, docs.find('\n', row) + 1 - row);
  EXPECT_NE(param_file_problems(std::span(kTestParams), kFullToml, "t.toml", docs, "test")
                .find("docs: the <!-- params:test begin/end --> block is not the rows' table"),
            std::string::npos);
  // A shipped value changed in the file but not in the docs.
  std::string toml = kFullToml;
  toml.replace(toml.find("cost = 200"), 10, "cost = 201");
  EXPECT_NE(
      param_file_problems(std::span(kTestParams), toml, "t.toml", docs_for(kFullToml), "test"), "");
  EXPECT_NE(param_file_problems(std::span(kTestParams), kFullToml, "t.toml", "# no block\n", "test")
                .find("docs: no <!-- params:test begin/end --> block"),
            std::string::npos);
}

}  // namespace
}  // namespace traverse::rcs
