#include "sim/sensors/imu_sensor.hpp"

#include <cmath>

namespace traverse::sim {

void ImuSensor::configure(const ImuSpec& spec) {
  spec_ = spec;
  noise_ = Gaussian(spec.seed);
  for (double& b : gyro_bias_)
    b = noise_.next(spec.gyro_bias_rad_s);
  for (double& b : accel_bias_)
    b = noise_.next(spec.accel_bias_m_s2);
  sample_ = drivers::imu::ImuSample{};
  frames_ = 0;
}

std::size_t ImuSensor::step(double t_s, const VehicleState& truth, std::span<std::byte> out) {
  const double period = 1.0 / spec_.rate_hz;
  if (t_s + 1e-9 < static_cast<double>(frames_) * period ||
      out.size() < drivers::imu::kImuFrameSizeBasic)
    return 0;
  const double due = static_cast<double>(frames_) * period;
  ++frames_;
  const double walk = spec_.gyro_bias_walk * std::sqrt(period);
  for (double& b : gyro_bias_)
    b += noise_.next(walk);
  // Nose-up pitch is a negative rotation about the left (y) axis.
  const double rates[3] = {truth.roll_rate, -truth.pitch_rate, truth.yaw_rate};
  // Specific force: the motion's acceleration plus "up" seen in the tilted body.
  const double g = spec_.gravity;
  const double force[3] = {truth.accel_mps2 + g * std::sin(truth.pitch),
                           truth.speed_mps * truth.yaw_rate + g * std::sin(truth.roll),
                           g * std::cos(truth.pitch) * std::cos(truth.roll)};
  for (std::size_t i = 0; i < 3; ++i) {
    sample_.gyro_rad_s[i] =
        static_cast<float>(rates[i] + gyro_bias_[i] + noise_.next(spec_.gyro_noise_rad_s));
    sample_.accel_m_s2[i] =
        static_cast<float>(force[i] + accel_bias_[i] + noise_.next(spec_.accel_noise_m_s2));
  }
  sample_.sequence = static_cast<std::uint16_t>(frames_ - 1);
  sample_.timestamp_us =
      static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(due * 1e6)) & 0xFFFFFFFFu);
  sample_.temperature_c = static_cast<float>(spec_.temperature_c);
  sample_.has_magnetometer = spec_.magnetometer;
  if (spec_.magnetometer) {
    // Level approximation: pitch and roll of a few degrees move the heading little.
    const double yaw = truth.yaw + spec_.mag_heading_error_rad;
    sample_.mag_ut[0] = static_cast<float>(spec_.mag_horizontal_ut * std::sin(yaw) +
                                           noise_.next(spec_.mag_noise_ut));
    sample_.mag_ut[1] = static_cast<float>(spec_.mag_horizontal_ut * std::cos(yaw) +
                                           noise_.next(spec_.mag_noise_ut));
    sample_.mag_ut[2] = static_cast<float>(spec_.mag_vertical_ut + noise_.next(spec_.mag_noise_ut));
  }
  return drivers::imu::encode_imu_frame(sample_, out);
}

}  // namespace traverse::sim
