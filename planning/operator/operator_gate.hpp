// The operator gate (paper section 6: the operator gives goals, pauses, stops and writes buffers;
// DESIGN.md sections 4 and 9: every operator command is checked before any node sees it;
// docs/security.md): the plain algorithm that turns one received datagram and the time into an
// accepted OperatorCommand or the reason it is refused. It holds the key, the counter's
// high-water mark, who holds control and until when, and what the operator asked of the control
// loop (e-stop, pause, behaviour override). No channels, sockets or threads; nothing allocates
// after construction and nothing throws. The operator link node (planning/bg2_operator) owns one.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware_like/msg/field_info.hpp"
#include "firmware_like/msg/operator_messages.hpp"
#include "firmware_like/rcs/message_type.hpp"
#include "firmware_like/rcs/time.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::planning::operator_link {

// Channels the gate knows by name (the controller has about thirty).
constexpr std::size_t kGateMaxChannels = 96;
// UTM coordinates outside these are no place on Earth in any zone.
constexpr double kUtmMaxEasting = 1.0e6;
constexpr double kUtmMaxNorthing = 1.0e7;

struct GateConfig {
  double control_lease_s = 10.0;     // control held without a command this long is released
  double stop_on_link_loss_s = 0.0;  // > 0: pause when the holder is silent this long
  int behaviour_count = 0;           // behaviour_override takes -1 or 0..behaviour_count - 1
};

// A channel of the controller as write_buffer sees it: its name, its message's field table and
// whether an operator may write it (listed in the vehicle file's [operator] writable).
struct GateChannel {
  std::array<char, msg::kOperatorChannelChars> name{};
  std::uint16_t type_id = 0;
  std::span<const msg::FieldInfo> fields;
  bool writable = false;
};

struct GateVerdict {
  msg::OperatorRefusal refusal = msg::OperatorRefusal::kNone;
  msg::OperatorCommand command;           // accepted: what to obey
  const GateChannel* channel = nullptr;   // write_buffer accepted: the channel...
  const msg::FieldInfo* field = nullptr;  // ...and the field to write
  rcs::AuthError auth = rcs::AuthError::kNone;
  rcs::WireError wire = rcs::WireError::kNone;  // with kMalformed: which decode error
  bool accepted() const { return refusal == msg::OperatorRefusal::kNone; }
};

// Whether `value` fits a numeric scalar field of `kind` exactly (finite, whole for integers,
// inside the type's range; bool 0 or 1).
bool value_fits(msg::FieldKind kind, double value);
// A numeric scalar top-level field: the only kind write_buffer may change.
bool field_writable(const msg::FieldInfo& field);

class OperatorGate {
 public:
  OperatorGate(const rcs::WireKey& key, const GateConfig& config,
               std::span<const rcs::MessageTypeInfo> known_types);

  // Start-up: a channel write_buffer may name. False when the table is full or the name does not
  // fit OperatorCommand::channel.
  bool add_channel(std::string_view name, std::uint16_t type_id,
                   std::span<const msg::FieldInfo> fields, bool writable);
  // Start-up: the high-water mark kept from the last run (only counters above it are accepted).
  void restore_counter(std::uint64_t last_counter) { status_.last_counter = last_counter; }

  // Checks one datagram received at `now` and, when accepted, applies what it does to the gate's
  // own state (control, e-stop, pause, override). Every call is counted in status().
  GateVerdict check(std::span<const std::byte> datagram, rcs::Nanos now);
  // Every cycle: releases an expired lease and pauses on link loss. True when the state changed.
  bool tick(rcs::Nanos now);

  // The link's status as published on "operator.link" (stamp left to the caller).
  const msg::OperatorLinkStatus& status() const { return status_; }
  std::uint64_t last_counter() const { return status_.last_counter; }
  std::uint32_t holder() const { return status_.holder_id; }
  bool estop() const { return status_.estop != 0; }
  bool paused() const { return status_.paused != 0; }
  std::int32_t behaviour_override() const { return status_.behaviour_override; }
  std::uint64_t refused(msg::OperatorRefusal reason) const {
    return status_.refused[static_cast<std::size_t>(reason)];
  }

 private:
  GateVerdict refuse(GateVerdict verdict, msg::OperatorRefusal reason, rcs::Nanos now);
  msg::OperatorRefusal check_command(const msg::OperatorCommand& command, GateVerdict& verdict,
                                     rcs::Nanos now) const;
  bool holds_control(std::uint32_t operator_id, rcs::Nanos now) const;
  void apply(const msg::OperatorCommand& command, rcs::Nanos now);

  rcs::WireKey key_;
  GateConfig config_;
  std::span<const rcs::MessageTypeInfo> known_types_;
  rcs::Nanos lease_;
  rcs::Nanos link_loss_;
  std::array<GateChannel, kGateMaxChannels> channels_{};
  std::size_t channel_count_ = 0;
  rcs::Nanos holder_heard_ = 0;  // the last accepted command from the holder
  bool link_watch_ = false;      // armed by take_control, disarmed by release_control
  msg::OperatorLinkStatus status_;
};

}  // namespace traverse::planning::operator_link
