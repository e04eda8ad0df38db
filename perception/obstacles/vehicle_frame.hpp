// Vehicle frame to local (odometry) frame for points and cell centres that SP1 and SPc send to
// WM1/WM2 (DESIGN.md section 6; paper section 4: WM1 is kept in the local frame). The vehicle
// frame has x forward, y left, z up; LocalPose gives its origin and yaw in the odometry frame.
#pragma once

#include <cmath>

#include "firmware_like/msg/pose_messages.hpp"

namespace traverse::perception {

struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from the local x axis
};

struct PlanarPoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

// local = R(yaw) * vehicle + (x, y). Holds cos/sin so a frame of points pays for them once.
class VehicleToLocal {
 public:
  VehicleToLocal() = default;
  explicit VehicleToLocal(const PlanarPose& pose)
      : x_(pose.x_m), y_(pose.y_m), c_(std::cos(pose.yaw_rad)), s_(std::sin(pose.yaw_rad)) {}
  explicit VehicleToLocal(const msg::LocalPose& pose)
      : VehicleToLocal(PlanarPose{pose.x_m, pose.y_m, pose.yaw_rad}) {}

  PlanarPoint operator()(double x_vehicle, double y_vehicle) const {
    return {x_ + c_ * x_vehicle - s_ * y_vehicle, y_ + s_ * x_vehicle + c_ * y_vehicle};
  }

 private:
  double x_ = 0.0;
  double y_ = 0.0;
  double c_ = 1.0;
  double s_ = 0.0;
};

}  // namespace traverse::perception
