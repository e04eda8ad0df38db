#include "planning/bg2_operator/operator_link_node.hpp"

#include <cstring>
#include <filesystem>

namespace traverse::planning::nodes {
namespace {

using msg::OperatorVerb;

void store_field(std::byte* message, const msg::FieldInfo& field, double value) {
  // value_fits has checked the value against the field's type.
  std::byte* p = message + field.offset;
  const auto put = [p](auto v) { std::memcpy(p, &v, sizeof v); };
  switch (field.kind) {
    case msg::FieldKind::kU8:
      put(static_cast<std::uint8_t>(value));
      break;
    case msg::FieldKind::kI8:
      put(static_cast<std::int8_t>(value));
      break;
    case msg::FieldKind::kU16:
      put(static_cast<std::uint16_t>(value));
      break;
    case msg::FieldKind::kI16:
      put(static_cast<std::int16_t>(value));
      break;
    case msg::FieldKind::kU32:
      put(static_cast<std::uint32_t>(value));
      break;
    case msg::FieldKind::kI32:
      put(static_cast<std::int32_t>(value));
      break;
    case msg::FieldKind::kU64:
      put(static_cast<std::uint64_t>(value));
      break;
    case msg::FieldKind::kI64:
      put(static_cast<std::int64_t>(value));
      break;
    case msg::FieldKind::kF32:
      put(static_cast<float>(value));
      break;
    case msg::FieldKind::kF64:
      put(value);
      break;
    case msg::FieldKind::kBool:
      put(value != 0.0);
      break;
    case msg::FieldKind::kChar:
    case msg::FieldKind::kStruct:
      break;
  }
}

// Everything but the stamp: what an operator station wants to hear about at once.
bool same_status(const msg::OperatorLinkStatus& a, const msg::OperatorLinkStatus& b) {
  msg::OperatorLinkStatus x = a, y = b;
  x.stamp_ns = y.stamp_ns = 0;
  return std::memcmp(&x, &y, sizeof x) == 0;
}

}  // namespace

rcs::SavedResult load_operator_counter(const std::string& path, std::uint32_t key_id,
                                       std::uint64_t& counter) {
  std::array<std::byte, kOperatorCounterPayload> payload{};
  rcs::SavedResult r =
      rcs::load_file(path, rcs::SavedKind::kOperatorCounter, kOperatorCounterVersion, payload);
  if (!r.ok())
    return r;
  if (r.payload_length != kOperatorCounterPayload)
    return rcs::bad_payload(path, "not 16 bytes");
  // The mark of another key says nothing about this one (a new key starts from 0).
  counter = rcs::load_le32(payload.data()) == key_id ? rcs::load_le64(payload.data() + 8) : 0;
  return r;
}

OperatorLinkNode::OperatorLinkNode(const rcs::WireKey& key, const OperatorLinkConfig& config,
                                   std::span<const rcs::MessageTypeInfo> known_types)
    : config_(config),
      known_types_(known_types),
      gate_(key, config.gate, known_types),
      key_id_(key.id) {
  state_.behaviour_override = -1;
}

bool OperatorLinkNode::open(std::string& error) {
  if (!config_.counter_file.empty()) {
    std::error_code ec;
    const bool present = std::filesystem::exists(config_.counter_file, ec);
    if (ec) {
      error = config_.counter_file + ": cannot check: " + ec.message();
      return false;
    }
    if (present) {
      std::uint64_t counter = 0;
      const rcs::SavedResult loaded = load_operator_counter(config_.counter_file, key_id_, counter);
      if (!loaded.ok()) {
        // Starting from 0 would let every command ever sent be replayed: refuse to start.
        error = std::string(loaded.what()) + " (remove it only if the key is replaced too)";
        return false;
      }
      gate_.restore_counter(counter);
      saved_counter_ = counter;
    }
  }
  const drivers::udp::UdpOpenResult opened = socket_.open(config_.listen);
  if (!opened.ok()) {
    error = "operator listen " + config_.listen + ": " + drivers::udp::to_string(opened.error) +
            (opened.errno_value != 0 ? std::string(" (") + std::strerror(opened.errno_value) + ")"
                                     : std::string());
    return false;
  }
  published_ = gate_.status();
  return true;
}

bool OperatorLinkNode::use_saver(rcs::BackgroundSaver& saver) {
  slot_ = saver.add_slot("operator counter", kOperatorCounterPayload);
  if (!slot_.valid())
    return false;
  saver_ = &saver;
  return true;
}

bool OperatorLinkNode::add_channel(std::string_view name, std::uint16_t type_id,
                                   std::span<const msg::FieldInfo> fields,
                                   rcs::ChannelCore* writer) {
  if (writer != nullptr && writable_count_ == writable_.size())
    return false;
  if (!gate_.add_channel(name, type_id, fields, writer != nullptr))
    return false;
  if (writer != nullptr) {
    Writable& w = writable_[writable_count_++];
    std::memcpy(w.name.data(), name.data(), name.size());  // the gate checked its length
    w.core = writer;
    w.message = std::make_unique<std::byte[]>(writer->message_size());
    std::memset(w.message.get(), 0, writer->message_size());
  }
  return true;
}

void OperatorLinkNode::obey(const operator_link::GateVerdict& verdict) {
  const msg::OperatorCommand& c = verdict.command;
  switch (c.verb) {
    case OperatorVerb::kStart:
      start_pending_ = true;
      break;
    case OperatorVerb::kStop:
      stop_pending_ = true;
      break;
    case OperatorVerb::kSetMissionGoal:
      goal_ = msg::GoalArgs{c.easting_m, c.northing_m, c.utm_zone, c.north != 0};
      goal_pending_ = true;
      break;
    case OperatorVerb::kWriteBuffer:
      // The gate accepts only channels added with a writer, so one of these matches.
      for (std::size_t i = 0; i < writable_count_; ++i) {
        Writable& w = writable_[i];
        if (w.name == verdict.channel->name) {
          store_field(w.message.get(), *verdict.field, c.value);
          w.core->write(w.message.get());
          break;
        }
      }
      break;
    default:
      break;  // the gate's own state (control, e-stop, pause, override) is published below
  }
}

void OperatorLinkNode::run_pending() {
  if (supervisor_ == nullptr) {
    start_pending_ = stop_pending_ = goal_pending_ = false;
    return;
  }
  // A goal before a start, so a start after set_goal drives to the new goal.
  if (goal_pending_)
    goal_pending_ = !supervisor_->set_goal(goal_);
  if (start_pending_)
    start_pending_ = !supervisor_->start();
  if (stop_pending_)
    stop_pending_ = !supervisor_->stop();
  if (goal_pending_ || start_pending_ || stop_pending_)
    ++counters_.effects_retried;
}

std::size_t OperatorLinkNode::encode_counter(std::span<std::byte> buffer) {
  if (buffer.size() < kOperatorCounterPayload)
    return 0;
  rcs::store_le32(buffer.data(), key_id_);
  rcs::store_le32(buffer.data() + 4, 0);
  rcs::store_le64(buffer.data() + 8, gate_.last_counter());
  return kOperatorCounterPayload;
}

void OperatorLinkNode::save_counter() {
  if (saver_ == nullptr || config_.counter_file.empty())
    return;
  rcs::SavedResult result;
  if (saver_->take_result(slot_, result) && !result.ok())
    ++counters_.counter_save_failures;
  if (gate_.last_counter() == saved_counter_)
    return;
  const std::span<std::byte> buffer = saver_->claim(slot_);
  if (buffer.empty())
    return;  // the last save is still being written: the next cycle saves the newer mark
  const std::size_t n = encode_counter(buffer);
  if (saver_->commit(slot_, config_.counter_file, rcs::SavedKind::kOperatorCounter,
                     kOperatorCounterVersion, n) == rcs::SaveSubmit::kQueued) {
    saved_counter_ = gate_.last_counter();
    ++counters_.counter_saves;
  } else {
    ++counters_.counter_save_failures;
  }
}

void OperatorLinkNode::run_cycle(const rcs::CycleContext& context) {
  const rcs::Nanos now = context.now;
  // READ and DECIDE: each datagram through the gate, in arrival order.
  gate_.tick(now);
  for (int i = 0; i < config_.max_datagrams_per_cycle; ++i) {
    const drivers::udp::UdpIoResult got = socket_.receive(datagram_);
    if (got.status == drivers::udp::UdpStatus::kWouldBlock ||
        got.status == drivers::udp::UdpStatus::kNotOpen)
      break;
    if (got.status == drivers::udp::UdpStatus::kError) {
      ++counters_.receive_errors;
      break;
    }
    ++counters_.datagrams;
    std::span<const std::byte> bytes(datagram_.data(), got.bytes);
    if (got.status == drivers::udp::UdpStatus::kTruncated) {
      // Too long to be a command: refused as malformed (the cut bytes cannot be right).
      ++counters_.truncated;
      bytes = bytes.first(0);
    }
    const operator_link::GateVerdict verdict = gate_.check(bytes, now);
    if (verdict.accepted())
      obey(verdict);
  }
  run_pending();
  // WRITE: what the control loop obeys, every cycle (BG0 comms reads it in this same release).
  state_.stamp_ns = now;
  state_.estop = gate_.estop() ? 1 : 0;
  state_.paused = gate_.paused() ? 1 : 0;
  state_.behaviour_override = gate_.behaviour_override();
  if (state_out_.valid())
    state_out_.write(state_);
  const msg::OperatorLinkStatus& status = gate_.status();
  if (!same_status(status, published_) || published_at_ < 0 ||
      now - published_at_ >= kOperatorStatusPeriod) {
    published_ = status;
    published_.stamp_ns = now;
    published_at_ = now;
    if (link_out_.valid())
      link_out_.write(published_);
  }
  save_counter();
}

}  // namespace traverse::planning::nodes
