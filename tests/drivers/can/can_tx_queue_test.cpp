// The latest-wins transmit queue: a burst of wheel commands beyond the socket buffer never loses
// the newest one (paper section 5: wheel speeds every 20 ms; DESIGN.md section 5).
#include "drivers/can/can_tx_queue.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>

#include "tests/drivers/can/can_test_peer.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::can {
namespace {

constexpr std::uint32_t kWheelCommandId = 0x120;
constexpr std::uint32_t kHeartbeatId = 0x700;

CanFrame wheel_command(std::uint32_t sequence) {
  const std::uint8_t data[] = {static_cast<std::uint8_t>(sequence >> 8),
                               static_cast<std::uint8_t>(sequence), 0x10, 0x20};
  return make_standard_frame(kWheelCommandId, data, 4);
}
std::uint32_t sequence_of(const ::can_frame& cf) {
  return (static_cast<std::uint32_t>(cf.data[0]) << 8) | cf.data[1];
}

TEST(CanTxQueue, NewerFrameWithTheSameIdReplacesThePendingOne) {
  CanTxQueue q;
  EXPECT_EQ(q.submit(wheel_command(1)), SubmitStatus::kQueued);
  EXPECT_EQ(q.submit(make_standard_frame(kHeartbeatId, nullptr, 0)), SubmitStatus::kQueued);
  EXPECT_EQ(q.submit(wheel_command(2)), SubmitStatus::kReplaced);
  EXPECT_EQ(q.submit(make_extended_frame(kWheelCommandId, nullptr, 0)), SubmitStatus::kQueued);
  EXPECT_EQ(q.size(), 3U);
  EXPECT_EQ(q.submit(make_standard_frame(0x800, nullptr, 0)), SubmitStatus::kInvalid);
  for (std::uint32_t id = 0; q.size() < kTxQueueCapacity; ++id)
    q.submit(make_standard_frame(id, nullptr, 0));
  EXPECT_EQ(q.submit(make_standard_frame(0x7FF, nullptr, 0)), SubmitStatus::kFull);
  EXPECT_EQ(q.counters().replaced, 1U);
  EXPECT_EQ(q.counters().rejected_full, 1U);

  // Flushed in first-submitted order; the wheel command kept its turn but carries the newer data.
  const auto pair = test::make_socket_pair();
  CanSocket socket;
  ASSERT_EQ(socket.adopt(pair.ours), 0);
  const FlushResult r = q.flush(socket);
  EXPECT_EQ(r.sent, kTxQueueCapacity);
  EXPECT_EQ(r.status, WriteStatus::kSent);
  EXPECT_TRUE(q.empty());
  ::can_frame cf;
  ASSERT_TRUE(test::peer_receive(pair.peer, cf));
  EXPECT_EQ(cf.can_id, kWheelCommandId);
  EXPECT_EQ(sequence_of(cf), 2U);
  ASSERT_TRUE(test::peer_receive(pair.peer, cf));
  EXPECT_EQ(cf.can_id, kHeartbeatId);
  ::close(pair.peer);
}

TEST(CanTxQueue, BurstBeyondTheSocketBufferNeverLosesTheNewestCommand) {
  const auto pair = test::make_socket_pair();
  CanSocket socket;
  ASSERT_EQ(socket.adopt(pair.ours), 0);
  const int small = 4096;  // the minimum: fills after a handful of frames
  ASSERT_EQ(::setsockopt(socket.fd(), SOL_SOCKET, SO_SNDBUF, &small, sizeof small), 0);

  // The peer (the vehicle) stops reading; the controller keeps commanding every cycle.
  CanTxQueue q;
  std::uint32_t sequence = 0;
  int cycles_blocked = 0;
  while (cycles_blocked < 50) {
    ++sequence;
    q.submit(wheel_command(sequence));
    if (sequence % 10 == 0)
      q.submit(make_standard_frame(kHeartbeatId, nullptr, 0));
    const FlushResult r = q.flush(socket);
    if (r.status == WriteStatus::kWouldBlock)
      ++cycles_blocked;
    ASSERT_LT(sequence, 100000U) << "the socket buffer never filled";
    ASSERT_LE(q.size(), 2U);  // one pending frame per id, whatever the burst
  }
  EXPECT_GT(q.counters().replaced, 40U);
  EXPECT_GT(socket.counters().would_block, 0U);

  // The peer reads again: drain it and flush until nothing is pending.
  std::uint32_t last = 0;
  std::uint32_t received = 0;
  ::can_frame cf;
  for (int round = 0; round < 100 && (!q.empty() || received == 0); ++round) {
    while (test::peer_receive(pair.peer, cf)) {
      if (cf.can_id != kWheelCommandId)
        continue;
      EXPECT_GT(sequence_of(cf), last) << "commands arrive in order, never an older one after";
      last = sequence_of(cf);
      ++received;
    }
    q.flush(socket);
  }
  while (test::peer_receive(pair.peer, cf)) {
    if (cf.can_id == kWheelCommandId)
      last = sequence_of(cf);
  }
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(last, sequence) << "the newest wheel command must be the last one delivered";
  EXPECT_LT(received, sequence);  // older ones were superseded, by design
  ::close(pair.peer);
}

TEST(CanTxQueue, SubmitAndFlushDoNotAllocate) {
  const auto pair = test::make_socket_pair();
  CanSocket socket;
  ASSERT_EQ(socket.adopt(pair.ours), 0);
  CanTxQueue q;
  std::uint32_t sequence = 0;
  ::can_frame cf;
  const auto allocations = traverse::test::allocations_in_steady_state(5, 200, [&] {
    q.submit(wheel_command(++sequence));
    q.submit(wheel_command(++sequence));
    q.submit(make_standard_frame(kHeartbeatId, nullptr, 0));
    q.flush(socket);
    while (test::peer_receive(pair.peer, cf)) {
    }
  });
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(q.counters().sent, 2U * 205U);
  ::close(pair.peer);
}

}  // namespace
}  // namespace traverse::drivers::can
