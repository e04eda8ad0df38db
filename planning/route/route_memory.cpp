#include "planning/route/route_memory.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "firmware_like/rcs/wire.hpp"

namespace traverse::planning::route {

namespace {

constexpr std::size_t kMetaZone = 0;        // u8, 1..60
constexpr std::size_t kMetaHemisphere = 1;  // u8, 1 north, 0 south
constexpr std::size_t kMetaReserved = 2;    // u16, zero
constexpr std::size_t kMetaCount = 4;       // u32, points that follow
constexpr std::size_t kMetaReserved2 = 8;   // u64, zero

int path_length(std::string_view path) {
  return static_cast<int>(std::min<std::size_t>(path.size(), rcs::kSavedMaxPath));
}

}  // namespace

std::size_t encode_route(const Route& route, std::span<std::byte> out) {
  const std::size_t length = kRouteMetaSize + route.points.size() * kRoutePointSize;
  if (route.utm_zone < 1 || route.utm_zone > 60 || out.size() < length)
    return 0;
  std::memset(out.data(), 0, kRouteMetaSize);
  out[kMetaZone] = static_cast<std::byte>(route.utm_zone);
  out[kMetaHemisphere] = static_cast<std::byte>(route.north ? 1 : 0);
  rcs::store_le32(&out[kMetaCount], static_cast<std::uint32_t>(route.points.size()));
  std::byte* p = out.data() + kRouteMetaSize;
  for (const Point2d& point : route.points) {
    rcs::store_le64(p, std::bit_cast<std::uint64_t>(point.x));
    rcs::store_le64(p + 8, std::bit_cast<std::uint64_t>(point.y));
    p += kRoutePointSize;
  }
  return length;
}

rcs::SavedResult RouteMemory::save(std::string_view path, const Route& route) {
  rcs::SavedResult r;
  if (route.utm_zone < 1 || route.utm_zone > 60) {
    return r.fail(rcs::SavedError::kWriteFailed, "%.*s: save failed: route has no UTM zone (%d)",
                  path_length(path), path.data(), route.utm_zone);
  }
  const std::size_t length = encode_route(route, buffer_);
  return rcs::save_file(path, rcs::SavedKind::kRoute, kRoutePayloadVersion,
                        std::span<const std::byte>(buffer_.data(), length));
}

rcs::SavedResult RouteMemory::load(std::string_view path, int utm_zone, bool north, Route& out) {
  out.points.clear();
  out.utm_zone = utm_zone;
  out.north = north;
  rcs::SavedResult r = rcs::load_file(path, rcs::SavedKind::kRoute, kRoutePayloadVersion, buffer_);
  if (!r.ok())
    return r;
  const int n = path_length(path);
  const char* name = path.data();
  using rcs::SavedError;
  rcs::SavedResult refused;
  if (r.payload_length < kRouteMetaSize) {
    return refused.fail(SavedError::kBadPayload, "%.*s: refused: payload is %u bytes, under %zu", n,
                        name, static_cast<unsigned>(r.payload_length), kRouteMetaSize);
  }
  const int zone = static_cast<int>(buffer_[kMetaZone]);
  const unsigned hemisphere = static_cast<unsigned>(buffer_[kMetaHemisphere]);
  if (zone < 1 || zone > 60 || hemisphere > 1) {
    return refused.fail(SavedError::kBadPayload,
                        "%.*s: refused: invalid UTM zone %d (hemisphere %u)", n, name, zone,
                        hemisphere);
  }
  if (zone != utm_zone || (hemisphere == 1) != north) {
    return refused.fail(SavedError::kBadPayload,
                        "%.*s: refused: UTM zone %d%c, this run is in zone %d%c", n, name, zone,
                        hemisphere == 1 ? 'N' : 'S', utm_zone, north ? 'N' : 'S');
  }
  if (rcs::load_le16(&buffer_[kMetaReserved]) != 0 || rcs::load_le64(&buffer_[kMetaReserved2]) != 0)
    return refused.fail(SavedError::kBadPayload, "%.*s: refused: reserved fields set", n, name);
  const std::uint32_t count = rcs::load_le32(&buffer_[kMetaCount]);
  // In 64 bits: a crafted count must not wrap the size check on a 32-bit board.
  const std::uint64_t expected =
      kRouteMetaSize + static_cast<std::uint64_t>(count) * kRoutePointSize;
  if (count > kRouteCapacity || expected != r.payload_length) {
    return refused.fail(SavedError::kBadPayload,
                        "%.*s: refused: %u points in %u bytes (at most %zu points)", n, name,
                        static_cast<unsigned>(count), static_cast<unsigned>(r.payload_length),
                        kRouteCapacity);
  }
  const std::byte* in = buffer_.data() + kRouteMetaSize;
  for (std::uint32_t i = 0; i < count; ++i, in += kRoutePointSize) {
    const Point2d p{std::bit_cast<double>(rcs::load_le64(in)),
                    std::bit_cast<double>(rcs::load_le64(in + 8))};
    // UTM eastings and northings lie within 0..10000 km; anything else is not a position.
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || std::fabs(p.x) > 1e7 ||
        std::fabs(p.y) > 1e7) {
      out.points.clear();
      return refused.fail(SavedError::kBadPayload, "%.*s: refused: point %u is not a position", n,
                          name, static_cast<unsigned>(i));
    }
    out.points.push_back(p);
  }
  return r;
}

}  // namespace traverse::planning::route
