// The board split at the controller board (docs/vehicle.md "The board split"): which channels a
// board bridges follows from which node binds what. The planner board of config/vehicle/sim.toml's
// split, built from the shipped config with the eyes on the other boards, must send each eye its
// SP1's commands, the pose and the pose history, and receive each eye's status and cells; nothing
// else crosses. Its eye nodes are not built.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

#include "drivers/udp/bridge_link.hpp"
#include "firmware_like/boards/controller_board.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::boards {
namespace {

const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config";

// config/vehicle/sim.toml's split, on ports the system picks free.
BoardSplit sim_split(std::uint16_t eye0, std::uint16_t eye1, std::uint16_t planner) {
  BoardSplit split;
  split.board = "planner";
  split.boards = {{"eye0", "127.0.0.1:" + std::to_string(eye0), {"sp1_left", "sp2"}},
                  {"eye1", "127.0.0.1:" + std::to_string(eye1), {"sp1_right"}},
                  {"planner",
                   "127.0.0.1:" + std::to_string(planner),
                   {"comms", "pose", "spc", "wm1", "follower", "wm2", "planner", "supervisor"}}};
  split.eyes_elsewhere = {true, true};
  return split;
}

std::uint16_t free_port() {
  drivers::udp::UdpSocket s;
  return s.open(drivers::udp::UdpEndpoint{drivers::udp::kLoopbackAddress, 0}).ok()
             ? s.local_endpoint().port
             : 0;
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(ControllerSplit, ThePlannerBoardBridgesExactlyTheChannelsTheEyesShareWithIt) {
  test::TempDir dir;
  const std::string goal =
      dir.write("goal.toml",
                "[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 585123.5\n"
                "northing = 4501234.25\ntolerance_m = 2.0\ntime_limit_s = 240\n");
  ControllerOptions options;
  options.config_dir = kConfig;
  options.rate_groups = kConfig + "/controller/rate_groups_vehicle.toml";
  options.goal_file = goal;
  options.learning.state_dir = (dir.path() / "state").string();
  options.split = sim_split(free_port(), free_port(), free_port());
  int can[2] = {-1, -1};  // BG0's link: any socket will do, nothing is sent before start
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, can), 0);
  VehicleLinks links;
  links.can_fd = can[0];
  ControllerBoard board;
  std::string error;
  ASSERT_TRUE(board.init(options, links, error)) << error;
  EXPECT_EQ(board.sp1(0), nullptr);  // the eyes run on their own boards
  EXPECT_EQ(board.sp1(1), nullptr);
  EXPECT_TRUE(board.runs_here("supervisor"));
  EXPECT_FALSE(board.runs_here("sp1_left"));
  ASSERT_NE(board.bridges(), nullptr);
  ASSERT_NE(board.can_socket(), nullptr);

  const drivers::udp::BridgeLink& link = *board.bridges();
  std::vector<std::string> sent, received;
  for (std::size_t i = 0; i < link.senders(); ++i)
    sent.push_back(link.sender_name(i));
  for (std::size_t i = 0; i < link.receivers(); ++i)
    received.push_back(link.receiver_name(i));
  // One sender per channel and destination board: the pose twice, once to each eye.
  EXPECT_EQ(sorted(sent), sorted({"sp1_left.command", "sp1_right.command", "pose.local",
                                  "pose.local", "pose.history", "pose.history"}));
  // SP2 is off as shipped: no sp2.* channel crosses.
  EXPECT_EQ(sorted(received), sorted({"sp1_left.status", "sp1_left.stereo", "sp1_left.negative",
                                      "sp1_left.colour", "sp1_right.status", "sp1_right.stereo",
                                      "sp1_right.negative", "sp1_right.colour"}));
  // Its own groups, plus the bridge group; the eyes' groups have no thread here.
  const rcs::Executive& e = board.executive();
  std::vector<std::string> groups;
  for (std::size_t g = 0; g < e.group_count(); ++g)
    groups.push_back(e.group_spec(g).name);
  EXPECT_EQ(groups, (std::vector<std::string>{"50Hz", "20Hz", "10Hz", "5Hz", "1Hz", "bridge"}));
  ::close(can[1]);
}

TEST(ControllerSplit, AnUnknownBoardIsRefused) {
  test::TempDir dir;
  ControllerOptions options;
  options.config_dir = kConfig;
  options.goal_file = dir.write("goal.toml",
                                "[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 1.0\n"
                                "northing = 1.0\ntolerance_m = 2.0\ntime_limit_s = 240\n");
  options.learning.state_dir = (dir.path() / "state").string();
  options.split = sim_split(free_port(), free_port(), free_port());
  options.split.board = "eye7";
  ControllerBoard board;
  std::string error;
  EXPECT_FALSE(board.init(options, VehicleLinks{}, error));
  EXPECT_NE(error.find("no board named eye7"), std::string::npos) << error;
}

}  // namespace
}  // namespace traverse::boards
