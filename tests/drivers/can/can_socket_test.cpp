// CanSocket over a socketpair: read/write, non-blocking behaviour, the software filter (CAN_RAW
// semantics), error frames, bus-off and lost-interface recovery with backoff, zero allocations.
// DESIGN.md section 5.
#include "drivers/can/can_socket.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <vector>

#include "tests/drivers/can/can_test_peer.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::can {
namespace {

using test::make_socket_pair;
using test::peer_receive;
using test::peer_send;
using test::raw_frame;

class CanSocketTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto pair = make_socket_pair();
    peer_ = pair.peer;
    ASSERT_EQ(socket_.adopt(pair.ours), 0);
  }
  void TearDown() override {
    if (peer_ >= 0)
      ::close(peer_);
  }

  CanSocket socket_;
  int peer_ = -1;
};

TEST_F(CanSocketTest, ReadsWhatThePeerSendsThenReportsNone) {
  EXPECT_FALSE(socket_.kernel_filtering());  // a socketpair is not a CAN socket
  ASSERT_TRUE(peer_send(peer_, raw_frame(0x123, {0x11, 0x22})));
  ASSERT_TRUE(peer_send(peer_, raw_frame(0x18FEF100U | CAN_EFF_FLAG, {1, 2, 3, 4, 5, 6, 7, 8})));
  ::can_frame rtr = raw_frame(0x321U | CAN_RTR_FLAG, {});
  rtr.len = 4;
  ASSERT_TRUE(peer_send(peer_, rtr));

  CanFrame f;
  ASSERT_EQ(socket_.read(f, 1000).status, ReadStatus::kFrame);
  EXPECT_EQ(f.id, 0x123U);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.dlc, 2);
  EXPECT_EQ(f.data[1], 0x22);
  EXPECT_EQ(f.timestamp, 1000);
  ASSERT_EQ(socket_.read(f, 2000).status, ReadStatus::kFrame);
  EXPECT_EQ(f.id, 0x18FEF100U);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.data[7], 8);
  ASSERT_EQ(socket_.read(f, 3000).status, ReadStatus::kFrame);
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.dlc, 4);
  // Nothing waiting: returns at once instead of blocking.
  EXPECT_EQ(socket_.read(f, 4000).status, ReadStatus::kNone);
  EXPECT_EQ(socket_.counters().frames_in, 3U);
}

TEST_F(CanSocketTest, WriteReachesThePeerAsStructCanFrame) {
  const std::uint8_t data[] = {0xDE, 0xAD, 0xBE, 0xEF};
  ASSERT_EQ(socket_.write(make_extended_frame(0x0CF00400, data, 4)).status, WriteStatus::kSent);
  ::can_frame cf;
  ASSERT_TRUE(peer_receive(peer_, cf));
  EXPECT_EQ(cf.can_id, 0x0CF00400U | CAN_EFF_FLAG);
  EXPECT_EQ(cf.len, 4);
  EXPECT_EQ(cf.data[3], 0xEF);
  EXPECT_EQ(socket_.counters().frames_out, 1U);
  EXPECT_EQ(socket_.write(make_standard_frame(0x900, nullptr, 0)).status, WriteStatus::kError);
}

TEST_F(CanSocketTest, WriteReportsWouldBlockWhenTheBufferIsFull) {
  const int small = 4096;
  ASSERT_EQ(::setsockopt(socket_.fd(), SOL_SOCKET, SO_SNDBUF, &small, sizeof small), 0);
  int sent = 0;
  WriteResult w;
  for (int i = 0; i < 100000; ++i) {
    w = socket_.write(make_standard_frame(0x100, nullptr, 0));
    if (w.status != WriteStatus::kSent)
      break;
    ++sent;
  }
  ASSERT_EQ(w.status, WriteStatus::kWouldBlock);
  EXPECT_GT(sent, 0);
  EXPECT_EQ(socket_.counters().would_block, 1U);
  ::can_frame cf;
  int drained = 0;
  while (peer_receive(peer_, cf))
    ++drained;
  EXPECT_EQ(drained, sent);
  EXPECT_EQ(socket_.write(make_standard_frame(0x100, nullptr, 0)).status, WriteStatus::kSent);
}

TEST(CanFilter, MirrorsCanRawSemantics) {
  const auto sff = [](std::uint32_t id) { return make_standard_frame(id, nullptr, 0); };
  const auto eff = [](std::uint32_t id) { return make_extended_frame(id, nullptr, 0); };
  const std::array<CanFilter, 1> exact_sff = {standard_id_filter(0x123)};
  EXPECT_TRUE(filter_accepts(exact_sff, 0, sff(0x123)));
  EXPECT_FALSE(filter_accepts(exact_sff, 0, sff(0x124)));
  EXPECT_FALSE(filter_accepts(exact_sff, 0, eff(0x123)));  // EFF flag in the mask
  CanFrame remote = sff(0x123);
  remote.rtr = true;
  EXPECT_TRUE(filter_accepts(exact_sff, 0, remote));  // RTR not in the mask

  // Without the EFF flag in the mask an extended frame with the same low bits passes too.
  const std::array<CanFilter, 1> loose = {CanFilter{0x123, kStandardIdMask}};
  EXPECT_TRUE(filter_accepts(loose, 0, eff(0x123)));

  const std::array<CanFilter, 1> exact_eff = {extended_id_filter(0x18FEF100)};
  EXPECT_TRUE(filter_accepts(exact_eff, 0, eff(0x18FEF100)));
  EXPECT_FALSE(filter_accepts(exact_eff, 0, eff(0x18FEF101)));
  EXPECT_FALSE(filter_accepts(exact_eff, 0, sff(0x100)));

  // A range: 0x200..0x2FF.
  const std::array<CanFilter, 1> range = {CanFilter{0x200, 0x700 | kEffFlag}};
  EXPECT_TRUE(filter_accepts(range, 0, sff(0x2AB)));
  EXPECT_FALSE(filter_accepts(range, 0, sff(0x3AB)));

  // Inverted: everything but 0x123.
  const std::array<CanFilter, 1> inverted = {CanFilter{0x123 | kInvFilter, kStandardIdMask}};
  EXPECT_FALSE(filter_accepts(inverted, 0, sff(0x123)));
  EXPECT_TRUE(filter_accepts(inverted, 0, sff(0x124)));

  // No filters: no data frame. Error frames only through the error mask, never through filters.
  EXPECT_FALSE(filter_accepts({}, 0, sff(0x123)));
  CanFrame error;
  error.error = true;
  error.id = CAN_ERR_BUSOFF;
  const std::array<CanFilter, 1> all = {CanFilter{0, 0}};
  EXPECT_TRUE(filter_accepts(all, 0, sff(0x7FF)));
  EXPECT_FALSE(filter_accepts(all, 0, error));
  EXPECT_FALSE(filter_accepts(all, CAN_ERR_CRTL, error));
  EXPECT_TRUE(filter_accepts({}, CAN_ERR_BUSOFF | CAN_ERR_CRTL, error));
}

TEST_F(CanSocketTest, SoftwareFilterAppliedOnANonCanDescriptor) {
  const std::array<CanFilter, 2> filters = {standard_id_filter(0x100),
                                            CanFilter{0x200, 0x700 | kEffFlag}};
  ASSERT_TRUE(socket_.set_filters(filters));
  for (std::uint32_t id : {0x100U, 0x101U, 0x2FFU, 0x100U | CAN_EFF_FLAG, 0x250U})
    ASSERT_TRUE(peer_send(peer_, raw_frame(id, {static_cast<std::uint8_t>(id)})));
  CanFrame f;
  std::vector<std::uint32_t> got;
  while (socket_.read(f).status == ReadStatus::kFrame)
    got.push_back(f.id);
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x100, 0x2FF, 0x250}));
  EXPECT_EQ(socket_.counters().filtered_out, 2U);

  std::array<CanFilter, kMaxFilters + 1> too_many{};
  EXPECT_FALSE(socket_.set_filters(too_many));
  socket_.clear_filters();
  ASSERT_TRUE(peer_send(peer_, raw_frame(0x101, {})));
  EXPECT_EQ(socket_.read(f).status, ReadStatus::kFrame);
}

TEST_F(CanSocketTest, ErrorFramesAreDecodedIntoStateAndCounters) {
  // Error frames are off by default, as on a CAN_RAW socket.
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                         {0, CAN_ERR_CRTL_TX_WARNING, 0, 0, 0, 0, 0, 0})));
  CanFrame f;
  EXPECT_EQ(socket_.read(f).status, ReadStatus::kNone);
  EXPECT_EQ(socket_.counters().filtered_out, 1U);

  ASSERT_TRUE(socket_.enable_error_frames());
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                         {0, CAN_ERR_CRTL_TX_WARNING, 0, 0, 0, 0, 0, 0})));
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(socket_.bus_state(), BusState::kWarning);

  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT,
                                         {0, CAN_ERR_CRTL_RX_PASSIVE, 0, 0, 0, 0, 97, 130})));
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_EQ(socket_.bus_state(), BusState::kPassive);
  EXPECT_TRUE(socket_.last_error_frame().has_counters);
  EXPECT_EQ(socket_.last_error_frame().tx_error_count, 97);
  EXPECT_EQ(socket_.last_error_frame().rx_error_count, 130);

  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_ACK | CAN_ERR_LOSTARB |
                                             CAN_ERR_PROT | CAN_ERR_TX_TIMEOUT,
                                         {3, 0, CAN_ERR_PROT_BIT, 0, 0, 0, 0, 0})));
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {})));
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_EQ(socket_.bus_state(), BusState::kActive);

  const CanCounters& c = socket_.counters();
  EXPECT_EQ(c.error_frames, 4U);
  EXPECT_EQ(c.error_warning, 1U);
  EXPECT_EQ(c.error_passive, 1U);
  EXPECT_EQ(c.no_ack, 1U);
  EXPECT_EQ(c.lost_arbitration, 1U);
  EXPECT_EQ(c.protocol_errors, 1U);
  EXPECT_EQ(c.tx_timeout, 1U);
  EXPECT_EQ(c.restarted, 1U);
  EXPECT_EQ(c.frames_in, 0U);  // error frames are not data
  EXPECT_TRUE(socket_.is_open());
}

TEST(ErrorFrame, DecodesBusOff) {
  CanFrame f;
  f.error = true;
  f.id = CAN_ERR_BUSOFF;
  const ErrorFrameInfo info = decode_error_frame(f);
  EXPECT_TRUE(info.bus_off);
  EXPECT_EQ(info.state, BusState::kBusOff);
  EXPECT_FALSE(decode_error_frame(make_standard_frame(CAN_ERR_BUSOFF, nullptr, 0)).bus_off);
}

// Supplies new socketpair ends on reopen after failing a given number of times.
struct ReopenScript {
  int failures_left = 0;
  int calls = 0;
  int peer = -1;

  static int hook(void* context) {
    auto* self = static_cast<ReopenScript*>(context);
    ++self->calls;
    if (self->failures_left > 0) {
      --self->failures_left;
      return -ENODEV;
    }
    const auto pair = make_socket_pair();
    if (self->peer >= 0)
      ::close(self->peer);
    self->peer = pair.peer;
    return pair.ours;
  }
  ~ReopenScript() {
    if (peer >= 0)
      ::close(peer);
  }
};

TEST_F(CanSocketTest, BusOffClosesAndPollReopensWithDoublingBackoff) {
  ReopenScript script;
  script.failures_left = 2;
  socket_.set_reopen_hook(&ReopenScript::hook, &script);
  ASSERT_TRUE(socket_.enable_error_frames());
  const std::array<CanFilter, 1> filters = {standard_id_filter(0x100)};
  ASSERT_TRUE(socket_.set_filters(filters));

  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {})));
  CanFrame f;
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_TRUE(f.error);
  EXPECT_FALSE(socket_.is_open());
  EXPECT_EQ(socket_.close_reason(), CloseReason::kBusOff);
  EXPECT_EQ(socket_.bus_state(), BusState::kBusOff);
  EXPECT_EQ(socket_.counters().bus_off, 1U);
  EXPECT_EQ(socket_.read(f).status, ReadStatus::kClosed);
  EXPECT_EQ(socket_.write(make_standard_frame(0x100, nullptr, 0)).status, WriteStatus::kClosed);

  const rcs::Nanos t0 = 10 * rcs::kNanosPerSecond;
  const rcs::Nanos ms = rcs::kNanosPerMilli;
  EXPECT_EQ(socket_.poll(t0), PollStatus::kWaiting);  // schedules t0 + 100 ms
  EXPECT_EQ(socket_.next_reopen(), t0 + 100 * ms);
  EXPECT_EQ(socket_.poll(t0 + 99 * ms), PollStatus::kWaiting);
  EXPECT_EQ(script.calls, 0);
  EXPECT_EQ(socket_.poll(t0 + 100 * ms), PollStatus::kReopenFailed);
  EXPECT_EQ(socket_.backoff(), 200 * ms);
  EXPECT_EQ(socket_.poll(t0 + 299 * ms), PollStatus::kWaiting);
  EXPECT_EQ(socket_.poll(t0 + 300 * ms), PollStatus::kReopenFailed);
  EXPECT_EQ(socket_.backoff(), 400 * ms);
  EXPECT_EQ(socket_.poll(t0 + 699 * ms), PollStatus::kWaiting);
  EXPECT_EQ(socket_.poll(t0 + 700 * ms), PollStatus::kReopened);
  EXPECT_EQ(script.calls, 3);
  EXPECT_TRUE(socket_.is_open());
  EXPECT_EQ(socket_.bus_state(), BusState::kActive);
  EXPECT_EQ(socket_.backoff(), 100 * ms);
  EXPECT_EQ(socket_.counters().reopens, 1U);
  EXPECT_EQ(socket_.counters().reopen_failures, 2U);
  EXPECT_EQ(socket_.poll(t0 + 701 * ms), PollStatus::kOpen);

  // The filters survive the reopen.
  ASSERT_TRUE(peer_send(script.peer, raw_frame(0x101, {})));
  ASSERT_TRUE(peer_send(script.peer, raw_frame(0x100, {9})));
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_EQ(f.id, 0x100U);
  EXPECT_EQ(f.data[0], 9);
}

// The lockstep runner's socketpair (adopted, no hook, no interface name) has no way back: a
// bus-off keeps it open in kBusOff, and the restart frame ends that state.
TEST_F(CanSocketTest, BusOffOnASocketThatCannotReopenStaysOpenUntilTheRestart) {
  EXPECT_FALSE(socket_.can_reopen());
  ASSERT_TRUE(socket_.enable_error_frames(kBusStateErrors));
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {})));
  CanFrame f;
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_TRUE(socket_.is_open());
  EXPECT_EQ(socket_.bus_state(), BusState::kBusOff);
  EXPECT_EQ(socket_.counters().bus_off, 1U);
  EXPECT_EQ(socket_.poll(1000), PollStatus::kOpen);
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {})));
  ASSERT_EQ(socket_.read(f).status, ReadStatus::kFrame);
  EXPECT_EQ(socket_.bus_state(), BusState::kActive);
  EXPECT_EQ(socket_.counters().restarted, 1U);
  // Not asked for: a protocol error is filtered out.
  ASSERT_TRUE(peer_send(peer_, raw_frame(CAN_ERR_FLAG | CAN_ERR_PROT, {})));
  EXPECT_EQ(socket_.read(f).status, ReadStatus::kNone);
  ReopenScript script;
  socket_.set_reopen_hook(&ReopenScript::hook, &script);
  EXPECT_TRUE(socket_.can_reopen());
}

TEST_F(CanSocketTest, BackoffDoublesUpToFiveSeconds) {
  ReopenScript script;
  script.failures_left = 1000;
  socket_.set_reopen_hook(&ReopenScript::hook, &script);
  ::close(peer_);
  peer_ = -1;
  CanFrame f;
  EXPECT_EQ(socket_.read(f).status, ReadStatus::kClosed);  // end of stream: the peer went away
  EXPECT_EQ(socket_.close_reason(), CloseReason::kInterfaceLost);
  EXPECT_EQ(socket_.counters().interface_lost, 1U);
  rcs::Nanos now = 0;
  EXPECT_EQ(socket_.poll(now), PollStatus::kWaiting);
  std::vector<rcs::Nanos> backoffs;
  for (int i = 0; i < 8; ++i) {
    now = socket_.next_reopen();
    EXPECT_EQ(socket_.poll(now), PollStatus::kReopenFailed);
    backoffs.push_back(socket_.backoff() / rcs::kNanosPerMilli);
  }
  EXPECT_EQ(backoffs, (std::vector<rcs::Nanos>{200, 400, 800, 1600, 3200, 5000, 5000, 5000}));
  EXPECT_EQ(socket_.last_errno(), ENODEV);
}

TEST_F(CanSocketTest, WriteToAVanishedPeerClosesTheSocket) {
  ::close(peer_);
  peer_ = -1;
  const WriteResult w = socket_.write(make_standard_frame(0x10, nullptr, 0));
  EXPECT_EQ(w.status, WriteStatus::kClosed);
  EXPECT_EQ(w.error, EPIPE);
  EXPECT_EQ(socket_.close_reason(), CloseReason::kInterfaceLost);
}

TEST_F(CanSocketTest, BadDescriptorCountsAsInterfaceLostAndReopens) {
  ReopenScript script;
  socket_.set_reopen_hook(&ReopenScript::hook, &script);
  ::close(socket_.fd());  // behind the socket's back: the next read sees EBADF
  CanFrame f;
  const ReadResult r = socket_.read(f);
  EXPECT_EQ(r.status, ReadStatus::kClosed);
  EXPECT_EQ(r.error, EBADF);
  EXPECT_EQ(socket_.poll(0), PollStatus::kWaiting);
  EXPECT_EQ(socket_.poll(kReopenInitialBackoff), PollStatus::kReopened);
  ASSERT_EQ(socket_.write(make_standard_frame(0x55, nullptr, 0)).status, WriteStatus::kSent);
  ::can_frame cf;
  ASSERT_TRUE(peer_receive(script.peer, cf));
  EXPECT_EQ(cf.can_id, 0x55U);
}

TEST_F(CanSocketTest, ClosedByTheCallerStaysClosed) {
  socket_.close();
  EXPECT_EQ(socket_.poll(0), PollStatus::kClosed);
  EXPECT_EQ(socket_.poll(100 * rcs::kNanosPerSecond), PollStatus::kClosed);
}

TEST(CanSocketOpen, MissingInterfaceFailsWithErrno) {
  CanSocket socket;
  const int error = socket.open("nosuchcan0");
  // No CAN support in the container gives EAFNOSUPPORT; a kernel with CAN gives ENODEV.
  EXPECT_TRUE(error == ENODEV || error == EAFNOSUPPORT || error == EPERM || error == EACCES)
      << error;
  EXPECT_FALSE(socket.is_open());
  EXPECT_EQ(open_can_raw("a_name_far_too_long_for_ifnamsiz"), -ENAMETOOLONG);
  EXPECT_EQ(open_can_raw(""), -EINVAL);
}

TEST_F(CanSocketTest, ReadWritePollAndErrorFramesDoNotAllocate) {
  ASSERT_TRUE(socket_.enable_error_frames());
  const std::array<CanFilter, 2> filters = {standard_id_filter(0x100), standard_id_filter(0x200)};
  ASSERT_TRUE(socket_.set_filters(filters));
  const ::can_frame incoming = raw_frame(0x200, {1, 2, 3});
  const ::can_frame unwanted = raw_frame(0x300, {1});
  const ::can_frame warning =
      raw_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_RX_WARNING, 0, 0, 0, 0, 0, 0});
  const std::uint8_t data[] = {4, 5};
  const CanFrame outgoing = make_standard_frame(0x100, data, 2);
  CanFrame f;
  ::can_frame cf;
  int frames = 0;
  rcs::Nanos now = 0;
  const auto allocations = traverse::test::allocations_in_steady_state(5, 200, [&] {
    peer_send(peer_, unwanted);
    peer_send(peer_, incoming);
    peer_send(peer_, warning);
    while (socket_.read(f, now).status == ReadStatus::kFrame)
      ++frames;
    socket_.write(outgoing);
    peer_receive(peer_, cf);
    socket_.poll(now);
    now += 20 * rcs::kNanosPerMilli;
  });
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(frames, 2 * 205);
  EXPECT_EQ(socket_.counters().frames_out, 205U);
}

}  // namespace
}  // namespace traverse::drivers::can
