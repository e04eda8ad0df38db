// `traverse can dump IFACE`: prints the frames of a CAN interface as candump log lines, for
// bench checks of the vehicle boundary (DESIGN.md section 5). A tool, not a cycle path: it may
// allocate and read the clock. The lead wires it into the program's command line.
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>

#include "drivers/can/can_frame.hpp"

namespace traverse::drivers::can {

class CanFrameAnnotator;

struct CanDumpOptions {
  std::string interface;
  CanFrameAnnotator* annotator = nullptr;  // adds text after each line (e.g. decoded signals)
  std::uint64_t max_frames = 0;            // 0: no limit
  double seconds = 0.0;                    // 0: no limit
  // When >= 0, run on this descriptor (adopted, closed at the end) instead of opening
  // `interface`, which is then only the name printed. For tests and pre-opened sockets.
  int fd = -1;
};

// Writes text after a frame's candump line, such as its signals decoded with a DBC; the CAN
// driver itself knows no DBC (drivers/vehicle provides one).
class CanFrameAnnotator {
 public:
  virtual ~CanFrameAnnotator() = default;
  virtual void annotate(const CanFrame& frame, std::ostream& out) = 0;
};

// Returns 0 after max_frames, seconds or `stop`; 1 (message on `err` naming the interface and the
// errno text) when the interface cannot be opened; 2 when it is lost and does not come back.
int run_can_dump(const CanDumpOptions& options, const std::atomic<bool>& stop, std::ostream& out,
                 std::ostream& err);

}  // namespace traverse::drivers::can
