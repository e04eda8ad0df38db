// The RCS handshake as a superior sees it: a command serial is acted on once, the status echoes
// it with EXEC / DONE / ERROR, the heartbeat advances every cycle, timing is reported.
#include "firmware_like/rcs/node.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::rcs {
namespace {

using test::LocalChannel;

// Counts its executing cycles and finishes after `work` of them; verb 100 is refused on purpose.
class CountingNode : public Node {
 public:
  CountingNode(int work) : Node("counter"), work_(work) {}
  int executed = 0;
  int started = 0;

 protected:
  NodeState on_command(const NodeCommand& command) override {
    if (command.verb == CommandVerb::kStart) {
      ++started;
      remaining_ = work_;
    }
    if (command.verb == CommandVerb::kFirstModuleVerb) {
      set_error_code(42);
      return NodeState::kError;
    }
    return Node::on_command(command);
  }
  NodeState execute(const CycleContext&) override {
    ++executed;
    return --remaining_ > 0 ? NodeState::kExec : NodeState::kDone;
  }
  void fill_module_status(std::uint8_t (&bytes)[kModuleStatusBytes]) override {
    bytes[0] = static_cast<std::uint8_t>(executed);
  }

 private:
  int work_;
  int remaining_ = 0;
};

struct Harness {
  LocalChannel<NodeCommand> commands;
  LocalChannel<NodeStatus> statuses;
  ChannelWriter<NodeCommand> command_out = commands.writer();
  ChannelReader<NodeStatus> status_in = statuses.reader();
  CycleContext context{0, 100 * kNanosPerMilli, 100 * kNanosPerMilli, 0};

  void bind(Node& node) {
    node.bind_command(commands.reader());
    node.bind_status(statuses.writer());
  }
  NodeStatus cycle(Node& node) {
    node.run_cycle(context);
    context.now += context.period;
    context.deadline += context.period;
    ++context.cycle;
    NodeStatus status;
    EXPECT_TRUE(status_in.read(status).is_new()) << "a node posts status every cycle";
    return status;
  }
  void send(std::uint32_t serial, CommandVerb verb) {
    NodeCommand command;
    command.serial = serial;
    command.verb = verb;
    command_out.write(command);
  }
};

TEST(Node, IdleNodeIsDoneAndBeats) {
  CountingNode node(3);
  Harness h;
  h.bind(node);
  const NodeStatus first = h.cycle(node);
  const NodeStatus second = h.cycle(node);
  EXPECT_EQ(first.state, NodeState::kDone);
  EXPECT_EQ(first.echo_serial, 0u);
  EXPECT_STREQ(first.name, "counter");
  EXPECT_EQ(second.heartbeat, first.heartbeat + 1);
  EXPECT_EQ(node.executed, 0);
}

TEST(Node, StartRunsUntilDoneAndEchoesSerial) {
  CountingNode node(3);
  Harness h;
  h.bind(node);
  h.send(7, CommandVerb::kStart);
  EXPECT_EQ(h.cycle(node).state, NodeState::kExec);
  EXPECT_EQ(h.cycle(node).state, NodeState::kExec);
  const NodeStatus done = h.cycle(node);
  EXPECT_EQ(done.state, NodeState::kDone);
  EXPECT_EQ(done.echo_serial, 7u);
  EXPECT_EQ(done.echo_verb, CommandVerb::kStart);
  EXPECT_EQ(done.module[0], 3);
  EXPECT_EQ(node.executed, 3);
}

TEST(Node, SameSerialIsActedOnOnce) {
  CountingNode node(1000);
  Harness h;
  h.bind(node);
  h.send(5, CommandVerb::kStart);
  h.cycle(node);
  h.send(5, CommandVerb::kStart);  // resent by a superior that did not see the status yet
  h.cycle(node);
  EXPECT_EQ(node.started, 1);
  h.send(6, CommandVerb::kStart);
  h.cycle(node);
  EXPECT_EQ(node.started, 2);
}

TEST(Node, StopEndsExecution) {
  CountingNode node(1000);
  Harness h;
  h.bind(node);
  h.send(1, CommandVerb::kStart);
  h.cycle(node);
  h.send(2, CommandVerb::kStop);
  const NodeStatus stopped = h.cycle(node);
  EXPECT_EQ(stopped.state, NodeState::kDone);
  EXPECT_EQ(stopped.echo_serial, 2u);
  EXPECT_EQ(node.executed, 1);
}

TEST(Node, RefusedCommandReportsErrorWithCode) {
  CountingNode node(1);
  Harness h;
  h.bind(node);
  h.send(9, CommandVerb::kFirstModuleVerb);
  const NodeStatus status = h.cycle(node);
  EXPECT_EQ(status.state, NodeState::kError);
  EXPECT_EQ(status.error_code, 42u);
  EXPECT_EQ(status.echo_serial, 9u);
  // A following valid command clears the error.
  h.send(10, CommandVerb::kInit);
  const NodeStatus cleared = h.cycle(node);
  EXPECT_EQ(cleared.state, NodeState::kDone);
  EXPECT_EQ(cleared.error_code, 0u);
}

TEST(Node, StatusCarriesCycleTiming) {
  CountingNode node(1000);
  Harness h;
  h.bind(node);
  node.stats().record(2 * kNanosPerMilli, false);
  node.stats().record(4 * kNanosPerMilli, true);
  const NodeStatus status = h.cycle(node);
  EXPECT_EQ(status.cycle_min_ns, 2 * kNanosPerMilli);
  EXPECT_EQ(status.cycle_max_ns, 4 * kNanosPerMilli);
  EXPECT_EQ(status.cycle_mean_ns, 3 * kNanosPerMilli);
  EXPECT_EQ(status.deadline_misses, 1u);
}

TEST(Node, SteadyStateCycleAllocatesNothing) {
  CountingNode node(1 << 30);
  Harness h;
  h.bind(node);
  h.send(1, CommandVerb::kStart);
  NodeStatus status;
  std::uint32_t serial = 2;
  const auto allocations = test::allocations_in_steady_state(10, 1000, [&] {
    if (h.context.cycle % 50 == 0)
      h.send(serial++, CommandVerb::kStart);
    node.run_cycle(h.context);
    ++h.context.cycle;
    h.status_in.read(status);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(status.state, NodeState::kExec);
}

}  // namespace
}  // namespace traverse::rcs
