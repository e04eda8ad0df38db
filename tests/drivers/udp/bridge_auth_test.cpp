// The authenticated channel bridge (issue 29 item 3; docs/security.md "The channel bridge"): the
// sender's datagrams carry the trailer and reach the far channel; 1,000 forged, replayed,
// wrong-peer, plain and other-key datagrams are all refused, each counted by its reason, and the
// real sender's next datagram still gets through (a plain datagram with sequence 2^64-1 poisons
// nothing); a restarted sender's newer counter epoch is taken as its restart, and the old epoch's
// datagrams stay refused; the sender's repeat is a repeat, not a replay; no allocation per cycle.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <vector>

#include "drivers/udp/channel_bridge.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::drivers::udp {
namespace {

struct AuthTestMessage {
  static constexpr std::uint16_t kTypeId = 912;
  static constexpr const char* kTypeName = "test.AuthTestMessage";
  std::uint64_t index = 0;
  double value = 0.0;
};
constexpr auto kKnownTypes = rcs::type_table<AuthTestMessage>();
constexpr std::uint16_t kChannelId = 3;

rcs::WireKey key_of(std::uint32_t id, unsigned seed) {
  rcs::WireKey key;
  key.id = id;
  for (std::size_t i = 0; i < key.bytes.size(); ++i)
    key.bytes[i] = static_cast<std::byte>((seed * 31 + i * 7) & 0xFF);
  return key;
}

// One datagram as the bridge's sender makes it: header sequence = the channel generation,
// counter = (epoch << 32) + n.
std::vector<std::byte> sealed(const AuthTestMessage& m, const rcs::WireKey& key,
                              std::uint32_t epoch, std::uint64_t n) {
  rcs::WireHeader header;
  header.channel_id = kChannelId;
  header.sequence = n;
  header.timestamp = static_cast<rcs::Nanos>(n) * rcs::kNanosPerMilli;
  std::vector<std::byte> out(rcs::kWireHeaderSize + sizeof m + rcs::kWireTrailerSize);
  const std::size_t size = rcs::encode_authenticated_message(
      header, m, key, (static_cast<std::uint64_t>(epoch) << 32) + n, out);
  out.resize(size);
  return out;
}

class BridgeAuth : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(socket_.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
    BridgeReceiverConfig config;
    config.channel_id = kChannelId;
    config.known_types = kKnownTypes;
    config.expected_peer = writer_board_;
    config.keys = std::span<const rcs::WireKey>(&key_, 1);
    ASSERT_TRUE(receiver_.start(channel_.core(), socket_, config));
  }
  bool accept(const std::vector<std::byte>& d, const UdpEndpoint& from) {
    return receiver_.accept(d, from);
  }
  AuthTestMessage latest() {
    AuthTestMessage m;
    reader_.read(m);
    return m;
  }

  const rcs::WireKey key_ = key_of(5, 1);
  const UdpEndpoint writer_board_{kLoopbackAddress, 47101};
  test::LocalChannel<AuthTestMessage> channel_{rcs::ChannelMode::kLatest, 1};
  rcs::ChannelReader<AuthTestMessage> reader_{channel_.core()};
  UdpSocket socket_;
  ChannelBridgeReceiver receiver_;
};

TEST_F(BridgeAuth, AThousandForgedReplayedAndWrongPeerDatagramsAreAllRefused) {
  std::vector<std::vector<std::byte>> genuine;
  for (std::uint64_t n = 1; n <= 20; ++n)
    genuine.push_back(sealed({n, 0.5 * static_cast<double>(n)}, key_, 7, n));
  for (const auto& d : genuine)
    ASSERT_TRUE(accept(d, writer_board_));
  ASSERT_EQ(receiver_.counters().accepted, 20u);

  std::mt19937 random(29);
  const rcs::WireKey same_id_other_bytes = key_of(5, 2);  // an attacker's guess at the key
  const rcs::WireKey other_key = key_of(6, 1);            // a key this receiver does not hold
  int sent = 0;
  for (int i = 0; i < 200; ++i, ++sent)  // forged: a fresh counter under a wrong key
    accept(sealed({1000u + i, 666.0}, same_id_other_bytes, 8, 1000u + i), writer_board_);
  for (int i = 0; i < 200; ++i, ++sent)  // replayed: genuine datagrams sent again
    accept(genuine[random() % 19], writer_board_);
  for (int i = 0; i < 200; ++i, ++sent)  // from another address: genuine bytes, spoofing fails
    accept(sealed({2000u + i, 1.0}, key_, 7, 2000u + i), UdpEndpoint{kLoopbackAddress, 47999});
  for (int i = 0; i < 150; ++i, ++sent) {  // plain, CRC right, sequence 2^64-1 - i
    rcs::WireHeader header;
    header.channel_id = kChannelId;
    header.sequence = UINT64_MAX - static_cast<std::uint64_t>(i);
    std::vector<std::byte> plain(rcs::kWireHeaderSize + sizeof(AuthTestMessage));
    rcs::encode_message(header, AuthTestMessage{3000u + i, 2.0}, plain);
    accept(plain, writer_board_);
  }
  for (int i = 0; i < 150; ++i, ++sent)  // another key's id
    accept(sealed({4000u + i, 3.0}, other_key, 8, 4000u + i), writer_board_);
  for (int i = 0; i < 100; ++i, ++sent) {  // a genuine new datagram with one bit flipped
    std::vector<std::byte> d = sealed({21, 21.0}, key_, 7, 21);
    const std::size_t bit = random() % (d.size() * 8);
    d[bit / 8] ^= static_cast<std::byte>(1u << (bit % 8));
    accept(d, writer_board_);
  }
  ASSERT_EQ(sent, 1000);
  const BridgeReceiverCounters& c = receiver_.counters();
  EXPECT_EQ(c.accepted, 20u) << "a hostile datagram was accepted";
  EXPECT_EQ(latest().index, 20u);
  EXPECT_EQ(c.replayed + c.repeated, 200u);
  EXPECT_EQ(c.wrong_peer, 200u);
  EXPECT_EQ(c.not_authenticated, 150u);
  // A flipped bit lands in the MAC or the bytes it covers (bad MAC), the key id (unknown key),
  // or the header's fixed fields (malformed): never accepted.
  EXPECT_EQ(c.bad_mac + c.unknown_key + receiver_.wire_rejects().total(), 200u + 150u + 100u);
  EXPECT_GE(c.bad_mac, 200u);
  EXPECT_GE(c.unknown_key, 150u);
  EXPECT_EQ(c.rejected() + receiver_.wire_rejects().total() + c.repeated, 1000u);
  // The real sender's next datagram is taken: nothing above poisoned the counter.
  EXPECT_TRUE(accept(sealed({21, 21.0}, key_, 7, 21), writer_board_));
  EXPECT_EQ(latest().index, 21u);
  EXPECT_EQ(receiver_.last_counter(), (std::uint64_t{7} << 32) + 21);
}

TEST_F(BridgeAuth, ANewerEpochIsTheSendersRestartAndTheOldEpochStaysRefused) {
  ASSERT_TRUE(accept(sealed({1, 1.0}, key_, 7, 1), writer_board_));
  ASSERT_TRUE(accept(sealed({2, 2.0}, key_, 7, 5), writer_board_));
  EXPECT_EQ(receiver_.counters().lost, 3u);  // sequences 2..4 skipped
  // Restarted: its channels begin again at generation 1, its epoch is larger.
  EXPECT_TRUE(accept(sealed({3, 3.0}, key_, 8, 1), writer_board_));
  EXPECT_EQ(receiver_.counters().peer_restarts, 1u);
  EXPECT_EQ(receiver_.counters().lost, 3u);  // no loss counted across the restart
  EXPECT_EQ(latest().index, 3u);
  // The previous life's datagrams, however new their sequence, are replays now.
  EXPECT_FALSE(accept(sealed({4, 4.0}, key_, 7, 6), writer_board_));
  EXPECT_EQ(receiver_.counters().replayed, 1u);
  // The sender's repeat_after resend is the same datagram again: a repeat, not written twice.
  const auto last = sealed({5, 5.0}, key_, 8, 2);
  EXPECT_TRUE(accept(last, writer_board_));
  EXPECT_FALSE(accept(last, writer_board_));
  EXPECT_EQ(receiver_.counters().repeated, 1u);
  EXPECT_EQ(receiver_.counters().replayed, 1u);
}

TEST_F(BridgeAuth, TheSendersDatagramsCarryTheTrailerAndArriveWithoutAllocating) {
  ASSERT_TRUE(test::allocation_counting_active());
  test::LocalChannel<AuthTestMessage> from(rcs::ChannelMode::kQueued, 16);
  rcs::ChannelWriter<AuthTestMessage> writer(from.core());
  UdpSocket tx;
  ASSERT_TRUE(tx.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
  ChannelBridgeSender sender;
  BridgeSenderConfig config;
  config.channel_id = kChannelId;
  config.destination = socket_.local_endpoint();
  config.key = &key_;
  config.counter_epoch = 41;
  ASSERT_TRUE(sender.start(from.core(), tx, config));
  EXPECT_EQ(sender.datagram_capacity(),
            rcs::kWireHeaderSize + sizeof(AuthTestMessage) + rcs::kWireTrailerSize);
  // The receiver accepts only from the sender's own address here.
  BridgeReceiverConfig rc;
  rc.channel_id = kChannelId;
  rc.known_types = kKnownTypes;
  rc.expected_peer = tx.local_endpoint();
  rc.keys = std::span<const rcs::WireKey>(&key_, 1);
  ASSERT_TRUE(receiver_.start(channel_.core(), socket_, rc));
  std::uint64_t index = 0;
  const auto allocations = test::allocations_in_steady_state(5, 100, [&] {
    writer.write(AuthTestMessage{++index, 1.0});
    sender.cycle(static_cast<rcs::Nanos>(index) * rcs::kNanosPerMilli);
    receiver_.cycle();
  });
  EXPECT_EQ(allocations, 0u);
  for (int i = 0; i < 50 && receiver_.counters().accepted < 105; ++i)
    receiver_.cycle();
  EXPECT_EQ(receiver_.counters().accepted, 105u);
  EXPECT_EQ(receiver_.counters().rejected(), 0u);
  EXPECT_EQ(latest().index, 105u);
  EXPECT_EQ(receiver_.last_counter(), (std::uint64_t{41} << 32) + 105);
  // A key of id 0 is no key: refused at start.
  const rcs::WireKey no_key{};
  config.key = &no_key;
  ChannelBridgeSender refused;
  EXPECT_FALSE(refused.start(from.core(), tx, config));
}

}  // namespace
}  // namespace traverse::drivers::udp
