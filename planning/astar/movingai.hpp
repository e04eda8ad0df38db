// Loaders for N. Sturtevant's Moving AI grid benchmarks (.map and .map.scen), the published
// optimal lengths that check the BG2 A* planner (paper section 5; DESIGN.md sections 7 and 10).
// Start-up / tool code: uses the standard library freely. A damaged file is refused with its name
// and line, never half-loaded.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace traverse::planning::astar {

struct LoadError {
  std::string file;
  int line = 0;  // 0 when the file could not be opened
  std::string reason;
  std::string to_string() const;  // "file:line: reason"
};

// `type octile` maps: `.` and `G` passable, `@`, `O`, `T` blocked (also `S` and `W`, which the
// set uses for swamp and water, are refused as unknown terrain rather than guessed).
struct MovingAiMap {
  int width = 0;
  int height = 0;
  std::vector<float> factors;  // row-major; 1 for passable, kBlocked otherwise
};

struct MovingAiProblem {
  int bucket = 0;
  std::string map_name;
  int map_width = 0;
  int map_height = 0;
  int start_x = 0;
  int start_y = 0;
  int goal_x = 0;
  int goal_y = 0;
  double optimal_length = 0.0;
};

// Largest map the loader accepts; the tool's planner is sized to match.
inline constexpr int kMaxMovingAiSide = 1024;

bool load_movingai_map(const std::string& path, MovingAiMap& out, LoadError& error);
bool parse_movingai_map(std::string_view text, const std::string& source_name, MovingAiMap& out,
                        LoadError& error);

// Each problem is checked against the map: its recorded size must match and both ends must be
// inside it and passable.
bool load_movingai_scen(const std::string& path, const MovingAiMap& map,
                        std::vector<MovingAiProblem>& out, LoadError& error);
bool parse_movingai_scen(std::string_view text, const std::string& source_name,
                         const MovingAiMap& map, std::vector<MovingAiProblem>& out,
                         LoadError& error);

}  // namespace traverse::planning::astar
