// The vehicle file and the rate-group table as a user writes them (docs/vehicle.md): the shipped
// files load with the values they say, and mistakes are refused with the file, the line and the
// key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware_like/boards/rate_group_table.hpp"
#include "firmware_like/boards/vehicle/vehicle_file.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::boards {
namespace {

const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config";

TEST(VehicleFile, TheSimulatorsFileNamesTheFixedLinksAndBothEyes) {
  VehicleFile f;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/sim.toml", f, e)) << e.to_string();
  EXPECT_EQ(f.can, "unix:/tmp/traverse-sim/can.sock");
  EXPECT_EQ(f.gps.port, "/tmp/traverse-sim/gps");
  EXPECT_EQ(f.imu.baud, 115200u);
  EXPECT_EQ(f.config_dir, kConfig + "/vehicle/..");  // relative to the file's folder
  ASSERT_EQ(f.eyes[0].kind, CameraKind::kShm);
  EXPECT_EQ(f.eyes[0].location, "/traverse-sim-eye0");
  EXPECT_EQ(f.eyes[1].calibration, "/tmp/traverse-sim/eye1.yml");
  EXPECT_NEAR(f.eyes[0].mount.yaw_rad, -35.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(f.eyes[1].mount.pitch_rad, 12.0 * M_PI / 180.0, 1e-12);
}

TEST(VehicleFile, TheSimulatorsFileSplitsTheNodesOverTwoEyeBoardsAndAPlanner) {
  VehicleFile f;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/sim.toml", f, e)) << e.to_string();
  ASSERT_EQ(f.boards.size(), 3u);
  const BoardSpec* eye0 = find_board(f, "eye0");
  const BoardSpec* eye1 = find_board(f, "eye1");
  const BoardSpec* planner = find_board(f, "planner");
  ASSERT_NE(eye0, nullptr);
  ASSERT_NE(eye1, nullptr);
  ASSERT_NE(planner, nullptr);
  EXPECT_EQ(find_board(f, "eye2"), nullptr);
  // SP2 beside the left eye's SP1: the labelled points never cross a board.
  EXPECT_EQ(eye0->nodes, (std::vector<std::string>{"sp1_left", "sp2"}));
  EXPECT_EQ(eye1->nodes, (std::vector<std::string>{"sp1_right"}));
  EXPECT_EQ(planner->address, "127.0.0.1:47103");
  std::size_t placed = 0;
  for (const BoardSpec& b : f.boards)
    placed += b.nodes.size();
  EXPECT_EQ(placed, std::size(kBoardNodeNames));  // every node on exactly one board
}

// Every datagram between boards is authenticated (docs/security.md "The channel bridge"): a split
// names its key, and a split without one is refused.
TEST(VehicleFile, ASplitNamesTheBridgesKeyAndOneWithoutIsRefused) {
  VehicleFile f;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/sim.toml", f, e)) << e.to_string();
  EXPECT_EQ(f.bridge_key_file, "/tmp/traverse-vehicle-sim/bridge.key");
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/lagr.toml", f, e)) << e.to_string();
  EXPECT_EQ(f.bridge_key_file, "/etc/traverse/bridge.key");
  std::string text = test::read_text(kConfig + "/vehicle/sim.toml");
  ASSERT_FALSE(text.empty());
  const std::size_t at = text.find("\n[bridge]\n");
  ASSERT_NE(at, std::string::npos);
  test::TempDir dir;
  const std::string path = dir.write("vehicle.toml", text.substr(0, at));
  EXPECT_FALSE(load_vehicle_file(path, f, e));
  EXPECT_NE(e.to_string().find(path), std::string::npos) << e.to_string();
  EXPECT_NE(e.to_string().find("bridge"), std::string::npos) << e.to_string();
}

TEST(VehicleFile, TheShippedFilesShareEveryChannelForTheOperatorStation) {
  for (const char* name : {"/vehicle/sim.toml", "/vehicle/lagr.toml"}) {
    VehicleFile f;
    rcs::ConfigError e;
    ASSERT_TRUE(load_vehicle_file(kConfig + name, f, e)) << e.to_string();
    EXPECT_TRUE(f.share_channels) << name;
    EXPECT_EQ(f.share_instance, "") << name;
  }
}

TEST(VehicleFile, TheShareInstanceTellsImagesAndBoardsApart) {
  VehicleFile f;
  EXPECT_EQ(share_instance_for(f, ""), "");
  EXPECT_EQ(share_instance_for(f, "eye0"), "eye0");
  f.share_instance = "hil-4242";
  EXPECT_EQ(share_instance_for(f, ""), "hil-4242");
  EXPECT_EQ(share_instance_for(f, "planner"), "hil-4242-planner");
  // The longest file instance and board name still make a valid instance.
  f.share_instance = std::string(32, 'x');
  EXPECT_TRUE(rcs::valid_share_instance(share_instance_for(f, std::string(31, 'b'))));
}

TEST(VehicleFile, WithoutAnOcuTableNothingIsShared) {
  test::TempDir dir;
  const std::string path = dir.write("vehicle.toml", R"([vehicle]
name = "bare"
config_dir = "."
rate_groups = "rg.toml"
state_dir = "state"
[can]
interface = "can0"
[gps]
port = "/dev/null"
[imu]
port = "/dev/null"
)");
  VehicleFile f;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(path, f, e)) << e.to_string();
  EXPECT_FALSE(f.share_channels);
}

// [record] (docs/recording.md): off without the table (the shipped files have it commented
// out); with it, sizes in MiB and KiB, the path from the file's folder, and mistakes refused.
TEST(VehicleFile, TheRecordTableSetsTheRecorder) {
  VehicleFile shipped;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/sim.toml", shipped, e)) << e.to_string();
  EXPECT_TRUE(shipped.record.path.empty());
  test::TempDir dir;
  const std::string head = R"([vehicle]
name = "bare"
config_dir = "."
rate_groups = "rg.toml"
state_dir = "state"
[can]
interface = "can0"
[gps]
port = "/dev/null"
[imu]
port = "/dev/null"
)";
  const std::string path = dir.write("vehicle.toml", head + R"([record]
path = "rec/bare.mcap"
channels = ["pose.local", "drive.command"]
compression = "lz4"
ring_mib = 16
chunk_kib = 512
rotate_mib = 100
disk_budget_mib = 1000
image_period_s = 0.5
pair_period_s = 2
)");
  VehicleFile f;
  ASSERT_TRUE(load_vehicle_file(path, f, e)) << e.to_string();
  EXPECT_EQ(f.record.path, (dir.path() / "rec/bare.mcap").string());
  EXPECT_EQ(f.record.channels.size(), 2u);
  EXPECT_EQ(f.record.compression, record::Compression::kLz4);
  EXPECT_EQ(f.record.ring_bytes, 16u << 20);
  EXPECT_EQ(f.record.chunk_bytes, 512u << 10);
  EXPECT_EQ(f.record.rotate_bytes, 100u << 20);
  EXPECT_EQ(f.record.disk_budget_bytes, 1000ull << 20);
  EXPECT_EQ(f.record.image_period_s, 0.5);
  EXPECT_EQ(f.record.pair_period_s, 2.0);
  EXPECT_EQ(record::RecorderOptions{}.pair_period_s, 0.0) << "by default every camera pair";
  EXPECT_FALSE(f.record.wait_for_room);
  const std::string bad =
      dir.write("bad.toml", head + "[record]\npath = \"x.mcap\"\ncompression = \"gzip\"\n");
  EXPECT_FALSE(load_vehicle_file(bad, f, e));
  EXPECT_NE(e.to_string().find("zstd, lz4 or none"), std::string::npos) << e.to_string();
  const std::string unknown =
      dir.write("unknown.toml", head + "[record]\npath = \"x.mcap\"\nrotate = 1\n");
  EXPECT_FALSE(load_vehicle_file(unknown, f, e));
  EXPECT_NE(e.to_string().find("rotate"), std::string::npos) << e.to_string();
}

TEST(VehicleFile, TheSimulatorsFileHasTheOperatorLink) {
  VehicleFile f;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/sim.toml", f, e)) << e.to_string();
  const OperatorLinkFile& o = f.operator_link;
  EXPECT_TRUE(o.present);
  EXPECT_EQ(o.listen, "127.0.0.1:47200");
  EXPECT_EQ(o.key_file, "/tmp/traverse-vehicle-sim/operator.key");
  EXPECT_EQ(o.control_lease_s, 10.0);
  EXPECT_EQ(o.stop_on_link_loss_s, 0.0);  // a lost link never stops the vehicle
  EXPECT_TRUE(o.writable.empty());
  // Without the table: no operator link.
  test::TempDir dir;
  VehicleFile without;
  ASSERT_TRUE(load_vehicle_file(dir.write("v.toml",
                                          "[vehicle]\nname = \"x\"\nconfig_dir = \".\"\n"
                                          "rate_groups = \"r\"\nstate_dir = \"s\"\n"
                                          "[can]\ninterface = \"can0\"\n"
                                          "[gps]\nport = \"g\"\n[imu]\nport = \"i\"\n"),
                                without, e))
      << e.to_string();
  EXPECT_FALSE(without.operator_link.present);
}

TEST(VehicleFile, TheLagrExampleNamesSocketCanAndV4l2Pairs) {
  VehicleFile f;
  rcs::ConfigError e;
  ASSERT_TRUE(load_vehicle_file(kConfig + "/vehicle/lagr.toml", f, e)) << e.to_string();
  EXPECT_EQ(f.can, "can0");
  EXPECT_EQ(f.gps.baud, 19200u);
  ASSERT_EQ(f.eyes[1].kind, CameraKind::kV4l2);
  EXPECT_EQ(f.eyes[1].left, "/dev/lagr-eye1-left");
  EXPECT_EQ(f.eyes[1].right, "/dev/lagr-eye1-right");
  EXPECT_EQ(f.eyes[1].fps, 15);
  // The split on the robot's network: one computer per eye and the planner.
  ASSERT_EQ(f.boards.size(), 3u);
  ASSERT_NE(find_board(f, "eye1"), nullptr);
  EXPECT_EQ(find_board(f, "eye1")->address, "10.0.0.12:47101");
}

struct Refused {
  const char* mistake;
  const char* from;
  const char* to;
  int line;
  const char* says;
};

TEST(VehicleFile, MistakesAreRefusedWithTheLineAndTheKey) {
  test::TempDir dir;
  std::string shipped = test::read_text(kConfig + "/vehicle/sim.toml");
  ASSERT_FALSE(shipped.empty());
  const auto line_of = [&](const std::string& needle) {
    const std::size_t at = shipped.find(needle);
    return at == std::string::npos
               ? -1
               : 1 + static_cast<int>(std::count(shipped.begin(), shipped.begin() + at, '\n'));
  };
  const Refused cases[] = {
      {"an unsupported baud", "baud = 115200", "baud = 12345", 0, "baud"},
      {"a camera source of no known kind", "source = \"shm:/traverse-sim-eye0\"",
       "source = \"usb:0\"", 0, "source"},
      {"a v4l2 pair with one camera", "source = \"shm:/traverse-sim-eye0\"",
       "source = \"v4l2:/dev/video0\"", 0, "both cameras"},
      {"a misspelt key", "pitch_deg = 12.0", "pitch_dg = 12.0", 0, "pitch_dg"},
      {"an interface name longer than the kernel's",
       "interface = \"unix:/tmp/traverse-sim/can.sock\"",
       "interface = \"can_interface_far_too_long\"", 0, "1 to 15 characters"},
      // The board split ([[board]] tables).
      {"an unknown node on a board", "nodes = [\"sp1_right\"]", "nodes = [\"sp1_right\", \"sp3\"]",
       0, "unknown node sp3"},
      {"a node on two boards", "nodes = [\"sp1_right\"]", "nodes = [\"sp1_right\", \"sp1_left\"]",
       0, "node sp1_left is on board eye0 already"},
      {"a node listed twice", "nodes = [\"sp1_right\"]", "nodes = [\"sp1_right\", \"sp1_right\"]",
       0, "listed twice"},
      {"a node on no board", "\"planner\", \"supervisor\"]", "\"planner\"]", 0,
       "node supervisor is on no board"},
      {"a board address with a host name", "address = \"127.0.0.1:47102\"",
       "address = \"eye1.local:47102\"", 0, "a.b.c.d:port"},
      {"two boards at one address", "address = \"127.0.0.1:47102\"",
       "address = \"127.0.0.1:47101\"", 0, "is board eye0's too"},
      {"a board name given twice", "name = \"eye1\"", "name = \"eye0\"", 0, "given twice"},
      {"a board name with capitals", "name = \"eye1\"", "name = \"Eye1\"", 0, "[a-z0-9_]"},
      {"a misspelt board key", "address = \"127.0.0.1:47102\"", "adress = \"127.0.0.1:47102\"", 0,
       "adress"},
      {"an empty bridge key file", "key_file = \"/tmp/traverse-vehicle-sim/bridge.key\"",
       "key_file = \"\"", 0, "the board split's key"},
      {"a misspelt bridge key", "key_file = \"/tmp/traverse-vehicle-sim/bridge.key\"",
       "keyfile = \"/tmp/k\"", 0, "keyfile"},
      // The operator station's shared memory ([ocu]).
      {"an instance with a dot", "instance = \"\"", "instance = \"a.b\"", 0, "[A-Za-z0-9_-]"},
      {"an instance too long for a board suffix", "instance = \"\"",
       "instance = \"xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\"", 0, "1 to 32"},
      {"share_channels not a boolean", "share_channels = true", "share_channels = 1", 0,
       "share_channels"},
      // The operator link ([operator]).
      {"an operator listen address with a host name", "listen = \"127.0.0.1:47200\"",
       "listen = \"robot.local:47200\"", 0, "a.b.c.d:port"},
      {"an empty key file", "key_file = \"/tmp/traverse-vehicle-sim/operator.key\"",
       "key_file = \"\"", 0, "key_file"},
      {"a lease below half a second", "control_lease_s = 10.0", "control_lease_s = 0.1", 0,
       "control_lease_s"},
      {"a negative link-loss time", "stop_on_link_loss_s = 0", "stop_on_link_loss_s = -1", 0,
       "stop_on_link_loss_s"},
      {"a misspelt operator key", "writable = []", "writeable = []", 0, "writeable"},
  };
  for (const Refused& c : cases) {
    std::string text = shipped;
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.mistake;
    const int line = line_of(c.from);
    text.replace(at, std::string(c.from).size(), c.to);
    const std::string path = dir.write("vehicle.toml", text);
    VehicleFile f;
    rcs::ConfigError e;
    EXPECT_FALSE(load_vehicle_file(path, f, e)) << c.mistake;
    const std::string message = e.to_string();
    EXPECT_NE(message.find(path + ":" + std::to_string(line)), std::string::npos)
        << c.mistake << ": " << message;
    EXPECT_NE(message.find(c.says), std::string::npos) << c.mistake << ": " << message;
  }
}

TEST(RateGroupTable, TheLockstepTableKeepsTheOrderTheRunnerAlwaysHad) {
  RateGroupTable t;
  rcs::ConfigError e;
  ASSERT_TRUE(t.load(kConfig + "/controller/rate_groups.toml", e)) << e.to_string();
  ASSERT_EQ(t.rows().size(), 5u);
  EXPECT_EQ(t.rows()[3].nodes,
            (std::vector<std::string>{"sp1_left", "sp1_right", "sp2", "wm2", "planner"}));
  const rcs::RateGroupSpec& g5 = t.specs()[3];
  EXPECT_STREQ(g5.name, "5Hz");
  EXPECT_EQ(g5.period, rcs::kNanosPerSecond);
  EXPECT_EQ(g5.period_divisor, 5);
  EXPECT_EQ(g5.offset, 3 * rcs::kNanosPerMilli);
  EXPECT_EQ(g5.priority, 20);
  EXPECT_EQ(g5.cpu, -1);
}

TEST(RateGroupTable, TheVehicleTablePutsEachEyeOnItsOwnCpu) {
  RateGroupTable t;
  rcs::ConfigError e;
  ASSERT_TRUE(t.load(kConfig + "/controller/rate_groups_vehicle.toml", e)) << e.to_string();
  ASSERT_EQ(t.rows().size(), 7u);
  EXPECT_EQ(t.specs()[3].cpu, 0);
  EXPECT_EQ(t.specs()[4].cpu, 1);
  EXPECT_EQ(t.rows()[4].nodes, (std::vector<std::string>{"sp1_right"}));
}

TEST(RateGroupTable, ANodeTwiceNowhereOrUnknownIsRefused) {
  test::TempDir dir;
  const std::string head = "[[group]]\nname = \"a\"\nhz = 50\npriority = 40\n";
  const std::string all =
      "\"comms\", \"pose\", \"spc\", \"wm1\", \"follower\", \"sp1_left\", \"sp1_right\", "
      "\"sp2\", \"wm2\", \"planner\", \"supervisor\"";
  struct Case {
    std::string text;
    const char* says;
  };
  const Case cases[] = {
      {head + "nodes = [" + all + ", \"pose\"]\n", "more than one place"},
      {head + "nodes = [\"comms\"]\n", "in no group"},
      {head + "nodes = [" + all + ", \"sp3\"]\n", "unknown node 'sp3'"},
      {"[[group]]\nname = \"a\"\nhz = 50\npriority = 140\nnodes = [" + all + "]\n", "priority"},
      {"[[group]]\nname = \"a\"\nhz = 50\npriority = 40\noffset_ms = 20\nnodes = [" + all + "]\n",
       "below the group's period"},
      {"[[group]]\nname = \"a_name_of_16_chr\"\nhz = 50\npriority = 40\nnodes = [" + all + "]\n",
       "1 to 15 characters"},
  };
  for (const Case& c : cases) {
    RateGroupTable t;
    rcs::ConfigError e;
    EXPECT_FALSE(t.load(dir.write("groups.toml", c.text), e)) << c.text;
    EXPECT_NE(e.to_string().find(c.says), std::string::npos) << e.to_string();
    EXPECT_GT(e.line, 0) << e.to_string();
  }
}

}  // namespace
}  // namespace traverse::boards
