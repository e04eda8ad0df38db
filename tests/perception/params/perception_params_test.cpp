// Each perception config struct's descriptor rows against config/<file>.toml and docs/config.md:
// the shipped file loads and writes every parameter (an unknown key fails the load), and the
// docs block for the struct is exactly the table the rows render (defaults and shipped values).
// A parameter missing from the file or the docs, or a changed default, fails here.
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <string>

#include "perception/colour_model/colour_model_config.hpp"
#include "perception/contact/contact_config.hpp"
#include "perception/obstacles/obstacle_config.hpp"
#include "perception/stereo/stereo_config.hpp"
#include "perception/terrain_learning/terrain_config.hpp"

namespace traverse::perception {
namespace {

std::string read_text(const std::string& path) {
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buffer[4096];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0)
      text.append(buffer, n);
    std::fclose(f);
  }
  return text;
}

// The block name in docs/config.md is the file's stem: config/stereo.toml is params:stereo.
template <class Config>
std::string problems(std::span<const rcs::Section<Config>> sections, const std::string& stem) {
  const std::string toml_path = std::string(TRAVERSE_SOURCE_DIR) + "/config/" + stem + ".toml";
  const std::string docs = read_text(std::string(TRAVERSE_SOURCE_DIR) + "/docs/config.md");
  return rcs::param_file_problems(sections, read_text(toml_path), toml_path, docs, stem);
}

struct Case {
  const char* stem;
  std::string (*problems)();
};

const Case kCases[] = {
    {"obstacles", [] { return problems(obstacle_params(), "obstacles"); }},
    {"contact", [] { return problems(contact_params(), "contact"); }},
    {"stereo", [] { return problems(stereo_params(), "stereo"); }},
    {"terrain_learning", [] { return problems(terrain_params(), "terrain_learning"); }},
    {"color_model", [] { return problems(colour_model_params(), "color_model"); }},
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
