// Fuzzes the saved-file reader (firmware_like/rcs/saved_file; docs/map-memory.md) with any bytes
// as the file, asked for every kind: a refusal names the file and the reason; an acceptance means
// the header is the one save writes for that payload (so saving the payload again gives the same
// bytes) and the payload is the rest of the file.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "tests/fuzz/fuzz_support.hpp"

namespace {

using traverse::rcs::SavedKind;

constexpr SavedKind kKinds[] = {SavedKind::kMapMemory, SavedKind::kRoute, SavedKind::kColourModels,
                                SavedKind::kColourPrior, SavedKind::kTerrainModels};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace rcs = traverse::rcs;
  using traverse::fuzz::ScratchFile;
  static const ScratchFile file("saved_file");
  static const ScratchFile resaved("saved_file_again");
  static std::array<std::byte, 1u << 16> buffer;
  const std::span<const std::uint8_t> input(data, size);
  file.write(input);
  // The version the file claims, so that acceptance is reachable; and one it does not claim.
  const std::uint16_t claimed =
      size >= rcs::kSavedHeaderSize
          ? static_cast<std::uint16_t>(data[rcs::kSavedOffsetPayloadVersion] |
                                       data[rcs::kSavedOffsetPayloadVersion + 1] << 8)
          : 1;
  for (const SavedKind kind : kKinds) {
    for (const std::uint16_t version : {claimed, static_cast<std::uint16_t>(claimed + 1)}) {
      const rcs::SavedResult r = rcs::load_file(file.path(), kind, version, buffer);
      if (!r.ok()) {
        traverse::fuzz::require_named_refusal(r, file.path());
        TRAVERSE_FUZZ_REQUIRE(size >= rcs::kSavedHeaderSize ||
                              r.error == rcs::SavedError::kTruncated);
        continue;
      }
      TRAVERSE_FUZZ_REQUIRE(version == claimed);
      TRAVERSE_FUZZ_REQUIRE(r.payload_length == size - rcs::kSavedHeaderSize);
      TRAVERSE_FUZZ_REQUIRE(
          r.payload_length == 0 ||
          std::memcmp(buffer.data(), data + rcs::kSavedHeaderSize, r.payload_length) == 0);
      const std::span<const std::byte> payload(buffer.data(), r.payload_length);
      const rcs::SavedResult saved = rcs::save_file(resaved.path(), kind, version, payload);
      TRAVERSE_FUZZ_REQUIRE(saved.ok());
      const auto header = rcs::make_header(kind, version, r.payload_length,
                                           rcs::crc32c_update(rcs::kCrc32cEmpty, payload));
      TRAVERSE_FUZZ_REQUIRE(std::memcmp(header.data(), data, header.size()) == 0);
      // A smaller buffer than the payload is refused, never overrun.
      if (r.payload_length > 0) {
        const rcs::SavedResult small = rcs::load_file(
            file.path(), kind, version, std::span(buffer.data(), r.payload_length - 1));
        TRAVERSE_FUZZ_REQUIRE(small.error == rcs::SavedError::kPayloadTooLarge);
      }
    }
  }
  return 0;
}
