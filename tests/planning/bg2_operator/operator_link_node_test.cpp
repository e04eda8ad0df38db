// The operator link node (docs/security.md) over a real loopback UDP socket: an e-stop sent while
// driving brings BG0's commanded wheel speed to zero within 2 comms cycles (the link runs just
// before comms, as in the vehicle image) and holds it until release; a forged e-stop changes
// nothing; nothing allocates after start; start, stop and set_goal reach the supervisor (retried
// when its writer is busy); the counter's high-water mark survives a restart through the
// background saver, and a damaged counter file stops start-up.
#include "planning/bg2_operator/operator_link_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "firmware_like/rcs/saved_file.hpp"
#include "planning/bg0_comms/comms_node.hpp"
#include "tests/drivers/can/can_test_peer.hpp"
#include "tests/planning/bg0_comms/mock_drive_base.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::planning::nodes {
namespace {

using msg::OperatorCommand;
using msg::OperatorVerb;
constexpr rcs::Nanos kStep = 20 * rcs::kNanosPerMilli;
constexpr std::uint32_t kAlice = 77;
constexpr std::array<rcs::MessageTypeInfo, 1> kTypes = {rcs::type_info_of<msg::OperatorCommand>()};

rcs::WireKey test_key() {
  rcs::WireKey key;
  key.id = 5;
  for (std::size_t i = 0; i < key.bytes.size(); ++i)
    key.bytes[i] = static_cast<std::byte>(3 * i + 1);
  return key;
}

struct RecordingSupervisor final : SupervisorCommands {
  bool start() override { return busy ? (busy = false) : (++starts, true); }
  bool stop() override { return ++stops, true; }
  bool set_goal(const msg::GoalArgs& g) override { return goal = g, ++goals, true; }
  int starts = 0, stops = 0, goals = 0;
  bool busy = false;  // the next start() finds the writer busy
  msg::GoalArgs goal;
};

// An operator station: a UDP socket sending authenticated commands with its own counter.
class Station {
 public:
  Station() { EXPECT_TRUE(socket_.open("127.0.0.1:0").ok()); }
  void send(const OperatorCommand& c, const drivers::udp::UdpEndpoint& to,
            const rcs::WireKey& key) {
    std::array<std::byte, 512> d{};
    const std::size_t n =
        rcs::encode_authenticated_message(rcs::WireHeader{}, c, key, ++counter_, d);
    ASSERT_GT(n, 0u);
    ASSERT_EQ(socket_.send_to(std::span(d.data(), n), to).status, drivers::udp::UdpStatus::kOk);
  }
  void set_counter(std::uint64_t c) { counter_ = c; }

 private:
  drivers::udp::UdpSocket socket_;
  std::uint64_t counter_ = 0;
};

OperatorCommand command(OperatorVerb verb) {
  OperatorCommand c;
  c.operator_id = kAlice;
  c.verb = verb;
  return c;
}

class OperatorLinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/operator_link_test.XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
    rcs::ConfigError error;
    ASSERT_TRUE(dbc_->load_file(std::string(TRAVERSE_SOURCE_DIR) + "/config/vehicle.dbc", error))
        << error.to_string();
    const auto bindings = drivers::vehicle::default_signal_bindings();
    ASSERT_TRUE(map_.resolve(*dbc_, bindings, "default", error)) << error.to_string();
    ASSERT_TRUE(comms_.configure(*dbc_, map_, error)) << error.to_string();
    const drivers::can::test::SocketPair pair = drivers::can::test::make_socket_pair();
    ASSERT_EQ(comms_.socket().adopt(pair.ours), 0);
    ASSERT_TRUE(base_.configure(*dbc_, map_, pair.peer));
    comms_.bind_command(comms_commands_.reader());
    comms_.bind(drive_.reader(), status_.writer());
    comms_.bind_operator(operator_state_.reader());
    comms_commands_.writer().write(rcs::NodeCommand{1, rcs::CommandVerb::kStart, 0, {}});
    link_ = make_link();
    std::string why;
    ASSERT_TRUE(link_->use_saver(saver_));
    ASSERT_TRUE(saver_.start(why)) << why;
    ASSERT_TRUE(link_->open(why)) << why;
    link_->bind(operator_state_.writer(), link_status_.writer(), &supervisor_);
    to_ = link_->local_endpoint();
    ASSERT_NE(to_.port, 0);
  }
  void TearDown() override {
    saver_.stop(5 * rcs::kNanosPerSecond);  // its thread may be writing into dir_
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::unique_ptr<OperatorLinkNode> make_link() {
    OperatorLinkConfig config;
    config.listen = "127.0.0.1:0";
    config.gate.behaviour_count = 6;
    config.counter_file = dir_ + "/operator_counter.trvs";
    return std::make_unique<OperatorLinkNode>(key_, config, kTypes);
  }

  // One 20 ms cycle of the vehicle image's comms group: the link, then comms; BG1 at 10 Hz
  // before them, the drive base after.
  void cycle() {
    if (cycle_ % 5 == 0) {
      msg::DriveCommand c;
      c.stamp_ns = now_;
      c.sequence = cycle_;
      c.speed_mps = 1.0;
      c.mode = msg::DriveMode::kVelocity;
      drive_.writer().write(c);
    }
    const rcs::CycleContext context{now_, kStep, now_ + kStep, cycle_};
    link_->run_cycle(context);
    comms_.run_cycle(context);
    base_.step(now_, rcs::to_seconds(kStep));
    now_ += kStep;
    ++cycle_;
  }
  void run_cycles(int n) {
    for (int i = 0; i < n; ++i)
      cycle();
  }

  std::string dir_;
  rcs::WireKey key_ = test_key();
  std::unique_ptr<drivers::vehicle::Dbc> dbc_ = std::make_unique<drivers::vehicle::Dbc>();
  drivers::vehicle::SignalMap map_;
  comms::CommsNode comms_;
  comms::test::MockDriveBase base_;
  traverse::test::LocalChannel<rcs::NodeCommand> comms_commands_;
  traverse::test::LocalChannel<msg::DriveCommand> drive_;
  traverse::test::LocalChannel<msg::VehicleStatus> status_;
  traverse::test::LocalChannel<msg::OperatorState> operator_state_;
  traverse::test::LocalChannel<msg::OperatorLinkStatus> link_status_;
  rcs::BackgroundSaver saver_;
  RecordingSupervisor supervisor_;
  std::unique_ptr<OperatorLinkNode> link_;
  drivers::udp::UdpEndpoint to_;
  Station station_;
  rcs::Nanos now_ = 1 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
};

TEST_F(OperatorLinkTest, EstopOverUdpZeroesTheWheelsWithinTwoCommsCyclesWithoutAllocating) {
  station_.send(command(OperatorVerb::kTakeControl), to_, key_);
  run_cycles(150);  // 3 s: up to 1 m/s
  ASSERT_NEAR(comms_.last_vehicle_status().commanded_left_mps, 1.0, 1e-9);
  ASSERT_EQ(link_->gate().holder(), kAlice);

  const test::AllocationGuard guard;
  // A forged e-stop (another key under the same id) changes nothing.
  rcs::WireKey forged = key_;
  forged.bytes[0] ^= std::byte{1};
  station_.send(command(OperatorVerb::kEstop), to_, forged);
  run_cycles(5);
  EXPECT_NEAR(comms_.last_vehicle_status().commanded_left_mps, 1.0, 1e-9);
  EXPECT_EQ(link_->gate().refused(msg::OperatorRefusal::kBadMac), 1u);

  station_.send(command(OperatorVerb::kEstop), to_, key_);
  int cycles = 0;
  while (cycles < 10 && (comms_.last_vehicle_status().commanded_left_mps != 0.0 ||
                         base_.commanded_left() != 0.0)) {
    cycle();
    ++cycles;
  }
  EXPECT_LE(cycles, 2) << "comms cycles from the e-stop datagram to zero at the drive base";
  EXPECT_EQ(comms_.last_vehicle_status().commanded_right_mps, 0.0);
  EXPECT_EQ(comms_.last_vehicle_status().comms_state, msg::CommsState::kEstop);
  // Latched: BG1 keeps commanding 1 m/s, the wheels stay at zero.
  run_cycles(50);
  EXPECT_EQ(base_.commanded_left(), 0.0);
  msg::OperatorLinkStatus status;
  ASSERT_TRUE(link_status_.reader().read(status).is_new());
  EXPECT_EQ(status.estop, 1u);
  EXPECT_EQ(status.accepted, 2u);
  EXPECT_EQ(status.refused[static_cast<std::size_t>(msg::OperatorRefusal::kBadMac)], 1u);
  // Released by the holder: driving again on BG1's next command.
  station_.send(command(OperatorVerb::kReleaseEstop), to_, key_);
  run_cycles(50);
  EXPECT_GT(base_.commanded_left(), 0.5);
  EXPECT_EQ(guard.count(), 0u) << "allocations after start";
}

TEST_F(OperatorLinkTest, PauseHoldsTheWheelsAtZeroUntilResume) {
  station_.send(command(OperatorVerb::kTakeControl), to_, key_);
  run_cycles(100);
  station_.send(command(OperatorVerb::kPause), to_, key_);
  run_cycles(2);
  EXPECT_EQ(comms_.last_vehicle_status().commanded_left_mps, 0.0);
  EXPECT_EQ(comms_.last_vehicle_status().comms_state, msg::CommsState::kOperatorPause);
  run_cycles(50);
  EXPECT_EQ(base_.commanded_left(), 0.0);
  station_.send(command(OperatorVerb::kResume), to_, key_);
  run_cycles(50);
  EXPECT_GT(base_.commanded_left(), 0.5);
}

TEST_F(OperatorLinkTest, SupervisorCommandsReachTheSupervisorAndABusyWriterIsRetried) {
  station_.send(command(OperatorVerb::kTakeControl), to_, key_);
  supervisor_.busy = true;
  station_.send(command(OperatorVerb::kStart), to_, key_);
  cycle();
  EXPECT_EQ(supervisor_.starts, 0);  // busy this cycle...
  cycle();
  EXPECT_EQ(supervisor_.starts, 1);  // ...written the next
  EXPECT_EQ(link_->counters().effects_retried, 1u);
  OperatorCommand goal = command(OperatorVerb::kSetMissionGoal);
  goal.easting_m = 412345.5;
  goal.northing_m = 4412345.25;
  goal.utm_zone = 18;
  goal.north = 1;
  station_.send(goal, to_, key_);
  station_.send(command(OperatorVerb::kStop), to_, key_);
  cycle();
  EXPECT_EQ(supervisor_.goals, 1);
  EXPECT_EQ(supervisor_.goal.easting_m, 412345.5);
  EXPECT_EQ(supervisor_.goal.northing_m, 4412345.25);
  EXPECT_EQ(supervisor_.goal.utm_zone, 18);
  EXPECT_TRUE(supervisor_.goal.north);
  EXPECT_EQ(supervisor_.stops, 1);
}

TEST_F(OperatorLinkTest, CounterSurvivesARestart) {
  station_.send(command(OperatorVerb::kTakeControl), to_, key_);
  station_.send(command(OperatorVerb::kHeartbeat), to_, key_);
  station_.send(command(OperatorVerb::kHeartbeat), to_, key_);
  run_cycles(3);
  ASSERT_EQ(link_->gate().last_counter(), 3u);
  ASSERT_TRUE(saver_.flush(5 * rcs::kNanosPerSecond));
  run_cycles(1);  // takes the saver's result
  EXPECT_GE(link_->counters().counter_saves, 1u);
  EXPECT_EQ(link_->counters().counter_save_failures, 0u);
  std::uint64_t saved = 0;
  ASSERT_TRUE(load_operator_counter(dir_ + "/operator_counter.trvs", key_.id, saved).ok());
  EXPECT_EQ(saved, 3u);

  // The restart: a new node on the same file.
  link_.reset();
  link_ = make_link();
  std::string why;
  ASSERT_TRUE(link_->open(why)) << why;
  link_->bind(operator_state_.writer(), link_status_.writer(), &supervisor_);
  to_ = link_->local_endpoint();
  EXPECT_EQ(link_->gate().last_counter(), 3u);
  station_.set_counter(2);  // an old counter (a replay of the third command)
  station_.send(command(OperatorVerb::kTakeControl), to_, key_);
  run_cycles(1);
  EXPECT_EQ(link_->gate().refused(msg::OperatorRefusal::kReplayed), 1u);
  EXPECT_EQ(link_->gate().holder(), 0u);
  station_.send(command(OperatorVerb::kTakeControl), to_, key_);  // counter 4
  run_cycles(1);
  EXPECT_EQ(link_->gate().holder(), kAlice);
  // Another key id's mark says nothing about this key: it starts from 0.
  EXPECT_TRUE(load_operator_counter(dir_ + "/operator_counter.trvs", key_.id + 1, saved).ok());
  EXPECT_EQ(saved, 0u);
}

TEST_F(OperatorLinkTest, ADamagedCounterFileStopsStartUp) {
  const std::string path = dir_ + "/operator_counter.trvs";
  std::ofstream(path) << "not a saved file";
  auto link = make_link();
  std::string why;
  EXPECT_FALSE(link->open(why));
  EXPECT_NE(why.find(path), std::string::npos) << why;
}

}  // namespace
}  // namespace traverse::planning::nodes
