// Fuzzes the IMU frame parser (docs/imu-frame.md) on arbitrary byte streams fed in arbitrary
// pieces: it must always make progress, and every frame it accepts must encode back to a frame
// that parses to the same sample.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "drivers/imu/imu_frame.hpp"

using namespace traverse::drivers::imu;

namespace {
void check_round_trip(const ImuSample& sample) {
  std::byte frame[kImuMaxFrameSize];
  const std::size_t n = encode_imu_frame(sample, frame);
  if (n == 0)
    std::abort();  // the parser accepted what the encoder cannot write
  ImuFrameParser parser;
  ImuSample again;
  const ImuFeedResult result = parser.feed(std::span(frame, n), again);
  if (!result.frame || result.consumed != n)
    std::abort();
  if (again.sequence != sample.sequence || again.timestamp_us != sample.timestamp_us ||
      again.has_magnetometer != sample.has_magnetometer) {
    std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0)
    return 0;
  // The first byte picks the piece size, so splits at every position get exercised.
  const std::size_t piece = 1 + data[0] % 64;
  auto bytes = std::as_bytes(std::span(data + 1, size - 1));
  ImuFrameParser parser;
  ImuSample sample;
  while (!bytes.empty()) {
    const auto chunk = bytes.first(bytes.size() < piece ? bytes.size() : piece);
    std::size_t offset = 0;
    while (offset < chunk.size()) {
      const ImuFeedResult result = parser.feed(chunk.subspan(offset), sample);
      if (result.consumed == 0 && !result.frame)
        std::abort();  // no progress
      if (result.consumed > chunk.size() - offset)
        std::abort();
      offset += result.consumed;
      if (result.frame)
        check_round_trip(sample);
    }
    bytes = bytes.subspan(chunk.size());
  }
  parser.flush();
  return 0;
}
