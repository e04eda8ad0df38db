#include "firmware_like/rcs/config_params.hpp"

#include <cstdio>

namespace traverse::rcs {
namespace params_detail {

namespace {

// Written as TOML writes a float, so 2 reads as 2.0 and not as an integer.
template <class F>
std::string shortest_float_text(F v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".eni") == std::string::npos)
    text += ".0";
  return text;
}

}  // namespace

std::string number_text(double v) {
  return shortest_float_text(v);
}

std::string number_text(float v) {
  return shortest_float_text(v);
}

std::string range_number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

std::string integer_range(std::int64_t min, std::int64_t max) {
  return std::to_string(min) + ".." + std::to_string(max);
}

std::string choices_text(std::span<const std::string_view> choices) {
  std::string out;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0)
      out += ", ";
    out += quoted(choices[i]);
  }
  return out;
}

std::string dotted(std::string_view section, std::string_view key) {
  return section.empty() ? std::string(key) : std::string(section) + "." + std::string(key);
}

}  // namespace params_detail

namespace {

// Markdown cells cannot hold a bare '|'.
std::string cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|')
      out += '\\';
    out += c;
  }
  return out.empty() ? "-" : out;
}

}  // namespace

std::string params_markdown(std::span<const ParamDoc> defaults, std::span<const ParamDoc> shipped) {
  std::string out = "| key | unit | range | default | shipped | meaning |\n";
  out += "|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < defaults.size(); ++i) {
    const ParamDoc& d = defaults[i];
    const std::string shipped_value = i < shipped.size() ? shipped[i].value : "";
    out += "| `" + d.key + "` | " + cell(d.unit) + " | " + cell(d.range) + " | " + cell(d.value) +
           " | " + cell(shipped_value == d.value ? "=" : shipped_value) + " | " + cell(d.meaning) +
           " |\n";
  }
  return out;
}

std::vector<std::string> absent_keys(const ConfigTable& root, std::span<const ParamDoc> rows) {
  std::vector<std::string> absent;
  for (const ParamDoc& row : rows) {
    // "table.key", or "table.sub.key" for a section of sub-tables ([sources.stereo]).
    ConfigTable table = root;
    ConfigError ignored;
    std::string_view key = row.key;
    bool present = true;
    for (std::size_t dot = key.find('.'); present && dot != std::string_view::npos;
         dot = key.find('.')) {
      const std::string_view section = key.substr(0, dot);
      ConfigTable inner;
      present = table.has(section) && table.required_table(section, inner, ignored);
      table = inner;
      key = key.substr(dot + 1);
    }
    if (!present || !table.has(key))
      absent.push_back(row.key);
  }
  return absent;
}

bool marked_block(std::string_view page, std::string_view name, std::string& out) {
  const std::string begin = "<!-- params:" + std::string(name) + " begin -->\n";
  const std::string end = "<!-- params:" + std::string(name) + " end -->";
  const std::size_t b = page.find(begin);
  if (b == std::string_view::npos)
    return false;
  const std::size_t start = b + begin.size();
  const std::size_t e = page.find(end, start);
  if (e == std::string_view::npos)
    return false;
  out = std::string(page.substr(start, e - start));
  return true;
}

}  // namespace traverse::rcs
