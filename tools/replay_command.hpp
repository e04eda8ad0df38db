// `traverse replay FILE.mcap` (docs/recording.md; issue 28; paper section 6.1: the NIST team
// replayed the vehicle's data single-step to find what went wrong): the controller board built
// again from the recording's own account of its run (config folder, goal, learning switches,
// eye geometry: the "traverse.run" metadata of a `traverse run --record` file), with only the
// chosen nodes running. In every other node's place in its rate group, a stand-in writes the
// messages that node wrote in that cycle, so each replayed node reads, cycle by cycle, what it
// read when recorded, on the recorded (lockstep) clock. --check compares every message the
// replayed nodes write with the recorded one and reports the first cycle, channel and field that
// differ; --config DIR replays with other parameters; --step runs one release per Enter and
// prints the channels that changed; with --vehicle FILE a step (or a run to a time, or on to the
// end) also comes from the operator station, as an authenticated write_buffer command to
// "replay.control" checked by the vehicle's own gate with the file's [operator] key, and the
// replay's place is shared as "replay.state" for the station's page. POSE and BG0 comms read
// devices, not channels: they are always stood in for; SP1 reads cameras, and runs again (on
// its recorded pairs, sp1_*.pair) only when the recording holds every pair it grabbed, passed
// through unrectified as `traverse run` does; otherwise it is stood in for and the replay says
// why. The nodes start from an empty state folder:
// a run that began from saved maps replays exactly only with --state DIR holding what it began
// from. Host tool.
#pragma once

#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace traverse::tools {

struct ReplayOptions {
  std::string file;
  // Empty: every node that reads only channels, and SP1's eyes whose every pair is recorded.
  std::vector<std::string> nodes;
  double from_s = 0.0;  // --check and --step start here (the nodes run from 0)
  double to_s = -1.0;   // < 0: to the recording's end
  bool step = false;
  bool check = false;
  std::string config;  // "": the recording's config folder
  std::string state;   // "": a fresh, empty state folder
  // Set: every channel in shared memory under this instance (as the vehicle image's [ocu]), so
  // the operator station and `traverse peek` attach to the replay as to a live run.
  std::string share;
  // Set (with --step): take steps from the operator station too, by this vehicle file's
  // [operator] listen address and key file; its [ocu] instance when `share` is empty.
  std::string vehicle;
};

// The nodes replay can always run: those whose every input is a channel (SP1's eyes join them
// for a recording of their every camera pair).
const std::vector<std::string>& replayable_nodes();

// 0: replayed (with --check: every output identical); 4: --check found a difference; 1: the
// file or the options cannot be replayed (the reason on err).
int run_replay_command(const ReplayOptions& options, std::istream& in, std::ostream& out,
                       std::ostream& err);

}  // namespace traverse::tools
