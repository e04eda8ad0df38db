// The local and global pose estimators on synthetic trajectories with known truth
// (synthetic_run.hpp): odometry drift, GPS noise, their fusion, slip, a GPS dropout, a GPS outlier,
// heading initialisation, the local -> global frame transform, bad input, and zero allocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mapping/pose_estimation/global_pose_estimator.hpp"
#include "mapping/pose_estimation/local_pose_estimator.hpp"
#include "tests/mapping/pose_estimation/synthetic_run.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::mapping {
namespace {

using synthetic::Cycle;
using synthetic::kDt;
using synthetic::Path;
using synthetic::Scenario;
using synthetic::SyntheticRun;

LocalPoseConfig local_config() {
  LocalPoseConfig c;
  c.wheel_track_m = synthetic::kTrack;
  return c;
}

struct Record {
  double t = 0.0;
  Pose2d truth_local, truth_global;
  LocalPose local;
  GlobalPose global;
  FrameTransform transform;
  bool has_fix = false;
  Point2d fix_utm;
  GpsResult gps;
};

double distance(const Pose2d& a, const Pose2d& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
double distance(const Point2d& a, const Pose2d& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}
double yaw_error(double a, double b) {
  return std::fabs(std::remainder(a - b, 2.0 * M_PI));
}

std::vector<Record> run(const Scenario& s, double duration_s,
                        const LocalPoseConfig& lc = local_config(),
                        const GlobalPoseConfig& gc = GlobalPoseConfig{}) {
  SyntheticRun sim(s);
  LocalPoseEstimator local(lc);
  GlobalPoseEstimator global(gc);
  std::vector<Record> out;
  const int cycles = static_cast<int>(std::lround(duration_s / kDt));
  out.reserve(static_cast<std::size_t>(cycles));
  Cycle c;
  for (int i = 0; i < cycles; ++i) {
    sim.next(c);
    Record r;
    EXPECT_EQ(local.step(c.local_input), PoseInputError::kNone);
    r.local = local.pose();
    EXPECT_EQ(global.predict(r.local.pose, kDt), PoseInputError::kNone);
    if (c.has_fix) {
      r.has_fix = true;
      r.fix_utm = c.fix_utm;
      r.gps = global.update_gps(c.fix);
    }
    r.t = c.t;
    r.truth_local = c.truth_local;
    r.truth_global = c.truth_global;
    r.global = global.pose();
    r.transform = global.local_to_global();
    out.push_back(r);
  }
  return out;
}

const Record& at(const std::vector<Record>& records, double t) {
  const auto i = static_cast<std::size_t>(std::lround(t / kDt)) - 1;
  return records.at(std::min(i, records.size() - 1));
}

// ---- local pose ----

TEST(LocalPose, ExactSensorsGiveTheExactPath) {
  // No noise and no bias: what is left is the filter's discretisation, well under a millimetre
  // per minute.
  for (const Path path : {Path::kStraight, Path::kCircle, Path::kFigureEight}) {
    Scenario s;
    s.path = path;
    s.gps = false;
    s.wheel_noise_mps = s.gyro_noise_rad_s = s.gyro_bias_rad_s = s.accel_noise_mps2 = 0.0;
    const auto records = run(s, 60.0);
    double worst = 0.0;
    for (const Record& r : records)
      worst = std::max(worst, distance(r.local.pose, r.truth_local));
    EXPECT_LT(worst, 2e-3) << static_cast<int>(path);
    EXPECT_LT(yaw_error(records.back().local.pose.yaw, records.back().truth_local.yaw), 1e-4);
    EXPECT_FALSE(records.back().local.slipping);
  }
}

TEST(LocalPose, OdometryDriftIsBounded) {
  // Encoders and gyro only, with noise and a 0.001 rad/s gyro bias: after 60 s (about 59 m) the
  // position error stays under 3 % of the distance and the heading under 0.08 rad.
  for (const Path path : {Path::kStraight, Path::kCircle, Path::kFigureEight}) {
    Scenario s;
    s.path = path;
    s.gps = false;
    const auto records = run(s, 60.0);
    double travelled = 0.0;
    for (std::size_t i = 1; i < records.size(); ++i)
      travelled += distance(records[i].truth_local, records[i - 1].truth_local);
    const Record& last = records.back();
    const double error = distance(last.local.pose, last.truth_local);
    EXPECT_NEAR(travelled, 59.0, 0.1);
    EXPECT_LT(error, 0.03 * travelled) << static_cast<int>(path);
    EXPECT_LT(yaw_error(last.local.pose.yaw, last.truth_local.yaw), 0.08);
    // The filter knows it drifts: its uncertainty grew from the start's.
    EXPECT_GT(last.local.sigma_xy_m, 10.0 * records.front().local.sigma_xy_m);
    EXPECT_NEAR(last.local.speed_mps, 1.0, 0.05);
  }
}

TEST(LocalPose, SlipIsFlaggedAndTheGyroKeepsTheHeading) {
  // From 20 s to 25 s on a straight line the left wheel turns 1.6 and the right 1.2 times faster
  // than the ground: the encoders say a 0.8 rad/s turn at 1.4 m/s, the gyro says straight on.
  Scenario s;
  s.path = Path::kStraight;
  s.gps = false;
  s.slip_start_s = 20.0;
  s.slip_end_s = 25.0;
  const auto records = run(s, 30.0);
  const int detect = local_config().slip.detect_cycles;
  int first_flag = -1, last_flag = -1;
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (records[i].local.slipping) {
      if (first_flag < 0)
        first_flag = static_cast<int>(i);
      last_flag = static_cast<int>(i);
    }
  }
  const int slip_start = static_cast<int>(std::lround(20.0 / kDt)) - 1;
  const int slip_end = static_cast<int>(std::lround(25.0 / kDt)) - 1;
  ASSERT_GE(first_flag, 0);
  EXPECT_GE(first_flag, slip_start);           // no false alarm before
  EXPECT_LE(first_flag, slip_start + detect);  // flagged within detect_cycles (+1)
  EXPECT_LE(last_flag, slip_end + local_config().slip.clear_cycles + 1);  // and cleared after
  EXPECT_GE(last_flag, slip_end - 1);
  // Slip ratio, worked by hand: left (1.6 - 1) / 1.6 = 0.375 is the worse wheel.
  EXPECT_NEAR(at(records, 22.0).local.slip_ratio, 0.375, 0.03);
  EXPECT_NEAR(at(records, 15.0).local.slip_ratio, 0.0, 0.05);

  const Record& end_of_slip = at(records, 25.0);
  EXPECT_LT(yaw_error(end_of_slip.local.pose.yaw, end_of_slip.truth_local.yaw), 0.05);
  EXPECT_LT(distance(end_of_slip.local.pose, end_of_slip.truth_local), 0.5);

  // The same run without slip handling (thresholds never reached): the gyro is fused anyway, but
  // the encoders' false turn pulls the heading about five times further off (0.13 against 0.02
  // rad here), and the position seven times (2.0 m against 0.27 m).
  LocalPoseConfig blind = local_config();
  blind.slip.yaw_rate_threshold_rad_s = 9.0;
  blind.slip.speed_threshold_mps = 9.0;
  const auto naive = run(s, 30.0, blind);
  const Record& naive_end = at(naive, 25.0);
  EXPECT_FALSE(naive_end.local.slipping);
  EXPECT_GT(yaw_error(naive_end.local.pose.yaw, naive_end.truth_local.yaw),
            3.0 * yaw_error(end_of_slip.local.pose.yaw, end_of_slip.truth_local.yaw));
  EXPECT_GT(distance(naive_end.local.pose, naive_end.truth_local),
            4.0 * distance(end_of_slip.local.pose, end_of_slip.truth_local));
}

TEST(LocalPose, WheelsSpinningOnABankNeverMakeItFasterThanTheWheels) {
  // The vehicle has slid nose-up into a ditch and sits on its far bank, 25 degrees up: the wheels
  // spin at 1.3 m/s, the ground does not move, and the accelerometer reads gravity's pull along
  // the body, g sin(25 deg) = 4.1 m/s^2. Integrated, that was a speed of 40 m/s after 10 s (a
  // local pose running away at 20 m/s in closed loop); slip only ever makes the ground slower than
  // the wheels, so bound_slip_speed keeps the estimate within them.
  LocalPoseConfig bounded = local_config();
  bounded.bound_slip_speed = true;
  LocalPoseEstimator local(bounded);
  LocalPoseInput in;
  in.has_wheels = in.has_gyro = in.has_accel = true;
  in.left_mps = in.right_mps = 1.0;
  for (int i = 0; i < 250; ++i)  // 5 s of ordinary driving first
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
  const Pose2d start = local.pose().pose;
  in.left_mps = in.right_mps = 1.3;
  in.accel_forward_mps2 = 9.81 * std::sin(25.0 * M_PI / 180.0);
  double fastest = 0.0;
  bool slipped = false;
  for (int i = 0; i < 500; ++i) {
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
    fastest = std::max(fastest, local.pose().speed_mps);
    slipped = slipped || local.pose().slipping;
  }
  EXPECT_TRUE(slipped);
  EXPECT_LE(fastest, 1.3 + 0.05);
  EXPECT_LE(distance(local.pose().pose, start), 1.3 * 10.0 + 0.5);
}

TEST(LocalPose, StalledAgainstAHedgeThePoseStandsStill) {
  // Closed loop, trap course: the vehicle pushes into a hedge (the body stops in 0.1 s, the wheels
  // still turn: slip), then stalls against it, wheels at 0, for 4 s, while the accelerometer reads
  // its bias and a degree of nose-down pitch, -0.15 m/s^2. Integrated, that sent the local pose
  // backwards at 0.6 m/s (and the slip it caused never cleared): the bumps were then mapped
  // metres from the hedge. Held within the wheels' speed, the estimate stands still.
  const auto moved_while_stalled = [](bool bound) {
    LocalPoseConfig config = local_config();
    config.bound_slip_speed = bound;
    LocalPoseEstimator local(config);
    LocalPoseInput in;
    in.has_wheels = in.has_gyro = in.has_accel = true;
    in.left_mps = in.right_mps = 0.74;
    for (int i = 0; i < 250; ++i)
      EXPECT_EQ(local.step(in), PoseInputError::kNone);
    in.accel_forward_mps2 = -7.4;  // the body stops in 0.1 s, the wheels do not
    for (int i = 0; i < 5; ++i)
      EXPECT_EQ(local.step(in), PoseInputError::kNone);
    EXPECT_TRUE(local.pose().slipping);
    in.left_mps = in.right_mps = 0.0;
    in.accel_forward_mps2 = -0.15;
    const Pose2d stalled = local.pose().pose;
    for (int i = 0; i < 200; ++i)
      EXPECT_EQ(local.step(in), PoseInputError::kNone);
    return distance(local.pose().pose, stalled);
  };
  EXPECT_LT(moved_while_stalled(true), 0.05);
  EXPECT_GT(moved_while_stalled(false), 0.5);  // what the bound prevents
}

// A second at rest, then to `speed` on level ground at 1 m/s^2, wheels and accelerometer
// agreeing, then a second at that speed: a clean start for the tests below.
void drive_off(LocalPoseEstimator& local, LocalPoseInput& in, double speed) {
  in.has_wheels = in.has_gyro = in.has_accel = in.has_attitude = true;
  in.accel_up_mps2 = 9.81;
  in.pitch_gyro_rad_s = 0.0;
  in.left_mps = in.right_mps = in.accel_forward_mps2 = 0.0;
  for (int i = 0; i < 50; ++i)
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
  const int ramp = static_cast<int>(std::lround(speed / kDt));
  for (int i = 1; i <= ramp + 50; ++i) {
    in.left_mps = in.right_mps = std::min(speed, i * kDt);
    in.accel_forward_mps2 = i <= ramp ? 1.0 : 0.0;
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
    ASSERT_FALSE(local.pose().slipping) << i;
  }
}

// Pitches the vehicle nose up to `pitch` over `seconds` at constant speed (gyro and gravity).
void pitch_up(LocalPoseEstimator& local, LocalPoseInput& in, double pitch, double seconds) {
  const int cycles = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 1; i <= cycles; ++i) {
    const double p = pitch * i / cycles;
    in.pitch_gyro_rad_s = -pitch / seconds;  // nose up is a negative rate about +y (left)
    in.accel_forward_mps2 = 9.81 * std::sin(p);
    in.accel_up_mps2 = 9.81 * std::cos(p);
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
  }
  in.pitch_gyro_rad_s = 0.0;
}

TEST(LocalPose, ClimbingAHillIsNotSlip) {
  // 1 m/s onto and up a steady 10 degree slope: the accelerometer reads gravity's pull along the
  // body, g sin(10 deg) = 1.7 m/s^2, which integrated (without the pitch) soon differs from the
  // wheels by more than the slip threshold; the gyro and the gravity vector give the pitch.
  const double slope = 10.0 * M_PI / 180.0;
  bool slipped[2] = {false, false};
  double pitch[2] = {0.0, 0.0};
  for (int blind = 0; blind < 2; ++blind) {
    LocalPoseConfig config = local_config();
    config.gravity_compensation = blind == 0;  // blind: the forward accelerometer as it reads
    LocalPoseEstimator local(config);
    LocalPoseInput in;
    drive_off(local, in, 1.0);
    pitch_up(local, in, slope, 1.0);
    for (int i = 0; i < 1000; ++i) {  // 20 s
      ASSERT_EQ(local.step(in), PoseInputError::kNone);
      slipped[blind] = slipped[blind] || local.pose().slipping;
    }
    pitch[blind] = local.pose().pitch_rad;
    if (blind == 0) {
      EXPECT_NEAR(local.pose().speed_mps, 1.0, 0.02);
    }
  }
  EXPECT_FALSE(slipped[0]);
  EXPECT_NEAR(pitch[0], slope, 0.01);
  EXPECT_TRUE(slipped[1]);
}

TEST(LocalPose, StuckOnADitchBankTheGroundSpeedIsNearZero) {
  // Driving at 1 m/s, the vehicle noses up 25 degrees into a ditch's far bank in 0.5 s and stops
  // there while the wheels spin up to 1.3 m/s. With the pitch known the accelerometer says the
  // vehicle stopped: slip is flagged and the estimate follows the ground, not the wheels.
  LocalPoseConfig config = local_config();
  config.gravity_compensation = config.bound_slip_speed = true;
  LocalPoseEstimator local(config);
  LocalPoseInput in;
  drive_off(local, in, 1.0);
  const double bank = 25.0 * M_PI / 180.0;
  for (int i = 1; i <= 25; ++i) {  // 0.5 s: pitching up, slowing at 2 m/s^2, wheels speeding up
    const double pitch = bank * i / 25.0;
    in.pitch_gyro_rad_s = -bank / 0.5;
    in.accel_forward_mps2 = -2.0 + 9.81 * std::sin(pitch);
    in.accel_up_mps2 = 9.81 * std::cos(pitch);
    in.left_mps = in.right_mps = 1.0 + 0.3 * i / 25.0;
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
  }
  in.pitch_gyro_rad_s = 0.0;
  in.accel_forward_mps2 = 9.81 * std::sin(bank);
  in.accel_up_mps2 = 9.81 * std::cos(bank);
  const Pose2d stuck_at = local.pose().pose;
  bool slipped = false;
  for (int i = 0; i < 250; ++i) {  // 5 s stuck, within max_slip_cycles
    ASSERT_EQ(local.step(in), PoseInputError::kNone);
    slipped = slipped || local.pose().slipping;
  }
  EXPECT_TRUE(slipped);
  EXPECT_NEAR(local.pose().pitch_rad, bank, 0.02);
  EXPECT_LT(std::fabs(local.pose().speed_mps), 0.2);
  EXPECT_LT(distance(local.pose().pose, stuck_at), 1.0);  // the wheels alone: 6.5 m
}

TEST(LocalPose, BadInputIsRefusedAndChangesNothing) {
  LocalPoseEstimator local(local_config());
  LocalPoseInput in;
  in.has_wheels = true;
  in.left_mps = in.right_mps = 1.0;
  ASSERT_EQ(local.step(in), PoseInputError::kNone);
  const LocalPoseEstimator::State before = local.state();
  LocalPoseInput bad = in;
  bad.left_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(local.step(bad), PoseInputError::kNotFinite);
  bad = in;
  bad.has_gyro = true;
  bad.yaw_rate_rad_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(local.step(bad), PoseInputError::kNotFinite);
  bad = in;
  bad.dt_s = 0.5;
  EXPECT_EQ(local.step(bad), PoseInputError::kBadDt);
  bad.dt_s = 0.0;
  EXPECT_EQ(local.step(bad), PoseInputError::kBadDt);
  bad.dt_s = -0.02;
  EXPECT_EQ(local.step(bad), PoseInputError::kBadDt);
  EXPECT_EQ(local.state(), before);
}

TEST(LocalPose, WheelSpeedsFromTicks) {
  double left = 0.0, right = 0.0;
  // 2000 ticks per metre, 40 and -20 ticks in 20 ms: 1 m/s and -0.5 m/s.
  wheel_speeds_from_ticks(40, -20, 0.02, 2000.0, left, right);
  EXPECT_DOUBLE_EQ(left, 1.0);
  EXPECT_DOUBLE_EQ(right, -0.5);
}

// ---- global pose ----

TEST(GlobalPose, FusionBeatsGpsAloneAndOdometryAlone) {
  // 120 s on the figure-eight with a 0.002 rad/s gyro bias: odometry drifts, GPS is noisy (1 m per
  // axis, about 1.41 m RMS), the fused estimate is better than both.
  Scenario s;
  s.path = Path::kFigureEight;
  s.gyro_bias_rad_s = 0.002;
  const auto records = run(s, 120.0);
  SyntheticRun reference(s);
  const FrameTransform truth_frame = reference.true_frame();
  double gps_sq = 0.0, fused_sq = 0.0, fused_max = 0.0;
  int n = 0;
  for (const Record& r : records) {
    if (!r.has_fix || r.t < 10.0)
      continue;
    ASSERT_EQ(r.global.state, GlobalState::kTracking);
    const double e = distance(r.global.pose, r.truth_global);
    gps_sq += std::pow(distance(r.fix_utm, r.truth_global), 2);
    fused_sq += e * e;
    fused_max = std::max(fused_max, e);
    ++n;
  }
  ASSERT_GT(n, 500);
  const double gps_rms = std::sqrt(gps_sq / n), fused_rms = std::sqrt(fused_sq / n);
  EXPECT_NEAR(gps_rms, std::sqrt(2.0), 0.15);  // the generator's noise, as stated
  EXPECT_LT(fused_rms, 0.25 * gps_rms);
  EXPECT_LT(fused_max, 1.0);
  const Record& last = records.back();
  const double odometry_error = distance(truth_frame.to_global(last.local.pose), last.truth_global);
  EXPECT_GT(odometry_error, 2.0);
  EXPECT_LT(distance(last.global.pose, last.truth_global), 0.5 * odometry_error);
  EXPECT_LT(yaw_error(last.global.pose.yaw, last.truth_global.yaw), 0.05);
  EXPECT_EQ(last.global.utm_zone, synthetic::kZone);
  EXPECT_TRUE(last.global.north);
  EXPECT_GT(last.global.fixes_accepted, 590u);
}

TEST(GlobalPose, DropoutIsRiddenOutOnOdometry) {
  Scenario s;
  s.path = Path::kFigureEight;
  s.dropout_start_s = 40.0;
  s.dropout_end_s = 60.0;
  const auto records = run(s, 80.0);
  const Record& before = at(records, 39.9);
  const Record& end = at(records, 59.9);
  const Record& after = at(records, 70.0);
  EXPECT_EQ(end.global.fixes_accepted, before.global.fixes_accepted);  // nothing came
  EXPECT_NEAR(end.global.seconds_since_fix, 20.0, 0.25);
  EXPECT_GT(end.global.sigma_xy_m, 2.0 * before.global.sigma_xy_m);  // uncertainty grew
  EXPECT_EQ(end.global.state, GlobalState::kTracking);
  const double end_error = distance(end.global.pose, end.truth_global);
  EXPECT_LT(end_error, 1.0);
  EXPECT_LT(end_error, 3.0 * end.global.sigma_xy_m);  // and the filter's own bound held
  // Recovered: GPS accepted again (the grown covariance lets it pass the gate), error small.
  EXPECT_GT(after.global.fixes_accepted, end.global.fixes_accepted + 45);
  EXPECT_LT(after.global.seconds_since_fix, 0.25);
  EXPECT_LT(distance(after.global.pose, after.truth_global), 0.6);
  EXPECT_LT(after.global.sigma_xy_m, end.global.sigma_xy_m);
}

TEST(GlobalPose, FiftyMetreOutlierIsRejectedAndCounted) {
  Scenario clean;
  clean.path = Path::kFigureEight;
  Scenario outlier = clean;
  outlier.outlier_s = 30.0;
  Scenario missing = clean;  // the same run with the fix at 30 s never received
  missing.dropout_start_s = 29.99;
  missing.dropout_end_s = 30.01;
  const auto base = run(clean, 60.0);
  const auto records = run(outlier, 60.0);
  const auto without = run(missing, 60.0);
  const Record& hit = at(records, 30.0);
  ASSERT_TRUE(hit.has_fix);
  ASSERT_FALSE(at(without, 30.0).has_fix);
  EXPECT_EQ(hit.gps.outcome, GpsOutcome::kRejectedGate);
  EXPECT_GT(hit.gps.mahalanobis_sq, 100.0);
  EXPECT_EQ(hit.global.fixes_rejected, at(base, 30.0).global.fixes_rejected + 1);
  EXPECT_EQ(records.back().global.fixes_rejected, base.back().global.fixes_rejected + 1);
  EXPECT_LE(base.back().global.fixes_rejected, 2u);  // few false alarms at 99.9 %
  // Rejected means ignored: from then on the run is the one where the fix never came.
  for (double t : {30.0, 45.0, 60.0}) {
    EXPECT_NEAR(at(records, t).global.pose.x, at(without, t).global.pose.x, 1e-9) << t;
    EXPECT_NEAR(at(records, t).global.pose.y, at(without, t).global.pose.y, 1e-9) << t;
  }
  EXPECT_LT(distance(hit.global.pose, hit.truth_global), 1.0);
}

TEST(GlobalPose, PersistentDisagreementResetsThePosition) {
  // A 50 m jump that stays (say a wrong relocalisation earlier): after max_consecutive_rejections
  // fixes GPS wins.
  Scenario s;
  s.path = Path::kStraight;
  SyntheticRun sim(s);
  LocalPoseEstimator local(local_config());
  GlobalPoseConfig gc;
  GlobalPoseEstimator global(gc);
  Cycle c;
  int rejected = 0;
  bool reset = false;
  for (int i = 0; i < 3000 && !reset; ++i) {
    sim.next(c);
    local.step(c.local_input);
    global.predict(local.pose().pose, kDt);
    if (!c.has_fix)
      continue;
    if (c.t > 20.0) {
      Geodetic g;
      ASSERT_EQ(utm_to_geodetic({synthetic::kZone, true, c.fix_utm.x + 50.0, c.fix_utm.y}, g),
                UtmError::kNone);
      c.fix.lat_deg = g.lat_deg;
      c.fix.lon_deg = g.lon_deg;
    }
    const GpsResult r = global.update_gps(c.fix);
    if (c.t > 20.0) {
      if (r.outcome == GpsOutcome::kRejectedGate)
        ++rejected;
      reset = r.outcome == GpsOutcome::kReset;
    }
  }
  ASSERT_TRUE(reset);
  EXPECT_EQ(rejected, gc.max_consecutive_rejections - 1);
  EXPECT_LT(distance(global.pose().pose, Pose2d{c.truth_global.x + 50.0, c.truth_global.y, 0.0}),
            4.0);
}

TEST(GlobalPose, HeadingFromCourseOrFromTravel) {
  // With GPS course: tracking as soon as the speed reaches heading_min_speed_mps (0.5 m/s at 1 s).
  Scenario s;
  s.path = Path::kFigureEight;
  const auto with_course = run(s, 30.0);
  EXPECT_EQ(at(with_course, 0.6).global.state, GlobalState::kPositionOnly);
  EXPECT_EQ(at(with_course, 1.4).global.state, GlobalState::kTracking);
  // Without velocity: after heading_init_distance_m (5 m: 1 m of ramp, then 4 s at 1 m/s).
  s.gps_velocity = false;
  const auto from_travel = run(s, 30.0);
  EXPECT_EQ(at(from_travel, 5.4).global.state, GlobalState::kPositionOnly);
  EXPECT_EQ(at(from_travel, 6.6).global.state, GlobalState::kTracking);
  EXPECT_EQ(at(from_travel, 5.4).transform.utm_zone, 0);  // no transform without a heading
  for (const auto* records : {&with_course, &from_travel}) {
    const Record& last = records->back();
    EXPECT_LT(yaw_error(last.global.pose.yaw, last.truth_global.yaw), 0.06);
    EXPECT_LT(distance(last.global.pose, last.truth_global), 1.0);
  }
}

TEST(GlobalPose, CompassStartsTrackingAtRestAndIsIgnoredOnceTracking) {
  // The vehicle stands still: GPS gives a position, only a magnetometer can give the heading.
  Scenario s;
  s.path = Path::kStraight;
  SyntheticRun sim(s);
  LocalPoseEstimator local(local_config());
  GlobalPoseEstimator global{GlobalPoseConfig{}};
  EXPECT_FALSE(global.update_compass(0.7));  // no position yet: nothing to start from
  Cycle c;
  while (!c.has_fix) {
    sim.next(c);
    local.step(c.local_input);
    global.predict(local.pose().pose, kDt);
  }
  global.update_gps(c.fix);
  ASSERT_EQ(global.pose().state, GlobalState::kPositionOnly);
  EXPECT_FALSE(global.update_compass(std::nan("")));
  ASSERT_TRUE(global.update_compass(0.7));
  EXPECT_EQ(global.pose().state, GlobalState::kTracking);
  EXPECT_NEAR(global.pose().pose.yaw, 0.7, 1e-12);
  EXPECT_NEAR(distance(global.pose().pose, Pose2d{c.fix_utm.x, c.fix_utm.y, 0.0}), 0.0, 1e-3);
  EXPECT_NEAR(std::sqrt(global.covariance()(2, 2)), GlobalPoseConfig{}.compass_sigma_rad, 1e-9);
  // Tracking: the compass (disturbed by the motors) no longer moves the estimate.
  EXPECT_FALSE(global.update_compass(-1.0));
  EXPECT_NEAR(global.pose().pose.yaw, 0.7, 1e-12);
}

TEST(GlobalPose, FrameTransformMapsLocalPosesOntoTheGlobalEstimate) {
  Scenario s;
  s.path = Path::kFigureEight;
  s.dropout_start_s = 30.0;
  s.dropout_end_s = 40.0;
  const auto records = run(s, 60.0);
  int checked = 0;
  for (const Record& r : records) {
    if (r.global.state != GlobalState::kTracking)
      continue;
    // Exactly consistent, between fixes and after them.
    const Pose2d mapped = r.transform.to_global(r.local.pose);
    ASSERT_LT(distance(mapped, r.global.pose), 1e-6) << r.t;
    ASSERT_LT(yaw_error(mapped.yaw, r.global.pose.yaw), 1e-9) << r.t;
    // A waypoint 10 m ahead in the local map lands near where it truly is.
    const Point2d ahead_local{r.local.pose.x + 10.0 * std::cos(r.local.pose.yaw),
                              r.local.pose.y + 10.0 * std::sin(r.local.pose.yaw)};
    const Point2d ahead_global = r.transform.to_global(ahead_local);
    const Pose2d truth_ahead{r.truth_global.x + 10.0 * std::cos(r.truth_global.yaw),
                             r.truth_global.y + 10.0 * std::sin(r.truth_global.yaw), 0.0};
    if (r.t > 10.0) {
      EXPECT_LT(distance(ahead_global, truth_ahead), 1.6) << r.t;
      // And back again.
      const Point2d back = r.transform.to_local(ahead_global);
      EXPECT_NEAR(back.x, ahead_local.x, 1e-6);
      EXPECT_NEAR(back.y, ahead_local.y, 1e-6);
    }
    ++checked;
  }
  EXPECT_GT(checked, 2900);
  EXPECT_EQ(records.back().transform.utm_zone, synthetic::kZone);
  EXPECT_NEAR(records.back().transform.yaw, synthetic::kTrueFrameYaw, 0.08);
}

TEST(GlobalPose, BadFixesAreIgnored) {
  GlobalPoseEstimator global{GlobalPoseConfig{}};
  ASSERT_EQ(global.predict({}, kDt), PoseInputError::kNone);
  GpsFix fix;
  fix.lat_deg = std::numeric_limits<double>::quiet_NaN();
  GpsResult r = global.update_gps(fix);
  EXPECT_EQ(r.outcome, GpsOutcome::kBadFix);
  EXPECT_EQ(r.utm_error, UtmError::kNotFinite);
  fix.lat_deg = 85.0;
  r = global.update_gps(fix);
  EXPECT_EQ(r.outcome, GpsOutcome::kBadFix);
  EXPECT_EQ(r.utm_error, UtmError::kLatitudeOutOfRange);
  EXPECT_EQ(global.pose().state, GlobalState::kNoFix);
  EXPECT_EQ(global.pose().utm_zone, 0);
  EXPECT_EQ(global.predict({std::numeric_limits<double>::infinity(), 0.0, 0.0}, kDt),
            PoseInputError::kNotFinite);
  EXPECT_EQ(global.predict({}, -1.0), PoseInputError::kBadDt);
  // A fixed zone refuses fixes far outside it.
  GlobalPoseConfig fixed;
  fixed.utm_zone = 31;
  GlobalPoseEstimator in_zone(fixed);
  fix = GpsFix{};
  fix.lat_deg = 45.0;
  fix.lon_deg = 20.0;
  EXPECT_EQ(in_zone.update_gps(fix).utm_error, UtmError::kLongitudeOutOfRange);
  fix.lon_deg = 6.5;  // just over the edge into zone 32: still zone 31's grid
  EXPECT_EQ(in_zone.update_gps(fix).outcome, GpsOutcome::kInitialising);
  EXPECT_EQ(in_zone.pose().utm_zone, 31);
  EXPECT_GT(in_zone.pose().pose.x, 700'000.0);
}

// ---- zero allocations ----

TEST(PoseEstimators, EveryCycleIsAllocationFree) {
  // Slip, a dropout and an outlier in one run, so every branch runs inside the guard.
  Scenario s;
  s.path = Path::kFigureEight;
  s.slip_start_s = 12.0;
  s.slip_end_s = 16.0;
  s.dropout_start_s = 20.0;
  s.dropout_end_s = 30.0;
  s.outlier_s = 35.0;
  SyntheticRun sim(s);
  LocalPoseEstimator local(local_config());
  GlobalPoseEstimator global{GlobalPoseConfig{}};
  Cycle c;
  bool slipped = false;
  int accepted = 0, rejected = 0;
  const auto allocations = test::allocations_in_steady_state(100, 2000, [&] {
    sim.next(c);
    local.step(c.local_input);
    const LocalPose lp = local.pose();
    slipped = slipped || lp.slipping;
    global.predict(lp.pose, kDt);
    if (c.has_fix) {
      const GpsOutcome o = global.update_gps(c.fix).outcome;
      accepted += o == GpsOutcome::kAccepted;
      rejected += o == GpsOutcome::kRejectedGate;
    }
    GpsFix bad;
    bad.lat_deg = 91.0;
    global.update_gps(bad);
    (void)global.local_to_global().to_global(lp.pose);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(slipped);
  EXPECT_GT(accepted, 100);
  EXPECT_GE(rejected, 1);
}

}  // namespace
}  // namespace traverse::mapping
