// Fuzzes the channel wire decoder (docs/wire.md): any datagram either decodes to a payload of
// exactly its type's size or is rejected with a reason; nothing else may happen.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "firmware_like/rcs/message_type.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace {
constexpr traverse::rcs::MessageTypeInfo kTypes[] = {
    {"Small", 100, 16},
    {"Large", 101, 4096},
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace traverse::rcs;
  const auto bytes = std::as_bytes(std::span(data, size));
  const DecodeResult result = decode_datagram(bytes, kTypes);
  WireRejectCounters counters;
  counters.record(result.error);
  if (result.error == WireError::kNone) {
    // Accepted: the payload is the type's size and lies inside the datagram.
    if (result.type == nullptr || result.payload.size() != result.type->size)
      std::abort();
    if (result.payload.data() < bytes.data() ||
        result.payload.data() + result.payload.size() > bytes.data() + bytes.size()) {
      std::abort();
    }
    // Re-encoding what was accepted gives the same bytes back.
    std::byte out[kWireMaxDatagram];
    const std::size_t n = encode_datagram(result.header, result.payload, out);
    if (n != size)
      std::abort();
    for (std::size_t i = 0; i < n; ++i) {
      if (out[i] != bytes[i])
        std::abort();
    }
  } else if (counters.total() != 1) {
    std::abort();
  }
  return 0;
}
