// The simulated vehicle against hand-computed answers (DESIGN.md section 8). Defaults: 70 kg
// (35 kg a side), 2 m/s^2 wheel ramp, 0.2 A per newton plus 0.5 A idle, track 0.5 m.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/vehicle/vehicle_model.hpp"
#include "sim/world/world_builder.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::sim {
namespace {

constexpr double kDt = 0.01;

WorldSpec flat_spec() {
  WorldSpec spec;
  spec.x_min = -30.0;
  spec.y_min = -10.0;
  spec.width = 60.0;
  spec.depth = 20.0;
  spec.seed = 2;
  spec.roughness_m = 0.0;
  spec.hill_amplitude_m = 0.0;
  return spec;
}

Feature patch(Material material, double x0, double y0, double x1, double y1) {
  Feature f;
  f.kind = FeatureKind::kPatch;
  f.material = material;
  f.x0 = x0;
  f.y0 = y0;
  f.x1 = x1;
  f.y1 = y1;
  return f;
}

void run(VehicleModel& v, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < steps; ++i)
    v.step(kDt);
}

TEST(Vehicle, StraightDriveReachesExpectedDistance) {
  World world;
  build_world(flat_spec(), world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -20.0, 0.0, 0.0);
  v.set_wheel_command(1.0, 1.0);
  run(v, 10.0);
  // 0.5 s ramp at 2 m/s^2 covers 0.25 m, then 9.5 s at 1 m/s: 9.75 m.
  EXPECT_NEAR(v.state().x, -20.0 + 9.75, 1e-9);
  EXPECT_NEAR(v.state().y, 0.0, 1e-12);
  EXPECT_NEAR(v.state().yaw, 0.0, 1e-12);
  EXPECT_NEAR(v.state().speed_mps, 1.0, 1e-12);
  EXPECT_NEAR(v.state().left.wheel_travel_m, 9.75, 1e-9);
  EXPECT_NEAR(v.state().distance_m, 9.75, 1e-9);
  EXPECT_EQ(v.state().left.slip, 0.0);
  EXPECT_FALSE(v.state().bumper());
}

TEST(Vehicle, CommandIsClampedToTopSpeed) {
  World world;
  build_world(flat_spec(), world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -20.0, 0.0, 0.0);
  v.set_wheel_command(5.0, std::nan(""));
  run(v, 2.0);
  EXPECT_NEAR(v.state().left.wheel_mps, 1.3, 1e-12);
  EXPECT_NEAR(v.state().right.wheel_mps, 0.0, 1e-12);
}

TEST(Vehicle, TurnInPlaceYawRateIsSpeedDifferenceOverTrack) {
  World world;
  build_world(flat_spec(), world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, 0.0, 0.0, 0.0);
  v.set_wheel_command(-0.5, 0.5);
  run(v, 0.5);
  const double yaw0 = v.state().yaw;
  run(v, 1.0);
  // (vr - vl) / track = (0.5 + 0.5) / 0.5 = 2 rad/s.
  EXPECT_NEAR(v.state().yaw_rate, 2.0, 1e-12);
  EXPECT_NEAR(std::remainder(v.state().yaw - yaw0, 2.0 * std::numbers::pi), 2.0, 1e-9);
  EXPECT_NEAR(v.state().x, 0.0, 1e-12);
  EXPECT_NEAR(v.state().y, 0.0, 1e-12);
}

TEST(Vehicle, ArcRadiusFollowsWheelSpeeds) {
  World world;
  build_world(flat_spec(), world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, 0.0, -5.0, 0.0);
  // v = 0.75, omega = 0.5 / 0.5 = 1 rad/s: radius 0.75 m, centre at (x, y + 0.75) once at speed.
  v.set_wheel_command(0.5, 1.0);
  run(v, 1.0);
  const double yaw = v.state().yaw;
  const double cx = v.state().x - 0.75 * std::sin(yaw);
  const double cy = v.state().y + 0.75 * std::cos(yaw);
  run(v, 2.0);
  EXPECT_NEAR(std::hypot(v.state().x - cx, v.state().y - cy), 0.75, 1e-4);
}

TEST(Vehicle, SlopeRaisesMotorCurrent) {
  WorldSpec spec = flat_spec();
  World flat;
  build_world(spec, flat);
  spec.tilt_x = 0.2;
  World hill;
  build_world(spec, hill);
  VehicleModel a;
  VehicleModel b;
  a.reset(VehicleParams{}, flat, -20.0, 0.0, 0.0);
  b.reset(VehicleParams{}, hill, -20.0, 0.0, 0.0);
  a.set_wheel_command(0.5, 0.5);
  b.set_wheel_command(0.5, 0.5);
  run(a, 3.0);
  run(b, 3.0);
  // Flat short grass: 35 kg * 0.06 * 9.81 = 20.60 N -> 0.5 + 4.120 A.
  EXPECT_NEAR(a.state().left.current_a, 4.620, 1e-3);
  // Uphill 20 %: pitch atan(0.2) = 0.19740 rad; 35 * 9.81 * (0.196116 + 0.06 * 0.980581)
  // = 87.537 N -> 0.5 + 17.507 A.
  EXPECT_NEAR(b.state().pitch, 0.197396, 1e-6);
  EXPECT_NEAR(b.state().roll, 0.0, 1e-9);
  EXPECT_NEAR(b.state().right.current_a, 18.007, 1e-3);
  // Ground speed over the slope is 0.5, so the horizontal progress is 0.5 cos(pitch).
  const double x0 = b.state().x;
  run(b, 1.0);
  EXPECT_NEAR(b.state().x - x0, 0.5 * std::cos(0.197396), 1e-5);
}

TEST(Vehicle, TallGrassResistsMore) {
  WorldSpec spec = flat_spec();
  spec.features.push_back(patch(Material::kTallGrass, -25.0, -5.0, 25.0, 5.0));
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -20.0, 0.0, 0.0);
  v.set_wheel_command(0.5, 0.5);
  run(v, 2.0);
  // 35 * 0.25 * 9.81 = 85.84 N -> 0.5 + 17.168 A.
  EXPECT_NEAR(v.state().left.current_a, 17.668, 1e-3);
  EXPECT_EQ(v.state().left.material, Material::kTallGrass);
}

TEST(Vehicle, MudMakesTheWheelsSlip) {
  WorldSpec spec = flat_spec();
  spec.features.push_back(patch(Material::kMud, -25.0, -5.0, 25.0, 5.0));
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -20.0, 0.0, 0.0);
  v.set_wheel_command(0.5, 0.5);
  run(v, 3.0);
  // Slipperiness 0.6 slips 0.5 * 0.6 = 30 % at a steady speed: ground 0.35 m/s under 0.5 m/s
  // wheels, so the encoders over-read the distance.
  EXPECT_NEAR(v.state().left.slip, 0.3, 1e-12);
  EXPECT_NEAR(v.state().left.wheel_mps, 0.5, 1e-12);
  EXPECT_NEAR(v.state().left.ground_mps, 0.35, 1e-12);
  EXPECT_LT(v.state().distance_m, 0.8 * v.state().left.wheel_travel_m);
  const double x0 = v.state().x;
  run(v, 1.0);
  EXPECT_NEAR(v.state().x - x0, 0.35, 1e-9);
}

TEST(Vehicle, TractionRunsOutOnASteepMudSlope) {
  WorldSpec spec = flat_spec();
  spec.tilt_x = 0.25;
  spec.features.push_back(patch(Material::kMud, -25.0, -5.0, 25.0, 5.0));
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -20.0, 0.0, 0.0);
  v.set_wheel_command(0.5, 0.5);
  run(v, 3.0);
  // Demand g (sin + 0.12 cos) = 3.52 m/s^2 > traction 0.8 * 0.4 * g cos = 3.05: a full spin
  // (the motors could push it: 123 N is under the 147.5 N current limit).
  EXPECT_NEAR(v.state().left.slip, 1.0, 1e-12);
  EXPECT_NEAR(v.state().speed_mps, 0.0, 1e-12);
  EXPECT_GT(v.state().left.wheel_mps, 0.4);
}

TEST(Vehicle, DrivingIntoATreeClosesTheBumperAndStops) {
  WorldSpec spec = flat_spec();
  Feature tree;
  tree.kind = FeatureKind::kTree;
  tree.x = 0.0;
  tree.y = 0.0;
  tree.trunk_radius = 0.2;
  spec.features.push_back(tree);
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -5.0, 0.0, 0.0);
  v.set_wheel_command(1.0, 1.0);
  run(v, 8.0);
  // The front disc (0.35 m ahead, 0.35 m radius) stops within one step (1 cm) of the trunk:
  // x in [-0.91, -0.90].
  EXPECT_TRUE(v.state().bumper_front);
  EXPECT_FALSE(v.state().bumper_left);
  EXPECT_FALSE(v.state().bumper_right);
  EXPECT_TRUE(v.state().blocked);
  EXPECT_EQ(v.state().contact.kind, ObjectKind::kTree);
  EXPECT_LE(v.state().x, -0.9);
  EXPECT_GE(v.state().x, -0.91 - 1e-9);
  EXPECT_EQ(v.state().speed_mps, 0.0);
  EXPECT_EQ(v.state().left.wheel_mps, 0.0);
  EXPECT_DOUBLE_EQ(v.state().left.current_a, 30.0);  // stalled at the current limit
  EXPECT_EQ(v.state().bumper_hits, 1u);
  // Backing off opens the bumper; the hit count stays.
  v.set_wheel_command(-0.5, -0.5);
  run(v, 1.0);
  EXPECT_FALSE(v.state().bumper());
  EXPECT_FALSE(v.state().blocked);
  EXPECT_LT(v.state().x, -1.1);
  EXPECT_EQ(v.state().bumper_hits, 1u);
}

TEST(Vehicle, ContactToTheLeftClosesTheLeftSwitch) {
  WorldSpec spec = flat_spec();
  Feature rock;
  rock.kind = FeatureKind::kRock;
  rock.x = 0.0;
  rock.y = 0.55;
  rock.radius = 0.3;
  spec.features.push_back(rock);
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -5.0, 0.0, 0.0);
  v.set_wheel_command(0.5, 0.5);
  run(v, 12.0);
  EXPECT_TRUE(v.state().bumper_left);
  EXPECT_FALSE(v.state().bumper_front);
  EXPECT_EQ(v.state().contact.kind, ObjectKind::kRock);
}

TEST(Vehicle, RollFromTheTerrainUnderTheWheels) {
  WorldSpec spec = flat_spec();
  spec.tilt_y = 0.1;  // rising to the north
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, 0.0, 0.0, 0.0);  // facing east: the left side is uphill
  EXPECT_NEAR(v.state().roll, std::atan(0.1), 1e-6);
  EXPECT_NEAR(v.state().pitch, 0.0, 1e-9);
  v.reset(VehicleParams{}, world, 0.0, 0.0, std::numbers::pi / 2.0);  // facing north: uphill
  EXPECT_NEAR(v.state().pitch, std::atan(0.1), 1e-6);
}

TEST(Vehicle, LimitsFromTheCommsConfig) {
  VehicleParams params;
  params.track_m = 0.9;
  params.max_wheel_speed_mps = 3.0;
  rcs::ConfigError error;
  ASSERT_TRUE(
      load_vehicle_limits(std::string(TRAVERSE_SOURCE_DIR) + "/config/comms.toml", params, error))
      << error.to_string();
  EXPECT_DOUBLE_EQ(params.track_m, 0.5);
  EXPECT_DOUBLE_EQ(params.max_wheel_speed_mps, 1.3);
  EXPECT_FALSE(load_vehicle_limits("/nonexistent/comms.toml", params, error));
  EXPECT_EQ(error.line, 0);
}

TEST(Vehicle, StepDoesNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());  // so a zero below means something
  WorldSpec spec = flat_spec();
  Feature tree;
  tree.kind = FeatureKind::kTree;
  tree.x = 5.0;
  spec.features.push_back(tree);
  spec.features.push_back(patch(Material::kMud, 0.0, -5.0, 3.0, 5.0));
  World world;
  build_world(spec, world);
  VehicleModel v;
  v.reset(VehicleParams{}, world, -5.0, 0.0, 0.0);
  v.set_wheel_command(1.0, 0.9);
  EXPECT_EQ(test::allocations_in_steady_state(10, 2000, [&] { v.step(kDt); }), 0u);
  EXPECT_GT(v.state().distance_m, 5.0);
}

}  // namespace
}  // namespace traverse::sim
