// The IMU's binary serial frame: sync bytes, length, flags, sequence, timestamp, angular rates,
// accelerations, temperature, optional magnetometer and a CRC-16 (DESIGN.md section 5, "IMU as
// binary frames with a checksum ... resynchronise after garbage"). Layout: docs/imu-frame.md.
// The simulator uses the encoder; the serial driver feeds received bytes to the parser.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace traverse::drivers::imu {

constexpr std::byte kImuSync0{0xA5};
constexpr std::byte kImuSync1{0x5A};
constexpr std::uint8_t kImuFlagMagnetometer = 0x01;
constexpr std::uint8_t kImuKnownFlags = kImuFlagMagnetometer;

// Byte offsets in a frame; the body (what the length byte counts) starts at kImuOffsetFlags.
constexpr std::size_t kImuOffsetLength = 2;
constexpr std::size_t kImuOffsetFlags = 3;
constexpr std::size_t kImuOffsetSequence = 4;
constexpr std::size_t kImuOffsetTimestamp = 6;
constexpr std::size_t kImuOffsetGyro = 10;
constexpr std::size_t kImuOffsetAccel = 22;
constexpr std::size_t kImuOffsetTemperature = 34;
constexpr std::size_t kImuOffsetMag = 36;  // present only with kImuFlagMagnetometer

constexpr std::size_t kImuPrefixSize = 3;  // sync, sync, length
constexpr std::size_t kImuCrcSize = 2;
constexpr std::uint8_t kImuBodySizeBasic = 33;  // flags .. temperature
constexpr std::uint8_t kImuBodySizeWithMag = kImuBodySizeBasic + 12;
constexpr std::size_t kImuFrameSizeBasic = kImuPrefixSize + kImuBodySizeBasic + kImuCrcSize;
constexpr std::size_t kImuFrameSizeWithMag = kImuPrefixSize + kImuBodySizeWithMag + kImuCrcSize;
constexpr std::size_t kImuMaxFrameSize = kImuFrameSizeWithMag;

// One IMU reading in SI units. Temperature travels as int16 hundredths of a degree.
struct ImuSample {
  std::uint16_t sequence = 0;      // the device's frame counter (wraps)
  std::uint32_t timestamp_us = 0;  // device clock in microseconds (wraps after ~71.6 minutes)
  std::array<float, 3> gyro_rad_s{};
  std::array<float, 3> accel_m_s2{};
  float temperature_c = 0.0f;
  bool has_magnetometer = false;
  std::array<float, 3> mag_ut{};  // microtesla; meaningful only when has_magnetometer
};

// Writes one frame into `out`. Returns its size (kImuFrameSizeBasic or kImuFrameSizeWithMag), or
// 0 when `out` is too small, a value is not finite, or the temperature is outside int16 hundredths.
std::size_t encode_imu_frame(const ImuSample& sample, std::span<std::byte> out);

// Why bytes were refused. Garbage between frames is counted as skipped bytes, not here.
enum class ImuReject : std::uint8_t {
  kBadLength,  // length byte neither body size, or disagrees with the magnetometer flag
  kBadCrc,     // damaged (or a false sync inside other bytes)
  kBadFlags,   // a flag bit this build does not know
  kBadValue,   // CRC good but a value is not finite (a device fault, not line noise)
  kTruncated,  // a frame begun but cut off when flush() was called (port closed, idle gap)
  kCount,      // number of reasons; never counted
};
const char* to_string(ImuReject reason);

struct ImuFeedResult {
  std::size_t consumed = 0;  // bytes of the input taken; feed the rest again
  bool frame = false;        // `out` holds a new sample
};

// Incremental parser: bytes may arrive in any pieces. Holds at most one frame's bytes. After a
// rejected candidate it drops one byte and rescans what it holds, so a frame that began inside
// the bad one is still found. Never allocates; a plain value type.
class ImuFrameParser {
 public:
  // Consumes input until one frame completes (then returns with frame = true and the rest of the
  // input unconsumed) or the input is used up.
  ImuFeedResult feed(std::span<const std::byte> in, ImuSample& out);
  // Discards a partial frame (counted as kTruncated when it had begun with the sync bytes).
  void flush();

  std::uint64_t frames() const { return frames_; }
  std::uint64_t skipped_bytes() const { return skipped_bytes_; }
  std::uint64_t rejected(ImuReject reason) const {
    const auto i = static_cast<std::size_t>(reason);
    return i < rejects_.size() ? rejects_[i] : 0;
  }
  std::uint64_t rejected_total() const;
  std::size_t pending() const { return held_; }

 private:
  enum class Step : std::uint8_t { kNeedMore, kFrame, kDropped };
  Step step(ImuSample& out);
  void drop(std::size_t n);
  void reject(ImuReject reason, std::size_t drop_bytes);

  std::array<std::byte, kImuMaxFrameSize> buffer_{};
  std::size_t held_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t skipped_bytes_ = 0;
  std::array<std::uint64_t, static_cast<std::size_t>(ImuReject::kCount)> rejects_{};
};

}  // namespace traverse::drivers::imu
