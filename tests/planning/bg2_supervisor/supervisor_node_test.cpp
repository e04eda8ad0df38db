// SupervisorNode in lockstep (DESIGN.md sections 1 and 3; paper section 5): subordinate nodes on
// queued command channels answer the RCS handshake; reaching the goal succeeds and sends
// stop-vehicle then save-maps (WM2 and the planner's route) with increasing serials; the time
// limit fails with a stop and no save; a module in ERROR fails the mission at once; a cycle
// allocates nothing.
#include "planning/bg2_supervisor/supervisor_node.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <memory>

#include "firmware_like/msg/command_verbs.hpp"
#include "planning/bg1_follower/follower_node.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::planning::nodes {
namespace {

using supervisor::MissionState;
using supervisor::ModuleId;
using traverse::test::LocalChannel;
constexpr rcs::Nanos kStep = 100 * rcs::kNanosPerMilli;

// A subordinate that accepts every verb, remembers what it got, and can be told to fail.
class FakeModule : public rcs::Node {
 public:
  explicit FakeModule(const char* name) : Node(name) {}
  std::array<rcs::NodeCommand, 16> received{};
  std::size_t count = 0;
  bool fail = false;
  std::uint8_t status_byte3 = 0;  // module status byte 3 (the follower's stop reason)

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& c) override {
    if (count < received.size())
      received[count++] = c;
    return c.verb == rcs::CommandVerb::kStart ? rcs::NodeState::kExec : rcs::NodeState::kDone;
  }
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override {
    std::memset(bytes, 0, sizeof bytes);
    bytes[3] = status_byte3;
  }
  rcs::NodeState execute(const rcs::CycleContext&) override {
    if (fail) {
      set_error_code(7);
      return rcs::NodeState::kError;
    }
    return rcs::NodeState::kExec;
  }
};

struct Bound {
  ModuleId id;
  const char* name;
};
constexpr std::array<Bound, 6> kBound = {{{ModuleId::kPose, "pose"},
                                          {ModuleId::kWm1, "wm1"},
                                          {ModuleId::kWm2, "wm2"},
                                          {ModuleId::kWaypoints, "planner"},
                                          {ModuleId::kFollower, "follower"},
                                          {ModuleId::kComms, "comms"}}};

supervisor::MissionGoal test_goal(double time_limit_s) {
  supervisor::MissionGoal g;
  g.utm_zone = 17;
  g.north = true;
  g.easting_m = 585000.25;
  g.northing_m = 4500000.75;
  g.tolerance_m = 2.0;
  g.time_limit_s = time_limit_s;
  return g;
}

class SupervisorLockstep : public ::testing::Test {
 protected:
  void build(double time_limit_s, const SupervisorNodeConfig& config = {}) {
    node_ = std::make_unique<SupervisorNode>(test_goal(time_limit_s), config);
    for (std::size_t i = 0; i < kBound.size(); ++i) {
      modules_[i] = std::make_unique<FakeModule>(kBound[i].name);
      commands_[i] = std::make_unique<LocalChannel<rcs::NodeCommand>>(rcs::ChannelMode::kQueued, 8);
      status_[i] = std::make_unique<LocalChannel<rcs::NodeStatus>>();
      modules_[i]->bind_command(commands_[i]->reader());
      modules_[i]->bind_status(status_[i]->writer());
      node_->bind_module(kBound[i].id, status_[i]->reader(), commands_[i]->writer());
    }
    node_->bind_pose(pose_.reader());
    node_->bind_command(own_command_.reader());
    node_->bind_status(own_status_.writer());
    own_command_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
  }

  FakeModule& module(ModuleId id) {
    for (std::size_t i = 0; i < kBound.size(); ++i)
      if (kBound[i].id == id)
        return *modules_[i];
    return *modules_[0];
  }

  void cycle() {
    msg::GlobalPose p;
    p.stamp_ns = now_;
    p.easting_m = easting_;
    p.northing_m = northing_;
    p.utm_zone = 17;
    p.north = 1;
    p.valid = 1;
    p.gps_ok = 1;
    p.last_fix_ns = now_;
    pose_.writer().write(p);
    const rcs::CycleContext context{now_, kStep, now_ + kStep, cycle_};
    for (auto& m : modules_)
      m->run_cycle(context);
    node_->run_cycle(context);
    now_ += kStep;
    ++cycle_;
  }
  void run_for(rcs::Nanos d) {
    for (rcs::Nanos end = now_ + d; now_ < end;)
      cycle();
  }

  std::unique_ptr<SupervisorNode> node_;
  std::array<std::unique_ptr<FakeModule>, kBound.size()> modules_;
  std::array<std::unique_ptr<LocalChannel<rcs::NodeCommand>>, kBound.size()> commands_;
  std::array<std::unique_ptr<LocalChannel<rcs::NodeStatus>>, kBound.size()> status_;
  LocalChannel<msg::GlobalPose> pose_;
  LocalChannel<rcs::NodeCommand> own_command_;
  LocalChannel<rcs::NodeStatus> own_status_;
  rcs::Nanos now_ = 5 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
  double easting_ = 585000.25 - 30.0;
  double northing_ = 4500000.75;
};

TEST_F(SupervisorLockstep, StartSendsStartToAllAndTheGoalToThePlanner) {
  build(240.0);
  run_for(1 * rcs::kNanosPerSecond);
  EXPECT_EQ(node_->mission_state(), MissionState::kRunning);
  for (const Bound& b : kBound) {
    const FakeModule& m = module(b.id);
    ASSERT_GE(m.count, 1u) << b.name;
    EXPECT_EQ(m.received[0].verb, rcs::CommandVerb::kStart) << b.name;
    EXPECT_EQ(m.received[0].serial, 1u) << b.name;
    // The planner's last command is the goal, which completes at once.
    EXPECT_EQ(m.last_status().state,
              b.id == ModuleId::kWaypoints ? rcs::NodeState::kDone : rcs::NodeState::kExec)
        << b.name;
  }
  const FakeModule& planner = module(ModuleId::kWaypoints);
  ASSERT_EQ(planner.count, 2u);
  EXPECT_EQ(planner.received[1].verb, msg::kSetGoal);
  EXPECT_EQ(planner.received[1].serial, 2u);
  const msg::GoalArgs g = msg::goal_of(planner.received[1]);
  EXPECT_DOUBLE_EQ(g.easting_m, 585000.25);
  EXPECT_DOUBLE_EQ(g.northing_m, 4500000.75);
  EXPECT_EQ(g.utm_zone, 17);
  EXPECT_TRUE(g.north);
  EXPECT_EQ(module(ModuleId::kFollower).count, 1u);  // the goal goes to the planner only
  EXPECT_TRUE(node_->link(ModuleId::kWaypoints).acknowledged());
  EXPECT_NEAR(node_->last_output().distance_to_goal_m, 30.0, 1e-9);
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kExec);
}

TEST_F(SupervisorLockstep, ReachingTheGoalSucceedsAndSavesMapsWithSerials) {
  build(240.0);
  run_for(3 * rcs::kNanosPerSecond);
  // The start, and two status changes (EXEC after start, DONE after the goal) as events, plus
  // the 1 Hz cycles at 1 s and 2 s after the start.
  EXPECT_EQ(node_->mission_cycles(), 5u);
  easting_ = 585000.25 - 1.5;  // within the 2 m tolerance
  const rcs::Nanos arrived = now_;
  run_for(1100 * rcs::kNanosPerMilli);
  ASSERT_EQ(node_->mission_state(), MissionState::kSucceeded);
  EXPECT_LE(node_->finished_at() - arrived, 1 * rcs::kNanosPerSecond);
  EXPECT_NEAR(node_->elapsed_s(), rcs::to_seconds(node_->finished_at() - node_->started_at()),
              1e-9);

  // stop_vehicle (serial 3) to the follower and BG0, then save_maps (serial 4) to WM2 and the
  // planner's route.
  const FakeModule& follower = module(ModuleId::kFollower);
  ASSERT_EQ(follower.count, 2u);
  EXPECT_EQ(follower.received[1].verb, rcs::CommandVerb::kStop);
  EXPECT_EQ(follower.received[1].serial, 3u);
  const FakeModule& comms = module(ModuleId::kComms);
  ASSERT_EQ(comms.count, 2u);
  EXPECT_EQ(comms.received[1].verb, rcs::CommandVerb::kStop);
  const FakeModule& wm2 = module(ModuleId::kWm2);
  ASSERT_EQ(wm2.count, 2u);
  EXPECT_EQ(wm2.received[1].verb, msg::kSaveMap);
  EXPECT_EQ(wm2.received[1].serial, 4u);
  const FakeModule& planner = module(ModuleId::kWaypoints);
  ASSERT_EQ(planner.count, 3u);
  EXPECT_EQ(planner.received[2].verb, msg::kSaveRoute);
  EXPECT_EQ(planner.received[2].serial, 4u);
  EXPECT_EQ(module(ModuleId::kWm1).count, 1u);  // WM1 is never saved
  EXPECT_EQ(module(ModuleId::kPose).count, 1u);
  run_for(300 * rcs::kNanosPerMilli);
  EXPECT_TRUE(node_->link(ModuleId::kWm2).acknowledged());
  EXPECT_TRUE(node_->link(ModuleId::kFollower).acknowledged());
  EXPECT_EQ(node_->link(ModuleId::kWm2).sent_verb, msg::kSaveMap);
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kDone);
  EXPECT_EQ(node_->last_status().module[0], static_cast<std::uint8_t>(MissionState::kSucceeded));
  // Nothing more is sent once the mission is over.
  const std::uint32_t sent = node_->commands_sent();
  run_for(3 * rcs::kNanosPerSecond);
  EXPECT_EQ(node_->commands_sent(), sent);
}

TEST_F(SupervisorLockstep, TimeLimitFailsAndStopsWithoutSaving) {
  build(5.0);
  run_for(4 * rcs::kNanosPerSecond);
  EXPECT_EQ(node_->mission_state(), MissionState::kRunning);
  run_for(2 * rcs::kNanosPerSecond);
  ASSERT_EQ(node_->mission_state(), MissionState::kFailedTimeout);
  EXPECT_EQ(node_->finished_at() - node_->started_at(), 5 * rcs::kNanosPerSecond);
  const FakeModule& follower = module(ModuleId::kFollower);
  ASSERT_EQ(follower.count, 2u);
  EXPECT_EQ(follower.received[1].verb, rcs::CommandVerb::kStop);
  EXPECT_EQ(module(ModuleId::kComms).received[1].verb, rcs::CommandVerb::kStop);
  EXPECT_EQ(module(ModuleId::kWm2).count, 1u);  // no save_maps on failure by default
  EXPECT_EQ(module(ModuleId::kWaypoints).count, 2u);
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(node_->last_status().error_code,
            static_cast<std::uint32_t>(MissionState::kFailedTimeout));
}

TEST_F(SupervisorLockstep, SavingFailuresSavesTheMapButNotTheRoute) {
  SupervisorNodeConfig config;
  config.supervisor.save_maps_on_failure = true;
  build(5.0, config);
  run_for(6 * rcs::kNanosPerSecond);
  ASSERT_EQ(node_->mission_state(), MissionState::kFailedTimeout);
  // stop_vehicle (serial 3), then the map alone (serial 4): the route the failed run drove is
  // not one to follow, so the planner keeps the last good one.
  const FakeModule& wm2 = module(ModuleId::kWm2);
  ASSERT_EQ(wm2.count, 2u);
  EXPECT_EQ(wm2.received[1].verb, msg::kSaveMap);
  EXPECT_EQ(wm2.received[1].serial, 4u);
  EXPECT_EQ(module(ModuleId::kWaypoints).count, 2u);  // start and goal: no save_route
  EXPECT_EQ(module(ModuleId::kWm1).count, 1u);
}

static_assert(kFollowerStopNoPerception == static_cast<std::uint8_t>(StopReason::kNoPerception));

// Both cameras lost: while the follower reports that it stopped for want of a fresh stereo pair,
// the supervisor's status says degraded: perception (byte 3), in the next cycle, not at the
// mission's next 1 Hz cycle; the mission goes on.
TEST_F(SupervisorLockstep, FollowerStoppedForPerceptionIsReportedAsDegraded) {
  build(240.0);
  run_for(1500 * rcs::kNanosPerMilli);
  EXPECT_EQ(node_->degraded() & kDegradedPerception, 0u);
  module(ModuleId::kFollower).status_byte3 = static_cast<std::uint8_t>(StopReason::kNoPerception);
  cycle();
  cycle();
  EXPECT_NE(node_->degraded() & kDegradedPerception, 0u);
  EXPECT_NE(node_->last_status().module[3] & kDegradedPerception, 0u);
  EXPECT_EQ(node_->mission_state(), MissionState::kRunning);
  module(ModuleId::kFollower).status_byte3 = static_cast<std::uint8_t>(StopReason::kNone);
  cycle();
  cycle();
  EXPECT_EQ(node_->degraded() & kDegradedPerception, 0u);
}

TEST_F(SupervisorLockstep, ModuleInErrorFailsAtOnceAndStops) {
  build(240.0);
  run_for(1500 * rcs::kNanosPerMilli);
  const std::uint64_t cycles = node_->mission_cycles();
  module(ModuleId::kWm1).fail = true;
  cycle();  // the module posts ERROR; the supervisor reacts in the same cycle, not a second later
  EXPECT_EQ(node_->mission_cycles(), cycles + 1);
  ASSERT_EQ(node_->mission_state(), MissionState::kFailedFault);
  EXPECT_EQ(node_->last_output().fault, supervisor::FaultReason::kModuleFatal);
  EXPECT_EQ(node_->last_output().fault_module, ModuleId::kWm1);
  cycle();  // the follower reads the stop in its next cycle
  const FakeModule& follower = module(ModuleId::kFollower);
  ASSERT_EQ(follower.count, 2u);
  EXPECT_EQ(follower.received[1].verb, rcs::CommandVerb::kStop);
  EXPECT_EQ(module(ModuleId::kWm2).count, 1u);
}

TEST_F(SupervisorLockstep, LoadsTheGoalFile) {
  build(240.0);
  traverse::test::TempDir dir;
  const std::string path =
      dir.write("goal.toml",
                "[goal]\nutm_zone = 18\nhemisphere = \"north\"\neasting = 400000.5\n"
                "northing = 4400000.0\ntime_limit_s = 100\n");
  rcs::ConfigError error;
  ASSERT_TRUE(node_->load_goal(path, error)) << error.to_string();
  EXPECT_EQ(node_->goal().utm_zone, 18);
  EXPECT_DOUBLE_EQ(node_->goal().easting_m, 400000.5);
  const std::string bad = dir.write("bad.toml", "[goal]\nutm_zone = 99\n");
  EXPECT_FALSE(node_->load_goal(bad, error));
  EXPECT_NE(error.to_string().find("bad.toml:"), std::string::npos) << error.to_string();
  EXPECT_EQ(node_->goal().utm_zone, 18);  // unchanged
}

// The kernel's hierarchy (rcs::SubordinateTable) comes with the BG2 supervisor: every module by
// name, the bound ones healthy and echoing the serials sent, the unbound ones never heard of.
TEST_F(SupervisorLockstep, PublishesTheHierarchyOfItsModules) {
  build(240.0);
  LocalChannel<rcs::HierarchyStatus> hierarchy;
  node_->bind_hierarchy(hierarchy.writer());
  run_for(1 * rcs::kNanosPerSecond);
  rcs::HierarchyStatus h;
  ASSERT_TRUE(hierarchy.reader().read(h).is_new());
  ASSERT_EQ(h.count, 1u + supervisor::kModuleCount);
  EXPECT_STREQ(h.entries[0].name, "supervisor");
  EXPECT_EQ(h.entries[0].state, rcs::NodeState::kExec);
  for (const Bound& b : kBound) {
    const rcs::HierarchyEntry& e = h.entries[1 + static_cast<std::size_t>(b.id)];
    EXPECT_STREQ(e.name, supervisor::to_string(b.id));
    EXPECT_EQ(e.health, rcs::NodeHealth::kOk) << e.name;
    EXPECT_EQ(e.sent_serial, node_->link(b.id).sent_serial) << e.name;
    EXPECT_EQ(e.echo_serial, e.sent_serial) << e.name;
  }
  const rcs::HierarchyEntry& sp2 = h.entries[1 + static_cast<std::size_t>(ModuleId::kSp2)];
  EXPECT_EQ(sp2.sent_serial, 0u);
  EXPECT_EQ(sp2.heartbeat, 0u);
  EXPECT_FALSE(node_->link(ModuleId::kSp2).bound);
}

TEST_F(SupervisorLockstep, NoAllocationsPerCycle) {
  build(10000.0);
  EXPECT_EQ(traverse::test::allocations_in_steady_state(20, 300, [&] { cycle(); }), 0u);
  EXPECT_EQ(node_->mission_state(), MissionState::kRunning);
}

}  // namespace
}  // namespace traverse::planning::nodes
