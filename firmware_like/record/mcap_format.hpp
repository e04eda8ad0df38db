// The MCAP container format (mcap.dev/spec, major version 0) as the recorder writes it and the
// replay reads it (issue 28; paper section 6.1: the vehicle's data recorded and replayed single
// step): the record opcodes, the magic, the chunk compressions and the CRC-32 the format uses
// (zlib's, not the wire's CRC-32C). Board-safe: no allocation, no OpenCV, nothing of the host.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace traverse::record {

// 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n': at the start and at the end of every file.
inline constexpr std::uint8_t kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// A record is its opcode (1 byte), its content length (u64) and its content.
inline constexpr std::size_t kRecordPrefixBytes = 9;
// The footer's content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::size_t kFooterContentBytes = 20;

enum class Compression : std::uint8_t { kNone, kZstd, kLz4 };

// As the Chunk record names it: "", "zstd" or "lz4".
const char* compression_name(Compression compression);
// false when `name` is none of those.
bool compression_from_name(const char* name, std::size_t length, Compression& out);

// The profile of our files (Header.profile): no ROS or Foxglove profile applies; the schemas
// are the catalog's own (firmware_like/record/message_schema.hpp).
inline constexpr char kMcapProfile[] = "traverse";
// Schema.encoding and Channel.message_encoding of the catalog's messages (docs/recording.md).
inline constexpr char kSchemaEncoding[] = "traverse.struct";
inline constexpr char kMessageEncoding[] = "traverse.struct";

// CRC-32 (ISO-HDLC, zlib's crc32), as MCAP's chunk, data and summary CRCs are: start with 0 and
// feed the bytes in as many pieces as convenient.
std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::byte> bytes);

}  // namespace traverse::record
