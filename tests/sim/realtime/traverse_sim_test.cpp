// `traverse-sim` as a process (DESIGN.md sections 5 and 8): the test starts the built program on
// the smoke course faster than real time and plays the controller through the real drivers'
// pieces: the GPS pseudo-terminal through SerialPort and NmeaParser, the CAN socket with sealed
// WheelSpeedCommand frames and the DBC codec, both eyes' camera segments through ShmFrameSource.
// The smoke course starts facing east.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera/shm_source.hpp"
#include "drivers/can/can_frame.hpp"
#include "drivers/serial/nmea.hpp"
#include "drivers/serial/serial_port.hpp"
#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/frame_integrity.hpp"
#include "drivers/vehicle/signal_codec.hpp"
#include "firmware_like/rcs/clock.hpp"

namespace traverse::sim {
namespace {

namespace vehicle = drivers::vehicle;
namespace can = drivers::can;
namespace serial = drivers::serial;
namespace gps = drivers::gps;

const std::string kConfig = std::string(TRAVERSE_SOURCE_DIR) + "/config";
constexpr double kSpeedup = 2.0;  // commands every 10 ms wall stay well inside the 100 ms watchdog

rcs::Nanos wall_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<rcs::Nanos>(ts.tv_sec) * rcs::kNanosPerSecond + ts.tv_nsec;
}

void sleep_ms(int ms) {
  timespec ts{0, static_cast<long>(ms) * 1000000L};
  ::nanosleep(&ts, nullptr);
}

// The program, its stdout as lines.
class SimProcess {
 public:
  bool start(const std::vector<std::string>& args) {
    int out[2];
    if (::pipe2(out, O_CLOEXEC) != 0)
      return false;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      std::vector<char*> argv;
      std::string program = TRAVERSE_SIM_PROGRAM;
      argv.push_back(program.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(program.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_ = out[0];
    ::fcntl(out_, F_SETFL, ::fcntl(out_, F_GETFL) | O_NONBLOCK);
    return pid_ > 0;
  }

  ~SimProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0)
      ::close(out_);
  }

  // Reads what is there (waiting up to `wait_ms` for something) into the unread lines.
  void pump(int wait_ms) {
    pollfd p{out_, POLLIN, 0};
    ::poll(&p, 1, wait_ms);
    char buffer[4096];
    ssize_t n;
    while ((n = ::read(out_, buffer, sizeof buffer)) > 0)
      pending_.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = pending_.find('\n')) != std::string::npos;) {
      unread_.push_back(pending_.substr(0, nl));
      all_ += pending_.substr(0, nl + 1);
      pending_.erase(0, nl + 1);
    }
  }

  // Waits for a line starting with `prefix`, skipping earlier ones; the rest of it.
  std::optional<std::string> wait_for(const std::string& prefix, int timeout_ms) {
    const rcs::Nanos end = wall_now() + timeout_ms * rcs::kNanosPerMilli;
    for (;;) {
      while (!unread_.empty()) {
        const std::string line = unread_.front();
        unread_.pop_front();
        if (line.starts_with(prefix))
          return line.substr(prefix.size());
      }
      if (wall_now() >= end)
        return std::nullopt;
      pump(50);
    }
  }

  // Sends `signal` and returns the exit status (-1 on a timeout).
  int stop(int signal, int timeout_ms) {
    ::kill(pid_, signal);
    return wait_exit(timeout_ms);
  }

  int wait_exit(int timeout_ms) {
    const rcs::Nanos end = wall_now() + timeout_ms * rcs::kNanosPerMilli;
    while (wall_now() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        pump(0);
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      pump(20);
    }
    return -1;
  }

  const std::string& output() const { return all_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string pending_;
  std::deque<std::string> unread_;
  std::string all_;
};

int connect_can(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

class TraverseSimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rcs::ConfigError error;
    dbc_ = std::make_unique<vehicle::Dbc>();
    ASSERT_TRUE(dbc_->load_file(kConfig + "/vehicle.dbc", error)) << error.to_string();
    command_ = dbc_->find_message("WheelSpeedCommand");
    encoders_ = dbc_->find_message("WheelEncoders");
    ASSERT_NE(command_, nullptr);
    ASSERT_NE(encoders_, nullptr);
    ASSERT_TRUE(
        vehicle::resolve_integrity(*dbc_, *command_, "Counter", "Checksum", layout_, error));
    can_path_ = "/tmp/traverse-sim-test-" + std::to_string(::getpid()) + ".sock";
    camera_prefix_ = "/traverse-sim-test-" + std::to_string(::getpid()) + "-eye";
  }

  void TearDown() override { ::unlink(can_path_.c_str()); }

  void send_command(int fd, double left, double right) {
    can::CanFrame frame;
    frame.id = command_->id;
    frame.dlc = command_->dlc;
    const double values[] = {left, right, 1.0, 0.0, 0.0};
    vehicle::EncodeReport report;
    vehicle::encode(*dbc_, *command_, values, frame.data, report);
    vehicle::seal_frame(*dbc_, *command_, layout_, counter_++, frame.data);
    std::array<std::byte, can::kWireFrameSize> wire{};
    can::encode_wire(frame, wire);
    ASSERT_EQ(::send(fd, wire.data(), wire.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(wire.size()));
  }

  // Drains the CAN socket; true when a WheelEncoders frame came, with its latest counts.
  bool drain_encoders(int fd, double& left, double& right) {
    bool got = false;
    std::array<std::byte, can::kWireFrameSize> wire{};
    while (::recv(fd, wire.data(), wire.size(), MSG_DONTWAIT) ==
           static_cast<ssize_t>(wire.size())) {
      ++frames_;
      can::CanFrame frame;
      EXPECT_TRUE(can::decode_wire(wire, 0, frame));
      if (frame.id != encoders_->id)
        continue;
      std::array<vehicle::DecodedSignal, vehicle::kMaxSignalsPerMessage> out{};
      EXPECT_EQ(vehicle::decode(*dbc_, *encoders_, frame.data, frame.dlc, out),
                vehicle::CodecError::kNone);
      left = out[dbc_->find_signal(*encoders_, "EncoderLeft")].physical;
      right = out[dbc_->find_signal(*encoders_, "EncoderRight")].physical;
      got = true;
    }
    return got;
  }

  // Small images unless a test looks at them: the render thread shares the two cores.
  std::vector<std::string> args(double seconds, const char* image_size = "64x48") const {
    return {"--course",     "smoke",    "--config",     kConfig,
            "--can-socket", can_path_,  "--camera-shm", camera_prefix_,
            "--image-size", image_size, "--speedup",    std::to_string(kSpeedup),
            "--status",     "0.5",      "--seconds",    std::to_string(seconds)};
  }

  std::unique_ptr<vehicle::Dbc> dbc_;
  const vehicle::DbcMessage* command_ = nullptr;
  const vehicle::DbcMessage* encoders_ = nullptr;
  vehicle::IntegrityLayout layout_;
  std::uint8_t counter_ = 0;
  std::string can_path_;
  std::string camera_prefix_;
  std::uint64_t frames_ = 0;
};

TEST_F(TraverseSimTest, DrivesEastOverCanWithGpsOnAPtyThenTheWatchdogStopsIt) {
  SimProcess sim;
  ASSERT_TRUE(sim.start(args(60.0)));
  const std::optional<std::string> gps_path = sim.wait_for("gps ", 20000);
  ASSERT_TRUE(gps_path.has_value()) << sim.output();
  ASSERT_TRUE(sim.wait_for("can ", 2000).has_value()) << sim.output();
  EXPECT_TRUE(gps_path->starts_with("/dev/pts/")) << *gps_path;

  serial::SerialPort gps_port;
  ASSERT_EQ(gps_port.open(*gps_path, 115200), serial::SerialError::kNone);
  gps::NmeaParser parser;
  std::vector<gps::GpsFix> fixes;
  std::array<std::uint8_t, 1024> bytes{};
  auto read_gps = [&] {
    for (;;) {
      const serial::ReadResult r = gps_port.read(bytes, wall_now());
      if (r.status != serial::ReadStatus::kBytes)
        break;
      parser.feed(
          std::span<const std::uint8_t>(bytes.data(), r.bytes), [](auto, auto&) {},
          [&](const gps::GpsFix& fix) {
            if (fix.has_position)
              fixes.push_back(fix);
          });
    }
  };

  const int can_fd = connect_can(can_path_);
  ASSERT_GE(can_fd, 0) << std::strerror(errno);
  ASSERT_TRUE(sim.wait_for("can client connected", 5000).has_value()) << sim.output();

  // Drive straight at 1 m/s for 2.5 s of wall time (5 s simulated).
  double first_left = 0.0;
  double first_right = 0.0;
  bool have_first = false;
  double left = 0.0;
  double right = 0.0;
  std::size_t fixes_before = 0;
  const rcs::Nanos end = wall_now() + 2500 * rcs::kNanosPerMilli;
  while (wall_now() < end) {
    send_command(can_fd, 1.0, 1.0);
    if (drain_encoders(can_fd, left, right) && !have_first) {
      first_left = left;
      first_right = right;
      have_first = true;
      read_gps();
      fixes_before = fixes.size();
    }
    read_gps();
    sim.pump(0);
    sleep_ms(10);
  }
  drain_encoders(can_fd, left, right);
  read_gps();
  ASSERT_TRUE(have_first);
  // 2000 counts per metre; a few metres of the simulated 5 s, allowing for a loaded machine.
  EXPECT_GT(left - first_left, 2000.0) << sim.output();
  EXPECT_GT(right - first_right, 2000.0);
  EXPECT_NEAR(left - first_left, right - first_right, 200.0);

  ASSERT_GT(fixes.size(), fixes_before + 5) << "fixes " << fixes.size();
  EXPECT_EQ(parser.counters().rejected_total(), 0u);
  const gps::GpsFix& a = fixes[fixes_before];
  const gps::GpsFix& b = fixes.back();
  // At 38.9 N a metre east is about 1.15e-5 degrees of longitude; the noise is well under 1 m.
  const double east_m = (b.lon_deg - a.lon_deg) * 111320.0 * std::cos(a.lat_deg * M_PI / 180.0);
  const double north_m = (b.lat_deg - a.lat_deg) * 110950.0;
  EXPECT_GT(east_m, 1.5) << "east " << east_m << " north " << north_m;
  EXPECT_LT(std::abs(north_m), 1.0);

  // The controller goes away: the drive base's watchdog stops the wheels. A new client sees the
  // counts standing still.
  ::close(can_fd);
  ASSERT_TRUE(sim.wait_for("can client disconnected", 5000).has_value()) << sim.output();
  sleep_ms(500);
  const int again = connect_can(can_path_);
  ASSERT_GE(again, 0);
  ASSERT_TRUE(sim.wait_for("can client connected", 5000).has_value()) << sim.output();
  sleep_ms(200);
  double l1 = 0.0;
  double r1 = 0.0;
  double l2 = 0.0;
  double r2 = 0.0;
  drain_encoders(again, l1, r1);  // what queued since connecting
  sleep_ms(300);
  ASSERT_TRUE(drain_encoders(again, l1, r1));
  sleep_ms(500);
  ASSERT_TRUE(drain_encoders(again, l2, r2));
  EXPECT_GE(l1, left);  // the ramp down after the last command
  EXPECT_EQ(l2, l1);
  EXPECT_EQ(r2, r1);
  ::close(again);

  EXPECT_EQ(sim.stop(SIGINT, 10000), 0) << sim.output();
  if (std::getenv("TRAVERSE_TEST_VERBOSE") != nullptr)
    std::cout << sim.output() << "counts " << left - first_left << " " << right - first_right
              << ", then " << l1 << " " << l2 << "; GPS " << east_m << " m east, " << north_m
              << " m north over " << fixes.size() - fixes_before << " fixes\n";
  EXPECT_NE(sim.output().find("stopped by signal"), std::string::npos) << sim.output();
  EXPECT_NE(sim.output().find("status t "), std::string::npos);
}

TEST_F(TraverseSimTest, StopsAtSecondsAndRemovesItsSocket) {
  SimProcess sim;
  ASSERT_TRUE(sim.start(args(1.0)));
  ASSERT_TRUE(sim.wait_for("imu /dev/pts/", 20000).has_value()) << sim.output();
  const rcs::Nanos started = wall_now();
  EXPECT_EQ(sim.wait_exit(20000), 0) << sim.output();
  // 1 s simulated at 2x: not before half a second of wall time (the schedule is real).
  EXPECT_GE(wall_now() - started, 400 * rcs::kNanosPerMilli);
  EXPECT_NE(sim.output().find("status t 1.00 s"), std::string::npos) << sim.output();
  EXPECT_NE(sim.output().find("done"), std::string::npos);
  EXPECT_NE(::access(can_path_.c_str(), F_OK), 0);
}

TEST_F(TraverseSimTest, RefusesASecondClientWhileOneIsConnected) {
  SimProcess sim;
  ASSERT_TRUE(sim.start(args(60.0)));
  ASSERT_TRUE(sim.wait_for("can ", 20000).has_value()) << sim.output();
  const int first = connect_can(can_path_);
  ASSERT_GE(first, 0);
  ASSERT_TRUE(sim.wait_for("can client connected", 5000).has_value());
  const int second = connect_can(can_path_);
  ASSERT_GE(second, 0);  // the backlog takes it; the process then closes it
  pollfd p{second, POLLIN | POLLRDHUP, 0};
  ASSERT_GT(::poll(&p, 1, 5000), 0);
  EXPECT_NE(p.revents & (POLLHUP | POLLRDHUP), 0);
  double l = 0.0;
  double r = 0.0;
  sleep_ms(200);
  EXPECT_TRUE(drain_encoders(first, l, r));  // the first keeps the bus
  ::close(second);
  ::close(first);
  EXPECT_EQ(sim.stop(SIGTERM, 10000), 0) << sim.output();
}

// The issue's last item: a controller in another process grabs both eyes' stereo pairs through
// ShmFrameSource as it would grab V4L2 or recorded frames. Pairs fall due every 200 ms of sim
// time (5 Hz), on physics steps exactly, and are stamped with CLOCK_MONOTONIC when their step ran
// (the controller's clock): the stamps lie inside the test's run and increase.
TEST_F(TraverseSimTest, ServesBothEyesStereoPairsThroughSharedMemory) {
  namespace camera = drivers::camera;
  SimProcess sim;
  const rcs::Nanos test_start = rcs::steady_now();
  ASSERT_TRUE(sim.start(args(60.0, "128x96")));
  const camera::ImageFormat format{128, 96, camera::PixelFormat::kBgr8};
  std::array<std::unique_ptr<camera::ShmFrameSource>, 2> sources;
  std::array<camera::FrameRing, 2> rings;
  for (std::size_t eye = 0; eye < 2; ++eye) {
    const std::string name = camera_prefix_ + std::to_string(eye);
    const std::optional<std::string> line =
        sim.wait_for("camera " + std::to_string(eye) + " ", 20000);
    ASSERT_TRUE(line.has_value()) << sim.output();
    EXPECT_EQ(*line, name + " 128x96 bgr8");
    sources[eye] = std::make_unique<camera::ShmFrameSource>(camera::ShmSourceConfig{name, format});
    camera::OpenError error;
    ASSERT_TRUE(sources[eye]->open(error)) << error.to_string();
    EXPECT_EQ(sources[eye]->writer_pid(), sources[0]->writer_pid());
    EXPECT_NE(sources[eye]->writer_pid(), ::getpid());
    ASSERT_TRUE(rings[eye].allocate(sources[eye]->format(), 4));
  }

  struct Seen {
    std::uint64_t sequence;
    rcs::Nanos timestamp;
  };
  std::array<std::vector<Seen>, 2> seen;
  const rcs::Nanos end = wall_now() + 15000 * rcs::kNanosPerMilli;
  while ((seen[0].size() < 3 || seen[1].size() < 3) && wall_now() < end) {
    for (std::size_t eye = 0; eye < 2; ++eye) {
      camera::StereoFrame& out = rings[eye].next();
      const camera::GrabResult r = sources[eye]->grab(out);
      if (r.status != camera::GrabStatus::kFrame) {
        ASSERT_EQ(r.status, camera::GrabStatus::kNone) << camera::to_string(r.error);
        continue;
      }
      ASSERT_TRUE(out.left.matches(format));
      // Rendered scenes, not blank buffers: ground, sky and texture give many values.
      for (const camera::Image* image : {&out.left, &out.right}) {
        int lo = 255;
        int hi = 0;
        for (std::size_t i = 0; i < format.bytes(); ++i) {
          lo = std::min<int>(lo, image->data[i]);
          hi = std::max<int>(hi, image->data[i]);
        }
        EXPECT_GT(hi - lo, 50) << "eye " << eye << " frame " << out.sequence;
      }
      seen[eye].push_back({out.sequence, out.timestamp});
    }
    sim.pump(0);
    sleep_ms(20);
  }
  for (std::size_t eye = 0; eye < 2; ++eye) {
    ASSERT_GE(seen[eye].size(), 2u) << "eye " << eye << "\n" << sim.output();
    for (std::size_t i = 0; i < seen[eye].size(); ++i) {
      // The controller's clock, not sim time from 0: inside the test's own run. (How far apart
      // in wall time depends on the schedule: a late simulator catches up back to back.)
      EXPECT_GE(seen[eye][i].timestamp, test_start);
      EXPECT_LE(seen[eye][i].timestamp, rcs::steady_now());
      if (i > 0) {
        EXPECT_GT(seen[eye][i].sequence, seen[eye][i - 1].sequence);
        EXPECT_GT(seen[eye][i].timestamp, seen[eye][i - 1].timestamp);
      }
    }
    EXPECT_EQ(sources[eye]->counters().dropped, 0u);
  }
  // Both eyes of a pair number come from one hand-over: the same sim time.
  for (const Seen& a : seen[0]) {
    for (const Seen& b : seen[1]) {
      if (a.sequence == b.sequence) {
        EXPECT_EQ(a.timestamp, b.timestamp) << "pair " << a.sequence;
      }
    }
  }

  EXPECT_EQ(sim.stop(SIGINT, 10000), 0) << sim.output();
  EXPECT_NE(sim.output().find(" frames "), std::string::npos) << sim.output();
  // The writer has gone: the readers drain to kEnd and the names are removed.
  for (std::size_t eye = 0; eye < 2; ++eye) {
    camera::GrabStatus status = camera::GrabStatus::kFrame;
    for (int i = 0; i < 3 && status == camera::GrabStatus::kFrame; ++i)
      status = sources[eye]->grab(rings[eye].next()).status;
    EXPECT_EQ(status, camera::GrabStatus::kEnd);
    camera::ShmFrameSource late(camera::ShmSourceConfig{camera_prefix_ + std::to_string(eye), {}});
    camera::OpenError error;
    EXPECT_FALSE(late.open(error));
  }
  if (std::getenv("TRAVERSE_TEST_VERBOSE") != nullptr) {
    std::cout << sim.output();
    for (std::size_t eye = 0; eye < 2; ++eye) {
      std::cout << "eye " << eye << ":";
      for (const Seen& f : seen[eye])
        std::cout << " #" << f.sequence << " at " << rcs::to_seconds(f.timestamp) << " s";
      std::cout << "\n";
    }
  }
}

}  // namespace
}  // namespace traverse::sim
