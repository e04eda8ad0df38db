#include "drivers/imu/imu_frame.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "drivers/imu/crc16_ccitt.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::drivers::imu {
namespace {

using rcs::load_le16;
using rcs::load_le32;
using rcs::store_le16;
using rcs::store_le32;

void store_f32(std::byte* p, float v) {
  store_le32(p, std::bit_cast<std::uint32_t>(v));
}
float load_f32(const std::byte* p) {
  return std::bit_cast<float>(load_le32(p));
}
void store_vec(std::byte* p, const std::array<float, 3>& v) {
  for (std::size_t i = 0; i < 3; ++i)
    store_f32(p + 4 * i, v[i]);
}
std::array<float, 3> load_vec(const std::byte* p) {
  return {load_f32(p), load_f32(p + 4), load_f32(p + 8)};
}
bool finite(const std::array<float, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

const char* to_string(ImuReject reason) {
  switch (reason) {
    case ImuReject::kBadLength:
      return "bad length";
    case ImuReject::kBadCrc:
      return "bad CRC";
    case ImuReject::kBadFlags:
      return "unknown flags";
    case ImuReject::kBadValue:
      return "value not finite";
    case ImuReject::kTruncated:
      return "truncated";
    case ImuReject::kCount:
      break;
  }
  return "?";
}

std::size_t encode_imu_frame(const ImuSample& sample, std::span<std::byte> out) {
  const std::size_t size = sample.has_magnetometer ? kImuFrameSizeWithMag : kImuFrameSizeBasic;
  if (out.size() < size || !finite(sample.gyro_rad_s) || !finite(sample.accel_m_s2) ||
      !std::isfinite(sample.temperature_c) || (sample.has_magnetometer && !finite(sample.mag_ut))) {
    return 0;
  }
  const float centi = std::nearbyint(sample.temperature_c * 100.0f);
  if (centi < -32768.0f || centi > 32767.0f)
    return 0;
  std::byte* p = out.data();
  p[0] = kImuSync0;
  p[1] = kImuSync1;
  p[kImuOffsetLength] =
      std::byte{sample.has_magnetometer ? kImuBodySizeWithMag : kImuBodySizeBasic};
  p[kImuOffsetFlags] = std::byte{sample.has_magnetometer ? kImuFlagMagnetometer : std::uint8_t{0}};
  store_le16(p + kImuOffsetSequence, sample.sequence);
  store_le32(p + kImuOffsetTimestamp, sample.timestamp_us);
  store_vec(p + kImuOffsetGyro, sample.gyro_rad_s);
  store_vec(p + kImuOffsetAccel, sample.accel_m_s2);
  store_le16(p + kImuOffsetTemperature,
             static_cast<std::uint16_t>(static_cast<std::int16_t>(static_cast<int>(centi))));
  if (sample.has_magnetometer)
    store_vec(p + kImuOffsetMag, sample.mag_ut);
  const std::size_t crc_at = size - kImuCrcSize;
  // The CRC covers length byte through body: the sync bytes are constant and prove nothing.
  const std::uint16_t crc =
      crc16_ccitt(std::span<const std::byte>(p + kImuOffsetLength, crc_at - kImuOffsetLength));
  store_le16(p + crc_at, crc);
  return size;
}

ImuFeedResult ImuFrameParser::feed(std::span<const std::byte> in, ImuSample& out) {
  ImuFeedResult result;
  for (;;) {
    const Step s = step(out);
    if (s == Step::kFrame) {
      result.frame = true;
      return result;
    }
    if (s == Step::kDropped)
      continue;
    if (result.consumed == in.size())
      return result;
    buffer_[held_++] = in[result.consumed++];
  }
}

void ImuFrameParser::flush() {
  if (held_ >= 2 && buffer_[0] == kImuSync0 && buffer_[1] == kImuSync1)
    ++rejects_[static_cast<std::size_t>(ImuReject::kTruncated)];
  else
    skipped_bytes_ += held_;
  held_ = 0;
}

std::uint64_t ImuFrameParser::rejected_total() const {
  std::uint64_t sum = 0;
  for (const std::uint64_t n : rejects_)
    sum += n;
  return sum;
}

void ImuFrameParser::drop(std::size_t n) {
  std::memmove(buffer_.data(), buffer_.data() + n, held_ - n);
  held_ -= n;
}

void ImuFrameParser::reject(ImuReject reason, std::size_t drop_bytes) {
  ++rejects_[static_cast<std::size_t>(reason)];
  drop(drop_bytes);
}

// Looks at the held bytes: a whole valid frame, a reason to drop bytes, or a need for more.
ImuFrameParser::Step ImuFrameParser::step(ImuSample& out) {
  if (held_ == 0)
    return Step::kNeedMore;
  if (buffer_[0] != kImuSync0 || (held_ >= 2 && buffer_[1] != kImuSync1)) {
    ++skipped_bytes_;
    drop(1);
    return Step::kDropped;
  }
  if (held_ < kImuPrefixSize)
    return Step::kNeedMore;
  const auto body = static_cast<std::uint8_t>(buffer_[kImuOffsetLength]);
  if (body != kImuBodySizeBasic && body != kImuBodySizeWithMag) {
    reject(ImuReject::kBadLength, 1);
    return Step::kDropped;
  }
  const std::size_t size = kImuPrefixSize + body + kImuCrcSize;
  if (held_ < size)
    return Step::kNeedMore;
  const std::byte* p = buffer_.data();
  const std::size_t crc_at = size - kImuCrcSize;
  const std::uint16_t crc =
      crc16_ccitt(std::span<const std::byte>(p + kImuOffsetLength, crc_at - kImuOffsetLength));
  if (crc != load_le16(p + crc_at)) {
    // Skip only the first sync byte: a real frame may start inside this false one.
    reject(ImuReject::kBadCrc, 1);
    return Step::kDropped;
  }
  // From here the frame is genuine (CRC good), so a refusal drops all of it.
  const auto flags = static_cast<std::uint8_t>(p[kImuOffsetFlags]);
  if ((flags & ~kImuKnownFlags) != 0) {
    reject(ImuReject::kBadFlags, size);
    return Step::kDropped;
  }
  const bool has_mag = (flags & kImuFlagMagnetometer) != 0;
  if (body != (has_mag ? kImuBodySizeWithMag : kImuBodySizeBasic)) {
    reject(ImuReject::kBadLength, size);
    return Step::kDropped;
  }
  ImuSample s;
  s.sequence = load_le16(p + kImuOffsetSequence);
  s.timestamp_us = load_le32(p + kImuOffsetTimestamp);
  s.gyro_rad_s = load_vec(p + kImuOffsetGyro);
  s.accel_m_s2 = load_vec(p + kImuOffsetAccel);
  s.temperature_c =
      static_cast<float>(static_cast<std::int16_t>(load_le16(p + kImuOffsetTemperature))) / 100.0f;
  s.has_magnetometer = has_mag;
  if (has_mag)
    s.mag_ut = load_vec(p + kImuOffsetMag);
  if (!finite(s.gyro_rad_s) || !finite(s.accel_m_s2) || (has_mag && !finite(s.mag_ut))) {
    reject(ImuReject::kBadValue, size);
    return Step::kDropped;
  }
  drop(size);
  ++frames_;
  out = s;
  return Step::kFrame;
}

}  // namespace traverse::drivers::imu
