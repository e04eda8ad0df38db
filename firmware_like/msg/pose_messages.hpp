// Messages of POSE (DESIGN.md sections 1 and 6; paper section 4): the local pose in the odometry
// frame at 50 Hz, and the global pose in UTM with the local-to-global transform, so that WM2 and
// behaviour generation can move between the two frames. Fixed layout, sizes asserted.
#pragma once

#include <cstdint>

namespace traverse::msg {

struct LocalPose {
  static constexpr std::uint16_t kTypeId = 120;
  static constexpr const char* kTypeName = "LocalPose";
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence = 0;
  double x_m = 0.0;  // odometry frame
  double y_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from x
  double speed_mps = 0.0;
  double yaw_rate_rad_s = 0.0;
  double pitch_rad = 0.0;   // nose up positive
  double roll_rad = 0.0;    // not estimated yet: 0
  double slip_ratio = 0.0;  // (wheel speed - ground speed) / wheel speed, 0 when not slipping
  float sigma_xy_m = 0.0f;  // one standard deviation
  float sigma_yaw_rad = 0.0f;
  std::uint8_t slipping = 0;
  std::uint8_t valid = 0;
  std::uint8_t reserved[6] = {};
};
static_assert(sizeof(LocalPose) == 96);

struct GlobalPose {
  static constexpr std::uint16_t kTypeId = 121;
  static constexpr const char* kTypeName = "GlobalPose";
  std::int64_t stamp_ns = 0;
  std::uint64_t sequence = 0;
  double easting_m = 0.0;
  double northing_m = 0.0;
  double yaw_rad = 0.0;  // counter-clockwise from east
  // global = R(yaw) * local + (x, y): mapping::FrameTransform's fields.
  double transform_x_m = 0.0;
  double transform_y_m = 0.0;
  double transform_yaw_rad = 0.0;
  std::int64_t last_fix_ns = 0;  // stamp of the last GPS fix used (0: none yet)
  float sigma_xy_m = 0.0f;
  float sigma_yaw_rad = 0.0f;
  std::uint32_t fixes_used = 0;
  std::uint32_t fixes_rejected = 0;  // by the innovation gate
  std::uint8_t utm_zone = 0;         // 1..60; 0 before the first fix
  std::uint8_t north = 1;
  std::uint8_t valid = 0;
  std::uint8_t gps_ok = 0;  // a fix arrived within the dropout timeout
  std::uint8_t reserved[4] = {};
};
static_assert(sizeof(GlobalPose) == 96);

}  // namespace traverse::msg
