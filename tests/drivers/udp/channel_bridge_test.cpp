// Channel bridge tests over loopback (DESIGN.md section 4, "a UDP bridge carries a channel to
// another board"): 10,000 messages without loss, the token-bucket rate limit, injected bad
// datagrams rejected by reason while good ones flow, zero allocations per cycle on both ends.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "drivers/udp/channel_bridge.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::drivers::udp {
namespace {

struct BridgeTestMessage {
  static constexpr std::uint16_t kTypeId = 910;
  static constexpr const char* kTypeName = "test.BridgeTestMessage";
  std::uint64_t index = 0;
  double value = 0.0;
  std::uint32_t tag = 0;
  std::uint32_t spare = 0;
};
struct OtherMessage {  // known to the receiver, but not what its channel carries
  static constexpr std::uint16_t kTypeId = 911;
  static constexpr const char* kTypeName = "test.OtherMessage";
  std::uint64_t a = 0;
  std::uint64_t b = 0;
};
constexpr auto kKnownTypes = rcs::type_table<BridgeTestMessage, OtherMessage>();
constexpr std::uint16_t kChannelId = 7;

BridgeTestMessage message_number(std::uint64_t i) {
  return BridgeTestMessage{i, 0.5 * static_cast<double>(i), static_cast<std::uint32_t>(i * 7), 0};
}

template <rcs::Message T>
using OwnedChannel = test::LocalChannel<T>;

UdpSocketOptions big_receive_buffer() {
  UdpSocketOptions o;
  o.receive_buffer_bytes = 1 << 20;
  return o;
}

// Loopback delivers within the send call in practice; this bounds the wait if it ever lags.
template <class Done, class Step>
void drain_until(Done done, Step step) {
  for (int i = 0; i < 200 && !done(); ++i) {
    step();
    if (!done())
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

struct Link {
  UdpSocket tx;
  UdpSocket rx;
  ChannelBridgeSender sender;
  ChannelBridgeReceiver receiver;

  void open(rcs::ChannelCore& from, rcs::ChannelCore& to, BridgeRateLimit rate = {},
            UdpEndpoint expected_peer = {}) {
    ASSERT_TRUE(tx.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
    ASSERT_TRUE(rx.open(UdpEndpoint{kLoopbackAddress, 0}, big_receive_buffer()).ok());
    BridgeSenderConfig sc;
    sc.channel_id = kChannelId;
    sc.destination = rx.local_endpoint();
    sc.rate = rate;
    ASSERT_TRUE(sender.start(from, tx, sc));
    BridgeReceiverConfig rc;
    rc.channel_id = kChannelId;
    rc.known_types = kKnownTypes;
    rc.expected_peer = expected_peer;
    rc.max_per_cycle = 256;
    ASSERT_TRUE(receiver.start(to, rx, rc));
  }
};

TEST(ChannelBridge, StartRefusesUnusableArguments) {
  OwnedChannel<BridgeTestMessage> channel(rcs::ChannelMode::kQueued, 8);
  UdpSocket closed;
  ChannelBridgeSender sender;
  ChannelBridgeReceiver receiver;
  EXPECT_FALSE(sender.start(channel.core(), closed, {}));
  EXPECT_FALSE(receiver.start(channel.core(), closed, {}));
  UdpSocket open;
  ASSERT_TRUE(open.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
  EXPECT_FALSE(sender.start(rcs::ChannelCore{}, open, {}));
  BridgeSenderConfig no_burst;
  no_burst.rate = BridgeRateLimit{10, 0};
  EXPECT_FALSE(sender.start(channel.core(), open, no_burst));
  EXPECT_FALSE(receiver.start(channel.core(), open, {}));  // no known types
  EXPECT_FALSE(sender.started());
  EXPECT_EQ(sender.cycle(0), 0u);
  EXPECT_EQ(receiver.cycle(), 0u);
  EXPECT_TRUE(sender.start(channel.core(), open, {}));
  EXPECT_EQ(sender.datagram_capacity(), rcs::kWireHeaderSize + sizeof(BridgeTestMessage));
}

TEST(ChannelBridge, CarriesTenThousandMessagesWithoutLossAndWithoutAllocating) {
  ASSERT_TRUE(test::allocation_counting_active());
  OwnedChannel<BridgeTestMessage> from(rcs::ChannelMode::kQueued, 256);
  OwnedChannel<BridgeTestMessage> to(rcs::ChannelMode::kQueued, 256);
  Link link;
  link.open(from.core(), to.core());
  rcs::ChannelWriter<BridgeTestMessage> writer(from.core());
  rcs::ChannelReader<BridgeTestMessage> reader(to.core());

  constexpr std::uint64_t kTotal = 10'000;
  constexpr std::uint64_t kPerCycle = 50;
  std::uint64_t written = 0;
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;
  rcs::Nanos now = 0;
  auto read_all = [&] {
    BridgeTestMessage m;
    while (reader.read(m).is_new()) {
      const BridgeTestMessage want = message_number(received);
      if (m.index != want.index || m.value != want.value || m.tag != want.tag)
        ++out_of_order;
      ++received;
    }
  };
  auto cycle = [&] {
    for (std::uint64_t k = 0; k < kPerCycle; ++k)
      writer.write(message_number(written++));
    link.sender.cycle(now);
    link.receiver.cycle();
    read_all();
    now += rcs::kNanosPerMilli;
  };
  const auto allocations = test::allocations_in_steady_state(10, 190, cycle);
  EXPECT_EQ(allocations, 0u);
  ASSERT_EQ(written, kTotal);
  drain_until([&] { return received == kTotal; },
              [&] {
                link.receiver.cycle();
                read_all();
              });

  EXPECT_EQ(received, kTotal);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(link.sender.counters().sent, kTotal);
  EXPECT_EQ(link.sender.counters().dropped(), 0u);
  EXPECT_EQ(link.receiver.counters().accepted, kTotal);
  EXPECT_EQ(link.receiver.counters().lost, 0u);
  EXPECT_EQ(link.receiver.counters().rejected(), 0u);
  EXPECT_EQ(link.receiver.wire_rejects().total(), 0u);
  EXPECT_EQ(link.receiver.last_sequence(), kTotal - 1);
  EXPECT_EQ(link.tx.counters().sent_bytes, kTotal * link.sender.datagram_capacity());
}

TEST(ChannelBridge, RateLimitHoldsPerSimulatedSecond) {
  OwnedChannel<BridgeTestMessage> from(rcs::ChannelMode::kLatest, 2);
  OwnedChannel<BridgeTestMessage> to(rcs::ChannelMode::kLatest, 2);
  Link link;
  link.open(from.core(), to.core(), BridgeRateLimit{100, 5});
  rcs::ChannelWriter<BridgeTestMessage> writer(from.core());

  // One message a millisecond for three simulated seconds; at most 100 datagrams a second leave.
  std::uint64_t written = 0;
  std::vector<std::uint64_t> sent_per_second;
  std::uint64_t sent_before = 0;
  for (int ms = 0; ms < 3000; ++ms) {
    writer.write(message_number(written++));
    link.sender.cycle(ms * rcs::kNanosPerMilli);
    link.receiver.cycle();
    if (ms % 1000 == 999) {
      sent_per_second.push_back(link.sender.counters().sent - sent_before);
      sent_before = link.sender.counters().sent;
    }
  }
  ASSERT_EQ(sent_per_second.size(), 3u);
  // The first second also spends the burst of 5 saved tokens.
  EXPECT_GE(sent_per_second[0], 100u);
  EXPECT_LE(sent_per_second[0], 105u);
  EXPECT_NEAR(static_cast<double>(sent_per_second[1]), 100.0, 1.0);
  EXPECT_NEAR(static_cast<double>(sent_per_second[2]), 100.0, 1.0);

  const BridgeSenderCounters& c = link.sender.counters();
  EXPECT_GT(c.rate_limited, 0u);
  // Each message was sent, superseded by a newer one, or written since the last token (at most
  // one token interval, 10 ms, of messages: they count as missed at the next read).
  EXPECT_LE(written - (c.sent + c.missed), 10u);
  const std::uint64_t sent = c.sent;
  drain_until([&] { return link.receiver.counters().accepted == sent; },
              [&] { link.receiver.cycle(); });
  EXPECT_EQ(link.receiver.counters().accepted, sent);
  // The sequence gaps the receiver sees are exactly the messages the sender let go.
  EXPECT_EQ(link.receiver.counters().lost + link.receiver.counters().accepted,
            link.receiver.last_sequence() + 1);
  EXPECT_EQ(c.missed, link.receiver.counters().lost);

  // After a pause the newest value goes out at once (the bucket refilled meanwhile).
  writer.write(message_number(written++));
  EXPECT_EQ(link.sender.cycle(10 * rcs::kNanosPerSecond), 1u);
}

TEST(ChannelBridge, QueuedChannelKeepsItsBacklogWithinTheRateLimit) {
  OwnedChannel<BridgeTestMessage> from(rcs::ChannelMode::kQueued, 16);
  OwnedChannel<BridgeTestMessage> to(rcs::ChannelMode::kQueued, 64);
  Link link;
  link.open(from.core(), to.core(), BridgeRateLimit{500, 1});
  rcs::ChannelWriter<BridgeTestMessage> writer(from.core());
  // 1000 messages/s offered, 500/s allowed: half wait, and the ring of 16 overruns.
  std::uint64_t written = 0;
  for (int ms = 0; ms < 1000; ++ms) {
    writer.write(message_number(written++));
    link.sender.cycle(ms * rcs::kNanosPerMilli);
    link.receiver.cycle();
  }
  const BridgeSenderCounters& c = link.sender.counters();
  EXPECT_NEAR(static_cast<double>(c.sent), 500.0, 2.0);
  EXPECT_GT(c.missed, 0u);
  // Sent, overrun, or still in the ring.
  EXPECT_LE(written - c.sent - c.missed, 16u);
}

// Re-signs a datagram after a deliberate edit, so only the intended check fails.
std::vector<std::byte> datagram(std::uint16_t type_id, std::uint16_t channel, std::uint64_t seq,
                                std::size_t payload_size) {
  std::vector<std::byte> payload(payload_size, std::byte{0x42});
  rcs::WireHeader h;
  h.type_id = type_id;
  h.channel_id = channel;
  h.sequence = seq;
  h.timestamp = 123;
  std::vector<std::byte> out(rcs::kWireHeaderSize + payload_size + 1);
  out.resize(rcs::encode_datagram(h, payload, out));
  return out;
}

TEST(ChannelBridge, RejectsInjectedDatagramsByReasonWhileGoodOnesFlow) {
  OwnedChannel<BridgeTestMessage> from(rcs::ChannelMode::kQueued, 64);
  OwnedChannel<BridgeTestMessage> to(rcs::ChannelMode::kQueued, 64);
  Link link;
  link.open(from.core(), to.core());
  UdpSocket injector;
  ASSERT_TRUE(injector.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
  rcs::ChannelWriter<BridgeTestMessage> writer(from.core());
  rcs::ChannelReader<BridgeTestMessage> reader(to.core());

  const std::size_t size = sizeof(BridgeTestMessage);
  std::vector<std::byte> corrupt = datagram(BridgeTestMessage::kTypeId, kChannelId, 1000, size);
  corrupt[rcs::kWireHeaderSize + 3] ^= std::byte{0x10};
  std::vector<std::byte> short_one = datagram(BridgeTestMessage::kTypeId, kChannelId, 1000, size);
  short_one.resize(20);
  std::vector<std::byte> long_one = datagram(BridgeTestMessage::kTypeId, kChannelId, 1000, size);
  long_one.push_back(std::byte{0});
  const std::vector<std::byte> bad_magic(64, std::byte{0});
  const std::vector<std::byte> unknown_type = datagram(999, kChannelId, 1000, size);
  const std::vector<std::byte> wrong_length =
      datagram(BridgeTestMessage::kTypeId, kChannelId, 1000, 8);
  const std::vector<std::byte> wrong_channel =
      datagram(BridgeTestMessage::kTypeId, kChannelId + 1, 1000, size);
  const std::vector<std::byte> wrong_type =
      datagram(OtherMessage::kTypeId, kChannelId, 1000, sizeof(OtherMessage));
  const std::vector<std::byte> stale = datagram(BridgeTestMessage::kTypeId, kChannelId, 0, size);
  const std::vector<std::byte>* bad[] = {&corrupt,       &short_one,    &long_one,
                                         &bad_magic,     &unknown_type, &wrong_length,
                                         &wrong_channel, &wrong_type,   &stale};
  const UdpEndpoint target = link.rx.local_endpoint();

  std::uint64_t written = 0;
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;
  auto read_all = [&] {
    BridgeTestMessage m;
    while (reader.read(m).is_new())
      out_of_order += m.index == received++ ? 0 : 1;
  };
  constexpr int kRounds = 20;
  auto round = [&] {
    for (int k = 0; k < 5; ++k)
      writer.write(message_number(written++));
    link.sender.cycle(static_cast<rcs::Nanos>(written));
    for (const auto* d : bad)
      injector.send_to(*d, target);
    link.receiver.cycle();
    read_all();
  };
  EXPECT_EQ(test::allocations_in_steady_state(2, kRounds - 2, round), 0u);
  drain_until([&] { return received == written; },
              [&] {
                link.receiver.cycle();
                read_all();
              });
  EXPECT_EQ(received, 5u * kRounds);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(injector.counters().sent, 9u * kRounds);

  const rcs::WireRejectCounters& w = link.receiver.wire_rejects();
  EXPECT_EQ(w.count(rcs::WireError::kBadCrc), kRounds);
  EXPECT_EQ(w.count(rcs::WireError::kShort), kRounds);
  EXPECT_EQ(w.count(rcs::WireError::kLong), kRounds);
  EXPECT_EQ(w.count(rcs::WireError::kBadMagic), kRounds);
  EXPECT_EQ(w.count(rcs::WireError::kUnknownType), kRounds);
  EXPECT_EQ(w.count(rcs::WireError::kLengthMismatch), kRounds);
  EXPECT_EQ(w.total(), 6u * kRounds);
  // Decoded fine: the real 100 plus the wrong-channel, wrong-type and stale injections.
  EXPECT_EQ(w.accepted(), 5u * kRounds + 3u * kRounds);
  const BridgeReceiverCounters& c = link.receiver.counters();
  EXPECT_EQ(c.wrong_channel, kRounds);
  EXPECT_EQ(c.wrong_type, kRounds);
  EXPECT_EQ(c.stale, kRounds);
  EXPECT_EQ(c.accepted, 5u * kRounds);
  EXPECT_EQ(c.lost, 0u);
}

TEST(ChannelBridge, AcceptsOnlyTheExpectedPeerWhenOneIsSet) {
  OwnedChannel<BridgeTestMessage> from(rcs::ChannelMode::kQueued, 8);
  OwnedChannel<BridgeTestMessage> to(rcs::ChannelMode::kQueued, 8);
  UdpSocket tx;
  ASSERT_TRUE(tx.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
  Link link;
  link.open(from.core(), to.core(), {}, tx.local_endpoint());
  // link.tx is not the expected peer: its datagrams are refused; the same bytes from tx pass.
  rcs::ChannelWriter<BridgeTestMessage>(from.core()).write(message_number(0));
  ASSERT_EQ(link.sender.cycle(0), 1u);
  const auto good = datagram(BridgeTestMessage::kTypeId, kChannelId, 5, sizeof(BridgeTestMessage));
  ASSERT_EQ(tx.send_to(good, link.rx.local_endpoint()).status, UdpStatus::kOk);
  drain_until(
      [&] { return link.receiver.counters().wrong_peer + link.receiver.counters().accepted == 2; },
      [&] { link.receiver.cycle(); });
  EXPECT_EQ(link.receiver.counters().wrong_peer, 1u);
  EXPECT_EQ(link.receiver.counters().accepted, 1u);
  EXPECT_EQ(link.receiver.last_sequence(), 5u);
  // The last accepted sequence again is a repeat (counted, not written, not refused); an older
  // one is stale; after reset_sequence() anything goes again.
  ASSERT_EQ(tx.send_to(good, link.rx.local_endpoint()).status, UdpStatus::kOk);
  drain_until([&] { return link.receiver.counters().repeated == 1; },
              [&] { link.receiver.cycle(); });
  EXPECT_EQ(link.receiver.counters().repeated, 1u);
  EXPECT_EQ(link.receiver.counters().stale, 0u);
  EXPECT_EQ(link.receiver.counters().accepted, 1u);
  const auto older = datagram(BridgeTestMessage::kTypeId, kChannelId, 4, sizeof(BridgeTestMessage));
  ASSERT_EQ(tx.send_to(older, link.rx.local_endpoint()).status, UdpStatus::kOk);
  drain_until([&] { return link.receiver.counters().stale == 1; }, [&] { link.receiver.cycle(); });
  EXPECT_EQ(link.receiver.counters().stale, 1u);
  link.receiver.reset_sequence();
  ASSERT_EQ(tx.send_to(good, link.rx.local_endpoint()).status, UdpStatus::kOk);
  drain_until([&] { return link.receiver.counters().accepted == 2; },
              [&] { link.receiver.cycle(); });
  EXPECT_EQ(link.receiver.counters().accepted, 2u);
}

}  // namespace
}  // namespace traverse::drivers::udp
