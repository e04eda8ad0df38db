// SP1's rectification on the boards (paper section 3.1.1: "rectification to remove distortion";
// DESIGN.md sections 1 and 3; docs/stereo.md "Rectification on the boards"): the calibration file
// read without OpenCV, Bouguet's rectification and the fixed-point maps built once at start-up,
// and a bilinear remap of each grey pair into images allocated at start-up. OpenCV-free, so it
// builds for aarch64 and armhf; on the host it gives what OpenCvRectifyStage gives.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "perception/rectify/stereo_calibration.hpp"
#include "perception/rectify/stereo_rectification.hpp"
#include "perception/sp1/rectify_stage.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception {

class MapRectifyStage final : public RectifyStage {
 public:
  // Start-up: reads the calibration and builds the maps and output images (7 bytes a pixel per
  // camera). alpha as cv::stereoRectify's (StereoRectifier uses 0). False with `error`
  // ("file:line: reason") when the file is refused; the stage then stays unusable.
  bool open(const std::string& calibration_path, rectify::CalibrationError& error,
            double alpha = 0.0);
  // The same from a calibration already read.
  void build(const rectify::StereoCalibration& calibration, double alpha = 0.0);
  bool ready() const { return ready_; }

  // Remaps one grey pair. False (nothing written) when a frame's size differs from the
  // calibration's. Cycle path: allocation-free.
  bool rectify(const GreyView& left, const GreyView& right) override;
  GreyView left() const override;
  GreyView right() const override;
  // True when both maps are the identity (a distortion-free, parallel, centred pair such as the
  // simulator's): the rectified images are then the grabbed ones, pixel for pixel, so SP1 may
  // colour its labelled points from the grabbed image.
  bool keeps_geometry() const override { return identity_; }

  int width() const { return width_; }
  int height() const { return height_; }
  // The rectified left camera for the reprojection: what StereoRectifier::camera() gives.
  CameraModel camera() const { return rectify::rectified_camera(rectification_); }
  const rectify::Rectification& rectification() const { return rectification_; }
  const rectify::RectifyMap& map(int side) const { return maps_[side == 0 ? 0 : 1]; }

 private:
  int width_ = 0;
  int height_ = 0;
  rectify::Rectification rectification_;
  rectify::RectifyMap maps_[2];
  std::unique_ptr<std::uint8_t[]> out_[2];
  bool ready_ = false;
  bool identity_ = false;
};

// Start-up: the rectified left camera straight from the calibration file, for code that needs
// the intrinsics without rectifying (the vehicle image's reprojection when frames come rectified).
bool load_rectified_camera(const std::string& calibration_path, CameraModel& out,
                           rectify::CalibrationError& error, double alpha = 0.0);

// Bilinear remap of a grey image through a fixed-point map: the same integer arithmetic as
// StereoRectifier's (weights the exact products of the 1/32 fractions, rounded), samples outside
// the source count as 0 (BORDER_CONSTANT). `out` has map.width x map.height bytes, stride width.
void remap_grey(const GreyView& source, const rectify::RectifyMap& map, std::uint8_t* out);

}  // namespace traverse::perception
