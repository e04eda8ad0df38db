// The demo controller as a whole: the kernel's parts working together. Lockstep runs repeat bit
// for bit, commands flow down and status up through the supervisor, whole board cycles allocate
// nothing, and config mistakes reach the user with file, line and key.
#include "firmware_like/boards/demo/demo_board.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "firmware_like/boards/demo/demo_command.hpp"
#include "firmware_like/boards/demo/demo_types.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::boards {
namespace {

const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config/demo/channels.toml";

std::unique_ptr<DemoBoard> make_board() {
  auto board = std::make_unique<DemoBoard>();
  std::string error;
  EXPECT_TRUE(board->init(kConfig, test::unique_suffix(), &error)) << error;
  return board;
}

// What a run produced, step by step, for comparing two runs: the modules' outputs and the
// hierarchy the supervisor published, less its timing fields (measurements of real compute time,
// outside the lockstep guarantee; see docs/executive.md).
struct Trace {
  static constexpr std::size_t kSteps = 400;
  std::array<rcs::Nanos, kSteps> times{};
  std::array<DemoDecision, kSteps> decisions{};
  std::array<DemoEstimate, kSteps> estimates{};
  std::array<rcs::HierarchyStatus, kSteps> hierarchies{};
};

void record(DemoBoard& board, Trace& trace) {
  board.start_lockstep();
  for (std::size_t i = 0; i < Trace::kSteps; ++i) {
    trace.times[i] = board.step();
    trace.decisions[i] = board.read_decision();
    trace.estimates[i] = board.estimate();
    rcs::HierarchyStatus h = board.read_hierarchy();
    for (rcs::HierarchyEntry& entry : h.entries) {
      entry.cycle_mean_ns = 0;
      entry.cycle_max_ns = 0;
      entry.deadline_misses = 0;
    }
    trace.hierarchies[i] = h;
  }
}

TEST(DemoBoard, LockstepRunsAreIdentical) {
  auto first = std::make_unique<Trace>();
  auto second = std::make_unique<Trace>();
  {
    auto board = make_board();
    record(*board, *first);
  }
  {
    auto board = make_board();
    record(*board, *second);
  }
  EXPECT_EQ(std::memcmp(first.get(), second.get(), sizeof(Trace)), 0)
      << "two lockstep runs of the same board must give identical traces";
  EXPECT_GT(first->decisions.back().decisions, 10u);
  EXPECT_GT(first->hierarchies.back().entries[1].heartbeat, 100u);
}

TEST(DemoBoard, DataFlowsWithoutLossInLockstep) {
  auto board = make_board();
  board->start_lockstep();
  // 50 + 10 + 5 Hz with distinct offsets: 65 steps a second.
  for (int i = 0; i < 65 * 10; ++i)
    board->step();
  const DemoEstimate estimate = board->estimate();
  // Samples from the first 10 s, less the ones after the filter's last cycle.
  EXPECT_GE(estimate.samples_used, 490u);
  EXPECT_LE(estimate.samples_used, 500u);
  EXPECT_EQ(estimate.samples_missed, 0u);
  EXPECT_EQ(estimate.bad_samples, 0u);
  EXPECT_GT(estimate.max, estimate.min);
  EXPECT_GE(board->read_decision().decisions, 45u);
}

TEST(DemoBoard, StartAndStopFlowThroughTheSupervisor) {
  auto board = make_board();
  board->start_lockstep();
  for (int i = 0; i < 65; ++i)
    board->step();
  rcs::HierarchyStatus h = board->read_hierarchy();
  ASSERT_EQ(h.count, 4u);
  EXPECT_STREQ(h.entries[0].name, "supervisor");
  for (std::uint32_t i = 0; i < h.count; ++i) {
    EXPECT_EQ(h.entries[i].state, rcs::NodeState::kExec) << h.entries[i].name;
    EXPECT_EQ(h.entries[i].health, rcs::NodeHealth::kOk) << h.entries[i].name;
    if (i > 0) {
      EXPECT_EQ(h.entries[i].echo_serial, h.entries[i].sent_serial) << h.entries[i].name;
    }
  }

  board->send_to_supervisor(rcs::CommandVerb::kStop);
  for (int i = 0; i < 65; ++i)
    board->step();
  h = board->read_hierarchy();
  for (std::uint32_t i = 0; i < h.count; ++i) {
    EXPECT_EQ(h.entries[i].state, rcs::NodeState::kDone) << h.entries[i].name;
    EXPECT_EQ(h.entries[i].echo_verb, rcs::CommandVerb::kStop) << h.entries[i].name;
  }
  EXPECT_FALSE(board->supervisor().fatal_fault());
}

TEST(DemoBoard, WholeBoardCyclesAllocateNothing) {
  auto board = make_board();
  board->start_lockstep();
  const auto allocations = test::allocations_in_steady_state(100, 2000, [&] {
    board->step();
    board->read_hierarchy();
  });
  EXPECT_EQ(allocations, 0u);
}

TEST(DemoBoard, WatchAttachesToTheRunningBoardsSharedMemory) {
  auto board = make_board();
  board->start_lockstep();
  for (int i = 0; i < 65; ++i)
    board->step();
  WatchCommandOptions watch;
  watch.config = kConfig;
  watch.instance = test::unique_suffix().substr(1);
  watch.seconds = 0.1;
  std::ostringstream out, err;
  std::atomic<bool> stop{false};
  EXPECT_EQ(run_watch_command(watch, stop, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("decider      EXEC   ok"), std::string::npos) << out.str();
}

TEST(DemoBoard, WatchWithoutARunningBoardSaysSo) {
  WatchCommandOptions watch;
  watch.config = kConfig;
  watch.instance = "nobody_runs_this";
  watch.seconds = 0.1;
  std::ostringstream out, err;
  std::atomic<bool> stop{false};
  EXPECT_EQ(run_watch_command(watch, stop, out, err), 1);
  EXPECT_NE(err.str().find("/traverse.demo.hierarchy.nobody_runs_this"), std::string::npos)
      << err.str();
}

// --- config mistakes, as `traverse demo` reports them
// ---------------------------------------------

class DemoConfigMistakes : public ::testing::Test {
 protected:
  // Runs the demo command on `text` and returns its error output; expects exit code 1.
  std::string fail_with(const std::string& text) {
    DemoCommandOptions options;
    options.config = dir_.write("channels.toml", text);
    options.lockstep = true;
    options.seconds = 1;
    options.instance = test::unique_suffix().substr(1);
    std::ostringstream out, err;
    std::atomic<bool> stop{false};
    EXPECT_EQ(run_demo_command(options, stop, out, err), 1);
    return err.str();
  }
  std::string path() const { return (dir_.path() / "channels.toml").string(); }

  test::TempDir dir_;
};

TEST_F(DemoConfigMistakes, MissingFile) {
  DemoCommandOptions options;
  options.config = (dir_.path() / "absent.toml").string();
  std::ostringstream out, err;
  std::atomic<bool> stop{false};
  EXPECT_EQ(run_demo_command(options, stop, out, err), 1);
  EXPECT_NE(err.str().find(options.config + ":0:"), std::string::npos) << err.str();
}

TEST_F(DemoConfigMistakes, UnknownKey) {
  const std::string err = fail_with(
      "[[channel]]\nname = \"a\"\ntype = \"DemoSample\"\nmode = \"latest\"\nstorage = \"local\"\n"
      "slots = 4\n");
  EXPECT_NE(err.find(path() + ":6:"), std::string::npos) << err;
  EXPECT_NE(err.find("key 'slots': unknown key"), std::string::npos) << err;
}

TEST_F(DemoConfigMistakes, WrongType) {
  const std::string err = fail_with(
      "[[channel]]\nname = \"a\"\ntype = \"DemoSample\"\nmode = \"queued\"\nqueue = \"eight\"\n"
      "storage = \"local\"\n");
  EXPECT_NE(err.find(path() + ":5:"), std::string::npos) << err;
  EXPECT_NE(err.find("key 'queue': must be an integer"), std::string::npos) << err;
}

TEST_F(DemoConfigMistakes, DuplicateChannel) {
  const std::string one =
      "[[channel]]\nname = \"a\"\ntype = \"DemoSample\"\nmode = \"latest\"\nstorage = \"local\"\n";
  const std::string err = fail_with(one + one);
  EXPECT_NE(err.find(path() + ":7:"), std::string::npos) << err;
  EXPECT_NE(err.find("key 'name'"), std::string::npos) << err;
  EXPECT_NE(err.find("first declared at line 2"), std::string::npos) << err;
}

TEST_F(DemoConfigMistakes, UnknownMessageType) {
  const std::string err = fail_with(
      "[[channel]]\nname = \"a\"\ntype = \"DemoSampel\"\nmode = \"latest\"\nstorage = \"local\"\n");
  EXPECT_NE(err.find(path() + ":3:"), std::string::npos) << err;
  EXPECT_NE(err.find("key 'type': unknown message type"), std::string::npos) << err;
  EXPECT_NE(err.find("DemoSample"), std::string::npos) << "lists the known types: " << err;
}

TEST_F(DemoConfigMistakes, ChannelTheBoardNeedsIsMissing) {
  const std::string err = fail_with(
      "[[channel]]\nname = \"a\"\ntype = \"DemoSample\"\nmode = \"latest\"\nstorage = \"local\"\n");
  EXPECT_NE(err.find(path() + ": no channel 'source.command'"), std::string::npos) << err;
}

TEST_F(DemoConfigMistakes, ChannelWithTheWrongType) {
  std::string text;
  // The real placement, with the sample channel declared as the wrong type.
  {
    std::ifstream in(kConfig);
    std::stringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  const std::string from = "name = \"demo.samples\"\ntype = \"DemoSample\"";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "name = \"demo.samples\"\ntype = \"DemoEstimate\"");
  const std::string err = fail_with(text);
  // The sample channel is declared at line 57 of the real placement.
  EXPECT_NE(err.find(path() + ":57: channel 'demo.samples'"), std::string::npos) << err;
  EXPECT_NE(err.find("DemoEstimate"), std::string::npos) << err;
  EXPECT_NE(err.find("DemoSample"), std::string::npos) << err;
}

// The demo's types are its own: the vehicle's table (every board image reads its placement
// against it) does not know them, and the demo's table is the vehicle's plus its three.
TEST(DemoTypes, AreTheDemosOwnAndNotInTheVehiclesCatalog) {
  const std::span<const rcs::MessageTypeInfo> vehicle = known_message_types();
  const std::span<const rcs::MessageTypeInfo> demo = demo_message_types();
  ASSERT_EQ(demo.size(), vehicle.size() + 3);
  for (std::size_t i = 0; i < vehicle.size(); ++i) {
    EXPECT_EQ(std::string(vehicle[i].name).rfind("Demo", 0), std::string::npos) << vehicle[i].name;
    EXPECT_STREQ(demo[i].name, vehicle[i].name);
    EXPECT_EQ(demo[i].id, vehicle[i].id);
  }
  EXPECT_STREQ(demo[vehicle.size()].name, "DemoSample");
  EXPECT_EQ(demo[vehicle.size()].id, 100);
  EXPECT_EQ(demo[vehicle.size()].size, sizeof(DemoSample));
  EXPECT_STREQ(demo[vehicle.size() + 2].name, "DemoDecision");

  // The demo's own placement file does not load against the vehicle's table.
  rcs::ChannelPlacement placement;
  rcs::ConfigError error;
  EXPECT_FALSE(rcs::load_channel_placement(kConfig, known_message_types(), placement, error));
  EXPECT_NE(error.to_string().find("unknown message type"), std::string::npos) << error.to_string();
  EXPECT_TRUE(rcs::load_channel_placement(kConfig, demo_message_types(), placement, error))
      << error.to_string();
}

}  // namespace
}  // namespace traverse::boards
