// The MCAP writer of the recorder (issue 28; paper section 6.1), our own so that it runs on the
// vehicle's boards with fixed memory: every buffer, the compression context and the summary's
// tables are sized in open(), and nothing after it allocates, so the recorder's writer thread can
// write for hours without touching the heap (DESIGN.md section 3).
//
// The file it writes: magic, Header, every Schema and Channel record, then whole Chunk records
// (Message records, optionally zstd or lz4 compressed, with the CRC of the uncompressed records),
// each followed by its MessageIndex records; at the end DataEnd (the CRC of every byte before it),
// the summary (the Schema and Channel records again, Statistics, one ChunkIndex per chunk), the
// SummaryOffset records, the Footer (with the summary's CRC) and the magic. A chunk reaches the
// file in one piece once it is full, so a file cut anywhere (a power cut, kill -9) still holds
// every chunk before the cut whole: both our reader and @mcap/core's stream reader read those.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "firmware_like/record/mcap_format.hpp"

namespace traverse::record {

struct McapWriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 1;  // zstd's fastest: a vehicle board's core spends itself on the controller
  // A chunk is written once its records reach this many bytes (one message larger than this
  // makes a chunk of its own).
  std::size_t chunk_bytes = 1u << 20;
  std::size_t max_message_bytes = 1u << 20;   // a larger message is refused (kTooLarge)
  std::size_t max_messages_per_chunk = 8192;  // the chunk is written early when it has this many
  std::size_t max_chunks_per_file = 4096;     // file_full() once a file has this many
  // The library name in the Header record.
  std::string library = "traverse recorder";
};

enum class WriteStatus : std::uint8_t {
  kOk,
  kNotOpen,     // open() did not succeed, or no file is open
  kIo,          // open(2) or write(2) failed: errno_value() says why
  kTooLarge,    // the message is larger than max_message_bytes
  kCompress,    // the compressor failed (should not happen with buffers of its bound)
  kBadChannel,  // no such channel
  kFileFull,    // max_chunks_per_file chunks written: end the file and begin another
};
const char* to_string(WriteStatus status);

class McapWriter {
 public:
  McapWriter();
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Start-up, before open(): the schemas and channels every file carries. Ids from 1 (schema id
  // 0 means "no schema" in MCAP); channel ids from 0 in the order added.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                            std::string_view message_encoding,
                            std::span<const std::pair<std::string, std::string>> metadata = {});
  std::size_t channel_count() const { return channels_.size(); }
  // Start-up, before open(): a Metadata record (a name and key-value pairs: what was recorded,
  // with which settings) written after the channels at the front of every file.
  void add_metadata(std::string_view name,
                    std::span<const std::pair<std::string, std::string>> pairs);

  // Start-up: every buffer and the compression context; false with `error` when a size is out of
  // range or the compressor cannot be set up.
  bool open(const McapWriterOptions& options, std::string& error);

  // The writer thread's calls: none of them allocates.
  // Creates (truncating) `path` and writes the magic, the Header, the Schema and Channel records.
  WriteStatus begin_file(const char* path);
  // Appends one message to the open chunk, writing the chunk first when it would overflow.
  WriteStatus write_message(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time,
                            std::uint64_t publish_time, std::span<const std::byte> data);
  // Writes the open chunk now (without ending the file).
  WriteStatus flush_chunk();
  // Writes the last chunk, DataEnd, the summary and the footer, and closes the file.
  WriteStatus end_file();

  bool file_open() const { return fd_ >= 0; }
  // No room for another chunk in this file's summary: end it and begin another.
  bool file_full() const { return chunk_count_ >= options_.max_chunks_per_file; }
  // Bytes in the file so far, including the open chunk's records (uncompressed).
  std::uint64_t file_bytes() const { return file_offset_ + staged_ + chunk_length_; }
  std::uint64_t file_messages() const { return file_messages_; }
  std::uint64_t channel_messages(std::uint16_t channel) const;  // in this file
  int errno_value() const { return errno_; }
  const McapWriterOptions& options() const { return options_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time;
    std::uint64_t end_time;
    std::uint64_t offset;
    std::uint64_t length;
    std::uint64_t index_length;
    std::uint64_t compressed_size;
    std::uint64_t uncompressed_size;
  };
  struct IndexEntry {
    std::uint16_t channel;
    std::uint64_t log_time;
    std::uint64_t offset;
  };

  WriteStatus emit(const void* bytes, std::size_t n);
  WriteStatus emit_u8(std::uint8_t v) { return emit(&v, 1); }
  WriteStatus emit_u16(std::uint16_t v);
  WriteStatus emit_u32(std::uint32_t v);
  WriteStatus emit_u64(std::uint64_t v);
  WriteStatus emit_string(std::string_view s);
  WriteStatus emit_record_start(Opcode op, std::uint64_t length);
  WriteStatus flush_staged();
  WriteStatus write_summary();
  std::size_t compress(std::size_t& out_size);

  McapWriterOptions options_;
  bool opened_ = false;
  std::vector<std::vector<std::byte>> schema_records_;  // whole records, encoded at start-up
  std::vector<std::vector<std::byte>> channel_records_;
  std::vector<std::vector<std::byte>> metadata_records_;
  std::vector<std::uint16_t> channels_;  // schema id of each channel
  std::uint16_t next_schema_id_ = 1;

  // The open chunk's records (uncompressed) and its message index.
  std::unique_ptr<std::byte[]> chunk_;
  std::size_t chunk_capacity_ = 0;
  std::size_t chunk_length_ = 0;
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  std::unique_ptr<IndexEntry[]> entries_;
  std::size_t entry_count_ = 0;
  std::unique_ptr<std::byte[]> compressed_;
  std::size_t compressed_capacity_ = 0;
  std::unique_ptr<std::byte[]> zstd_workspace_;
  void* zstd_ = nullptr;  // ZSTD_CCtx, static in zstd_workspace_

  // The file.
  int fd_ = -1;
  int errno_ = 0;
  std::unique_ptr<std::byte[]> staging_;  // small writes gathered before write(2)
  std::size_t staged_ = 0;
  std::uint64_t file_offset_ = 0;  // bytes handed to write(2)
  std::uint32_t crc_ = 0;          // of every byte emitted (the data section's, then the summary's)
  std::unique_ptr<ChunkIndexEntry[]> chunk_index_;
  // Per chunk, per channel: the offset of its MessageIndex record (0: none).
  std::unique_ptr<std::uint64_t[]> index_offsets_;
  std::size_t chunk_count_ = 0;
  std::unique_ptr<std::uint64_t[]> file_channel_messages_;
  std::uint64_t file_messages_ = 0;
  std::uint64_t file_start_time_ = 0;
  std::uint64_t file_end_time_ = 0;
};

}  // namespace traverse::record
