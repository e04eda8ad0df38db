// Messages of the operator link (paper section 6: the OCU gives goals, pauses, stops and writes
// buffers; DESIGN.md sections 4 and 9: every operator command is authenticated and checked before
// any node sees it; docs/security.md): the command an operator station sends, as the payload of an
// authenticated wire datagram, and the link's status the vehicle publishes on "operator.link".
// Fixed layouts, every offset asserted: the operator station builds OperatorCommand byte by byte
// in JavaScript (ocu/), so the layout is a contract (docs/security.md has the table).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/field_info.hpp"

namespace traverse::msg {

// What an operator asks for. The numbers are on the wire: never renumber an entry.
enum class OperatorVerb : std::uint16_t {
  kNone = 0,  // never sent; a command with it is refused as bad_verb
  kTakeControl = 1,
  kReleaseControl = 2,
  kHeartbeat = 3,  // keeps the control lease (and the link) alive
  kStart = 4,
  kSetMissionGoal = 5,  // "set_goal" (msg::kSetGoal is the planner's verb)
  kPause = 6,           // wheels held at zero, the mission goes on
  kResume = 7,
  kStop = 8,   // the supervisor's kStop: the mission ends with the vehicle stopped
  kEstop = 9,  // wheels at zero within 2 comms cycles, latched; obeyed from any operator
  kReleaseEstop = 10,
  kBehaviourOverride = 11,
  kWriteBuffer = 12,
  kCount,
};

inline constexpr const char* kOperatorVerbNames[] = {
    "none",         "take_control", "release_control", "heartbeat",
    "start",        "set_goal",     "pause",           "resume",
    "stop",         "estop",        "release_estop",   "behaviour_override",
    "write_buffer",
};
static_assert(std::size(kOperatorVerbNames) == static_cast<std::size_t>(OperatorVerb::kCount));

constexpr const char* to_string(OperatorVerb verb) {
  const auto i = static_cast<std::size_t>(verb);
  return i < std::size(kOperatorVerbNames) ? kOperatorVerbNames[i] : "invalid";
}

// Why the vehicle refused a command (OperatorLinkStatus::refused is indexed by it). The names are
// what the operator station shows; never renumber an entry.
enum class OperatorRefusal : std::uint8_t {
  kNone = 0,          // accepted
  kMalformed,         // any wire decode error (short, long, magic, version, CRC, flags, length)
  kNotAuthenticated,  // a plain datagram: the authentication flag is clear
  kUnknownKey,        // the key id is not the vehicle's
  kBadMac,            // the MAC does not match: forged, damaged, or another key
  kReplayed,          // the counter is not above the highest accepted (a replay or an old one)
  kWrongType,         // authenticated, but not an OperatorCommand
  kBadVerb,           // a verb this vehicle does not know, or nonzero reserved bytes
  kNotInControl,      // only the operator holding control may send this verb
  kOutOfRange,        // a goal, behaviour or value outside its range, or not finite
  kUnknownChannel,    // write_buffer: no such channel, or no such field in its message
  kNotWritable,       // write_buffer: the channel or field may not be written by an operator
  kCount,
};

inline constexpr const char* kOperatorRefusalNames[] = {
    "none",           "malformed",    "not_authenticated", "unknown_key",
    "bad_mac",        "replayed",     "wrong_type",        "bad_verb",
    "not_in_control", "out_of_range", "unknown_channel",   "not_writable",
};
static_assert(std::size(kOperatorRefusalNames) ==
              static_cast<std::size_t>(OperatorRefusal::kCount));

constexpr const char* to_string(OperatorRefusal refusal) {
  const auto i = static_cast<std::size_t>(refusal);
  return i < std::size(kOperatorRefusalNames) ? kOperatorRefusalNames[i] : "invalid";
}

constexpr std::size_t kOperatorChannelChars = 40;
constexpr std::size_t kOperatorFieldChars = 32;

// One operator command: the payload of an authenticated datagram (docs/security.md). Fields a
// verb does not use are zero.
struct OperatorCommand {
  static constexpr std::uint16_t kTypeId = 170;
  static constexpr const char* kTypeName = "OperatorCommand";
  std::uint32_t operator_id = 0;  // the sender's session id, random, nonzero
  OperatorVerb verb = OperatorVerb::kNone;
  std::uint16_t reserved = 0;
  double easting_m = 0.0;  // set_goal, UTM
  double northing_m = 0.0;
  std::int32_t utm_zone = 0;    // set_goal: 1..60
  std::int32_t north = 0;       // set_goal: 1 north, 0 south
  std::int32_t behaviour = -1;  // behaviour_override: -1 automatic, else a follower behaviour id
  std::int32_t reserved2 = 0;
  char channel[kOperatorChannelChars] = {};  // write_buffer: channel name, zero-terminated
  char field[kOperatorFieldChars] = {};      // write_buffer: a top-level field of its message
  double value = 0.0;                        // write_buffer: the new value
};
static_assert(sizeof(OperatorCommand) == 120);
static_assert(offsetof(OperatorCommand, operator_id) == 0);
static_assert(offsetof(OperatorCommand, verb) == 4);
static_assert(offsetof(OperatorCommand, reserved) == 6);
static_assert(offsetof(OperatorCommand, easting_m) == 8);
static_assert(offsetof(OperatorCommand, northing_m) == 16);
static_assert(offsetof(OperatorCommand, utm_zone) == 24);
static_assert(offsetof(OperatorCommand, north) == 28);
static_assert(offsetof(OperatorCommand, behaviour) == 32);
static_assert(offsetof(OperatorCommand, reserved2) == 36);
static_assert(offsetof(OperatorCommand, channel) == 40);
static_assert(offsetof(OperatorCommand, field) == 80);
static_assert(offsetof(OperatorCommand, value) == 112);

template <>
struct MessageFields<OperatorCommand> {
  static constexpr const char* kName = OperatorCommand::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(OperatorCommand, operator_id, "", "sender's session id, nonzero"),
      TRAVERSE_MSG_FIELD(OperatorCommand, verb, "",
                         "OperatorVerb: 1 take_control, 2 release_control, 3 heartbeat, 4 start, "
                         "5 set_goal, 6 pause, 7 resume, 8 stop, 9 estop, 10 release_estop, "
                         "11 behaviour_override, 12 write_buffer"),
      TRAVERSE_MSG_FIELD(OperatorCommand, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(OperatorCommand, easting_m, "m", "set_goal: UTM easting"),
      TRAVERSE_MSG_FIELD(OperatorCommand, northing_m, "m", "set_goal: UTM northing"),
      TRAVERSE_MSG_FIELD(OperatorCommand, utm_zone, "", "set_goal: UTM zone 1..60"),
      TRAVERSE_MSG_FIELD(OperatorCommand, north, "", "set_goal: 1 north, 0 south"),
      TRAVERSE_MSG_FIELD(OperatorCommand, behaviour, "",
                         "behaviour_override: -1 automatic, else a follower behaviour id"),
      TRAVERSE_MSG_FIELD(OperatorCommand, reserved2, "", "zero"),
      TRAVERSE_MSG_FIELD(OperatorCommand, channel, "", "write_buffer: channel name"),
      TRAVERSE_MSG_FIELD(OperatorCommand, field, "", "write_buffer: top-level field name"),
      TRAVERSE_MSG_FIELD(OperatorCommand, value, "", "write_buffer: the new value"),
  };
};
static_assert(layout_complete<OperatorCommand>());

constexpr std::size_t kOperatorRefusalCount = static_cast<std::size_t>(OperatorRefusal::kCount);

// The operator link's state, on "operator.link": written whenever it changes and at least once a
// second, so an operator station sees each verdict and can catch its counter up (last_counter).
struct OperatorLinkStatus {
  static constexpr std::uint16_t kTypeId = 171;
  static constexpr const char* kTypeName = "OperatorLinkStatus";
  std::int64_t stamp_ns = 0;
  std::uint64_t accepted = 0;                         // commands obeyed since start-up
  std::uint64_t refused[kOperatorRefusalCount] = {};  // by OperatorRefusal; [0] (none) stays 0
  std::uint64_t last_counter = 0;        // the highest counter accepted (kept across restarts)
  std::int64_t last_refusal_ns = 0;      // when the last refusal happened (0: none yet)
  std::uint32_t holder_id = 0;           // operator_id holding control, 0 none
  std::uint32_t key_id = 0;              // the vehicle's key id
  std::int32_t behaviour_override = -1;  // -1 automatic
  OperatorVerb last_verb = OperatorVerb::kNone;  // of the last accepted command
  OperatorRefusal last_refusal = OperatorRefusal::kNone;
  std::uint8_t estop = 0;      // 1: e-stop latched (until release_estop)
  std::uint8_t paused = 0;     // 1: paused (until resume)
  std::uint8_t link_lost = 0;  // 1: the holder was silent past stop_on_link_loss_s (paused)
  std::uint8_t reserved[6] = {};
};
static_assert(sizeof(OperatorLinkStatus) == 152);

template <>
struct MessageFields<OperatorLinkStatus> {
  static constexpr const char* kName = OperatorLinkStatus::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, stamp_ns, "ns", "cycle that wrote it"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, accepted, "count", "commands obeyed since start-up"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, refused, "count",
                         "refused commands by OperatorRefusal: 0 none, 1 malformed, 2 "
                         "not_authenticated, 3 unknown_key, 4 bad_mac, 5 replayed, 6 wrong_type, "
                         "7 bad_verb, 8 not_in_control, 9 out_of_range, 10 unknown_channel, 11 "
                         "not_writable"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, last_counter, "",
                         "highest counter accepted; send at least this + 1"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, last_refusal_ns, "ns", "time of the last refusal"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, holder_id, "", "operator holding control, 0 none"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, key_id, "", "the vehicle's key id"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, behaviour_override, "",
                         "-1 automatic, else the behaviour the follower is held to"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, last_verb, "",
                         "OperatorVerb of the last accepted command"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, last_refusal, "",
                         "OperatorRefusal of the last refused command"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, estop, "", "1: e-stop latched"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, paused, "", "1: paused"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, link_lost, "",
                         "1: the holder fell silent past stop_on_link_loss_s"),
      TRAVERSE_MSG_FIELD(OperatorLinkStatus, reserved, "", "zero"),
  };
};
static_assert(layout_complete<OperatorLinkStatus>());

// What the operator asked of the control loop, on "operator.state" (latest value): read by BG0
// comms every cycle (estop, paused: wheels at zero) and by the BG1 follower (behaviour_override).
// Written only by the operator link node.
struct OperatorState {
  static constexpr std::uint16_t kTypeId = 178;  // 172..177 left to the other parts of issue 27
  static constexpr const char* kTypeName = "OperatorState";
  std::int64_t stamp_ns = 0;
  std::uint8_t estop = 0;   // 1: wheels at zero, latched until release_estop
  std::uint8_t paused = 0;  // 1: wheels at zero until resume (or the holder is heard again)
  std::uint8_t reserved[2] = {};
  std::int32_t behaviour_override = -1;  // -1 automatic, else a behaviours::Behaviour id
};
static_assert(sizeof(OperatorState) == 16);

template <>
struct MessageFields<OperatorState> {
  static constexpr const char* kName = OperatorState::kTypeName;
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(OperatorState, stamp_ns, "ns", "cycle that wrote it"),
      TRAVERSE_MSG_FIELD(OperatorState, estop, "", "1: e-stop latched, wheels at zero"),
      TRAVERSE_MSG_FIELD(OperatorState, paused, "", "1: paused, wheels at zero"),
      TRAVERSE_MSG_FIELD(OperatorState, reserved, "", "zero"),
      TRAVERSE_MSG_FIELD(OperatorState, behaviour_override, "",
                         "-1 automatic, else the follower's behaviour id"),
  };
};
static_assert(layout_complete<OperatorState>());

}  // namespace traverse::msg
