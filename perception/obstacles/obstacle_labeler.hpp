// SP1 positive obstacle detection, column by column from the wheel contact point (paper section
// 3.1.1 and its Figure 6; DESIGN.md sections 1 and 3). Each image column is walked from the bottom
// of the image upward, starting at the ground where the front wheels touch it; a point that rises
// high enough and abruptly enough (slope from the last ground point) is an obstacle; "high enough"
// is above the stereo height noise, from the matcher's disparity error through the camera's f B.
// Buffers are sized at construction for one image size; label() allocates nothing and never throws.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "firmware_like/msg/perception_messages.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception {

// The paper's pixel classes (msg::PointLabel, so labelled points go to SP2 as they are). Pixels
// without a 3D point never reach the labeler; a point the labeler cannot place (outside the image,
// non-finite, a second point on one pixel) is kInvalid. kShortObstacle: steep but lower than
// short_obstacle_height_m (pebbles the vehicle drives over); kCover: higher than cover_height_m
// above the ground (canopy the vehicle passes under).
using PointLabel = msg::PointLabel;

struct ObstacleParams {
  // Where the front wheels touch the ground, in the vehicle frame: the first ground point.
  double contact_x_m = 0.0;
  double contact_z_m = 0.0;
  // A point is steep when (height above the last ground point) / (horizontal distance to it)
  // exceeds this; shallower points are ground and become the new ground reference.
  double max_ground_slope = 0.5;
  // The horizontal distance is at least this, so stereo noise between neighbouring pixels at
  // the same range does not become an infinite slope. Small: rows on a face 4 m away are about
  // 1 cm apart at 512 x 384, and a larger floor would make the face look gentle.
  double min_run_m = 0.01;
  // Rises up to the tolerance are ground whatever the slope (stereo noise on flat ground). The
  // tolerance is ground_tolerance_m plus noise_sigmas times the rise's height error from stereo:
  // the matcher's disparity error, disparity_sigma_px, turned into metres for the point and for
  // the ground reference (a depth error of Z^2 / (f B) per disparity pixel, along the viewing ray).
  // Such a point becomes the ground reference only when it is also gentle, so the reference cannot
  // creep up a face row by row.
  double ground_tolerance_m = 0.02;
  double disparity_sigma_px = 0.2;
  double noise_sigmas = 2.5;
  // An extra tolerance per metre of horizontal range: the model before the stereo one (0: off).
  // Kept so the tests can compare the two; the shipped config leaves it at 0.
  double tolerance_per_m = 0.0;
  // The stereo camera the points come from: set at start-up by the SP1 node from its calibration
  // and mount (not from the config file). focal_px or baseline_m 0: no stereo model, and the
  // tolerance is ground_tolerance_m alone (synthetic points in tests).
  CameraModel camera;
  MountingPose mount;
  double short_obstacle_height_m = 0.05;
  double cover_height_m = 1.5;
};

// Null when the parameters are usable, else what is wrong.
const char* check_obstacle_params(const ObstacleParams& params);

struct LabelCounts {
  int invalid = 0;
  int ground = 0;
  int obstacle = 0;
  int short_obstacle = 0;
  int cover = 0;
  int dropped = 0;  // points beyond the capacity (width * height): neither read nor labelled
};

class ObstacleLabeler {
 public:
  // Start-up: room for one point per pixel of a width x height image. `params` must pass
  // check_obstacle_params.
  ObstacleLabeler(const ObstacleParams& params, int width, int height);

  // Labels `points` (any order; u, v are reference-image pixels). labels()[i] belongs to
  // points[i] for the first labels().size() points. Allocation-free.
  LabelCounts label(std::span<const VehiclePoint> points);

  std::span<const PointLabel> labels() const {
    return {labels_.get(), static_cast<std::size_t>(count_)};
  }
  const ObstacleParams& params() const { return params_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t capacity() const { return capacity_; }

 private:
  void label_column(std::span<const VehiclePoint> points, int u, LabelCounts& counts);
  // The 1-sigma height error of a stereo point (0 without a stereo model).
  double height_sigma(const VehiclePoint& p) const;

  ObstacleParams params_;
  // Optical centre and axis in the vehicle frame, and disparity_sigma_px / (f B).
  double centre_[3] = {};
  double axis_[3] = {};
  double noise_per_m2_ = 0.0;
  int width_ = 0;
  int height_ = 0;
  std::size_t capacity_ = 0;
  // Column-major pixel-to-point index: column u holds rows [u * height, (u + 1) * height), so each
  // column is its own contiguous buffer. -1 where the pixel has no point.
  std::unique_ptr<std::int32_t[]> column_index_;
  std::unique_ptr<PointLabel[]> labels_;
  int count_ = 0;
};

}  // namespace traverse::perception
