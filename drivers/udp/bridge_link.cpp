#include "drivers/udp/bridge_link.hpp"

#include <cstdio>
#include <cstring>

#include "firmware_like/rcs/wire.hpp"

namespace traverse::drivers::udp {
namespace {

// Room for a few cycles of every channel between two 50 Hz drains (the kernel may cap it at
// net.core.rmem_max; the socket still works, with less slack).
constexpr int kSocketBufferBytes = 4 * 1024 * 1024;

std::string endpoint_text(const UdpEndpoint& endpoint) {
  char text[24];
  format_endpoint(endpoint, text);
  return text;
}

}  // namespace

bool BridgeLink::open(const UdpEndpoint& local, std::string& error) {
  UdpSocketOptions options;
  options.receive_buffer_bytes = kSocketBufferBytes;
  options.send_buffer_bytes = kSocketBufferBytes;
  const UdpOpenResult r = socket_.open(local, options);
  if (!r.ok()) {
    error = endpoint_text(local) + ": " + to_string(r.error) +
            (r.errno_value != 0 ? std::string(": ") + std::strerror(r.errno_value) : "");
    return false;
  }
  buffer_ = std::make_unique<std::byte[]>(rcs::kWireMaxDatagram);
  return true;
}

bool BridgeLink::add_sender(const std::string& name, const rcs::ChannelCore& core,
                            const BridgeSenderConfig& config, std::string& error) {
  auto sender = std::make_unique<Sender>();
  sender->name = name;
  if (!socket_.is_open() || !sender->bridge.start(core, socket_, config)) {
    error = "channel " + name + " (" + std::to_string(core.message_size()) +
            " bytes a message): cannot be bridged to " + endpoint_text(config.destination) +
            (core.message_size() > rcs::kWireMaxPayload
                 ? ": larger than one datagram's payload (" + std::to_string(rcs::kWireMaxPayload) +
                       " bytes)"
                 : "");
    return false;
  }
  senders_.push_back(std::move(sender));
  return true;
}

bool BridgeLink::add_receiver(const std::string& name, const rcs::ChannelCore& core,
                              const BridgeReceiverConfig& config, std::string& error) {
  for (const auto& r : receivers_) {
    if (r->channel_id == config.channel_id) {
      error = "channel " + name + ": channel id " + std::to_string(config.channel_id) +
              " already has a receiver (" + r->name + ")";
      return false;
    }
  }
  auto receiver = std::make_unique<Receiver>();
  receiver->name = name;
  receiver->channel_id = config.channel_id;
  if (!socket_.is_open() || !receiver->bridge.start(core, socket_, config)) {
    error = "channel " + name + ": cannot receive it";
    return false;
  }
  receivers_.push_back(std::move(receiver));
  return true;
}

void BridgeLink::cycle(rcs::Nanos now, std::uint32_t max_datagrams) {
  if (!socket_.is_open())
    return;
  const std::span<std::byte> buffer(buffer_.get(), rcs::kWireMaxDatagram);
  for (std::uint32_t i = 0; i < max_datagrams; ++i) {
    const UdpIoResult io = socket_.receive(buffer);
    if (io.status == UdpStatus::kWouldBlock)
      break;
    if (io.status == UdpStatus::kTruncated) {
      ++counters_.truncated;
      continue;
    }
    if (io.status != UdpStatus::kOk) {
      ++counters_.receive_errors;
      break;
    }
    // Routed by the channel id alone; the receiver then checks everything (peer first).
    Receiver* to = nullptr;
    if (io.bytes >= rcs::kWireHeaderSize) {
      const std::uint16_t id = rcs::load_le16(buffer_.get() + rcs::kWireOffsetChannelId);
      for (const auto& r : receivers_) {
        if (r->channel_id == id) {
          to = r.get();
          break;
        }
      }
    }
    if (to == nullptr) {
      ++counters_.unrouted;
      continue;
    }
    const std::span<const std::byte> datagram = buffer.first(io.bytes);
    const std::uint64_t stale_before = to->bridge.counters().stale;
    bool accepted = to->bridge.accept(datagram, io.peer);
    if (!accepted && to->bridge.counters().stale > stale_before &&
        now - to->last_accepted_at >= kPeerRestartQuiet) {
      to->bridge.reset_sequence();
      accepted = to->bridge.accept(datagram, io.peer);
      ++to->peer_restarts;
    }
    if (accepted)
      to->last_accepted_at = now;
  }
  for (const auto& s : senders_)
    s->bridge.cycle(now);
}

std::uint64_t BridgeLink::refused() const {
  std::uint64_t n = counters_.unrouted + counters_.truncated;
  for (const auto& r : receivers_) {
    n += r->bridge.counters().rejected() + r->bridge.wire_rejects().total();
  }
  return n;
}

std::string BridgeLink::report() const {
  std::string out;
  char line[384];
  for (const auto& s : senders_) {
    const BridgeSenderCounters& c = s->bridge.counters();
    std::snprintf(line, sizeof line, "bridge send %-20s sent %llu repeated %llu dropped %llu\n",
                  s->name.c_str(), static_cast<unsigned long long>(c.sent),
                  static_cast<unsigned long long>(c.repeated),
                  static_cast<unsigned long long>(c.dropped()));
    out += line;
  }
  for (const auto& r : receivers_) {
    const BridgeReceiverCounters& c = r->bridge.counters();
    const std::uint64_t bad_format = r->bridge.wire_rejects().total();
    std::snprintf(
        line, sizeof line,
        "bridge recv %-20s accepted %llu repeats %llu peer restarts %llu lost %llu refused: "
        "wrong peer %llu, bad format %llu, wrong channel/type %llu, stale %llu, "
        "not authenticated %llu, unknown key %llu, bad MAC %llu, replayed %llu\n",
        r->name.c_str(), static_cast<unsigned long long>(c.accepted),
        static_cast<unsigned long long>(c.repeated),
        static_cast<unsigned long long>(r->peer_restarts + c.peer_restarts),
        static_cast<unsigned long long>(c.lost), static_cast<unsigned long long>(c.wrong_peer),
        static_cast<unsigned long long>(bad_format),
        static_cast<unsigned long long>(c.wrong_channel + c.wrong_type),
        static_cast<unsigned long long>(c.stale),
        static_cast<unsigned long long>(c.not_authenticated),
        static_cast<unsigned long long>(c.unknown_key), static_cast<unsigned long long>(c.bad_mac),
        static_cast<unsigned long long>(c.replayed));
    out += line;
  }
  std::snprintf(line, sizeof line, "bridge link: unrouted %llu, truncated %llu, errors %llu\n",
                static_cast<unsigned long long>(counters_.unrouted),
                static_cast<unsigned long long>(counters_.truncated),
                static_cast<unsigned long long>(counters_.receive_errors));
  out += line;
  return out;
}

}  // namespace traverse::drivers::udp
