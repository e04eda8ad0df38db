// Sizes of the shared-memory frame layout (shm_frame_layout.hpp).
#include "drivers/camera/shm_frame_layout.hpp"

namespace traverse::drivers::camera {
namespace {

constexpr std::size_t round_up(std::size_t value, std::size_t to) {
  return (value + to - 1) / to * to;
}

}  // namespace

std::size_t shm_frame_image_stride(const ImageFormat& format) {
  return round_up(format.bytes(), kShmFrameAlignment);
}

std::size_t shm_frame_slot_stride(const ImageFormat& format) {
  return sizeof(ShmFrameSlotHeader) + 2 * shm_frame_image_stride(format);
}

std::size_t shm_frame_segment_bytes(const ImageFormat& format, std::uint32_t slots) {
  if (!format.valid() || slots < kShmFrameMinSlots || slots > kShmFrameMaxSlots)
    return 0;
  return shm_frame_header_bytes() + slots * shm_frame_slot_stride(format);
}

std::string shm_eye_segment_name(std::string_view prefix, std::size_t eye) {
  std::string name(prefix);
  name.append(std::to_string(eye));
  return name;
}

}  // namespace traverse::drivers::camera
