// The vehicle image's start-up against its devices, as the operator and systemd see it
// (docs/vehicle.md "Packages and the systemd unit"): a device the vehicle file names but that is
// not there stops start-up with exit 1 and one line naming the key and the path (systemd then
// restarts the unit); with every device present the image starts idle, tells the service manager
// READY=1 and, on its way out, STOPPING=1, and exits 0. The devices are stand-ins the build
// machine has: a SOCK_SEQPACKET listener for the CAN link (as traverse-sim offers) and ptys for
// the GPS and IMU.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "drivers/udp/udp_socket.hpp"
#include "firmware_like/boards/vehicle/vehicle_image.hpp"
#include "tests/support/pty_pair.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::boards {
namespace {

// A listening unix socket of the given type at `path`, closed with the test.
class UnixListener {
 public:
  UnixListener(const std::string& path, int type) {
    fd_ = ::socket(AF_UNIX, type | SOCK_CLOEXEC, 0);
    EXPECT_GE(fd_, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    EXPECT_LT(path.size(), sizeof address.sun_path);
    std::memcpy(address.sun_path, path.data(), path.size());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0)
        << path << ": " << std::strerror(errno);
    if (type != SOCK_DGRAM) {
      EXPECT_EQ(::listen(fd_, 4), 0);
    }
  }
  ~UnixListener() { ::close(fd_); }
  UnixListener(const UnixListener&) = delete;
  UnixListener& operator=(const UnixListener&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

// Everything a FILE* received, as text.
class Capture {
 public:
  Capture() : file_(std::tmpfile()) { EXPECT_NE(file_, nullptr); }
  ~Capture() { std::fclose(file_); }
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;
  std::FILE* file() { return file_; }
  std::string text() {
    std::fflush(file_);
    std::rewind(file_);
    std::string all;
    char buffer[4096];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, file_)) > 0)
      all.append(buffer, n);
    return all;
  }

 private:
  std::FILE* file_;
};

std::size_t line_count(const std::string& text) {
  std::size_t n = 0;
  for (char c : text)
    n += c == '\n' ? 1 : 0;
  return n;
}

// A vehicle file with the shipped controller configuration and no cameras (so no SP1 runs).
std::string vehicle_file(const test::TempDir& dir, const std::string& can, const std::string& gps,
                         const std::string& imu) {
  const std::string config = TRAVERSE_SOURCE_DIR "/config";
  return dir.write(
      "vehicle.toml",
      "[vehicle]\nname = \"bench\"\nconfig_dir = \"" + config + "\"\nrate_groups = \"" + config +
          "/controller/rate_groups_vehicle.toml\"\nstate_dir = \"" +
          (dir.path() / "state").string() + "\"\n[can]\ninterface = \"" + can +
          "\"\n[gps]\nport = \"" + gps + "\"\nbaud = 115200\n" + "[imu]\nport = \"" + imu +
          "\"\nbaud = 115200\n" + "[timing]\nsched_fifo = false\nlock_memory = false\n");
}

// config/courses/smoke.toml's goal, as the lockstep runner writes it.
std::string goal_file(const test::TempDir& dir) {
  return dir.write("goal.toml",
                   "[goal]\nutm_zone = 17\nhemisphere = \"north\"\neasting = 585123.5\n"
                   "northing = 4501234.25\ntolerance_m = 2.0\ntime_limit_s = 240\n");
}

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

Result run(const std::string& vehicle, const std::string& goal, double seconds = 0.0,
           const std::string& board = "") {
  VehicleOptions options;
  options.vehicle_file = vehicle;
  options.goal_file = goal;
  options.seconds = seconds;
  options.board = board;
  Capture out, err;
  Result r;
  r.exit_code = run_vehicle(options, out.file(), err.file());
  r.out = out.text();
  r.err = err.text();
  return r;
}

TEST(VehicleDevices, AMissingCanSocketStopsStartUpNamingTheKeyAndThePath) {
  test::TempDir dir;
  test::PtyPair gps, imu;
  const std::string can = (dir.path() / "no-such-can.sock").string();
  const Result r =
      run(vehicle_file(dir, "unix:" + can, gps.slave_path(), imu.slave_path()), goal_file(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("can.interface: " + can), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;
}

TEST(VehicleDevices, AMissingSocketCanInterfaceStopsStartUpNamingTheKeyAndTheInterface) {
  test::TempDir dir;
  test::PtyPair gps, imu;
  // No such interface on any build machine (and no CAN support at all on some).
  const Result r =
      run(vehicle_file(dir, "trvcan9", gps.slave_path(), imu.slave_path()), goal_file(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("can.interface: trvcan9: "), std::string::npos) << r.err;
}

TEST(VehicleDevices, AMissingGpsPortStopsStartUpNamingTheKeyAndThePath) {
  test::TempDir dir;
  const std::string can = (dir.path() / "can.sock").string();
  UnixListener can_peer(can, SOCK_SEQPACKET);
  test::PtyPair imu;
  const Result r =
      run(vehicle_file(dir, "unix:" + can, "/nonexistent/gps", imu.slave_path()), goal_file(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("gps.port"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/gps"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("imu"), std::string::npos) << "only the first missing device: " << r.err;
}

TEST(VehicleDevices, AMissingImuPortStopsStartUpNamingTheKeyAndThePath) {
  test::TempDir dir;
  const std::string can = (dir.path() / "can.sock").string();
  UnixListener can_peer(can, SOCK_SEQPACKET);
  test::PtyPair gps;
  const Result r =
      run(vehicle_file(dir, "unix:" + can, gps.slave_path(), "/nonexistent/imu"), goal_file(dir));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("imu.port"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/imu"), std::string::npos) << r.err;
}

TEST(VehicleDevices, AMissingGoalFileStopsStartUpNamingThePath) {
  test::TempDir dir;
  const std::string can = (dir.path() / "can.sock").string();
  UnixListener can_peer(can, SOCK_SEQPACKET);
  test::PtyPair gps, imu;
  const std::string goal = (dir.path() / "no-goal.toml").string();
  const Result r = run(vehicle_file(dir, "unix:" + can, gps.slave_path(), imu.slave_path()), goal);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(goal), std::string::npos) << r.err;
}

// What the unit relies on: READY=1 once running (Type=notify), idle with the wheels at zero, no
// watchdog ping promised when systemd asks for none, STOPPING=1 and exit 0 at the end (here the
// time limit, which takes the same way out as SIGTERM).
TEST(VehicleDevices, WithEveryDevicePresentItStartsIdleNotifiesReadyAndStopsCleanly) {
  test::TempDir dir;
  const std::string can = (dir.path() / "can.sock").string();
  UnixListener can_peer(can, SOCK_SEQPACKET);
  const std::string notify = (dir.path() / "notify.sock").string();
  UnixListener service_manager(notify, SOCK_DGRAM);
  ASSERT_EQ(::setenv("NOTIFY_SOCKET", notify.c_str(), 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_USEC", "3000000", 1), 0);
  test::PtyPair gps, imu;
  const Result r = run(vehicle_file(dir, "unix:" + can, gps.slave_path(), imu.slave_path()),
                       goal_file(dir), 2.0);
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("idle: wheels held at zero until started"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopping: time limit (--seconds)"), std::string::npos) << r.out;
  std::string messages;
  char datagram[256];
  ssize_t n = 0;
  while ((n = ::recv(service_manager.fd(), datagram, sizeof datagram, MSG_DONTWAIT)) > 0)
    messages.append(datagram, static_cast<std::size_t>(n)).append(";");
  // Pings every WATCHDOG_USEC/2 = 1.5 s while every rate group (the slowest at 1 Hz) cycles:
  // at least one in two seconds, between READY and STOPPING.
  EXPECT_TRUE(messages.starts_with("READY=1;WATCHDOG=1;")) << messages;
  EXPECT_TRUE(messages.ends_with(";WATCHDOG=1;STOPPING=1;")) << messages;
  EXPECT_EQ(messages.find("READY=1", 1), std::string::npos) << "READY once: " << messages;
  EXPECT_EQ(messages.find("STOPPING=1"), messages.size() - std::strlen("STOPPING=1;")) << messages;
}

// The board split (docs/vehicle.md "The board split"): an eye board and a planner board. No
// camera here, so the eye board has no SP1 to run; what it shows is that a board opens only its
// own nodes' devices. Every split names the bridges' key ([bridge] key_file).
std::string bridge_key_file(test::TempDir& dir) {
  const std::string path = dir.write(
      "bridge.key",
      "key_id = 9\nkey = \"00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\"\n");
  ::chmod(path.c_str(), 0600);
  return path;
}

std::string split_tables(const char* sp2_board, const std::string& key_file) {
  std::string eye =
      "[[board]]\nname = \"eye0\"\naddress = \"127.0.0.1:0\"\nnodes = [\"sp1_left\", "
      "\"sp1_right\"";
  std::string planner =
      "[[board]]\nname = \"planner\"\naddress = \"127.0.0.1:0\"\nnodes = "
      "[\"comms\", \"pose\", \"spc\", \"wm1\", \"follower\", \"wm2\", "
      "\"planner\", \"supervisor\"";
  (std::string(sp2_board) == "eye0" ? eye : planner) += ", \"sp2\"";
  return eye + "]\n" + planner + "]\n[bridge]\nkey_file = \"" + key_file + "\"\n";
}

std::string with_ports(std::string text, int eye_port, int planner_port) {
  const std::size_t first = text.find("127.0.0.1:0");
  text.replace(first, 11, "127.0.0.1:" + std::to_string(eye_port));
  const std::size_t second = text.find("127.0.0.1:0");
  text.replace(second, 11, "127.0.0.1:" + std::to_string(planner_port));
  return text;
}

// Two free loopback ports (bound and released: another program could take them in between, but
// nothing else here binds ports).
std::array<int, 2> free_ports() {
  std::array<int, 2> ports{};
  drivers::udp::UdpSocket a, b;
  if (a.open(drivers::udp::UdpEndpoint{drivers::udp::kLoopbackAddress, 0}).ok() &&
      b.open(drivers::udp::UdpEndpoint{drivers::udp::kLoopbackAddress, 0}).ok()) {
    ports[0] = a.local_endpoint().port;
    ports[1] = b.local_endpoint().port;
  }
  return ports;
}

TEST(VehicleSplit, AnEyeBoardOpensNeitherTheCanLinkNorTheSerialPorts) {
  test::TempDir dir;
  const std::array<int, 2> ports = free_ports();
  ASSERT_NE(ports[0], 0);
  // None of these exists: the planner board would stop at the first; the eye board never opens
  // them.
  const std::string vehicle =
      vehicle_file(dir, "unix:" + (dir.path() / "no-can.sock").string(),
                   (dir.path() / "no-gps").string(), (dir.path() / "no-imu").string());
  std::string text = test::read_text(vehicle);
  ASSERT_FALSE(text.empty());
  const std::string key = bridge_key_file(dir);
  const std::string split =
      dir.write("split.toml", text + with_ports(split_tables("planner", key), ports[0], ports[1]));
  const Result eye = run(split, goal_file(dir), 1.0, "eye0");
  EXPECT_EQ(eye.exit_code, 0) << eye.out << eye.err;
  // Its counter epoch is kept in its state folder (counter_epoch_test: it grows at each start).
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / "state" / "bridge_epoch.trvs"));
  EXPECT_EQ(eye.err.find("can.interface"), std::string::npos) << eye.err;
  EXPECT_NE(eye.out.find("board eye0 at 127.0.0.1:" + std::to_string(ports[0])), std::string::npos)
      << eye.out;
  const Result planner = run(split, goal_file(dir), 1.0, "planner");
  EXPECT_EQ(planner.exit_code, 1);
  EXPECT_NE(planner.err.find("can.interface"), std::string::npos) << planner.err;
  const Result unknown = run(split, goal_file(dir), 1.0, "eye7");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("--board eye7"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("only the boards eye0, planner"), std::string::npos) << unknown.err;
  // A key others may read is refused before anything opens, naming the file.
  ::chmod(key.c_str(), 0644);
  const Result open_key = run(split, goal_file(dir), 1.0, "eye0");
  EXPECT_EQ(open_key.exit_code, 1);
  EXPECT_NE(open_key.err.find("bridge key: " + key), std::string::npos) << open_key.err;
}

// SP2 needs the labelled points of an eye beside it (about 393 KB a frame: more than a datagram).
TEST(VehicleSplit, Sp2OnABoardWithNoEyeIsRefusedSayingWhy) {
  test::TempDir dir;
  const std::array<int, 2> ports = free_ports();
  ASSERT_NE(ports[0], 0);
  // The shipped configuration with SP2 on.
  const std::filesystem::path config = dir.path() / "config";
  std::filesystem::copy(TRAVERSE_SOURCE_DIR "/config", config,
                        std::filesystem::copy_options::recursive);
  const std::string terrain = (config / "terrain_learning.toml").string();
  std::string text = test::read_text(terrain);
  ASSERT_FALSE(text.empty());
  const std::size_t at = text.find("enabled = false");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "enabled = true");
  std::filesystem::remove(terrain);
  dir.write("config/terrain_learning.toml", text);
  const std::string can = (dir.path() / "can.sock").string();
  UnixListener can_peer(can, SOCK_SEQPACKET);
  test::PtyPair gps, imu;
  const std::string vehicle = dir.write(
      "vehicle.toml",
      "[vehicle]\nname = \"bench\"\nconfig_dir = \"" + config.string() + "\"\nrate_groups = \"" +
          config.string() + "/controller/rate_groups_vehicle.toml\"\nstate_dir = \"" +
          (dir.path() / "state").string() + "\"\n[can]\ninterface = \"unix:" + can +
          "\"\n[gps]\nport = \"" + gps.slave_path() + "\"\n[imu]\nport = \"" + imu.slave_path() +
          "\"\n[timing]\nsched_fifo = false\nlock_memory = false\n" +
          with_ports(split_tables("planner", bridge_key_file(dir)), ports[0], ports[1]));
  const Result r = run(vehicle, goal_file(dir), 1.0, "planner");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("sp2 runs on a board with no SP1 eye"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("do not fit one datagram (65507 bytes)"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace traverse::boards
