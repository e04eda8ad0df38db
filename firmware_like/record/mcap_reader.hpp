// Our MCAP reader, for replay and the tests (issue 28; paper section 6.1): a complete file is
// read through its summary (footer, summary CRC, chunk index, statistics); a damaged or truncated
// one (a power cut, kill -9, a bad sector) is read record by record from the start, keeping every
// chunk that is whole and whose CRC is right, up to the first that is not. Bad input is refused
// with a reason, never trusted and never a crash (it is fuzzed: tests/fuzz/fuzz_mcap_reader.cpp).
// Host and start-up code: it builds std::vector and std::string.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace traverse::record {

struct McapSchema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct McapChannel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::vector<std::pair<std::string, std::string>> metadata;
};

struct McapMessage {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::size_t data_offset = 0;  // in McapRecording::payload
  std::size_t data_size = 0;
};

struct McapMetadata {
  std::string name;
  std::vector<std::pair<std::string, std::string>> pairs;
  const std::string* find(const std::string& key) const {
    for (const auto& [k, v] : pairs)
      if (k == key)
        return &v;
    return nullptr;
  }
};

struct McapReadLimits {
  std::size_t max_chunk_bytes = std::size_t{512} << 20;  // a larger chunk is refused
  // Messages kept in all: 16 GiB on a 64-bit host, 1 GiB on a 32-bit board.
  std::size_t max_payload_bytes =
      sizeof(std::size_t) >= 8 ? std::size_t{1} << 34 : std::size_t{1} << 30;
};

struct McapRecording {
  std::vector<McapSchema> schemas;
  std::vector<McapChannel> channels;
  std::vector<McapMessage> messages;   // in file order (chunk by chunk)
  std::vector<McapMetadata> metadata;  // Metadata records of the data section
  std::vector<std::byte> payload;
  std::string profile;
  std::string library;
  std::size_t chunks = 0;  // whole chunks read
  // Per chunk read, in file order: the byte after its Chunk record and the messages read so far.
  std::vector<std::pair<std::uint64_t, std::size_t>> chunk_ends;
  // True when the file ends with a valid footer and summary and was read through it.
  bool complete = false;
  // Why the file was not read in full ("" when complete): where it stopped and why.
  std::string problem;
  // Bytes from the start up to the end of the last whole record read (a chunk with its index).
  std::uint64_t good_bytes = 0;

  std::span<const std::byte> data(const McapMessage& m) const {
    return std::span<const std::byte>(payload).subspan(m.data_offset, m.data_size);
  }
  const McapChannel* channel(std::uint16_t id) const;
  const McapSchema* schema(std::uint16_t id) const;
  const McapMetadata* find_metadata(const std::string& name) const;
  std::uint64_t count(std::uint16_t channel) const;
};

// Reads `file` (the whole file's bytes). True when it is complete and sound; false when not, with
// everything up to the last whole chunk in `out` and the reason in out.problem.
bool read_mcap(std::span<const std::byte> file, McapRecording& out,
               const McapReadLimits& limits = {});

// The same from a path; false with out.problem naming the file when it cannot be read at all.
bool read_mcap_file(const std::string& path, McapRecording& out, const McapReadLimits& limits = {});

}  // namespace traverse::record
