// Stereo frames and the preallocated ring they live in (DESIGN.md section 3: fixed memory; section
// 5: "two stereo pairs"). Every pixel buffer is taken once, when the ring is allocated at start-up;
// a cycle only copies into slots that already exist. OpenCV-free, so it builds on every board.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::camera {

enum class PixelFormat : std::uint8_t { kGrey8 = 1, kBgr8 = 3 };

constexpr int bytes_per_pixel(PixelFormat format) {
  return static_cast<int>(format);
}
const char* to_string(PixelFormat format);

// What a source delivers, fixed at open(); every frame has exactly this size.
struct ImageFormat {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kBgr8;

  int stride() const { return width * bytes_per_pixel(format); }  // rows are packed
  std::size_t bytes() const { return static_cast<std::size_t>(stride()) * height; }
  bool valid() const { return width > 0 && height > 0 && width <= 8192 && height <= 8192; }
  friend bool operator==(const ImageFormat&, const ImageFormat&) = default;
};

// One image in a slot. The slot owns nothing: the bytes belong to the ring.
struct Image {
  std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per row
  PixelFormat format = PixelFormat::kBgr8;

  std::uint8_t* row(int y) { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  const std::uint8_t* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  bool matches(const ImageFormat& f) const {
    return width == f.width && height == f.height && format == f.format && data != nullptr;
  }
};

struct StereoFrame {
  Image left;
  Image right;
  rcs::Nanos timestamp = 0;    // source time base: the recording's times or CLOCK_MONOTONIC
  std::uint64_t sequence = 0;  // every pair the source attempted, so a gap means a drop
};

// Copies `height` rows of `row_bytes` from a strided source into `dst`. Returns false (and copies
// nothing) when the sizes disagree. Never allocates: this is the part of a grab the cycle sees.
bool copy_into(const std::uint8_t* src, int src_stride, int width, int height, PixelFormat format,
               Image& dst);

// A fixed ring of stereo frames in one contiguous buffer. allocate() is the only allocation;
// next() hands out slots in order and reuses the oldest, so a consumer may hold a slot for
// size() - 1 further grabs.
class FrameRing {
 public:
  static constexpr std::size_t kMaxSlots = 64;

  FrameRing() = default;
  FrameRing(const FrameRing&) = delete;
  FrameRing& operator=(const FrameRing&) = delete;

  // Start-up only. False for an invalid format or a slot count outside 1..kMaxSlots.
  bool allocate(const ImageFormat& format, std::size_t slots);

  StereoFrame& next();
  StereoFrame& slot(std::size_t i) { return slots_[i]; }
  const StereoFrame& slot(std::size_t i) const { return slots_[i]; }
  std::size_t size() const { return count_; }
  const ImageFormat& format() const { return format_; }
  std::size_t bytes() const { return count_ * 2 * format_.bytes(); }

 private:
  std::unique_ptr<std::uint8_t[]> storage_;
  StereoFrame slots_[kMaxSlots] = {};
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  ImageFormat format_;
};

}  // namespace traverse::drivers::camera
