// Board links (drivers/udp/bridge_link.hpp; docs/udp.md "Board links"): two boards' ends in one
// process over loopback, as the board split joins eye and planner boards. Channels both ways on
// one socket per board, routed by channel id; cycles allocation-free; a datagram from any address
// but the writer board's refused and counted under its channel's name; a channel too large for a
// datagram refused at start-up with its size.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <thread>

#include "drivers/udp/bridge_link.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::drivers::udp {
namespace {

struct PoseLike {
  static constexpr std::uint16_t kTypeId = 920;
  static constexpr const char* kTypeName = "test.PoseLike";
  std::uint64_t index = 0;
  double x = 0.0;
};
struct StatusLike {
  static constexpr std::uint16_t kTypeId = 921;
  static constexpr const char* kTypeName = "test.StatusLike";
  std::uint32_t serial = 0;
  std::uint32_t state = 0;
};
struct TooLarge {  // like msg::LabelledPoints: more than one datagram's payload
  static constexpr std::uint16_t kTypeId = 922;
  static constexpr const char* kTypeName = "test.TooLarge";
  std::byte data[rcs::kWireMaxPayload + 1];
};
constexpr auto kKnownTypes = rcs::type_table<PoseLike, StatusLike>();
constexpr std::uint16_t kPoseId = 3;
constexpr std::uint16_t kStatusId = 9;

// Loopback delivers within the send call in practice; this bounds the wait if it ever lags.
template <class Done, class Step>
void drain_until(Done done, Step step) {
  for (int i = 0; i < 200 && !done(); ++i) {
    step();
    if (!done())
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// A planner board (writes the pose, reads the status) and an eye board (the other way round).
struct TwoBoards {
  test::LocalChannel<PoseLike> planner_pose{rcs::ChannelMode::kLatest, 2};
  test::LocalChannel<PoseLike> eye_pose{rcs::ChannelMode::kLatest, 2};
  test::LocalChannel<StatusLike> eye_status{rcs::ChannelMode::kLatest, 2};
  test::LocalChannel<StatusLike> planner_status{rcs::ChannelMode::kLatest, 2};
  BridgeLink planner;
  BridgeLink eye;

  void open() {
    std::string error;
    ASSERT_TRUE(planner.open(UdpEndpoint{kLoopbackAddress, 0}, error)) << error;
    ASSERT_TRUE(eye.open(UdpEndpoint{kLoopbackAddress, 0}, error)) << error;
    const UdpEndpoint planner_at = planner.socket().local_endpoint();
    const UdpEndpoint eye_at = eye.socket().local_endpoint();
    BridgeSenderConfig to_eye{kPoseId, eye_at, {}, 0};
    BridgeSenderConfig to_planner{kStatusId, planner_at, {}, 0};
    BridgeReceiverConfig pose_in{kPoseId, kKnownTypes, planner_at, 64};
    BridgeReceiverConfig status_in{kStatusId, kKnownTypes, eye_at, 64};
    ASSERT_TRUE(planner.add_sender("pose.local", planner_pose.core(), to_eye, error)) << error;
    ASSERT_TRUE(planner.add_receiver("sp1_left.status", planner_status.core(), status_in, error))
        << error;
    ASSERT_TRUE(eye.add_sender("sp1_left.status", eye_status.core(), to_planner, error)) << error;
    ASSERT_TRUE(eye.add_receiver("pose.local", eye_pose.core(), pose_in, error)) << error;
  }
};

TEST(BridgeLink, CarriesChannelsBothWaysWithoutAllocating) {
  ASSERT_TRUE(test::allocation_counting_active());
  TwoBoards boards;
  boards.open();
  auto pose_out = boards.planner_pose.writer();
  auto pose_in = boards.eye_pose.reader();
  auto status_out = boards.eye_status.writer();
  auto status_in = boards.planner_status.reader();
  std::uint64_t i = 0;
  std::uint64_t poses = 0, statuses = 0, wrong = 0, last_index = 0;
  rcs::Nanos now = 0;
  // One 50 Hz cycle of each board: write, bridge, read what came (loopback: in the same cycle).
  auto cycle = [&] {
    ++i;
    pose_out.write(PoseLike{i, 0.25 * static_cast<double>(i)});
    status_out.write(StatusLike{static_cast<std::uint32_t>(i), 2});
    boards.planner.cycle(now);
    boards.eye.cycle(now);
    boards.planner.cycle(now);
    PoseLike p;
    if (pose_in.read(p).is_new()) {
      ++poses;
      last_index = p.index;
      wrong += p.x != 0.25 * static_cast<double>(p.index);
    }
    StatusLike s;
    if (status_in.read(s).is_new()) {
      ++statuses;
      wrong += s.state != 2;
    }
    now += 20 * rcs::kNanosPerMilli;
  };
  EXPECT_EQ(test::allocations_in_steady_state(10, 200, cycle), 0u);
  EXPECT_EQ(wrong, 0u);
  EXPECT_GE(poses, 200u);  // loopback loses nothing at this rate
  EXPECT_GE(statuses, 200u);
  EXPECT_EQ(last_index, i);
  EXPECT_EQ(boards.planner.refused(), 0u);
  EXPECT_EQ(boards.eye.refused(), 0u);
  EXPECT_EQ(boards.eye.receiver(0).counters().lost, 0u);
  EXPECT_EQ(boards.planner.sender(0).counters().sent, i);
}

TEST(BridgeLink, RefusesEveryPeerButTheWriterBoardAndCountsItByName) {
  TwoBoards boards;
  boards.open();
  auto pose_in = boards.eye_pose.reader();
  // An impostor on another port sends a well-formed pose datagram for the right channel id.
  UdpSocket impostor;
  ASSERT_TRUE(impostor.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
  std::byte datagram[rcs::kWireHeaderSize + sizeof(PoseLike)];
  const PoseLike fake{99, 123.0};
  rcs::WireHeader header;
  header.type_id = PoseLike::kTypeId;
  header.channel_id = kPoseId;
  header.sequence = 1000;
  const std::size_t n =
      rcs::encode_datagram(header, std::as_bytes(std::span(&fake, 1)), std::span(datagram));
  ASSERT_EQ(n, sizeof datagram);
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(impostor.send_to(std::span(datagram, n), boards.eye.socket().local_endpoint()).status,
              UdpStatus::kOk);
  // And one for a channel id this board has no receiver for.
  header.channel_id = 77;
  rcs::encode_datagram(header, std::as_bytes(std::span(&fake, 1)), std::span(datagram));
  ASSERT_EQ(impostor.send_to(std::span(datagram, n), boards.eye.socket().local_endpoint()).status,
            UdpStatus::kOk);
  drain_until([&] { return boards.eye.refused() == 4; }, [&] { boards.eye.cycle(0); });
  EXPECT_EQ(boards.eye.receiver(0).counters().wrong_peer, 3u);
  EXPECT_EQ(boards.eye.counters().unrouted, 1u);
  EXPECT_EQ(boards.eye.refused(), 4u);
  PoseLike p;
  EXPECT_FALSE(pose_in.read(p).is_new());  // nothing of the impostor's reached the channel
  const std::string report = boards.eye.report();
  EXPECT_NE(report.find("bridge recv pose.local"), std::string::npos) << report;
  EXPECT_NE(report.find("wrong peer 3"), std::string::npos) << report;
  EXPECT_NE(report.find("unrouted 1"), std::string::npos) << report;

  // The writer board's own pose, after the impostor's higher sequence, still gets through: the
  // refused datagrams never touched the receiver's sequence.
  boards.planner_pose.writer().write(PoseLike{1, 0.25});
  drain_until([&] { return boards.eye.receiver(0).counters().accepted == 1; },
              [&] {
                boards.planner.cycle(0);
                boards.eye.cycle(0);
              });
  ASSERT_TRUE(pose_in.read(p).is_new());
  EXPECT_EQ(p.index, 1u);
}

// A board that starts after the other has sent (the supervisor's start command before the eye
// board was up) still gets the channel's last message: the sender repeats it when nothing new
// comes, and a receiver that has it counts the repeat without refusing or rewriting it.
TEST(BridgeLink, ABoardThatStartsLateGetsTheLastMessageByTheRepeat) {
  std::string error;
  std::uint16_t port = 0;
  {
    UdpSocket probe;  // a free port, released for the late board
    ASSERT_TRUE(probe.open(UdpEndpoint{kLoopbackAddress, 0}).ok());
    port = probe.local_endpoint().port;
  }
  BridgeLink planner;
  ASSERT_TRUE(planner.open(UdpEndpoint{kLoopbackAddress, 0}, error)) << error;
  test::LocalChannel<StatusLike> command(rcs::ChannelMode::kQueued, 8);
  BridgeSenderConfig to_eye{kStatusId, UdpEndpoint{kLoopbackAddress, port}, {}, 0};
  to_eye.repeat_after = 100 * rcs::kNanosPerMilli;
  ASSERT_TRUE(planner.add_sender("sp1_left.command", command.core(), to_eye, error)) << error;
  command.writer().write(StatusLike{1, 7});
  planner.cycle(0);  // sent to nobody: the eye board is not up yet
  EXPECT_EQ(planner.sender(0).counters().sent, 1u);

  BridgeLink eye;
  ASSERT_TRUE(eye.open(UdpEndpoint{kLoopbackAddress, port}, error)) << error;
  test::LocalChannel<StatusLike> received(rcs::ChannelMode::kQueued, 8);
  BridgeReceiverConfig in{kStatusId, kKnownTypes, planner.socket().local_endpoint(), 64};
  ASSERT_TRUE(eye.add_receiver("sp1_left.command", received.core(), in, error)) << error;
  auto reader = received.reader();
  planner.cycle(50 * rcs::kNanosPerMilli);  // not yet due
  EXPECT_EQ(planner.sender(0).counters().repeated, 0u);
  planner.cycle(100 * rcs::kNanosPerMilli);
  EXPECT_EQ(planner.sender(0).counters().repeated, 1u);
  drain_until([&] { return eye.receiver(0).counters().accepted == 1; }, [&] { eye.cycle(0); });
  StatusLike s;
  ASSERT_TRUE(reader.read(s).is_new());
  EXPECT_EQ(s.state, 7u);
  // The next repeat is counted and ignored: nothing new in the channel, nothing refused.
  planner.cycle(200 * rcs::kNanosPerMilli);
  drain_until([&] { return eye.receiver(0).counters().repeated == 1; }, [&] { eye.cycle(0); });
  EXPECT_EQ(eye.receiver(0).counters().repeated, 1u);
  EXPECT_FALSE(reader.read(s).is_new());
  EXPECT_EQ(eye.refused(), 0u);
  EXPECT_EQ(planner.sender(0).counters().sent, 1u);
}

// A writer board that restarts (systemd after a crash) begins its channels again at the first
// generation. Within a second of the last accepted message an older sequence is stale (a replay,
// refused); after a second of quiet it is the board come back: accepted, counted as a restart.
TEST(BridgeLink, AWriterBoardThatRestartsIsAcceptedAgainAfterASecondOfQuiet) {
  std::string error;
  auto planner = std::make_unique<BridgeLink>();
  ASSERT_TRUE(planner->open(UdpEndpoint{kLoopbackAddress, 0}, error)) << error;
  const UdpEndpoint planner_at = planner->socket().local_endpoint();
  BridgeLink eye;
  ASSERT_TRUE(eye.open(UdpEndpoint{kLoopbackAddress, 0}, error)) << error;
  test::LocalChannel<PoseLike> received(rcs::ChannelMode::kLatest, 2);
  BridgeReceiverConfig in{kPoseId, kKnownTypes, planner_at, 64};
  ASSERT_TRUE(eye.add_receiver("pose.local", received.core(), in, error)) << error;
  auto reader = received.reader();
  const BridgeSenderConfig to_eye{kPoseId, eye.socket().local_endpoint(), {}, 0};
  auto pose = std::make_unique<test::LocalChannel<PoseLike>>(rcs::ChannelMode::kLatest, 2);
  ASSERT_TRUE(planner->add_sender("pose.local", pose->core(), to_eye, error)) << error;
  const rcs::Nanos ms = rcs::kNanosPerMilli;
  rcs::Nanos now = 0;
  for (std::uint64_t i = 1; i <= 5; ++i) {  // sequences first .. first + 4
    pose->writer().write(PoseLike{i, 0.0});
    planner->cycle(now);
    drain_until([&] { return eye.receiver(0).counters().accepted == i; }, [&] { eye.cycle(now); });
    now += 20 * ms;
  }
  const rcs::Nanos last_accept = now - 20 * ms;
  // The planner board restarts on the same address: a new store, sequences from the start.
  planner.reset();
  pose = std::make_unique<test::LocalChannel<PoseLike>>(rcs::ChannelMode::kLatest, 2);
  BridgeLink restarted;
  ASSERT_TRUE(restarted.open(planner_at, error)) << error;
  ASSERT_TRUE(restarted.add_sender("pose.local", pose->core(), to_eye, error)) << error;
  pose->writer().write(PoseLike{100, 0.0});
  restarted.cycle(0);
  drain_until([&] { return eye.receiver(0).counters().stale == 1; },
              [&] { eye.cycle(last_accept + 500 * ms); });
  EXPECT_EQ(eye.receiver(0).counters().stale, 1u);  // within the quiet time: refused
  EXPECT_EQ(eye.peer_restarts(0), 0u);
  pose->writer().write(PoseLike{101, 0.0});
  restarted.cycle(0);
  drain_until([&] { return eye.receiver(0).counters().accepted == 6; },
              [&] { eye.cycle(last_accept + 1000 * ms); });
  EXPECT_EQ(eye.peer_restarts(0), 1u);
  PoseLike p;
  ASSERT_TRUE(reader.read(p).is_new());
  EXPECT_EQ(p.index, 101u);
}

TEST(BridgeLink, RefusesAChannelTooLargeForOneDatagramAndASecondReceiverForAnId) {
  BridgeLink link;
  std::string error;
  ASSERT_TRUE(link.open(UdpEndpoint{kLoopbackAddress, 0}, error)) << error;
  auto big = std::make_unique<test::LocalChannel<TooLarge>>(rcs::ChannelMode::kLatest, 2);
  BridgeSenderConfig to{5, UdpEndpoint{kLoopbackAddress, 9}, {}, 0};
  EXPECT_FALSE(link.add_sender("sp1_left.points", big->core(), to, error));
  EXPECT_NE(error.find("sp1_left.points"), std::string::npos) << error;
  EXPECT_NE(error.find("larger than one datagram's payload"), std::string::npos) << error;
  EXPECT_EQ(link.senders(), 0u);

  test::LocalChannel<PoseLike> a, b;
  BridgeReceiverConfig in{kPoseId, kKnownTypes, UdpEndpoint{kLoopbackAddress, 9}, 64};
  ASSERT_TRUE(link.add_receiver("pose.local", a.core(), in, error)) << error;
  EXPECT_FALSE(link.add_receiver("pose.other", b.core(), in, error));
  EXPECT_NE(error.find("already has a receiver (pose.local)"), std::string::npos) << error;

  // An address already in use is refused with the address.
  BridgeLink again;
  EXPECT_FALSE(again.open(link.socket().local_endpoint(), error));
  EXPECT_NE(error.find("127.0.0.1:"), std::string::npos) << error;
}

}  // namespace
}  // namespace traverse::drivers::udp
