// The writing end of a shared-memory frame segment (shm_frame_layout.hpp): publishes one eye's
// stereo pairs so that a frame source in another process (ShmFrameSource) grabs them (DESIGN.md
// section 5, cameras; section 8, the real-time simulator serves its cameras this way; a recorder
// or a camera process could too). OpenCV-free, builds on every board. open() creates the segment
// and may allocate; publish() never allocates, blocks or waits for a reader.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/shm_frame_layout.hpp"
#include "firmware_like/rcs/shm_segment.hpp"

namespace traverse::drivers::camera {

struct ShmFrameWriterConfig {
  std::string name;  // "/name", e.g. shm_eye_segment_name(kShmFrameDefaultPrefix, eye)
  ImageFormat format;
  std::uint32_t slots = kShmFrameDefaultSlots;
};

class ShmFrameWriter {
 public:
  ShmFrameWriter() = default;
  ~ShmFrameWriter() { close(); }
  ShmFrameWriter(const ShmFrameWriter&) = delete;
  ShmFrameWriter& operator=(const ShmFrameWriter&) = delete;

  // Start-up: creates the segment (replacing one left by a writer that died; refusing one whose
  // writer is alive), lays out the header and makes it visible to readers. `error` names the
  // segment.
  bool open(const ShmFrameWriterConfig& config, OpenError& error);
  // Cycle path: copies `frame` (both images of the configured format, packed rows as in every
  // FrameRing slot) into the next slot with its timestamp; its frame number is published().
  // False (nothing written) before open() or for a frame of another format or stride.
  // Allocation-free; never waits.
  bool publish(const StereoFrame& frame);
  // Marks the segment closed (readers then see kEnd once they have the last frame) and removes
  // its name. Readers still attached keep their mapping.
  void close();

  bool is_open() const { return header_ != nullptr; }
  std::uint64_t published() const { return published_; }
  const ImageFormat& format() const { return format_; }
  const std::string& name() const { return segment_.name(); }
  std::size_t bytes() const { return segment_.size(); }

 private:
  rcs::ShmSegment segment_;
  ShmFrameHeader* header_ = nullptr;
  std::uint8_t* slots_ = nullptr;
  ImageFormat format_;
  std::size_t slot_stride_ = 0;
  std::size_t image_stride_ = 0;
  std::uint32_t slot_count_ = 0;
  std::uint64_t published_ = 0;
};

}  // namespace traverse::drivers::camera
