// Live V4L2 source: only the failure paths, since the build machines have no cameras.
#include <gtest/gtest.h>

#include <string>

#include "drivers/camera/v4l2_source.hpp"

namespace traverse::drivers::camera {
namespace {

TEST(V4l2Source, MissingDeviceNamesIt) {
  V4l2Source source(
      V4l2SourceConfig{"/dev/video99", "/dev/video98", {64, 48, PixelFormat::kBgr8}, 15});
  OpenError error;
  ASSERT_FALSE(source.open(error));
  EXPECT_EQ(error.source, "/dev/video99");
  EXPECT_EQ(error.to_string(), "/dev/video99: left camera: device does not exist");
  FrameRing ring;
  ASSERT_TRUE(ring.allocate(source.format(), 1));
  EXPECT_EQ(source.grab(ring.next()).error, GrabError::kNotOpen);
}

TEST(V4l2Source, NonCameraDeviceIsRefused) {
  // /dev/null is a character device but answers no V4L2 ioctl; /tmp is not a device at all.
  V4l2Source not_device(V4l2SourceConfig{"/tmp", "/dev/video1", {64, 48, PixelFormat::kBgr8}, 15});
  OpenError error;
  ASSERT_FALSE(not_device.open(error));
  EXPECT_EQ(error.to_string(), "/tmp: left camera: not a character device");

  V4l2Source not_camera(
      V4l2SourceConfig{"/dev/null", "/dev/video1", {64, 48, PixelFormat::kBgr8}, 15});
  ASSERT_FALSE(not_camera.open(error));
  EXPECT_EQ(error.to_string(), "/dev/null: left camera: cannot open as a V4L2 capture device");
}

}  // namespace
}  // namespace traverse::drivers::camera
