// A recorded stereo source: a directory of image pairs and a timestamps.txt index, replayed in
// order (DESIGN.md section 5, "recorded (a log or directory)"; format in docs/camera.md).
// OpenCV decodes the images, but only in recorded_source.cpp: this header stays OpenCV-free.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "drivers/camera/frame_source.hpp"

namespace traverse::drivers::camera {

struct RecordedSourceConfig {
  std::string directory;
  ImageFormat format;  // every image must decode to exactly this size
  bool loop = false;   // wrap to the first pair instead of kEnd
};

class RecordedSource final : public FrameSource {
 public:
  explicit RecordedSource(RecordedSourceConfig config);
  ~RecordedSource() override;
  RecordedSource(const RecordedSource&) = delete;
  RecordedSource& operator=(const RecordedSource&) = delete;

  // Parses the index, checks every listed file exists, takes the read and decode buffers.
  bool open(OpenError& error) override;
  // Reads and decodes the next pair, then copies it into `out`. A bad pair (unreadable, corrupt,
  // wrong size) is counted, returned as kError and skipped; the next grab moves on.
  GrabResult grab(StereoFrame& out) override;
  void close() override;

  const ImageFormat& format() const override { return config_.format; }
  const FrameCounters& counters() const override { return counters_; }
  std::size_t pair_count() const;
  std::size_t laps() const { return lap_; }  // completed wraps in loop mode

 private:
  struct Impl;  // OpenCV buffers
  RecordedSourceConfig config_;
  std::unique_ptr<Impl> impl_;
  FrameCounters counters_;
  std::size_t position_ = 0;
  std::size_t lap_ = 0;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::drivers::camera
