#include "perception/stereo/reprojection.hpp"

#include <cmath>

namespace traverse::perception {

Point3 disparity_to_camera(const CameraModel& camera, double u, double v, double d) {
  const double z = camera.focal_px * camera.baseline_m / d;
  return {(u - camera.cx) * z / camera.focal_px, (v - camera.cy) * z / camera.focal_px, z};
}

Reprojector::Reprojector(const CameraModel& camera, const MountingPose& mount, int width,
                         int height, double max_range_m)
    : camera_(camera), width_(width), height_(height), max_range_m_(max_range_m) {
  const double cr = std::cos(mount.roll_rad), sr = std::sin(mount.roll_rad);
  const double cp = std::cos(mount.pitch_rad), sp = std::sin(mount.pitch_rad);
  const double cy = std::cos(mount.yaw_rad), sy = std::sin(mount.yaw_rad);
  // Body to vehicle: Rz(yaw) * Ry(pitch) * Rx(roll).
  const double body[9] = {cy * cp,
                          cy * sp * sr - sy * cr,
                          cy * sp * cr + sy * sr,
                          sy * cp,
                          sy * sp * sr + cy * cr,
                          sy * sp * cr - cy * sr,
                          -sp,
                          cp * sr,
                          cp * cr};
  // Optical to body: body x = optical z, body y = -optical x, body z = -optical y.
  const double optical[9] = {0, 0, 1, -1, 0, 0, 0, -1, 0};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k)
        s += body[i * 3 + k] * optical[k * 3 + j];
      rotation_[i * 3 + j] = s;
    }
  }
  translation_[0] = mount.x_m;
  translation_[1] = mount.y_m;
  translation_[2] = mount.z_m;
  if (width > 0 && height > 0)
    points_.reset(new VehiclePoint[static_cast<std::size_t>(width) * height]);
}

Point3 Reprojector::to_vehicle(const Point3& p) const {
  const double* r = rotation_;
  return {r[0] * p.x + r[1] * p.y + r[2] * p.z + translation_[0],
          r[3] * p.x + r[4] * p.y + r[5] * p.z + translation_[1],
          r[6] * p.x + r[7] * p.y + r[8] * p.z + translation_[2]};
}

int Reprojector::reproject(const DisparityView& disparity) {
  count_ = 0;
  if (!points_ || disparity.data == nullptr || disparity.width != width_ ||
      disparity.height != height_) {
    return 0;
  }
  for (int v = 0; v < height_; ++v) {
    const std::int16_t* row = disparity.row(v);
    for (int u = 0; u < width_; ++u) {
      if (row[u] <= 0)  // invalid, or infinitely far
        continue;
      const double d = static_cast<double>(row[u]) / kDisparityScale;
      const Point3 c = disparity_to_camera(camera_, u, v, d);
      if (c.z > max_range_m_)
        continue;
      const Point3 p = to_vehicle(c);
      points_[count_++] = {static_cast<float>(p.x), static_cast<float>(p.y),
                           static_cast<float>(p.z), static_cast<std::uint16_t>(u),
                           static_cast<std::uint16_t>(v)};
    }
  }
  return count_;
}

}  // namespace traverse::perception
