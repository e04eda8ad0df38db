#include "planning/astar/movingai.hpp"

#include <charconv>
#include <cmath>

#include "firmware_like/rcs/config_file.hpp"
#include "planning/astar/grid_astar.hpp"

namespace traverse::planning::astar {

namespace {

// A 1024 x 1024 map is about 1 MB; a scenario file of every problem on it a few MB.
constexpr std::size_t kMaxMovingAiFileBytes = 64u << 20;

bool read_file(const std::string& path, std::string& text, LoadError& error) {
  // Non-blocking, regular files of bounded size only: a FIFO or /dev/zero cannot hang the reader.
  rcs::ConfigError read_error;
  if (!rcs::read_small_file(path, kMaxMovingAiFileBytes, "a Moving AI file", text, read_error)) {
    error = LoadError{path, 0, read_error.reason};
    return false;
  }
  return true;
}

// Splits into lines, dropping a trailing '\r' so files written on Windows load too.
std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos)
      end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    lines.push_back(line);
    begin = end + 1;
  }
  return lines;
}

std::vector<std::string_view> split(std::string_view line, char sep) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = line.find(sep, begin);
    fields.push_back(line.substr(begin, end == std::string_view::npos ? end : end - begin));
    if (end == std::string_view::npos)
      return fields;
    begin = end + 1;
  }
}

template <class T>
bool parse_number(std::string_view s, T& out) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && !s.empty();
}

// "key value" header lines of a .map file.
bool header_int(std::string_view line, std::string_view key, int& out) {
  if (line.substr(0, key.size()) != key || line.size() <= key.size() + 1 ||
      line[key.size()] != ' ') {
    return false;
  }
  return parse_number(line.substr(key.size() + 1), out);
}

}  // namespace

std::string LoadError::to_string() const {
  return file + ":" + std::to_string(line) + ": " + reason;
}

bool load_movingai_map(const std::string& path, MovingAiMap& out, LoadError& error) {
  std::string text;
  return read_file(path, text, error) && parse_movingai_map(text, path, out, error);
}

bool parse_movingai_map(std::string_view text, const std::string& source_name, MovingAiMap& out,
                        LoadError& error) {
  const std::vector<std::string_view> lines = split_lines(text);
  auto fail = [&](int line, std::string reason) {
    error = LoadError{source_name, line, std::move(reason)};
    return false;
  };
  if (lines.size() < 4)
    return fail(static_cast<int>(lines.size()) + 1,
                "expected the header 'type', 'height', "
                "'width', 'map'");
  if (lines[0] != "type octile")
    return fail(1, "expected 'type octile'");
  MovingAiMap map;
  if (!header_int(lines[1], "height", map.height) || map.height < 1 ||
      map.height > kMaxMovingAiSide) {
    return fail(2, "expected 'height N' with N in 1.." + std::to_string(kMaxMovingAiSide));
  }
  if (!header_int(lines[2], "width", map.width) || map.width < 1 || map.width > kMaxMovingAiSide)
    return fail(3, "expected 'width N' with N in 1.." + std::to_string(kMaxMovingAiSide));
  if (lines[3] != "map")
    return fail(4, "expected 'map'");
  const std::size_t first_row = 4;
  // A trailing empty line is common; anything else after the last row is a mistake.
  std::size_t row_lines = lines.size() - first_row;
  while (row_lines > static_cast<std::size_t>(map.height) &&
         lines[first_row + row_lines - 1].empty())
    --row_lines;
  if (row_lines != static_cast<std::size_t>(map.height)) {
    return fail(
        static_cast<int>(first_row + std::min(row_lines, lines.size() - first_row)) + 1,
        "expected " + std::to_string(map.height) + " map rows, found " + std::to_string(row_lines));
  }
  map.factors.assign(static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height),
                     kBlocked);
  for (int y = 0; y < map.height; ++y) {
    const std::string_view row = lines[first_row + static_cast<std::size_t>(y)];
    const int line = static_cast<int>(first_row) + y + 1;
    if (row.size() != static_cast<std::size_t>(map.width)) {
      return fail(line, "row has " + std::to_string(row.size()) + " characters, expected " +
                            std::to_string(map.width));
    }
    for (int x = 0; x < map.width; ++x) {
      const char c = row[static_cast<std::size_t>(x)];
      float f = 0.0f;
      if (c == '.' || c == 'G')
        f = 1.0f;
      else if (c == '@' || c == 'O' || c == 'T')
        f = kBlocked;
      else
        return fail(line, "unknown terrain character '" + std::string(1, c) + "' in column " +
                              std::to_string(x + 1));
      map.factors[static_cast<std::size_t>(y * map.width + x)] = f;
    }
  }
  out = std::move(map);
  return true;
}

bool load_movingai_scen(const std::string& path, const MovingAiMap& map,
                        std::vector<MovingAiProblem>& out, LoadError& error) {
  std::string text;
  return read_file(path, text, error) && parse_movingai_scen(text, path, map, out, error);
}

bool parse_movingai_scen(std::string_view text, const std::string& source_name,
                         const MovingAiMap& map, std::vector<MovingAiProblem>& out,
                         LoadError& error) {
  const std::vector<std::string_view> lines = split_lines(text);
  auto fail = [&](std::size_t line, std::string reason) {
    error = LoadError{source_name, static_cast<int>(line), std::move(reason)};
    return false;
  };
  if (lines.empty() || (lines[0] != "version 1" && lines[0] != "version 1.0"))
    return fail(1, "expected 'version 1'");
  auto passable = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < map.width && y < map.height &&
           is_passable(map.factors[static_cast<std::size_t>(y * map.width + x)]);
  };
  std::vector<MovingAiProblem> problems;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::size_t line = i + 1;
    if (lines[i].empty())
      continue;
    const std::vector<std::string_view> f = split(lines[i], '\t');
    if (f.size() != 9)
      return fail(line, "expected 9 tab-separated fields, found " + std::to_string(f.size()));
    MovingAiProblem p;
    p.map_name = std::string(f[1]);
    if (!parse_number(f[0], p.bucket) || !parse_number(f[2], p.map_width) ||
        !parse_number(f[3], p.map_height) || !parse_number(f[4], p.start_x) ||
        !parse_number(f[5], p.start_y) || !parse_number(f[6], p.goal_x) ||
        !parse_number(f[7], p.goal_y)) {
      return fail(line, "bucket, size and coordinates must be integers");
    }
    // from_chars reads "inf" and "nan" too; a length is finite.
    if (!parse_number(f[8], p.optimal_length) || !std::isfinite(p.optimal_length) ||
        !(p.optimal_length >= 0.0))
      return fail(line, "optimal length must be a finite number >= 0");
    if (p.map_width != map.width || p.map_height != map.height) {
      return fail(line, "problem is for a " + std::to_string(p.map_width) + "x" +
                            std::to_string(p.map_height) + " map, the map is " +
                            std::to_string(map.width) + "x" + std::to_string(map.height));
    }
    if (!passable(p.start_x, p.start_y))
      return fail(line, "start is outside the map or blocked");
    if (!passable(p.goal_x, p.goal_y))
      return fail(line, "goal is outside the map or blocked");
    problems.push_back(std::move(p));
  }
  out = std::move(problems);
  return true;
}

}  // namespace traverse::planning::astar
