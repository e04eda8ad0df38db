// The simulated vehicle's dynamics (DESIGN.md section 8; paper section 5, the behaviours that
// react to bumper hits, high motor current, slipping and hills): a differential drive on the
// world's height field with a motor-controller speed ramp, motor current from rolling resistance,
// slope and acceleration, wheel slip on slippery ground and where traction runs out, collision
// with solid objects that closes the bumper and stops the vehicle, and pitch and roll from the
// terrain under the wheels. Fixed step (10 ms nominal); step() never allocates.
#pragma once

#include <array>
#include <cstdint>

#include "sim/vehicle/vehicle_params.hpp"
#include "sim/world/world.hpp"

namespace traverse::sim {

struct SideState {
  double wheel_mps = 0.0;       // wheel surface speed (what the encoders see)
  double ground_mps = 0.0;      // speed of the contact patch over the ground
  double wheel_travel_m = 0.0;  // integrated wheel surface travel since reset (encoders)
  double current_a = 0.0;       // motor current, negative when regenerating
  double slip = 0.0;            // 1 - ground / wheel speed
  Material material = Material::kShortGrass;
};

struct VehicleState {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;        // counter-clockwise from east
  double pitch = 0.0;      // nose up positive
  double roll = 0.0;       // right side down positive
  double speed_mps = 0.0;  // forward ground speed along the body axis
  double yaw_rate = 0.0;
  double accel_mps2 = 0.0;  // forward acceleration
  double pitch_rate = 0.0;
  double roll_rate = 0.0;
  SideState left;
  SideState right;
  bool bumper_left = false;
  bool bumper_front = false;
  bool bumper_right = false;
  bool blocked = false;           // the last step's motion was refused by a solid object
  ObjectContact contact;          // valid while blocked or a bumper is closed
  std::uint32_t bumper_hits = 0;  // bumper closings since reset
  double distance_m = 0.0;        // ground distance travelled
  double time_s = 0.0;

  bool bumper() const { return bumper_left || bumper_front || bumper_right; }
};

class VehicleModel {
 public:
  // Start-up: places the vehicle at (x, y, yaw) on `world` at rest. The world must outlive it.
  void reset(const VehicleParams& params, const World& world, double x, double y, double yaw);

  // Wheel speed targets (m/s at the wheel surface), clamped to the top speed.
  void set_wheel_command(double left_mps, double right_mps);
  void step(double dt);

  const VehicleState& state() const { return state_; }
  const VehicleParams& params() const { return params_; }
  // Centre of body disc i (0 back, 1 middle, 2 front) at a pose.
  std::array<double, 2> body_disc(double x, double y, double yaw, int i) const;

 private:
  void update_attitude(double dt);
  void update_side(SideState& side, double command, double wx, double wy, double dt);
  bool pose_blocked(double x, double y, double yaw, ObjectContact& contact) const;
  void update_bumper();

  VehicleParams params_;
  const World* world_ = nullptr;
  VehicleState state_;
  double command_left_ = 0.0;
  double command_right_ = 0.0;
};

}  // namespace traverse::sim
