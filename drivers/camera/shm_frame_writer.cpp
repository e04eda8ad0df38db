// Shared-memory frame writer (shm_frame_writer.hpp). The segment comes from rcs::ShmSegment, the
// channels' POSIX shm helper, so ownership, stale-segment replacement and clean-up work as they
// do for channels (docs/channels.md).
#include "drivers/camera/shm_frame_writer.hpp"

#include <unistd.h>

#include <new>

#include "firmware_like/rcs/seqlock_words.hpp"

namespace traverse::drivers::camera {

namespace {

// A frame number no reader ever targets (it asks for published - 1), so an unwritten slot
// never matches.
constexpr std::uint64_t kNoFrame = ~std::uint64_t{0};

std::string format_text(const ImageFormat& f) {
  return std::to_string(f.width) + "x" + std::to_string(f.height) + " " + to_string(f.format);
}

}  // namespace

bool ShmFrameWriter::open(const ShmFrameWriterConfig& config, OpenError& error) {
  close();
  const std::size_t bytes = shm_frame_segment_bytes(config.format, config.slots);
  if (bytes == 0) {
    error = OpenError{config.name, 0,
                      "invalid frame segment: " + format_text(config.format) + " with " +
                          std::to_string(config.slots) + " slots (" +
                          std::to_string(kShmFrameMinSlots) + " to " +
                          std::to_string(kShmFrameMaxSlots) + ")"};
    return false;
  }
  const rcs::ShmStatus status =
      rcs::ShmSegment::create(config.name, bytes, rcs::ShmCreateMode::kReplaceStale, segment_);
  if (!status.ok()) {
    error = OpenError{config.name, 0, status.message};
    return false;
  }
  auto* base = static_cast<std::uint8_t*>(segment_.data());  // mmap: page aligned, zero-filled
  auto* header = new (base) ShmFrameHeader{};
  header->layout_version = kShmFrameLayoutVersion;
  header->pixel_format = static_cast<std::uint8_t>(config.format.format);
  header->width = config.format.width;
  header->height = config.format.height;
  header->slot_count = config.slots;
  header->image_bytes = config.format.bytes();
  header->image_stride = shm_frame_image_stride(config.format);
  header->slot_stride = shm_frame_slot_stride(config.format);
  header->total_bytes = bytes;
  header->writer_pid = static_cast<std::int32_t>(::getpid());
  header->writer_state.store(static_cast<std::uint32_t>(ShmWriterState::kLive),
                             std::memory_order_relaxed);
  header->published.store(0, std::memory_order_relaxed);
  slots_ = base + shm_frame_header_bytes();
  for (std::uint32_t i = 0; i < config.slots; ++i) {
    auto* slot = new (slots_ + i * header->slot_stride) ShmFrameSlotHeader{};
    slot->frame.store(kNoFrame, std::memory_order_relaxed);
  }
  header->magic.store(kShmFrameMagic, std::memory_order_release);
  header_ = header;
  format_ = config.format;
  slot_stride_ = shm_frame_slot_stride(config.format);
  image_stride_ = shm_frame_image_stride(config.format);
  slot_count_ = config.slots;
  published_ = 0;
  return true;
}

bool ShmFrameWriter::publish(const StereoFrame& frame) {
  // Packed rows only (every FrameRing slot is packed), so an image is one run of words.
  const int row = format_.stride();
  if (header_ == nullptr || !frame.left.matches(format_) || !frame.right.matches(format_) ||
      frame.left.stride != row || frame.right.stride != row)
    return false;
  const std::uint64_t number = published_;
  std::uint8_t* at = slots_ + static_cast<std::size_t>(number % slot_count_) * slot_stride_;
  auto* slot = reinterpret_cast<ShmFrameSlotHeader*>(at);
  auto* left = reinterpret_cast<std::uintptr_t*>(at + sizeof(ShmFrameSlotHeader));
  auto* right = reinterpret_cast<std::uintptr_t*>(at + sizeof(ShmFrameSlotHeader) + image_stride_);
  // `| 1` keeps the counter odd during the write even if a crashed writer left it odd.
  const std::uint64_t begin = (slot->sequence.load(std::memory_order_relaxed) + 1) | 1;
  slot->sequence.store(begin, std::memory_order_relaxed);
  rcs::fence_after_sequence_odd();
  slot->frame.store(number, std::memory_order_relaxed);
  slot->timestamp.store(frame.timestamp, std::memory_order_relaxed);
  rcs::store_words(left, frame.left.data, format_.bytes());
  rcs::store_words(right, frame.right.data, format_.bytes());
  slot->sequence.store(begin + 1, std::memory_order_release);
  published_ = number + 1;
  header_->published.store(published_, std::memory_order_release);
  return true;
}

void ShmFrameWriter::close() {
  if (header_ != nullptr)
    header_->writer_state.store(static_cast<std::uint32_t>(ShmWriterState::kClosed),
                                std::memory_order_release);
  header_ = nullptr;
  slots_ = nullptr;
  segment_.reset();  // unlinks the name while we still own it
  published_ = 0;
}

}  // namespace traverse::drivers::camera
