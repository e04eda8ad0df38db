#include "mapping/memory/map_memory.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "firmware_like/rcs/wire.hpp"

namespace traverse::mapping::memory {

namespace {

// Offsets in the payload's fixed block.
constexpr std::size_t kMetaCols = 0;         // u16
constexpr std::size_t kMetaRows = 2;         // u16
constexpr std::size_t kMetaZone = 4;         // u8, 1..60
constexpr std::size_t kMetaHemisphere = 5;   // u8, 1 north, 0 south
constexpr std::size_t kMetaReserved = 6;     // u16, zero
constexpr std::size_t kMetaCellSize = 8;     // f64 (IEEE 754 bits, little-endian)
constexpr std::size_t kMetaOriginCol = 16;   // i32
constexpr std::size_t kMetaOriginRow = 20;   // i32
constexpr std::size_t kMetaKnownCells = 24;  // u32, cells whose cost is not unknown
constexpr std::size_t kMetaReserved2 = 28;   // u32, zero

bool valid_cost(Cost c) {
  return is_traversable(c) || c == kCostUnknown || c == kCostLethal;
}

bool same_cell_size(double a, double b) {
  return std::fabs(a - b) <= 1e-9;
}

int path_length(std::string_view path) {
  return static_cast<int>(std::min<std::size_t>(path.size(), rcs::kSavedMaxPath));
}

}  // namespace

MapOrigin map_origin_centred_on(int utm_zone, bool north, double cell_size_m, double easting,
                                double northing) {
  MapOrigin o;
  o.utm_zone = utm_zone;
  o.north = north;
  o.cell_size_m = cell_size_m;
  o.origin_col = world_cell(easting, cell_size_m) - kMapMemoryCols / 2;
  o.origin_row = world_cell(northing, cell_size_m) - kMapMemoryRows / 2;
  return o;
}

MapMemory::MapMemory(const MapOrigin& origin) : origin_(origin) {
  clear();
}

bool MapMemory::contains(std::int32_t world_col, std::int32_t world_row) const {
  // In 64 bits: world cells near the int32 limits must not wrap into the raster.
  const std::int64_t c = static_cast<std::int64_t>(world_col) - origin_.origin_col;
  const std::int64_t r = static_cast<std::int64_t>(world_row) - origin_.origin_row;
  return c >= 0 && r >= 0 && c < kMapMemoryCols && r < kMapMemoryRows;
}

std::size_t MapMemory::index(std::int32_t world_col, std::int32_t world_row) const {
  const auto c =
      static_cast<std::size_t>(static_cast<std::int64_t>(world_col) - origin_.origin_col);
  const auto r =
      static_cast<std::size_t>(static_cast<std::int64_t>(world_row) - origin_.origin_row);
  return r * static_cast<std::size_t>(kMapMemoryCols) + c;
}

bool MapMemory::store(std::int32_t world_col, std::int32_t world_row, Cost cost,
                      std::uint8_t confidence) {
  if (!contains(world_col, world_row) || !valid_cost(cost))
    return false;
  const std::size_t i = index(world_col, world_row);
  cost_[i] = cost;
  confidence_[i] = confidence;
  return true;
}

RememberedCell MapMemory::lookup(std::int32_t world_col, std::int32_t world_row) const {
  if (!contains(world_col, world_row))
    return {};
  const std::size_t i = index(world_col, world_row);
  return {cost_[i], confidence_[i]};
}

bool MapMemory::contains_with_margin(std::int32_t world_col, std::int32_t world_row,
                                     std::int32_t margin) const {
  const std::int64_t c = static_cast<std::int64_t>(world_col) - origin_.origin_col;
  const std::int64_t r = static_cast<std::int64_t>(world_row) - origin_.origin_row;
  return c >= margin && r >= margin && c < kMapMemoryCols - margin && r < kMapMemoryRows - margin;
}

bool MapMemory::same_frame(const MapOrigin& other) const {
  return origin_.utm_zone == other.utm_zone && origin_.north == other.north &&
         same_cell_size(origin_.cell_size_m, other.cell_size_m);
}

std::size_t MapMemory::copy_overlap(const MapMemory& from) {
  if (!same_frame(from.origin_))
    return 0;
  // The overlap in this raster's columns and rows, in 64 bits (origins may be far apart).
  const std::int64_t dc = static_cast<std::int64_t>(from.origin_.origin_col) - origin_.origin_col;
  const std::int64_t dr = static_cast<std::int64_t>(from.origin_.origin_row) - origin_.origin_row;
  const std::int64_t col0 = std::max<std::int64_t>(0, dc);
  const std::int64_t col1 = std::min<std::int64_t>(kMapMemoryCols, dc + kMapMemoryCols);
  const std::int64_t row0 = std::max<std::int64_t>(0, dr);
  const std::int64_t row1 = std::min<std::int64_t>(kMapMemoryRows, dr + kMapMemoryRows);
  std::size_t known = 0;
  for (std::int64_t row = row0; row < row1 && col0 < col1; ++row) {
    const auto to = static_cast<std::size_t>(row * kMapMemoryCols + col0);
    const auto at = static_cast<std::size_t>((row - dr) * kMapMemoryCols + (col0 - dc));
    const auto n = static_cast<std::size_t>(col1 - col0);
    std::copy_n(from.cost_.begin() + static_cast<std::ptrdiff_t>(at), n,
                cost_.begin() + static_cast<std::ptrdiff_t>(to));
    std::copy_n(from.confidence_.begin() + static_cast<std::ptrdiff_t>(at), n,
                confidence_.begin() + static_cast<std::ptrdiff_t>(to));
    known +=
        static_cast<std::size_t>(std::count_if(cost_.begin() + static_cast<std::ptrdiff_t>(to),
                                               cost_.begin() + static_cast<std::ptrdiff_t>(to + n),
                                               [](Cost c) { return c != kCostUnknown; }));
  }
  return known;
}

void MapMemory::clear() {
  cost_.fill(kCostUnknown);
  confidence_.fill(0);
}

std::size_t MapMemory::known_cells() const {
  return static_cast<std::size_t>(
      std::count_if(cost_.begin(), cost_.end(), [](Cost c) { return c != kCostUnknown; }));
}

std::array<std::byte, kMapMemoryMetaSize> MapMemory::meta_block() const {
  std::array<std::byte, kMapMemoryMetaSize> meta{};
  rcs::store_le16(&meta[kMetaCols], static_cast<std::uint16_t>(kMapMemoryCols));
  rcs::store_le16(&meta[kMetaRows], static_cast<std::uint16_t>(kMapMemoryRows));
  meta[kMetaZone] = static_cast<std::byte>(origin_.utm_zone);
  meta[kMetaHemisphere] = static_cast<std::byte>(origin_.north ? 1 : 0);
  rcs::store_le16(&meta[kMetaReserved], 0);
  rcs::store_le64(&meta[kMetaCellSize], std::bit_cast<std::uint64_t>(origin_.cell_size_m));
  rcs::store_le32(&meta[kMetaOriginCol], static_cast<std::uint32_t>(origin_.origin_col));
  rcs::store_le32(&meta[kMetaOriginRow], static_cast<std::uint32_t>(origin_.origin_row));
  rcs::store_le32(&meta[kMetaKnownCells], static_cast<std::uint32_t>(known_cells()));
  rcs::store_le32(&meta[kMetaReserved2], 0);
  return meta;
}

rcs::SavedResult MapMemory::save(std::string_view path) const {
  const std::array<std::byte, kMapMemoryMetaSize> meta = meta_block();
  const std::span<const std::byte> parts[3] = {meta, std::as_bytes(std::span(cost_)),
                                               std::as_bytes(std::span(confidence_))};
  return rcs::save_file_parts(path, rcs::SavedKind::kMapMemory, kMapMemoryPayloadVersion, parts);
}

std::size_t MapMemory::encode(std::span<std::byte> out) const {
  if (out.size() < kMapMemoryPayloadSize)
    return 0;
  const std::array<std::byte, kMapMemoryMetaSize> meta = meta_block();
  std::memcpy(out.data(), meta.data(), meta.size());
  std::memcpy(out.data() + kMapMemoryMetaSize, cost_.data(), kMapMemoryCells);
  std::memcpy(out.data() + kMapMemoryMetaSize + kMapMemoryCells, confidence_.data(),
              kMapMemoryCells);
  return kMapMemoryPayloadSize;
}

rcs::SavedResult MapMemory::check_meta(const std::array<std::byte, kMapMemoryMetaSize>& meta,
                                       std::uint32_t payload_length, std::string_view path,
                                       MapOrigin& file_origin) const {
  rcs::SavedResult r;
  const int n = path_length(path);
  const char* p = path.data();
  using rcs::SavedError;
  const unsigned cols = rcs::load_le16(&meta[kMetaCols]);
  const unsigned rows = rcs::load_le16(&meta[kMetaRows]);
  if (payload_length < kMapMemoryMetaSize || cols != kMapMemoryCols || rows != kMapMemoryRows) {
    return r.fail(SavedError::kBadPayload,
                  "%.*s: refused: raster is %ux%u cells in %u bytes, this build holds %dx%d", n, p,
                  payload_length < kMapMemoryMetaSize ? 0u : cols,
                  payload_length < kMapMemoryMetaSize ? 0u : rows,
                  static_cast<unsigned>(payload_length), kMapMemoryCols, kMapMemoryRows);
  }
  if (payload_length != kMapMemoryPayloadSize) {
    return r.fail(SavedError::kBadPayload, "%.*s: refused: payload is %u bytes, expected %zu", n, p,
                  static_cast<unsigned>(payload_length), kMapMemoryPayloadSize);
  }
  file_origin.utm_zone = static_cast<int>(meta[kMetaZone]);
  file_origin.north = meta[kMetaHemisphere] == std::byte{1};
  file_origin.cell_size_m = std::bit_cast<double>(rcs::load_le64(&meta[kMetaCellSize]));
  file_origin.origin_col = static_cast<std::int32_t>(rcs::load_le32(&meta[kMetaOriginCol]));
  file_origin.origin_row = static_cast<std::int32_t>(rcs::load_le32(&meta[kMetaOriginRow]));
  const unsigned hemisphere = static_cast<unsigned>(meta[kMetaHemisphere]);
  if (file_origin.utm_zone < 1 || file_origin.utm_zone > 60 || hemisphere > 1) {
    return r.fail(SavedError::kBadPayload, "%.*s: refused: invalid UTM zone %d (hemisphere %u)", n,
                  p, file_origin.utm_zone, hemisphere);
  }
  // Zone 0: a memory not placed yet (read at start-up, before any pose) takes any zone.
  if (origin_.utm_zone != 0 &&
      (file_origin.utm_zone != origin_.utm_zone || file_origin.north != origin_.north)) {
    return r.fail(SavedError::kBadPayload, "%.*s: refused: UTM zone %d%c, this map is in zone %d%c",
                  n, p, file_origin.utm_zone, file_origin.north ? 'N' : 'S', origin_.utm_zone,
                  origin_.north ? 'N' : 'S');
  }
  if (!std::isfinite(file_origin.cell_size_m) ||
      !same_cell_size(file_origin.cell_size_m, origin_.cell_size_m)) {
    return r.fail(SavedError::kBadPayload, "%.*s: refused: cell size %.3f m, this map uses %.3f m",
                  n, p, file_origin.cell_size_m, origin_.cell_size_m);
  }
  if (rcs::load_le16(&meta[kMetaReserved]) != 0 || rcs::load_le32(&meta[kMetaReserved2]) != 0)
    return r.fail(SavedError::kBadPayload, "%.*s: refused: reserved fields set", n, p);
  return r;
}

rcs::SavedResult MapMemory::load(std::string_view path) {
  std::array<std::byte, kMapMemoryMetaSize> meta{};
  const std::span<std::byte> parts[3] = {meta, std::as_writable_bytes(std::span(cost_)),
                                         std::as_writable_bytes(std::span(confidence_))};
  rcs::SavedResult r =
      rcs::load_file_parts(path, rcs::SavedKind::kMapMemory, kMapMemoryPayloadVersion, parts);
  if (!r.ok()) {
    clear();
    return r;
  }
  MapOrigin file_origin = origin_;
  rcs::SavedResult checked = check_meta(meta, r.payload_length, path, file_origin);
  if (!checked.ok()) {
    clear();
    return checked;
  }
  // The checksum proves the bytes are what was saved, not that a hand-made file is sane.
  std::size_t known = 0;
  std::size_t lethal = 0;
  for (std::size_t i = 0; i < kMapMemoryCells; ++i) {
    if (!valid_cost(cost_[i])) {
      checked.fail(rcs::SavedError::kBadPayload,
                   "%.*s: refused: cell %zu (col %zu, row %zu) has cost %u, outside the scale",
                   path_length(path), path.data(), i, i % kMapMemoryCols, i / kMapMemoryCols,
                   static_cast<unsigned>(cost_[i]));
      clear();
      return checked;
    }
    known += cost_[i] != kCostUnknown ? 1u : 0u;
    lethal += cost_[i] == kCostLethal ? 1u : 0u;
  }
  const std::uint32_t recorded = rcs::load_le32(&meta[kMetaKnownCells]);
  if (known != recorded) {
    checked.fail(rcs::SavedError::kBadPayload, "%.*s: refused: %zu known cells, the header says %u",
                 path_length(path), path.data(), known, static_cast<unsigned>(recorded));
    clear();
    return checked;
  }
  if (known > 0 && lethal == known) {
    checked.fail(rcs::SavedError::kBadPayload,
                 "%.*s: refused: every one of its %zu known cells is lethal (no map a vehicle "
                 "learns)",
                 path_length(path), path.data(), known);
    clear();
    return checked;
  }
  origin_ = file_origin;
  return r;
}

}  // namespace traverse::mapping::memory
