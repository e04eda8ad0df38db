// Fuzzes the map-memory loader (mapping/memory; WM2's remembered map, docs/map-memory.md). A map
// memory is 512 KiB, too large for a fuzzer to mutate usefully, so an input is a compact
// description of one: the saved-file header (24 bytes, its length and checksums recomputed), the
// payload's fixed block (32 bytes), then edits of 5 bytes each (a little-endian u32 index into
// the cost and confidence planes, modulo their size, and the byte to put there) over an empty
// raster. The raw input is also tried as the file itself. A refusal names the file and leaves the
// memory empty; an accepted memory holds costs on the scale, as many known cells as its header
// says, and saving it gives back the very same file. About 20 to 30 inputs a second: each
// expanded input is half a megabyte, checksummed four times.
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "mapping/memory/map_memory.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace memory = traverse::mapping::memory;
namespace rcs = traverse::rcs;
using traverse::fuzz::ScratchFile;

// The place of the seed corpus (a map saved by a lockstep run of the ditch course): zone 18 N.
const memory::MapOrigin kOrigin{18, true, memory::kMapMemoryCellSize, 0, 0};
constexpr std::size_t kEditBytes = 5;

std::vector<std::uint8_t> expand(std::span<const std::uint8_t> data) {
  std::vector<std::uint8_t> payload(memory::kMapMemoryPayloadSize, 0);
  std::memset(payload.data() + memory::kMapMemoryMetaSize, traverse::mapping::kCostUnknown,
              memory::kMapMemoryCells);
  std::span<const std::uint8_t> rest = data.subspan(rcs::kSavedHeaderSize);
  const std::size_t meta = std::min(rest.size(), memory::kMapMemoryMetaSize);
  std::memcpy(payload.data(), rest.data(), meta);
  rest = rest.subspan(meta);
  for (; rest.size() >= kEditBytes; rest = rest.subspan(kEditBytes)) {
    const std::uint32_t index = static_cast<std::uint32_t>(rest[0]) | rest[1] << 8 | rest[2] << 16 |
                                static_cast<std::uint32_t>(rest[3]) << 24;
    payload[memory::kMapMemoryMetaSize + index % (2 * memory::kMapMemoryCells)] = rest[4];
  }
  std::vector<std::uint8_t> header_and_payload(data.begin(), data.begin() + rcs::kSavedHeaderSize);
  header_and_payload.insert(header_and_payload.end(), payload.begin(), payload.end());
  const std::string file = traverse::fuzz::framed(header_and_payload, rcs::SavedKind::kMapMemory,
                                                  memory::kMapMemoryPayloadVersion);
  return {file.begin(), file.end()};
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void check(std::span<const std::uint8_t> file_bytes) {
  static const ScratchFile file("map_memory");
  static const ScratchFile resaved("map_memory_again");
  static const auto map = std::make_unique<memory::MapMemory>(kOrigin);
  file.write(file_bytes);
  *map = memory::MapMemory(kOrigin);  // a load adopts the file's origin: start from ours
  const rcs::SavedResult r = map->load(file.path());
  if (!r.ok()) {
    traverse::fuzz::require_named_refusal(r, file.path());
    TRAVERSE_FUZZ_REQUIRE(map->known_cells() == 0);
    TRAVERSE_FUZZ_REQUIRE(map->origin().origin_col == 0 && map->origin().origin_row == 0);
    return;
  }
  const memory::MapOrigin& o = map->origin();
  TRAVERSE_FUZZ_REQUIRE(o.utm_zone == kOrigin.utm_zone && o.north == kOrigin.north);
  TRAVERSE_FUZZ_REQUIRE(o.cell_size_m == kOrigin.cell_size_m ||
                        std::fabs(o.cell_size_m - kOrigin.cell_size_m) <= 1e-9);
  const std::uint8_t* known = file_bytes.data() + rcs::kSavedHeaderSize + 24;  // kMetaKnownCells
  TRAVERSE_FUZZ_REQUIRE(map->known_cells() == (known[0] | known[1] << 8 | known[2] << 16 |
                                               static_cast<std::uint32_t>(known[3]) << 24));
  TRAVERSE_FUZZ_REQUIRE(map->save(resaved.path()).ok());
  const std::string saved = read_whole(resaved.path());
  TRAVERSE_FUZZ_REQUIRE(saved.size() == file_bytes.size() &&
                        std::memcmp(saved.data(), file_bytes.data(), saved.size()) == 0);
  // The same bytes back, so loading them again would give this memory again; the cells hold
  // costs on the scale (sampled, in 64 bits: an origin near the int32 limits leaves part of the
  // raster outside the world cells an int32 names).
  for (std::int64_t r = 0; r < memory::kMapMemoryRows; r += 37) {
    for (std::int64_t c = 0; c < memory::kMapMemoryCols; c += 41) {
      const std::int64_t row = o.origin_row + r;
      const std::int64_t col = o.origin_col + c;
      if (row > INT32_MAX || col > INT32_MAX)
        continue;
      const memory::RememberedCell a =
          map->lookup(static_cast<std::int32_t>(col), static_cast<std::int32_t>(row));
      TRAVERSE_FUZZ_REQUIRE(a.cost <= traverse::mapping::kCostMaxTraversable ||
                            a.cost == traverse::mapping::kCostUnknown ||
                            a.cost == traverse::mapping::kCostLethal);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  check(input);
  if (size >= rcs::kSavedHeaderSize)
    check(expand(input));
  return 0;
}
