#include "sim/realtime/realtime_sim.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/shm_segment.hpp"
#include "sim/camera/calibration_writer.hpp"
#include "sim/course/course_goal.hpp"
#include "sim/faults/nmea_shift.hpp"
#include "sim/realtime/camera_server.hpp"
#include "sim/rig/sim_rig.hpp"

namespace traverse::sim {
namespace {

constexpr const char* kUsage =
    "usage: traverse-sim --course NAME [--config DIR] [--can-socket PATH] [--camera-shm PREFIX]\n"
    "                    [--camera-rate HZ] [--image-size WxH] [--seconds S] [--speedup K]\n"
    "                    [--status S] [--seed N] [--links DIR] [--summary FILE]\n"
    "                    [--rt-priority P] [--fault KIND@START:DURATION]...\n"
    "\n"
    "Runs the simulated vehicle on a course in real time, as its own process. The controller\n"
    "reaches it only through the vehicle-boundary links, printed at start-up:\n"
    "  gps /dev/pts/N   NMEA 0183 on a pseudo-terminal (raw; open it as the GPS serial port)\n"
    "  imu /dev/pts/M   IMU frames on a pseudo-terminal\n"
    "  can PATH         AF_UNIX SOCK_SEQPACKET listening socket carrying struct can_frame as a\n"
    "                   raw CAN socket does (config/vehicle.dbc); one client at a time. When the\n"
    "                   client goes, the drive base's 100 ms watchdog stops the wheels.\n"
    "  camera E NAME WxH bgr8\n"
    "                   eye E's stereo pairs (E 0 and 1) in POSIX shared memory NAME, each\n"
    "                   stamped with CLOCK_MONOTONIC at the world it shows; read it with\n"
    "                   drivers/camera's ShmFrameSource (docs/camera.md). A slow reader skips\n"
    "                   to the newest pair; the simulator never waits for it.\n"
    "\n"
    "  --course NAME     config/courses/NAME.toml under --config, or a path to a course file\n"
    "  --config DIR      vehicle.dbc, vehicle_signals.toml, comms.toml (default: ./config, else\n"
    "                    the source tree's config)\n"
    "  --can-socket PATH the CAN socket (default /tmp/traverse-sim-can.sock; replaced if stale)\n"
    "  --camera-shm PREFIX\n"
    "                    the eyes' frame segments are PREFIX0 and PREFIX1 (default\n"
    "                    /traverse-sim-eye: /dev/shm/traverse-sim-eye0; replaced if stale)\n"
    "  --camera-rate HZ  stereo pairs per simulated second per eye (default 5; 0: no cameras)\n"
    "  --image-size WxH  every camera's image size (default 256x192)\n"
    "  --seconds S       stop after S simulated seconds (default: run until SIGINT/SIGTERM)\n"
    "  --speedup K       K simulated seconds per wall second (default 1)\n"
    "  --status S        a status line every S wall seconds (default 2; 0: none)\n"
    "  --seed N          added to the sensors' noise seeds\n"
    "  --links DIR       fixed names for the links, remade at every start (a vehicle file names\n"
    "                    them): DIR/gps and DIR/imu link to the ptys, DIR/can.sock is the CAN\n"
    "                    socket (unless --can-socket), DIR/goal.toml the course's goal as a\n"
    "                    goal file, DIR/eye0.yml and DIR/eye1.yml the eyes' calibrations\n"
    "  --rt-priority P   the physics loop runs SCHED_FIFO at P (1-99; the camera thread does "
    "not),\n"
    "                    so a real-time controller on the same machine cannot starve the world\n"
    "  --summary FILE    at exit, the run's truth as JSON: reached_goal (within the goal radius\n"
    "                    plus 3 sigma of the course's GPS error, as traverse run judges), "
    "time_to_goal_s,\n"
    "                    bumps, commands, camera frames published and skipped, and per fault\n"
    "                    how the vehicle answered (docs/faults.md)\n"
    "  --fault KIND@START:DURATION\n"
    "                    from START for DURATION simulated seconds, a link misbehaves (repeat\n"
    "                    for more; docs/faults.md). KIND:\n"
    "%s";

// The usage with every fault kind and its meaning filled in.
std::string usage_text() {
  std::string kinds;
  for (std::size_t i = 0; i < kFaultKindCount; ++i) {
    const auto kind = static_cast<FaultKind>(i);
    char line[200];
    std::snprintf(line, sizeof line, "                      %-19s %s\n",
                  std::string(fault_name(kind)).c_str(), std::string(fault_meaning(kind)).c_str());
    kinds += line;
  }
  std::string text(std::strlen(kUsage) + kinds.size(), '\0');
  const int n = std::snprintf(text.data(), text.size() + 1, kUsage, kinds.c_str());
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return text;
}

std::atomic<bool> g_stop{false};

void on_signal(int) {
  g_stop.store(true);
}

void close_fd(int& fd) {
  if (fd >= 0)
    ::close(fd);
  fd = -1;
}

bool parse_double(const char* text, double& value) {
  char* end = nullptr;
  value = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(value);
}

// "WxH", each 16..4096 (real time needs far smaller; see docs/simulator.md).
bool parse_size(const char* text, int& width, int& height) {
  char* end = nullptr;
  const long w = std::strtol(text, &end, 10);
  if (end == text || *end != 'x')
    return false;
  const char* h_text = end + 1;
  const long h = std::strtol(h_text, &end, 10);
  if (end == h_text || *end != '\0' || w < 16 || w > 4096 || h < 16 || h > 4096)
    return false;
  width = static_cast<int>(w);
  height = static_cast<int>(h);
  return true;
}

// A pseudo-terminal master in raw mode, non-blocking; `slave` gets the path to print.
bool open_pty(int& master, std::string& slave, std::string& error, const char* what) {
  master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) {
    error = std::string("cannot create the ") + what + " pseudo-terminal: " + std::strerror(errno);
    return false;
  }
  // Raw both ways: NMEA's CR LF and the IMU's binary frames must pass untouched.
  termios tio{};
  if (::tcgetattr(master, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::tcsetattr(master, TCSANOW, &tio);
  }
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  const char* name = ::ptsname(master);
  if (name == nullptr) {
    error = std::string("cannot name the ") + what + " pseudo-terminal: " + std::strerror(errno);
    return false;
  }
  slave = name;
  return true;
}

bool listen_can(const std::string& path, int& fd, std::string& error) {
  sockaddr_un addr{};
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    error = "--can-socket: the path must be 1 to " + std::to_string(sizeof addr.sun_path - 1) +
            " characters: " + path;
    return false;
  }
  // A socket file left by a run that was killed would make bind fail; anything else is not ours.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      error = "--can-socket: " + path + " exists and is not a socket";
      return false;
    }
    ::unlink(path.c_str());
  }
  fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  std::memcpy(addr.sun_path, path.c_str(), path.size());
  addr.sun_family = AF_UNIX;
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(fd, 1) != 0) {
    error = "cannot listen on " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

// DIR/name -> target, replacing what a run before left there (only links and sockets: a file
// or folder of that name is somebody else's).
bool replace_link(const std::string& dir, const char* name, const std::string& target,
                  std::string& error) {
  const std::string path = dir + "/" + name;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) {
      error = "--links: " + path + " exists and is not a symbolic link";
      return false;
    }
    ::unlink(path.c_str());
  }
  if (::symlink(target.c_str(), path.c_str()) != 0) {
    error = "--links: cannot link " + path + " -> " + target + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool make_links(const RealtimeOptions& options, const SimRig& rig, const std::string& gps,
                const std::string& imu, bool cameras, std::string& error) {
  if (!replace_link(options.links_dir, "gps", gps, error) ||
      !replace_link(options.links_dir, "imu", imu, error) ||
      !write_course_goal(rig.course(), "traverse-sim", options.links_dir + "/goal.toml", error))
    return false;
  for (std::size_t eye = 0; cameras && eye < kEyeCount; ++eye) {
    if (!write_stereo_calibration(rig.renderer().rig(), eye,
                                  options.links_dir + "/eye" + std::to_string(eye) + ".yml", error))
      return false;
  }
  return true;
}

// Non-blocking write of one whole buffer; what the reader has no room for is dropped, as a
// serial line drops bytes nobody reads. Returns false when something was dropped.
bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// The links a scheduled fault touches, run through this process (docs/faults.md): the rig's
// drive base talks to one end of a socketpair and each step moves frames between its other end
// and the client; the rig's GPS and IMU write into their own socketpairs and each step moves the
// bytes to the ptys. A link no fault touches is not relayed (it stays as without --fault).
// Fixed buffers: nothing here allocates after set-up.
class FaultLinks {
 public:
  explicit FaultLinks(const GeoFrame& frame) : gps_shift_(frame) {}
  ~FaultLinks() { close_fd(can_ours_); }
  FaultLinks(const FaultLinks&) = delete;
  FaultLinks& operator=(const FaultLinks&) = delete;

  // Start-up: the drive base's CAN end goes to a socketpair of ours.
  bool relay_can(SimRig& rig, std::string& error) {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds) != 0) {
      error = std::string("--fault: cannot create the CAN relay: ") + std::strerror(errno);
      return false;
    }
    const bool attached = rig.attach_can(fds[0], error);
    ::close(fds[0]);  // the drive base's descriptor now holds that end
    can_ours_ = fds[1];
    return attached;
  }
  bool can_relayed() const { return can_ours_ >= 0; }

  // Before the rig's step: the client's frames to the drive base, unless the bus is off.
  void can_to_base(int client, bool bus_off) {
    if (client < 0)
      return;
    for (int i = 0; i < kMaxFramesPerStep; ++i) {
      const ssize_t n = ::recv(client, frame_.data(), frame_.size(), MSG_DONTWAIT);
      if (n <= 0)
        return;
      if (bus_off || ::send(can_ours_, frame_.data(), static_cast<std::size_t>(n),
                            MSG_DONTWAIT | MSG_NOSIGNAL) != n)
        ++can_frames_dropped_;
    }
  }
  // After the rig's step: the drive base's frames to the client, unless it is silent or the bus
  // is off (then they are drained and dropped).
  void base_to_can(int client, bool silent) {
    for (int i = 0; i < kMaxFramesPerStep; ++i) {
      const ssize_t n = ::recv(can_ours_, frame_.data(), frame_.size(), MSG_DONTWAIT);
      if (n <= 0)
        return;
      if (client < 0 || silent ||
          ::send(client, frame_.data(), static_cast<std::size_t>(n), MSG_DONTWAIT | MSG_NOSIGNAL) !=
              n)
        ++can_frames_dropped_;
    }
  }
  // An error frame to the client, as SocketCAN delivers one (CAN_ERR_FLAG, 8 data bytes).
  static void send_error_frame(int client, canid_t error_class) {
    if (client < 0)
      return;
    can_frame frame{};
    frame.can_id = CAN_ERR_FLAG | error_class;
    frame.len = CAN_ERR_DLC;
    ::send(client, &frame, sizeof frame, MSG_DONTWAIT | MSG_NOSIGNAL);
  }

  // After the rig's step: GPS bytes to the pty, dropped or moved north while a fault says so.
  void gps(int from, int to, bool silent, bool jump) {
    for (;;) {
      const ssize_t n = ::read(from, bytes_.data(), bytes_.size());
      if (n <= 0)
        return;
      const auto size = static_cast<std::size_t>(n);
      if (silent) {
        serial_bytes_dropped_ += size;
        continue;
      }
      if (jump) {
        gps_shift_.set_offset(0.0, kGpsJumpNorthM);
        const std::size_t m = gps_shift_.feed(std::span<const char>(bytes_.data(), size), moved_);
        if (!write_all(to, moved_.data(), m))
          ++serial_overflows_;
        continue;
      }
      if (!write_all(to, bytes_.data(), size))
        ++serial_overflows_;
    }
  }
  // After the rig's step: IMU bytes to the pty, replaced by random bytes while garbled.
  void imu(int from, int to, bool garbage) {
    for (;;) {
      const ssize_t n = ::read(from, bytes_.data(), bytes_.size());
      if (n <= 0)
        return;
      const auto size = static_cast<std::size_t>(n);
      if (garbage) {
        for (std::size_t i = 0; i < size; ++i)
          bytes_[i] = static_cast<char>(next_random() >> 24);
        serial_bytes_garbled_ += size;
      }
      if (!write_all(to, bytes_.data(), size))
        ++serial_overflows_;
    }
  }

  std::uint64_t can_frames_dropped() const { return can_frames_dropped_; }
  std::uint64_t serial_bytes_dropped() const { return serial_bytes_dropped_; }
  std::uint64_t serial_bytes_garbled() const { return serial_bytes_garbled_; }
  std::uint64_t gps_sentences_moved() const { return gps_shift_.moved(); }

 private:
  static constexpr int kMaxFramesPerStep = 256;
  std::uint32_t next_random() {  // xorshift32: garbage needs no quality, only no allocation
    random_ ^= random_ << 13;
    random_ ^= random_ >> 17;
    random_ ^= random_ << 5;
    return random_;
  }

  int can_ours_ = -1;
  alignas(canfd_frame) std::array<char, sizeof(canfd_frame)> frame_{};
  std::array<char, 4096> bytes_{};
  std::array<char, 4096 + kNmeaShiftLine> moved_{};
  NmeaPositionShifter gps_shift_;
  std::uint32_t random_ = 0x2545F491u;
  std::uint64_t can_frames_dropped_ = 0;
  std::uint64_t serial_bytes_dropped_ = 0;
  std::uint64_t serial_bytes_garbled_ = 0;
  std::uint64_t serial_overflows_ = 0;
};

// What the vehicle did during one fault window, from the truth and the drive base (the
// summary's "faults" entries; docs/faults.md). Times are simulated seconds after the start.
struct FaultTrack {
  bool begun = false;
  bool ended = false;
  double speed_at_start_mps = 0.0;
  double commanded_zero_after_s = -1.0;    // both wheels commanded zero (or the base stopped them)
  double stopped_after_s = -1.0;           // the true speed under 0.02 m/s
  double distance_m = 0.0;                 // driven during the window
  double moving_again_after_end_s = -1.0;  // the true speed over 0.1 m/s again after the end
};

// Sleeps to an absolute deadline, so the schedule never drifts however long a step took.
void sleep_until(rcs::Nanos deadline) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / rcs::kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(deadline % rcs::kNanosPerSecond);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (g_stop.load())
      return;
  }
}

const char* bumper_name(const VehicleState& s) {
  if (s.bumper_front)
    return "front";
  if (s.bumper_left)
    return "left";
  if (s.bumper_right)
    return "right";
  return "none";
}

// Each step with --fault: a line when a window begins and when it ends, and in between what the
// drive base was commanded and what the vehicle did. Fixed buffers: nothing allocated.
void track_faults(std::ostream& out, const FaultSchedule& faults, rcs::Nanos now, rcs::Nanos step,
                  std::array<FaultTrack, kMaxFaultWindows>& tracks, const SimRig& rig) {
  const VehicleState& s = rig.truth();
  const SimDriveBase& base = rig.drive_base();
  const double speed = std::abs(s.speed_mps);
  const bool commanded_zero = !base.driving() || (std::abs(base.commanded_left()) <= 1e-3 &&
                                                  std::abs(base.commanded_right()) <= 1e-3);
  char line[320];
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultWindow& w = faults.window(i);
    FaultTrack& t = tracks[i];
    const std::string_view name = fault_name(w.kind);
    if (!t.begun && now >= w.start) {
      t.begun = true;
      t.speed_at_start_mps = speed;
      const int n = std::snprintf(line, sizeof line,
                                  "fault %.*s begins at t %.2f s (speed %.2f m/s, goal %.1f m)\n",
                                  static_cast<int>(name.size()), name.data(), rcs::to_seconds(now),
                                  speed, rig.distance_to_goal());
      out.write(line, n).flush();
    }
    if (t.begun && !t.ended) {
      if (now < w.end()) {
        const double since = rcs::to_seconds(now - w.start);
        if (commanded_zero && t.commanded_zero_after_s < 0.0)
          t.commanded_zero_after_s = since;
        if (speed < 0.02 && t.stopped_after_s < 0.0)
          t.stopped_after_s = since;
        t.distance_m += speed * rcs::to_seconds(step);
      } else {
        t.ended = true;
        const int n = std::snprintf(
            line, sizeof line,
            "fault %.*s ends at t %.2f s: wheels commanded zero after %.2f s, stopped after "
            "%.2f s (-1: not), %.2f m driven in it\n",
            static_cast<int>(name.size()), name.data(), rcs::to_seconds(now),
            t.commanded_zero_after_s, t.stopped_after_s, t.distance_m);
        out.write(line, n).flush();
      }
    }
    if (t.ended && t.moving_again_after_end_s < 0.0 && speed > 0.1)
      t.moving_again_after_end_s = rcs::to_seconds(now - w.end());
  }
}

// The summary's "faults" array (at exit; may allocate).
std::string faults_json(const FaultSchedule& faults,
                        const std::array<FaultTrack, kMaxFaultWindows>& tracks) {
  std::string json = "[";
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultWindow& w = faults.window(i);
    const FaultTrack& t = tracks[i];
    char entry[512];
    std::snprintf(entry, sizeof entry,
                  "%s{\"kind\":\"%s\",\"start_s\":%.2f,\"duration_s\":%.2f,\"begun\":%s,"
                  "\"ended\":%s,\"speed_at_start_mps\":%.3f,\"commanded_zero_after_s\":%.2f,"
                  "\"stopped_after_s\":%.2f,\"distance_in_fault_m\":%.2f,"
                  "\"moving_again_after_end_s\":%.2f}",
                  i == 0 ? "" : ",", std::string(fault_name(w.kind)).c_str(),
                  rcs::to_seconds(w.start), rcs::to_seconds(w.duration), t.begun ? "true" : "false",
                  t.ended ? "true" : "false", t.speed_at_start_mps, t.commanded_zero_after_s,
                  t.stopped_after_s, t.distance_m, t.moving_again_after_end_s);
    json += entry;
  }
  return json + "]";
}

// One line, printed from a fixed buffer: the loop allocates nothing.
void print_status(std::ostream& out, const SimRig& rig, rcs::Nanos now, bool client,
                  std::uint64_t clients, std::uint64_t overruns, const CameraServer& cameras) {
  const VehicleState& s = rig.truth();
  const SimDriveBase& base = rig.drive_base();
  char line[320];
  std::snprintf(line, sizeof line,
                "status t %.2f s  x %.2f y %.2f m  yaw %.1f deg  speed %.2f m/s  bumper %s "
                "(hits %u)  goal %.1f m  client %s (%llu)  cmds %u bad %u timeouts %u  "
                "overruns %llu  frames %llu skipped %llu\n",
                rcs::to_seconds(now), s.x, s.y, s.yaw * 180.0 / M_PI, s.speed_mps, bumper_name(s),
                s.bumper_hits, rig.distance_to_goal(), client ? "yes" : "no",
                static_cast<unsigned long long>(clients), base.commands_seen(), base.bad_commands(),
                base.command_timeouts(), static_cast<unsigned long long>(overruns),
                static_cast<unsigned long long>(cameras.published()),
                static_cast<unsigned long long>(cameras.skipped()));
  out << line << std::flush;
}

std::string default_config_dir() {
  std::error_code ec;  // an unreadable ./config falls back like a missing one
  if (std::filesystem::exists("config/vehicle.dbc", ec))
    return "config";
  return std::string(TRAVERSE_SOURCE_DIR) + "/config";
}

}  // namespace

bool parse_realtime_options(int argc, char** argv, RealtimeOptions& options, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      options.help = true;
      return true;
    }
    if (i + 1 >= argc) {
      error = arg.starts_with("--") ? arg + " needs a value" : "unexpected argument: " + arg;
      return false;
    }
    const char* value = argv[++i];
    double number = 0.0;
    if (arg == "--course") {
      options.course = value;
    } else if (arg == "--config") {
      options.config_dir = value;
    } else if (arg == "--can-socket") {
      options.can_socket = value;
    } else if (arg == "--camera-shm") {
      options.camera_shm = value;
      if (!rcs::ShmSegment::valid_name(drivers::camera::shm_eye_segment_name(value, 0))) {
        error = std::string(
                    "--camera-shm: not a shared-memory name prefix (one leading '/', no "
                    "other, at most 254 characters): ") +
                value;
        return false;
      }
    } else if (arg == "--camera-rate") {
      if (!parse_double(value, number) || number < 0.0 || number > 100.0) {
        error = std::string("--camera-rate: not a number in [0, 100]: ") + value;
        return false;
      }
      options.camera_rate_hz = number;
    } else if (arg == "--image-size") {
      if (!parse_size(value, options.image_width, options.image_height)) {
        error = std::string("--image-size: not WxH with each 16 to 4096: ") + value;
        return false;
      }
    } else if (arg == "--seconds") {
      if (!parse_double(value, number) || number < 0.0) {
        error = std::string("--seconds: not a number >= 0: ") + value;
        return false;
      }
      options.seconds = number;
    } else if (arg == "--speedup") {
      if (!parse_double(value, number) || number <= 0.0 || number > 1000.0) {
        error = std::string("--speedup: not a number in (0, 1000]: ") + value;
        return false;
      }
      options.speedup = number;
    } else if (arg == "--status") {
      if (!parse_double(value, number) || number < 0.0) {
        error = std::string("--status: not a number >= 0: ") + value;
        return false;
      }
      options.status_period_s = number;
    } else if (arg == "--links") {
      options.links_dir = value;
    } else if (arg == "--summary") {
      options.summary = value;
    } else if (arg == "--rt-priority") {
      if (!parse_double(value, number) || number < 1.0 || number > 99.0 ||
          number != std::floor(number)) {
        error = std::string("--rt-priority: not an integer in [1, 99]: ") + value;
        return false;
      }
      options.rt_priority = static_cast<int>(number);
    } else if (arg == "--fault") {
      if (!options.faults.add(value, error))
        return false;
    } else if (arg == "--seed") {
      if (!parse_double(value, number) || number < 0.0 || number > 4294967295.0 ||
          number != std::floor(number)) {
        error = std::string("--seed: not an unsigned integer: ") + value;
        return false;
      }
      options.seed = static_cast<std::uint32_t>(number);
    } else {
      error = "unknown option: " + arg;
      return false;
    }
  }
  if (options.course.empty()) {
    error = "--course is required";
    return false;
  }
  return true;
}

int run_realtime_sim(const RealtimeOptions& options, std::ostream& out, std::ostream& err) {
  SimRigOptions rig_options;
  rig_options.config_dir = options.config_dir.empty() ? default_config_dir() : options.config_dir;
  rig_options.course = options.course;
  rig_options.seed = options.seed;
  const bool cameras = options.camera_rate_hz > 0.0;
  rig_options.camera_rate_hz = 0.0;  // the camera server renders, on its own thread
  rig_options.image_width = cameras ? options.image_width : 64;  // off: the renderer still opens
  rig_options.image_height = cameras ? options.image_height : 48;
  const std::string course_path = resolve_course_path(rig_options.config_dir, options.course);
  const std::string can_socket =
      !options.links_dir.empty() && options.can_socket == RealtimeOptions{}.can_socket
          ? options.links_dir + "/can.sock"
          : options.can_socket;

  auto rig = std::make_unique<SimRig>();
  std::string error;
  if (!options.links_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.links_dir, ec);
    if (ec) {
      err << "traverse-sim: error: --links: cannot create " << options.links_dir << ": "
          << ec.message() << "\n";
      return 1;
    }
  }
  if (!rig->open(rig_options, error)) {
    err << "traverse-sim: error: " << error << "\n";
    return 1;
  }

  int gps = -1;
  int imu = -1;
  int listener = -1;
  int client = -1;
  std::string gps_path;
  std::string imu_path;
  auto camera_server = std::make_unique<CameraServer>();
  auto cleanup = [&] {
    camera_server.reset();  // stops rendering, marks the segments closed, removes their names
    if (client >= 0) {
      std::string ignored;
      rig->attach_can(-1, ignored);
    }
    close_fd(client);
    if (listener >= 0)
      ::unlink(can_socket.c_str());
    close_fd(listener);
    rig.reset();  // stops writing to the ptys before they close
    close_fd(gps);
    close_fd(imu);
  };
  if (!open_pty(gps, gps_path, error, "GPS") || !open_pty(imu, imu_path, error, "IMU") ||
      !listen_can(can_socket, listener, error) ||
      (cameras &&
       !camera_server->open(rig->renderer(), options.camera_shm, options.camera_rate_hz, error)) ||
      (!options.links_dir.empty() &&
       !make_links(options, *rig, gps_path, imu_path, cameras, error))) {
    err << "traverse-sim: error: " << error << "\n";
    cleanup();
    return 1;
  }
  // Only now, with the camera thread created (it keeps SCHED_OTHER): the physics loop first.
  if (options.rt_priority > 0) {
    sched_param param{};
    param.sched_priority = options.rt_priority;
    if (const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param); rc != 0)
      err << "traverse-sim: warning: --rt-priority " << options.rt_priority
          << ": SCHED_FIFO refused (" << std::strerror(rc) << "); running with normal priority\n";
  }
  // Faults: only the links a scheduled fault touches go through this process.
  const FaultSchedule& faults = options.faults;
  const FaultSet scheduled = faults.scheduled();
  const bool relay_serial = scheduled.has(FaultKind::kGpsSilence) ||
                            scheduled.has(FaultKind::kGpsJump) ||
                            scheduled.has(FaultKind::kImuGarbage);
  auto fault_links = std::make_unique<FaultLinks>(rig->geo_frame());
  if ((scheduled.has(FaultKind::kCanSilence) || scheduled.has(FaultKind::kCanBusOff)) &&
      !fault_links->relay_can(*rig, error)) {
    err << "traverse-sim: error: " << error << "\n";
    cleanup();
    return 1;
  }
  if (!relay_serial) {
    SimLinks ends;
    ends.gps_fd = gps;
    ends.imu_fd = imu;
    rig->use_external_links(ends);
  }
  std::array<FaultTrack, kMaxFaultWindows> tracks{};
  FaultSet active_faults;

  // A client that vanishes mid-send must not kill us; the signals only ask the loop to stop.
  std::signal(SIGPIPE, SIG_IGN);
  g_stop.store(false);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  out << "course " << rig->course().name << " (" << course_path << ")\n"
      << "gps " << gps_path << "\n"
      << "imu " << imu_path << "\n"
      << "can " << can_socket << "\n";
  if (!options.links_dir.empty())
    out << "links " << options.links_dir << " (gps, imu, can.sock, goal.toml"
        << (cameras ? ", eye0.yml, eye1.yml" : "") << ")\n";
  if (cameras) {
    for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
      const drivers::camera::ImageFormat& f = camera_server->format();
      out << "camera " << eye << " " << camera_server->segment(eye) << " " << f.width << "x"
          << f.height << " " << drivers::camera::to_string(f.format) << "\n";
    }
  } else {
    out << "cameras off\n";
  }
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultWindow& w = faults.window(i);
    out << "fault " << fault_name(w.kind) << " from t " << rcs::to_seconds(w.start) << " s for "
        << rcs::to_seconds(w.duration) << " s\n";
  }
  out << "running at " << options.speedup << "x real time, physics step "
      << rcs::to_seconds(rig_options.physics_step) * 1e3 << " ms\n"
      << std::flush;

  const rcs::Nanos step = rig_options.physics_step;
  const auto wall_step =
      static_cast<rcs::Nanos>(std::llround(static_cast<double>(step) / options.speedup));
  const auto end = options.seconds > 0.0
                       ? static_cast<rcs::Nanos>(std::llround(options.seconds * 1e9))
                       : std::numeric_limits<rcs::Nanos>::max();
  const auto status_period = static_cast<rcs::Nanos>(std::llround(options.status_period_s * 1e9));
  const rcs::Nanos start = rcs::steady_now();
  rcs::Nanos next_status = start + status_period;
  std::uint64_t clients = 0;
  std::uint64_t overruns = 0;
  std::int64_t k = 0;
  int exit_code = 0;
  bool reached_goal = false;
  rcs::Nanos goal_time = 0;
  const double start_distance = rig->distance_to_goal();
  // The goal counts as the lockstep runner counts it.
  const double goal_tolerance = goal_tolerance_m(rig->course());
  while (!g_stop.load()) {
    // The bus: one client at a time; a second is refused by closing it at once.
    for (;;) {
      const int fd = ::accept4(listener, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0)
        break;
      if (client >= 0) {
        ::close(fd);
        continue;
      }
      if (!fault_links->can_relayed() && !rig->attach_can(fd, error)) {
        err << "traverse-sim: error: " << error << "\n";
        ::close(fd);
        g_stop.store(true);
        exit_code = 1;
        break;
      }
      client = fd;
      ++clients;
      out << "can client connected\n" << std::flush;
    }
    if (client >= 0) {
      pollfd p{client, POLLIN | POLLRDHUP, 0};
      if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLRDHUP | POLLERR)) != 0) {
        if (!fault_links->can_relayed())
          rig->attach_can(-1, error);
        close_fd(client);
        out << "can client disconnected\n" << std::flush;
      }
    }

    const rcs::Nanos now = k * step;
    const FaultSet was_active = active_faults;
    active_faults = faults.active(now);
    if (active_faults.has(FaultKind::kCanBusOff) != was_active.has(FaultKind::kCanBusOff))
      FaultLinks::send_error_frame(
          client, active_faults.has(FaultKind::kCanBusOff) ? CAN_ERR_BUSOFF : CAN_ERR_RESTARTED);
    const bool bus_off = active_faults.has(FaultKind::kCanBusOff);
    if (fault_links->can_relayed())
      fault_links->can_to_base(client, bus_off);
    rig->step(now);
    if (fault_links->can_relayed())
      fault_links->base_to_can(client, bus_off || active_faults.has(FaultKind::kCanSilence));
    if (relay_serial) {
      fault_links->gps(rig->controller_links().gps_fd, gps,
                       active_faults.has(FaultKind::kGpsSilence),
                       active_faults.has(FaultKind::kGpsJump));
      fault_links->imu(rig->controller_links().imu_fd, imu,
                       active_faults.has(FaultKind::kImuGarbage));
    }
    camera_server->set_faults(active_faults.has(FaultKind::kCameraFrozenLeft),
                              active_faults.has(FaultKind::kCamerasLost));
    camera_server->step(now, rig->truth(), rcs::steady_now());
    if (!faults.empty())
      track_faults(out, faults, now, step, tracks, *rig);
    if (!reached_goal && rig->distance_to_goal() <= goal_tolerance) {
      reached_goal = true;
      goal_time = now;
      out << "goal reached at t " << rcs::to_seconds(now) << " s (truth)\n" << std::flush;
    }
    if (now >= end)
      break;

    const rcs::Nanos wall = rcs::steady_now();
    if (status_period > 0 && wall >= next_status) {
      print_status(out, *rig, now, client >= 0, clients, overruns, *camera_server);
      next_status += status_period;
      if (next_status <= wall)
        next_status = wall + status_period;
    }
    ++k;
    const rcs::Nanos deadline = start + k * wall_step;
    if (wall > deadline)
      ++overruns;  // late: the next steps run back to back until the schedule is met
    else
      sleep_until(deadline);
  }
  print_status(out, *rig, k * step, client >= 0, clients, overruns, *camera_server);
  out << (g_stop.load() ? "stopped by signal\n" : "done\n") << std::flush;
  if (!options.summary.empty()) {
    const SimDriveBase& base = rig->drive_base();
    char json[768];
    std::snprintf(
        json, sizeof json,
        "{\"course\":\"%s\",\"goal_tolerance_m\":%.2f,\"reached_goal\":%s,\"time_to_goal_s\":%.2f,"
        "\"sim_time_s\":%.2f,"
        "\"start_distance_to_goal_m\":%.2f,\"final_distance_to_goal_m\":%.2f,\"bumps\":%u,"
        "\"commands_seen\":%u,"
        "\"bad_commands\":%u,\"command_timeouts\":%u,\"can_clients\":%llu,"
        "\"overruns\":%llu,\"camera_frames\":%llu,\"camera_frames_skipped\":%llu,",
        rig->course().name.c_str(), goal_tolerance, reached_goal ? "true" : "false",
        rcs::to_seconds(goal_time), rcs::to_seconds(k * step), start_distance,
        rig->distance_to_goal(), rig->truth().bumper_hits, base.commands_seen(),
        base.bad_commands(), base.command_timeouts(), static_cast<unsigned long long>(clients),
        static_cast<unsigned long long>(overruns),
        static_cast<unsigned long long>(camera_server->published()),
        static_cast<unsigned long long>(camera_server->skipped()));
    char fault_counts[256];
    std::snprintf(fault_counts, sizeof fault_counts,
                  "\"camera_frames_withheld\":%llu,\"can_frames_dropped\":%llu,"
                  "\"serial_bytes_dropped\":%llu,\"serial_bytes_garbled\":%llu,"
                  "\"gps_sentences_moved\":%llu,\"faults\":",
                  static_cast<unsigned long long>(camera_server->withheld()),
                  static_cast<unsigned long long>(fault_links->can_frames_dropped()),
                  static_cast<unsigned long long>(fault_links->serial_bytes_dropped()),
                  static_cast<unsigned long long>(fault_links->serial_bytes_garbled()),
                  static_cast<unsigned long long>(fault_links->gps_sentences_moved()));
    const std::string text = std::string(json) + fault_counts + faults_json(faults, tracks) + "}\n";
    std::FILE* f = std::fopen(options.summary.c_str(), "w");
    if (f == nullptr || std::fputs(text.c_str(), f) < 0 || std::fclose(f) != 0) {
      err << "traverse-sim: error: " << options.summary
          << ": cannot write the summary: " << std::strerror(errno) << "\n";
      exit_code = 1;
    }
  }
  cleanup();
  return exit_code;
}

int realtime_sim_main(int argc, char** argv, std::ostream& out, std::ostream& err) {
  RealtimeOptions options;
  std::string error;
  if (!parse_realtime_options(argc, argv, options, error)) {
    err << "traverse-sim: " << error << "\n" << usage_text();
    return 2;
  }
  if (options.help) {
    out << usage_text();
    return 0;
  }
  return run_realtime_sim(options, out, err);
}

}  // namespace traverse::sim
