// Fuzzes the route loader (planning/route/route_memory; docs/route-memory.md) with any bytes as
// the file, and with the same bytes framed so that their checksums match (fuzz_support.hpp), so
// that mutations reach the payload's reader. A refusal names the file and leaves the route empty;
// an accepted route holds UTM positions, and saving it gives back the very same file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>

#include "planning/route/route_memory.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace route = traverse::planning::route;
// The zone of the seed corpus (a route saved by a lockstep run of the ditch course).
constexpr int kZone = 18;
constexpr bool kNorth = true;

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void check(std::span<const std::uint8_t> file_bytes) {
  using traverse::fuzz::ScratchFile;
  static const ScratchFile file("route");
  static const ScratchFile resaved("route_again");
  static route::RouteMemory memory;
  static route::Route loaded;
  static route::Route reloaded;
  file.write(file_bytes);
  const traverse::rcs::SavedResult r = memory.load(file.path(), kZone, kNorth, loaded);
  TRAVERSE_FUZZ_REQUIRE(loaded.utm_zone == kZone && loaded.north == kNorth);
  if (!r.ok()) {
    traverse::fuzz::require_named_refusal(r, file.path());
    TRAVERSE_FUZZ_REQUIRE(loaded.points.empty());
    return;
  }
  for (const route::Point2d& p : loaded.points) {
    TRAVERSE_FUZZ_REQUIRE(std::isfinite(p.x) && std::isfinite(p.y));
    TRAVERSE_FUZZ_REQUIRE(std::fabs(p.x) <= 1e7 && std::fabs(p.y) <= 1e7);
  }
  TRAVERSE_FUZZ_REQUIRE(memory.save(resaved.path(), loaded).ok());
  const std::string again = read_whole(resaved.path());
  TRAVERSE_FUZZ_REQUIRE(
      again.size() == file_bytes.size() &&
      std::equal(again.begin(), again.end(), file_bytes.begin(),
                 [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; }));
  TRAVERSE_FUZZ_REQUIRE(memory.load(resaved.path(), kZone, kNorth, reloaded).ok());
  TRAVERSE_FUZZ_REQUIRE(reloaded.points.size() == loaded.points.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  check(input);
  const std::string framed =
      traverse::fuzz::framed(input, traverse::rcs::SavedKind::kRoute, route::kRoutePayloadVersion);
  check(traverse::fuzz::as_span(framed));
  return 0;
}
