// The vehicle image (`traverse-vehicle`, docs/vehicle.md): the controller board of
// controller_board.hpp in real time against the vehicle's devices (DESIGN.md sections 1-3 and 5;
// paper section 2: the LAGR robot's two-level hierarchy on its boards, run as periodic processes,
// section 5). It opens the devices the vehicle file names, composes the board with the file's
// rate groups, runs the executive on CLOCK_MONOTONIC, starts idle with the wheels held at zero,
// drives after a start command, keeps lost devices reopening outside every cycle, prints a
// progress line, and on SIGINT/SIGTERM stops the vehicle, saves what it learnt and exits 0.
#pragma once

#include <cstdio>
#include <string>

namespace traverse::boards {

struct VehicleOptions {
  std::string vehicle_file;  // config/vehicle/NAME.toml
  std::string goal_file;     // the mission (docs/supervisor.md "Goal file")
  std::string state_dir;     // "": the vehicle file's
  double seconds = 0.0;      // > 0: stop (as on SIGTERM) after this many seconds
  bool start = false;        // start the mission at once (bench tests), not on a command
  bool until_done = false;   // stop (as on SIGTERM) once the mission has ended
  std::string summary;       // "": none; else the run's figures as one JSON object, at exit
  // "": every node in this process; else one board of the vehicle file's split ([[board]]): only
  // its nodes and devices, the channels to the other boards over UDP (docs/vehicle.md).
  std::string board;
};

// Exit codes: 0 stopped cleanly, 1 a device, file or start-up failure (one line on `err` names
// the key and the path), 2 usage (from the command line parser).
int run_vehicle(const VehicleOptions& options, std::FILE* out, std::FILE* err);

}  // namespace traverse::boards
