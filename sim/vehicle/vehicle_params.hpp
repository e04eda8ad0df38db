// Parameters of the simulated LAGR-class differential-drive robot (DESIGN.md section 8; paper
// section 1: two drive wheels, a front bumper, motor current sensing). The wheel track and top
// speed can be read from the comms config so the sim and the controller agree on them.
#pragma once

#include <string>

#include "firmware_like/rcs/config_file.hpp"

namespace traverse::sim {

struct VehicleParams {
  double track_m = 0.5;      // between the wheel contact lines (config/comms.toml wheel_track_m)
  double wheelbase_m = 0.8;  // drive axle to rear caster, for pitch
  double mass_kg = 70.0;     // shared equally by the two sides
  double max_wheel_speed_mps = 1.3;
  double max_wheel_accel_mps2 = 2.0;  // the motor controller's own ramp
  double body_radius_m = 0.35;        // the body is three discs along the axis...
  double body_disc_offset_m = 0.35;   // ...at -offset, 0 and +offset from the reference point
  double bumper_margin_m = 0.02;      // the bumper stays closed this close to an object
  double amps_per_newton = 0.2;       // wheel radius / (torque constant * gear ratio)
  double idle_current_a = 0.5;
  double max_current_a = 30.0;
  double dry_friction = 0.8;           // tyre-ground friction coefficient on grip = 1
  double slip_per_slipperiness = 0.5;  // steady slip ratio on level ground per slipperiness
  double gravity = 9.81;
};

// Reads [limits] wheel_track_m and max_speed_mps from the comms config (config/comms.toml); keys
// left out keep the values in `params`. Other keys there belong to the comms interface.
bool load_vehicle_limits(const std::string& comms_path, VehicleParams& params,
                         rcs::ConfigError& error);

}  // namespace traverse::sim
