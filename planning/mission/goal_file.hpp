// The mission goal file the BG2 supervisor reads at start-up (paper section 5: "reads a file
// containing the final goal point for the vehicle in UTM coordinates"; DESIGN.md sections 1 and
// 7): UTM zone and hemisphere, easting and northing, the tolerance and the time limit.
// Start-up only. See docs/supervisor.md for the format.
#pragma once

#include <string>
#include <string_view>

#include "firmware_like/rcs/config_file.hpp"

namespace traverse::planning::supervisor {

struct MissionGoal {
  int utm_zone = 0;  // 1..60
  bool north = true;
  double easting_m = 0.0;
  double northing_m = 0.0;
  double tolerance_m = 2.0;     // within this of the goal is success
  double time_limit_s = 240.0;  // LAGR tests: under 4 minutes (DESIGN.md section 8)
};

// All of [goal]'s keys are required except tolerance_m and time_limit_s. On a mistake `out` is
// untouched and `error` names the file, line and key.
bool load_goal_file(const std::string& path, MissionGoal& out, rcs::ConfigError& error);
bool parse_goal_file(std::string_view text, const std::string& source_name, MissionGoal& out,
                     rcs::ConfigError& error);

// Writes `goal` in the same format, each number with 17 significant digits so that reading it
// back gives the same doubles bit for bit (the lockstep runner hands the simulated course's goal
// to the board this way). `comment` becomes the file's first line. False, with the path and the
// reason in `error`, when the file cannot be written.
bool save_goal_file(const MissionGoal& goal, const std::string& comment, const std::string& path,
                    std::string& error);

}  // namespace traverse::planning::supervisor
