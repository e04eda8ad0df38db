#include "drivers/udp/channel_bridge.hpp"

#include <algorithm>

namespace traverse::drivers::udp {

bool ChannelBridgeSender::start(const rcs::ChannelCore& core, UdpSocket& socket,
                                const BridgeSenderConfig& config) {
  const std::size_t max_payload =
      config.key != nullptr ? rcs::kWireMaxAuthenticatedPayload : rcs::kWireMaxPayload;
  if (!core.valid() || !socket.is_open() || core.message_size() > max_payload ||
      config.rate.burst < 1 || config.rate.burst > kBridgeMaxBurst ||
      (config.key != nullptr && config.key->id == 0)) {
    return false;
  }
  core_ = core;
  config_ = config;
  if (config_.max_per_cycle == 0)
    config_.max_per_cycle = core.slot_count();
  const std::size_t words =
      (core.message_size() + sizeof(std::uintptr_t) - 1) / sizeof(std::uintptr_t);
  message_ = std::make_unique<std::uintptr_t[]>(std::max<std::size_t>(words, 1));
  scratch_ = std::make_unique<std::uintptr_t[]>(std::max<std::size_t>(core.scratch_words(), 1));
  datagram_capacity_ = rcs::kWireHeaderSize + core.message_size() +
                       (config.key != nullptr ? rcs::kWireTrailerSize : 0);
  datagram_ = std::make_unique<std::byte[]>(datagram_capacity_);
  next_ = core.first_generation();
  last_datagram_bytes_ = 0;
  encoded_ = 0;
  last_sent_at_ = 0;
  capacity_ = static_cast<std::int64_t>(config.rate.burst) * rcs::kNanosPerSecond;
  tokens_ = capacity_;
  refilled_once_ = false;
  counters_ = BridgeSenderCounters{};
  socket_ = &socket;
  return true;
}

void ChannelBridgeSender::refill(rcs::Nanos now) {
  if (!refilled_once_) {
    refilled_once_ = true;
    last_refill_ = now;
    return;
  }
  const rcs::Nanos elapsed = now - last_refill_;
  if (elapsed <= 0)
    return;
  last_refill_ = now;
  const auto rate = static_cast<std::int64_t>(config_.rate.datagrams_per_second);
  // Past the time to fill the bucket from empty it is simply full; this also keeps the product
  // below from overflowing after a long pause.
  if (elapsed >= capacity_ / rate + 1)
    tokens_ = capacity_;
  else
    tokens_ = std::min(capacity_, tokens_ + elapsed * rate);
}

std::uint32_t ChannelBridgeSender::cycle(rcs::Nanos now) {
  if (socket_ == nullptr)
    return 0;
  const bool limited = config_.rate.datagrams_per_second != 0;
  if (limited)
    refill(now);
  const std::size_t size = core_.message_size();
  std::uint32_t sent = 0;
  for (std::uint32_t i = 0; i < config_.max_per_cycle; ++i) {
    if (core_.generation() == next_)
      break;  // nothing new
    // Leave the message in the channel while waiting: a latest-value channel then sends the
    // newest when a token comes, a queued one keeps its backlog (up to its slot count).
    if (limited && tokens_ < rcs::kNanosPerSecond) {
      ++counters_.rate_limited;
      break;
    }
    const rcs::ReadResult r = core_.read(next_, message_.get(), scratch_.get());
    counters_.missed += r.missed;
    if (r.status == rcs::ReadStatus::kBusy) {
      ++counters_.busy;
      break;
    }
    if (r.status != rcs::ReadStatus::kNew)
      break;
    rcs::WireHeader header;
    header.type_id = core_.type_id();
    header.channel_id = config_.channel_id;
    header.sequence = r.generation;
    header.timestamp = now;
    const std::span<const std::byte> payload(reinterpret_cast<const std::byte*>(message_.get()),
                                             size);
    const std::span<std::byte> out(datagram_.get(), datagram_capacity_);
    std::size_t n = 0;
    if (config_.key == nullptr) {
      n = rcs::encode_datagram(header, payload, out);
    } else if (encoded_ < kBridgeCountersPerEpoch) {
      ++encoded_;
      const std::uint64_t counter =
          (static_cast<std::uint64_t>(config_.counter_epoch) << 32) + encoded_;
      n = rcs::encode_authenticated(header, payload, *config_.key, counter, out);
    } else {
      ++counters_.counters_exhausted;
      continue;  // never reuse a counter: the message is dropped, counted
    }
    if (limited)
      tokens_ -= rcs::kNanosPerSecond;
    const UdpIoResult io =
        socket_->send_to(std::span<const std::byte>(datagram_.get(), n), config_.destination);
    last_datagram_bytes_ = n;
    if (io.status == UdpStatus::kOk) {
      ++counters_.sent;
      ++sent;
      last_sent_at_ = now;
    } else if (io.status == UdpStatus::kWouldBlock) {
      ++counters_.send_would_block;
      break;  // the socket buffer is full; more sends this cycle would fail too
    } else {
      ++counters_.send_errors;
    }
  }
  if (sent == 0 && config_.repeat_after > 0 && last_datagram_bytes_ > 0 &&
      now - last_sent_at_ >= config_.repeat_after &&
      (!limited || tokens_ >= rcs::kNanosPerSecond)) {
    if (limited)
      tokens_ -= rcs::kNanosPerSecond;
    const UdpIoResult io = socket_->send_to(
        std::span<const std::byte>(datagram_.get(), last_datagram_bytes_), config_.destination);
    if (io.status == UdpStatus::kOk)
      ++counters_.repeated;
    last_sent_at_ = now;  // tried: the next repeat one period on, whatever happened
  }
  return sent;
}

bool ChannelBridgeReceiver::start(const rcs::ChannelCore& core, UdpSocket& socket,
                                  const BridgeReceiverConfig& config) {
  if (!core.valid() || !socket.is_open() || config.known_types.empty() ||
      config.max_per_cycle == 0) {
    return false;
  }
  core_ = core;
  config_ = config;
  buffer_ = std::make_unique<std::byte[]>(rcs::kWireMaxDatagram);
  have_sequence_ = false;
  last_sequence_ = 0;
  last_counter_ = 0;
  wire_rejects_.reset();
  counters_ = BridgeReceiverCounters{};
  socket_ = &socket;
  return true;
}

std::uint32_t ChannelBridgeReceiver::cycle() {
  if (socket_ == nullptr)
    return 0;
  std::uint32_t accepted = 0;
  const std::span<std::byte> buffer(buffer_.get(), rcs::kWireMaxDatagram);
  for (std::uint32_t i = 0; i < config_.max_per_cycle; ++i) {
    const UdpIoResult io = socket_->receive(buffer);
    if (io.status == UdpStatus::kWouldBlock)
      break;
    if (io.status == UdpStatus::kError || io.status == UdpStatus::kNotOpen) {
      ++counters_.receive_errors;
      break;
    }
    if (io.status == UdpStatus::kTruncated) {
      wire_rejects_.record(rcs::WireError::kLong);  // larger than any datagram we accept
      continue;
    }
    if (accept(buffer.first(io.bytes), io.peer))
      ++accepted;
  }
  return accepted;
}

bool ChannelBridgeReceiver::right_channel_and_type(const rcs::DecodeResult& d) {
  if (d.header.channel_id != config_.channel_id) {
    ++counters_.wrong_channel;
    return false;
  }
  if (d.type->id != core_.type_id() || d.payload.size() != core_.message_size()) {
    ++counters_.wrong_type;
    return false;
  }
  return true;
}

bool ChannelBridgeReceiver::counter_is_new(std::uint64_t counter, std::uint64_t sequence) {
  if (have_sequence_ && counter == last_counter_) {
    ++counters_.repeated;  // the sender's repeat_after: already in the channel
    return false;
  }
  if (have_sequence_ && counter < last_counter_) {
    ++counters_.replayed;
    return false;
  }
  // A newer epoch is the sender's restart: its channels begin again at their first generation,
  // so the sequence says nothing about loss across it.
  if (have_sequence_ && (counter >> 32) != (last_counter_ >> 32))
    ++counters_.peer_restarts;
  else if (have_sequence_ && sequence > last_sequence_)
    counters_.lost += sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_counter_ = counter;
  last_sequence_ = sequence;
  return true;
}

bool ChannelBridgeReceiver::accept(std::span<const std::byte> datagram, const UdpEndpoint& peer) {
  if (config_.expected_peer.port != 0 && peer != config_.expected_peer) {
    ++counters_.wrong_peer;
    return false;
  }
  if (!config_.keys.empty()) {
    const rcs::AuthResult a =
        rcs::decode_authenticated(datagram, config_.known_types, config_.keys);
    switch (a.error) {
      case rcs::AuthError::kNone:
        break;
      case rcs::AuthError::kMalformed:
        wire_rejects_.record(a.wire.error);
        return false;
      case rcs::AuthError::kNotAuthenticated:
        ++counters_.not_authenticated;
        return false;
      case rcs::AuthError::kUnknownKey:
        ++counters_.unknown_key;
        return false;
      case rcs::AuthError::kBadMac:
      case rcs::AuthError::kCount:
        ++counters_.bad_mac;
        return false;
    }
    wire_rejects_.record(rcs::WireError::kNone);
    if (!right_channel_and_type(a.wire) || !counter_is_new(a.counter, a.wire.header.sequence))
      return false;
    core_.write(a.wire.payload.data());
    ++counters_.accepted;
    return true;
  }
  const rcs::DecodeResult d = rcs::decode_datagram(datagram, config_.known_types);
  wire_rejects_.record(d.error);
  if (d.error != rcs::WireError::kNone || !right_channel_and_type(d))
    return false;
  const std::uint64_t sequence = d.header.sequence;
  if (have_sequence_ && sequence == last_sequence_) {
    ++counters_.repeated;  // already in the channel: not written again
    return false;
  }
  if (have_sequence_ && sequence < last_sequence_) {
    ++counters_.stale;
    return false;
  }
  if (have_sequence_)
    counters_.lost += sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = sequence;
  core_.write(d.payload.data());
  ++counters_.accepted;
  return true;
}

}  // namespace traverse::drivers::udp
