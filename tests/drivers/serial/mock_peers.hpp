// Mock serial peers for host tests (DESIGN.md section 5: "the same drivers run against mock peers
// ... serial over a pseudo-terminal pair"): a GPS writing NMEA cycles and an IMU writing binary
// frames on a pty master, driven by simulated time so every byte is a known answer. Faults on
// demand: a bad checksum, bursts of binary garbage, a hang-up.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/imu/imu_frame.hpp"
#include "drivers/serial/nmea_writer.hpp"
#include "firmware_like/rcs/time.hpp"
#include "tests/support/pty_pair.hpp"

namespace traverse::test {

// Metres per degree of latitude on the sphere the mock flies over (flat-earth steps are exact
// enough for a track of a few metres).
constexpr double kMockEarthRadiusM = 6'371'000.0;
constexpr std::size_t kMockMaxGarbage = 256;

// A straight line at constant velocity; `start` also supplies talker, altitude, quality and DOPs.
struct GpsScript {
  drivers::gps::NmeaFixData start{};
  double north_mps = 0.0;
  double east_mps = 0.0;
  rcs::Nanos period = 200 * rcs::kNanosPerMilli;  // 5 Hz
};

class MockGps {
 public:
  MockGps(PtyPair& pty, const GpsScript& script) : pty_(&pty), script_(script) {}

  // The fix of cycle k, sent at simulated time k * period.
  drivers::gps::NmeaFixData fix_at(std::uint32_t cycle) const;

  // Sends every cycle due at or before `now` (simulated time since the start). While hung up the
  // due cycles pass unsent, like a receiver that is off. False when a write was refused or short.
  bool step(rcs::Nanos now);

  void corrupt_next_checksum() { corrupt_next_ = true; }  // the next cycle's GGA
  // `bytes` of binary garbage (never '$', so no false sentence starts) before the next cycle.
  void inject_garbage(std::size_t bytes);
  void hang_up();                             // closes the master: the slave side reads EIO
  void attach(PtyPair& pty) { pty_ = &pty; }  // the device is back, on another pty

  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint32_t cycles_sent() const { return cycles_sent_; }
  std::uint32_t next_cycle() const { return next_cycle_; }

 private:
  PtyPair* pty_;
  GpsScript script_;
  std::uint32_t next_cycle_ = 0;
  std::uint32_t cycles_sent_ = 0;
  std::uint64_t bytes_written_ = 0;
  bool corrupt_next_ = false;
  std::size_t garbage_pending_ = 0;
  std::uint32_t noise_ = 0x1234'5678u;
  std::array<char, kMockMaxGarbage + 4 * drivers::gps::kNmeaMaxEncoded> buffer_{};
};

// Constant yaw rate, gravity on z, at a fixed rate.
struct ImuScript {
  float yaw_rate_rad_s = 0.0f;
  std::uint16_t start_sequence = 0;
  std::uint32_t start_timestamp_us = 0;
  float temperature_c = 25.0f;
  rcs::Nanos period = 10 * rcs::kNanosPerMilli;  // 100 Hz
};

class MockImu {
 public:
  MockImu(PtyPair& pty, const ImuScript& script) : pty_(&pty), script_(script) {}

  drivers::imu::ImuSample sample_at(std::uint32_t frame) const;
  bool step(rcs::Nanos now);  // as MockGps::step
  // Garbage thick with sync bytes A5 5A, so the parser's rescans are exercised too.
  void inject_garbage(std::size_t bytes);

  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint32_t frames_sent() const { return next_frame_; }

 private:
  PtyPair* pty_;
  ImuScript script_;
  std::uint32_t next_frame_ = 0;
  std::uint64_t bytes_written_ = 0;
  std::size_t garbage_pending_ = 0;
  std::uint32_t noise_ = 0x9E37'79B9u;
  std::array<std::byte, kMockMaxGarbage + drivers::imu::kImuMaxFrameSize> buffer_{};
};

}  // namespace traverse::test
