// The simulated camera rig (DESIGN.md sections 5 and 8; paper section 1: "two pairs of color
// cameras mounted on a turret on the front of the vehicle", one processor per "eye"): where each
// eye's left and right cameras sit on the vehicle, where they look, and the pinhole intrinsics
// with optional radial distortion (OpenCV's k1, k2) for a configurable image size. Read from
// config/sim_cameras.toml at start-up with file:line:key errors.
#pragma once

#include <array>
#include <cstddef>
#include <numbers>
#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"

namespace traverse::sim {

// One eye: its left (reference) camera in the vehicle frame (x forward, y left, z up); the right
// camera sits `baseline_m` along the left camera's own -y axis with the same orientation (a
// parallel rig). Angles as perception's MountingPose: R = Rz(yaw) Ry(pitch) Rx(roll), positive
// pitch tilts the camera down.
struct EyeMount {
  std::string name;
  double x_m = 0.35;
  double y_m = 0.0;
  double z_m = 1.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double baseline_m = 0.12;
};

constexpr std::size_t kEyeCount = 2;
constexpr std::size_t kLeftCamera = 0;
constexpr std::size_t kRightCamera = 1;

inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// The defaults are the LAGR-like rig (default_camera_rig() below).
struct CameraRigConfig {
  int width = 512;
  int height = 384;
  double horizontal_fov_deg = 70.0;  // of the undistorted pinhole, across the image width
  double k1 = 0.0;                   // radial distortion (OpenCV model), applied when rendering
  double k2 = 0.0;
  double max_range_m = 60.0;  // rays that meet nothing this close see the sky
  std::array<EyeMount, kEyeCount> eyes = {{
      {"left", 0.35, 0.10, 1.0, 0.0, 12.0 * kRadiansPerDegree, -35.0 * kRadiansPerDegree, 0.12},
      {"right", 0.35, -0.10, 1.0, 0.0, 12.0 * kRadiansPerDegree, 35.0 * kRadiansPerDegree, 0.12},
  }};
};

// The LAGR-like default: two eyes at the front, about 1 m high, 0.12 m baselines, each yawed
// 35 degrees outward across the other (the left eye looks right, paper section 3.1.2), so the
// pair of 70-degree cameras covers about 140 degrees; pitched down 12 degrees. The same as
// CameraRigConfig{}.
CameraRigConfig default_camera_rig();

// The descriptor rows of config/sim_cameras.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<CameraRigConfig>> camera_rig_params();

// Reads config/sim_cameras.toml; keys left out keep the default_camera_rig() values (not those
// in `out`). On a mistake `out` is untouched and `error` names the file, line and key.
bool load_camera_rig(const std::string& path, CameraRigConfig& out, rcs::ConfigError& error);
bool parse_camera_rig(std::string_view text, const std::string& source_name, CameraRigConfig& out,
                      rcs::ConfigError& error);

// A camera's pose: position and the rotation whose columns are the camera body axes (x along the
// optical axis, y left, z up) in the parent frame, row-major.
struct CameraPose {
  std::array<double, 3> position{};
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

class CameraRig {
 public:
  explicit CameraRig(const CameraRigConfig& config = default_camera_rig());

  const CameraRigConfig& config() const { return config_; }
  int width() const { return config_.width; }
  int height() const { return config_.height; }
  double focal_px() const { return focal_px_; }  // fx = fy
  double cx() const { return cx_; }              // (width - 1) / 2
  double cy() const { return cy_; }

  // Normalised undistorted image coordinates (x right, y down, at unit depth) to the distorted
  // pixel, per OpenCV: x_d = x (1 + k1 r^2 + k2 r^4).
  void project(double xn, double yn, double& u, double& v) const;
  // The inverse: pixel to normalised undistorted coordinates (fixed-point iteration, as
  // cv::undistortPoints does). Exact without distortion.
  void unproject(double u, double v, double& xn, double& yn) const;

  // Camera `side` (kLeftCamera / kRightCamera) of eye `eye` in the vehicle frame.
  CameraPose mount(std::size_t eye, std::size_t side) const;

 private:
  CameraRigConfig config_;
  double focal_px_ = 0.0;
  double cx_ = 0.0;
  double cy_ = 0.0;
};

// R = Rz(yaw) Ry(pitch) Rx(roll), row-major.
std::array<double, 9> rotation_zyx(double yaw, double pitch, double roll);
std::array<double, 9> multiply(const std::array<double, 9>& a, const std::array<double, 9>& b);

}  // namespace traverse::sim
