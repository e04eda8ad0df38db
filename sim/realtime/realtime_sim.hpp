// The simulated vehicle as its own process in real time (DESIGN.md sections 3, 5 and 8; paper
// section 3: the LAGR vehicle the controller drives). SimRig stepped at its 10 ms physics step on
// absolute CLOCK_MONOTONIC deadlines (no drift; optionally faster than real time), with the
// controller's links as a real vehicle has them: GPS and IMU on pseudo-terminals that the serial
// drivers open like /dev/ttyUSB*, and the CAN bus as an AF_UNIX SOCK_SEQPACKET listening socket
// carrying struct can_frame exactly as a raw CAN socket does (one client at a time), and both
// stereo eyes as POSIX shared-memory frame segments PREFIX0 and PREFIX1
// (drivers/camera/shm_frame_layout.hpp) that the controller's ShmFrameSource grabs as it grabs
// V4L2 or recorded frames, each pair stamped with CLOCK_MONOTONIC when the step whose world it
// shows ran (the exposure time as the controller's clock reads it: SP1 places it with the pose of
// then). docs/simulator.md "Real time: traverse-sim". With --fault, links misbehave on a schedule
// (docs/faults.md): the links a fault touches then run through the process (CAN frames, GPS and
// IMU bytes relayed each step), so they can be silenced, garbled or moved.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "drivers/camera/shm_frame_layout.hpp"
#include "sim/faults/fault_schedule.hpp"

namespace traverse::sim {

struct RealtimeOptions {
  std::string course;  // NAME (config/courses/NAME.toml) or a path
  std::string config_dir;
  std::string can_socket = "/tmp/traverse-sim-can.sock";
  // Both eyes' frames: segments camera_shm + "0" and + "1".
  std::string camera_shm = std::string(drivers::camera::kShmFrameDefaultPrefix);
  double camera_rate_hz = 5.0;  // pairs per second per eye (sim time); 0: no cameras
  int image_width = 256;        // of every camera
  int image_height = 192;
  double seconds = 0.0;          // sim seconds to run; 0: until SIGINT/SIGTERM
  double speedup = 1.0;          // sim seconds per wall second
  double status_period_s = 2.0;  // wall seconds between status lines
  std::uint32_t seed = 0;
  // "": none. Else a folder with fixed names for the links, remade at every start, so that a
  // vehicle file can name them across restarts: gps and imu (symlinks to the ptys), can.sock
  // (the CAN socket, unless --can-socket says otherwise), goal.toml (the course's goal as a goal
  // file) and eye0.yml, eye1.yml (each eye's calibration, OpenCV's format).
  std::string links_dir;
  std::string summary;  // "": none; else the run's truth as one JSON object, at exit
  // > 0: the physics loop's thread runs SCHED_FIFO at this priority (the camera thread stays
  // SCHED_OTHER), so a controller on the same machine with real-time priorities cannot starve
  // the simulated world (hil.sh: above the vehicle image's groups). 0: normal scheduling.
  int rt_priority = 0;
  // --fault KIND@START:DURATION, repeatable (docs/faults.md): what the vehicle's links do wrong,
  // and when, in simulated seconds. Empty: every link as without the option.
  FaultSchedule faults;
  bool help = false;
};

// Parses argv[1..]; false with `error` set on a bad or missing option.
bool parse_realtime_options(int argc, char** argv, RealtimeOptions& options, std::string& error);

// Runs until --seconds or a signal. Exit code: 0 done, 1 start-up failure, 2 usage.
int run_realtime_sim(const RealtimeOptions& options, std::ostream& out, std::ostream& err);

int realtime_sim_main(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace traverse::sim
