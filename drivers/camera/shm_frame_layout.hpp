// The shared-memory layout that carries one eye's stereo frames from one process to another: the
// real-time simulator's cameras to the controller's frame sources (DESIGN.md section 5: "a frame
// source is live, recorded, or the simulator"; section 8: the simulator talks to the controller
// only through the vehicle's interfaces; section 4: seqlocked slots in POSIX shared memory).
// Both ends include this: ShmFrameWriter (shm_frame_writer.hpp) and ShmFrameSource
// (shm_source.hpp). Layout, protocol and failure handling: docs/camera.md "Shared memory".
//
//   ShmFrameHeader (its own cache lines), then slot_count slots of slot_stride bytes:
//   ShmFrameSlotHeader (64 bytes), left image, right image; each image image_bytes long and
//   image_stride (image_bytes rounded up to 64) apart.
//
// One writer, any number of readers; the writer never waits for a reader. Frame n goes to slot
// n % slot_count; a slot's sequence is odd while it is written, and `published` (frames written
// so far) is stored after the slot is complete. A reader takes the newest frame, copies it and
// re-checks the slot's sequence, so a torn copy is detected and never delivered.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "drivers/camera/frame.hpp"

namespace traverse::drivers::camera {

constexpr std::uint32_t kShmFrameMagic = 0x46565254;  // "TRVF" in memory on little-endian
constexpr std::uint16_t kShmFrameLayoutVersion = 1;
constexpr std::size_t kShmFrameAlignment = 64;  // cache line: counters and pixels never share
// Newest-frame readers need two slots (the writer fills one while a reader copies another); four
// leave a slow reader three frame periods to finish its copy before the writer laps it.
constexpr std::uint32_t kShmFrameDefaultSlots = 4;
constexpr std::uint32_t kShmFrameMinSlots = 2;
constexpr std::uint32_t kShmFrameMaxSlots = 64;
// The real-time simulator's segments are PREFIX0 (eye 0) and PREFIX1 (eye 1).
constexpr std::string_view kShmFrameDefaultPrefix = "/traverse-sim-eye";

enum class ShmWriterState : std::uint32_t {
  kLive = 1,    // the writer is publishing
  kClosed = 2,  // the writer closed cleanly: no more frames will come to this segment
};

struct ShmFrameHeader {
  std::atomic<std::uint32_t> magic;  // stored last by the writer, so a reader sees all or nothing
  std::uint16_t layout_version;
  std::uint8_t pixel_format;  // PixelFormat
  std::uint8_t reserved0;
  std::int32_t width;
  std::int32_t height;
  std::uint32_t slot_count;
  std::uint64_t image_bytes;   // one image, packed rows: width * height * bytes per pixel
  std::uint64_t image_stride;  // from the left image to the right one
  std::uint64_t slot_stride;
  std::uint64_t total_bytes;                // the whole segment
  std::int32_t writer_pid;                  // for the operator's messages only
  std::atomic<std::uint32_t> writer_state;  // ShmWriterState
  // Frames published so far; frame n is in slot n % slot_count. Its own cache line: the only
  // header field written per frame.
  alignas(kShmFrameAlignment) std::atomic<std::uint64_t> published;
};

struct alignas(kShmFrameAlignment) ShmFrameSlotHeader {
  std::atomic<std::uint64_t> sequence;  // odd while the writer is inside the slot
  std::atomic<std::uint64_t> frame;     // number of the frame the slot holds (0 = the first)
  std::atomic<std::int64_t> timestamp;  // the frame's time (the simulator's: sim time)
  std::atomic<std::uint64_t> reserved;
};

static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "frames in shared memory need address-free 64-bit atomics");
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(std::atomic_ref<std::uintptr_t>::is_always_lock_free);
static_assert(sizeof(ShmFrameSlotHeader) == kShmFrameAlignment);
// The same layout on every target (docs/camera.md); a change needs a new kShmFrameLayoutVersion.
static_assert(sizeof(ShmFrameHeader) == 2 * kShmFrameAlignment);

// Bytes of the header region (rounded to the alignment).
constexpr std::size_t shm_frame_header_bytes() {
  return (sizeof(ShmFrameHeader) + kShmFrameAlignment - 1) / kShmFrameAlignment *
         kShmFrameAlignment;
}
// One image rounded up to the alignment, and one slot: its header and two images.
std::size_t shm_frame_image_stride(const ImageFormat& format);
std::size_t shm_frame_slot_stride(const ImageFormat& format);
// Bytes of a whole segment; 0 for an invalid format or a slot count out of range.
std::size_t shm_frame_segment_bytes(const ImageFormat& format, std::uint32_t slots);

// "PREFIX0" / "PREFIX1": the segment of `eye`. Start-up only (allocates).
std::string shm_eye_segment_name(std::string_view prefix, std::size_t eye);

// The pixels are copied with rcs::store_words / rcs::load_words and the sequence lock's fences
// (firmware_like/rcs/seqlock_words.hpp), as channels are.

}  // namespace traverse::drivers::camera
