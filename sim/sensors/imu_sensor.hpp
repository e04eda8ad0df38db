// The simulated IMU (DESIGN.md sections 5, 6 and 8; paper section 4.2: local pose from encoders
// and the IMU): body rates and specific force from the vehicle's true motion and attitude, with
// white noise and a random-walk gyro bias, written as drivers/imu frames at a fixed rate. Body
// axes: x forward, y left, z up. step() never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/imu/imu_frame.hpp"
#include "sim/sensors/gaussian.hpp"
#include "sim/vehicle/vehicle_model.hpp"

namespace traverse::sim {

struct ImuSpec {
  double rate_hz = 100.0;
  double gyro_noise_rad_s = 0.002;  // white, one sigma per sample
  double gyro_bias_rad_s = 0.003;   // initial bias, one sigma per axis
  double gyro_bias_walk = 0.0002;   // random walk, rad/s per sqrt(s)
  double accel_noise_m_s2 = 0.03;
  double accel_bias_m_s2 = 0.05;  // constant, one sigma per axis
  double temperature_c = 30.0;
  // Magnetometer: the Earth's field (horizontal part pointing north, vertical part down in the
  // northern hemisphere) seen in the body frame, with noise and a fixed heading error
  // (declination left uncorrected, soft iron).
  bool magnetometer = true;
  double mag_horizontal_ut = 20.0;
  double mag_vertical_ut = -45.0;
  double mag_noise_ut = 0.3;
  double mag_heading_error_rad = 0.03;
  double gravity = 9.81;
  std::uint32_t seed = 11;
};

class ImuSensor {
 public:
  void configure(const ImuSpec& spec);
  // Writes a frame into `out` when one is due at t_s; returns its size or 0.
  std::size_t step(double t_s, const VehicleState& truth, std::span<std::byte> out);

  const drivers::imu::ImuSample& last_sample() const { return sample_; }
  std::uint64_t frames() const { return frames_; }

 private:
  ImuSpec spec_;
  Gaussian noise_;
  std::array<double, 3> gyro_bias_{};
  std::array<double, 3> accel_bias_{};
  drivers::imu::ImuSample sample_;
  std::uint64_t frames_ = 0;
};

}  // namespace traverse::sim
