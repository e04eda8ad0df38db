// `traverse can dump IFACE`: prints the frames of a CAN interface as candump log lines, for
// bench checks of the vehicle boundary (DESIGN.md section 5). A tool, not a cycle path: it may
// allocate and read the clock. The lead wires it into the program's command line.
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>

namespace traverse::drivers::can {

struct CanDumpOptions {
  std::string interface;
  std::string dbc_path;          // kept for decoding signals later; not used yet
  std::uint64_t max_frames = 0;  // 0: no limit
  double seconds = 0.0;          // 0: no limit
  // When >= 0, run on this descriptor (adopted, closed at the end) instead of opening
  // `interface`, which is then only the name printed. For tests and pre-opened sockets.
  int fd = -1;
};

// Returns 0 after max_frames, seconds or `stop`; 1 (message on `err` naming the interface and the
// errno text) when the interface cannot be opened; 2 when it is lost and does not come back.
int run_can_dump(const CanDumpOptions& options, const std::atomic<bool>& stop, std::ostream& out,
                 std::ostream& err);

}  // namespace traverse::drivers::can
