// `traverse sim snapshot`: what the simulated vehicle sees on a course at one moment (DESIGN.md
// sections 8 and 10; paper section 3.1.1, two stereo eyes): each eye's left and right images,
// ground-truth depth (PFM) and material labels (indexed PNG), the eye's calibration, and an
// overhead picture of the course's true traversability. For people, docs and benchmarks: ground
// truth never reaches the controller. Host only (sim/ is not built for the boards). See
// docs/simulator.md "Snapshots".
#pragma once

#include <iosfwd>
#include <string>

namespace traverse::tools {

struct SimSnapshotOptions {
  std::string course;   // NAME (config/courses/NAME.toml) or a path to a course file
  double time_s = 0.0;  // the pose along the straight line start -> goal at kSnapshotSpeedMps
  std::string out;      // directory, created (one level) if missing
  int width = 512;
  int height = 384;
  std::string eye = "both";  // left, right or both
  std::string cameras;       // camera rig file (config/sim_cameras.toml); empty: the defaults
};

// The vehicle's nominal speed for --time: the LAGR-class top speed (sim VehicleParams).
constexpr double kSnapshotSpeedMps = 1.3;
constexpr int kSnapshotMaxSide = 4096;

// Exit codes: 0 written, 1 bad input or a failed write (message on err naming the file or option).
int run_sim_snapshot_command(const SimSnapshotOptions& options, std::ostream& out,
                             std::ostream& err);

// How NAME becomes a file: itself when it contains '/' or ends in ".toml", else
// config/courses/NAME.toml under the working directory, then under the source tree's config/.
std::string resolve_course_path(const std::string& name);

}  // namespace traverse::tools
