#include "planning/operator/operator_gate.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace traverse::planning::operator_link {
namespace {

using msg::OperatorRefusal;
using msg::OperatorVerb;

rcs::Nanos seconds_to_nanos(double s) {
  return s > 0.0 ? static_cast<rcs::Nanos>(s * static_cast<double>(rcs::kNanosPerSecond)) : 0;
}

// A zero-terminated name inside its array, or empty when it has no terminator.
std::string_view terminated(const char* chars, std::size_t capacity) {
  const void* end = std::memchr(chars, '\0', capacity);
  if (end == nullptr)
    return {};
  return {chars, static_cast<std::size_t>(static_cast<const char*>(end) - chars)};
}

bool whole_in(double value, double min, double max) {
  return value >= min && value <= max && std::trunc(value) == value;
}

OperatorRefusal refusal_of(rcs::AuthError error) {
  switch (error) {
    case rcs::AuthError::kNone:
      return OperatorRefusal::kNone;
    case rcs::AuthError::kNotAuthenticated:
      return OperatorRefusal::kNotAuthenticated;
    case rcs::AuthError::kUnknownKey:
      return OperatorRefusal::kUnknownKey;
    case rcs::AuthError::kBadMac:
      return OperatorRefusal::kBadMac;
    case rcs::AuthError::kMalformed:
    case rcs::AuthError::kCount:
      break;
  }
  return OperatorRefusal::kMalformed;
}

}  // namespace

bool value_fits(msg::FieldKind kind, double value) {
  if (!std::isfinite(value))
    return false;
  using L8 = std::numeric_limits<std::int8_t>;
  using L16 = std::numeric_limits<std::int16_t>;
  using L32 = std::numeric_limits<std::int32_t>;
  switch (kind) {
    case msg::FieldKind::kU8:
      return whole_in(value, 0, 255);
    case msg::FieldKind::kI8:
      return whole_in(value, L8::min(), L8::max());
    case msg::FieldKind::kU16:
      return whole_in(value, 0, 65535);
    case msg::FieldKind::kI16:
      return whole_in(value, L16::min(), L16::max());
    case msg::FieldKind::kU32:
      return whole_in(value, 0, 4294967295.0);
    case msg::FieldKind::kI32:
      return whole_in(value, L32::min(), L32::max());
    // 64-bit integers: only the values a double holds exactly (|v| <= 2^53).
    case msg::FieldKind::kU64:
      return whole_in(value, 0, 9007199254740992.0);
    case msg::FieldKind::kI64:
      return whole_in(value, -9007199254740992.0, 9007199254740992.0);
    case msg::FieldKind::kF32:
      return std::fabs(value) <= static_cast<double>(std::numeric_limits<float>::max());
    case msg::FieldKind::kF64:
      return true;
    case msg::FieldKind::kBool:
      return value == 0.0 || value == 1.0;
    case msg::FieldKind::kChar:
    case msg::FieldKind::kStruct:
      break;
  }
  return false;
}

bool field_writable(const msg::FieldInfo& field) {
  // Enumerations are refused too: their valid values are named only in prose.
  return field.count == 1 && !field.is_enum && field.kind != msg::FieldKind::kChar &&
         field.kind != msg::FieldKind::kStruct;
}

OperatorGate::OperatorGate(const rcs::WireKey& key, const GateConfig& config,
                           std::span<const rcs::MessageTypeInfo> known_types)
    : key_(key),
      config_(config),
      known_types_(known_types),
      lease_(seconds_to_nanos(config.control_lease_s)),
      link_loss_(seconds_to_nanos(config.stop_on_link_loss_s)) {
  status_.key_id = key.id;
}

bool OperatorGate::add_channel(std::string_view name, std::uint16_t type_id,
                               std::span<const msg::FieldInfo> fields, bool writable) {
  if (channel_count_ == channels_.size() || name.empty() ||
      name.size() >= msg::kOperatorChannelChars)
    return false;
  GateChannel& c = channels_[channel_count_++];
  std::memcpy(c.name.data(), name.data(), name.size());
  c.type_id = type_id;
  c.fields = fields;
  c.writable = writable;
  return true;
}

bool OperatorGate::holds_control(std::uint32_t operator_id, rcs::Nanos now) const {
  return status_.holder_id != 0 && status_.holder_id == operator_id &&
         now - holder_heard_ <= lease_;
}

GateVerdict OperatorGate::refuse(GateVerdict verdict, OperatorRefusal reason, rcs::Nanos now) {
  verdict.refusal = reason;
  ++status_.refused[static_cast<std::size_t>(reason)];
  status_.last_refusal = reason;
  status_.last_refusal_ns = now;
  return verdict;
}

GateVerdict OperatorGate::check(std::span<const std::byte> datagram, rcs::Nanos now) {
  GateVerdict verdict;
  const rcs::AuthResult auth =
      rcs::decode_authenticated(datagram, known_types_, std::span<const rcs::WireKey>(&key_, 1));
  verdict.auth = auth.error;
  verdict.wire = auth.wire.error;
  if (auth.error != rcs::AuthError::kNone)
    return refuse(verdict, refusal_of(auth.error), now);
  // The MAC is right: the counter is the key holder's. Only a counter above every one accepted
  // is fresh; a fresh one is spent even when the command is refused below, so no datagram the
  // vehicle has seen is ever worth replaying.
  if (auth.counter <= status_.last_counter)
    return refuse(verdict, OperatorRefusal::kReplayed, now);
  status_.last_counter = auth.counter;
  if (!rcs::payload_as(auth.wire, verdict.command))
    return refuse(verdict, OperatorRefusal::kWrongType, now);
  const OperatorRefusal refusal = check_command(verdict.command, verdict, now);
  if (refusal != OperatorRefusal::kNone)
    return refuse(verdict, refusal, now);
  apply(verdict.command, now);
  ++status_.accepted;
  status_.last_verb = verdict.command.verb;
  return verdict;
}

msg::OperatorRefusal OperatorGate::check_command(const msg::OperatorCommand& c,
                                                 GateVerdict& verdict, rcs::Nanos now) const {
  const auto verb = static_cast<std::uint16_t>(c.verb);
  if (verb == 0 || verb >= static_cast<std::uint16_t>(OperatorVerb::kCount) || c.reserved != 0 ||
      c.reserved2 != 0 || c.operator_id == 0)
    return OperatorRefusal::kBadVerb;
  // Who may: e-stop from anyone authenticated (safety first); take_control when it is free, its
  // lease ran out, or the sender holds it already; everything else from the holder alone.
  if (c.verb == OperatorVerb::kTakeControl) {
    const bool free = status_.holder_id == 0 || now - holder_heard_ > lease_;
    if (!free && status_.holder_id != c.operator_id)
      return OperatorRefusal::kNotInControl;
  } else if (c.verb != OperatorVerb::kEstop && !holds_control(c.operator_id, now)) {
    return OperatorRefusal::kNotInControl;
  }
  switch (c.verb) {
    case OperatorVerb::kSetMissionGoal:
      if (c.utm_zone < 1 || c.utm_zone > 60 || (c.north != 0 && c.north != 1) ||
          !std::isfinite(c.easting_m) || !std::isfinite(c.northing_m) || c.easting_m < 0.0 ||
          c.easting_m > kUtmMaxEasting || c.northing_m < 0.0 || c.northing_m > kUtmMaxNorthing)
        return OperatorRefusal::kOutOfRange;
      break;
    case OperatorVerb::kBehaviourOverride:
      if (c.behaviour < -1 || c.behaviour >= config_.behaviour_count)
        return OperatorRefusal::kOutOfRange;
      break;
    case OperatorVerb::kWriteBuffer: {
      const std::string_view channel = terminated(c.channel, sizeof c.channel);
      const std::string_view field = terminated(c.field, sizeof c.field);
      const GateChannel* found = nullptr;
      for (std::size_t i = 0; i < channel_count_ && !channel.empty(); ++i) {
        if (terminated(channels_[i].name.data(), channels_[i].name.size()) == channel) {
          found = &channels_[i];
          break;
        }
      }
      if (found == nullptr)
        return OperatorRefusal::kUnknownChannel;
      const msg::FieldInfo* info = nullptr;
      for (const msg::FieldInfo& f : found->fields) {
        if (!field.empty() && field == f.name) {
          info = &f;
          break;
        }
      }
      if (info == nullptr)
        return OperatorRefusal::kUnknownChannel;
      if (!found->writable || !field_writable(*info))
        return OperatorRefusal::kNotWritable;
      if (!value_fits(info->kind, c.value))
        return OperatorRefusal::kOutOfRange;
      verdict.channel = found;
      verdict.field = info;
      break;
    }
    default:
      break;
  }
  return OperatorRefusal::kNone;
}

void OperatorGate::apply(const msg::OperatorCommand& c, rcs::Nanos now) {
  // Any accepted command from the holder renews the lease and shows the link alive.
  if (c.operator_id == status_.holder_id)
    holder_heard_ = now;
  switch (c.verb) {
    case OperatorVerb::kTakeControl:
      status_.holder_id = c.operator_id;
      holder_heard_ = now;
      link_watch_ = true;
      break;
    case OperatorVerb::kReleaseControl:
      status_.holder_id = 0;
      link_watch_ = false;
      break;
    case OperatorVerb::kPause:
      status_.paused = 1;
      break;
    case OperatorVerb::kResume:
      status_.paused = 0;
      status_.link_lost = 0;
      break;
    case OperatorVerb::kEstop:
      status_.estop = 1;
      break;
    case OperatorVerb::kReleaseEstop:
      status_.estop = 0;
      break;
    case OperatorVerb::kBehaviourOverride:
      status_.behaviour_override = c.behaviour;
      break;
    default:
      break;  // start, stop, set_goal, write_buffer, heartbeat: the node's effects
  }
}

bool OperatorGate::tick(rcs::Nanos now) {
  bool changed = false;
  // Link loss is measured from the holder's last command, lease or not: a holder whose lease ran
  // out has gone silent just the same.
  if (link_watch_ && link_loss_ > 0 && now - holder_heard_ > link_loss_) {
    link_watch_ = false;
    status_.link_lost = 1;
    status_.paused = 1;
    changed = true;
  }
  if (status_.holder_id != 0 && now - holder_heard_ > lease_) {
    status_.holder_id = 0;
    changed = true;
  }
  return changed;
}

}  // namespace traverse::planning::operator_link
