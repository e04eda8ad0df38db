// Stepping a replay from the operator station (docs/recording.md "Stepping from the operator
// station"; issue 28 item 4; paper section 6.1: the NIST team replayed the vehicle's data single
// step to find what went wrong). Two fixed layouts shared by `traverse replay` and the station:
// ReplayState, which a stepped replay with --share writes to the shared channel "replay.state"
// (where it stands on the recorded clock, whether it waits for a step, what became of the last
// commands), and ReplayControl, the buffer an operator writes with an authenticated write_buffer
// command (verb 12, channel "replay.control"; docs/security.md) to take a step, run to a time or
// run on to the end. Neither is a controller channel: the controller never reads them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::record {

inline constexpr const char* kReplayStateChannel = "replay.state";
inline constexpr const char* kReplayControlChannel = "replay.control";

enum class ReplayMode : std::uint8_t {
  kRunning = 0,   // running releases (a run to a time, or on to the end)
  kWaiting = 1,   // stepping: waits for Enter or a step from the station
  kFinished = 2,  // past the last release (or --to): nothing more to run
};

struct ReplayState {
  static constexpr std::uint16_t kTypeId = 190;
  static constexpr const char* kTypeName = "ReplayState";
  std::int64_t stamp_ns = 0;           // the last release run, on the recorded clock
  std::int64_t next_release_ns = 0;    // the release a step runs next; -1 none
  std::int64_t end_ns = 0;             // the recording's last message (or --to)
  std::uint64_t releases = 0;          // releases run so far
  std::uint64_t commands_obeyed = 0;   // operator commands (step, run to, continue) obeyed
  std::uint64_t commands_refused = 0;  // datagrams the replay's gate refused
  std::uint32_t holder_id = 0;         // the operator holding control of the replay (0 none)
  ReplayMode mode = ReplayMode::kWaiting;
  std::uint8_t last_refusal = 0;  // msg::OperatorRefusal of the last refused datagram
  std::uint16_t reserved = 0;
  double run_to_s = -1.0;  // kRunning toward this recorded time (< 0: to the end)
};
static_assert(sizeof(ReplayState) == 64);
static_assert(offsetof(ReplayState, holder_id) == 48);
static_assert(offsetof(ReplayState, mode) == 52);
static_assert(offsetof(ReplayState, run_to_s) == 56);

// The fields an operator writes (one command each): `step` N runs N releases, `run_to_s` runs
// releases up to and including that recorded time, `to_end` 1 runs on to the end.
struct ReplayControl {
  static constexpr std::uint16_t kTypeId = 191;
  static constexpr const char* kTypeName = "ReplayControl";
  double run_to_s = 0.0;
  std::uint32_t step = 0;
  std::uint8_t to_end = 0;
  std::uint8_t reserved[3] = {};
};
static_assert(sizeof(ReplayControl) == 16);

}  // namespace traverse::record

namespace traverse::msg {

template <>
struct MessageFields<record::ReplayState> {
  static constexpr const char* kName = record::ReplayState::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(record::ReplayState, stamp_ns, "ns", "the last release run"),
      TRAVERSE_MSG_FIELD(record::ReplayState, next_release_ns, "ns",
                         "the release a step runs next; -1 none"),
      TRAVERSE_MSG_FIELD(record::ReplayState, end_ns, "ns", "where the replay ends"),
      TRAVERSE_MSG_FIELD(record::ReplayState, releases, "", "releases run so far"),
      TRAVERSE_MSG_FIELD(record::ReplayState, commands_obeyed, "",
                         "operator commands obeyed (step, run_to_s, to_end)"),
      TRAVERSE_MSG_FIELD(record::ReplayState, commands_refused, "",
                         "datagrams the replay's gate refused"),
      TRAVERSE_MSG_FIELD(record::ReplayState, holder_id, "", "operator holding control; 0 none"),
      TRAVERSE_MSG_FIELD(record::ReplayState, mode, "",
                         "ReplayMode: 0 running, 1 waiting for a step, 2 finished"),
      TRAVERSE_MSG_FIELD(record::ReplayState, last_refusal, "",
                         "OperatorRefusal of the last refused datagram"),
      TRAVERSE_MSG_FIELD(record::ReplayState, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(record::ReplayState, run_to_s, "s",
                         "running toward this recorded time; < 0 the end"),
  };
};

template <>
struct MessageFields<record::ReplayControl> {
  static constexpr const char* kName = record::ReplayControl::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(record::ReplayControl, run_to_s, "s",
                         "run releases up to this recorded time"),
      TRAVERSE_MSG_FIELD(record::ReplayControl, step, "", "run this many releases (1..1000)"),
      TRAVERSE_MSG_FIELD(record::ReplayControl, to_end, "", "1: run on to the end"),
      TRAVERSE_MSG_FIELD(record::ReplayControl, reserved, "", "zero"),
  };
};

}  // namespace traverse::msg
