// The rectification step of an SP1 node behind an interface (paper section 3.1.1: "rectification
// to remove distortion"; DESIGN.md sections 1 and 3), so that the node builds on the boards, where
// the OpenCV rectifier is absent. The pass-through stage serves input that is rectified already
// (recorded rectified frames, the simulator's distortion-free pinhole cameras); on the host,
// OpenCvRectifyStage (opencv_rectify_stage.hpp) wraps StereoRectifier.
#pragma once

#include "perception/stereo/disparity_matcher.hpp"

namespace traverse::perception {

class RectifyStage {
 public:
  virtual ~RectifyStage() = default;
  // Rectifies one grey pair. False (and left()/right() meaningless) when the pair does not fit
  // the calibration. Cycle path: allocation-free.
  virtual bool rectify(const GreyView& left, const GreyView& right) = 0;
  virtual GreyView left() const = 0;
  virtual GreyView right() const = 0;
  // True when the rectified left image keeps the grabbed image's geometry, so the grabbed colour
  // pixel at (u, v) is the reference pixel at (u, v). The labelled points for SP2 take their
  // colour from the grabbed image only then (else they go without colour).
  virtual bool keeps_geometry() const { return false; }
};

// Input already rectified: the views are passed on unchanged, once their size is checked.
class PassThroughRectifyStage final : public RectifyStage {
 public:
  PassThroughRectifyStage(int width, int height) : width_(width), height_(height) {}
  bool rectify(const GreyView& left, const GreyView& right) override {
    if (left.data == nullptr || right.data == nullptr || left.width != width_ ||
        left.height != height_ || right.width != width_ || right.height != height_)
      return false;
    left_ = left;
    right_ = right;
    return true;
  }
  GreyView left() const override { return left_; }
  GreyView right() const override { return right_; }
  bool keeps_geometry() const override { return true; }

 private:
  int width_ = 0;
  int height_ = 0;
  GreyView left_;
  GreyView right_;
};

}  // namespace traverse::perception
