// The operator gate (docs/security.md): each attack case of issue 27 item 4 as its own test
// (wrong MAC, replayed counter, old counter, malformed, unknown channel, value out of range, not
// in control, lease expiry, e-stop from a non-holder obeyed), 1,000 forged, replayed and malformed
// commands among a few valid ones (none of the bad obeyed, each counted by its reason), link loss,
// and no allocation in check().
#include "planning/operator/operator_gate.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>
#include <vector>

#include "firmware_like/msg/vehicle_messages.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::planning::operator_link {
namespace {

using msg::OperatorCommand;
using msg::OperatorRefusal;
using msg::OperatorVerb;

constexpr std::array<rcs::MessageTypeInfo, 2> kTypes = {rcs::type_info_of<msg::OperatorCommand>(),
                                                        rcs::type_info_of<msg::DriveCommand>()};
constexpr std::uint32_t kAlice = 0xA11CEu;
constexpr std::uint32_t kBob = 0xB0Bu;
constexpr rcs::Nanos kSecond = rcs::kNanosPerSecond;

rcs::WireKey make_key(std::uint32_t id, std::uint8_t seed) {
  rcs::WireKey key;
  key.id = id;
  for (std::size_t i = 0; i < key.bytes.size(); ++i)
    key.bytes[i] = static_cast<std::byte>(seed * 31 + i);
  return key;
}

OperatorCommand command(std::uint32_t who, OperatorVerb verb) {
  OperatorCommand c;
  c.operator_id = who;
  c.verb = verb;
  return c;
}

OperatorCommand write_buffer(std::uint32_t who, const char* channel, const char* field,
                             double value) {
  OperatorCommand c = command(who, OperatorVerb::kWriteBuffer);
  std::strncpy(c.channel, channel, sizeof c.channel - 1);
  std::strncpy(c.field, field, sizeof c.field - 1);
  c.value = value;
  return c;
}

class OperatorGateTest : public ::testing::Test {
 protected:
  OperatorGateTest() : gate_(key_, config(), kTypes) {
    EXPECT_TRUE(gate_.add_channel("drive.command", msg::DriveCommand::kTypeId,
                                  msg::fields<msg::DriveCommand>(), true));
    EXPECT_TRUE(gate_.add_channel("vehicle.status", msg::VehicleStatus::kTypeId,
                                  msg::fields<msg::VehicleStatus>(), false));
  }
  static GateConfig config() {
    GateConfig c;
    c.control_lease_s = 10.0;
    c.behaviour_count = 6;
    return c;
  }

  std::vector<std::byte> datagram(const OperatorCommand& c, std::uint64_t counter,
                                  const rcs::WireKey& key) const {
    std::vector<std::byte> out(512);
    const std::size_t n =
        rcs::encode_authenticated_message(rcs::WireHeader{}, c, key, counter, out);
    out.resize(n);
    return out;
  }
  // Sends with the next counter under the vehicle's key.
  GateVerdict send(const OperatorCommand& c, rcs::Nanos now) {
    return gate_.check(datagram(c, ++counter_, key_), now);
  }

  rcs::WireKey key_ = make_key(1, 7);
  OperatorGate gate_;
  std::uint64_t counter_ = 0;
};

TEST_F(OperatorGateTest, TakeControlThenCommandsAreObeyed) {
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 0).accepted());
  EXPECT_EQ(gate_.holder(), kAlice);
  const GateVerdict pause = send(command(kAlice, OperatorVerb::kPause), kSecond);
  ASSERT_TRUE(pause.accepted());
  EXPECT_EQ(pause.command.verb, OperatorVerb::kPause);
  EXPECT_TRUE(gate_.paused());
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kResume), 2 * kSecond).accepted());
  EXPECT_FALSE(gate_.paused());
  OperatorCommand goal = command(kAlice, OperatorVerb::kSetMissionGoal);
  goal.easting_m = 500000.0;
  goal.northing_m = 4400000.0;
  goal.utm_zone = 17;
  goal.north = 1;
  EXPECT_TRUE(send(goal, 3 * kSecond).accepted());
  EXPECT_EQ(gate_.status().accepted, 4u);
  EXPECT_EQ(gate_.status().last_counter, 4u);
  EXPECT_EQ(gate_.status().last_verb, OperatorVerb::kSetMissionGoal);
}

TEST_F(OperatorGateTest, WrongMacIsRefused) {
  send(command(kAlice, OperatorVerb::kTakeControl), 0);
  // The same key id, other bytes: a forger who knows the id but not the key.
  const rcs::WireKey forged = make_key(1, 8);
  const GateVerdict v = gate_.check(datagram(command(kAlice, OperatorVerb::kStart), 5, forged), 1);
  EXPECT_EQ(v.refusal, OperatorRefusal::kBadMac);
  // A flipped bit in the MAC of a good datagram.
  std::vector<std::byte> d = datagram(command(kAlice, OperatorVerb::kStart), 6, key_);
  d.back() ^= std::byte{1};
  EXPECT_EQ(gate_.check(d, 2).refusal, OperatorRefusal::kBadMac);
  EXPECT_EQ(gate_.refused(OperatorRefusal::kBadMac), 2u);
  EXPECT_EQ(gate_.status().last_counter, 1u);  // a forged counter is never taken
  // Another key id altogether.
  const rcs::WireKey other = make_key(2, 7);
  EXPECT_EQ(gate_.check(datagram(command(kAlice, OperatorVerb::kStart), 7, other), 3).refusal,
            OperatorRefusal::kUnknownKey);
}

TEST_F(OperatorGateTest, ReplayedCounterIsRefused) {
  const std::vector<std::byte> take =
      datagram(command(kAlice, OperatorVerb::kTakeControl), 10, key_);
  const std::vector<std::byte> pause = datagram(command(kAlice, OperatorVerb::kPause), 11, key_);
  EXPECT_TRUE(gate_.check(take, 0).accepted());
  EXPECT_TRUE(gate_.check(pause, 1).accepted());
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kResume), 2).accepted() == false);  // counter 1
  EXPECT_EQ(gate_.check(pause, 3).refusal, OperatorRefusal::kReplayed);
  EXPECT_TRUE(gate_.paused());  // the replay changed nothing (resume above was refused as old)
  EXPECT_EQ(gate_.refused(OperatorRefusal::kReplayed), 2u);
}

TEST_F(OperatorGateTest, OldCounterIsRefusedAfterANewerOne) {
  EXPECT_TRUE(
      gate_.check(datagram(command(kAlice, OperatorVerb::kTakeControl), 100, key_), 0).accepted());
  // Captured earlier, never sent: still older than what was accepted.
  const GateVerdict old = gate_.check(datagram(command(kAlice, OperatorVerb::kStart), 99, key_), 1);
  EXPECT_EQ(old.refusal, OperatorRefusal::kReplayed);
  EXPECT_TRUE(
      gate_.check(datagram(command(kAlice, OperatorVerb::kStart), 101, key_), 2).accepted());
  // A counter restored from the last run works the same way.
  OperatorGate restarted(key_, config(), kTypes);
  restarted.restore_counter(101);
  EXPECT_EQ(
      restarted.check(datagram(command(kAlice, OperatorVerb::kTakeControl), 101, key_), 0).refusal,
      OperatorRefusal::kReplayed);
  EXPECT_TRUE(restarted.check(datagram(command(kAlice, OperatorVerb::kTakeControl), 102, key_), 0)
                  .accepted());
}

TEST_F(OperatorGateTest, MalformedCommandsAreRefused) {
  send(command(kAlice, OperatorVerb::kTakeControl), 0);
  std::vector<std::byte> d = datagram(command(kAlice, OperatorVerb::kStart), 50, key_);
  // Cut short, a byte added, garbage, a plain datagram.
  EXPECT_EQ(gate_.check(std::span(d).first(d.size() - 1), 1).refusal, OperatorRefusal::kMalformed);
  std::vector<std::byte> longer = d;
  longer.push_back(std::byte{0});
  EXPECT_EQ(gate_.check(longer, 1).refusal, OperatorRefusal::kMalformed);
  const std::vector<std::byte> garbage(200, std::byte{0x5A});
  EXPECT_EQ(gate_.check(garbage, 1).refusal, OperatorRefusal::kMalformed);
  std::array<std::byte, 512> plain{};
  const std::size_t n =
      rcs::encode_message(rcs::WireHeader{}, command(kAlice, OperatorVerb::kStart), plain);
  EXPECT_EQ(gate_.check(std::span(plain.data(), n), 1).refusal, OperatorRefusal::kNotAuthenticated);
  // Authenticated, but another message type.
  std::array<std::byte, 512> drive{};
  const std::size_t m =
      rcs::encode_authenticated_message(rcs::WireHeader{}, msg::DriveCommand{}, key_, 60, drive);
  EXPECT_EQ(gate_.check(std::span(drive.data(), m), 1).refusal, OperatorRefusal::kWrongType);
  // An unknown verb, nonzero reserved bytes, operator id 0.
  EXPECT_EQ(
      gate_.check(datagram(command(kAlice, static_cast<OperatorVerb>(13)), 61, key_), 1).refusal,
      OperatorRefusal::kBadVerb);
  OperatorCommand reserved = command(kAlice, OperatorVerb::kStart);
  reserved.reserved2 = 1;
  EXPECT_EQ(gate_.check(datagram(reserved, 62, key_), 1).refusal, OperatorRefusal::kBadVerb);
  EXPECT_EQ(gate_.check(datagram(command(0, OperatorVerb::kEstop), 63, key_), 1).refusal,
            OperatorRefusal::kBadVerb);
  EXPECT_EQ(gate_.refused(OperatorRefusal::kMalformed), 3u);
  EXPECT_EQ(gate_.status().accepted, 1u);
  EXPECT_FALSE(gate_.estop());
}

TEST_F(OperatorGateTest, UnknownChannelOrFieldIsRefused) {
  send(command(kAlice, OperatorVerb::kTakeControl), 0);
  EXPECT_EQ(send(write_buffer(kAlice, "no.such", "speed_mps", 1.0), 1).refusal,
            OperatorRefusal::kUnknownChannel);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "no_field", 1.0), 1).refusal,
            OperatorRefusal::kUnknownChannel);
  // A name without its terminator is no name.
  OperatorCommand unterminated = write_buffer(kAlice, "drive.command", "speed_mps", 1.0);
  std::memset(unterminated.channel, 'x', sizeof unterminated.channel);
  EXPECT_EQ(send(unterminated, 1).refusal, OperatorRefusal::kUnknownChannel);
  // Known but not writable: a channel the vehicle file does not list, an array or enum field.
  EXPECT_EQ(send(write_buffer(kAlice, "vehicle.status", "battery_soc_pct", 1.0), 1).refusal,
            OperatorRefusal::kNotWritable);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "reserved", 0.0), 1).refusal,
            OperatorRefusal::kNotWritable);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "mode", 1.0), 1).refusal,
            OperatorRefusal::kNotWritable);
  const GateVerdict ok = send(write_buffer(kAlice, "drive.command", "speed_mps", 0.5), 1);
  ASSERT_TRUE(ok.accepted());
  ASSERT_NE(ok.field, nullptr);
  EXPECT_STREQ(ok.field->name, "speed_mps");
  EXPECT_EQ(gate_.refused(OperatorRefusal::kUnknownChannel), 3u);
  EXPECT_EQ(gate_.refused(OperatorRefusal::kNotWritable), 3u);
}

TEST_F(OperatorGateTest, ValueOutOfRangeIsRefused) {
  send(command(kAlice, OperatorVerb::kTakeControl), 0);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "speed_mps", NAN), 1).refusal,
            OperatorRefusal::kOutOfRange);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "speed_mps", INFINITY), 1).refusal,
            OperatorRefusal::kOutOfRange);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "sequence", -1.0), 1).refusal,
            OperatorRefusal::kOutOfRange);
  EXPECT_EQ(send(write_buffer(kAlice, "drive.command", "sequence", 2.5), 1).refusal,
            OperatorRefusal::kOutOfRange);
  EXPECT_TRUE(send(write_buffer(kAlice, "drive.command", "sequence", 12.0), 1).accepted());
  OperatorCommand goal = command(kAlice, OperatorVerb::kSetMissionGoal);
  goal.easting_m = 500000.0;
  goal.northing_m = 4400000.0;
  goal.north = 1;
  for (const int zone : {0, 61, -3}) {
    goal.utm_zone = zone;
    EXPECT_EQ(send(goal, 1).refusal, OperatorRefusal::kOutOfRange) << zone;
  }
  goal.utm_zone = 60;
  goal.easting_m = NAN;
  EXPECT_EQ(send(goal, 1).refusal, OperatorRefusal::kOutOfRange);
  goal.easting_m = 500000.0;
  goal.north = 2;
  EXPECT_EQ(send(goal, 1).refusal, OperatorRefusal::kOutOfRange);
  OperatorCommand behaviour = command(kAlice, OperatorVerb::kBehaviourOverride);
  behaviour.behaviour = 6;
  EXPECT_EQ(send(behaviour, 1).refusal, OperatorRefusal::kOutOfRange);
  behaviour.behaviour = -2;
  EXPECT_EQ(send(behaviour, 1).refusal, OperatorRefusal::kOutOfRange);
  behaviour.behaviour = 5;
  EXPECT_TRUE(send(behaviour, 1).accepted());
  EXPECT_EQ(gate_.behaviour_override(), 5);
  EXPECT_EQ(gate_.refused(OperatorRefusal::kOutOfRange), 11u);
  // value_fits at the edges of each type.
  EXPECT_TRUE(value_fits(msg::FieldKind::kU8, 255));
  EXPECT_FALSE(value_fits(msg::FieldKind::kU8, 256));
  EXPECT_TRUE(value_fits(msg::FieldKind::kI16, -32768));
  EXPECT_FALSE(value_fits(msg::FieldKind::kI16, -32769));
  EXPECT_FALSE(value_fits(msg::FieldKind::kF32, 1e39));
  EXPECT_FALSE(value_fits(msg::FieldKind::kBool, 0.5));
}

TEST_F(OperatorGateTest, NotInControlIsRefused) {
  // Nobody holds control: only take_control and estop work.
  EXPECT_EQ(send(command(kAlice, OperatorVerb::kStart), 0).refusal, OperatorRefusal::kNotInControl);
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 0).accepted());
  // Bob cannot take it while Alice's lease runs, nor command.
  EXPECT_EQ(send(command(kBob, OperatorVerb::kTakeControl), kSecond).refusal,
            OperatorRefusal::kNotInControl);
  EXPECT_EQ(send(command(kBob, OperatorVerb::kPause), kSecond).refusal,
            OperatorRefusal::kNotInControl);
  EXPECT_EQ(send(command(kBob, OperatorVerb::kReleaseControl), kSecond).refusal,
            OperatorRefusal::kNotInControl);
  EXPECT_FALSE(gate_.paused());
  EXPECT_EQ(gate_.holder(), kAlice);
  // Once Alice releases it, Bob may take it.
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kReleaseControl), 2 * kSecond).accepted());
  EXPECT_TRUE(send(command(kBob, OperatorVerb::kTakeControl), 3 * kSecond).accepted());
  EXPECT_EQ(send(command(kAlice, OperatorVerb::kStop), 3 * kSecond).refusal,
            OperatorRefusal::kNotInControl);
  EXPECT_EQ(gate_.refused(OperatorRefusal::kNotInControl), 5u);
}

TEST_F(OperatorGateTest, LeaseExpiryReleasesControl) {
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 0).accepted());
  // Heartbeats keep it.
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kHeartbeat), 9 * kSecond).accepted());
  EXPECT_FALSE(gate_.tick(18 * kSecond));
  EXPECT_EQ(send(command(kBob, OperatorVerb::kTakeControl), 18 * kSecond).refusal,
            OperatorRefusal::kNotInControl);
  // Silent for more than 10 s: released, and Alice's next command is refused.
  EXPECT_TRUE(gate_.tick(19 * kSecond + 1));
  EXPECT_EQ(gate_.holder(), 0u);
  EXPECT_EQ(send(command(kAlice, OperatorVerb::kPause), 20 * kSecond).refusal,
            OperatorRefusal::kNotInControl);
  // Without a tick in between, an expired lease is not honoured either, and Bob may take it.
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 21 * kSecond).accepted());
  EXPECT_EQ(send(command(kAlice, OperatorVerb::kPause), 31 * kSecond + 1).refusal,
            OperatorRefusal::kNotInControl);
  EXPECT_TRUE(send(command(kBob, OperatorVerb::kTakeControl), 31 * kSecond + 2).accepted());
  EXPECT_EQ(gate_.holder(), kBob);
}

TEST_F(OperatorGateTest, EstopFromANonHolderIsObeyed) {
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 0).accepted());
  const GateVerdict v = send(command(kBob, OperatorVerb::kEstop), kSecond);
  ASSERT_TRUE(v.accepted());
  EXPECT_TRUE(gate_.estop());
  EXPECT_EQ(gate_.holder(), kAlice);  // control does not move
  // Only the holder releases it.
  EXPECT_EQ(send(command(kBob, OperatorVerb::kReleaseEstop), 2 * kSecond).refusal,
            OperatorRefusal::kNotInControl);
  EXPECT_TRUE(gate_.estop());
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kReleaseEstop), 3 * kSecond).accepted());
  EXPECT_FALSE(gate_.estop());
  // With nobody in control, an e-stop still works.
  send(command(kAlice, OperatorVerb::kReleaseControl), 4 * kSecond);
  EXPECT_TRUE(send(command(kBob, OperatorVerb::kEstop), 5 * kSecond).accepted());
  EXPECT_TRUE(gate_.estop());
}

TEST_F(OperatorGateTest, LinkLossPausesOnlyWhenConfigured) {
  GateConfig c = config();
  c.stop_on_link_loss_s = 2.0;
  OperatorGate gate(key_, c, kTypes);
  ASSERT_TRUE(
      gate.check(datagram(command(kAlice, OperatorVerb::kTakeControl), 1, key_), 0).accepted());
  EXPECT_FALSE(gate.tick(2 * kSecond));
  EXPECT_TRUE(gate.tick(2 * kSecond + 1));
  EXPECT_TRUE(gate.paused());
  EXPECT_EQ(gate.status().link_lost, 1u);
  EXPECT_TRUE(gate.check(datagram(command(kAlice, OperatorVerb::kResume), 2, key_), 3 * kSecond)
                  .accepted());
  EXPECT_FALSE(gate.paused());
  EXPECT_EQ(gate.status().link_lost, 0u);
  // The default (0) never pauses: a lost OCU link does not stop the vehicle.
  ASSERT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 0).accepted());
  gate_.tick(100 * kSecond);
  EXPECT_FALSE(gate_.paused());
}

// Issue 27: 1,000 forged, replayed and malformed commands mixed with a few valid ones: none of the
// bad is obeyed, each is counted by its reason, every valid one is obeyed.
TEST_F(OperatorGateTest, ThousandBadCommandsAmongValidOnesNoneObeyed) {
  std::mt19937 random(27);
  const rcs::WireKey forged_key = make_key(1, 99);
  const rcs::WireKey other_id = make_key(9, 7);
  ASSERT_TRUE(send(command(kAlice, OperatorVerb::kTakeControl), 0).accepted());
  std::vector<std::vector<std::byte>> seen;  // every valid datagram sent, for replays
  std::array<std::uint64_t, msg::kOperatorRefusalCount> expected{};
  std::uint64_t valid_sent = 1, valid_obeyed = 1;
  rcs::Nanos now = 0;
  for (int i = 0; i < 1000; ++i) {
    now += 5 * rcs::kNanosPerMilli;
    // A heartbeat every 20 commands keeps Alice's lease (valid ones, counted apart).
    if (i % 20 == 0) {
      std::vector<std::byte> d =
          datagram(command(kAlice, OperatorVerb::kHeartbeat), ++counter_, key_);
      ++valid_sent;
      valid_obeyed += gate_.check(d, now).accepted() ? 1 : 0;
      seen.push_back(std::move(d));
    }
    // The bad ones try to e-stop, pause or stop the vehicle: any of them obeyed would show.
    const OperatorVerb verbs[] = {OperatorVerb::kEstop, OperatorVerb::kPause, OperatorVerb::kStop};
    const OperatorCommand bad = command(i % 2 ? kAlice : kBob, verbs[i % 3]);
    std::vector<std::byte> d;
    OperatorRefusal reason = OperatorRefusal::kNone;
    switch (i % 5) {
      case 0:  // forged: the right id, the wrong key
        d = datagram(bad, counter_ + 1000, forged_key);
        reason = OperatorRefusal::kBadMac;
        break;
      case 1:  // replayed: a valid datagram already seen
        d = seen[random() % seen.size()];
        reason = OperatorRefusal::kReplayed;
        break;
      case 2: {  // damaged: one byte of a fresh valid datagram flipped, anywhere
        d = datagram(bad, counter_ + 1, key_);
        d[random() % d.size()] ^= static_cast<std::byte>(1 + random() % 255);
        reason = OperatorRefusal::kCount;  // malformed, bad_mac, unknown_key or not_authenticated,
                                           // depending on the byte
        break;
      }
      case 3:  // malformed: random bytes of a random length
        d.resize(random() % 300);
        for (std::byte& b : d)
          b = static_cast<std::byte>(random());
        reason = OperatorRefusal::kMalformed;
        break;
      case 4:  // another key id
        d = datagram(bad, counter_ + 1, other_id);
        reason = OperatorRefusal::kUnknownKey;
        break;
    }
    const GateVerdict v = gate_.check(d, now);
    ASSERT_FALSE(v.accepted()) << "bad command " << i << " obeyed";
    if (reason == OperatorRefusal::kCount)
      ASSERT_TRUE(v.refusal == OperatorRefusal::kMalformed ||
                  v.refusal == OperatorRefusal::kBadMac ||
                  v.refusal == OperatorRefusal::kUnknownKey ||
                  v.refusal == OperatorRefusal::kNotAuthenticated)
          << i << ": " << msg::to_string(v.refusal);
    else
      ASSERT_EQ(v.refusal, reason) << i;
    ++expected[static_cast<std::size_t>(v.refusal)];
  }
  EXPECT_FALSE(gate_.estop());
  EXPECT_FALSE(gate_.paused());
  EXPECT_EQ(gate_.holder(), kAlice);
  EXPECT_EQ(valid_obeyed, valid_sent);
  EXPECT_EQ(gate_.status().accepted, valid_sent);
  std::uint64_t refused = 0;
  for (std::size_t r = 0; r < msg::kOperatorRefusalCount; ++r) {
    EXPECT_EQ(gate_.status().refused[r], expected[r]) << msg::kOperatorRefusalNames[r];
    refused += gate_.status().refused[r];
  }
  EXPECT_EQ(refused, 1000u);
  EXPECT_GE(gate_.refused(OperatorRefusal::kBadMac), 200u);
  EXPECT_EQ(gate_.refused(OperatorRefusal::kReplayed), 200u);
  EXPECT_GE(gate_.refused(OperatorRefusal::kUnknownKey), 200u);
  // And the valid e-stop after all that is obeyed at once.
  EXPECT_TRUE(send(command(kAlice, OperatorVerb::kEstop), now).accepted());
  EXPECT_TRUE(gate_.estop());
}

TEST_F(OperatorGateTest, CheckDoesNotAllocate) {
  const std::vector<std::byte> take =
      datagram(command(kAlice, OperatorVerb::kTakeControl), 1, key_);
  const std::vector<std::byte> forged =
      datagram(command(kBob, OperatorVerb::kEstop), 2, make_key(1, 3));
  const std::vector<std::byte> buffer =
      datagram(write_buffer(kAlice, "drive.command", "speed_mps", 1.0), 3, key_);
  test::AllocationGuard guard;
  EXPECT_TRUE(gate_.check(take, 0).accepted());
  EXPECT_FALSE(gate_.check(forged, 1).accepted());
  EXPECT_TRUE(gate_.check(buffer, 2).accepted());
  gate_.tick(3);
  EXPECT_EQ(guard.count(), 0u);
}

}  // namespace
}  // namespace traverse::planning::operator_link
