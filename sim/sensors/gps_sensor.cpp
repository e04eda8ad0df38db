#include "sim/sensors/gps_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "drivers/serial/nmea_writer.hpp"

namespace traverse::sim {

void GpsSensor::configure(const GpsSpec& spec, const GeoFrame& frame, std::int64_t utc_start_ms) {
  spec_ = spec;
  frame_ = frame;
  utc_start_ms_ = utc_start_ms;
  noise_ = Gaussian(spec.seed);
  bias_x_.reset(spec.bias_m, spec.bias_tau_s, noise_);
  bias_y_.reset(spec.bias_m, spec.bias_tau_s, noise_);
  cycles_ = 0;
}

std::size_t GpsSensor::step(double t_s, const VehicleState& truth, std::span<char> out) {
  const double period = 1.0 / spec_.rate_hz;
  // Cycle k is due at k * period; computed from k, so the schedule never drifts.
  if (t_s + 1e-9 < static_cast<double>(cycles_) * period || out.size() < kGpsCycleBytes)
    return 0;
  const double due = static_cast<double>(cycles_) * period;
  ++cycles_;
  if (cycles_ > 1) {
    bias_x_.step(period, noise_);
    bias_y_.step(period, noise_);
  }
  // Noise is drawn every cycle, fix or not, so a dropout does not shift later samples.
  error_x_ = bias_x_.value() + noise_.next(spec_.noise_m);
  error_y_ = bias_y_.value() + noise_.next(spec_.noise_m);
  const double alt_error = noise_.next(spec_.altitude_noise_m);
  const double speed_error = noise_.next(0.02);

  drivers::gps::NmeaFixData fix;
  fix.time_ms = utc_start_ms_ + static_cast<std::int64_t>(std::llround(due * 1000.0));
  last_fix_ = !(spec_.dropout_start_s >= 0.0 && due >= spec_.dropout_start_s &&
                due < spec_.dropout_start_s + spec_.dropout_length_s);
  if (last_fix_) {
    frame_.local_to_lat_lon(truth.x + error_x_, truth.y + error_y_, fix.lat_deg, fix.lon_deg);
    fix.alt_msl_m = truth.z + alt_error;
    fix.quality = 1;
    fix.fix_mode = 3;
    fix.sats = 9;
    fix.hdop = 0.9;
    fix.pdop = 1.6;
    fix.vdop = 1.3;
    fix.prn_count = 9;
    for (std::uint8_t i = 0; i < 9; ++i)
      fix.prns[i] = static_cast<std::uint8_t>(2 + 3 * i);
    const double speed = std::abs(truth.speed_mps * std::cos(truth.pitch)) + speed_error;
    fix.speed_mps = std::max(0.0, speed);
    // Course over ground: clockwise from north, opposite to the heading when reversing.
    const double heading = truth.speed_mps >= 0.0 ? truth.yaw : truth.yaw + std::numbers::pi;
    double course = 90.0 - heading * 180.0 / std::numbers::pi;
    course = std::fmod(course, 360.0);
    fix.course_deg = course < 0.0 ? course + 360.0 : course;
    fix.has_course = fix.speed_mps > 0.2;
  } else {
    fix.quality = 0;
    fix.fix_mode = 1;
  }
  return drivers::gps::encode_nmea_cycle(fix, out);
}

}  // namespace traverse::sim
