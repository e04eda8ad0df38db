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
