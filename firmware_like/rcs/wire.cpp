#include "firmware_like/rcs/wire.hpp"

#include <sodium.h>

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

namespace {

// The header's fields into `h` and the checks every datagram gets first, plain or authenticated:
// a whole header, our magic, our version.
WireError read_header(std::span<const std::byte> datagram, WireHeader& h) {
  if (datagram.size() < kWireHeaderSize)
    return WireError::kShort;
  const std::byte* p = datagram.data();
  h.type_id = load_le16(p + kWireOffsetTypeId);
  h.channel_id = load_le16(p + kWireOffsetChannelId);
  h.flags = load_le16(p + kWireOffsetFlags);
  h.sequence = load_le64(p + kWireOffsetSequence);
  h.timestamp = static_cast<Nanos>(load_le64(p + kWireOffsetTimestamp));
  h.payload_length = load_le32(p + kWireOffsetLength);
  if (load_le32(p + kWireOffsetMagic) != kWireMagic)
    return WireError::kBadMagic;
  if (load_le16(p + kWireOffsetVersion) != kWireVersion)
    return WireError::kBadVersion;
  return WireError::kNone;
}

// decode_datagram with the flag bits it accepts as a parameter: the plain path knows none, the
// authenticated one kWireFlagAuthenticated (its trailer already cut off by the caller).
DecodeResult decode_with_flags(std::span<const std::byte> datagram,
                               std::span<const MessageTypeInfo> known_types,
                               std::uint16_t known_flags) {
  DecodeResult result;
  result.error = read_header(datagram, result.header);
  if (result.error != WireError::kNone)
    return result;
  const std::byte* p = datagram.data();
  const WireHeader& h = result.header;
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
  if ((h.flags & ~known_flags) != 0) {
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

}  // namespace

DecodeResult decode_datagram(std::span<const std::byte> datagram,
                             std::span<const MessageTypeInfo> known_types) {
  return decode_with_flags(datagram, known_types, kWireKnownFlags);
}

void hmac_sha256(std::span<const std::byte> key, std::span<const std::byte> message,
                 std::span<std::byte, kWireMacBytes> mac) {
  static_assert(crypto_auth_hmacsha256_BYTES == kWireMacBytes);
  crypto_auth_hmacsha256_state state;
  crypto_auth_hmacsha256_init(&state, reinterpret_cast<const unsigned char*>(key.data()),
                              key.size());
  crypto_auth_hmacsha256_update(&state, reinterpret_cast<const unsigned char*>(message.data()),
                                message.size());
  crypto_auth_hmacsha256_final(&state, reinterpret_cast<unsigned char*>(mac.data()));
  sodium_memzero(&state, sizeof state);  // the state holds the key's pads
}

std::size_t encode_authenticated(const WireHeader& header, std::span<const std::byte> payload,
                                 const WireKey& key, std::uint64_t counter,
                                 std::span<std::byte> out) {
  if (key.id == 0 || payload.size() > kWireMaxAuthenticatedPayload)
    return 0;
  const std::size_t body = kWireHeaderSize + payload.size();
  if (out.size() < body + kWireTrailerSize)
    return 0;
  WireHeader h = header;
  h.flags = static_cast<std::uint16_t>(h.flags | kWireFlagAuthenticated);
  if (encode_datagram(h, payload, out) != body)
    return 0;
  std::byte* trailer = out.data() + body;
  store_le32(trailer + kWireTrailerOffsetKeyId, key.id);
  store_le64(trailer + kWireTrailerOffsetCounter, counter);
  hmac_sha256(key.bytes, out.first(body + kWireTrailerOffsetMac),
              std::span<std::byte, kWireMacBytes>(trailer + kWireTrailerOffsetMac, kWireMacBytes));
  return body + kWireTrailerSize;
}

AuthResult decode_authenticated(std::span<const std::byte> datagram,
                                std::span<const MessageTypeInfo> known_types,
                                std::span<const WireKey> keys) {
  AuthResult result;
  const auto malformed = [&](WireError why) {
    result.error = AuthError::kMalformed;
    result.wire.error = why;
    return result;
  };
  if (const WireError header = read_header(datagram, result.wire.header);
      header != WireError::kNone)
    return malformed(header);
  const std::byte* p = datagram.data();
  const WireHeader& h = result.wire.header;
  if ((h.flags & ~kWireFlagAuthenticated) != 0)
    return malformed(WireError::kBadFlags);
  if ((h.flags & kWireFlagAuthenticated) == 0) {
    result.error = AuthError::kNotAuthenticated;
    return result;
  }
  if (datagram.size() < kWireHeaderSize + kWireTrailerSize)
    return malformed(WireError::kShort);
  // The header's length says where the trailer starts: a datagram cut or padded is malformed,
  // not a wrong key or MAC read from the wrong place. (Only a length check, before the MAC.)
  const std::size_t available = datagram.size() - kWireHeaderSize - kWireTrailerSize;
  if (h.payload_length > kWireMaxAuthenticatedPayload || h.payload_length < available)
    return malformed(WireError::kLong);
  if (h.payload_length > available)
    return malformed(WireError::kShort);
  const std::size_t body = datagram.size() - kWireTrailerSize;
  const std::byte* trailer = p + body;
  result.key_id = load_le32(trailer + kWireTrailerOffsetKeyId);
  result.counter = load_le64(trailer + kWireTrailerOffsetCounter);
  for (const WireKey& key : keys) {
    if (key.id != 0 && key.id == result.key_id) {
      result.key = &key;
      break;
    }
  }
  if (result.key == nullptr) {
    result.error = AuthError::kUnknownKey;
    return result;
  }
  std::array<std::byte, kWireMacBytes> expected;
  hmac_sha256(result.key->bytes, datagram.first(body + kWireTrailerOffsetMac), expected);
  // crypto_verify_32 takes the same time wherever the first differing byte is.
  const int verified =
      crypto_verify_32(reinterpret_cast<const unsigned char*>(trailer + kWireTrailerOffsetMac),
                       reinterpret_cast<const unsigned char*>(expected.data()));
  if (verified != 0) {
    result.error = AuthError::kBadMac;
    return result;
  }
  result.wire = decode_with_flags(datagram.first(body), known_types, kWireFlagAuthenticated);
  if (result.wire.error != WireError::kNone)
    result.error = AuthError::kMalformed;
  return result;
}

const char* to_string(AuthError error) {
  switch (error) {
    case AuthError::kNone:
      return "none";
    case AuthError::kMalformed:
      return "malformed";
    case AuthError::kNotAuthenticated:
      return "not authenticated";
    case AuthError::kUnknownKey:
      return "unknown key";
    case AuthError::kBadMac:
      return "bad mac";
    case AuthError::kCount:
      break;
  }
  return "invalid";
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
