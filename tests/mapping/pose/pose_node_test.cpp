// PoseNode in lockstep (paper section 4; DESIGN.md sections 1, 3, 5 and 6): a straight drive whose
// truth is known in UTM, with the GPS receiver's NMEA (drivers/serial's writer, positions from
// mapping/pose/utm) and the IMU's frames (drivers/imu's encoder) arriving over socketpairs and the
// encoders in VehicleStatus on a channel. LocalPose and GlobalPose track the truth within stated
// bounds; garbage between sentences and frames is counted and ignored; a GPS silence clears gps_ok
// after the timeout while the global pose rides on odometry; on a slope the published pitch is the
// slope's; a cycle allocates nothing.
#include "mapping/pose/pose_node.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>

#include "drivers/imu/imu_frame.hpp"
#include "drivers/serial/nmea.hpp"
#include "drivers/serial/nmea_writer.hpp"
#include "firmware_like/rcs/wire.hpp"
#include "mapping/pose_estimation/utm.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::mapping {
namespace {

constexpr rcs::Nanos kStep = 20 * rcs::kNanosPerMilli;  // 50 Hz
constexpr int kGpsEvery = 10;                           // 5 Hz receiver
constexpr int kZone = 18;
constexpr double kStartEast = 308430.0;
constexpr double kStartNorth = 4333960.0;
constexpr double kHeading = 0.6;  // grid yaw of the drive, counter-clockwise from east
constexpr double kSpeed = 1.0;
constexpr double kAccel = 0.5;  // from rest to kSpeed in the first 2 s
constexpr double kTicksPerMetre = 2000.0;
// 2024-06-01 00:00:00 UTC.
constexpr std::int64_t kDateMs = 19875LL * 86400000LL;

struct Pair {
  int ours = -1;
  int peer = -1;
};

Pair make_pair_nonblocking() {
  int fds[2] = {-1, -1};
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
  for (int fd : fds)
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return {fds[0], fds[1]};
}

class PoseLockstep : public ::testing::Test {
 protected:
  void SetUp() override {
    PoseNodeConfig config;
    config.pose.global.utm_zone = kZone;
    config.pose.local.ticks_per_metre = kTicksPerMetre;
    config.gps_timeout_s = 1.0;
    node_ = std::make_unique<PoseNode>(config);
    imu_ = make_pair_nonblocking();
    gps_ = make_pair_nonblocking();
    node_->set_ports(imu_.ours, gps_.ours);
    node_->bind(status_.reader(), local_.writer(), global_.writer());
    node_->bind_history(history_.writer());
    node_->bind_command(commands_.reader());
    commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    local_reader_ = local_.reader();
    global_reader_ = global_.reader();
  }
  void TearDown() override {
    for (int fd : {imu_.ours, imu_.peer, gps_.ours, gps_.peer})
      ::close(fd);
  }

  // Truth: from rest at kAccel up to kSpeed, then straight on at kSpeed.
  static double distance_at(double t) {
    const double ramp = kSpeed / kAccel;
    return t < ramp ? 0.5 * kAccel * t * t : 0.5 * kSpeed * ramp + kSpeed * (t - ramp);
  }
  static double speed_at(double t) { return t < kSpeed / kAccel ? kAccel * t : kSpeed; }
  double distance() const { return distance_at(rcs::to_seconds(now_ - start_)); }
  double speed() const { return speed_at(rcs::to_seconds(now_ - start_)); }
  double truth_east() const { return kStartEast + distance() * std::cos(kHeading); }
  double truth_north() const { return kStartNorth + distance() * std::sin(kHeading); }

  void write_all(int fd, const void* data, std::size_t n) {
    ASSERT_EQ(::write(fd, data, n), static_cast<ssize_t>(n));
  }

  // The sensors for the cycle at now_, then the node's cycle.
  void cycle() {
    msg::VehicleStatus status;
    status.stamp_ns = now_;
    const auto ticks = static_cast<std::int32_t>(std::lround(distance() * kTicksPerMetre));
    // The drive base's counters wrap like unsigned 32-bit counts.
    const auto counted = static_cast<std::int32_t>(static_cast<std::uint32_t>(ticks) +
                                                   static_cast<std::uint32_t>(encoder_offset_));
    status.encoder_left = counted;
    status.encoder_right = counted;
    status.wheel_speed_left_mps = status.wheel_speed_right_mps = speed();
    status_.writer().write(status);

    drivers::imu::ImuSample sample;
    sample.sequence = static_cast<std::uint16_t>(cycle_);
    sample.timestamp_us = static_cast<std::uint32_t>(cycle_ * 20000);
    const float forward = speed() < kSpeed ? static_cast<float>(kAccel) : 0.0f;
    // On a slope the accelerometer also reads gravity's pull along the body.
    sample.accel_m_s2 = {forward + static_cast<float>(9.81 * std::sin(slope_rad_)), 0.0f,
                         static_cast<float>(9.81 * std::cos(slope_rad_))};
    sample.temperature_c = 25.0f;
    std::array<std::byte, drivers::imu::kImuMaxFrameSize> frame{};
    const std::size_t n = drivers::imu::encode_imu_frame(sample, frame);
    ASSERT_GT(n, 0u);
    if (garbage_ && cycle_ % 7 == 3) {
      const std::uint8_t junk[] = {0xA5, 0x13, 0x00, 0xFF, 0xA5, 0x5A, 0x02, 0x77};
      write_all(imu_.peer, junk, sizeof(junk));
    }
    write_all(imu_.peer, frame.data(), n);

    if (gps_on_ && cycle_ % kGpsEvery == 0)
      write_fix();

    node_->run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
  }

  void write_fix() {
    Geodetic g;
    ASSERT_EQ(
        utm_to_geodetic(UtmPoint{kZone, true, truth_east(), truth_north() + jump_north_m_, 0.0}, g),
        UtmError::kNone);
    UtmPoint back;
    ASSERT_EQ(geodetic_to_utm_in_zone(g, kZone, true, back), UtmError::kNone);
    drivers::gps::NmeaFixData fix;
    fix.time_ms = kDateMs + (now_ - start_) / rcs::kNanosPerMilli + 36000000;
    fix.lat_deg = g.lat_deg;
    fix.lon_deg = g.lon_deg;
    fix.quality = 1;
    fix.sats = 9;
    fix.hdop = 0.9;
    fix.pdop = 1.5;
    fix.vdop = 1.2;
    fix.speed_mps = speed();
    // True course = grid azimuth + meridian convergence.
    const double grid_azimuth_deg = 90.0 - kHeading * 180.0 / M_PI;
    fix.course_deg = std::fmod(grid_azimuth_deg + back.convergence_deg + 360.0, 360.0);
    std::array<char, 1024> out{};
    const std::size_t n = drivers::gps::encode_nmea_cycle(fix, out);
    ASSERT_GT(n, 0u);
    if (garbage_) {
      const char junk[] = "\x01\x02noise$GPGGA,12,broken*7F\r\n\xff\xfe";
      write_all(gps_.peer, junk, sizeof(junk) - 1);
    }
    write_all(gps_.peer, out.data(), n);
  }

  void run_for(double seconds) {
    const rcs::Nanos end = now_ + static_cast<rcs::Nanos>(seconds * 1e9);
    while (now_ < end)
      cycle();
  }

  // The pose published by the last cycle, against the truth at that cycle.
  void expect_tracks(double local_bound_m, double global_bound_m, double yaw_bound_rad) {
    msg::LocalPose l;
    msg::GlobalPose g;
    ASSERT_TRUE(local_reader_.read(l).is_new());
    ASSERT_TRUE(global_reader_.read(g).is_new());
    const double d = distance_at(rcs::to_seconds(l.stamp_ns - start_));
    EXPECT_EQ(l.valid, 1);
    EXPECT_NEAR(l.x_m, d, local_bound_m);
    EXPECT_NEAR(l.y_m, 0.0, local_bound_m);
    EXPECT_NEAR(l.yaw_rad, 0.0, yaw_bound_rad);
    EXPECT_NEAR(l.speed_mps, speed_at(rcs::to_seconds(l.stamp_ns - start_)), 0.05);
    ASSERT_EQ(g.valid, 1);
    EXPECT_EQ(g.utm_zone, kZone);
    const double te = kStartEast + d * std::cos(kHeading),
                 tn = kStartNorth + d * std::sin(kHeading);
    EXPECT_NEAR(g.easting_m, te, global_bound_m);
    EXPECT_NEAR(g.northing_m, tn, global_bound_m);
    EXPECT_NEAR(std::remainder(g.yaw_rad - kHeading, 2 * M_PI), 0.0, yaw_bound_rad);
    // The transform takes the local pose to the global one.
    const FrameTransform t{g.transform_x_m, g.transform_y_m, g.transform_yaw_rad, g.utm_zone, true};
    const Point2d p = t.to_global(Point2d{l.x_m, l.y_m});
    EXPECT_NEAR(p.x, g.easting_m, 1e-6);
    EXPECT_NEAR(p.y, g.northing_m, 1e-6);
    last_local_ = l;
    last_global_ = g;
  }

  std::unique_ptr<PoseNode> node_;
  Pair imu_, gps_;
  test::LocalChannel<rcs::NodeCommand> commands_;
  test::LocalChannel<msg::VehicleStatus> status_;
  test::LocalChannel<msg::LocalPose> local_;
  test::LocalChannel<msg::GlobalPose> global_;
  test::LocalChannel<msg::PoseHistory> history_;
  rcs::ChannelReader<msg::LocalPose> local_reader_;
  rcs::ChannelReader<msg::GlobalPose> global_reader_;
  msg::LocalPose last_local_;
  msg::GlobalPose last_global_;
  rcs::Nanos start_ = 10 * rcs::kNanosPerSecond;
  rcs::Nanos now_ = start_;
  std::uint64_t cycle_ = 0;
  std::int32_t encoder_offset_ = 0;
  bool gps_on_ = true;
  bool garbage_ = false;
  double jump_north_m_ = 0.0;  // the fixes moved north of the truth (the sim's gps-jump)
  double slope_rad_ = 0.0;     // nose-up grade of the whole drive
};

TEST_F(PoseLockstep, StraightDriveTracksTruth) {
  run_for(1.0);
  EXPECT_GT(node_->counters().gps_accepted, 0u);
  run_for(29.0);
  // Exact encoders and gyro: odometry within 5 cm over 30 m; a noiseless GPS with a fix that is
  // up to one receiver cycle old (0.2 m at 1 m/s) keeps the global pose within 0.5 m.
  expect_tracks(0.05, 0.5, 0.03);
  EXPECT_EQ(last_global_.gps_ok, 1);
  EXPECT_EQ(node_->counters().imu_samples, 1500u);
  EXPECT_GE(node_->counters().gps_fixes, 145u);
  EXPECT_EQ(node_->nmea_counters().rejected_total(), 0u);
  EXPECT_EQ(node_->imu_parser().rejected_total(), 0u);
  EXPECT_EQ(node_->counters().local_input_errors, 0u);
  EXPECT_GT(last_global_.fixes_used, 100u);
}

// BG1 tells a hill from a slip by the published pitch: without it every climb's motor current
// read as slipping (the open_field hill raised SLIPPING in every run).
TEST_F(PoseLockstep, PublishedPitchIsTheSlopes) {
  slope_rad_ = 0.1;  // 5.7 degrees, inside the estimator's gravity gate
  run_for(10.0);
  expect_tracks(0.05, 0.5, 0.03);
  EXPECT_NEAR(last_local_.pitch_rad, slope_rad_, 0.01);
}

TEST_F(PoseLockstep, EncoderWrapIsNotAJump) {
  encoder_offset_ = 0x7fffffff - 1000;  // wraps after 1000 ticks (0.5 m)
  run_for(5.0);
  expect_tracks(0.05, 0.5, 0.03);
}

TEST_F(PoseLockstep, GarbageIsCountedAndIgnored) {
  garbage_ = true;
  run_for(30.0);
  expect_tracks(0.05, 0.5, 0.03);
  EXPECT_GT(node_->nmea_counters().rejected_total(), 100u);
  EXPECT_GT(node_->nmea_counters().garbage_bytes, 0u);
  EXPECT_GT(node_->imu_parser().skipped_bytes() + node_->imu_parser().rejected_total(), 0u);
  EXPECT_EQ(node_->counters().imu_samples, 1500u);  // every real frame still found
  EXPECT_GE(node_->counters().gps_fixes, 145u);
  EXPECT_EQ(node_->counters().gps_bad, 0u);
}

TEST_F(PoseLockstep, GpsSilenceClearsGpsOkAndGlobalRidesOnOdometry) {
  run_for(10.0);
  expect_tracks(0.05, 0.5, 0.03);
  gps_on_ = false;
  // The last fix came at 9.8 s; the last cycle of run_for(0.7) is at 10.68 s, within the 1 s
  // timeout; the last of the next 0.3 s is at 10.98 s, beyond it.
  run_for(0.7);
  expect_tracks(0.05, 0.5, 0.03);
  EXPECT_EQ(last_global_.gps_ok, 1);
  run_for(0.3);
  expect_tracks(0.05, 0.6, 0.03);
  EXPECT_EQ(last_global_.gps_ok, 0);
  const std::int64_t last_fix = last_global_.last_fix_ns;
  const std::uint64_t accepted = node_->counters().gps_accepted;
  run_for(10.0);  // 10 m on odometry alone (exact here), so the global pose keeps its offset
  expect_tracks(0.05, 0.6, 0.03);
  EXPECT_EQ(last_global_.gps_ok, 0);
  EXPECT_EQ(last_global_.last_fix_ns, last_fix);
  EXPECT_EQ(node_->counters().gps_accepted, accepted);
  gps_on_ = true;
  run_for(1.0);
  expect_tracks(0.05, 0.5, 0.03);
  EXPECT_EQ(last_global_.gps_ok, 1);
}

// A GPS jump of 20 m (docs/faults.md): the gate refuses the moved fixes and counts them; after
// max_consecutive_rejections (25, 5 s at 5 Hz) POSE resets to them, and counts the reset; when
// the jump ends the same happens back. Both counts are in the module status (bytes 8 and 44),
// where the vehicle image reads them to report the refusals and resets.
TEST_F(PoseLockstep, AJumpOfTheFixesIsRefusedCountedThenResetToAndCounted) {
  const auto status_u32 = [&](std::size_t offset) {
    std::uint32_t v = 0;
    std::memcpy(&v, node_->last_status().module + offset, sizeof v);
    return v;
  };
  run_for(10.0);
  const std::uint64_t rejected_before = node_->counters().gps_rejected_gate;
  EXPECT_EQ(node_->counters().gps_resets, 0u);
  jump_north_m_ = 20.0;
  run_for(4.0);
  EXPECT_GE(node_->counters().gps_rejected_gate - rejected_before, 19u);
  EXPECT_EQ(node_->counters().gps_resets, 0u);
  expect_tracks(0.05, 0.6, 0.03);  // still on the truth: the jump is refused
  run_for(2.0);
  EXPECT_EQ(node_->counters().gps_resets, 1u);
  EXPECT_EQ(status_u32(44), 1u);
  EXPECT_EQ(status_u32(8), node_->counters().gps_rejected_gate);
  jump_north_m_ = 0.0;
  run_for(6.0);
  EXPECT_EQ(node_->counters().gps_resets, 2u);
  expect_tracks(0.05, 0.6, 0.03);  // back on the truth
}

TEST_F(PoseLockstep, NoGpsYetMeansGlobalInvalid) {
  gps_on_ = false;
  run_for(2.0);
  msg::GlobalPose g;
  ASSERT_TRUE(global_reader_.read(g).is_new());
  EXPECT_EQ(g.valid, 0);
  EXPECT_EQ(g.gps_ok, 0);
  msg::LocalPose l;
  ASSERT_TRUE(local_reader_.read(l).is_new());
  EXPECT_EQ(l.valid, 1);
  EXPECT_NEAR(l.x_m, distance_at(2.0 - 0.02), 0.05);
}

TEST_F(PoseLockstep, ClosedPortIsCountedAndTheNodeGoesOn) {
  run_for(3.0);
  ::close(gps_.peer);  // the receiver's cable pulled: end of file on every read
  gps_.peer = -1;
  gps_on_ = false;
  run_for(3.0);
  EXPECT_GE(node_->counters().port_closed, 140u);
  EXPECT_EQ(node_->counters().read_errors, 0u);
  expect_tracks(0.05, 0.6, 0.03);
  EXPECT_EQ(last_global_.gps_ok, 0);
  const rcs::NodeStatus& status = node_->last_status();
  EXPECT_EQ(status.state, rcs::NodeState::kExec);
  EXPECT_GE(rcs::load_le32(reinterpret_cast<const std::byte*>(status.module + 36)), 140u);
  EXPECT_EQ(rcs::load_le32(reinterpret_cast<const std::byte*>(status.module + 20)), 300u);
  EXPECT_EQ(status.module[40], 0);
}

// SP1 places frames with the pose at their exposure time from this history: the last 32 valid
// poses, oldest first, each exactly the LocalPose published in its cycle.
TEST_F(PoseLockstep, HistoryHoldsTheLastValidPosesOldestFirst) {
  rcs::ChannelReader<msg::PoseHistory> reader = history_.reader();
  auto history = std::make_unique<msg::PoseHistory>();
  cycle();
  ASSERT_TRUE(reader.read(*history).is_new());
  ASSERT_EQ(history->count, 1u);
  EXPECT_EQ(history->samples[0].stamp_ns, start_);
  EXPECT_EQ(history->stamp_ns, start_);
  run_for(1.0);  // 51 cycles in all: the history is full and has dropped the first 19
  ASSERT_TRUE(reader.read(*history).is_new());
  ASSERT_EQ(history->count, msg::kPoseHistoryLength);
  const rcs::Nanos newest = start_ + 50 * kStep;
  EXPECT_EQ(history->stamp_ns, newest);
  for (std::size_t i = 0; i < msg::kPoseHistoryLength; ++i) {
    const msg::LocalPose& p = history->samples[i];
    EXPECT_EQ(p.stamp_ns, newest - static_cast<rcs::Nanos>(msg::kPoseHistoryLength - 1 - i) * kStep)
        << i;
    EXPECT_EQ(p.valid, 1);
    if (i > 0) {
      EXPECT_EQ(p.sequence, history->samples[i - 1].sequence + 1);
    }
  }
  msg::LocalPose latest;
  ASSERT_TRUE(local_reader_.read(latest).is_new());
  EXPECT_EQ(std::memcmp(&latest, &history->samples[msg::kPoseHistoryLength - 1], sizeof latest), 0);
  // Driving forward along x: the history's x grows with the truth.
  EXPECT_NEAR(history->samples[0].x_m, distance_at(rcs::to_seconds(19 * kStep)), 0.01);
  EXPECT_NEAR(latest.x_m, distance_at(rcs::to_seconds(50 * kStep)), 0.01);
}

TEST_F(PoseLockstep, SteadyStateCycleAllocatesNothing) {
  ASSERT_TRUE(traverse::test::allocation_counting_active());  // so a zero below means something
  garbage_ = true;
  run_for(2.0);
  EXPECT_EQ(traverse::test::allocations_in_steady_state(10, 500, [&] { cycle(); }), 0u);
  expect_tracks(0.05, 0.5, 0.03);
}

}  // namespace
}  // namespace traverse::mapping
