// Fuzzes the Moving AI benchmark loaders (planning/astar/movingai; tests/fixtures/movingai). Text
// that starts with "version" is read as a scenario against the arena map, anything else as a map.
// A refusal has a reason and a line inside the text; an accepted map has a size in
// 1..kMaxMovingAiSide and only passable (1) or blocked cells, and written back as a .map it reads
// back equal; an accepted scenario's problems fit the map, start and end on passable cells, and
// have a finite optimal length >= 0.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "planning/astar/grid_astar.hpp"
#include "planning/astar/movingai.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace astar = traverse::planning::astar;
const std::string kSource = "fuzz.map";

void require_placed(const astar::LoadError& error, std::string_view text) {
  TRAVERSE_FUZZ_REQUIRE(!error.reason.empty() && error.file == kSource);
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  TRAVERSE_FUZZ_REQUIRE(error.line >= 1 && error.line <= lines + 1);
}

std::string as_map_text(const astar::MovingAiMap& map) {
  std::string text = "type octile\nheight " + std::to_string(map.height) + "\nwidth " +
                     std::to_string(map.width) + "\nmap\n";
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x)
      text +=
          astar::is_passable(map.factors[static_cast<std::size_t>(y * map.width + x)]) ? '.' : '@';
    text += '\n';
  }
  return text;
}

const astar::MovingAiMap& arena() {
  static const astar::MovingAiMap map = [] {
    astar::MovingAiMap m;
    astar::LoadError error;
    TRAVERSE_FUZZ_REQUIRE(astar::load_movingai_map(
        TRAVERSE_SOURCE_DIR "/tests/fixtures/movingai/arena.map", m, error));
    return m;
  }();
  return map;
}

void check_map(std::string_view text) {
  astar::MovingAiMap map;
  astar::LoadError error;
  if (!astar::parse_movingai_map(text, kSource, map, error)) {
    require_placed(error, text);
    TRAVERSE_FUZZ_REQUIRE(map.factors.empty());
    return;
  }
  TRAVERSE_FUZZ_REQUIRE(map.width >= 1 && map.width <= astar::kMaxMovingAiSide);
  TRAVERSE_FUZZ_REQUIRE(map.height >= 1 && map.height <= astar::kMaxMovingAiSide);
  TRAVERSE_FUZZ_REQUIRE(map.factors.size() == static_cast<std::size_t>(map.width) * map.height);
  for (const float f : map.factors)
    TRAVERSE_FUZZ_REQUIRE(f == 1.0F || f == astar::kBlocked);
  astar::MovingAiMap again;
  TRAVERSE_FUZZ_REQUIRE(astar::parse_movingai_map(as_map_text(map), "again.map", again, error));
  TRAVERSE_FUZZ_REQUIRE(again.width == map.width && again.height == map.height &&
                        again.factors == map.factors);
}

void check_scenario(std::string_view text) {
  const astar::MovingAiMap& map = arena();
  std::vector<astar::MovingAiProblem> problems;
  astar::LoadError error;
  if (!astar::parse_movingai_scen(text, kSource, map, problems, error)) {
    require_placed(error, text);
    TRAVERSE_FUZZ_REQUIRE(problems.empty());
    return;
  }
  auto passable = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < map.width && y < map.height &&
           astar::is_passable(map.factors[static_cast<std::size_t>(y * map.width + x)]);
  };
  for (const astar::MovingAiProblem& p : problems) {
    TRAVERSE_FUZZ_REQUIRE(p.map_width == map.width && p.map_height == map.height);
    TRAVERSE_FUZZ_REQUIRE(passable(p.start_x, p.start_y) && passable(p.goal_x, p.goal_y));
    TRAVERSE_FUZZ_REQUIRE(std::isfinite(p.optimal_length) && p.optimal_length >= 0.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (text.starts_with("version"))
    check_scenario(text);
  else
    check_map(text);
  return 0;
}
