// Host-only rectification stage of an SP1 node (paper section 3.1.1; DESIGN.md section 3): the
// OpenCV StereoRectifier (maps built at start-up, our own bilinear remap per frame) behind
// RectifyStage. OpenCV-free header; the boards use PassThroughRectifyStage instead.
#pragma once

#include <string>

#include "perception/sp1/rectify_stage.hpp"
#include "perception/stereo/stereo_rectifier.hpp"

namespace traverse::perception {

class OpenCvRectifyStage final : public RectifyStage {
 public:
  // Start-up: reads the calibration (grey frames). False with `error` set when it cannot.
  bool open(const std::string& calibration_path, std::string& error) {
    RectifierOptions options;
    options.channels = 1;
    return rectifier_.open(calibration_path, options, error);
  }
  bool rectify(const GreyView& left, const GreyView& right) override {
    return rectifier_.ready() &&
           rectifier_.rectify(ImageView{left.data, left.width, left.height, left.stride, 1},
                              ImageView{right.data, right.width, right.height, right.stride, 1});
  }
  GreyView left() const override { return rectifier_.left_grey(); }
  GreyView right() const override { return rectifier_.right_grey(); }
  // The rectified left camera, for the reprojection.
  CameraModel camera() const { return rectifier_.camera(); }
  const StereoRectifier& rectifier() const { return rectifier_; }

 private:
  StereoRectifier rectifier_;
};

}  // namespace traverse::perception
