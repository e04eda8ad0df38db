// Stereo frame slots and their ring (frame.hpp).
#include "drivers/camera/frame.hpp"

#include <cstring>

namespace traverse::drivers::camera {

const char* to_string(PixelFormat format) {
  switch (format) {
    case PixelFormat::kGrey8:
      return "grey8";
    case PixelFormat::kBgr8:
      return "bgr8";
  }
  return "unknown";
}

bool copy_into(const std::uint8_t* src, int src_stride, int width, int height, PixelFormat format,
               Image& dst) {
  if (src == nullptr || dst.data == nullptr || width != dst.width || height != dst.height ||
      format != dst.format)
    return false;
  const auto row_bytes = static_cast<std::size_t>(width) * bytes_per_pixel(format);
  if (src_stride < 0 || static_cast<std::size_t>(src_stride) < row_bytes)
    return false;
  if (src_stride == dst.stride && static_cast<std::size_t>(dst.stride) == row_bytes) {
    std::memcpy(dst.data, src, row_bytes * height);
    return true;
  }
  for (int y = 0; y < height; ++y)
    std::memcpy(dst.row(y), src + static_cast<std::ptrdiff_t>(y) * src_stride, row_bytes);
  return true;
}

bool FrameRing::allocate(const ImageFormat& format, std::size_t slots) {
  if (!format.valid() || slots == 0 || slots > kMaxSlots)
    return false;
  const std::size_t image_bytes = format.bytes();
  // Zeroed, so a slot never shows stale bytes from another process's heap.
  storage_ = std::make_unique<std::uint8_t[]>(slots * 2 * image_bytes);
  format_ = format;
  count_ = slots;
  next_ = 0;
  for (std::size_t i = 0; i < kMaxSlots; ++i)
    slots_[i] = StereoFrame{};
  for (std::size_t i = 0; i < slots; ++i) {
    std::uint8_t* base = storage_.get() + i * 2 * image_bytes;
    slots_[i].left = Image{base, format.width, format.height, format.stride(), format.format};
    slots_[i].right =
        Image{base + image_bytes, format.width, format.height, format.stride(), format.format};
  }
  return true;
}

StereoFrame& FrameRing::next() {
  if (count_ == 0)
    return slots_[0];  // unallocated: an empty slot, which every source rejects
  StereoFrame& s = slots_[next_];
  next_ = next_ + 1 == count_ ? 0 : next_ + 1;
  return s;
}

}  // namespace traverse::drivers::camera
