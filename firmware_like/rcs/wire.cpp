#include "firmware_like/rcs/wire.hpp"

#include "firmware_like/rcs/crc32c.hpp"

namespace traverse::rcs {
namespace {

static_assert(kWireOffsetCrc + 4 == kWireHeaderSize);

// The CRC covers the header with its CRC field read as zero, then the payload.
std::uint32_t datagram_crc(const std::byte* header, std::span<const std::byte> payload) {
  constexpr std::byte kZeros[4] = {};
  std::uint32_t crc = crc32c_update(kCrc32cEmpty, header, kWireOffsetCrc);
  crc = crc32c_update(crc, kZeros, sizeof(kZeros));
  return crc32c_update(crc, payload.data(), payload.size());
}

}  // namespace

std::size_t encode_datagram(const WireHeader& header, std::span<const std::byte> payload,
                            std::span<std::byte> out) {
  if (payload.size() > kWireMaxPayload)
    return 0;
  const std::size_t size = kWireHeaderSize + payload.size();
  if (out.size() < size)
    return 0;
  std::byte* p = out.data();
  store_le32(p + kWireOffsetMagic, kWireMagic);
  store_le16(p + kWireOffsetVersion, kWireVersion);
  store_le16(p + kWireOffsetTypeId, header.type_id);
  store_le16(p + kWireOffsetChannelId, header.channel_id);
  store_le16(p + kWireOffsetFlags, header.flags);
  store_le64(p + kWireOffsetSequence, header.sequence);
  store_le64(p + kWireOffsetTimestamp, static_cast<std::uint64_t>(header.timestamp));
  store_le32(p + kWireOffsetLength, static_cast<std::uint32_t>(payload.size()));
  if (!payload.empty())
    std::memcpy(p + kWireHeaderSize, payload.data(), payload.size());
  store_le32(p + kWireOffsetCrc, datagram_crc(p, payload));
  return size;
}

DecodeResult decode_datagram(std::span<const std::byte> datagram,
                             std::span<const MessageTypeInfo> known_types) {
  DecodeResult result;
  if (datagram.size() < kWireHeaderSize) {
    result.error = WireError::kShort;
    return result;
  }
  const std::byte* p = datagram.data();
  WireHeader& h = result.header;
  h.type_id = load_le16(p + kWireOffsetTypeId);
  h.channel_id = load_le16(p + kWireOffsetChannelId);
  h.flags = load_le16(p + kWireOffsetFlags);
  h.sequence = load_le64(p + kWireOffsetSequence);
  h.timestamp = static_cast<Nanos>(load_le64(p + kWireOffsetTimestamp));
  h.payload_length = load_le32(p + kWireOffsetLength);

  if (load_le32(p + kWireOffsetMagic) != kWireMagic) {
    result.error = WireError::kBadMagic;
    return result;
  }
  if (load_le16(p + kWireOffsetVersion) != kWireVersion) {
    result.error = WireError::kBadVersion;
    return result;
  }
  // Compared without adding to the header size, so a huge length cannot wrap on 32-bit size_t.
  const std::size_t available = datagram.size() - kWireHeaderSize;
  if (h.payload_length > kWireMaxPayload) {
    result.error = WireError::kLong;
    return result;
  }
  if (h.payload_length > available) {
    result.error = WireError::kShort;
    return result;
  }
  if (h.payload_length < available) {
    result.error = WireError::kLong;
    return result;
  }
  const std::span<const std::byte> payload = datagram.subspan(kWireHeaderSize);
  // CRC before the fields it protects are interpreted, so damage is reported as damage.
  if (load_le32(p + kWireOffsetCrc) != datagram_crc(p, payload)) {
    result.error = WireError::kBadCrc;
    return result;
  }
  if ((h.flags & ~kWireKnownFlags) != 0) {
    result.error = WireError::kBadFlags;
    return result;
  }
  const MessageTypeInfo* type = nullptr;
  for (const MessageTypeInfo& info : known_types) {
    if (info.id == h.type_id) {
      type = &info;
      break;
    }
  }
  if (type == nullptr) {
    result.error = WireError::kUnknownType;
    return result;
  }
  if (h.payload_length != type->size) {
    result.error = WireError::kLengthMismatch;
    return result;
  }
  result.payload = payload;
  result.type = type;
  return result;
}

const char* to_string(WireError error) {
  switch (error) {
    case WireError::kNone:
      return "none";
    case WireError::kShort:
      return "short";
    case WireError::kLong:
      return "long";
    case WireError::kBadMagic:
      return "bad magic";
    case WireError::kBadVersion:
      return "bad version";
    case WireError::kBadCrc:
      return "bad crc";
    case WireError::kBadFlags:
      return "bad flags";
    case WireError::kUnknownType:
      return "unknown type";
    case WireError::kLengthMismatch:
      return "length mismatch";
    case WireError::kCount:
      break;
  }
  return "invalid";
}

}  // namespace traverse::rcs
