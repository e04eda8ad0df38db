// The simulated GPS receiver (DESIGN.md sections 5, 6 and 8; paper section 4.2: GPS is noisy but
// does not drift): the true position plus white noise and a slowly wandering Gauss-Markov bias,
// with optional dropouts, converted to lat/lon through the course's GeoFrame and written as one
// NMEA cycle (RMC, VTG, GGA, GSA) by drivers/serial's writer at the configured rate. step() never
// allocates; bytes go to the caller's buffer (and from there to a pty).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "sim/course/course.hpp"
#include "sim/course/geo_frame.hpp"
#include "sim/sensors/gaussian.hpp"
#include "sim/vehicle/vehicle_model.hpp"

namespace traverse::sim {

// Room for one cycle of four sentences.
constexpr std::size_t kGpsCycleBytes = 4 * 128;

class GpsSensor {
 public:
  // `utc_start_ms`: UTC time of simulation time 0 (milliseconds since 1970).
  void configure(const GpsSpec& spec, const GeoFrame& frame, std::int64_t utc_start_ms);

  // Writes a cycle into `out` when one is due at t_s (the first at t = 0) and returns its size;
  // 0 when none is due (or `out` is too small).
  std::size_t step(double t_s, const VehicleState& truth, std::span<char> out);

  // The error of the last cycle, in local metres (for tests and reports).
  double error_x() const { return error_x_; }
  double error_y() const { return error_y_; }
  bool last_had_fix() const { return last_fix_; }
  std::uint64_t cycles() const { return cycles_; }

 private:
  GpsSpec spec_;
  GeoFrame frame_;
  std::int64_t utc_start_ms_ = 0;
  Gaussian noise_;
  GaussMarkov bias_x_;
  GaussMarkov bias_y_;
  std::uint64_t cycles_ = 0;
  double error_x_ = 0.0;
  double error_y_ = 0.0;
  bool last_fix_ = false;
};

}  // namespace traverse::sim
