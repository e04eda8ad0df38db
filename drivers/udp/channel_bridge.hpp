// A UDP bridge carries one channel to another board or to the OCU (DESIGN.md section 4; NML's
// role, paper section 2.1): the sender sends each new message as one wire datagram within a token
// bucket rate; the receiver checks it and writes the far channel. With a key (the board split
// always has one; docs/security.md "The channel bridge") every datagram carries the
// authentication trailer, and the receiver accepts only a right MAC with a counter above the last
// accepted. Buffers are sized at start(); cycles never allocate, block or throw. See docs/udp.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "drivers/udp/udp_socket.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/message_type.hpp"
#include "firmware_like/rcs/time.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::drivers::udp {

// Token bucket: `datagrams_per_second` tokens a second, at most `burst` saved up; it starts full.
struct BridgeRateLimit {
  std::uint32_t datagrams_per_second = 0;  // 0: unlimited
  std::uint32_t burst = 1;                 // 1 .. kBridgeMaxBurst
};
constexpr std::uint32_t kBridgeMaxBurst = 1'000'000;

struct BridgeSenderConfig {
  std::uint16_t channel_id = 0;
  UdpEndpoint destination{};
  BridgeRateLimit rate{};
  // At most this many datagrams per cycle, so one cycle's time stays bounded; 0: the slot count.
  std::uint32_t max_per_cycle = 0;
  // > 0: when nothing new has been sent for this long, send the last datagram again (same
  // sequence), so that a receiver that started late or restarted gets the channel's latest
  // message (a command sent before the other board was up, say); a receiver that has it counts
  // the repeat and ignores it. 0: never.
  rcs::Nanos repeat_after = 0;
  // Set: every datagram carries the authentication trailer under this key (not copied: it must
  // outlive the sender), with the counter (counter_epoch << 32) + the datagrams encoded since
  // start (1, 2, ...). The epoch must grow from one start of the sender to the next
  // (rcs::next_counter_epoch), so that a receiver that kept running takes the new datagrams and
  // refuses the old ones. Null: plain datagrams (CRC only).
  const rcs::WireKey* key = nullptr;
  std::uint32_t counter_epoch = 0;
};

// An epoch's counters run out after 2^32 - 1 datagrams (2.7 years at 50 Hz): the sender then
// stops and counts, rather than reuse a counter.
constexpr std::uint64_t kBridgeCountersPerEpoch = 0xFFFFFFFFull;

struct BridgeSenderCounters {
  std::uint64_t sent = 0;
  // Overwritten in the channel before the bridge could read them (a latest-value channel that is
  // written faster than the rate limit; a queued one overrun while waiting for tokens).
  std::uint64_t missed = 0;
  std::uint64_t send_would_block = 0;  // socket buffer full: the message is dropped
  std::uint64_t send_errors = 0;
  std::uint64_t rate_limited = 0;        // cycles that ended with a message waiting for a token
  std::uint64_t busy = 0;                // reads that lost to the writer (retried next cycle)
  std::uint64_t repeated = 0;            // last datagrams sent again (repeat_after)
  std::uint64_t counters_exhausted = 0;  // messages not sent: the epoch's counters ran out
  std::uint64_t dropped() const {
    return missed + send_would_block + send_errors + counters_exhausted;
  }
};

class ChannelBridgeSender {
 public:
  // Start-up: binds to `core` (valid) and `socket` (open; must outlive the sender) and allocates
  // the message, scratch and datagram buffers. False when an argument is unusable.
  bool start(const rcs::ChannelCore& core, UdpSocket& socket, const BridgeSenderConfig& config);
  bool started() const { return socket_ != nullptr; }

  // Cycle path: sends what is new since the last cycle, within the rate limit. `now` drives the
  // token bucket and becomes each datagram's timestamp. Returns the datagrams sent.
  std::uint32_t cycle(rcs::Nanos now);

  const BridgeSenderCounters& counters() const { return counters_; }
  std::size_t datagram_capacity() const { return datagram_capacity_; }

 private:
  void refill(rcs::Nanos now);

  rcs::ChannelCore core_{};
  UdpSocket* socket_ = nullptr;
  BridgeSenderConfig config_{};
  std::uint64_t next_ = 0;  // reader cursor into core_
  std::unique_ptr<std::uintptr_t[]> message_;
  std::unique_ptr<std::uintptr_t[]> scratch_;
  std::unique_ptr<std::byte[]> datagram_;
  std::size_t datagram_capacity_ = 0;
  std::size_t last_datagram_bytes_ = 0;  // the last one encoded, still in datagram_
  std::uint64_t encoded_ = 0;            // datagrams encoded since start (the counter's low part)
  rcs::Nanos last_sent_at_ = 0;
  // Tokens in units of 1/kNanosPerSecond datagram, so integer refills are exact.
  std::int64_t tokens_ = 0;
  std::int64_t capacity_ = 0;
  rcs::Nanos last_refill_ = 0;
  bool refilled_once_ = false;
  BridgeSenderCounters counters_{};
};

struct BridgeReceiverConfig {
  std::uint16_t channel_id = 0;
  // The catalog decode_datagram checks type ids against; not copied, so it must outlive the
  // receiver (normally a static type_table()).
  std::span<const rcs::MessageTypeInfo> known_types{};
  // Port 0: accept from anyone; otherwise only from this address and port (spoofable: the MAC
  // below is the defence, this only keeps another board's datagrams out).
  UdpEndpoint expected_peer{};
  std::uint32_t max_per_cycle = 64;  // datagrams drained per cycle at most
  // Non-empty: only authenticated datagrams under one of these keys are accepted, each with a
  // counter above the last accepted one (not copied: they must outlive the receiver). Empty:
  // plain datagrams, checked by CRC and sequence alone.
  std::span<const rcs::WireKey> keys{};
};

struct BridgeReceiverCounters {
  std::uint64_t accepted = 0;       // written into the local channel
  std::uint64_t wrong_peer = 0;     // from an address other than expected_peer
  std::uint64_t wrong_channel = 0;  // decoded, but for another channel id
  std::uint64_t wrong_type = 0;     // decoded, a known type, but not this channel's
  std::uint64_t stale = 0;          // sequence below the last accepted: reordered or replayed
  std::uint64_t repeated = 0;       // the last accepted sequence (or counter) again: a repeat_after
  std::uint64_t lost = 0;           // sequence numbers skipped between accepted datagrams
  std::uint64_t receive_errors = 0;
  // With keys: refused by the authentication (docs/security.md), and the sender's restarts seen.
  std::uint64_t not_authenticated = 0;  // a plain datagram where keys are required
  std::uint64_t unknown_key = 0;        // a key id none of the keys has
  std::uint64_t bad_mac = 0;            // forged, damaged, or under another key
  std::uint64_t replayed = 0;           // a right MAC with a counter below the last accepted
  std::uint64_t peer_restarts = 0;      // accepted from a newer counter epoch than the last
  std::uint64_t rejected() const {
    return wrong_peer + wrong_channel + wrong_type + stale + not_authenticated + unknown_key +
           bad_mac + replayed;
  }
};

class ChannelBridgeReceiver {
 public:
  // Start-up: binds to `core` (valid; written only by this receiver) and `socket` (open; must
  // outlive the receiver); allocates a kWireMaxDatagram receive buffer.
  bool start(const rcs::ChannelCore& core, UdpSocket& socket, const BridgeReceiverConfig& config);
  bool started() const { return socket_ != nullptr; }

  // Cycle path: drains up to max_per_cycle datagrams. Returns how many were written to the channel.
  std::uint32_t cycle();
  // Cycle path: checks one datagram received elsewhere (a board's one socket shared by all its
  // receivers, drivers/udp/bridge_link.hpp) exactly as cycle() checks its own: the peer, the
  // wire format, the channel id, the type, the sequence. True when written to the channel.
  bool accept(std::span<const std::byte> datagram, const UdpEndpoint& peer);

  // Per WireError reason; count(kNone) counts datagrams that decoded (before the checks below).
  const rcs::WireRejectCounters& wire_rejects() const { return wire_rejects_; }
  const BridgeReceiverCounters& counters() const { return counters_; }
  // After a link timeout or a peer restart: accept the next sequence whatever it is. (Plain
  // datagrams only: with keys the counter alone decides, and nothing resets it.)
  void reset_sequence() { have_sequence_ = false; }
  std::uint64_t last_sequence() const { return last_sequence_; }
  bool authenticated() const { return !config_.keys.empty(); }
  // With keys: the highest counter accepted (0: none yet).
  std::uint64_t last_counter() const { return last_counter_; }

 private:
  rcs::ChannelCore core_{};
  UdpSocket* socket_ = nullptr;
  BridgeReceiverConfig config_{};
  std::unique_ptr<std::byte[]> buffer_;
  // The checks after the wire format (channel, type), shared by both kinds of datagram.
  bool right_channel_and_type(const rcs::DecodeResult& d);
  // With keys: the counter against the last accepted; true when the datagram is to be written.
  bool counter_is_new(std::uint64_t counter, std::uint64_t sequence);

  bool have_sequence_ = false;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t last_counter_ = 0;
  rcs::WireRejectCounters wire_rejects_{};
  BridgeReceiverCounters counters_{};
};

}  // namespace traverse::drivers::udp
