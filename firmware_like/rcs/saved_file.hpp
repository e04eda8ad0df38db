// The one file format for everything Traverse remembers between runs (the WM2 map memory, the BG2
// route; paper sections 4 and 5, DESIGN.md section 6): a fixed little-endian header, versioned and
// checksummed, then the payload. Files are replaced atomically, and a damaged file is reported with
// its name and the reason and never trusted. Neither save nor load allocates. See
// docs/map-memory.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace traverse::rcs {

// Header layout (all little-endian; docs/map-memory.md has the table).
constexpr std::array<char, 4> kSavedMagic = {'T', 'R', 'V', 'S'};
constexpr std::uint16_t kSavedFormatVersion = 1;
constexpr std::size_t kSavedHeaderSize = 24;
constexpr std::size_t kSavedOffsetMagic = 0;
constexpr std::size_t kSavedOffsetFormatVersion = 4;
constexpr std::size_t kSavedOffsetKind = 6;
constexpr std::size_t kSavedOffsetPayloadVersion = 8;
constexpr std::size_t kSavedOffsetReserved = 10;  // zero; covered by the header CRC
constexpr std::size_t kSavedOffsetPayloadLength = 12;
constexpr std::size_t kSavedOffsetPayloadCrc = 16;
constexpr std::size_t kSavedOffsetHeaderCrc = 20;  // CRC-32C of bytes 0..19

// Longest path save and load accept (with room for ".tmp"); longer paths are refused.
constexpr std::size_t kSavedMaxPath = 480;
// Room for the path twice (save errors name the file and its .tmp) and the reason.
constexpr std::size_t kSavedMaxMessage = 2 * kSavedMaxPath + 160;
// Largest part list for the scatter/gather forms.
constexpr std::size_t kSavedMaxParts = 8;

// What a file holds, so that a route is never read as a map.
enum class SavedKind : std::uint16_t {
  kMapMemory = 1,
  kRoute = 2,
  kColourModels = 16,     // SP1's learned ground and background colour models
  kColourPrior = 17,      // an a priori colour model (mulch, white lime, orange fence)
  kTerrainModels = 18,    // SP2's learned terrain models (appearance and traversability)
  kOperatorCounter = 32,  // the operator link's highest accepted counter (docs/security.md)
  kCounterEpoch = 33,     // a bridge sender's last counter epoch (docs/security.md)
  kSavedSet = 34,         // which versions of the learnt files make one set (saved_set.hpp)
};

const char* to_string(SavedKind kind);

// Why a save or load failed, in the order load checks.
enum class SavedError : std::uint8_t {
  kNone,
  kPathTooLong,
  kMissing,              // no such file
  kOpenFailed,           // exists but cannot be opened (permissions, a directory, ...)
  kReadFailed,           // an I/O error while reading
  kTruncated,            // shorter than the header, or than header + payload length
  kBadMagic,             // not a Traverse saved file
  kWrongFormatVersion,   // another version of this header
  kHeaderChecksum,       // header damaged
  kWrongKind,            // a route where a map was expected, or the reverse
  kWrongPayloadVersion,  // same kind, other payload layout
  kPayloadTooLarge,      // more than the caller's buffer holds
  kTrailingBytes,        // longer than header + payload length
  kPayloadChecksum,      // payload damaged
  kBadPayload,           // checksum fine but the content is refused by the payload's reader
  kWriteFailed,          // any step of save: create, write, fsync, rename, directory fsync
};

const char* to_string(SavedError error);

// An error value with a message that names the file and the reason, formatted into a fixed
// buffer (no allocation), e.g. "maps/wm2.trvs: truncated (expected 1048 bytes, got 1000)".
struct SavedResult {
  SavedError error = SavedError::kNone;
  std::uint32_t payload_length = 0;  // bytes of payload read, when load succeeded
  std::array<char, kSavedMaxMessage> message{};

  bool ok() const { return error == SavedError::kNone; }
  const char* what() const { return message.data(); }
  // Sets error and message (printf-style); returns *this so that callers can `return r.fail(...)`.
  SavedResult& fail(SavedError e, const char* format, ...) __attribute__((format(printf, 3, 4)));
};

// The error of a payload whose checksum is fine but whose content its reader refuses:
// "PATH: bad payload (WHAT)".
SavedResult bad_payload(std::string_view path, const char* what);

// Writes header + payload to `path`.tmp, fsyncs it, renames it over `path` and fsyncs the
// directory. A crash at any point leaves either the old file or the new one at `path`; on failure
// the temporary file is removed and `path` is untouched.
SavedResult save_file(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                      std::span<const std::byte> payload);
// The same with the payload given in parts (written back to back), so that a large raster need
// not be copied into one buffer first. At most kSavedMaxParts parts.
SavedResult save_file_parts(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                            std::span<const std::span<const std::byte>> parts);

// Reads `path` into `buffer` and checks it fully before returning ok: the header (magic, format
// version, header CRC, kind, payload version), the size, then the payload CRC. payload_length says
// how much of `buffer` holds the payload. On failure the buffer's content is unspecified.
SavedResult load_file(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                      std::span<std::byte> buffer);
// The same, filling `parts` in order; the payload must fit their total size.
SavedResult load_file_parts(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                            std::span<const std::span<std::byte>> parts);

// The header for a payload, as save writes it (also used by tests to craft files).
std::array<std::byte, kSavedHeaderSize> make_header(SavedKind kind, std::uint16_t payload_version,
                                                    std::uint32_t payload_length,
                                                    std::uint32_t payload_crc);

}  // namespace traverse::rcs
