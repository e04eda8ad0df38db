// The vehicle image's fault reports (docs/faults.md): each fault the nodes publish is said once
// when it begins and once when it ends, with its counts: bus-off from BG0's flag, POSE refusing
// and resetting to GPS fixes, the IMU parser refusing every frame, an SP1 eye frozen.
#include "firmware_like/boards/vehicle/fault_reports.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "firmware_like/msg/module_status_layouts.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"

namespace traverse::boards {
namespace {

namespace pose_at = msg::pose_status;
namespace sp1_at = msg::sp1_status;

class Reports : public ::testing::Test {
 protected:
  // Runs one update and returns what it printed.
  std::string update() {
    char* text = nullptr;
    std::size_t size = 0;
    std::FILE* out = ::open_memstream(&text, &size);
    in_.pose_status = pose_;
    in_.eye_status = {left_, right_};
    reports_.update(in_, out);
    std::fclose(out);
    std::string s(text, size);
    std::free(text);
    return s;
  }
  void put(std::uint8_t (&bytes)[rcs::kModuleStatusBytes], std::size_t offset, std::uint32_t v) {
    msg::put_status_u32(bytes, offset, v);
  }

  FaultReports reports_;
  FaultReportInputs in_;
  std::uint8_t pose_[rcs::kModuleStatusBytes] = {};
  std::uint8_t left_[rcs::kModuleStatusBytes] = {};
  std::uint8_t right_[rcs::kModuleStatusBytes] = {};
};

TEST_F(Reports, BusOffIsNamedOnceAndItsEndToo) {
  in_.can_name = "unix:/run/can";
  in_.has_vehicle = true;
  EXPECT_EQ(update(), "");
  in_.vehicle_fault_flags = msg::kFaultBusOff | msg::kFaultNoStatus;
  EXPECT_EQ(update().rfind("can: BUS-OFF (unix:/run/can)", 0), 0u);
  EXPECT_TRUE(reports_.bus_off());
  EXPECT_EQ(update(), "");
  in_.vehicle_fault_flags = msg::kFaultNoStatus;  // silence alone is not bus-off
  EXPECT_EQ(update().rfind("can: bus-off ended", 0), 0u);
  EXPECT_FALSE(reports_.bus_off());
}

TEST_F(Reports, GpsRefusalsAndResetsAreSaidWithCounts) {
  put(pose_, pose_at::kGpsAccepted, 100);
  put(pose_, pose_at::kGpsRejectedGate, 1);  // an old refusal before the reports began
  EXPECT_EQ(update(), "");
  put(pose_, pose_at::kGpsAccepted, 101);
  EXPECT_EQ(update(), "");
  put(pose_, pose_at::kGpsRejectedGate, 2);
  EXPECT_EQ(update(),
            "gps: POSE refuses fixes: 2 rejected so far (further from its prediction than the "
            "gate allows: a jump?)\n");
  put(pose_, pose_at::kGpsRejectedGate, 26);
  EXPECT_EQ(update(), "");  // said once while it goes on
  EXPECT_TRUE(reports_.gps_refused());
  put(pose_, pose_at::kGpsResets, 1);
  put(pose_, pose_at::kGpsAccepted, 102);
  EXPECT_EQ(update(),
            "gps: POSE reset to the fixes after refusing them in a row (resets 1, 26 refused in "
            "all)\n");
  EXPECT_FALSE(reports_.gps_refused());
  put(pose_, pose_at::kGpsRejectedGate, 27);
  EXPECT_NE(update().find("27 rejected so far"), std::string::npos);
  put(pose_, pose_at::kGpsAccepted, 103);
  EXPECT_EQ(update(), "gps: POSE accepts fixes again (27 rejected in all)\n");
}

TEST_F(Reports, ImuBadOnlyWhileNoGoodFrameComes) {
  put(pose_, pose_at::kImuFrames, 500);
  EXPECT_EQ(update(), "");
  put(pose_, pose_at::kImuFrames, 510);
  put(pose_, pose_at::kImuRejected, 1);  // one bad frame among good ones: counted only
  EXPECT_EQ(update(), "");
  put(pose_, pose_at::kImuSkippedBytes, 300);  // garbage, not one good frame
  EXPECT_EQ(update(),
            "imu: bad frames 1, garbage bytes 300 (refused by the frame parser; POSE runs on the "
            "encoders)\n");
  EXPECT_TRUE(reports_.imu_bad());
  put(pose_, pose_at::kImuRejected, 2);
  put(pose_, pose_at::kImuSkippedBytes, 600);
  EXPECT_EQ(update(), "");
  put(pose_, pose_at::kImuFrames, 511);  // a good frame, but garbage still comes
  put(pose_, pose_at::kImuSkippedBytes, 900);
  EXPECT_EQ(update(), "");
  put(pose_, pose_at::kImuFrames, 520);
  EXPECT_EQ(update(), "imu: good frames again (2 bad frames, 900 garbage bytes in all)\n");
  EXPECT_FALSE(reports_.imu_bad());
}

TEST_F(Reports, AFrozenEyeIsNamed) {
  EXPECT_EQ(update(), "");
  left_[sp1_at::kFrozen] = 1;
  EXPECT_EQ(update(),
            "sp1_left camera: FROZEN (the same pixels although the vehicle moved): its points are "
            "not placed\n");
  EXPECT_TRUE(reports_.eye_frozen(0));
  EXPECT_FALSE(reports_.eye_frozen(1));
  left_[sp1_at::kFrozen] = 0;
  put(left_, sp1_at::kFrozenPairs, 30);
  EXPECT_EQ(update(), "sp1_left camera: no longer frozen (30 frozen pairs refused in all)\n");
}

}  // namespace
}  // namespace traverse::boards
