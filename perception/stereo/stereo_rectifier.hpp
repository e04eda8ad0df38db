// SP1 stereo rectification (paper section 3.1.1: "rectification to remove distortion"; DESIGN.md
// section 3). Reads an OpenCV stereo calibration (cv::FileStorage: M1 D1 M2 D2 R T image_width
// image_height, as OpenCV's stereo_calib sample writes them), builds the rectification maps once
// at start-up (cv::stereoRectify, cv::initUndistortRectifyMap, CV_16SC2) and remaps each frame
// into images allocated at start-up, with our own bilinear remap (cv::remap allocates per call).
// Host-only (the boards have no OpenCV yet), and OpenCV-free in this header: the cv::Mat objects
// live in the .cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception {

// An 8-bit image with 1 (grey) or 3 (BGR) channels; the caller owns the bytes.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per row
  int channels = 1;
};

struct RectifierOptions {
  int channels = 1;  // of the frames rectify() gets: 1 or 3
  // cv::stereoRectify's alpha: 0 zooms so every output pixel is seen by both cameras (no black
  // borders for the matcher to find edges in), 1 keeps every input pixel.
  double alpha = 0.0;
};

class StereoRectifier {
 public:
  StereoRectifier();
  ~StereoRectifier();
  StereoRectifier(const StereoRectifier&) = delete;
  StereoRectifier& operator=(const StereoRectifier&) = delete;

  // Start-up: reads the calibration, computes the rectification, builds CV_16SC2 maps and the
  // output images. Calls cv::setNumThreads(0) so OpenCV never starts threads of its own.
  // On failure `error` says what ("file: reason") and the rectifier stays unusable.
  bool open(const std::string& calibration_path, const RectifierOptions& options,
            std::string& error);
  bool ready() const;

  // Remaps one pair into the rectified images. False (and nothing written) when a frame's size
  // or channel count differs from the calibration's. Allocation-free.
  bool rectify(const ImageView& left, const ImageView& right);

  ImageView left() const;
  ImageView right() const;
  // The rectified images as the matcher reads them (only when channels == 1).
  GreyView left_grey() const;
  GreyView right_grey() const;

  int width() const;
  int height() const;
  // Rectified left camera: focal length and principal point from P1, baseline from P2
  // (in the unit of T in the calibration file).
  CameraModel camera() const;
  // cv::stereoRectify's 4x4 disparity-to-depth matrix, row-major.
  const double* q() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace traverse::perception
