// Fuzzes our MCAP reader (firmware_like/record/mcap_reader; docs/recording.md) with any bytes as a
// recording: it never crashes or reads out of bounds; a refusal gives a reason; what it keeps is
// consistent (every message on a defined channel, its bytes inside the payload); and a damaged
// file read up to its last whole record reads the same when cut there.
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware_like/record/mcap_reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace record = traverse::record;
  record::McapReadLimits limits;
  limits.max_chunk_bytes = 1u << 20;
  limits.max_payload_bytes = 16u << 20;
  const std::span<const std::byte> file(reinterpret_cast<const std::byte*>(data), size);
  record::McapRecording r;
  const bool complete = record::read_mcap(file, r, limits);
  TRAVERSE_FUZZ_REQUIRE(complete == r.complete);
  TRAVERSE_FUZZ_REQUIRE(complete == r.problem.empty());
  TRAVERSE_FUZZ_REQUIRE(r.good_bytes <= size);
  TRAVERSE_FUZZ_REQUIRE(r.chunk_ends.size() == r.chunks);
  for (const record::McapMessage& m : r.messages) {
    TRAVERSE_FUZZ_REQUIRE(r.channel(m.channel) != nullptr);
    TRAVERSE_FUZZ_REQUIRE(m.data_offset + m.data_size <= r.payload.size());
  }
  for (const record::McapChannel& c : r.channels)
    TRAVERSE_FUZZ_REQUIRE(c.schema_id == 0 || r.schema(c.schema_id) != nullptr);
  if (!complete) {
    record::McapRecording again;
    record::read_mcap(file.first(static_cast<std::size_t>(r.good_bytes)), again, limits);
    TRAVERSE_FUZZ_REQUIRE(again.messages.size() == r.messages.size());
    TRAVERSE_FUZZ_REQUIRE(again.payload == r.payload);
  }
  return 0;
}
