// The simulated GPS and IMU through the drivers' own parsers (DESIGN.md sections 5 and 8): NMEA
// back to lat/lon and then to world x/y within the configured noise, IMU frames back to the true
// rates and specific force, bit-for-bit repeatability, no allocation per step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <span>
#include <vector>

#include "drivers/imu/imu_frame.hpp"
#include "drivers/serial/nmea.hpp"
#include "sim/sensors/gps_sensor.hpp"
#include "sim/sensors/imu_sensor.hpp"
#include "sim/world/world_builder.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::sim {
namespace {

const UtmPoint kOrigin{18, true, 308000.0, 4333500.0};
constexpr std::int64_t kUtcStart = 1'780'000'000'000;  // 2026-05-28
// Half the NMEA resolution of 1e-5 arc minutes of latitude (1.85 cm), plus rounding slack.
constexpr double kNmeaResolution = 0.011;

std::vector<drivers::gps::GpsFix> parse_all(std::span<const char> bytes) {
  drivers::gps::NmeaParser parser;
  std::vector<drivers::gps::GpsFix> fixes;
  parser.feed(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                    bytes.size()),
      [](drivers::gps::NmeaEvent event, const drivers::gps::NmeaParser& p) {
        EXPECT_EQ(event, drivers::gps::NmeaEvent::kAccepted) << p.sentence();
      },
      [&](const drivers::gps::GpsFix& fix) { fixes.push_back(fix); });
  parser.finish();
  if (parser.fix_ready())
    fixes.push_back(parser.fix());
  return fixes;
}

TEST(GpsSensor, NoiseFreeFixConvertsBackToWorldXY) {
  GpsSpec spec;
  spec.noise_m = 0.0;
  spec.bias_m = 0.0;
  spec.altitude_noise_m = 0.0;
  const GeoFrame frame(kOrigin);
  GpsSensor gps;
  gps.configure(spec, frame, kUtcStart);
  VehicleState truth;
  truth.x = 12.3;
  truth.y = -4.5;
  truth.z = 1.25;
  truth.speed_mps = 1.0;
  truth.yaw = 0.0;  // east
  std::vector<char> bytes(kGpsCycleBytes);
  const std::size_t n = gps.step(0.0, truth, bytes);
  ASSERT_GT(n, 0u);
  EXPECT_EQ(gps.step(0.1, truth, bytes), 0u);  // not due before 0.2 s
  const auto fixes = parse_all(std::span<const char>(bytes.data(), n));
  ASSERT_EQ(fixes.size(), 1u);
  const drivers::gps::GpsFix& fix = fixes[0];
  ASSERT_TRUE(fix.has_position);
  double x = 0.0;
  double y = 0.0;
  frame.lat_lon_to_local(fix.lat_deg, fix.lon_deg, x, y);
  EXPECT_NEAR(x, 12.3, kNmeaResolution);
  EXPECT_NEAR(y, -4.5, kNmeaResolution);
  EXPECT_NEAR(fix.alt_msl_m, 1.25, 0.051);
  EXPECT_EQ(fix.time_ms, kUtcStart);
  EXPECT_EQ(fix.quality, 1);
  EXPECT_EQ(fix.sats, 9);
  EXPECT_EQ(fix.mode, 3);
  EXPECT_NEAR(fix.speed_mps, 1.0, 0.03);
  EXPECT_NEAR(fix.course_deg, 90.0, 0.11);
}

TEST(GpsSensor, FixesFollowTheTruthWithinTheConfiguredNoise) {
  WorldSpec world_spec;
  world_spec.x_min = -40.0;
  world_spec.y_min = -40.0;
  world_spec.width = 80.0;
  world_spec.depth = 80.0;
  world_spec.roughness_m = 0.0;
  world_spec.hill_amplitude_m = 0.0;
  World world;
  build_world(world_spec, world);
  VehicleModel vehicle;
  vehicle.reset(VehicleParams{}, world, -30.0, -20.0, 0.3);
  vehicle.set_wheel_command(1.0, 0.95);

  GpsSpec spec;  // 0.3 m white, 1 m bias with 60 s correlation, 5 Hz
  const GeoFrame frame(kOrigin);
  GpsSensor gps;
  gps.configure(spec, frame, kUtcStart);
  std::vector<char> buffer(kGpsCycleBytes);
  std::vector<char> stream;
  std::vector<std::array<double, 4>> expected;  // truth x, y, error x, error y
  for (int i = 0; i < 4000; ++i) {              // 40 s
    const double t = i * 0.01;
    const std::size_t n = gps.step(t, vehicle.state(), buffer);
    if (n > 0) {
      stream.insert(stream.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
      expected.push_back({vehicle.state().x, vehicle.state().y, gps.error_x(), gps.error_y()});
    }
    vehicle.step(0.01);
  }
  ASSERT_EQ(expected.size(), 200u);
  const auto fixes = parse_all(stream);
  ASSERT_EQ(fixes.size(), 200u);
  double sum_sq = 0.0;
  double max_jump = 0.0;
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    ASSERT_TRUE(fixes[k].has_position);
    EXPECT_EQ(fixes[k].time_ms, kUtcStart + static_cast<std::int64_t>(k) * 200);
    double x = 0.0;
    double y = 0.0;
    frame.lat_lon_to_local(fixes[k].lat_deg, fixes[k].lon_deg, x, y);
    // Exactly truth + the sensor's error, to the NMEA resolution...
    EXPECT_NEAR(x, expected[k][0] + expected[k][2], kNmeaResolution);
    EXPECT_NEAR(y, expected[k][1] + expected[k][3], kNmeaResolution);
    // ...and that error is within 5 sigma of white noise plus bias (sqrt(0.3^2 + 1^2) = 1.04).
    EXPECT_LT(std::hypot(x - expected[k][0], y - expected[k][1]), 5.0 * 1.04 * std::sqrt(2.0));
    sum_sq += expected[k][2] * expected[k][2] + expected[k][3] * expected[k][3];
    if (k > 0)
      max_jump = std::max(max_jump, std::abs(expected[k][2] - expected[k - 1][2]));
  }
  // RMS per axis near sqrt(0.3^2 + 1^2); the bias wanders, so the sample is loose.
  const double rms = std::sqrt(sum_sq / (2.0 * static_cast<double>(fixes.size())));
  EXPECT_GT(rms, 0.2);
  EXPECT_LT(rms, 2.5);
  // The bias moves slowly: a step between fixes is white noise (0.3 * sqrt 2) plus ~0.08 m.
  EXPECT_LT(max_jump, 2.0);
}

TEST(GpsSensor, DropoutSendsNoFix) {
  GpsSpec spec;
  spec.dropout_start_s = 1.0;
  spec.dropout_length_s = 0.6;
  GpsSensor gps;
  gps.configure(spec, GeoFrame(kOrigin), kUtcStart);
  VehicleState truth;
  std::vector<char> buffer(kGpsCycleBytes);
  std::vector<char> stream;
  for (int i = 0; i < 300; ++i) {
    const std::size_t n = gps.step(i * 0.01, truth, buffer);
    stream.insert(stream.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
  }
  const auto fixes = parse_all(stream);
  ASSERT_EQ(fixes.size(), 15u);
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    const bool out = k >= 5 && k <= 7;  // cycles at 1.0, 1.2 and 1.4 s
    EXPECT_EQ(fixes[k].has_position, !out) << k;
    EXPECT_EQ(fixes[k].quality, out ? 0 : 1) << k;
  }
}

TEST(GpsSensor, SameSeedSameBytes) {
  auto run = [](std::uint32_t seed) {
    GpsSpec spec;
    spec.seed = seed;
    GpsSensor gps;
    gps.configure(spec, GeoFrame(kOrigin), kUtcStart);
    VehicleState truth;
    std::vector<char> buffer(kGpsCycleBytes);
    std::vector<char> stream;
    for (int i = 0; i < 100; ++i) {
      truth.x = 0.1 * i;
      const std::size_t n = gps.step(i * 0.2, truth, buffer);
      stream.insert(stream.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
    }
    return stream;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(ImuSensor, FramesParseWithTheTrueRatesAndGravity) {
  WorldSpec world_spec;
  world_spec.x_min = -10.0;
  world_spec.y_min = -10.0;
  world_spec.width = 20.0;
  world_spec.depth = 20.0;
  world_spec.roughness_m = 0.0;
  world_spec.hill_amplitude_m = 0.0;
  world_spec.tilt_x = 0.2;
  World world;
  build_world(world_spec, world);
  VehicleModel vehicle;
  vehicle.reset(VehicleParams{}, world, 0.0, 0.0, 0.0);  // facing uphill, at rest

  ImuSensor imu;
  imu.configure(ImuSpec{});
  std::vector<std::byte> buffer(drivers::imu::kImuMaxFrameSize);
  std::vector<std::byte> stream;
  for (int i = 0; i < 100; ++i) {
    const std::size_t n = imu.step(i * 0.01, vehicle.state(), buffer);
    ASSERT_EQ(n, drivers::imu::kImuFrameSizeWithMag);
    stream.insert(stream.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
  }
  drivers::imu::ImuFrameParser parser;
  std::span<const std::byte> in(stream);
  std::vector<drivers::imu::ImuSample> samples;
  while (!in.empty()) {
    drivers::imu::ImuSample s;
    const auto r = parser.feed(in, s);
    in = in.subspan(r.consumed);
    if (r.frame)
      samples.push_back(s);
  }
  ASSERT_EQ(samples.size(), 100u);
  EXPECT_EQ(parser.rejected_total(), 0u);
  double ax = 0.0;
  double az = 0.0;
  double gz = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_EQ(samples[k].sequence, k);
    EXPECT_EQ(samples[k].timestamp_us, k * 10000u);
    ax += samples[k].accel_m_s2[0] / 100.0;
    az += samples[k].accel_m_s2[2] / 100.0;
    gz += samples[k].gyro_rad_s[2] / 100.0;
  }
  // Nose up atan(0.2): up in the body is (sin, 0, cos) * 9.81 = (1.924, 0, 9.620).
  EXPECT_NEAR(ax, 1.924, 0.2);
  EXPECT_NEAR(az, 9.620, 0.2);
  EXPECT_NEAR(gz, 0.0, 0.02);
  // The magnetometer, facing east (yaw 0) with its 0.03 rad heading error: the 20 uT northward
  // field reads 20 sin(0.03) on x (forward) and 20 cos(0.03) on y (left); POSE's compass heading
  // atan2(x, y) is the yaw.
  double mx = 0.0, my = 0.0;
  for (const auto& sample : samples) {
    ASSERT_TRUE(sample.has_magnetometer);
    mx += sample.mag_ut[0] / 100.0;
    my += sample.mag_ut[1] / 100.0;
  }
  EXPECT_NEAR(mx, 20.0 * std::sin(0.03), 0.1);
  EXPECT_NEAR(my, 20.0 * std::cos(0.03), 0.1);
  EXPECT_NEAR(std::atan2(mx, my), 0.03, 0.01);

  // Turning in place at 2 rad/s on flat ground.
  world_spec.tilt_x = 0.0;
  build_world(world_spec, world);
  vehicle.reset(VehicleParams{}, world, 0.0, 0.0, 0.0);
  vehicle.set_wheel_command(-0.5, 0.5);
  for (int i = 0; i < 50; ++i)
    vehicle.step(0.01);
  gz = 0.0;
  for (int i = 100; i < 200; ++i) {
    ASSERT_GT(imu.step(i * 0.01, vehicle.state(), buffer), 0u);
    gz += imu.last_sample().gyro_rad_s[2] / 100.0;
    vehicle.step(0.01);
  }
  EXPECT_NEAR(gz, 2.0, 0.02);
}

// One lockstep run: vehicle, GPS and IMU; every byte the sensors produce and the final state.
struct RunOutput {
  std::vector<char> nmea;
  std::vector<std::byte> imu;
  VehicleState state;
};

RunOutput run_course(const World& world, std::uint32_t seed) {
  VehicleModel vehicle;
  vehicle.reset(VehicleParams{}, world, -10.0, 0.0, 0.0);
  GpsSpec gps_spec;
  gps_spec.seed = seed;
  GpsSensor gps;
  gps.configure(gps_spec, GeoFrame(kOrigin), kUtcStart);
  ImuSpec imu_spec;
  imu_spec.seed = seed + 1;
  ImuSensor imu;
  imu.configure(imu_spec);
  RunOutput out;
  out.nmea.resize(kGpsCycleBytes * 60);
  out.imu.resize(drivers::imu::kImuMaxFrameSize * 600);
  std::size_t nmea_used = 0;
  std::size_t imu_used = 0;
  for (int i = 0; i < 600; ++i) {
    const double t = i * 0.01;
    vehicle.set_wheel_command(0.8 + 0.3 * std::sin(t), 0.8 - 0.3 * std::sin(t));
    nmea_used += gps.step(t, vehicle.state(), std::span<char>(out.nmea).subspan(nmea_used));
    imu_used += imu.step(t, vehicle.state(), std::span<std::byte>(out.imu).subspan(imu_used));
    vehicle.step(0.01);
  }
  out.nmea.resize(nmea_used);
  out.imu.resize(imu_used);
  out.state = vehicle.state();
  return out;
}

TEST(SensorRuns, RepeatBitForBit) {
  WorldSpec spec;
  spec.x_min = -20.0;
  spec.y_min = -20.0;
  spec.width = 40.0;
  spec.depth = 40.0;
  spec.seed = 9;
  spec.hill_amplitude_m = 0.5;
  spec.hill_scale_m = 10.0;
  spec.patch_material = Material::kMud;
  spec.patch_fraction = 0.3;
  World world;
  build_world(spec, world);
  const RunOutput a = run_course(world, 21);
  const RunOutput b = run_course(world, 21);
  const RunOutput c = run_course(world, 22);
  EXPECT_EQ(a.nmea, b.nmea);
  EXPECT_EQ(a.imu, b.imu);
  EXPECT_EQ(std::memcmp(&a.state.x, &b.state.x, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.state.yaw, &b.state.yaw, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.state.left.wheel_travel_m, &b.state.left.wheel_travel_m, sizeof(double)),
            0);
  EXPECT_NE(a.nmea, c.nmea);
  EXPECT_NE(a.imu, c.imu);
  EXPECT_GT(a.state.distance_m, 3.0);
}

TEST(SensorRuns, GpsAndImuStepsDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());  // so a zero below means something
  World world;
  WorldSpec spec;
  spec.x_min = -20.0;
  spec.y_min = -20.0;
  spec.width = 40.0;
  spec.depth = 40.0;
  build_world(spec, world);
  VehicleModel vehicle;
  vehicle.reset(VehicleParams{}, world, 0.0, 0.0, 0.0);
  vehicle.set_wheel_command(0.5, 0.6);
  GpsSensor gps;
  gps.configure(GpsSpec{}, GeoFrame(kOrigin), kUtcStart);
  ImuSensor imu;
  imu.configure(ImuSpec{});
  std::array<char, kGpsCycleBytes> nmea{};
  std::array<std::byte, drivers::imu::kImuMaxFrameSize> frame{};
  double t = 0.0;
  std::size_t bytes = 0;
  const auto allocations = test::allocations_in_steady_state(10, 1000, [&] {
    bytes += gps.step(t, vehicle.state(), nmea);
    bytes += imu.step(t, vehicle.state(), frame);
    vehicle.step(0.01);
    t += 0.01;
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(bytes, 0u);
  EXPECT_GE(gps.cycles(), 50u);
}

}  // namespace
}  // namespace traverse::sim
