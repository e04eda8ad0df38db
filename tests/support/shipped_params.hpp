// The check every tests/*/params test makes (docs/config.md "What a new parameter touches"): a
// config struct's descriptor rows against its shipped file config/<stem>.toml and against the
// <!-- params:<stem> begin/end --> block of docs/config.md. Needs TRAVERSE_SOURCE_DIR defined by
// the test's CMake target.
#pragma once

#include <cstdio>
#include <span>
#include <string>

#include "firmware_like/rcs/config_params.hpp"
#include "tests/support/read_text.hpp"

namespace traverse::test {

inline std::string shipped_config_path(const std::string& stem) {
  return std::string(TRAVERSE_SOURCE_DIR) + "/config/" + stem + ".toml";
}

// Every mismatch between the rows, config/<stem>.toml and the docs block, one per line ("" when
// they agree). The docs block is named after the file's stem: config/stereo.toml is params:stereo.
template <class Config>
std::string shipped_file_problems(std::span<const rcs::Section<Config>> sections,
                                  const std::string& stem) {
  const std::string docs = read_text(std::string(TRAVERSE_SOURCE_DIR) + "/docs/config.md");
  const std::string path = shipped_config_path(stem);
  return rcs::param_file_problems(sections, read_text(path), path, docs, stem);
}

}  // namespace traverse::test
