// Parser and loader of a recorded directory's timestamps.txt (recorded_index.hpp).
#include "drivers/camera/recorded_index.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace traverse::drivers::camera {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

// Splits off the next whitespace-separated field.
std::string_view next_field(std::string_view& rest) {
  std::size_t i = 0;
  while (i < rest.size() && is_space(rest[i]))
    ++i;
  std::size_t j = i;
  while (j < rest.size() && !is_space(rest[j]))
    ++j;
  std::string_view field = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return field;
}

bool all_digits(std::string_view s) {
  if (s.empty())
    return false;
  for (char c : s)
    if (c < '0' || c > '9')
      return false;
  return true;
}

}  // namespace

bool parse_timestamp(std::string_view text, rcs::Nanos& out) {
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view fraction =
      dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
  // Ten digits cannot overflow the sum below; the check after it keeps the result inside Nanos
  // (at most 9223372036.854775807 s, about 292 years after the epoch).
  if (!all_digits(whole) || whole.size() > 10)
    return false;
  if (dot != std::string_view::npos && (!all_digits(fraction) || fraction.size() > 9))
    return false;
  rcs::Nanos seconds = 0;
  for (char c : whole)
    seconds = seconds * 10 + (c - '0');
  if (seconds >
      (std::numeric_limits<rcs::Nanos>::max() - (rcs::kNanosPerSecond - 1)) / rcs::kNanosPerSecond)
    return false;
  rcs::Nanos nanos = 0;
  for (std::size_t i = 0; i < 9; ++i)
    nanos = nanos * 10 + (i < fraction.size() ? fraction[i] - '0' : 0);
  out = seconds * rcs::kNanosPerSecond + nanos;
  return true;
}

bool parse_recorded_index(std::string_view text, const std::string& source,
                          std::vector<RecordedPair>& out, OpenError& error) {
  out.clear();
  int line_number = 0;
  while (!text.empty()) {
    ++line_number;
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text.remove_prefix(end == std::string_view::npos ? text.size() : end + 1);
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    std::string_view rest = line;
    const std::string_view stamp = next_field(rest);
    if (stamp.empty())
      continue;  // blank or comment-only
    const std::string_view left = next_field(rest);
    const std::string_view right = next_field(rest);
    const std::string_view extra = next_field(rest);
    auto fail = [&](std::string reason) {
      error = OpenError{source, line_number, std::move(reason)};
      return false;
    };
    RecordedPair pair;
    pair.line = line_number;
    if (!parse_timestamp(stamp, pair.timestamp))
      return fail("bad timestamp '" + std::string(stamp) +
                  "' (expected <seconds>[.<up to 9 digits>])");
    if (left.empty() || right.empty())
      return fail("expected '<seconds.nanos> <left image> <right image>'");
    if (!extra.empty())
      return fail("unexpected '" + std::string(extra) + "' after the right image");
    if (!out.empty() && pair.timestamp <= out.back().timestamp)
      return fail("timestamp " + std::string(stamp) + " does not increase (previous pair on line " +
                  std::to_string(out.back().line) + ")");
    pair.left = std::string(left);
    pair.right = std::string(right);
    out.push_back(std::move(pair));
  }
  if (out.empty()) {
    error = OpenError{source, 0, "no image pairs listed"};
    return false;
  }
  return true;
}

bool load_recorded_index(const std::string& directory, std::vector<RecordedPair>& out,
                         std::size_t& max_file_bytes, OpenError& error) {
  namespace fs = std::filesystem;
  const fs::path index = fs::path(directory) / kRecordedIndexName;
  std::ifstream in(index, std::ios::binary);
  if (!in) {
    error = OpenError{index.string(), 0, "cannot read the index (missing or unreadable)"};
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (!parse_recorded_index(text.str(), index.string(), out, error))
    return false;
  max_file_bytes = 0;
  for (const RecordedPair& pair : out) {
    for (const std::string* name : {&pair.left, &pair.right}) {
      const fs::path file = fs::path(directory) / *name;
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) {
        error = OpenError{index.string(), pair.line,
                          "image '" + file.string() + "' does not exist or is not a file"};
        return false;
      }
      const auto bytes = fs::file_size(file, ec);
      if (!ec && bytes > max_file_bytes)
        max_file_bytes = static_cast<std::size_t>(bytes);
    }
  }
  return true;
}

}  // namespace traverse::drivers::camera
