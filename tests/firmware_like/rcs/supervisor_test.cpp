// The supervisor skeleton: commands reach subordinates with fresh serials, heartbeats are
// watched against time limits with warn and fatal counts, and the hierarchy is published.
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

struct Wiring {
  LocalChannel<NodeCommand> commands;
  LocalChannel<NodeStatus> statuses;
};

class SupervisorTest : public ::testing::Test {
 protected:
  static constexpr Nanos kPeriod = 100 * kNanosPerMilli;
  SupervisorTest()
      : supervisor_("supervisor", HeartbeatLimits{300 * kNanosPerMilli, kNanosPerSecond}) {
    const char* names[] = {"alpha", "beta"};
    for (int i = 0; i < 2; ++i) {
      workers_[i].bind_command(wiring_[i].commands.reader());
      workers_[i].bind_status(wiring_[i].statuses.writer());
      EXPECT_TRUE(supervisor_.add_subordinate(names[i], wiring_[i].commands.writer(),
                                              wiring_[i].statuses.reader()));
    }
    supervisor_.bind_hierarchy(hierarchy_.writer());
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
  Supervisor supervisor_;
  LocalChannel<HierarchyStatus> hierarchy_;
  ChannelReader<HierarchyStatus> hierarchy_reader_ = hierarchy_.reader();
  Nanos now_ = 0;
  std::uint64_t cycle_ = 0;
};

TEST_F(SupervisorTest, StartCommandReachesEverySubordinate) {
  cycle();
  supervisor_.command_all(CommandVerb::kStart);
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

TEST_F(SupervisorTest, StartingTheSupervisorStartsItsSubordinates) {
  LocalChannel<NodeCommand> own;
  supervisor_.bind_command(own.reader());
  NodeCommand start;
  start.serial = 1;
  start.verb = CommandVerb::kStart;
  own.writer().write(start);
  cycle();
  cycle();
  EXPECT_EQ(supervisor_.state(), NodeState::kExec);
  EXPECT_EQ(workers_[0].state(), NodeState::kExec);
  EXPECT_EQ(workers_[1].state(), NodeState::kExec);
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
  EXPECT_FALSE(supervisor_.fatal_fault());
  for (int i = 0; i < 7; ++i)
    cycle(true, false);
  h = published();
  EXPECT_EQ(h.entries[2].health, NodeHealth::kDead);
  EXPECT_EQ(h.entries[2].fatal_count, 1u);
  EXPECT_TRUE(supervisor_.fatal_fault());
  cycle();
  cycle();
  h = published();
  EXPECT_EQ(h.entries[2].health, NodeHealth::kOk);
  EXPECT_EQ(h.entries[2].warn_count, 1u);
  EXPECT_EQ(h.entries[2].fatal_count, 1u);
  EXPECT_TRUE(supervisor_.fatal_fault()) << "a fatal fault is latched";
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
  supervisor_.command(0, CommandVerb::kFirstModuleVerb);  // WorkerNode refuses module verbs
  cycle();
  cycle();
  const HierarchyStatus h = published();
  EXPECT_EQ(h.entries[1].state, NodeState::kError);
  EXPECT_EQ(h.entries[1].health, NodeHealth::kError);
  EXPECT_TRUE(supervisor_.fatal_fault());
}

TEST_F(SupervisorTest, SteadyStateAllocatesNothing) {
  supervisor_.command_all(CommandVerb::kStart);
  const auto allocations = test::allocations_in_steady_state(10, 500, [&] { cycle(); });
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::rcs
