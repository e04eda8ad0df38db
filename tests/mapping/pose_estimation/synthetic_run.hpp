// A synthetic vehicle for the pose estimator tests: known ground truth (straight line, circle,
// figure-eight), and the sensors POSE reads made from it with fixed-seed noise, slip, a GPS
// dropout and a GPS outlier where a scenario asks for them. Allocation-free per cycle, so the
// allocation test can run it inside the guard.
#pragma once

#include <GeographicLib/UTMUPS.hpp>

#include <cmath>
#include <cstdint>
#include <random>

#include "mapping/pose_estimation/frame_transform.hpp"
#include "mapping/pose_estimation/global_pose_estimator.hpp"
#include "mapping/pose_estimation/local_pose_estimator.hpp"
#include "mapping/pose_estimation/utm.hpp"

namespace traverse::mapping::synthetic {

constexpr double kDt = 0.02;   // 50 Hz POSE cycle
constexpr int kGpsEvery = 10;  // 5 Hz GPS
constexpr double kTrack = 0.5;
// Course origin: UTM zone 18 north, 308 km easting, so meridian convergence is about -1.4 deg.
constexpr double kOriginEasting = 308430.203;
constexpr double kOriginNorthing = 4333963.866;
constexpr int kZone = 18;
constexpr double kTrueFrameYaw = 0.7;  // odometry frame's x axis, counter-clockwise from east

enum class Path { kStraight, kCircle, kFigureEight };

struct Scenario {
  Path path = Path::kStraight;
  bool gps = true;
  bool gps_velocity = true;
  double gps_sigma_m = 1.0;
  double wheel_noise_mps = 0.01;
  double gyro_noise_rad_s = 0.005;
  double gyro_bias_rad_s = 0.001;
  double accel_noise_mps2 = 0.05;
  double slip_start_s = -1.0, slip_end_s = -1.0;
  double slip_left = 1.6, slip_right = 1.2;  // wheel surface speed over ground speed
  double dropout_start_s = -1.0, dropout_end_s = -1.0;
  double outlier_s = -1.0;  // one fix displaced this far east at this time
  double outlier_m = 50.0;
  std::uint32_t seed = 1;
};

struct Motion {
  double v = 0.0, w = 0.0, a = 0.0;
};

// Speed ramps up at 0.5 m/s^2 to 1 m/s, then the path's turn rate.
inline Motion motion(Path path, double t) {
  Motion m;
  m.v = t < 2.0 ? 0.5 * t : 1.0;
  m.a = t < 2.0 ? 0.5 : 0.0;
  switch (path) {
    case Path::kStraight:
      break;
    case Path::kCircle:
      m.w = 0.2 * m.v;  // radius 5 m
      break;
    case Path::kFigureEight:
      m.w = 0.4 * std::sin(2.0 * M_PI * t / 30.0);
      break;
  }
  return m;
}

struct Cycle {
  double t = 0.0;
  Pose2d truth_local;
  Pose2d truth_global;
  LocalPoseInput local_input;
  bool has_fix = false;
  GpsFix fix;
  Point2d fix_utm;  // the fix in the run's grid, before conversion to latitude and longitude
};

class SyntheticRun {
 public:
  explicit SyntheticRun(const Scenario& s) : s_(s), rng_(s.seed) {}

  const FrameTransform& true_frame() const { return true_frame_; }

  // Advances the truth by one cycle and makes that cycle's sensor readings.
  void next(Cycle& c) {
    // Truth: exact arcs over 10 sub-steps, speed and turn rate at each sub-step's middle.
    constexpr int kSub = 10;
    const double h = kDt / kSub;
    for (int i = 0; i < kSub; ++i) {
      const Motion m = motion(s_.path, t_ + (i + 0.5) * h);
      if (std::fabs(m.w) < 1e-12) {
        truth_.x += m.v * h * std::cos(truth_.yaw);
        truth_.y += m.v * h * std::sin(truth_.yaw);
      } else {
        const double r = m.v / m.w;
        truth_.x += r * (std::sin(truth_.yaw + m.w * h) - std::sin(truth_.yaw));
        truth_.y -= r * (std::cos(truth_.yaw + m.w * h) - std::cos(truth_.yaw));
      }
      truth_.yaw += m.w * h;
    }
    t_ += kDt;
    ++cycle_;
    const Motion m = motion(s_.path, t_);

    c.t = t_;
    c.truth_local = truth_;
    c.truth_global = true_frame_.to_global(truth_);

    LocalPoseInput& in = c.local_input;
    in = LocalPoseInput{};
    in.dt_s = kDt;
    const bool slipping = t_ >= s_.slip_start_s && t_ < s_.slip_end_s;
    in.has_wheels = true;
    in.left_mps =
        (m.v - 0.5 * kTrack * m.w) * (slipping ? s_.slip_left : 1.0) + noise(s_.wheel_noise_mps);
    in.right_mps =
        (m.v + 0.5 * kTrack * m.w) * (slipping ? s_.slip_right : 1.0) + noise(s_.wheel_noise_mps);
    in.has_gyro = true;
    in.yaw_rate_rad_s = m.w + s_.gyro_bias_rad_s + noise(s_.gyro_noise_rad_s);
    in.has_accel = true;
    in.accel_forward_mps2 = m.a + noise(s_.accel_noise_mps2);

    // GPS noise is drawn every GPS cycle, used or not, so scenarios with the same seed share it.
    c.has_fix = false;
    if (cycle_ % kGpsEvery == 0) {
      const double ne = noise(s_.gps_sigma_m), nn = noise(s_.gps_sigma_m);
      const double speed_noise = noise(0.02);
      const double course_noise = noise(0.05 / std::max(m.v, 0.1));
      const bool dropped = t_ >= s_.dropout_start_s && t_ < s_.dropout_end_s;
      if (s_.gps && !dropped) {
        c.fix_utm = {c.truth_global.x + ne, c.truth_global.y + nn};
        if (std::fabs(t_ - s_.outlier_s) < 0.5 * kDt)
          c.fix_utm.x += s_.outlier_m;
        Geodetic g;
        if (utm_to_geodetic({kZone, true, c.fix_utm.x, c.fix_utm.y}, g) == UtmError::kNone) {
          c.has_fix = true;
          c.fix = GpsFix{};
          c.fix.lat_deg = g.lat_deg;
          c.fix.lon_deg = g.lon_deg;
          c.fix.sigma_m = s_.gps_sigma_m;
          if (s_.gps_velocity) {
            // Course is over true north: add the meridian convergence (GeographicLib directly).
            int zone = 0;
            bool north = true;
            double x = 0.0, y = 0.0, gamma = 0.0, k = 0.0;
            GeographicLib::UTMUPS::Forward(g.lat_deg, g.lon_deg, zone, north, x, y, gamma, k,
                                           kZone);
            c.fix.has_velocity = true;
            c.fix.speed_mps = std::max(0.0, m.v + speed_noise);
            const double grid_course = 90.0 - c.truth_global.yaw * 180.0 / M_PI;
            c.fix.course_deg =
                std::remainder(grid_course + gamma + course_noise * 180.0 / M_PI, 360.0);
          }
        }
      }
    }
  }

 private:
  double noise(double sigma) { return sigma * normal_(rng_); }

  Scenario s_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  FrameTransform true_frame_{kOriginEasting, kOriginNorthing, kTrueFrameYaw, kZone, true};
  Pose2d truth_;
  double t_ = 0.0;
  int cycle_ = 0;
};

}  // namespace traverse::mapping::synthetic
