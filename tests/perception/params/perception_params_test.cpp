// Each perception config struct's descriptor rows against config/<file>.toml and docs/config.md:
// the shipped file loads and writes every parameter (an unknown key fails the load), and the
// docs block for the struct is exactly the table the rows render (defaults and shipped values).
// A parameter missing from the file or the docs, or a changed default, fails here.
#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "perception/colour_model/colour_model_config.hpp"
#include "perception/contact/contact_config.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/stereo/stereo_config.hpp"
#include "perception/terrain_learning/terrain_config.hpp"

#include "tests/support/shipped_params.hpp"

namespace traverse::perception {
namespace {

struct Case {
  const char* stem;
  std::string (*problems)();
};

const Case kCases[] = {
    {"obstacles", [] { return test::shipped_file_problems(obstacle_params(), "obstacles"); }},
    {"contact", [] { return test::shipped_file_problems(contact_params(), "contact"); }},
    {"stereo", [] { return test::shipped_file_problems(stereo_params(), "stereo"); }},
    {"terrain_learning",
     [] { return test::shipped_file_problems(terrain_params(), "terrain_learning"); }},
    {"color_model",
     [] { return test::shipped_file_problems(colour_model_params(), "color_model"); }},
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.stem;
}

class PerceptionParams : public ::testing::TestWithParam<Case> {};

TEST_P(PerceptionParams, ShippedFileAndDocsMatchTheRows) {
  const std::string found = GetParam().problems();
  EXPECT_TRUE(found.empty()) << found;
}

INSTANTIATE_TEST_SUITE_P(ConfigFiles, PerceptionParams, ::testing::ValuesIn(kCases),
                         [](const auto& test) { return std::string(test.param.stem); });

}  // namespace
}  // namespace traverse::perception
