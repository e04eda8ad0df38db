// Acceleration and jerk limits of the BG0 comms interface (DESIGN.md section 1; paper section 5:
// wheel speed commands every 20 ms, with acceleration limits): turns a (speed, turn rate) target
// into left and right wheel speeds that change no faster than configured. Plain class, no
// allocation; the same code runs on the vehicle, in the simulator and in tests.
#pragma once

namespace traverse::planning::comms {

struct DriveLimits {
  double max_speed_mps = 1.5;        // |v| and each wheel's |speed|
  double max_turn_rate_rad_s = 2.0;  // |omega|
  double max_accel_mps2 = 1.0;       // a wheel's speed magnitude growing
  double max_decel_mps2 = 2.0;       // a wheel's speed magnitude shrinking; also the stop ramp
  double max_jerk_mps3 = 10.0;       // change of a wheel's acceleration; 0 means no jerk limit
  double wheel_track_m = 0.5;        // distance between the left and right wheels
};

struct WheelSpeeds {
  double left_mps = 0.0;
  double right_mps = 0.0;
};

// Differential drive: left = v - omega * track / 2, right = v + omega * track / 2.
WheelSpeeds wheel_speeds_for(double speed_mps, double turn_rate_rad_s, double wheel_track_m);

// One wheel's speed, moved towards a target with bounded acceleration and jerk.
class WheelRamp {
 public:
  // Normal driving: acceleration limit by direction (accel when |speed| grows, decel when it
  // shrinks), jerk-limited, and slowing its acceleration early so it does not overshoot.
  void step(double target, double dt, double max_accel, double max_decel, double max_jerk);
  // Safety stop: towards zero at max_decel without the jerk limit, so the stop time is exactly
  // |speed| / max_decel.
  void stop_step(double dt, double max_decel);
  void reset(double speed = 0.0) {
    speed_ = speed;
    accel_ = 0.0;
  }
  double speed() const { return speed_; }
  double accel() const { return accel_; }

 private:
  double speed_ = 0.0;
  double accel_ = 0.0;
};

class DriveLimiter {
 public:
  explicit DriveLimiter(const DriveLimits& limits = {}) : limits_(limits) {}

  // Clamps the target (speed, turn rate and the faster wheel, keeping the curvature), converts it
  // to wheel speeds and ramps each wheel towards them. Returns the new wheel speeds.
  WheelSpeeds step(double speed_mps, double turn_rate_rad_s, double dt);
  // Both wheels towards zero at max_decel (watchdog, supervisor stop, fault).
  WheelSpeeds stop_step(double dt);
  // Zero at once (e-stop: the motors are cut anyway, so the command must not lag them).
  void halt();

  // The clamped wheel-speed target step() aims at (exposed for tests and status).
  WheelSpeeds clamped_target(double speed_mps, double turn_rate_rad_s) const;
  WheelSpeeds current() const { return {left_.speed(), right_.speed()}; }
  bool stopped() const { return left_.speed() == 0.0 && right_.speed() == 0.0; }
  const DriveLimits& limits() const { return limits_; }

 private:
  DriveLimits limits_;
  WheelRamp left_;
  WheelRamp right_;
};

}  // namespace traverse::planning::comms
