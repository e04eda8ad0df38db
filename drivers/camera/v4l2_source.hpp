// The live stereo source: two V4L2 cameras (left, right) through OpenCV's VideoCapture
// (DESIGN.md section 5, "A frame source is live (V4L2)"). Both cameras are grabbed before either
// is retrieved, so the two exposures are as close in time as the drivers allow.
#pragma once

#include <memory>
#include <string>

#include "drivers/camera/frame_source.hpp"

namespace traverse::drivers::camera {

struct V4l2SourceConfig {
  std::string left_device = "/dev/video0";
  std::string right_device = "/dev/video1";
  ImageFormat format{640, 480, PixelFormat::kBgr8};
  int fps = 15;
};

class V4l2Source final : public FrameSource {
 public:
  explicit V4l2Source(V4l2SourceConfig config);
  ~V4l2Source() override;
  V4l2Source(const V4l2Source&) = delete;
  V4l2Source& operator=(const V4l2Source&) = delete;

  // Opens both devices, sets width/height/fps and checks the cameras accepted the size; errors
  // name the device.
  bool open(OpenError& error) override;
  // Blocks until both cameras have a frame (VideoCapture has no non-blocking grab). Timestamp:
  // CLOCK_MONOTONIC midway between the two grabs.
  GrabResult grab(StereoFrame& out) override;
  void close() override;

  const ImageFormat& format() const override { return config_.format; }
  const FrameCounters& counters() const override { return counters_; }

 private:
  struct Impl;  // the two cv::VideoCapture and their retrieve buffers
  V4l2SourceConfig config_;
  std::unique_ptr<Impl> impl_;
  FrameCounters counters_;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::drivers::camera
