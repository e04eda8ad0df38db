// Messages of POSE (DESIGN.md sections 1 and 6; paper section 4): the local pose in the odometry
// frame at 50 Hz, the global pose in UTM with the local-to-global transform, so that WM2 and
// behaviour generation can move between the two frames, and the history of the last local poses,
// so that SP1 places a frame's cells with the pose at the frame's exposure time rather than the
// newest one (docs/pose.md "Pose history"). Fixed layout, sizes asserted.
#pragma once

#include <cstdint>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/field_info.hpp"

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

template <>
struct MessageFields<LocalPose> {
  static constexpr const char* kName = LocalPose::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(LocalPose, stamp_ns, "ns", "time of the estimate"),
      TRAVERSE_MSG_FIELD(LocalPose, sequence, "", "increments with every estimate"),
      TRAVERSE_MSG_FIELD(LocalPose, x_m, "m", "position in the odometry frame"),
      TRAVERSE_MSG_FIELD(LocalPose, y_m, "m", "position in the odometry frame"),
      TRAVERSE_MSG_FIELD(LocalPose, yaw_rad, "rad", "heading, counter-clockwise from x"),
      TRAVERSE_MSG_FIELD(LocalPose, speed_mps, "m/s", "forward speed"),
      TRAVERSE_MSG_FIELD(LocalPose, yaw_rate_rad_s, "rad/s",
                         "turn rate, counter-clockwise positive"),
      TRAVERSE_MSG_FIELD(LocalPose, pitch_rad, "rad", "pitch, nose up positive"),
      TRAVERSE_MSG_FIELD(LocalPose, roll_rad, "rad", "roll, not estimated yet: 0"),
      TRAVERSE_MSG_FIELD(LocalPose, slip_ratio, "",
                         "(wheel speed - ground speed) / wheel speed, 0 when not slipping"),
      TRAVERSE_MSG_FIELD(LocalPose, sigma_xy_m, "m", "one standard deviation of the position"),
      TRAVERSE_MSG_FIELD(LocalPose, sigma_yaw_rad, "rad", "one standard deviation of the heading"),
      TRAVERSE_MSG_FIELD(LocalPose, slipping, "", "1 while the wheels slip"),
      TRAVERSE_MSG_FIELD(LocalPose, valid, "", "1 once the estimate is usable"),
      TRAVERSE_MSG_FIELD(LocalPose, reserved, "", "zero"),
  };
};
static_assert(layout_complete<LocalPose>());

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

template <>
struct MessageFields<GlobalPose> {
  static constexpr const char* kName = GlobalPose::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(GlobalPose, stamp_ns, "ns", "time of the estimate"),
      TRAVERSE_MSG_FIELD(GlobalPose, sequence, "", "increments with every estimate"),
      TRAVERSE_MSG_FIELD(GlobalPose, easting_m, "m", "UTM easting"),
      TRAVERSE_MSG_FIELD(GlobalPose, northing_m, "m", "UTM northing"),
      TRAVERSE_MSG_FIELD(GlobalPose, yaw_rad, "rad", "heading, counter-clockwise from east"),
      TRAVERSE_MSG_FIELD(GlobalPose, transform_x_m, "m",
                         "local-to-global translation x: global = R(yaw) * local + (x, y)"),
      TRAVERSE_MSG_FIELD(GlobalPose, transform_y_m, "m", "local-to-global translation y"),
      TRAVERSE_MSG_FIELD(GlobalPose, transform_yaw_rad, "rad", "local-to-global rotation"),
      TRAVERSE_MSG_FIELD(GlobalPose, last_fix_ns, "ns",
                         "stamp of the last GPS fix used, 0 before the first"),
      TRAVERSE_MSG_FIELD(GlobalPose, sigma_xy_m, "m", "one standard deviation of the position"),
      TRAVERSE_MSG_FIELD(GlobalPose, sigma_yaw_rad, "rad", "one standard deviation of the heading"),
      TRAVERSE_MSG_FIELD(GlobalPose, fixes_used, "count", "GPS fixes accepted"),
      TRAVERSE_MSG_FIELD(GlobalPose, fixes_rejected, "count",
                         "GPS fixes refused by the innovation gate"),
      TRAVERSE_MSG_FIELD(GlobalPose, utm_zone, "", "UTM zone 1..60, 0 before the first fix"),
      TRAVERSE_MSG_FIELD(GlobalPose, north, "", "1 northern hemisphere, 0 southern"),
      TRAVERSE_MSG_FIELD(GlobalPose, valid, "", "1 once the estimate is usable"),
      TRAVERSE_MSG_FIELD(GlobalPose, gps_ok, "",
                         "1 while a fix arrived within the dropout timeout"),
      TRAVERSE_MSG_FIELD(GlobalPose, reserved, "", "zero"),
  };
};
static_assert(layout_complete<GlobalPose>());

// The last kPoseHistoryLength valid local poses, oldest first, newest last (samples[count - 1]),
// written by POSE every cycle it has a valid pose. One message is one consistent history, so a
// reader needs no ring of its own.
struct PoseHistory {
  static constexpr std::uint16_t kTypeId = 122;
  static constexpr const char* kTypeName = "PoseHistory";
  std::int64_t stamp_ns = 0;  // of the newest sample
  std::uint64_t sequence = 0;
  std::uint32_t count = 0;  // samples in use, 0..kPoseHistoryLength
  std::uint32_t reserved = 0;
  LocalPose samples[kPoseHistoryLength];
};
static_assert(sizeof(PoseHistory) == 24 + 96 * kPoseHistoryLength);

template <>
struct MessageFields<PoseHistory> {
  static constexpr const char* kName = PoseHistory::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(PoseHistory, stamp_ns, "ns", "stamp of the newest sample"),
      TRAVERSE_MSG_FIELD(PoseHistory, sequence, "", "increments with every history written"),
      TRAVERSE_MSG_FIELD(PoseHistory, count, "count", "samples in use"),
      TRAVERSE_MSG_FIELD(PoseHistory, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(PoseHistory, samples, "",
                         "the last valid local poses, oldest first, samples[count - 1] newest"),
  };
};
static_assert(layout_complete<PoseHistory>());

}  // namespace traverse::msg
