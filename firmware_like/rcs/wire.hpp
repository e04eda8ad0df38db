// The wire encoding for channels that leave the board: one message per UDP datagram, a fixed
// little-endian header (magic, version, type, channel, sequence, timestamp, length) and a CRC-32C
// over header and payload (DESIGN.md section 4; the NML role, paper section 2.1). Operator commands
// carry a trailer after the CRC with a key id, a counter and an HMAC-SHA-256 over everything before
// it (DESIGN.md section 4: "commands from the OCU also carry an HMAC and a monotonic counter";
// docs/security.md). See docs/wire.md.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "firmware_like/rcs/message_type.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

// The header is written field by field and is the same on any host. The payload is the message
// struct's own bytes, so both ends must share its layout: every board we build for (x86-64,
// aarch64, armhf) is little-endian, and a big-endian port would need per-field payload codecs.
static_assert(std::endian::native == std::endian::little,
              "wire payloads are raw little-endian message structs");

constexpr std::uint32_t kWireMagic = 0x31565254u;  // "TRV1" in the first four bytes on the wire
constexpr std::uint16_t kWireVersion = 1;
constexpr std::size_t kWireHeaderSize = 36;
// Largest UDP payload over IPv4. Anything above 1472 bytes is fragmented by IP on Ethernet.
constexpr std::size_t kWireMaxDatagram = 65507;
constexpr std::size_t kWireMaxPayload = kWireMaxDatagram - kWireHeaderSize;
// The plain path (decode_datagram, the bridges) knows no flag bits: a datagram with a flag it does
// not know is refused, not guessed at. decode_authenticated knows kWireFlagAuthenticated alone.
constexpr std::uint16_t kWireKnownFlags = 0;
// Set on an authenticated datagram: the 44-byte trailer below follows the payload.
constexpr std::uint16_t kWireFlagAuthenticated = 0x0001;

// Byte offsets of the header fields (docs/wire.md has the table).
constexpr std::size_t kWireOffsetMagic = 0;
constexpr std::size_t kWireOffsetVersion = 4;
constexpr std::size_t kWireOffsetTypeId = 6;
constexpr std::size_t kWireOffsetChannelId = 8;
constexpr std::size_t kWireOffsetFlags = 10;
constexpr std::size_t kWireOffsetSequence = 12;
constexpr std::size_t kWireOffsetTimestamp = 20;
constexpr std::size_t kWireOffsetLength = 28;
constexpr std::size_t kWireOffsetCrc = 32;

struct WireHeader {
  std::uint16_t type_id = 0;
  std::uint16_t channel_id = 0;
  std::uint16_t flags = 0;
  std::uint64_t sequence = 0;        // the channel's generation counter
  Nanos timestamp = 0;               // when the message was written, on the writer's clock
  std::uint32_t payload_length = 0;  // filled by decode; encode takes the payload's size
};

// Little-endian stores and loads, byte by byte so that host order and alignment never matter.
constexpr void store_le16(std::byte* p, std::uint16_t v) {
  p[0] = static_cast<std::byte>(v & 0xFFu);
  p[1] = static_cast<std::byte>(v >> 8);
}
constexpr void store_le32(std::byte* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
constexpr void store_le64(std::byte* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
constexpr std::uint16_t load_le16(const std::byte* p) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(p[0]) |
                                    (static_cast<unsigned>(p[1]) << 8));
}
constexpr std::uint32_t load_le32(const std::byte* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
// IEEE-754 single precision as its 32 bits, little-endian.
inline void store_le_f32(std::byte* p, float v) {
  store_le32(p, std::bit_cast<std::uint32_t>(v));
}
inline float load_le_f32(const std::byte* p) {
  return std::bit_cast<float>(load_le32(p));
}
constexpr std::uint64_t load_le64(const std::byte* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// Writes header and payload into `out`. Returns the datagram size, or 0 when `out` is too small
// or the payload is longer than kWireMaxPayload. Does not check the type against a catalog.
std::size_t encode_datagram(const WireHeader& header, std::span<const std::byte> payload,
                            std::span<std::byte> out);

// Why a datagram was refused, in the order decode_datagram checks.
enum class WireError : std::uint8_t {
  kNone,            // accepted
  kShort,           // shorter than the header, or than the header's payload length says
  kLong,            // payload length above kWireMaxPayload, or bytes after the payload
  kBadMagic,        // not ours (or not this encoding)
  kBadVersion,      // another version of the encoding
  kBadCrc,          // damaged in transit
  kBadFlags,        // a flag bit this build does not know
  kUnknownType,     // a message type id this program does not know
  kLengthMismatch,  // payload length differs from the type's size
  kCount,           // number of reasons, for counters; never returned
};

const char* to_string(WireError error);

struct DecodeResult {
  WireError error = WireError::kNone;
  WireHeader header{};
  std::span<const std::byte> payload{};   // points into the datagram; empty unless accepted
  const MessageTypeInfo* type = nullptr;  // the matching entry of known_types when accepted
};

// Checks, in order: size against the header, magic, version, payload length against the
// datagram size and kWireMaxPayload, CRC, flags, type id among known_types, payload length
// against that type's size. The header fields are filled whenever a whole header was received,
// so a rejection can still be logged with its channel and sequence.
DecodeResult decode_datagram(std::span<const std::byte> datagram,
                             std::span<const MessageTypeInfo> known_types);

// Typed helpers for one message: the payload is the struct's bytes (see the static_assert above).
template <Message T>
std::size_t encode_message(WireHeader header, const T& message, std::span<std::byte> out) {
  header.type_id = T::kTypeId;
  return encode_datagram(header, std::as_bytes(std::span<const T, 1>(&message, 1)), out);
}

// Copies an accepted payload into `out` when it carries T; false otherwise.
template <Message T>
bool payload_as(const DecodeResult& result, T& out) {
  if (result.error != WireError::kNone || result.header.type_id != T::kTypeId ||
      result.payload.size() != sizeof(T)) {
    return false;
  }
  std::memcpy(&out, result.payload.data(), sizeof(T));
  return true;
}

// Rejections per reason, for a bridge's status message. Owned by the receiving thread; copy it
// into a status message to publish it elsewhere.
class WireRejectCounters {
 public:
  void record(WireError error) {
    const auto i = static_cast<std::size_t>(error);
    if (i < counts_.size())
      ++counts_[i];
  }
  // count(WireError::kNone) is the number of accepted datagrams.
  std::uint64_t count(WireError error) const {
    const auto i = static_cast<std::size_t>(error);
    return i < counts_.size() ? counts_[i] : 0;
  }
  std::uint64_t accepted() const { return counts_[0]; }
  // All rejections, whatever the reason (accepted datagrams are not included).
  std::uint64_t total() const {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i < counts_.size(); ++i)
      sum += counts_[i];
    return sum;
  }
  void reset() { counts_.fill(0); }

 private:
  std::array<std::uint64_t, static_cast<std::size_t>(WireError::kCount)> counts_{};
};

// ---- Authenticated datagrams (operator commands; docs/wire.md "The authentication trailer") ----
//
// header (flags = kWireFlagAuthenticated, CRC as above) | payload | key_id u32 LE | counter u64 LE
// | mac[32] = HMAC-SHA-256(key, every byte before the mac).
constexpr std::size_t kWireKeyBytes = 32;
constexpr std::size_t kWireMacBytes = 32;
constexpr std::size_t kWireTrailerSize = 4 + 8 + kWireMacBytes;
static_assert(kWireTrailerSize == 44);
// Offsets from the end of the payload.
constexpr std::size_t kWireTrailerOffsetKeyId = 0;
constexpr std::size_t kWireTrailerOffsetCounter = 4;
constexpr std::size_t kWireTrailerOffsetMac = 12;
constexpr std::size_t kWireMaxAuthenticatedPayload = kWireMaxPayload - kWireTrailerSize;

// A pre-shared key and the id that names it on the wire (docs/security.md, "The key file").
struct WireKey {
  std::uint32_t id = 0;  // 1..2^32-1; 0 is never a key
  std::array<std::byte, kWireKeyBytes> bytes{};
};

// HMAC-SHA-256 of `message` under a key of any length (libsodium's crypto_auth_hmacsha256 with
// its init/update/final, so RFC 4231's test keys of other lengths work too). No allocation.
void hmac_sha256(std::span<const std::byte> key, std::span<const std::byte> message,
                 std::span<std::byte, kWireMacBytes> mac);

// Writes header (its flags with kWireFlagAuthenticated added), payload and trailer into `out`.
// Returns the datagram size, or 0 when `out` is too small, the payload is over
// kWireMaxAuthenticatedPayload or the key id is 0.
std::size_t encode_authenticated(const WireHeader& header, std::span<const std::byte> payload,
                                 const WireKey& key, std::uint64_t counter,
                                 std::span<std::byte> out);

template <Message T>
std::size_t encode_authenticated_message(WireHeader header, const T& message, const WireKey& key,
                                         std::uint64_t counter, std::span<std::byte> out) {
  header.type_id = T::kTypeId;
  return encode_authenticated(header, std::as_bytes(std::span<const T, 1>(&message, 1)), key,
                              counter, out);
}

// Why an authenticated datagram was refused, in the order decode_authenticated checks.
enum class AuthError : std::uint8_t {
  kNone,              // the MAC is right and the datagram decoded (see DecodeResult)
  kMalformed,         // a wire error (AuthResult::wire.error says which), or too short for the
                      // trailer
  kNotAuthenticated,  // a well-formed header without kWireFlagAuthenticated
  kUnknownKey,        // the trailer's key id is none of the keys given
  kBadMac,            // the MAC does not match (forged, damaged or another key)
  kCount,
};
const char* to_string(AuthError error);

struct AuthResult {
  AuthError error = AuthError::kNone;
  DecodeResult wire;  // header always when a whole header arrived; payload and type when kNone
  std::uint32_t key_id = 0;      // from the trailer, once the datagram is long enough to hold one
  std::uint64_t counter = 0;     // from the trailer; trustworthy only when error is kNone
  const WireKey* key = nullptr;  // the matching key, once found
};

// Checks, in order: a whole header with the right magic and version (else kMalformed), flags
// (unknown bits: kMalformed; kWireFlagAuthenticated clear: kNotAuthenticated), the datagram's
// size against header + payload length + trailer (kMalformed), the key id among `keys`
// (kUnknownKey), the MAC in constant time (kBadMac), then the rest as decode_datagram does over
// header and payload (kMalformed with the wire error). The MAC is checked before any field it
// covers is trusted. No allocation.
AuthResult decode_authenticated(std::span<const std::byte> datagram,
                                std::span<const MessageTypeInfo> known_types,
                                std::span<const WireKey> keys);

}  // namespace traverse::rcs
