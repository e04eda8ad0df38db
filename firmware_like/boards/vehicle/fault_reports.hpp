// The vehicle image's fault reports (docs/faults.md, docs/vehicle.md): one line when a fault the
// controller detects begins and one when it ends, read from what the nodes publish (BG0's
// vehicle.status flags, POSE's and the two SP1 eyes' module status bytes). Plain class over
// values, so the lines can be tested without the image; nothing allocated (fixed formats, one
// fprintf each).
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>

#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::boards {

// Where the reports read the figures (the nodes' module status layouts).
constexpr std::size_t kPoseGpsAcceptedByte = 4;   // mapping/pose: u32 fixes accepted (or reset to)
constexpr std::size_t kPoseGpsRejectedByte = 8;   // u32 fixes refused by the gate
constexpr std::size_t kPoseImuFramesByte = 20;    // u32 good IMU frames
constexpr std::size_t kPoseImuRejectedByte = 24;  // u32 IMU frames refused by the parser
constexpr std::size_t kPoseImuSkippedByte = 28;   // u32 bytes skipped looking for a frame
constexpr std::size_t kPoseGpsResetsByte = 44;    // u32 resets to the fixes
constexpr std::size_t kSp1FrozenByte = 17;        // perception/sp1: 1 while the image is frozen
constexpr std::size_t kSp1FrozenPairsByte = 20;   // u32 pairs refused as frozen

struct FaultReportInputs {
  const char* can_name = "";
  bool has_vehicle = false;  // vehicle.status seen
  std::uint32_t vehicle_fault_flags = 0;
  const std::uint8_t* pose_status = nullptr;        // POSE's module bytes, null: no POSE here
  std::array<const std::uint8_t*, 2> eye_status{};  // sp1_left, sp1_right; null: no such eye
  std::array<const char*, 2> eye_names{"sp1_left", "sp1_right"};
};

class FaultReports {
 public:
  // Once per main-thread tick: prints what began or ended since the last call.
  void update(const FaultReportInputs& in, std::FILE* out);

  bool bus_off() const { return bus_off_; }
  bool gps_refused() const { return gps_refusing_; }
  bool imu_bad() const { return imu_bad_; }
  bool eye_frozen(std::size_t eye) const { return frozen_[eye]; }

 private:
  void update_gps(const std::uint8_t* pose, std::FILE* out);
  void update_imu(const std::uint8_t* pose, std::FILE* out);

  bool bus_off_ = false;
  bool pose_seen_ = false;
  std::uint32_t gps_accepted_ = 0, gps_rejected_ = 0, gps_resets_ = 0;
  bool gps_refusing_ = false;
  std::uint32_t imu_frames_ = 0, imu_rejected_ = 0, imu_skipped_ = 0;
  bool imu_bad_ = false;
  std::array<bool, 2> frozen_{};
};

}  // namespace traverse::boards
