// `traverse can decode --dbc FILE LOG [--json]` as a plain function (DESIGN.md section 5:
// recorded CAN traces are candump logs, the protocol is the DBC): decodes every frame of a log
// with the DBC, so a trace from the robot can be read by a person or by a script.
#pragma once

#include <array>
#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "tools/can_dump_command.hpp"

namespace traverse::drivers::vehicle {

struct CanDecodeOptions {
  std::string dbc_path;
  std::string log_path;
  bool json = false;  // one JSON object per decoded frame instead of a table
};

// Arguments after `can decode`: --dbc FILE LOG [--json]. False with a reason on a mistake.
bool parse_can_decode_arguments(std::span<const std::string_view> args, CanDecodeOptions& options,
                                std::string& error);

// Decoded frames go to `out`; malformed lines, frames of the wrong length and, at the end, the
// frames whose id the DBC does not know (counted per id) go to `err`. Returns 0 when the DBC and
// the log could be read (unknown frames are not a failure), 1 otherwise.
int run_can_decode(const CanDecodeOptions& options, std::ostream& out, std::ostream& err);

// "  Message  Signal=value unit (value name) ..." for one decoded frame, as both the decode table
// and `can dump --dbc` print it.
void write_decoded_signals(std::ostream& out, const Dbc& dbc, const DbcMessage& message,
                           std::span<const DecodedSignal> values);

// For `traverse can dump IFACE --dbc FILE`: the signals of each live frame after its line, or the
// reason it could not be decoded (unknown id, wrong length).
class DbcFrameAnnotator : public can::CanFrameAnnotator {
 public:
  explicit DbcFrameAnnotator(const Dbc& dbc) : dbc_(dbc) {}
  void annotate(const can::CanFrame& frame, std::ostream& out) override;

 private:
  const Dbc& dbc_;
  std::array<DecodedSignal, kMaxSignalsPerMessage> values_{};
};

}  // namespace traverse::drivers::vehicle
