// Mock GPS and IMU: encode into a fixed buffer and write it to the pty master in one write(2), so
// a step allocates nothing and the reader sees whole, ordered bursts.
#include "tests/drivers/serial/mock_peers.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace traverse::test {
namespace {

// Deterministic noise (a 32-bit LCG): the same garbage on every run and every board.
std::uint8_t next_noise(std::uint32_t& state) {
  state = state * 1'664'525u + 1'013'904'223u;
  return static_cast<std::uint8_t>(state >> 24);
}

bool write_all(PtyPair* pty, const void* data, std::size_t size) {
  if (pty == nullptr || pty->master_fd() < 0)
    return false;
  return ::write(pty->master_fd(), data, size) == static_cast<ssize_t>(size);
}

}  // namespace

drivers::gps::NmeaFixData MockGps::fix_at(std::uint32_t cycle) const {
  drivers::gps::NmeaFixData fix = script_.start;
  const double t = static_cast<double>(cycle) * static_cast<double>(script_.period) / 1e9;
  const double metres_per_degree = kMockEarthRadiusM * std::numbers::pi / 180.0;
  fix.time_ms = script_.start.time_ms +
                static_cast<std::int64_t>(cycle) * script_.period / rcs::kNanosPerMilli;
  fix.lat_deg = script_.start.lat_deg + script_.north_mps * t / metres_per_degree;
  fix.lon_deg =
      script_.start.lon_deg +
      script_.east_mps * t /
          (metres_per_degree * std::cos(script_.start.lat_deg * std::numbers::pi / 180.0));
  fix.speed_mps = std::hypot(script_.north_mps, script_.east_mps);
  fix.has_course = fix.speed_mps > 0.0;
  const double course = std::atan2(script_.east_mps, script_.north_mps) * 180.0 / std::numbers::pi;
  fix.course_deg = course < 0.0 ? course + 360.0 : course;
  return fix;
}

bool MockGps::step(rcs::Nanos now) {
  bool ok = true;
  while (static_cast<rcs::Nanos>(next_cycle_) * script_.period <= now) {
    const std::uint32_t cycle = next_cycle_++;
    if (pty_ == nullptr)
      continue;  // hung up: this cycle is never sent
    std::size_t n = 0;
    for (; n < garbage_pending_; ++n) {
      std::uint8_t b = next_noise(noise_);
      buffer_[n] = static_cast<char>(b == '$' ? 0xFF : b);
    }
    garbage_pending_ = 0;
    const drivers::gps::NmeaFixData fix = fix_at(cycle);
    const std::span<char> out(buffer_);
    const std::size_t head = drivers::gps::encode_rmc(fix, out.subspan(n));
    n += head;
    n += drivers::gps::encode_vtg(fix, out.subspan(n));
    const std::size_t gga = drivers::gps::encode_gga(fix, out.subspan(n));
    if (corrupt_next_ && gga > 0) {
      char& digit = buffer_[n + gga - 3];  // the checksum's second digit, before "\r\n"
      digit = digit == '0' ? '1' : '0';
      corrupt_next_ = false;
    }
    n += gga;
    n += drivers::gps::encode_gsa(fix, out.subspan(n));
    if (head == 0 || gga == 0 || !write_all(pty_, buffer_.data(), n)) {
      ok = false;
      continue;
    }
    bytes_written_ += n;
    ++cycles_sent_;
  }
  return ok;
}

void MockGps::inject_garbage(std::size_t bytes) {
  garbage_pending_ = std::min(bytes, kMockMaxGarbage);
}

void MockGps::hang_up() {
  if (pty_ != nullptr)
    pty_->close_master();
  pty_ = nullptr;
}

drivers::imu::ImuSample MockImu::sample_at(std::uint32_t frame) const {
  drivers::imu::ImuSample s;
  s.sequence = static_cast<std::uint16_t>(script_.start_sequence + frame);
  const auto period_us = static_cast<std::uint32_t>(script_.period / rcs::kNanosPerMicro);
  s.timestamp_us = script_.start_timestamp_us + frame * period_us;  // wraps like the device's
  s.gyro_rad_s = {0.0f, 0.0f, script_.yaw_rate_rad_s};
  s.accel_m_s2 = {0.0f, 0.0f, 9.80665f};
  s.temperature_c = script_.temperature_c;
  return s;
}

bool MockImu::step(rcs::Nanos now) {
  bool ok = true;
  while (static_cast<rcs::Nanos>(next_frame_) * script_.period <= now) {
    const std::uint32_t frame = next_frame_++;
    std::size_t n = 0;
    for (; n < garbage_pending_; ++n) {
      const std::uint8_t b = next_noise(noise_);
      // One byte in four starts a false sync pair.
      buffer_[n] = std::byte{(b & 3u) == 0 ? std::uint8_t{0xA5} : b};
      if ((b & 3u) == 0 && n + 1 < garbage_pending_)
        buffer_[++n] = std::byte{0x5A};
    }
    garbage_pending_ = 0;
    const std::size_t size =
        drivers::imu::encode_imu_frame(sample_at(frame), std::span<std::byte>(buffer_).subspan(n));
    if (size == 0 || !write_all(pty_, buffer_.data(), n + size)) {
      ok = false;
      continue;
    }
    bytes_written_ += n + size;
  }
  return ok;
}

void MockImu::inject_garbage(std::size_t bytes) {
  garbage_pending_ = std::min(bytes, kMockMaxGarbage);
}

}  // namespace traverse::test
