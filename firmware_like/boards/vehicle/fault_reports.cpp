#include "firmware_like/boards/vehicle/fault_reports.hpp"

#include "firmware_like/msg/module_status_layouts.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"

namespace traverse::boards {

namespace {

using msg::status_u32;
namespace pose_at = msg::pose_status;
namespace sp1_at = msg::sp1_status;

}  // namespace

void FaultReports::update_gps(const std::uint8_t* pose, std::FILE* out) {
  const std::uint32_t accepted = status_u32(pose, pose_at::kGpsAccepted);
  const std::uint32_t rejected = status_u32(pose, pose_at::kGpsRejectedGate);
  const std::uint32_t resets = status_u32(pose, pose_at::kGpsResets);
  if (resets > gps_resets_) {
    // After max_consecutive_rejections POSE takes itself to be wrong (docs/pose.md).
    std::fprintf(out,
                 "gps: POSE reset to the fixes after refusing them in a row (resets %u, %u "
                 "refused in all)\n",
                 resets, rejected);
    gps_refusing_ = false;
  } else if (rejected > gps_rejected_ && !gps_refusing_) {
    std::fprintf(out,
                 "gps: POSE refuses fixes: %u rejected so far (further from its prediction than "
                 "the gate allows: a jump?)\n",
                 rejected);
    gps_refusing_ = true;
  } else if (gps_refusing_ && accepted > gps_accepted_ && rejected == gps_rejected_) {
    std::fprintf(out, "gps: POSE accepts fixes again (%u rejected in all)\n", rejected);
    gps_refusing_ = false;
  }
  gps_accepted_ = accepted;
  gps_rejected_ = rejected;
  gps_resets_ = resets;
}

void FaultReports::update_imu(const std::uint8_t* pose, std::FILE* out) {
  const std::uint32_t frames = status_u32(pose, pose_at::kImuFrames);
  const std::uint32_t rejected = status_u32(pose, pose_at::kImuRejected);
  const std::uint32_t skipped = status_u32(pose, pose_at::kImuSkippedBytes);
  // Bad: refused frames or garbage (random bytes mostly fail the sync, so they are skipped
  // bytes, not refused frames) and not one good frame since the last tick (the IMU sends at
  // 100 Hz, a tick is 100 ms); a stray bad frame among good ones is only counted.
  const bool refused = rejected > imu_rejected_ || skipped > imu_skipped_;
  if (!imu_bad_ && refused && frames == imu_frames_) {
    std::fprintf(out,
                 "imu: bad frames %u, garbage bytes %u (refused by the frame parser; POSE runs on "
                 "the encoders)\n",
                 rejected, skipped);
    imu_bad_ = true;
  } else if (imu_bad_ && frames > imu_frames_ && !refused) {
    std::fprintf(out, "imu: good frames again (%u bad frames, %u garbage bytes in all)\n", rejected,
                 skipped);
    imu_bad_ = false;
  }
  imu_frames_ = frames;
  imu_rejected_ = rejected;
  imu_skipped_ = skipped;
}

void FaultReports::update(const FaultReportInputs& in, std::FILE* out) {
  const bool bus_off = in.has_vehicle && (in.vehicle_fault_flags & msg::kFaultBusOff) != 0;
  if (bus_off != bus_off_)
    std::fprintf(out,
                 bus_off ? "can: BUS-OFF (%s): the CAN controller is off the bus; wheels held at "
                           "zero until it restarts\n"
                         : "can: bus-off ended (%s): restarted, drive-base status again\n",
                 in.can_name);
  bus_off_ = bus_off;

  if (in.pose_status != nullptr) {
    if (pose_seen_) {
      update_gps(in.pose_status, out);
      update_imu(in.pose_status, out);
    } else {
      // The counts so far are where the reports start from.
      pose_seen_ = true;
      gps_accepted_ = status_u32(in.pose_status, pose_at::kGpsAccepted);
      gps_rejected_ = status_u32(in.pose_status, pose_at::kGpsRejectedGate);
      gps_resets_ = status_u32(in.pose_status, pose_at::kGpsResets);
      imu_frames_ = status_u32(in.pose_status, pose_at::kImuFrames);
      imu_rejected_ = status_u32(in.pose_status, pose_at::kImuRejected);
      imu_skipped_ = status_u32(in.pose_status, pose_at::kImuSkippedBytes);
    }
  }

  for (std::size_t eye = 0; eye < frozen_.size(); ++eye) {
    const std::uint8_t* status = in.eye_status[eye];
    const bool frozen = status != nullptr && status[sp1_at::kFrozen] != 0;
    if (frozen && !frozen_[eye])
      std::fprintf(out,
                   "%s camera: FROZEN (the same pixels although the vehicle moved): its points "
                   "are not placed\n",
                   in.eye_names[eye]);
    else if (!frozen && frozen_[eye] && status != nullptr)
      std::fprintf(out, "%s camera: no longer frozen (%u frozen pairs refused in all)\n",
                   in.eye_names[eye], status_u32(status, sp1_at::kFrozenPairs));
    frozen_[eye] = frozen;
  }
  std::fflush(out);
}

}  // namespace traverse::boards
