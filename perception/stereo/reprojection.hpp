// SP1 stereo: disparities to 3D points (paper section 3.1.1, "finally disparities are converted
// to 3D points ... associated with pixel locations in the reference image"; DESIGN.md sections 1
// and 3). Points go first into the rectified left camera's optical frame (x right, y down,
// z forward; Z = f * B / d), then into the vehicle frame (x forward, y left, z up) through the
// camera's mounting pose. The point buffer is sized at construction; reproject() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "perception/stereo/disparity_matcher.hpp"

namespace traverse::perception {

// The rectified left camera (from the rectifier's Q / P1, or from config).
struct CameraModel {
  double focal_px = 0.0;  // rectified focal length
  double cx = 0.0;        // principal point of the rectified left image
  double cy = 0.0;
  double baseline_m = 0.0;  // distance between the optical centres
};

// Where the camera sits on the vehicle: the camera body frame (x along the optical axis, y left,
// z up) relative to the vehicle frame. Angles rotate the body frame: yaw about z, then pitch
// about the new y, then roll about the new x (R = Rz(yaw) * Ry(pitch) * Rx(roll)). A positive
// pitch tilts the camera down, since y points left.
struct MountingPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct Point3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// One point, with the reference-image pixel it came from (SP2 labels points by pixel).
struct VehiclePoint {
  float x = 0.0F;
  float y = 0.0F;
  float z = 0.0F;
  std::uint16_t u = 0;
  std::uint16_t v = 0;
};

// Pixel (u, v) with disparity d (pixels, > 0) to the optical frame.
Point3 disparity_to_camera(const CameraModel& camera, double u, double v, double d);

class Reprojector {
 public:
  // Start-up: takes room for one point per pixel. Points beyond max_range_m are dropped (the
  // paper's "too far away for the stereo algorithm to provide reliable range").
  Reprojector(const CameraModel& camera, const MountingPose& mount, int width, int height,
              double max_range_m);

  // Optical frame to vehicle frame.
  Point3 to_vehicle(const Point3& optical) const;

  // Every valid disparity of `disparity` (fixed point, kDisparityScale) to a vehicle-frame point.
  // Returns the number of points, also the size of points(). Allocation-free.
  int reproject(const DisparityView& disparity);
  std::span<const VehiclePoint> points() const {
    return {points_.get(), static_cast<std::size_t>(count_)};
  }
  const CameraModel& camera() const { return camera_; }

 private:
  CameraModel camera_;
  double rotation_[9] = {};  // optical axes to vehicle axes, row-major
  double translation_[3] = {};
  int width_ = 0;
  int height_ = 0;
  double max_range_m_ = 0.0;
  std::unique_ptr<VehiclePoint[]> points_;
  int count_ = 0;
};

}  // namespace traverse::perception
