// The remembered global map of WM2 (paper section 4, "learning in the world model takes the form
// of remembering maps"; DESIGN.md section 6): a fixed raster larger than WM2's window, anchored at
// a UTM origin, of fused cost and confidence per cell. The scrolling WM2 grid fills the strips that
// enter its window from it through lookup(); it is saved at the end of a run and loaded at the
// start of the next. An a priori map given with a course is the same file. See docs/map-memory.md.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware_like/rcs/saved_file.hpp"
#include "mapping/cost/cost.hpp"

namespace traverse::mapping::memory {

// 512 x 512 cells of 0.6 m: about 307 m, so a course of 150 m in any direction from a centred
// origin fits. WM2's window (200 x 200) moves inside it.
constexpr int kMapMemoryCols = 512;
constexpr int kMapMemoryRows = 512;
constexpr std::size_t kMapMemoryCells = static_cast<std::size_t>(kMapMemoryCols) * kMapMemoryRows;
constexpr double kMapMemoryCellSize = 0.6;
constexpr std::uint16_t kMapMemoryPayloadVersion = 1;
// Payload: this fixed block, then the cost plane, then the confidence plane (row-major, row 0
// south), each one byte per cell; docs/map-memory.md has the table.
constexpr std::size_t kMapMemoryMetaSize = 32;
constexpr std::size_t kMapMemoryPayloadSize = kMapMemoryMetaSize + 2 * kMapMemoryCells;

// World cell index of a UTM coordinate: floor(coordinate / cell size), the same for easting
// (columns, growing east) and northing (rows, growing north), as in mapping/grid/grid_view.hpp.
inline std::int32_t world_cell(double coordinate_m, double cell_size_m) {
  const double i = std::floor(coordinate_m / cell_size_m);
  // UTM coordinates are below 1e7 m; anything outside int32 is garbage, clamped to stay defined.
  return static_cast<std::int32_t>(i < -2.0e9 ? -2.0e9 : (i > 2.0e9 ? 2.0e9 : i));
}

// Where the raster lies: UTM zone and hemisphere, cell size, and the world cell of its south-west
// cell (so its south-west corner is at easting origin_col * cell_size_m, northing likewise).
struct MapOrigin {
  int utm_zone = 0;  // 1..60
  bool north = true;
  double cell_size_m = kMapMemoryCellSize;
  std::int32_t origin_col = 0;
  std::int32_t origin_row = 0;

  double easting() const { return origin_col * cell_size_m; }
  double northing() const { return origin_row * cell_size_m; }
};

// The origin whose raster has (easting, northing) at its centre cell, e.g. a course's start.
MapOrigin map_origin_centred_on(int utm_zone, bool north, double cell_size_m, double easting,
                                double northing);

struct RememberedCell {
  Cost cost = kCostUnknown;
  std::uint8_t confidence = 0;  // 0 where never seen
};

// About 512 KiB: the owner creates it at start-up (statically or once on the heap).
class MapMemory {
 public:
  explicit MapMemory(const MapOrigin& origin);

  const MapOrigin& origin() const { return origin_; }
  bool contains(std::int32_t world_col, std::int32_t world_row) const;
  // False (and nothing stored) outside the raster or for a cost outside the scale (251..253).
  bool store(std::int32_t world_col, std::int32_t world_row, Cost cost, std::uint8_t confidence);
  // Unknown with confidence 0 outside the raster or where nothing was stored.
  RememberedCell lookup(std::int32_t world_col, std::int32_t world_row) const;
  void clear();
  // Cells holding anything but unknown (walks the raster; for status and tests, not every cycle).
  std::size_t known_cells() const;

  rcs::SavedResult save(std::string_view path) const;
  // The payload save() writes, into `out` (a background saver's buffer; docs/map-memory.md):
  // kMapMemoryPayloadSize bytes, or 0 when `out` is smaller. No allocation.
  std::size_t encode(std::span<std::byte> out) const;
  // Refuses a file of another UTM zone or hemisphere, cell size or raster size, with a cost
  // outside the scale, or whose every known cell is lethal (no map a vehicle learns: it could
  // never drive anywhere in it). On success the memory takes the file's own origin (its
  // placement); on any refusal the memory is left empty, so the run goes on without it. A memory
  // of zone 0 (not placed yet: read at start-up, before any pose) takes a file of any zone.
  rcs::SavedResult load(std::string_view path);

  // Whether world cell (col, row) lies at least `margin` cells inside every edge of the raster.
  bool contains_with_margin(std::int32_t world_col, std::int32_t world_row,
                            std::int32_t margin) const;
  // Whether `other` is in the same frame (UTM zone, hemisphere, cell size): then world cells agree.
  bool same_frame(const MapOrigin& other) const;
  // Copies every cell of `from` that falls inside this raster (by world cell; nothing when the
  // frames differ), replacing what was there. Returns the known cells copied. No allocation.
  std::size_t copy_overlap(const MapMemory& from);

 private:
  std::size_t index(std::int32_t world_col, std::int32_t world_row) const;
  std::array<std::byte, kMapMemoryMetaSize> meta_block() const;
  rcs::SavedResult check_meta(const std::array<std::byte, kMapMemoryMetaSize>& meta,
                              std::uint32_t payload_length, std::string_view path,
                              MapOrigin& file_origin) const;

  MapOrigin origin_;
  std::array<Cost, kMapMemoryCells> cost_;
  std::array<std::uint8_t, kMapMemoryCells> confidence_;
};

}  // namespace traverse::mapping::memory
