// The supervisor's kernel (rcs::SubordinateTable): commands reach subordinates with fresh
// serials, heartbeats are watched against time limits with warn and fatal counts, and the
// hierarchy is published with the supervisor node as entry 0.
#include "firmware_like/rcs/supervisor.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::rcs {
namespace {

using test::LocalChannel;

class WorkerNode : public Node {
 public:
  using Node::Node;

 protected:
  NodeState execute(const CycleContext&) override { return NodeState::kExec; }
};

// The smallest supervisor node: it polls and publishes every cycle, as the BG2 supervisor and
// the demo's do.
class WatchingNode : public Node {
 public:
  explicit WatchingNode(HeartbeatLimits limits)
      : Node("supervisor"), table_("supervisor", limits) {}
  SubordinateTable& table() { return table_; }

 protected:
  NodeState execute(const CycleContext&) override { return NodeState::kExec; }
  void always(const CycleContext& context) override {
    table_.poll_all(context.now);
    table_.publish(*this, context.now);
  }

 private:
  SubordinateTable table_;
};

struct Wiring {
  LocalChannel<NodeCommand> commands;
  LocalChannel<NodeStatus> statuses;
};

class SupervisorTest : public ::testing::Test {
 protected:
  static constexpr Nanos kPeriod = 100 * kNanosPerMilli;
  SupervisorTest() : supervisor_(HeartbeatLimits{300 * kNanosPerMilli, kNanosPerSecond}) {
    const char* names[] = {"alpha", "beta"};
    for (int i = 0; i < 2; ++i) {
      workers_[i].bind_command(wiring_[i].commands.reader());
      workers_[i].bind_status(wiring_[i].statuses.writer());
      EXPECT_TRUE(supervisor_.table().add(names[i], wiring_[i].commands.writer(),
                                          wiring_[i].statuses.reader()));
    }
    supervisor_.table().bind_hierarchy(hierarchy_.writer());
  }

  // One 10 Hz cycle of everyone; a worker listed in `silent` does not run.
  void cycle(bool alpha_runs = true, bool beta_runs = true) {
    CycleContext context{now_, kPeriod, now_ + kPeriod, cycle_++};
    if (alpha_runs)
      workers_[0].run_cycle(context);
    if (beta_runs)
      workers_[1].run_cycle(context);
    supervisor_.run_cycle(context);
    now_ += kPeriod;
  }

  HierarchyStatus published() {
    HierarchyStatus status;
    hierarchy_reader_.read(status);
    return status;
  }

  Wiring wiring_[2];
  WorkerNode workers_[2] = {WorkerNode("alpha"), WorkerNode("beta")};
  WatchingNode supervisor_;
  LocalChannel<HierarchyStatus> hierarchy_;
  ChannelReader<HierarchyStatus> hierarchy_reader_ = hierarchy_.reader();
  Nanos now_ = 0;
  std::uint64_t cycle_ = 0;
};

TEST_F(SupervisorTest, StartCommandReachesEverySubordinate) {
  cycle();
  supervisor_.table().command_all(CommandVerb::kStart);
  cycle();
  EXPECT_EQ(workers_[0].state(), NodeState::kExec);
  EXPECT_EQ(workers_[1].state(), NodeState::kExec);
  cycle();  // the supervisor sees the status that echoes its serials
  const HierarchyStatus h = published();
  ASSERT_EQ(h.count, 3u);
  EXPECT_STREQ(h.entries[0].name, "supervisor");
  for (int i = 1; i <= 2; ++i) {
    EXPECT_EQ(h.entries[i].state, NodeState::kExec);
    EXPECT_EQ(h.entries[i].health, NodeHealth::kOk);
    EXPECT_EQ(h.entries[i].echo_serial, h.entries[i].sent_serial);
    EXPECT_NE(h.entries[i].sent_serial, 0u);
  }
  EXPECT_NE(h.entries[1].sent_serial, h.entries[2].sent_serial)
      << "every command has its own serial";
}

TEST_F(SupervisorTest, TheCallersSerialIsSentAsItIsAndRecorded) {
  NodeCommand start;
  start.serial = 77;
  start.verb = CommandVerb::kStart;
  EXPECT_TRUE(supervisor_.table().send(1, start));
  cycle();
  cycle();
  EXPECT_EQ(workers_[1].state(), NodeState::kExec);
  EXPECT_EQ(supervisor_.table().sent_serial(1), 77u);
  EXPECT_EQ(supervisor_.table().sent_verb(1), CommandVerb::kStart);
  EXPECT_EQ(supervisor_.table().commands_sent(1), 1u);
  EXPECT_EQ(supervisor_.table().status(1).echo_serial, 77u);
  EXPECT_EQ(published().entries[2].sent_serial, 77u);
  EXPECT_EQ(supervisor_.table().commands_sent(0), 0u);
  // Nothing bound, nothing sent.
  SubordinateTable unbound("s", HeartbeatLimits{});
  ASSERT_TRUE(unbound.add("nobody"));
  EXPECT_FALSE(unbound.send(0, start));
  EXPECT_FALSE(unbound.poll(0, 0));
}

TEST_F(SupervisorTest, ARepublishedStatusIsNoSignOfLife) {
  cycle();
  const Nanos first = supervisor_.table().heartbeat_at(0);
  EXPECT_TRUE(supervisor_.table().seen(0));
  // The same status written again: new to the reader, but its heartbeat has not moved.
  wiring_[0].statuses.writer().write(workers_[0].last_status());
  EXPECT_TRUE(supervisor_.table().poll(0, first + kPeriod));
  EXPECT_EQ(supervisor_.table().heartbeat_at(0), first);
}

TEST_F(SupervisorTest, SilentNodeGoesLateThenDeadAndRecovers) {
  for (int i = 0; i < 3; ++i)
    cycle();
  EXPECT_EQ(published().entries[2].health, NodeHealth::kOk);
  // beta stops beating: late after 300 ms, dead after 1 s
  for (int i = 0; i < 4; ++i)
    cycle(true, false);
  HierarchyStatus h = published();
  EXPECT_EQ(h.entries[1].health, NodeHealth::kOk);
  EXPECT_EQ(h.entries[2].health, NodeHealth::kLate);
  EXPECT_EQ(h.entries[2].warn_count, 1u);
  EXPECT_FALSE(supervisor_.table().fatal_fault());
  for (int i = 0; i < 7; ++i)
    cycle(true, false);
  h = published();
  EXPECT_EQ(h.entries[2].health, NodeHealth::kDead);
  EXPECT_EQ(h.entries[2].fatal_count, 1u);
  EXPECT_TRUE(supervisor_.table().fatal_fault());
  cycle();
  cycle();
  h = published();
  EXPECT_EQ(h.entries[2].health, NodeHealth::kOk);
  EXPECT_EQ(h.entries[2].warn_count, 1u);
  EXPECT_EQ(h.entries[2].fatal_count, 1u);
  EXPECT_TRUE(supervisor_.table().fatal_fault()) << "a fatal fault is latched";
}

TEST_F(SupervisorTest, NodeThatNeverReportsIsNotConnectedThenDead) {
  cycle(true, false);
  EXPECT_EQ(published().entries[2].health, NodeHealth::kNotConnected);
  for (int i = 0; i < 11; ++i)
    cycle(true, false);
  EXPECT_EQ(published().entries[2].health, NodeHealth::kDead);
}

TEST_F(SupervisorTest, ErrorStateIsReported) {
  cycle();
  supervisor_.table().command(0, CommandVerb::kFirstModuleVerb);  // WorkerNode refuses module verbs
  cycle();
  cycle();
  const HierarchyStatus h = published();
  EXPECT_EQ(h.entries[1].state, NodeState::kError);
  EXPECT_EQ(h.entries[1].health, NodeHealth::kError);
  EXPECT_TRUE(supervisor_.table().fatal_fault());
}

TEST_F(SupervisorTest, SteadyStateAllocatesNothing) {
  supervisor_.table().command_all(CommandVerb::kStart);
  const auto allocations = test::allocations_in_steady_state(10, 500, [&] { cycle(); });
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::rcs
