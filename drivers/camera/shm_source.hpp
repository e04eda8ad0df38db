// A frame source that reads stereo pairs another process publishes in shared memory
// (shm_frame_layout.hpp, written by ShmFrameWriter): the real-time simulator's cameras, grabbed
// by a controller in its own process exactly as it grabs V4L2 or recorded frames (DESIGN.md
// section 5, "a frame source is live, recorded, or the simulator"; section 8). OpenCV-free, so it
// builds and runs on the boards. Protocol and errors: docs/camera.md "Shared memory".
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/shm_frame_layout.hpp"
#include "firmware_like/rcs/shm_segment.hpp"

namespace traverse::drivers::camera {

struct ShmSourceConfig {
  std::string name;    // the segment, e.g. "/traverse-sim-eye0"
  ImageFormat format;  // what the consumer expects; width 0 takes whatever the writer publishes
};

// A copy the writer overwrote meanwhile is retried this often within one grab, then dropped.
constexpr int kShmReadAttempts = 4;

class ShmFrameSource final : public FrameSource {
 public:
  explicit ShmFrameSource(ShmSourceConfig config);
  ~ShmFrameSource() override;
  ShmFrameSource(const ShmFrameSource&) = delete;
  ShmFrameSource& operator=(const ShmFrameSource&) = delete;

  // Attaches to the segment, checks its header (magic, layout version, a sound layout, the
  // expected format) and takes a staging buffer for one pair. Fails, naming the segment, when no
  // writer has created it or it is not a frame segment of the expected format.
  bool open(OpenError& error) override;
  // The newest pair if newer than the last one delivered (older unread ones are skipped and
  // counted); kNone when nothing new; kEnd once the writer has closed and everything is read.
  // The pair lands in staging, is re-checked against the slot's sequence and reaches `out` only
  // when whole, so a torn copy never shows (it is retried, then counted as a read error and
  // dropped). out.sequence is the writer's frame number, out.timestamp the writer's time.
  // Allocation-free; never blocks.
  GrabResult grab(StereoFrame& out) override;
  // The check open() makes, into fixed buffers, reusing the staging pair: allocation-free, failed
  // attempts included. A writer that now publishes another format than at the last open is
  // refused (only possible with a config that takes any format).
  bool reopen(ReopenError& error) override;
  // Detaches; keeps the staging pair for reopen().
  void close() override;

  const ImageFormat& format() const override { return format_; }
  const FrameCounters& counters() const override { return counters_; }
  // Frames published since open() that this reader never delivered (it was slower).
  std::uint64_t skipped() const { return skipped_; }
  // Copies the writer overwrote during the read (each retried; all attempts torn is a drop).
  std::uint64_t torn_reads() const { return torn_reads_; }
  // The writer's count of published frames, and whether it has closed the segment.
  std::uint64_t writer_published() const;
  bool writer_closed() const;
  int writer_pid() const;
  const std::string& name() const { return config_.name; }

 private:
  static constexpr std::size_t kReasonBytes = 320;
  // Attaches and checks the header, naming what is wrong in `reason`. Allocation-free once the
  // segment's name has been held (rcs::ShmSegment keeps its storage).
  bool attach_checked(ImageFormat& format, char* reason, std::size_t bytes);
  bool check_header(ImageFormat& format, char* reason, std::size_t bytes) const;
  void start_reading(const ImageFormat& format);
  bool header_matches() const;

  ShmSourceConfig config_;
  rcs::ShmSegment segment_;
  const ShmFrameHeader* header_ = nullptr;
  std::uint8_t* slots_ = nullptr;
  std::unique_ptr<std::uintptr_t[]> staging_;  // left then right, `words_` each; kept by close()
  ImageFormat format_;
  std::size_t words_ = 0;
  std::size_t image_stride_ = 0;
  std::size_t slot_stride_ = 0;
  std::uint32_t slot_count_ = 0;
  std::uint64_t next_ = 0;  // frame number this reader expects next
  FrameCounters counters_;
  std::uint64_t skipped_ = 0;
  std::uint64_t torn_reads_ = 0;
};

}  // namespace traverse::drivers::camera
