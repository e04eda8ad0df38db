// Planar poses and the transform between the local (odometry) frame and the global (UTM) frame,
// which POSE publishes so that behaviour generation can turn global waypoints into local ones
// (paper section 4; DESIGN.md section 6).
//
// Frames: x east / y north in the global frame (UTM easting, northing within one zone), x and y of
// the odometry frame locally; yaw is counter-clockwise from the x axis, in radians.
#pragma once

#include <cmath>

namespace traverse::mapping {

struct Point2d {
  double x = 0.0;
  double y = 0.0;
};

struct Pose2d {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// global = R(yaw) * local + (x, y).
struct FrameTransform {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  int utm_zone = 0;  // 1..60; 0 when no global fix has been seen yet
  bool north = true;

  Point2d to_global(Point2d p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {c * p.x - s * p.y + x, s * p.x + c * p.y + y};
  }
  Point2d to_local(Point2d g) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = g.x - x, dy = g.y - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  Pose2d to_global(Pose2d p) const {
    const Point2d q = to_global(Point2d{p.x, p.y});
    return {q.x, q.y, std::remainder(p.yaw + yaw, 2.0 * M_PI)};
  }
  Pose2d to_local(Pose2d g) const {
    const Point2d q = to_local(Point2d{g.x, g.y});
    return {q.x, q.y, std::remainder(g.yaw - yaw, 2.0 * M_PI)};
  }
};

}  // namespace traverse::mapping
