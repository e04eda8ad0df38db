// Shared-memory frame source (shm_source.hpp). open() attaches with rcs::ShmSegment and checks
// the header the writer laid out; a grab is the reader half of the slot's sequence lock.
#include "drivers/camera/shm_source.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "firmware_like/rcs/seqlock_words.hpp"

namespace traverse::drivers::camera {
namespace {

// "WxH grey8" into `text`: no std::string, so reopen() allocates nothing.
const char* format_text(const ImageFormat& f, char* text, std::size_t bytes) {
  std::snprintf(text, bytes, "%dx%d %s", f.width, f.height, to_string(f.format));
  return text;
}

bool known_pixel_format(std::uint8_t value) {
  return value == static_cast<std::uint8_t>(PixelFormat::kGrey8) ||
         value == static_cast<std::uint8_t>(PixelFormat::kBgr8);
}

std::size_t words_for(const ImageFormat& format) {
  return (format.bytes() + sizeof(std::uintptr_t) - 1) / sizeof(std::uintptr_t);
}

}  // namespace

ShmFrameSource::ShmFrameSource(ShmSourceConfig config) : config_(std::move(config)) {}
ShmFrameSource::~ShmFrameSource() = default;

bool ShmFrameSource::attach_checked(ImageFormat& format, char* reason, std::size_t bytes) {
  const rcs::ShmError status = rcs::ShmSegment::attach(config_.name, 0, segment_, reason, bytes);
  if (status != rcs::ShmError::kOk) {
    if (status == rcs::ShmError::kNotFound) {
      const std::size_t used = std::strlen(reason);
      std::snprintf(reason + used, bytes - used, "%s",
                    "; no frame segment of that name: is its writer running? (traverse-sim "
                    "creates PREFIX0 and PREFIX1, default /traverse-sim-eye0 and 1, see "
                    "--camera-shm)");
    }
    return false;
  }
  if (!check_header(format, reason, bytes)) {
    segment_.reset();
    return false;
  }
  return true;
}

bool ShmFrameSource::check_header(ImageFormat& format, char* reason, std::size_t bytes) const {
  if (segment_.size() < shm_frame_header_bytes())
    return refuse(reason, bytes, "is %zu bytes, too small for a frame segment", segment_.size());
  const auto* header = static_cast<const ShmFrameHeader*>(segment_.data());
  const std::uint32_t magic = header->magic.load(std::memory_order_acquire);
  if (magic != kShmFrameMagic)
    return refuse(reason, bytes,
                  "not a frame segment (magic 0x%08x), or its writer has not finished creating it",
                  magic);
  if (header->layout_version != kShmFrameLayoutVersion)
    return refuse(reason, bytes, "frame layout version %u, this program reads version %u",
                  static_cast<unsigned>(header->layout_version),
                  static_cast<unsigned>(kShmFrameLayoutVersion));
  format.width = header->width;
  format.height = header->height;
  format.format = static_cast<PixelFormat>(header->pixel_format);
  if (!known_pixel_format(header->pixel_format) || !format.valid())
    return refuse(reason, bytes, "header has an invalid image format (%dx%d, pixel format %u)",
                  header->width, header->height, static_cast<unsigned>(header->pixel_format));
  const std::size_t expected_bytes = shm_frame_segment_bytes(format, header->slot_count);
  if (expected_bytes == 0 || header->total_bytes != expected_bytes ||
      segment_.size() != expected_bytes || header->image_bytes != format.bytes() ||
      header->image_stride != shm_frame_image_stride(format) ||
      header->slot_stride != shm_frame_slot_stride(format))
    return refuse(
        reason, bytes,
        "inconsistent frame header (%u slots, %llu bytes in the header, %zu mapped): written by "
        "another layout?",
        static_cast<unsigned>(header->slot_count),
        static_cast<unsigned long long>(header->total_bytes), segment_.size());
  char have[48];
  char want[48];
  if (config_.format.width != 0 && !(config_.format == format))
    return refuse(
        reason, bytes,
        "carries %s frames, expected %s (traverse-sim --image-size, or the camera config, "
        "must agree)",
        format_text(format, have, sizeof have), format_text(config_.format, want, sizeof want));
  return true;
}

void ShmFrameSource::start_reading(const ImageFormat& format) {
  const auto* header = static_cast<const ShmFrameHeader*>(segment_.data());
  format_ = format;
  image_stride_ = shm_frame_image_stride(format);  // equal to the header's, checked above
  slot_stride_ = shm_frame_slot_stride(format);
  slot_count_ = header->slot_count;
  header_ = header;
  slots_ = static_cast<std::uint8_t*>(segment_.data()) + shm_frame_header_bytes();
  // The newest frame already there is news to this reader; older ones are not counted skipped.
  const std::uint64_t published = header->published.load(std::memory_order_acquire);
  next_ = published > 0 ? published - 1 : 0;
  counters_ = FrameCounters{};
  skipped_ = 0;
  torn_reads_ = 0;
}

bool ShmFrameSource::open(OpenError& error) {
  close();
  char reason[kReasonBytes];
  ImageFormat format;
  if (!attach_checked(format, reason, sizeof reason)) {
    error = OpenError{config_.name, 0, reason};
    return false;
  }
  // The staging pair stays from one open to the next; only a new size takes a new one.
  if (staging_ == nullptr || words_for(format) != words_) {
    words_ = words_for(format);
    staging_ = std::make_unique<std::uintptr_t[]>(2 * words_);
  }
  start_reading(format);
  return true;
}

bool ShmFrameSource::reopen(ReopenError& error) {
  if (staging_ == nullptr) {  // never opened: this is the first open, which takes the staging
    OpenError open_error;
    if (open(open_error))
      return true;
    error.set(open_error);
    return false;
  }
  close();
  char reason[kReasonBytes];
  ImageFormat format;
  if (!attach_checked(format, reason, sizeof reason)) {
    error.set(config_.name.c_str(), reason);
    return false;
  }
  if (!(format == format_)) {  // possible only when the config takes any format
    char have[48];
    char want[48];
    std::snprintf(reason, sizeof reason,
                  "carries %s frames now, but %s before (the consumer's buffers are sized for "
                  "those); restart to take the new size",
                  format_text(format, have, sizeof have), format_text(format_, want, sizeof want));
    error.set(config_.name.c_str(), reason);
    segment_.reset();
    return false;
  }
  start_reading(format);
  return true;
}

void ShmFrameSource::close() {
  header_ = nullptr;
  slots_ = nullptr;
  segment_.reset();  // an attacher never unlinks; the staging pair stays for reopen()
}

std::uint64_t ShmFrameSource::writer_published() const {
  return header_ != nullptr ? header_->published.load(std::memory_order_acquire) : 0;
}

bool ShmFrameSource::writer_closed() const {
  return header_ != nullptr && header_->writer_state.load(std::memory_order_acquire) ==
                                   static_cast<std::uint32_t>(ShmWriterState::kClosed);
}

int ShmFrameSource::writer_pid() const {
  return header_ != nullptr ? header_->writer_pid : 0;
}

bool ShmFrameSource::header_matches() const {
  // The writer sets these once, before the magic; a change means something overwrote the segment.
  return header_->width == format_.width && header_->height == format_.height &&
         header_->pixel_format == static_cast<std::uint8_t>(format_.format) &&
         header_->slot_count == slot_count_ && header_->image_stride == image_stride_ &&
         header_->slot_stride == slot_stride_;
}

GrabResult ShmFrameSource::grab(StereoFrame& out) {
  if (header_ == nullptr)
    return {GrabStatus::kError, GrabError::kNotOpen};
  // As the other sources: a wrong slot is the caller's mistake, not a dropped pair.
  if (!out.left.matches(format_) || !out.right.matches(format_))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  if (!header_matches()) {
    ++counters_.dropped;
    ++counters_.size_errors;
    return {GrabStatus::kError, GrabError::kSizeMismatch};
  }
  std::uintptr_t* left = staging_.get();
  std::uintptr_t* right = staging_.get() + words_;
  for (int attempt = 0; attempt < kShmReadAttempts; ++attempt) {
    const std::uint64_t published = header_->published.load(std::memory_order_acquire);
    if (published == 0 || published <= next_) {
      // Read the state after `published`: a writer closes only after its last publish.
      const bool closed = header_->writer_state.load(std::memory_order_acquire) ==
                          static_cast<std::uint32_t>(ShmWriterState::kClosed);
      if (closed && header_->published.load(std::memory_order_acquire) == published)
        return {GrabStatus::kEnd, GrabError::kNone};
      return {GrabStatus::kNone, GrabError::kNone};
    }
    const std::uint64_t target = published - 1;
    std::uint8_t* at = slots_ + static_cast<std::size_t>(target % slot_count_) * slot_stride_;
    auto* slot = reinterpret_cast<ShmFrameSlotHeader*>(at);
    const std::uint64_t sequence = slot->sequence.load(std::memory_order_acquire);
    if ((sequence & 1) == 0 && slot->frame.load(std::memory_order_relaxed) == target) {
      const rcs::Nanos timestamp = slot->timestamp.load(std::memory_order_relaxed);
      const auto* pixels = reinterpret_cast<const std::uintptr_t*>(at + sizeof(ShmFrameSlotHeader));
      rcs::load_words(left, pixels, words_);
      rcs::load_words(right, pixels + image_stride_ / sizeof(std::uintptr_t), words_);
      rcs::fence_before_sequence_check();
      if (slot->sequence.load(std::memory_order_relaxed) == sequence) {
        const auto* l = reinterpret_cast<const std::uint8_t*>(left);
        const auto* r = reinterpret_cast<const std::uint8_t*>(right);
        copy_into(l, format_.stride(), format_.width, format_.height, format_.format, out.left);
        copy_into(r, format_.stride(), format_.width, format_.height, format_.format, out.right);
        out.timestamp = timestamp;
        out.sequence = target;
        skipped_ += target - next_;
        next_ = target + 1;
        ++counters_.frames;
        return {GrabStatus::kFrame, GrabError::kNone};
      }
    }
    ++torn_reads_;  // the writer lapped us in this slot: try the newest again
  }
  ++counters_.dropped;
  ++counters_.read_errors;
  return {GrabStatus::kError, GrabError::kRead};
}

}  // namespace traverse::drivers::camera
