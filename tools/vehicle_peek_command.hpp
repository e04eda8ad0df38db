// `traverse peek --vehicle FILE --channel NAME`: attaches from another process to one channel a
// running vehicle image shares ([ocu] share_channels, docs/vehicle.md "Shared memory for the
// operator station") by the same rule the image uses (rcs::share_channels), read-only, and prints
// its generation once a second: the simplest proof that a second process reads the controller's
// channels while it drives (tests/hil/hil_smoke_test.sh). A tool, not a cycle path.
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>

namespace traverse::tools {

struct PeekCommandOptions {
  std::string vehicle_file;  // the running image's vehicle file (its [ocu] instance)
  std::string board;         // the image's --board, if it runs one board of the split
  std::string channel;
  double seconds = 3.0;
};

// Exit codes: 0 attached and watched (the last line says how many new messages came), 1 the file
// cannot be read, the channel is unknown or not shared, or no image runs under that name.
int run_peek_command(const PeekCommandOptions& options, const std::atomic<bool>& stop,
                     std::ostream& out, std::ostream& err);

}  // namespace traverse::tools
