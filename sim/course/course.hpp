// A simulated test course (DESIGN.md section 8; paper section 3: LAGR tests about 100 m across,
// under 4 minutes, a goal given in UTM): the world, where the vehicle starts, where the goal is
// on Earth, the time limit, whether stereo works, and the GPS error model. Read from
// config/courses/*.toml (format: docs/courses.md), so a new course needs no code.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_file.hpp"
#include "sim/course/geo_frame.hpp"
#include "sim/world/world_spec.hpp"

namespace traverse::sim {

// GPS receiver errors (sim/sensors/gps_sensor.hpp uses them).
struct GpsSpec {
  double rate_hz = 5.0;
  double noise_m = 0.3;      // white noise, one sigma per horizontal axis
  double bias_m = 1.0;       // steady-state sigma of the wandering bias per axis
  double bias_tau_s = 60.0;  // correlation time of the bias (first-order Gauss-Markov)
  double altitude_noise_m = 0.5;
  double dropout_start_s = -1.0;  // < 0: no dropout
  double dropout_length_s = 0.0;  // no fix (quality 0) for this long
  std::uint32_t seed = 7;
};

struct Course {
  std::string file;
  std::string name;
  std::string description;
  WorldSpec world;
  double start_x = 0.0;
  double start_y = 0.0;
  double start_yaw_rad = 0.0;  // counter-clockwise from east (x)
  UtmPoint origin;
  UtmPoint goal;
  double goal_x = 0.0;  // goal in local coordinates, from goal - origin
  double goal_y = 0.0;
  double goal_radius_m = 2.0;
  double time_limit_s = 240.0;
  bool stereo = true;
  GpsSpec gps;
};

bool load_course(const std::string& path, Course& out, rcs::ConfigError& error);
bool parse_course(std::string_view text, const std::string& source_name, Course& out,
                  rcs::ConfigError& error);

}  // namespace traverse::sim
