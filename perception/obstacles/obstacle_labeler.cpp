#include "perception/obstacles/obstacle_labeler.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::perception {

const char* check_obstacle_params(const ObstacleParams& p) {
  if (!(p.max_ground_slope > 0.0))
    return "max_ground_slope must be positive";
  if (!(p.min_run_m > 0.0))
    return "min_run_m must be positive";
  if (!(p.ground_tolerance_m >= 0.0))
    return "ground_tolerance_m must not be negative";
  if (!(p.disparity_sigma_px >= 0.0))
    return "disparity_sigma_px must not be negative";
  if (!(p.tolerance_per_m >= 0.0))
    return "tolerance_per_m must not be negative";
  if (!(p.noise_sigmas >= 0.0))
    return "noise_sigmas must not be negative";
  if (!(p.camera.focal_px >= 0.0) || !(p.camera.baseline_m >= 0.0))
    return "camera focal_px and baseline_m must not be negative";
  if (!(p.short_obstacle_height_m >= p.ground_tolerance_m))
    return "short_obstacle_height_m must be at least ground_tolerance_m";
  if (!(p.cover_height_m > p.short_obstacle_height_m))
    return "cover_height_m must be above short_obstacle_height_m";
  return nullptr;
}

ObstacleLabeler::ObstacleLabeler(const ObstacleParams& params, int width, int height)
    : params_(params),
      width_(std::max(width, 0)),
      height_(std::max(height, 0)),
      capacity_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_)),
      column_index_(std::make_unique<std::int32_t[]>(capacity_)),
      labels_(std::make_unique<PointLabel[]>(capacity_)) {
  std::fill_n(column_index_.get(), capacity_, -1);
  centre_[0] = params.mount.x_m;
  centre_[1] = params.mount.y_m;
  centre_[2] = params.mount.z_m;
  // The optical axis is the camera body's x axis: Rz(yaw) * Ry(pitch) * (1, 0, 0).
  axis_[0] = std::cos(params.mount.yaw_rad) * std::cos(params.mount.pitch_rad);
  axis_[1] = std::sin(params.mount.yaw_rad) * std::cos(params.mount.pitch_rad);
  axis_[2] = -std::sin(params.mount.pitch_rad);
  const double fb = params.camera.focal_px * params.camera.baseline_m;
  noise_per_m2_ = fb > 0.0 ? params.disparity_sigma_px / fb : 0.0;
}

double ObstacleLabeler::height_sigma(const VehiclePoint& p) const {
  // Z = f B / d, so a disparity error e moves the point along its ray by a fraction
  // dZ / Z = Z e / (f B); its height moves by that fraction of its height below the camera.
  const double dx = p.x - centre_[0];
  const double dy = p.y - centre_[1];
  const double dz = p.z - centre_[2];
  const double depth = std::max(dx * axis_[0] + dy * axis_[1] + dz * axis_[2], 0.0);
  return std::abs(dz) * depth * noise_per_m2_;
}

LabelCounts ObstacleLabeler::label(std::span<const VehiclePoint> points) {
  LabelCounts counts;
  const std::size_t n = std::min(points.size(), capacity_);
  counts.dropped = static_cast<int>(points.size() - n);
  count_ = static_cast<int>(n);
  const std::span<const VehiclePoint> used = points.first(n);

  for (std::size_t i = 0; i < n; ++i) {
    const VehiclePoint& p = used[i];
    labels_[i] = PointLabel::kInvalid;
    if (p.u >= width_ || p.v >= height_ || !std::isfinite(p.x) || !std::isfinite(p.y) ||
        !std::isfinite(p.z)) {
      continue;
    }
    std::int32_t& slot = column_index_[static_cast<std::size_t>(p.u) * height_ + p.v];
    if (slot < 0)
      slot = static_cast<std::int32_t>(i);
    // A second point on a pixel stays kInvalid: the matcher gives one point per pixel, so this
    // is a caller's mistake, and guessing which point is right would hide it.
  }

  for (int u = 0; u < width_; ++u)
    label_column(used, u, counts);

  // Clear only what was set, so a sparse frame costs its points, not its pixels.
  for (std::size_t i = 0; i < n; ++i) {
    const VehiclePoint& p = used[i];
    if (p.u < width_ && p.v < height_)
      column_index_[static_cast<std::size_t>(p.u) * height_ + p.v] = -1;
    if (labels_[i] == PointLabel::kInvalid)
      ++counts.invalid;
  }
  return counts;
}

void ObstacleLabeler::label_column(std::span<const VehiclePoint> points, int u,
                                   LabelCounts& counts) {
  const std::int32_t* column = column_index_.get() + static_cast<std::size_t>(u) * height_;
  bool started = false;
  double ground_x = params_.contact_x_m;
  double ground_y = 0.0;
  double ground_z = params_.contact_z_m;
  double ground_sigma = 0.0;  // the reference's height error: none at the wheel contact
  // The bottom row is nearest the vehicle.
  for (int v = height_ - 1; v >= 0; --v) {
    const std::int32_t index = column[v];
    if (index < 0)
      continue;
    const VehiclePoint& p = points[static_cast<std::size_t>(index)];
    if (!started) {
      // The wheel contact line runs across the vehicle: the column starts at its own y.
      ground_y = p.y;
      started = true;
    }
    const double rise = p.z - ground_z;
    const double run = std::max(std::hypot(p.x - ground_x, p.y - ground_y), params_.min_run_m);
    const double sigma = height_sigma(p);
    const double tolerance = params_.ground_tolerance_m +
                             params_.tolerance_per_m * std::hypot(p.x, p.y) +
                             params_.noise_sigmas * std::hypot(sigma, ground_sigma);
    const bool steep = std::abs(rise) / run > params_.max_ground_slope;
    PointLabel label = PointLabel::kGround;
    if (rise > params_.cover_height_m) {
      // Whatever the slope: ground never jumps to canopy height.
      label = PointLabel::kCover;
    } else if (rise > tolerance && steep) {
      label = rise < params_.short_obstacle_height_m ? PointLabel::kShortObstacle
                                                     : PointLabel::kObstacle;
    } else if (steep) {
      // Within the tolerance but steep (noise, or the first rows of a face): ground, but the
      // reference stays, so the next rows of a face are measured against the ground below it.
      // A steep fall (a ditch, a drop) likewise keeps the reference at the edge, so the far side
      // is measured against the near edge; negative obstacles are found in the ground map
      // (negative_obstacles.hpp), as in the paper.
      label = PointLabel::kGround;
    } else {
      ground_x = p.x;
      ground_y = p.y;
      ground_z = p.z;
      ground_sigma = sigma;
    }
    labels_[static_cast<std::size_t>(index)] = label;
    switch (label) {
      case PointLabel::kGround:
        ++counts.ground;
        break;
      case PointLabel::kObstacle:
        ++counts.obstacle;
        break;
      case PointLabel::kShortObstacle:
        ++counts.short_obstacle;
        break;
      case PointLabel::kCover:
        ++counts.cover;
        break;
      case PointLabel::kInvalid:
        break;
    }
  }
}

}  // namespace traverse::perception
