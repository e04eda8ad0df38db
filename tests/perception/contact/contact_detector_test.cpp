// SPc with known answers: bumper hits give lethal cells at hand-computed positions for a rotated
// pose, infrared ranges give a cell at the range along the sensor's axis, slip and resistance
// (hill / pushing) events switch at their exact thresholds with hysteresis and raise the cells
// under or ahead of the vehicle, and a cycle allocates nothing.
#include "perception/contact/contact_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::perception {
namespace {

ContactParams test_params() {
  ContactParams p;
  p.front_x_m = 0.5;
  p.rear_x_m = -0.5;
  p.width_m = 0.8;
  p.bumper_width_m = 0.6;
  p.cell_size_m = 0.2;
  p.bumper_depth_m = 0.2;
  p.infrared_left = {0.5, 0.2, 0.0, 0.05, 1.5};
  p.infrared_right = {0.5, -0.2, -std::numbers::pi / 2.0, 0.05, 1.5};
  p.infrared_cost = 250;
  p.slip_on_ratio = 0.5;
  p.slip_off_ratio = 0.25;
  p.slip_min_wheel_speed_mps = 0.2;
  p.slip_cost = 150;
  p.current_on_a = 8.0;
  p.current_off_a = 6.0;
  p.resist_on_speed_mps = 0.125;
  p.resist_off_speed_mps = 0.375;
  p.hill_pitch_rad = 0.125;
  p.hill_cost = 100;
  p.push_cost = 200;
  return p;
}

msg::VehicleStatus quiet_status() {
  msg::VehicleStatus s;
  s.stamp_ns = 5'000'000;
  s.range_left_m = 2.0;  // beyond max_range: nothing seen
  s.range_right_m = 2.0;
  return s;
}

std::vector<std::pair<double, double>> sorted_positions(const msg::CostCellBatch& b) {
  std::vector<std::pair<double, double>> out;
  for (int i = 0; i < b.count; ++i)
    out.emplace_back(std::round(b.cells[i].x_m * 1000.0) / 1000.0,
                     std::round(b.cells[i].y_m * 1000.0) / 1000.0);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ContactDetector, NothingHappeningGivesNoCells) {
  ContactDetector detector(test_params());
  const ContactEvents e = detector.update(quiet_status(), msg::LocalPose{});
  EXPECT_EQ(detector.cells().count, 0);
  EXPECT_EQ(detector.cells().source, msg::CostSource::kContact);
  EXPECT_EQ(detector.cells().frame, msg::MapFrame::kLocal);
  EXPECT_EQ(detector.cells().stamp_ns, 5'000'000);
  EXPECT_FALSE(e.bumper_hit || e.infrared_left || e.infrared_right || e.slipping || e.resisting);
}

TEST(ContactDetector, BumperHitGivesLethalCellsAtTheBumperForARotatedPose) {
  ContactDetector detector(test_params());
  msg::LocalPose pose;
  pose.x_m = 10.0;
  pose.y_m = 20.0;
  pose.yaw_rad = std::numbers::pi / 2.0;  // facing +y: (x, y) -> (10 - y, 20 + x)
  msg::VehicleStatus s = quiet_status();
  s.bumper_bits = msg::kBumperFront;
  ContactEvents e = detector.update(s, pose);
  EXPECT_TRUE(e.bumper_hit);
  EXPECT_EQ(e.bumper_bits, msg::kBumperFront);
  // One row at x = 0.6 (0.5 + 0.2 / 2), three cells at y = -0.2, 0, 0.2.
  ASSERT_EQ(detector.cells().count, 3);
  const std::vector<std::pair<double, double>> expected = {{9.8, 20.6}, {10.0, 20.6}, {10.2, 20.6}};
  EXPECT_EQ(sorted_positions(detector.cells()), expected);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(detector.cells().cells[i].cost, kContactLethalCost);

  // Still pressed: the cells again, but not a new hit.
  e = detector.update(s, pose);
  EXPECT_FALSE(e.bumper_hit);
  EXPECT_EQ(detector.cells().count, 3);

  // The left switch only: the left half (y = 0, 0.2), and a hit because the bit is new.
  s.bumper_bits = msg::kBumperLeft;
  e = detector.update(s, pose);
  EXPECT_TRUE(e.bumper_hit);
  const std::vector<std::pair<double, double>> left = {{9.8, 20.6}, {10.0, 20.6}};
  EXPECT_EQ(sorted_positions(detector.cells()), left);

  // Released, then the right switch at another pose (yaw 180: (x, y) -> (-x, -y)).
  s.bumper_bits = 0;
  detector.update(s, pose);
  EXPECT_EQ(detector.cells().count, 0);
  s.bumper_bits = msg::kBumperRight;
  pose = msg::LocalPose{};
  pose.yaw_rad = std::numbers::pi;
  e = detector.update(s, pose);
  EXPECT_TRUE(e.bumper_hit);
  const std::vector<std::pair<double, double>> right = {{-0.6, 0.0}, {-0.6, 0.2}};
  EXPECT_EQ(sorted_positions(detector.cells()), right);
}

TEST(ContactDetector, InfraredRangeGivesACellAtTheRange) {
  ContactDetector detector(test_params());
  msg::LocalPose pose;
  pose.x_m = 1.0;
  pose.y_m = -2.0;
  msg::VehicleStatus s = quiet_status();
  s.range_left_m = 1.0;   // straight ahead of (0.5, 0.2): (1.5, 0.2)
  s.range_right_m = 0.5;  // to the right of (0.5, -0.2): (0.5, -0.7)
  ContactEvents e = detector.update(s, pose);
  EXPECT_TRUE(e.infrared_left);
  EXPECT_TRUE(e.infrared_right);
  ASSERT_EQ(detector.cells().count, 2);
  EXPECT_NEAR(detector.cells().cells[0].x_m, 2.5, 1e-6);
  EXPECT_NEAR(detector.cells().cells[0].y_m, -1.8, 1e-6);
  EXPECT_NEAR(detector.cells().cells[1].x_m, 1.5, 1e-6);
  EXPECT_NEAR(detector.cells().cells[1].y_m, -2.7, 1e-6);
  EXPECT_EQ(detector.cells().cells[0].cost, 250);

  // At max_range and below min_range: nothing; exactly min_range: seen.
  s.range_left_m = 1.5;
  s.range_right_m = 0.04;
  e = detector.update(s, pose);
  EXPECT_FALSE(e.infrared_left || e.infrared_right);
  EXPECT_EQ(detector.cells().count, 0);
  s.range_left_m = 0.05;
  e = detector.update(s, pose);
  EXPECT_TRUE(e.infrared_left);
  EXPECT_EQ(detector.cells().count, 1);
}

TEST(ContactDetector, SlipSwitchesAtItsThresholdsWithHysteresis) {
  ContactDetector detector(test_params());
  msg::VehicleStatus s = quiet_status();
  s.wheel_speed_left_mps = 1.0;
  s.wheel_speed_right_mps = 1.0;
  msg::LocalPose pose;
  struct Step {
    double ground;
    bool slipping;
    bool started;
    bool ended;
  };
  // ratio = (1 - ground) / 1: on at >= 0.5, off at <= 0.25.
  const Step steps[] = {
      {0.625, false, false, false},  // 0.375
      {0.5, true, true, false},      // 0.5: exactly on
      {0.625, true, false, false},   // 0.375: held by hysteresis
      {0.75, false, false, true},    // 0.25: exactly off
      {0.625, false, false, false},  // 0.375: not back on
      {0.375, true, true, false},    // 0.625
  };
  for (const Step& step : steps) {
    pose.speed_mps = step.ground;
    const ContactEvents e = detector.update(s, pose);
    EXPECT_EQ(e.slipping, step.slipping) << step.ground;
    EXPECT_EQ(e.slip_started, step.started) << step.ground;
    EXPECT_EQ(e.slip_ended, step.ended) << step.ground;
    EXPECT_DOUBLE_EQ(e.slip_ratio, 1.0 - step.ground);
  }
  // While slipping: cells under the footprint, 5 along (1 m) x 4 across (0.8 m), at slip_cost.
  ASSERT_EQ(detector.cells().count, 20);
  float min_x = 1e9f, max_x = -1e9f, min_y = 1e9f, max_y = -1e9f;
  for (int i = 0; i < 20; ++i) {
    const msg::CostCell& c = detector.cells().cells[i];
    EXPECT_EQ(c.cost, 150);
    min_x = std::min(min_x, c.x_m);
    max_x = std::max(max_x, c.x_m);
    min_y = std::min(min_y, c.y_m);
    max_y = std::max(max_y, c.y_m);
  }
  EXPECT_NEAR(min_x, -0.4, 1e-6);
  EXPECT_NEAR(max_x, 0.4, 1e-6);
  EXPECT_NEAR(min_y, -0.3, 1e-6);
  EXPECT_NEAR(max_y, 0.3, 1e-6);

  // Wheels too slow to judge: not slipping, whatever the ground speed.
  s.wheel_speed_left_mps = 0.1;
  s.wheel_speed_right_mps = 0.1;
  pose.speed_mps = 0.0;
  const ContactEvents e = detector.update(s, pose);
  EXPECT_FALSE(e.slipping);
  EXPECT_TRUE(e.slip_ended);
  EXPECT_EQ(e.slip_ratio, 0.0);
}

TEST(ContactDetector, ResistanceIsAHillWhenPitchedUpAndPushingOtherwise) {
  ContactDetector detector(test_params());
  msg::VehicleStatus s = quiet_status();
  msg::LocalPose pose;
  struct Step {
    double current;
    double ground;
    double pitch;
    bool resisting;
    bool hill;
  };
  const Step steps[] = {
      {7.5, 0.0, 0.0, false, false},    // current below 8
      {8.0, 0.25, 0.0, false, false},   // moving too fast to start
      {8.0, 0.125, 0.0, true, false},   // exactly on: pushing
      {6.5, 0.25, 0.0, true, false},    // held: current above 6, speed not above 0.375
      {6.5, 0.375, 0.125, true, true},  // exactly the hill pitch: a hill
      {6.0, 0.0, 0.125, false, false},  // current exactly off
      {9.0, 0.0, 0.0, true, false},     // on again
      {9.0, 0.5, 0.0, false, false},    // speed above 0.375: off
  };
  for (const Step& step : steps) {
    s.motor_current_left_a = -step.current;  // either motor, either sign
    s.motor_current_right_a = 1.0;
    pose.speed_mps = step.ground;
    pose.pitch_rad = step.pitch;
    const ContactEvents e = detector.update(s, pose);
    EXPECT_EQ(e.resisting, step.resisting) << step.current << " " << step.ground;
    EXPECT_EQ(e.hill, step.hill) << step.current << " " << step.ground;
    EXPECT_EQ(e.pushing, step.resisting && !step.hill) << step.current << " " << step.ground;
    EXPECT_DOUBLE_EQ(e.motor_current_a, step.current);
  }

  // Pushing: one row ahead of the bumper (x = 0.6), 4 cells across, at push_cost.
  ContactDetector pusher(test_params());
  s.motor_current_left_a = 10.0;
  pose.speed_mps = 0.0;
  pose.pitch_rad = 0.0;
  pusher.update(s, pose);
  ASSERT_EQ(pusher.cells().count, 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(pusher.cells().cells[i].x_m, 0.6, 1e-6);
    EXPECT_NEAR(pusher.cells().cells[i].y_m, -0.3 + 0.2 * i, 1e-6);
    EXPECT_EQ(pusher.cells().cells[i].cost, 200);
  }
  // On a hill: the 20 cells under the footprint at hill_cost instead.
  pose.pitch_rad = 0.2;
  pusher.update(s, pose);
  ASSERT_EQ(pusher.cells().count, 20);
  EXPECT_EQ(pusher.cells().cells[0].cost, 100);
}

TEST(ContactDetector, ParameterChecks) {
  EXPECT_EQ(check_contact_params(test_params()), nullptr);
  EXPECT_EQ(check_contact_params(ContactParams{}), nullptr);
  ContactParams p = test_params();
  p.slip_off_ratio = 0.5;
  EXPECT_STREQ(check_contact_params(p), "slip_off_ratio must be below slip_on_ratio");
  p = test_params();
  p.infrared_right.max_range_m = 0.01;
  EXPECT_STREQ(check_contact_params(p),
               "infrared ranges must satisfy 0 <= min_range_m < max_range_m");
}

TEST(ContactDetector, ACycleAllocatesNothing) {
  ContactDetector detector(test_params());
  msg::VehicleStatus s = quiet_status();
  s.bumper_bits = msg::kBumperFront;
  s.range_left_m = 1.0;
  s.wheel_speed_left_mps = 1.0;
  s.wheel_speed_right_mps = 1.0;
  s.motor_current_right_a = 9.0;
  msg::LocalPose pose;
  pose.yaw_rad = 0.7;
  int cycle = 0;
  int cells = 0;
  const auto allocations = test::allocations_in_steady_state(3, 200, [&] {
    pose.speed_mps = (++cycle % 2 == 0) ? 0.0 : 0.9;
    detector.update(s, pose);
    cells += detector.cells().count;
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(cells, 0);
}

}  // namespace
}  // namespace traverse::perception
