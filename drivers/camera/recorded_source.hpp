// A recorded stereo source: a directory of binary Netpbm image pairs (PGM P5 / PPM P6) and a
// timestamps.txt index, replayed in order (DESIGN.md section 5, "recorded (a log or directory)";
// section 3, no allocation after start-up; format in docs/camera.md). No OpenCV: the pixels are
// read by pread() straight into buffers taken at open(), so it builds and is tested on every board.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/pnm.hpp"

namespace traverse::drivers::camera {

struct RecordedSourceConfig {
  std::string directory;
  ImageFormat format;  // every image must be exactly this size and kind (P5 grey, P6 colour)
  bool loop = false;   // wrap to the first pair instead of kEnd
};

class RecordedSource final : public FrameSource {
 public:
  explicit RecordedSource(RecordedSourceConfig config);
  ~RecordedSource() override;
  RecordedSource(const RecordedSource&) = delete;
  RecordedSource& operator=(const RecordedSource&) = delete;

  // Parses the index, checks every listed file exists and is not a PNG, takes the staging
  // buffers. The only step that allocates.
  bool open(OpenError& error) override;
  // Reads the next pair into staging and copies it into `out` only when both files were whole
  // and valid. A bad pair is counted by reason, returned as kError and skipped (`out` is left
  // untouched); the next grab moves on. Allocation-free.
  GrabResult grab(StereoFrame& out) override;
  // Replays the recording from its first pair with the index parsed at the first open, reusing
  // its buffers: allocation-free. Fails, naming the index, when it is gone (a removed disk) or
  // has changed since (another recording there: restart to read it).
  bool reopen(ReopenError& error) override;
  // Stops delivering; keeps the index and the staging for reopen().
  void close() override;

  const ImageFormat& format() const override { return config_.format; }
  const FrameCounters& counters() const override { return counters_; }
  // Dropped files by reason (a pair counts once, under its first bad file).
  std::uint64_t errors(PnmError reason) const { return errors_[static_cast<std::size_t>(reason)]; }
  PnmError last_error() const { return last_error_; }  // reason of the most recent drop
  std::size_t pair_count() const;
  std::size_t laps() const { return lap_; }  // completed wraps in loop mode

 private:
  struct Impl;  // the index, flattened into fixed arrays, and the staging buffers
  PnmError read_image(const char* name, std::uint8_t* staging);
  void start_replay();  // from the first pair, counters at zero

  RecordedSourceConfig config_;
  std::unique_ptr<Impl> impl_;
  bool open_ = false;
  FrameCounters counters_;
  std::uint64_t errors_[kPnmErrorCount] = {};
  PnmError last_error_ = PnmError::kNone;
  std::size_t position_ = 0;
  std::size_t lap_ = 0;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::drivers::camera
