// Fuzzes the TOML config reader (firmware_like/rcs/config_file; docs/config.md) and loaders built
// on its parameter rows (rcs::param: planner, follower, pose, behaviours). Any text is either
// refused with "file:line:column: key: reason" (a line inside the text, a non-empty reason) or
// accepted; an accepted config, written back as TOML from its own rows (describe_params: the
// values that differ from the defaults), reads back to the same values: so every value it holds
// passes the rows' range checks again, and none is NaN or infinite.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_like/rcs/config_file.hpp"
#include "firmware_like/rcs/config_params.hpp"
#include "mapping/pose_estimation/pose_config.hpp"
#include "planning/behaviours/behaviours_config.hpp"
#include "planning/cost_table/planner_config.hpp"
#include "planning/follower/follower_config.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace rcs = traverse::rcs;
const std::string kSource = "fuzz.toml";

int line_count(std::string_view text) {
  return 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

void require_placed(const rcs::ConfigError& error, std::string_view text) {
  TRAVERSE_FUZZ_REQUIRE(!error.reason.empty());
  TRAVERSE_FUZZ_REQUIRE(error.file == kSource);
  TRAVERSE_FUZZ_REQUIRE(error.line >= 1 && error.line <= line_count(text));
  TRAVERSE_FUZZ_REQUIRE(error.column >= 0);
  TRAVERSE_FUZZ_REQUIRE(error.to_string().starts_with(kSource + ":" + std::to_string(error.line)));
}

// The config as TOML, as an operator would write it: the values that differ from the defaults
// (some rules refuse a key whose companion keeps its default, e.g. a hemisphere without a UTM
// zone), top-level keys first, then one [table] per section.
std::string as_toml(const std::vector<rcs::ParamDoc>& docs,
                    const std::vector<rcs::ParamDoc>& defaults) {
  TRAVERSE_FUZZ_REQUIRE(docs.size() == defaults.size());
  std::map<std::string, std::string> tables;
  std::string top;
  for (std::size_t i = 0; i < docs.size(); ++i) {
    const rcs::ParamDoc& d = docs[i];
    TRAVERSE_FUZZ_REQUIRE(d.key == defaults[i].key);
    if (d.value == defaults[i].value)
      continue;
    const std::size_t dot = d.key.find('.');
    if (dot == std::string::npos)
      top += d.key + " = " + d.value + "\n";
    else
      tables[d.key.substr(0, dot)] += d.key.substr(dot + 1) + " = " + d.value + "\n";
  }
  for (const auto& [name, body] : tables)
    top += "[" + name + "]\n" + body;
  return top;
}

template <class Config>
void check_loader(std::span<const rcs::Section<Config>> sections, std::string_view text) {
  Config config;
  rcs::ConfigError error;
  if (!rcs::parse_params(text, kSource, sections, config, error)) {
    require_placed(error, text);
    return;
  }
  const std::vector<rcs::ParamDoc> docs = rcs::describe_params(sections, config);
  for (const rcs::ParamDoc& d : docs) {
    if (!d.value.starts_with('"')) {  // choices are names; numbers must be finite
      TRAVERSE_FUZZ_REQUIRE(d.value.find("nan") == std::string::npos &&
                            d.value.find("inf") == std::string::npos);
    }
  }
  const std::string again = as_toml(docs, rcs::describe_params(sections, Config{}));
  Config reread;
  rcs::ConfigError reread_error;
  if (!rcs::parse_params(again, "again.toml", sections, reread, reread_error)) {
    std::fprintf(stderr, "%s\n%s\n", again.c_str(), reread_error.to_string().c_str());
    TRAVERSE_FUZZ_REQUIRE(!"an accepted config reads back");
  }
  const std::vector<rcs::ParamDoc> docs_again = rcs::describe_params(sections, reread);
  TRAVERSE_FUZZ_REQUIRE(docs_again.size() == docs.size());
  for (std::size_t i = 0; i < docs.size(); ++i)
    TRAVERSE_FUZZ_REQUIRE(docs_again[i].value == docs[i].value);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rcs::ConfigDocument document;
  rcs::ConfigError error;
  if (!document.parse(text, kSource, error)) {
    require_placed(error, text);
    return 0;  // the typed loaders parse the same way and would refuse it too
  }
  // No key is allowed: an empty document passes, any other is refused at its first key's place.
  const rcs::ConfigTable root = document.root();
  rcs::ConfigError key_error;
  if (!root.check_keys({}, key_error))
    require_placed(key_error, text);
  check_loader(traverse::planning::cost_table::planner_params(), text);
  check_loader(traverse::planning::follower::follower_params(), text);
  check_loader(traverse::mapping::pose_params(), text);
  check_loader(traverse::planning::behaviours::behaviours_params(), text);
  return 0;
}
