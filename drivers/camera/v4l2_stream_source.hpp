// The live stereo source of the boards: two V4L2 cameras (left, right) streamed through memory-
// mapped buffers with the raw ioctls (DESIGN.md section 5, "A frame source is live (V4L2)"; issue
// 26 item 3: non-blocking dequeue, exposure timestamps, cross-built, no OpenCV on the boards).
// Both devices are opened O_NONBLOCK; a grab dequeues what each camera has finished (EAGAIN is
// "nothing yet"), keeps each camera's newest buffer, and delivers a pair when the two exposure
// times are within the pairing tolerance, converted from YUYV or GREY to the configured grey or
// BGR in our own code (yuyv.hpp). Meant to run in its capture thread (ThreadedFrameSource), but
// never blocks itself. Every error names the device. docs/camera.md "V4L2 streaming".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/v4l2_device.hpp"
#include "drivers/camera/yuyv.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::camera {

constexpr int kMaxV4l2Buffers = 16;

struct V4l2StreamConfig {
  std::string left_device = "/dev/video0";
  std::string right_device = "/dev/video1";
  ImageFormat format{640, 480, PixelFormat::kBgr8};  // what SP1 receives
  CameraPixels camera_pixels = CameraPixels::kYuyv;  // what the cameras are asked to send
  int fps = 15;
  int buffers = 4;  // asked per camera, 2..kMaxV4l2Buffers (the driver may give more or fewer)
  // Left and right exposures at most this far apart make a pair. 0: half a frame period at the
  // rate the cameras accepted, which pairs free-running cameras; hardware-triggered pairs can use
  // a millisecond or two.
  rcs::Nanos pair_tolerance = 0;
};

// What the two cameras did beyond the FrameCounters.
struct V4l2StreamCounters {
  std::uint64_t superseded = 0;       // buffers dequeued and requeued unused: a newer one came
  std::uint64_t unpaired = 0;         // buffers given up because the other eye had moved on
  std::uint64_t driver_dropped = 0;   // gaps in the drivers' frame sequence numbers
  std::uint64_t corrupt = 0;          // buffers flagged V4L2_BUF_FLAG_ERROR or short
  std::uint64_t dequeue_stamped = 0;  // buffers without a monotonic timestamp (stamped on dequeue)
};

class V4l2StreamSource final : public FrameSource {
 public:
  // `device` is the kernel's by default; tests pass a model of it.
  explicit V4l2StreamSource(V4l2StreamConfig config, V4l2Device& device = kernel_v4l2());
  ~V4l2StreamSource() override;
  V4l2StreamSource(const V4l2StreamSource&) = delete;
  V4l2StreamSource& operator=(const V4l2StreamSource&) = delete;

  // Start-up, per camera: open O_RDWR | O_NONBLOCK, VIDIOC_QUERYCAP (video capture and
  // streaming), VIDIOC_S_FMT (the size and camera pixels, checked as the driver answers),
  // VIDIOC_G_PARM / S_PARM (the frame rate, when the driver can set it), VIDIOC_REQBUFS,
  // VIDIOC_QUERYBUF and mmap of each buffer, VIDIOC_QBUF of all, VIDIOC_STREAMON. Errors name the
  // device, the eye and the step: "/dev/video1: right camera: VIDIOC_S_FMT: ...".
  bool open(OpenError& error) override;
  // The same steps and texts, formatted in fixed buffers: allocation-free (the mmap buffers are
  // the kernel's, the format is the configured one), failures included.
  bool reopen(ReopenError& error) override;
  // kFrame: a pair within the tolerance, converted into `out`; timestamp = the left camera's
  // exposure time (CLOCK_MONOTONIC), sequence = its driver frame number. kNone: no pair yet.
  // kError (kRead): a dequeue or queue call failed (last_error() says which device and why),
  // e.g. ENODEV after the camera was unplugged; kError (kDecode) a buffer the converter refused.
  // Never blocks; allocation-free.
  GrabResult grab(StereoFrame& out) override;
  // VIDIOC_STREAMOFF, munmap, VIDIOC_REQBUFS 0 and close of both cameras (safe to repeat).
  void close() override;

  const ImageFormat& format() const override { return config_.format; }
  const FrameCounters& counters() const override { return counters_; }
  const V4l2StreamCounters& stream_counters() const { return stream_; }
  // The frame rate each camera accepted (0 when its driver cannot set one) and the tolerance in
  // use.
  double left_fps() const { return cameras_[0].fps; }
  double right_fps() const { return cameras_[1].fps; }
  rcs::Nanos pair_tolerance() const { return tolerance_; }
  // Notes of the last open that are not errors (e.g. a camera that cannot set its frame rate),
  // one a line; empty when none.
  const char* warnings() const { return warnings_; }
  // The last grab error, "DEVICE: CALL: strerror" (empty before the first).
  const char* last_error() const { return last_error_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  struct Camera {
    const char* eye = "";
    std::string device;
    int fd = -1;
    bool streaming = false;
    Buffer buffers[kMaxV4l2Buffers];
    int buffer_count = 0;
    int stride = 0;  // bytes per row the driver uses
    std::size_t image_bytes = 0;
    double fps = 0.0;
    // The newest dequeued buffer, held back from the driver until it pairs or is superseded.
    int held = -1;
    rcs::Nanos held_time = 0;
    std::uint32_t held_sequence = 0;
    bool have_sequence = false;
    std::uint32_t last_sequence = 0;
  };

  static constexpr std::size_t kReasonBytes = 256;
  bool open_both(char* reason, std::size_t bytes, const char*& device);
  bool open_camera(Camera& camera, char* reason, std::size_t bytes);
  bool camera_steps(Camera& camera, char* reason, std::size_t bytes);
  void close_camera(Camera& camera);
  // Dequeues everything the camera has finished, keeping only the newest. False on a failed call.
  bool drain(Camera& camera);
  bool requeue(Camera& camera, int index);
  bool requeue_held(Camera& camera);
  void note_error(const Camera& camera, const char* call, int error_number);

  V4l2StreamConfig config_;
  V4l2Device* device_;
  Camera cameras_[2];
  rcs::Nanos tolerance_ = 0;
  bool open_ = false;
  FrameCounters counters_;
  V4l2StreamCounters stream_;
  char warnings_[512] = {};
  char last_error_[192] = {};
};

}  // namespace traverse::drivers::camera
