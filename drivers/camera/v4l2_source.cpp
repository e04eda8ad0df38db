// Live V4L2 stereo source (v4l2_source.hpp). The retrieve and conversion Mats are created at
// open() with their final sizes; VideoCapture::retrieve copies into them without reallocating.
#include "drivers/camera/v4l2_source.hpp"

#include <sys/stat.h>
#include <time.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace traverse::drivers::camera {

struct V4l2Source::Impl {
  cv::VideoCapture left;
  cv::VideoCapture right;
  cv::Mat left_raw;  // as the camera delivers (BGR from OpenCV's V4L2 backend)
  cv::Mat right_raw;
  cv::Mat left_grey;  // only for PixelFormat::kGrey8
  cv::Mat right_grey;
};

namespace {

rcs::Nanos monotonic_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<rcs::Nanos>(ts.tv_sec) * rcs::kNanosPerSecond + ts.tv_nsec;
}

bool open_camera(cv::VideoCapture& cap, const std::string& device, const char* side,
                 const V4l2SourceConfig& config, OpenError& error) {
  struct stat st {};
  if (::stat(device.c_str(), &st) != 0) {
    error = OpenError{device, 0, std::string(side) + " camera: device does not exist"};
    return false;
  }
  if (!S_ISCHR(st.st_mode)) {
    error = OpenError{device, 0, std::string(side) + " camera: not a character device"};
    return false;
  }
  if (!cap.open(device, cv::CAP_V4L2) || !cap.isOpened()) {
    error =
        OpenError{device, 0, std::string(side) + " camera: cannot open as a V4L2 capture device"};
    return false;
  }
  cap.set(cv::CAP_PROP_FRAME_WIDTH, config.format.width);
  cap.set(cv::CAP_PROP_FRAME_HEIGHT, config.format.height);
  cap.set(cv::CAP_PROP_FPS, config.fps);
  const int width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  const int height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (width != config.format.width || height != config.format.height) {
    error =
        OpenError{device, 0,
                  std::string(side) + " camera: asked for " + std::to_string(config.format.width) +
                      "x" + std::to_string(config.format.height) + ", device gives " +
                      std::to_string(width) + "x" + std::to_string(height)};
    cap.release();
    return false;
  }
  return true;
}

}  // namespace

V4l2Source::V4l2Source(V4l2SourceConfig config) : config_(std::move(config)) {}
V4l2Source::~V4l2Source() = default;

bool V4l2Source::open(OpenError& error) {
  close();
  cv::setNumThreads(0);  // the executive owns every thread (DESIGN.md section 3)
  if (!config_.format.valid() || config_.fps <= 0) {
    error = OpenError{config_.left_device, 0, "invalid image size or frame rate"};
    return false;
  }
  auto impl = std::make_unique<Impl>();
  if (!open_camera(impl->left, config_.left_device, "left", config_, error) ||
      !open_camera(impl->right, config_.right_device, "right", config_, error))
    return false;
  const int h = config_.format.height;
  const int w = config_.format.width;
  impl->left_raw.create(h, w, CV_8UC3);
  impl->right_raw.create(h, w, CV_8UC3);
  if (config_.format.format == PixelFormat::kGrey8) {
    impl->left_grey.create(h, w, CV_8UC1);
    impl->right_grey.create(h, w, CV_8UC1);
  }
  impl_ = std::move(impl);
  counters_ = FrameCounters{};
  sequence_ = 0;
  return true;
}

void V4l2Source::close() {
  impl_.reset();  // VideoCapture's destructor releases the devices
}

GrabResult V4l2Source::grab(StereoFrame& out) {
  if (!impl_)
    return {GrabStatus::kError, GrabError::kNotOpen};
  if (!out.left.matches(config_.format) || !out.right.matches(config_.format))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  const std::uint64_t sequence = sequence_++;
  auto drop = [&](GrabError why, std::uint64_t& counter) {
    ++counter;
    ++counters_.dropped;
    return GrabResult{GrabStatus::kError, why};
  };
  const rcs::Nanos before = monotonic_now();
  const bool left_ok = impl_->left.grab();
  const bool right_ok = impl_->right.grab();
  const rcs::Nanos after = monotonic_now();
  if (!left_ok || !right_ok || !impl_->left.retrieve(impl_->left_raw) ||
      !impl_->right.retrieve(impl_->right_raw))
    return drop(GrabError::kRead, counters_.read_errors);
  const ImageFormat& f = config_.format;
  if (impl_->left_raw.cols != f.width || impl_->left_raw.rows != f.height ||
      impl_->right_raw.cols != f.width || impl_->right_raw.rows != f.height ||
      impl_->left_raw.type() != CV_8UC3 || impl_->right_raw.type() != CV_8UC3)
    return drop(GrabError::kSizeMismatch, counters_.size_errors);
  const cv::Mat* left = &impl_->left_raw;
  const cv::Mat* right = &impl_->right_raw;
  if (f.format == PixelFormat::kGrey8) {
    cv::cvtColor(impl_->left_raw, impl_->left_grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(impl_->right_raw, impl_->right_grey, cv::COLOR_BGR2GRAY);
    left = &impl_->left_grey;
    right = &impl_->right_grey;
  }
  copy_into(left->data, static_cast<int>(left->step[0]), f.width, f.height, f.format, out.left);
  copy_into(right->data, static_cast<int>(right->step[0]), f.width, f.height, f.format, out.right);
  out.timestamp = before + (after - before) / 2;
  out.sequence = sequence;
  ++counters_.frames;
  return {GrabStatus::kFrame, GrabError::kNone};
}

}  // namespace traverse::drivers::camera
