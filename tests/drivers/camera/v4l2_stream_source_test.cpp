// V4l2StreamSource against the in-process model of the kernel's V4L2 queue (fake_v4l2.hpp; no
// /dev/video and no vivid on the build machines). Open: the ioctl sequence, O_NONBLOCK, the
// driver's answers checked, errors naming device, eye and step, and a failed right eye leaving
// nothing open. Grab: EAGAIN is "no frame"; the newest buffer of each eye pairs when the exposure
// times are within the tolerance, the older one is given up otherwise; YUYV and GREY converted to
// BGR and grey with known values (BT.601), padded rows included; the exposure time from
// v4l2_buffer.timestamp (or the dequeue time when the driver's clock is not monotonic); driver
// drops and flagged buffers counted; an unplugged camera is a read error naming it. Close: the
// kernel's order (STREAMOFF, munmap, REQBUFS 0). Allocation-free grabs, and reopens (failed ones
// included). Through the capture thread: an unplugged camera is reopened with backoff when it
// comes back, allocating nothing (concurrency label).
#include "drivers/camera/v4l2_stream_source.hpp"

#include <gtest/gtest.h>
#include <time.h>

#include <cstring>
#include <functional>
#include <string>

#include "drivers/camera/capture_thread.hpp"
#include "tests/drivers/camera/fake_v4l2.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::camera {
namespace {

constexpr rcs::Nanos kMs = rcs::kNanosPerMilli;
constexpr rcs::Nanos kT0 = 1000 * kMs;

using Fill =
    std::function<void(std::uint8_t*, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t)>;

// Every pixel one YUV colour (YUYV) or one grey level (GREY).
Fill uniform(std::uint8_t y, std::uint8_t u, std::uint8_t v) {
  return [=](std::uint8_t* p, std::uint32_t stride, std::uint32_t w, std::uint32_t h,
             std::uint32_t fourcc) {
    for (std::uint32_t row = 0; row < h; ++row) {
      std::uint8_t* r = p + row * stride;
      for (std::uint32_t x = 0; x < w; ++x) {
        if (fourcc == V4L2_PIX_FMT_YUYV) {
          r[2 * x] = y;
          r[2 * x + 1] = x % 2 == 0 ? u : v;
        } else {
          r[x] = y;
        }
      }
    }
  };
}

// Luma x + 2 row + k (mod 256): a different value per pixel, to catch stride mistakes.
Fill gradient(std::uint8_t k) {
  return [=](std::uint8_t* p, std::uint32_t stride, std::uint32_t w, std::uint32_t h,
             std::uint32_t fourcc) {
    for (std::uint32_t row = 0; row < h; ++row) {
      std::uint8_t* r = p + row * stride;
      for (std::uint32_t x = 0; x < w; ++x) {
        const auto luma = static_cast<std::uint8_t>(x + 2 * row + k);
        if (fourcc == V4L2_PIX_FMT_YUYV) {
          r[2 * x] = luma;
          r[2 * x + 1] = 128;
        } else {
          r[x] = luma;
        }
      }
    }
  };
}

rcs::Nanos now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<rcs::Nanos>(ts.tv_sec) * rcs::kNanosPerSecond + ts.tv_nsec;
}

class V4l2Stream : public ::testing::Test {
 protected:
  V4l2StreamConfig config(PixelFormat out = PixelFormat::kBgr8,
                          CameraPixels pixels = CameraPixels::kYuyv) {
    V4l2StreamConfig c;
    c.left_device = "/dev/video0";
    c.right_device = "/dev/video1";
    c.format = ImageFormat{64, 48, out};
    c.camera_pixels = pixels;
    c.fps = 15;
    c.buffers = 4;
    return c;
  }
  void open(V4l2StreamSource& source) {
    OpenError error;
    ASSERT_TRUE(source.open(error)) << error.to_string();
    ASSERT_TRUE(ring_.allocate(source.format(), 1));
  }
  StereoFrame& out() { return ring_.slot(0); }

  fake::Device device_;
  fake::Camera& left_ = device_.add("/dev/video0");
  fake::Camera& right_ = device_.add("/dev/video1");
  FrameRing ring_;
};

TEST_F(V4l2Stream, OpensNonBlockingStreamsAndGivesNothingUntilBothEyesHaveAFrame) {
  V4l2StreamSource source(config(), device_);
  open(source);
  for (fake::Camera* c : {&left_, &right_}) {
    EXPECT_NE(c->last_open_flags() & O_NONBLOCK, 0);
    EXPECT_TRUE(c->streaming());
    EXPECT_EQ(c->buffers(), 4u);
    EXPECT_EQ(c->queued(), 4u);
    EXPECT_EQ(c->fps(), 15u);
    EXPECT_EQ(c->mapped(), 4);
  }
  EXPECT_EQ(source.left_fps(), 15.0);
  EXPECT_EQ(source.pair_tolerance(), 33333333);  // half of 1/15 s
  EXPECT_STREQ(source.warnings(), "");
  EXPECT_EQ(source.grab(out()).status, GrabStatus::kNone);  // EAGAIN on both
  ASSERT_TRUE(left_.expose(kT0, uniform(81, 90, 240)));     // BT.601 red
  EXPECT_EQ(source.grab(out()).status, GrabStatus::kNone);  // the right eye has nothing yet
  ASSERT_TRUE(right_.expose(kT0 + 2 * kMs, uniform(235, 128, 128)));  // white
  ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
  EXPECT_EQ(out().timestamp, kT0);  // the left (reference) camera's exposure time
  EXPECT_EQ(out().sequence, 0u);
  // Red: B = (298 * 65 + 128 + 516 * -38) >> 8 < 0 -> 0, G = 2 >> 8 = 0, R = 65306 >> 8 = 255.
  const std::uint8_t* l = out().left.row(47) + 3 * 63;
  EXPECT_EQ(l[0], 0);
  EXPECT_EQ(l[1], 0);
  EXPECT_EQ(l[2], 255);
  const std::uint8_t* r = out().right.row(0);
  EXPECT_EQ(r[0], 255);
  EXPECT_EQ(r[1], 255);
  EXPECT_EQ(r[2], 255);
  EXPECT_EQ(left_.queued(), 4u);  // both buffers went back to the driver
  EXPECT_EQ(right_.queued(), 4u);
  EXPECT_EQ(left_.blocking_dequeues() + right_.blocking_dequeues(), 0u);
  EXPECT_EQ(source.counters().frames, 1u);
}

TEST_F(V4l2Stream, YuyvToGreyTakesTheLumaAndGreyPaddedRowsKeepTheirPixels) {
  {
    V4l2StreamSource source(config(PixelFormat::kGrey8), device_);
    open(source);
    left_.expose(kT0, gradient(5));
    right_.expose(kT0, gradient(9));
    ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
    EXPECT_EQ(out().left.row(10)[20], static_cast<std::uint8_t>(20 + 20 + 5));
    EXPECT_EQ(out().right.row(47)[63], static_cast<std::uint8_t>(63 + 94 + 9));
  }
  fake::Device device;
  fake::CameraModel padded;
  padded.row_padding = 16;
  fake::Camera& left = device.add("/dev/video0", padded);
  fake::Camera& right = device.add("/dev/video1", padded);
  V4l2StreamSource source(config(PixelFormat::kBgr8, CameraPixels::kGrey), device);
  OpenError error;
  ASSERT_TRUE(source.open(error)) << error.to_string();
  ASSERT_TRUE(ring_.allocate(source.format(), 1));  // BGR now
  EXPECT_EQ(left.bytesperline(), 64u + 16u);
  left.expose(kT0, gradient(1));
  right.expose(kT0, gradient(2));
  ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
  for (int y : {0, 1, 23, 47}) {
    for (int x : {0, 31, 63}) {
      const std::uint8_t want = static_cast<std::uint8_t>(x + 2 * y + 1);
      const std::uint8_t* p = out().left.row(y) + 3 * x;
      EXPECT_EQ(p[0], want) << x << "," << y;
      EXPECT_EQ(p[1], want);
      EXPECT_EQ(p[2], want);
    }
  }
}

TEST_F(V4l2Stream, TheNewestBufferOfEachEyePairsAndTheOlderOnesGoBack) {
  V4l2StreamSource source(config(PixelFormat::kGrey8), device_);
  open(source);
  left_.expose(kT0, gradient(0));
  left_.expose(kT0 + 66 * kMs, gradient(1));
  left_.expose(kT0 + 133 * kMs, gradient(2));
  right_.expose(kT0 + 135 * kMs, gradient(3));
  ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
  EXPECT_EQ(out().timestamp, kT0 + 133 * kMs);
  EXPECT_EQ(out().sequence, 2u);
  EXPECT_EQ(out().left.row(0)[0], 2);
  EXPECT_EQ(source.stream_counters().superseded, 2u);
  EXPECT_EQ(left_.queued(), 4u);
}

TEST_F(V4l2Stream, AnEyeTooFarBehindIsGivenUpUntilTheNextFramePairs) {
  V4l2StreamConfig c = config(PixelFormat::kGrey8);
  c.pair_tolerance = 5 * kMs;
  V4l2StreamSource source(c, device_);
  open(source);
  left_.expose(kT0, gradient(0));
  right_.expose(kT0 + 40 * kMs, gradient(1));
  EXPECT_EQ(source.grab(out()).status, GrabStatus::kNone);
  EXPECT_EQ(source.stream_counters().unpaired, 1u);
  EXPECT_EQ(left_.queued(), 4u);  // the old left buffer went back; the right one is held
  EXPECT_EQ(right_.queued(), 3u);
  left_.expose(kT0 + 41 * kMs, gradient(2));
  ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
  EXPECT_EQ(out().timestamp, kT0 + 41 * kMs);
  EXPECT_EQ(out().right.row(0)[0], 1);
}

TEST_F(V4l2Stream, DriverDropsFlaggedBuffersAndForeignClocksAreCounted) {
  fake::Device device;
  fake::CameraModel unknown_clock;
  unknown_clock.timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN;
  fake::Camera& left = device.add("/dev/video0");
  fake::Camera& right = device.add("/dev/video1", unknown_clock);
  V4l2StreamSource source(config(PixelFormat::kGrey8), device);
  OpenError error;
  ASSERT_TRUE(source.open(error)) << error.to_string();
  ASSERT_TRUE(ring_.allocate(source.format(), 1));
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(left.expose(kT0 + i * kMs, gradient(0)));
  EXPECT_FALSE(left.expose(kT0 + 4 * kMs, gradient(0)));  // no buffer queued: lost (sequence 4)
  EXPECT_FALSE(left.expose(kT0 + 5 * kMs, gradient(0)));  // sequence 5
  EXPECT_EQ(left.lost(), 2u);
  const rcs::Nanos before = now_ns();
  right.expose(kT0, gradient(0));  // its stamp is not CLOCK_MONOTONIC: dequeue time instead
  // Left's newest (1003 ms) and right's dequeue time (now) are far apart: no pair.
  EXPECT_EQ(source.grab(out()).status, GrabStatus::kNone);
  EXPECT_EQ(source.stream_counters().dequeue_stamped, 1u);
  EXPECT_EQ(source.stream_counters().superseded, 3u);
  left.expose(kT0 + 6 * kMs, gradient(0), true);  // sequence 6, flagged V4L2_BUF_FLAG_ERROR
  EXPECT_EQ(source.grab(out()).status, GrabStatus::kNone);
  EXPECT_EQ(source.stream_counters().driver_dropped, 2u);  // 4 and 5
  EXPECT_EQ(source.stream_counters().corrupt, 1u);
  // A left frame stamped now pairs with the right one stamped at its dequeue.
  left.expose(now_ns(), gradient(0));
  ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
  EXPECT_GE(out().timestamp, before);
}

TEST_F(V4l2Stream, OpenErrorsNameTheDeviceTheEyeAndTheStep) {
  auto open_error = [&](fake::Device& device, const V4l2StreamConfig& c) {
    V4l2StreamSource source(c, device);
    OpenError error;
    EXPECT_FALSE(source.open(error));
    return error.to_string();
  };
  V4l2StreamConfig c = config();
  c.right_device = "/dev/video9";
  EXPECT_EQ(open_error(device_, c),
            "/dev/video9: right camera: cannot open: No such file or directory");
  EXPECT_EQ(left_.open_files(), 0);  // the left camera, opened first, was closed again
  EXPECT_EQ(left_.mapped(), 0);
  EXPECT_EQ(left_.buffers(), 0u);

  c = config();
  c.format.width = 640;
  c.format.height = 480;
  EXPECT_EQ(open_error(device_, c),
            "/dev/video0: left camera: asked for 640x480 YUYV, device gives 64x48 YUYV");

  fake::Device device;
  fake::CameraModel grey_only;
  grey_only.pixel_formats = {V4L2_PIX_FMT_GREY};
  device.add("/dev/video0");
  device.add("/dev/video1", grey_only);
  EXPECT_EQ(open_error(device, config()),
            "/dev/video1: right camera: asked for 64x48 YUYV, device gives 64x48 GREY");

  fake::Device metadata;
  fake::CameraModel no_capture;
  no_capture.capabilities = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  metadata.add("/dev/video0", no_capture);
  metadata.add("/dev/video1");
  EXPECT_EQ(open_error(metadata, config()),
            "/dev/video0: left camera: not a video capture device (a metadata or output node of "
            "the camera?)");

  c = config();
  c.format.width = 63;
  EXPECT_EQ(open_error(device_, c), "/dev/video0: YUYV needs an even image width");
}

TEST_F(V4l2Stream, ACameraThatCannotSetItsRateRunsAtItsOwnWithAWarning) {
  fake::Device device;
  fake::CameraModel fixed;
  fixed.frame_rate_settable = false;
  device.add("/dev/video0", fixed);
  device.add("/dev/video1", fixed);
  V4l2StreamSource source(config(), device);
  OpenError error;
  ASSERT_TRUE(source.open(error)) << error.to_string();
  EXPECT_EQ(source.left_fps(), 0.0);
  EXPECT_EQ(source.pair_tolerance(), 33333333);  // from the configured 15 fps
  EXPECT_NE(
      std::string(source.warnings()).find("/dev/video0: left camera: cannot set its frame rate"),
      std::string::npos)
      << source.warnings();
}

TEST_F(V4l2Stream, AnUnpluggedCameraIsAReadErrorNamingIt) {
  V4l2StreamSource source(config(PixelFormat::kGrey8), device_);
  open(source);
  right_.unplug();
  const GrabResult r = source.grab(out());
  EXPECT_EQ(r.status, GrabStatus::kError);
  EXPECT_EQ(r.error, GrabError::kRead);
  EXPECT_STREQ(source.last_error(), "/dev/video1: right camera: VIDIOC_DQBUF: No such device");
  EXPECT_EQ(source.counters().dropped, 1u);
  source.close();
  EXPECT_EQ(right_.open_files(), 0);
  EXPECT_EQ(left_.open_files(), 0);
  OpenError error;
  EXPECT_FALSE(source.open(error));
  EXPECT_EQ(error.to_string(), "/dev/video1: right camera: cannot open: No such file or directory");
}

TEST_F(V4l2Stream, CloseReleasesInTheKernelsOrderAndOpenWorksAgain) {
  V4l2StreamSource source(config(), device_);
  open(source);
  source.close();
  for (fake::Camera* c : {&left_, &right_}) {
    EXPECT_FALSE(c->streaming());
    EXPECT_EQ(c->mapped(), 0);
    EXPECT_EQ(c->buffers(), 0u);  // REQBUFS 0 succeeded: it came after every munmap
    EXPECT_EQ(c->open_files(), 0);
  }
  source.close();  // twice is harmless
  OpenError error;
  ASSERT_TRUE(source.open(error)) << error.to_string();
  left_.expose(kT0, uniform(16, 128, 128));
  right_.expose(kT0, uniform(16, 128, 128));
  ASSERT_EQ(source.grab(out()).status, GrabStatus::kFrame);
  EXPECT_EQ(out().left.row(0)[0], 0);  // Y 16 is black
}

TEST_F(V4l2Stream, GrabsAllocateNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  V4l2StreamSource source(config(), device_);
  open(source);
  const Fill fill = uniform(120, 100, 150);
  int frames = 0;
  const std::uint64_t allocations = test::allocations_in_steady_state(3, 30, [&] {
    left_.expose(kT0, fill);
    right_.expose(kT0, fill);
    frames += source.grab(out()).status == GrabStatus::kFrame ? 1 : 0;
    frames += source.grab(out()).status == GrabStatus::kFrame ? 1 : 0;  // EAGAIN: kNone
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(frames, 33);
}

// The kernel's own calls, on what this machine has (no /dev/video here): a missing device and a
// character device that is no camera.
TEST(V4l2StreamKernel, AMissingDeviceAndANonCameraAreNamed) {
  V4l2StreamConfig c;
  c.left_device = "/dev/traverse-no-such-camera";
  {
    V4l2StreamSource source(c);
    OpenError error;
    EXPECT_FALSE(source.open(error));
    EXPECT_EQ(error.to_string(),
              "/dev/traverse-no-such-camera: left camera: cannot open: No such file or directory");
  }
  c.left_device = "/dev/null";
  V4l2StreamSource source(c);
  OpenError error;
  EXPECT_FALSE(source.open(error));
  // The kernel answers ENOTTY ("Inappropriate ioctl for device"); qemu-user, which does not pass
  // V4L2 ioctls through, ENOSYS: the message names the device and the step either way.
  EXPECT_EQ(
      error.to_string().rfind("/dev/null: left camera: not a V4L2 device (VIDIOC_QUERYCAP: ", 0),
      0u)
      << error.to_string();
  FrameRing ring;
  ASSERT_TRUE(ring.allocate(source.format(), 1));
  EXPECT_EQ(source.grab(ring.slot(0)).error, GrabError::kNotOpen);
}

// What the capture thread does while a camera is unplugged: reopen() fails with the same text as
// open(), naming the device, in a fixed buffer and without allocating.
TEST(V4l2StreamKernel, FailedReopensAreNamedAndAllocateNothing) {
  ASSERT_TRUE(test::allocation_counting_active());
  V4l2StreamConfig c;
  c.left_device = "/dev/traverse-no-such-camera";
  V4l2StreamSource missing(c);
  c.left_device = "/dev/null";
  V4l2StreamSource not_a_camera(c);
  ReopenError gone;
  ReopenError wrong;
  test::AllocationGuard guard;
  for (int i = 0; i < 10; ++i) {
    EXPECT_FALSE(missing.reopen(gone));
    EXPECT_FALSE(not_a_camera.reopen(wrong));
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_STREQ(gone.text,
               "/dev/traverse-no-such-camera: left camera: cannot open: No such file or directory");
  EXPECT_EQ(std::string(wrong.text).rfind("/dev/null: left camera: not a V4L2 device (", 0), 0u)
      << wrong.text;
}

// The USB camera story: unplugged while streaming, the capture thread gives the source up after
// its errors, retries with backoff while the device is absent, and streams again once it is back;
// twice, and without an allocation after the first open.
TEST(V4l2StreamCapture, AnUnpluggedPairIsReopenedWhenItComesBack) {
  fake::Device device;
  fake::Camera& left = device.add("/dev/video0");
  fake::Camera& right = device.add("/dev/video1");
  V4l2StreamConfig c;
  c.left_device = "/dev/video0";
  c.right_device = "/dev/video1";
  c.format = ImageFormat{32, 24, PixelFormat::kGrey8};
  c.fps = 30;
  V4l2StreamSource source(c, device);
  CaptureOptions o;
  o.report_fd = -1;
  o.poll_interval = 1 * kMs;
  o.backoff_first = 5 * kMs;
  o.backoff_max = 20 * kMs;
  o.errors_before_reopen = 3;
  ThreadedFrameSource capture("sp1_left camera", source, o);
  OpenError error;
  ASSERT_TRUE(capture.open(error)) << error.to_string();
  FrameRing ring;
  ASSERT_TRUE(ring.allocate(capture.format(), 1));
  const Fill fill = gradient(7);
  auto stream_until = [&](auto&& done) {
    for (int i = 0; i < 3000; ++i) {
      const rcs::Nanos t = now_ns();
      left.expose(t, fill);
      right.expose(t + kMs, fill);
      if (done())
        return true;
      timespec pause{0, 2 * 1000000L};
      ::nanosleep(&pause, nullptr);
    }
    return false;
  };
  ASSERT_TRUE(
      stream_until([&] { return capture.grab(ring.slot(0)).status == GrabStatus::kFrame; }));
  EXPECT_EQ(ring.slot(0).left.row(1)[3], static_cast<std::uint8_t>(3 + 2 + 7));
  // From here on the reopen path (failed attempts while unplugged, the reopen once back) must not
  // allocate; the model's buffers, like the kernel's, are not counted (fake_v4l2.hpp).
  test::AllocationGuard guard;
  for (int round = 0; round < 2; ++round) {
    const CaptureStats before = capture.stats();
    left.unplug();
    right.unplug();
    ASSERT_TRUE(stream_until(
        [&] { return capture.stats().reopen_attempts >= before.reopen_attempts + 2; }));
    EXPECT_EQ(capture.stats().state, CaptureState::kLost);
    left.replug();
    right.replug();
    ASSERT_TRUE(stream_until([&] {
      return capture.stats().state == CaptureState::kStreaming &&
             capture.grab(ring.slot(0)).status == GrabStatus::kFrame;
    }));
  }
  const std::uint64_t allocations = guard.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(capture.stats().losses, 2u);
  EXPECT_EQ(capture.stats().reopens, 2u);
  capture.close();
  EXPECT_EQ(left.open_files(), 0);
  EXPECT_EQ(right.mapped(), 0);
}

}  // namespace
}  // namespace traverse::drivers::camera
