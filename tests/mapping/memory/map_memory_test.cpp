// The remembered WM2 map: store and lookup in world cells with bounds, a save/load round trip
// equal cell by cell, files from another zone, hemisphere or cell size refused, damaged or
// insane files refused with the memory left empty, and no allocation in any of it.
#include "mapping/memory/map_memory.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::mapping::memory {
namespace {

// A course near easting 500 km, northing 4000 km, zone 18 north.
MapOrigin course_origin(int zone = 18, bool north = true, double cell = 0.6) {
  return map_origin_centred_on(zone, north, cell, 500000.0, 4000000.0);
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A recognisable pattern over a sparse set of cells, every valid cost value used.
void fill_pattern(MapMemory& m) {
  const MapOrigin& o = m.origin();
  for (int r = 0; r < kMapMemoryRows; r += 3) {
    for (int c = (r % 7); c < kMapMemoryCols; c += 5) {
      const int v = (r * 31 + c * 17) % 252;  // 0..251, 251 mapped to lethal
      const Cost cost = v == 251 ? kCostLethal : static_cast<Cost>(v);
      ASSERT_TRUE(m.store(o.origin_col + c, o.origin_row + r, cost,
                          static_cast<std::uint8_t>((r + c) % 256)));
    }
  }
}

TEST(MapMemory, WorldCellsFollowTheGridOrientation) {
  EXPECT_EQ(world_cell(0.0, 0.6), 0);
  EXPECT_EQ(world_cell(0.59, 0.6), 0);
  EXPECT_EQ(world_cell(0.6, 0.6), 1);
  EXPECT_EQ(world_cell(-0.1, 0.6), -1);
  EXPECT_EQ(world_cell(500000.0, 0.6), 833333);  // 500000 / 0.6 = 833333.33
  const MapOrigin o = course_origin();
  EXPECT_EQ(o.origin_col, 833333 - 256);
  EXPECT_EQ(o.origin_row, 6666666 - 256);  // 4000000 / 0.6 = 6666666.67
  EXPECT_NEAR(o.easting(), 833077 * 0.6, 1e-6);
}

TEST(MapMemory, StoreLookupAndBounds) {
  auto m = std::make_unique<MapMemory>(course_origin());
  const MapOrigin& o = m->origin();
  EXPECT_EQ(m->known_cells(), 0u);
  EXPECT_EQ(m->lookup(o.origin_col, o.origin_row).cost, kCostUnknown);
  EXPECT_EQ(m->lookup(o.origin_col, o.origin_row).confidence, 0);

  EXPECT_TRUE(m->store(o.origin_col, o.origin_row, 10, 200));
  EXPECT_TRUE(m->store(o.origin_col + 511, o.origin_row + 511, kCostLethal, 7));
  EXPECT_TRUE(m->store(o.origin_col + 3, o.origin_row + 500, 250, 1));
  EXPECT_FALSE(m->store(o.origin_col - 1, o.origin_row, 10, 1));
  EXPECT_FALSE(m->store(o.origin_col, o.origin_row + 512, 10, 1));
  EXPECT_FALSE(m->store(o.origin_col + 512, o.origin_row, 10, 1));
  EXPECT_FALSE(m->store(INT32_MIN, INT32_MAX, 10, 1));
  EXPECT_FALSE(m->store(o.origin_col + 1, o.origin_row, 252, 1));  // not on the cost scale

  EXPECT_EQ(m->lookup(o.origin_col, o.origin_row).cost, 10);
  EXPECT_EQ(m->lookup(o.origin_col, o.origin_row).confidence, 200);
  EXPECT_EQ(m->lookup(o.origin_col + 511, o.origin_row + 511).cost, kCostLethal);
  EXPECT_EQ(m->lookup(o.origin_col + 3, o.origin_row + 500).cost, 250);
  EXPECT_EQ(m->lookup(o.origin_col + 1, o.origin_row).cost, kCostUnknown);
  EXPECT_EQ(m->lookup(o.origin_col - 1, o.origin_row).cost, kCostUnknown);
  EXPECT_EQ(m->lookup(o.origin_col + 512, o.origin_row).confidence, 0);
  EXPECT_EQ(m->known_cells(), 3u);
  // Cells by UTM coordinate: the south-west corner lies in the origin cell.
  EXPECT_EQ(m->lookup(world_cell(o.easting() + 0.3, 0.6), world_cell(o.northing() + 0.3, 0.6)).cost,
            10);

  m->clear();
  EXPECT_EQ(m->known_cells(), 0u);
  EXPECT_EQ(m->lookup(o.origin_col, o.origin_row).cost, kCostUnknown);
}

TEST(MapMemory, SaveLoadRoundTripIsEqualCellByCell) {
  test::TempDir dir;
  const std::string path = (dir.path() / "wm2.trvs").string();
  auto saved = std::make_unique<MapMemory>(course_origin());
  fill_pattern(*saved);
  const auto r = saved->save(path);
  ASSERT_TRUE(r.ok()) << r.what();

  // Loaded into a memory of the same zone but another origin: the file's origin is adopted.
  MapOrigin elsewhere = course_origin();
  elsewhere.origin_col += 100;
  auto loaded = std::make_unique<MapMemory>(elsewhere);
  const auto l = loaded->load(path);
  ASSERT_TRUE(l.ok()) << l.what();
  EXPECT_EQ(loaded->origin().origin_col, saved->origin().origin_col);
  EXPECT_EQ(loaded->origin().origin_row, saved->origin().origin_row);
  EXPECT_EQ(loaded->known_cells(), saved->known_cells());
  const MapOrigin& o = saved->origin();
  std::size_t differences = 0;
  for (int row = 0; row < kMapMemoryRows; ++row) {
    for (int col = 0; col < kMapMemoryCols; ++col) {
      const RememberedCell a = saved->lookup(o.origin_col + col, o.origin_row + row);
      const RememberedCell b = loaded->lookup(o.origin_col + col, o.origin_row + row);
      differences += (a.cost != b.cost || a.confidence != b.confidence) ? 1u : 0u;
    }
  }
  EXPECT_EQ(differences, 0u);
}

TEST(MapMemory, OtherZoneHemisphereOrCellSizeIsRefusedAndLeavesItEmpty) {
  test::TempDir dir;
  const std::string path = (dir.path() / "wm2.trvs").string();
  auto saved = std::make_unique<MapMemory>(course_origin(18, true));
  fill_pattern(*saved);
  ASSERT_TRUE(saved->save(path).ok());

  struct Case {
    MapOrigin origin;
    std::string message;
  };
  const Case cases[] = {
      {course_origin(17, true), path + ": refused: UTM zone 18N, this map is in zone 17N"},
      {course_origin(18, false), path + ": refused: UTM zone 18N, this map is in zone 18S"},
      {course_origin(18, true, 0.5), path + ": refused: cell size 0.600 m, this map uses 0.500 m"},
  };
  for (const Case& c : cases) {
    auto m = std::make_unique<MapMemory>(c.origin);
    ASSERT_TRUE(m->store(m->origin().origin_col, m->origin().origin_row, 5, 5));
    const auto r = m->load(path);
    EXPECT_EQ(r.error, rcs::SavedError::kBadPayload);
    EXPECT_EQ(std::string(r.what()), c.message);
    EXPECT_EQ(m->known_cells(), 0u);
    EXPECT_EQ(m->origin().utm_zone, c.origin.utm_zone);
  }
}

// Issue 29 item 5: a remembered map is placed by its own origin and its cells reach another
// raster only where the two overlap, by world cell; frames that differ share nothing.
TEST(MapMemory, CopyOverlapMovesCellsByWorldCellAndOnlyWhereTheRastersMeet) {
  auto from = std::make_unique<MapMemory>(course_origin());
  const MapOrigin& o = from->origin();
  ASSERT_TRUE(from->store(o.origin_col + 400, o.origin_row + 300, 77, 9));  // in the overlap
  ASSERT_TRUE(from->store(o.origin_col + 10, o.origin_row + 10, 88, 9));    // outside it
  // A raster 200 cells east and 100 north of the first.
  MapOrigin shifted = o;
  shifted.origin_col += 200;
  shifted.origin_row += 100;
  auto to = std::make_unique<MapMemory>(shifted);
  ASSERT_TRUE(to->store(shifted.origin_col + 500, shifted.origin_row + 500, 5, 5));  // kept
  EXPECT_EQ(to->copy_overlap(*from), 1u);
  EXPECT_EQ(to->lookup(o.origin_col + 400, o.origin_row + 300).cost, 77);
  EXPECT_EQ(to->lookup(o.origin_col + 400, o.origin_row + 300).confidence, 9);
  EXPECT_EQ(to->lookup(o.origin_col + 10, o.origin_row + 10).cost, kCostUnknown);
  EXPECT_EQ(to->lookup(shifted.origin_col + 500, shifted.origin_row + 500).cost, 5);
  EXPECT_EQ(to->known_cells(), 2u);
  // Far away, or another zone: nothing copied.
  MapOrigin far = o;
  far.origin_col += 100000;
  auto distant = std::make_unique<MapMemory>(far);
  EXPECT_EQ(distant->copy_overlap(*from), 0u);
  auto other_zone = std::make_unique<MapMemory>(course_origin(19));
  EXPECT_EQ(other_zone->copy_overlap(*from), 0u);
  EXPECT_EQ(other_zone->known_cells(), 0u);
  EXPECT_TRUE(to->contains_with_margin(o.origin_col + 456, o.origin_row + 356, 0));
  EXPECT_FALSE(to->contains_with_margin(shifted.origin_col + 20, shifted.origin_row + 256, 50));
}

TEST(MapMemory, AnAllLethalMapIsRefusedAndAMemoryNotYetPlacedTakesAnyZone) {
  test::TempDir dir;
  const std::string path = (dir.path() / "lethal.trvs").string();
  auto lethal = std::make_unique<MapMemory>(course_origin());
  for (int c = 0; c < 50; ++c)
    ASSERT_TRUE(lethal->store(lethal->origin().origin_col + c, lethal->origin().origin_row,
                              kCostLethal, 200));
  ASSERT_TRUE(lethal->save(path).ok());
  auto m = std::make_unique<MapMemory>(MapOrigin{});
  const rcs::SavedResult r = m->load(path);
  EXPECT_EQ(r.error, rcs::SavedError::kBadPayload);
  EXPECT_NE(std::string(r.what()).find("every one of its 50 known cells is lethal"),
            std::string::npos)
      << r.what();
  EXPECT_EQ(m->known_cells(), 0u);
  // One free cell among them: a map a vehicle could have learnt, taken in its own zone.
  ASSERT_TRUE(lethal->store(lethal->origin().origin_col, lethal->origin().origin_row + 1, 0, 50));
  ASSERT_TRUE(lethal->save(path).ok());
  ASSERT_TRUE(m->load(path).ok());
  EXPECT_EQ(m->origin().utm_zone, 18);
  EXPECT_EQ(m->known_cells(), 51u);
}

TEST(MapMemory, DamagedFilesAreRefusedAndLeaveItEmpty) {
  test::TempDir dir;
  const std::string path = (dir.path() / "wm2.trvs").string();
  auto saved = std::make_unique<MapMemory>(course_origin());
  fill_pattern(*saved);
  ASSERT_TRUE(saved->save(path).ok());
  const auto good = read_all(path);
  ASSERT_EQ(good.size(), rcs::kSavedHeaderSize + kMapMemoryPayloadSize);

  auto m = std::make_unique<MapMemory>(course_origin());
  const std::string bad = (dir.path() / "bad.trvs").string();

  auto flipped = good;
  flipped[rcs::kSavedHeaderSize + kMapMemoryMetaSize + 1000] ^= 0x10;
  write_all(bad, flipped);
  fill_pattern(*m);
  auto r = m->load(bad);
  EXPECT_EQ(std::string(r.what()), bad + ": payload checksum mismatch");
  EXPECT_EQ(m->known_cells(), 0u);

  auto cut = good;
  cut.resize(good.size() - 1);
  write_all(bad, cut);
  fill_pattern(*m);
  r = m->load(bad);
  EXPECT_EQ(std::string(r.what()), bad + ": truncated (expected 524344 bytes, got 524343)");
  EXPECT_EQ(m->known_cells(), 0u);

  // A checksummed file whose content is off the cost scale: re-wrapped with a correct CRC.
  std::vector<std::byte> payload(kMapMemoryPayloadSize);
  std::memcpy(payload.data(), good.data() + rcs::kSavedHeaderSize, payload.size());
  payload[kMapMemoryMetaSize + 5 * kMapMemoryCols + 2] = std::byte{252};
  ASSERT_TRUE(
      rcs::save_file(bad, rcs::SavedKind::kMapMemory, kMapMemoryPayloadVersion, payload).ok());
  fill_pattern(*m);
  r = m->load(bad);
  EXPECT_EQ(std::string(r.what()),
            bad + ": refused: cell 2562 (col 2, row 5) has cost 252, outside the scale");
  EXPECT_EQ(m->known_cells(), 0u);

  // A route file is not a map.
  ASSERT_TRUE(rcs::save_file(bad, rcs::SavedKind::kRoute, 1, payload).ok());
  r = m->load(bad);
  EXPECT_EQ(std::string(r.what()),
            bad + ": wrong kind (file holds route (2), expected map memory)");

  r = m->load((dir.path() / "none.trvs").string());
  EXPECT_EQ(r.error, rcs::SavedError::kMissing);
  EXPECT_EQ(m->known_cells(), 0u);
}

TEST(MapMemory, StoreLookupSaveAndLoadAllocateNothing) {
  test::TempDir dir;
  const std::string path = (dir.path() / "wm2.trvs").string();
  auto m = std::make_unique<MapMemory>(course_origin());
  const MapOrigin o = m->origin();
  int i = 0;
  unsigned sum = 0;
  const auto cycle_allocations = test::allocations_in_steady_state(10, 1000, [&] {
    ++i;
    m->store(o.origin_col + i % 600, o.origin_row + i % 300, static_cast<Cost>(i % 200), 9);
    sum += m->lookup(o.origin_col + i % 520, o.origin_row + 7).cost;
  });
  EXPECT_EQ(cycle_allocations, 0u);
  bool ok = true;
  const auto file_allocations = test::allocations_in_steady_state(
      1, 3, [&] { ok = m->save(path).ok() && m->load(path).ok() && ok; });
  EXPECT_TRUE(ok);
  EXPECT_EQ(file_allocations, 0u);
  EXPECT_GT(sum, 0u);
}

}  // namespace
}  // namespace traverse::mapping::memory
