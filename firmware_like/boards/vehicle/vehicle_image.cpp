#include "firmware_like/boards/vehicle/vehicle_image.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string_view>

#include "drivers/camera/capture_thread.hpp"
#include "drivers/camera/recorded_source.hpp"
#include "drivers/camera/shm_source.hpp"
#include "drivers/camera/v4l2_stream_source.hpp"
#include "drivers/can/can_socket.hpp"
#include "drivers/serial/serial_relay.hpp"
#include "drivers/udp/bridge_link.hpp"
#include "firmware_like/boards/controller_board.hpp"
#include "firmware_like/boards/vehicle/fault_reports.hpp"
#include "firmware_like/boards/vehicle/vehicle_file.hpp"
#include "firmware_like/msg/command_verbs.hpp"
#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/msg/timing_messages.hpp"
#include "firmware_like/rcs/allocation_counter.hpp"
#include "firmware_like/rcs/counter_epoch.hpp"
#include "firmware_like/rcs/operator_key.hpp"
#include "firmware_like/rcs/saved_set.hpp"
#include "firmware_like/rcs/sd_notify.hpp"
#include "perception/rectify/map_rectify_stage.hpp"
#include "planning/bg2_supervisor/supervisor_node.hpp"
#include "planning/mission/goal_file.hpp"
#include "planning/mission/mission_supervisor.hpp"

namespace traverse::boards {
namespace {

using planning::supervisor::MissionState;

constexpr rcs::Nanos kTick = 100 * rcs::kNanosPerMilli;  // the main thread's loop
// The stop sequence's bounds: the supervisor runs at 1 Hz, WM2 saves in its next 5 Hz cycle,
// and the drive base ramps the wheels down at its own rate.
constexpr rcs::Nanos kStopMissionWait = 2 * rcs::kNanosPerSecond;
constexpr rcs::Nanos kStopSaveWait = 3 * rcs::kNanosPerSecond;
constexpr rcs::Nanos kStopWheelsWait = 3 * rcs::kNanosPerSecond;
constexpr double kStoppedSpeed_mps = 0.02;
constexpr rcs::Nanos kSaveFlushWait = 10 * rcs::kNanosPerSecond;  // the disk, not the cycles
// A drive-base status older than this means the CAN link is down.
constexpr rcs::Nanos kCanStale = 500 * rcs::kNanosPerMilli;
// An eye whose capture delivered no pair for this long is not "ok" on the progress line (the
// shared-memory source stays open while no pair comes; docs/faults.md "both cameras lost").
constexpr rcs::Nanos kEyeStale = 1 * rcs::kNanosPerSecond;

std::atomic<int> g_signals{0};

void on_stop_signal(int) {
  // The second signal: the operator wants out now, whatever the state.
  if (g_signals.fetch_add(1) >= 1)
    ::_exit(1);
}

// The restart marker's descriptor, for the fatal-signal handler (async-signal-safe writes only).
int g_marker_fd = -1;

void on_fatal_signal(int sig) {
  if (g_marker_fd >= 0) {
    const char* name = sig == SIGSEGV  ? "SIGSEGV"
                       : sig == SIGBUS ? "SIGBUS"
                       : sig == SIGFPE ? "SIGFPE"
                       : sig == SIGILL ? "SIGILL"
                                       : "SIGABRT";
    const char prefix[] = "ended by ";
    [[maybe_unused]] ssize_t w = ::write(g_marker_fd, prefix, sizeof prefix - 1);
    w = ::write(g_marker_fd, name, std::strlen(name));
    w = ::write(g_marker_fd, "\n", 1);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// Where the CAN link comes from when the comms node's socket reopens it (a plain function and a
// fixed buffer: the reopen runs inside BG0's cycle and must not allocate).
struct CanEndpoint {
  bool unix_socket = false;
  std::array<char, sizeof(sockaddr_un::sun_path)> path{};
};

int connect_unix_can(const char* path) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0)
    return -errno;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::size_t length = ::strnlen(path, sizeof address.sun_path - 1);
  std::memcpy(address.sun_path, path, length);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int e = errno;
    ::close(fd);
    return -e;
  }
  return fd;
}

int reopen_can(void* context) {
  const auto& endpoint = *static_cast<const CanEndpoint*>(context);
  return endpoint.unix_socket ? connect_unix_can(endpoint.path.data())
                              : drivers::can::open_can_raw(endpoint.path.data());
}

struct EyeDevices {
  std::unique_ptr<perception::MapRectifyStage> rectify;
  std::unique_ptr<drivers::camera::FrameSource> device;  // used by the capture thread only
  std::unique_ptr<drivers::camera::ThreadedFrameSource> capture;
};

// The devices, opened at start-up in the order the vehicle file lists them.
struct Devices {
  // What this board opened: a board of a split opens only its own nodes' devices (BG0's CAN,
  // POSE's GPS and IMU, each SP1's cameras).
  bool has_can = false;
  bool has_serial = false;
  CanEndpoint can;
  int can_fd = -1;
  drivers::serial::SerialRelay gps;
  drivers::serial::SerialRelay imu;
  std::array<EyeDevices, kEyes> eyes;
};

// One eye: its rectification from the calibration file (which also gives the image size and the
// rectified camera), then its frame source behind a capture thread (SP1's grab never waits),
// opened here so that a failure names the key. The thread reopens a lost source with backoff.
bool open_eye(const EyeDevice& e, const char* key, std::FILE* out, EyeDevices& d,
              EyeGeometry& geometry, std::string& error) {
  d.rectify = std::make_unique<perception::MapRectifyStage>();
  perception::rectify::CalibrationError calibration_error;
  if (!d.rectify->open(e.calibration, calibration_error)) {
    error = std::string(key) + ".calibration: " + calibration_error.to_string();
    return false;
  }
  geometry.width = d.rectify->width();
  geometry.height = d.rectify->height();
  geometry.camera = d.rectify->camera();
  geometry.mount = e.mount;
  const drivers::camera::ImageFormat format{geometry.width, geometry.height,
                                            drivers::camera::PixelFormat::kBgr8};
  switch (e.kind) {
    case CameraKind::kShm:
      d.device = std::make_unique<drivers::camera::ShmFrameSource>(
          drivers::camera::ShmSourceConfig{e.location, format});
      break;
    case CameraKind::kRecorded:
      d.device = std::make_unique<drivers::camera::RecordedSource>(
          drivers::camera::RecordedSourceConfig{e.location, format, false});
      break;
    case CameraKind::kV4l2: {
      drivers::camera::V4l2StreamConfig v4l2;
      v4l2.left_device = e.left;
      v4l2.right_device = e.right;
      v4l2.format = format;
      v4l2.fps = e.fps;
      d.device = std::make_unique<drivers::camera::V4l2StreamSource>(v4l2);
      break;
    }
    case CameraKind::kNone:
      return true;
  }
  drivers::camera::CaptureOptions capture;
  capture.format = format;
  capture.reopen_at_end = e.kind != CameraKind::kRecorded;  // a recording simply ends
  capture.report_fd = ::fileno(out);
  d.capture = std::make_unique<drivers::camera::ThreadedFrameSource>(
      std::string(key == std::string_view("camera.left") ? "sp1_left" : "sp1_right") + " camera",
      *d.device, capture);
  drivers::camera::OpenError open_error;
  if (!d.capture->open(open_error)) {
    error = std::string(key) + ".source: " + e.source + ": " + open_error.to_string();
    return false;
  }
  return true;
}

bool open_can(const VehicleFile& file, Devices& d, VehicleLinks& links, std::string& error);

bool runs_on(const BoardSpec* board, std::string_view node) {
  return board == nullptr ||
         std::find(board->nodes.begin(), board->nodes.end(), node) != board->nodes.end();
}

bool open_devices(const VehicleFile& file, const BoardSpec* board, Devices& d, VehicleLinks& links,
                  std::FILE* out, std::string& error) {
  if (runs_on(board, "comms") && !open_can(file, d, links, error))
    return false;
  if (runs_on(board, "pose")) {
    if (!d.gps.start("gps", file.gps.port, file.gps.baud, error) ||
        !d.imu.start("imu", file.imu.port, file.imu.baud, error)) {
      error = (error.starts_with("gps") ? "gps.port: " : "imu.port: ") + error;
      return false;
    }
    d.has_serial = true;
    links.gps_fd = d.gps.take_node_fd();
    links.imu_fd = d.imu.take_node_fd();
  }
  for (std::size_t eye = 0; eye < kEyes; ++eye) {
    const EyeDevice& e = file.eyes[eye];
    if (e.kind == CameraKind::kNone)
      continue;
    if (!runs_on(board, eye == 0 ? "sp1_left" : "sp1_right"))
      continue;
    if (!open_eye(e, eye == 0 ? "camera.left" : "camera.right", out, d.eyes[eye], links.eyes[eye],
                  error))
      return false;
    links.cameras[eye] = d.eyes[eye].capture.get();
    links.rectify[eye] = d.eyes[eye].rectify.get();
    // Live sources stamp CLOCK_MONOTONIC at exposure; a recording keeps the time it was taken.
    links.frames_on_executive_clock[eye] = e.kind != CameraKind::kRecorded;
  }
  links.cameras_open = true;
  return true;
}

bool open_can(const VehicleFile& file, Devices& d, VehicleLinks& links, std::string& error) {
  const bool unix_socket = file.can.starts_with("unix:");
  const std::string can_path = unix_socket ? file.can.substr(5) : file.can;
  d.can.unix_socket = unix_socket;
  if (can_path.size() >= d.can.path.size()) {
    error = "can.interface: " + can_path + ": longer than a socket path may be (" +
            std::to_string(d.can.path.size() - 1) + " characters)";
    return false;
  }
  std::memcpy(d.can.path.data(), can_path.data(), can_path.size());
  d.can_fd = reopen_can(&d.can);
  if (d.can_fd < 0) {
    error = "can.interface: " + can_path + ": " + std::strerror(-d.can_fd);
    return false;
  }
  links.can_fd = d.can_fd;
  d.has_can = true;
  return true;
}

// After an unclean end, WM2's last checkpoint (written during the run by the background saver)
// is newer than the map saved at the last goal: it becomes the map to start from, so a killed
// controller loses at most one checkpoint period of map memory. The route's checkpoint is the
// route as recorded so far, not a route to the goal, so the remembered route stays as it was.
void adopt_checkpoint(const std::string& file, std::FILE* out) {
  const std::string checkpoint = file + ".checkpoint";
  struct stat saved {
  }, taken{};
  if (::stat(checkpoint.c_str(), &taken) != 0)
    return;
  const bool newer = ::stat(file.c_str(), &saved) != 0 ||
                     taken.st_mtim.tv_sec > saved.st_mtim.tv_sec ||
                     (taken.st_mtim.tv_sec == saved.st_mtim.tv_sec &&
                      taken.st_mtim.tv_nsec > saved.st_mtim.tv_nsec);
  if (!newer)
    return;
  if (::rename(checkpoint.c_str(), file.c_str()) == 0) {
    std::fprintf(out, "restarted: map memory from the last checkpoint (%s)\n", checkpoint.c_str());
    // Adopted on purpose: the committed set now holds it (or the next start would restore the
    // map the checkpoint replaced).
    const std::string dir = file.substr(0, file.rfind('/'));
    if (std::string set_error;
        !rcs::accept_into_saved_set(dir, file.substr(file.rfind('/') + 1), set_error))
      std::fprintf(out, "restarted: warning: %s\n", set_error.c_str());
  } else
    std::fprintf(out, "restarted: cannot use the checkpoint %s: %s\n", checkpoint.c_str(),
                 std::strerror(errno));
}

// The restart marker (state_dir/vehicle.running): written once start-up has succeeded, present
// while the image runs, removed by a clean exit. Found at the next start, before anything is
// loaded, it says the last run did not stop cleanly (and how it ended, when a fatal signal could
// still say so), and WM2's checkpoint becomes the map memory the board then loads.
void report_unclean_end(const std::string& state_dir, std::FILE* out) {
  const std::string path = state_dir + "/vehicle.running";
  if (std::FILE* old = std::fopen(path.c_str(), "r"); old != nullptr) {
    char line[256];
    std::string text;
    while (std::fgets(line, sizeof line, old) != nullptr)
      text += line;
    std::fclose(old);
    while (!text.empty() && text.back() == '\n')
      text.pop_back();
    for (char& c : text)
      if (c == '\n')
        c = ';';
    std::fprintf(out,
                 "restarted: the last run did not stop cleanly (%s); coming back idle with what "
                 "it last saved in %s\n",
                 text.c_str(), state_dir.c_str());
    adopt_checkpoint(state_dir + "/wm2_memory.trvs", out);
  }
}

void write_marker(const std::string& state_dir) {
  const std::string path = state_dir + "/vehicle.running";
  g_marker_fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (g_marker_fd >= 0) {
    char line[128];
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    ::gmtime_r(&now, &utc);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
    const int n =
        std::snprintf(line, sizeof line, "pid %d started %s\n", static_cast<int>(::getpid()), when);
    [[maybe_unused]] ssize_t w = ::write(g_marker_fd, line, static_cast<std::size_t>(n));
  }
}

void remove_marker(const std::string& state_dir) {
  if (g_marker_fd >= 0)
    ::close(g_marker_fd);
  g_marker_fd = -1;
  ::unlink((state_dir + "/vehicle.running").c_str());
}

void install_signal_handlers() {
  struct sigaction stop {};
  stop.sa_handler = on_stop_signal;
  sigemptyset(&stop.sa_mask);
  ::sigaction(SIGINT, &stop, nullptr);
  ::sigaction(SIGTERM, &stop, nullptr);
  struct sigaction fatal {};
  fatal.sa_handler = on_fatal_signal;
  sigemptyset(&fatal.sa_mask);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT})
    ::sigaction(sig, &fatal, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a vanished peer is an error return, not death
}

// What the main thread watches, read only through channels and atomics (never a node's own
// members while the group threads run).
struct Watch {
  rcs::ChannelReader<rcs::NodeStatus> supervisor;
  rcs::ChannelReader<rcs::NodeStatus> wm2;
  rcs::ChannelReader<msg::VehicleStatus> vehicle;
  std::array<rcs::ChannelReader<rcs::NodeStatus>, std::size(kBoardNodeNames)> nodes;
  std::array<bool, std::size(kBoardNodeNames)> has_node{};
  rcs::NodeStatus supervisor_status;
  rcs::NodeStatus wm2_status;
  msg::VehicleStatus vehicle_status;
  std::array<rcs::NodeStatus, std::size(kBoardNodeNames)> node_status;
  bool vehicle_seen = false;
  rcs::ChannelWriter<msg::ExecutiveTiming> timing_out;
  msg::ExecutiveTiming timing;

  void poll() {
    supervisor.read(supervisor_status);
    wm2.read(wm2_status);
    if (vehicle.read(vehicle_status).is_new())
      vehicle_seen = true;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (has_node[i])
        nodes[i].read(node_status[i]);
  }
  MissionState mission() const { return static_cast<MissionState>(supervisor_status.module[0]); }
  float distance_to_goal_m() const {
    float d = -1.0f;
    std::memcpy(&d, supervisor_status.module + 4, sizeof d);
    return d;
  }
  float elapsed_s() const {
    float t = 0.0f;
    std::memcpy(&t, supervisor_status.module + 8, sizeof t);
    return t;
  }
  double speed_mps() const {
    return 0.5 * (vehicle_status.wheel_speed_left_mps + vehicle_status.wheel_speed_right_mps);
  }
  bool can_up(rcs::Nanos now) const {
    return vehicle_seen && vehicle_status.received_ns > 0 &&
           now - vehicle_status.received_ns <= kCanStale;
  }
  std::uint32_t deadline_misses() const {
    std::uint32_t n = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (has_node[i])
        n += node_status[i].deadline_misses;
    return n;
  }
};

bool bind_watch(ControllerBoard& board, Watch& w, std::string& error) {
  rcs::ChannelStore& store = board.store();
  if (!store.reader("supervisor.status", w.supervisor, &error) ||
      !store.reader("wm2.status", w.wm2, &error) ||
      !store.reader("vehicle.status", w.vehicle, &error))
    return false;
  if (!store.writer("executive.timing", w.timing_out, &error))
    return false;
  for (std::size_t i = 0; i < std::size(kBoardNodeNames); ++i) {
    const std::string name = std::string(kBoardNodeNames[i]) + ".status";
    if (store.spec(name) != nullptr && store.reader(name, w.nodes[i], &error))
      w.has_node[i] = true;
  }
  return true;
}

// When an eye's capture last delivered a pair (the main thread's own bookkeeping).
struct EyeFreshness {
  std::uint64_t published = 0;
  rcs::Nanos changed_at = 0;
};

const char* eye_state(const EyeDevices& eye, const EyeFreshness& fresh, bool frozen,
                      rcs::Nanos now) {
  if (!eye.capture)
    return "-";
  switch (eye.capture->stats().state) {
    case drivers::camera::CaptureState::kStreaming:
      if (frozen)
        return "FROZEN";
      return now - fresh.changed_at > kEyeStale ? "NO-PAIRS" : "ok";
    case drivers::camera::CaptureState::kLost:
      return "LOST";
    default:
      return drivers::camera::to_string(eye.capture->stats().state);
  }
}

// Pairs the controller never saw: overwritten before SP1 took them, or dropped by the source.
std::uint64_t frames_dropped(const Devices& d) {
  std::uint64_t n = 0;
  for (const EyeDevices& eye : d.eyes) {
    if (eye.capture) {
      const drivers::camera::CaptureStats s = eye.capture->stats();
      n += s.overwritten + s.source_errors;
    }
  }
  return n;
}

double us(rcs::Nanos ns) {
  return static_cast<double>(ns) / 1e3;
}

// The executive's figures into the preallocated message (the operator station reads them from
// `executive.timing`). Nothing allocated.
static_assert(rcs::Executive::kMaxGroups <= msg::kTimingGroups);
void publish_timing(const rcs::Executive& e, rcs::Nanos now, std::uint64_t allocations, Watch& w) {
  msg::ExecutiveTiming& t = w.timing;
  t.stamp_ns = now;
  t.allocations_after_start = allocations;
  t.deadline_misses = 0;
  t.group_count = static_cast<std::uint32_t>(e.group_count());
  t.node_count = 0;
  for (std::size_t g = 0; g < e.group_count(); ++g) {
    msg::GroupTiming& group = t.groups[g];
    std::snprintf(group.name, sizeof group.name, "%s", e.group_spec(g).name);
    const rcs::LatencyHistogram& h = e.lateness(g);
    group.wake_p50_ns = h.percentile(50);
    group.wake_p99_ns = h.percentile(99);
    group.wake_p999_ns = h.percentile(99.9);
    group.wake_max_ns = h.max();
    const rcs::Executive::GroupStats stats = e.group_stats(g);
    group.cycles = stats.cycles;
    group.slips = stats.slips;
    for (std::size_t i = 0; i < e.member_count(g) && t.node_count < msg::kTimingNodes; ++i) {
      msg::NodeTiming& node = t.nodes[t.node_count++];
      const rcs::Executive::MemberTiming& m = *e.member_timing(g, i);
      std::snprintf(node.name, sizeof node.name, "%s", e.member(g, i)->name());
      node.compute_p50_ns = m.compute.percentile(50);
      node.compute_p99_ns = m.compute.percentile(99);
      node.compute_max_ns = m.compute.max();
      node.deadline_misses = m.deadline_misses.load(std::memory_order_relaxed);
      node.group = static_cast<std::uint32_t>(g);
      t.deadline_misses += node.deadline_misses;
    }
  }
  w.timing_out.write(t);
}

// The progress line: fixed buffer, one fwrite, nothing allocated.
void print_progress(std::FILE* out, rcs::Nanos since_start, const Watch& w,
                    const rcs::Executive& executive, const Devices& d, rcs::Nanos now,
                    std::uint64_t allocations, const FaultReports& faults,
                    const std::array<EyeFreshness, kEyes>& eyes) {
  // The measured speed only while the drive base is heard from: a stale one would mislead.
  char speed[16] = "-";
  if (d.has_can && w.can_up(now))
    std::snprintf(speed, sizeof speed, "%.2f", w.speed_mps());
  char line[1024];
  int n = std::snprintf(line, sizeof line,
                        "t %.1f s  %s  goal %.1f m  speed %s m/s  can %s gps %s imu %s "
                        "eyes %s %s  misses %u  alloc %llu  wake p99.9",
                        rcs::to_seconds(since_start), planning::supervisor::to_string(w.mission()),
                        w.distance_to_goal_m(), speed,
                        !d.has_can      ? "-"
                        : w.can_up(now) ? "ok"
                                        : "LOST",
                        !d.has_serial       ? "-"
                        : d.gps.connected() ? "ok"
                                            : "LOST",
                        !d.has_serial        ? "-"
                        : !d.imu.connected() ? "LOST"
                        : faults.imu_bad()   ? "BAD"
                                             : "ok",
                        eye_state(d.eyes[0], eyes[0], faults.eye_frozen(0), now),
                        eye_state(d.eyes[1], eyes[1], faults.eye_frozen(1), now),
                        w.deadline_misses(), static_cast<unsigned long long>(allocations));
  for (std::size_t g = 0; g < executive.group_count() && n > 0 && n < 900; ++g)
    n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), " %s %.0f",
                       executive.group_spec(g).name, us(executive.lateness(g).percentile(99.9)));
  if (n > 0 && n < 1000)
    n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), " us\n");
  std::fwrite(line, 1, static_cast<std::size_t>(n > 0 ? n : 0), out);
  std::fflush(out);
}

// Every executive group and member: the exit table and the summary's figures.
struct Figures {
  std::uint32_t deadline_misses = 0;
  std::string groups_json;
  std::string nodes_json;
  std::string table;
};

Figures figures_of(const rcs::Executive& e) {
  Figures f;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %8s %8s %8s %8s %8s %7s\n", "group", "cycles", "p50_us",
                "p99_us", "p99.9_us", "max_us", "slips");
  f.table += line;
  for (std::size_t g = 0; g < e.group_count(); ++g) {
    const rcs::LatencyHistogram& h = e.lateness(g);
    const rcs::Executive::GroupStats s = e.group_stats(g);
    std::snprintf(line, sizeof line, "%-10s %8llu %8.0f %8.0f %8.0f %8.0f %7llu\n",
                  e.group_spec(g).name, static_cast<unsigned long long>(s.cycles),
                  us(h.percentile(50)), us(h.percentile(99)), us(h.percentile(99.9)), us(h.max()),
                  static_cast<unsigned long long>(s.slips));
    f.table += line;
    std::snprintf(line, sizeof line, "%s\"%s\":%.1f", f.groups_json.empty() ? "" : ",",
                  e.group_spec(g).name, us(h.percentile(99.9)));
    f.groups_json += line;
  }
  std::snprintf(line, sizeof line, "%-12s %8s %8s %8s %8s %7s\n", "node", "cycles", "p50_us",
                "p99_us", "max_us", "misses");
  f.table += line;
  for (std::size_t g = 0; g < e.group_count(); ++g) {
    for (std::size_t i = 0; i < e.member_count(g); ++i) {
      const rcs::Periodic& m = *e.member(g, i);
      const rcs::Executive::MemberTiming& t = *e.member_timing(g, i);
      const std::uint32_t misses = t.deadline_misses.load(std::memory_order_relaxed);
      f.deadline_misses += misses;
      std::snprintf(line, sizeof line, "%-12s %8llu %8.0f %8.0f %8.0f %7u\n", m.name(),
                    static_cast<unsigned long long>(t.compute.count()),
                    us(t.compute.percentile(50)), us(t.compute.percentile(99)), us(t.compute.max()),
                    misses);
      f.table += line;
      std::snprintf(line, sizeof line, "%s\"%s\":%.1f", f.nodes_json.empty() ? "" : ",", m.name(),
                    us(t.compute.max()));
      f.nodes_json += line;
    }
  }
  return f;
}

bool write_text(const std::string& path, const std::string& text, std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr || std::fwrite(text.data(), 1, text.size(), f) != text.size() ||
      std::fclose(f) != 0) {
    error = path + ": cannot write: " + std::strerror(errno);
    return false;
  }
  return true;
}

// Until every rate group has cycled once (at most a second: a group that never runs is then the
// progress line's business, not start-up's).
void wait_for_first_cycles(const rcs::Executive& executive, rcs::MonotonicClock& clock) {
  const rcs::Nanos give_up = clock.now() + rcs::kNanosPerSecond;
  for (;;) {
    bool all = true;
    for (std::size_t g = 0; g < executive.group_count(); ++g)
      all = all && executive.group_stats(g).cycles > 0;
    if (all || clock.now() >= give_up)
      return;
    clock.sleep_until(clock.now() + rcs::kNanosPerMilli);
  }
}

void sleep_until(rcs::MonotonicClock& clock, rcs::Nanos t) {
  clock.sleep_until(t);
}

// The recording's "traverse.run" Metadata record (docs/recording.md "The vehicle image's
// recordings"): what `traverse replay` rebuilds the controller from, as the lockstep runner
// writes it (config folder, rate groups, goal, learning switches, each eye's geometry), and
// what a real-time recording lacks for an exact replay: its log times are the recorder's own
// cycles, and which generation of each channel a node read in a cycle is not recorded.
void add_recording_metadata(const VehicleFile& file, const VehicleOptions& options,
                            const VehicleLinks& links, const LearningOptions& learning,
                            record::RecorderOptions& record) {
  std::string goal;
  if (std::FILE* f =
          options.goal_file.empty() ? nullptr : std::fopen(options.goal_file.c_str(), "r");
      f != nullptr) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), f)) > 0;)
      goal.append(buffer, n);
    std::fclose(f);
  }
  std::error_code ec;
  const auto absolute = [&](const std::string& path) {
    return path.empty() ? path : std::filesystem::absolute(path, ec).string();
  };
  const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  record.metadata = {{"recorder", "traverse-vehicle (real time)"},
                     {"vehicle", file.name},
                     {"vehicle_file", absolute(options.vehicle_file)},
                     {"board", options.board},
                     {"config_dir", absolute(file.config_dir)},
                     {"rate_groups", absolute(file.rate_groups)},
                     {"course", "vehicle"},
                     {"stereo", flag(learning.stereo)},
                     {"colour", flag(learning.colour)},
                     {"terrain", flag(learning.terrain)},
                     {"goal_toml", goal},
                     {"log_time", "the recorder's cycle (CLOCK_MONOTONIC), not the write"},
                     {"read_generations", "not recorded"}};
  for (std::size_t eye = 0; eye < kEyes; ++eye) {
    const EyeGeometry& g = links.eyes[eye];
    char text[512];
    std::snprintf(text, sizeof(text),
                  "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g", g.width,
                  g.height, g.camera.focal_px, g.camera.cx, g.camera.cy, g.camera.baseline_m,
                  g.mount.x_m, g.mount.y_m, g.mount.z_m, g.mount.roll_rad, g.mount.pitch_rad,
                  g.mount.yaw_rad);
    record.metadata.emplace_back("eye" + std::to_string(eye), text);
  }
}

}  // namespace

int run_vehicle(const VehicleOptions& options, std::FILE* out, std::FILE* err) {
  VehicleFile file;
  rcs::ConfigError config_error;
  if (!load_vehicle_file(options.vehicle_file, file, config_error)) {
    std::fprintf(err, "traverse-vehicle: %s\n", config_error.to_string().c_str());
    return 1;
  }
  // The goal is read again by the supervisor; read here first, a mistake in it is named before
  // any device is opened (a missing device would otherwise hide it).
  planning::supervisor::MissionGoal goal;
  if (!planning::supervisor::load_goal_file(options.goal_file, goal, config_error)) {
    std::fprintf(err, "traverse-vehicle: %s\n", config_error.to_string().c_str());
    return 1;
  }
  if (!options.state_dir.empty())
    file.state_dir = options.state_dir;
  std::error_code ec;
  std::filesystem::create_directories(file.state_dir, ec);
  if (ec) {
    std::fprintf(err, "traverse-vehicle: vehicle.state_dir: %s: cannot create: %s\n",
                 file.state_dir.c_str(), ec.message().c_str());
    return 1;
  }
  install_signal_handlers();
  report_unclean_end(file.state_dir, out);

  const BoardSpec* board_spec = nullptr;
  if (!options.board.empty()) {
    board_spec = find_board(file, options.board);
    if (board_spec == nullptr) {
      std::string names;
      for (const BoardSpec& b : file.boards)
        names += (names.empty() ? "" : ", ") + b.name;
      std::fprintf(err, "traverse-vehicle: --board %s: %s has %s\n", options.board.c_str(),
                   options.vehicle_file.c_str(),
                   names.empty() ? "no [[board]] split" : ("only the boards " + names).c_str());
      return 1;
    }
  }

  // The key first, before any device is opened: a missing or bad key is one line and exit 1.
  OperatorLinkOptions operator_link;
  // The operator link on the board with comms and the supervisor (the whole vehicle unsplit).
  if (file.operator_link.present && runs_on(board_spec, "comms") &&
      runs_on(board_spec, "supervisor")) {
    OperatorLinkOptions& link = operator_link;
    rcs::ConfigError key_error;
    if (!rcs::load_operator_key(file.operator_link.key_file, link.key, key_error)) {
      std::fprintf(err, "traverse-vehicle: operator key: %s\n", key_error.to_string().c_str());
      return 1;
    }
    link.enabled = true;
    link.listen = file.operator_link.listen;
    link.control_lease_s = file.operator_link.control_lease_s;
    link.stop_on_link_loss_s = file.operator_link.stop_on_link_loss_s;
    link.writable = file.operator_link.writable;
  }

  // A board of the split: the bridges' key and this board's counter epoch, also before any device.
  rcs::WireKey bridge_key{};
  std::uint32_t bridge_epoch = 0;
  if (board_spec != nullptr) {
    rcs::ConfigError key_error;
    if (!rcs::load_operator_key(file.bridge_key_file, bridge_key, key_error)) {
      std::fprintf(err, "traverse-vehicle: bridge key: %s\n", key_error.to_string().c_str());
      return 1;
    }
    timespec realtime{};
    ::clock_gettime(CLOCK_REALTIME, &realtime);
    rcs::CounterEpoch epoch;
    std::string epoch_error;
    if (!rcs::next_counter_epoch(file.state_dir + "/bridge_epoch.trvs", realtime.tv_sec, epoch,
                                 epoch_error)) {
      std::fprintf(err, "traverse-vehicle: bridge: %s\n", epoch_error.c_str());
      return 1;
    }
    if (!epoch.warning.empty())
      std::fprintf(err, "traverse-vehicle: warning: bridge: %s\n", epoch.warning.c_str());
    bridge_epoch = epoch.epoch;
  }

  auto devices = std::make_unique<Devices>();
  VehicleLinks links;
  std::string error;
  if (!open_devices(file, board_spec, *devices, links, out, error)) {
    std::fprintf(err, "traverse-vehicle: %s: %s\n", options.vehicle_file.c_str(), error.c_str());
    if (links.can_fd >= 0)
      ::close(links.can_fd);
    return 1;
  }

  ControllerOptions controller;
  controller.config_dir = file.config_dir;
  controller.rate_groups = file.rate_groups;
  controller.goal_file = options.goal_file;
  controller.learning.state_dir = file.state_dir;
  controller.share_channels = file.share_channels;
  controller.share_instance = share_instance_for(file, options.board);
  controller.operator_link = operator_link;
  controller.record = file.record;
  if (board_spec != nullptr && !controller.record.path.empty()) {
    std::string& path = controller.record.path;
    const bool mcap = path.size() > 5 && path.compare(path.size() - 5, 5, ".mcap") == 0;
    path = (mcap ? path.substr(0, path.size() - 5) : path) + "_" + board_spec->name + ".mcap";
  }
  if (!controller.record.path.empty())
    add_recording_metadata(file, options, links, controller.learning, controller.record);
  if (board_spec != nullptr) {
    controller.split.board = board_spec->name;
    controller.split.boards = file.boards;
    controller.split.bridge_key = bridge_key;
    controller.split.bridge_counter_epoch = bridge_epoch;
    for (std::size_t eye = 0; eye < kEyes; ++eye)
      controller.split.eyes_elsewhere[eye] =
          file.eyes[eye].kind != CameraKind::kNone &&
          !runs_on(board_spec, eye == 0 ? "sp1_left" : "sp1_right");
  }
  auto board = std::make_unique<ControllerBoard>();
  if (!board->init(controller, links, error)) {
    std::fprintf(err, "traverse-vehicle: %s\n", error.c_str());
    return 1;
  }
  // What start-up refused of what was learnt, at once; the rest (saves) at shut-down.
  const std::vector<std::string> start_warnings = board->learning_warnings();
  for (const std::string& w : start_warnings)
    std::fprintf(err, "traverse-vehicle: warning: %s\n", w.c_str());
  if (drivers::can::CanSocket* can = board->can_socket(); can != nullptr)
    can->set_reopen_hook(&reopen_can, &devices->can);
  auto watch = std::make_unique<Watch>();
  if (!bind_watch(*board, *watch, error)) {
    std::fprintf(err, "traverse-vehicle: %s\n", error.c_str());
    return 1;
  }
  write_marker(file.state_dir);

  rcs::SdNotifier notifier;
  const char* notify_problem = nullptr;
  if (!notifier.open(&notify_problem))
    std::fprintf(err, "traverse-vehicle: warning: %s\n", notify_problem);

  std::fprintf(out, "vehicle %s (%s)\ncan %s\ngps %s\nimu %s\nstate %s\n", file.name.c_str(),
               options.vehicle_file.c_str(), file.can.c_str(), file.gps.port.c_str(),
               file.imu.port.c_str(), file.state_dir.c_str());
  if (file.share_channels)
    std::fprintf(out, "shared memory: %zu channels as %sNAME%s%s (%zu bytes)\n",
                 board->store().channel_count(), std::string(rcs::kSharedChannelPrefix).c_str(),
                 controller.share_instance.empty() ? "" : ".", controller.share_instance.c_str(),
                 board->store().shm_bytes());
  if (controller.operator_link.enabled)
    std::fprintf(out, "operator link on udp %s, key id %u (%s)\n",
                 controller.operator_link.listen.c_str(), controller.operator_link.key.id,
                 file.operator_link.key_file.c_str());
  if (!controller.record.path.empty())
    std::fprintf(out, "recording into %s (docs/recording.md)\n", controller.record.path.c_str());
  if (const drivers::udp::BridgeLink* link = board->bridges(); link != nullptr)
    std::fprintf(out, "board %s at %s: %zu channels sent, %zu received over UDP\n",
                 board_spec->name.c_str(), board_spec->address.c_str(), link->senders(),
                 link->receivers());
  rcs::MonotonicClock clock;
  rcs::Executive::RealTimeOptions rt;
  rt.try_sched_fifo = file.sched_fifo;
  rt.try_mlockall = file.lock_memory;
  std::string warnings;
  if (!board->start_real_time(clock, rt, &warnings)) {
    std::fprintf(err, "traverse-vehicle: %s\n", warnings.c_str());
    remove_marker(file.state_dir);
    return 1;
  }
  if (!warnings.empty())
    std::fprintf(err, "traverse-vehicle: warning: %s\n", warnings.c_str());
  std::fprintf(out, "%s\n",
               options.start ? "started (--start)" : "idle: wheels held at zero until started");
  std::fflush(out);
  // The start command before the wait below, so that --start reaches the supervisor's first
  // cycle, as in lockstep. Writing a channel allocates nothing.
  if (options.start)
    board->command_start();
  // Everything above may allocate; from here the process must not (counted, printed). The count
  // starts once every rate group has run a cycle: a thread's first steps may have the C library
  // set up its thread-local storage (a calloc the sanitizer builds see, at a moment that depends
  // on scheduling). The nodes' first cycles allocate nothing either: the lockstep runner counts
  // from before them (`traverse run`, allocations_after_start).
  wait_for_first_cycles(board->executive(), clock);
  const std::uint64_t allocations_at_start = rcs::control_allocation_count();
  const rcs::Nanos started = clock.now();
  notifier.notify("READY=1");

  const rcs::Nanos status_period =
      static_cast<rcs::Nanos>(file.status_period_s * static_cast<double>(rcs::kNanosPerSecond));
  const rcs::Nanos end =
      options.seconds > 0.0
          ? started +
                static_cast<rcs::Nanos>(options.seconds * static_cast<double>(rcs::kNanosPerSecond))
          : 0;
  const rcs::Executive& executive = board->executive();
  std::array<std::uint64_t, rcs::Executive::kMaxGroups> cycles_at_ping{};
  rcs::Nanos next_ping = started;
  rcs::Nanos next_status = started + status_period;
  bool can_was_up = true, gps_was_up = true, imu_was_up = true;
  std::uint8_t degraded_was = 0;
  FaultReports fault_reports;
  std::array<EyeFreshness, kEyes> eye_freshness{};
  for (EyeFreshness& e : eye_freshness)
    e.changed_at = started;
  bool mission_seen_running = false;
  const char* stop_reason = "signal";
  std::uint64_t tick = 0;
  for (;;) {
    ++tick;
    sleep_until(clock, started + static_cast<rcs::Nanos>(tick) * kTick);
    const rcs::Nanos now = clock.now();
    watch->poll();
    const MissionState mission = watch->mission();
    mission_seen_running = mission_seen_running || mission == MissionState::kRunning;
    if (g_signals.load() > 0)
      break;
    if (end > 0 && now >= end) {
      stop_reason = "time limit (--seconds)";
      break;
    }
    if (options.until_done && mission_seen_running && planning::supervisor::is_final(mission)) {
      stop_reason = "mission ended";
      break;
    }
    // Devices: said once when lost and once when back.
    // A board without BG0 or POSE has no such device to lose.
    const bool can_up = !devices->has_can || watch->can_up(now) || now - started < 2 * kCanStale;
    const bool gps_up = !devices->has_serial || devices->gps.connected();
    const bool imu_up = !devices->has_serial || devices->imu.connected();
    if (can_up != can_was_up)
      std::fprintf(out,
                   can_up ? "can: back (%s)\n"
                          : "can: LOST (%s): no drive-base status; "
                            "reconnecting\n",
                   file.can.c_str());
    if (gps_up != gps_was_up)
      std::fprintf(out, gps_up ? "gps: back (%s)\n" : "gps: LOST (%s): reopening\n",
                   file.gps.port.c_str());
    if (imu_up != imu_was_up)
      std::fprintf(out, imu_up ? "imu: back (%s)\n" : "imu: LOST (%s): reopening\n",
                   file.imu.port.c_str());
    can_was_up = can_up;
    gps_was_up = gps_up;
    imu_was_up = imu_up;
    // The faults the nodes detect (bus-off, POSE refusing or resetting to GPS fixes, IMU frames
    // refused, a frozen eye), said when they begin and end (fault_reports.hpp).
    FaultReportInputs faults_in;
    faults_in.can_name = file.can.c_str();
    faults_in.has_vehicle = watch->vehicle_seen;
    faults_in.vehicle_fault_flags = watch->vehicle_status.fault_flags;
    const auto status_of = [&](std::string_view node) -> const std::uint8_t* {
      for (std::size_t i = 0; i < std::size(kBoardNodeNames); ++i)
        if (kBoardNodeNames[i] == node)
          return watch->has_node[i] ? watch->node_status[i].module : nullptr;
      return nullptr;
    };
    faults_in.pose_status = status_of("pose");
    faults_in.eye_status = {status_of("sp1_left"), status_of("sp1_right")};
    fault_reports.update(faults_in, out);
    for (std::size_t eye = 0; eye < kEyes; ++eye) {
      if (!devices->eyes[eye].capture)
        continue;
      // Pairs from the source, whether or not SP1 (executing only once started) took them.
      const std::uint64_t published = devices->eyes[eye].capture->stats().published;
      if (published != eye_freshness[eye].published) {
        eye_freshness[eye].published = published;
        eye_freshness[eye].changed_at = now;
      }
    }
    // The supervisor's degraded bits (supervisor.status byte 3), said when they change: GPS
    // stale (driving on the local pose), a module silent or degraded, and no fresh stereo pair
    // (BG1 slowing to a stop; docs/faults.md).
    const std::uint8_t degraded = watch->supervisor_status.module[3];
    if (degraded != degraded_was)
      std::fprintf(out, "supervisor: degraded:%s%s%s%s\n",
                   (degraded & planning::supervisor::kDegradedGps) != 0
                       ? " gps (no fresh fix: on the local pose)"
                       : "",
                   (degraded & planning::supervisor::kDegradedModule) != 0
                       ? " module (one silent or degraded)"
                       : "",
                   (degraded & planning::nodes::kDegradedPerception) != 0
                       ? " perception (no fresh stereo pair: slowing to a stop)"
                       : "",
                   degraded == 0 ? " none" : "");
    degraded_was = degraded;
    // The watchdog hears from us only while every rate group keeps cycling.
    if (notifier.watchdog_interval() > 0 && now >= next_ping) {
      bool all_cycling = true;
      for (std::size_t g = 0; g < executive.group_count(); ++g) {
        const std::uint64_t c = executive.group_stats(g).cycles;
        all_cycling = all_cycling && c > cycles_at_ping[g];
        cycles_at_ping[g] = c;
      }
      if (all_cycling)
        notifier.notify("WATCHDOG=1");
      next_ping = now + notifier.watchdog_interval() / 2;
    }
    if (now >= next_status) {
      const std::uint64_t allocated = rcs::control_allocation_count() - allocations_at_start;
      publish_timing(executive, now, allocated, *watch);
      print_progress(out, now - started, *watch, executive, *devices, now, allocated, fault_reports,
                     eye_freshness);
      next_status += status_period;
    }
  }
  const std::uint64_t allocations = rcs::control_allocation_count() - allocations_at_start;
  std::fprintf(out, "stopping: %s\n", stop_reason);
  std::fflush(out);
  notifier.notify("STOPPING=1");

  // Stop the vehicle and let the supervisor have WM2 save its map, then stop the threads.
  if (watch->mission() == MissionState::kRunning) {
    board->command_stop();
    const rcs::Nanos t0 = clock.now();
    while (watch->mission() == MissionState::kRunning && clock.now() - t0 < kStopMissionWait) {
      clock.sleep_until(clock.now() + kTick);
      watch->poll();
    }
    while (!(watch->wm2_status.echo_verb == msg::kSaveMap &&
             watch->wm2_status.state != rcs::NodeState::kExec) &&
           clock.now() - t0 < kStopSaveWait) {
      clock.sleep_until(clock.now() + kTick);
      watch->poll();
    }
  }
  const rcs::Nanos t1 = clock.now();
  while (watch->can_up(clock.now()) && std::abs(watch->speed_mps()) > kStoppedSpeed_mps &&
         clock.now() - t1 < kStopWheelsWait) {
    clock.sleep_until(clock.now() + kTick);
    watch->poll();
  }
  const MissionState final_state = watch->mission();
  const float elapsed = watch->elapsed_s();
  const float distance = watch->distance_to_goal_m();
  board->request_stop();
  board->join();
  if (const record::Recorder* recorder = board->finish_recording(); recorder != nullptr) {
    std::uint64_t recorded = 0, dropped = 0, missed = 0;
    for (const record::RecordedChannel& c : recorder->channels()) {
      recorded += c.recorded;
      dropped += c.dropped;
      missed += c.missed;
    }
    const std::vector<std::string> files = recorder->files();
    const std::string counts = recorder->write_counts_file();
    std::fprintf(out,
                 "recorded %llu messages into %zu file(s) ending %s (counts: %s); dropped %llu "
                 "(ring full), missed %llu (overwritten before read), write errors %llu\n",
                 static_cast<unsigned long long>(recorded), files.size(),
                 files.empty() ? "-" : files.back().c_str(), counts.empty() ? "-" : counts.c_str(),
                 static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(missed),
                 static_cast<unsigned long long>(recorder->write_errors()));
  }
  if (!board->flush_saves(kSaveFlushWait)) {
    std::fprintf(err, "traverse-vehicle: the map or route save did not finish in %.0f s\n",
                 rcs::to_seconds(kSaveFlushWait));
  }

  int exit_code = 0;
  if (!board->save_learned(error)) {
    std::fprintf(err, "traverse-vehicle: saving the learnt models failed: %s", error.c_str());
    exit_code = 1;
  }
  if (std::string commit_error; !board->commit_learned(commit_error))
    std::fprintf(err,
                 "traverse-vehicle: warning: %s (the learnt files are not committed as a set)\n",
                 commit_error.c_str());
  std::size_t learning_warnings = start_warnings.size();
  for (const std::string& w : board->learning_warnings()) {
    if (std::find(start_warnings.begin(), start_warnings.end(), w) != start_warnings.end())
      continue;
    std::fprintf(err, "traverse-vehicle: warning: %s\n", w.c_str());
    ++learning_warnings;
  }
  const Figures f = figures_of(board->executive());
  std::fprintf(out, "%s", f.table.c_str());
  const drivers::udp::BridgeLink* link = board->bridges();
  if (link != nullptr)
    std::fprintf(out, "%s", link->report().c_str());
  std::fprintf(out,
               "mission %s after %.1f s, %.1f m from the goal; deadline misses %u; allocations "
               "after start %llu; gps reopens %llu, imu reopens %llu\n",
               planning::supervisor::to_string(final_state), elapsed, distance, f.deadline_misses,
               static_cast<unsigned long long>(allocations),
               static_cast<unsigned long long>(devices->gps.reopens()),
               static_cast<unsigned long long>(devices->imu.reopens()));
  if (!options.summary.empty()) {
    char head[640];
    std::snprintf(head, sizeof head,
                  "{\"mission\":\"%s\",\"mission_time_s\":%.2f,\"distance_to_goal_m\":%.2f,"
                  "\"deadline_misses\":%u,\"allocations_after_start\":%llu,\"stop_reason\":\"%s\","
                  "\"gps_reopens\":%llu,\"imu_reopens\":%llu,\"camera_frames_dropped\":%llu,"
                  "\"learning_warnings\":%zu,",
                  planning::supervisor::to_string(final_state), elapsed, distance,
                  f.deadline_misses, static_cast<unsigned long long>(allocations), stop_reason,
                  static_cast<unsigned long long>(devices->gps.reopens()),
                  static_cast<unsigned long long>(devices->imu.reopens()),
                  static_cast<unsigned long long>(frames_dropped(*devices)), learning_warnings);
    std::string bridge_json;
    if (link != nullptr) {
      std::uint64_t lost = 0, wrong_peer = 0;
      for (std::size_t i = 0; i < link->receivers(); ++i) {
        lost += link->receiver(i).counters().lost;
        wrong_peer += link->receiver(i).counters().wrong_peer;
      }
      char text[200];
      std::snprintf(text, sizeof text,
                    "\"board\":\"%s\",\"bridge_refused\":%llu,\"bridge_wrong_peer\":%llu,"
                    "\"bridge_lost\":%llu,",
                    board_spec->name.c_str(), static_cast<unsigned long long>(link->refused()),
                    static_cast<unsigned long long>(wrong_peer),
                    static_cast<unsigned long long>(lost));
      bridge_json = text;
    }
    const std::string json = std::string(head) + bridge_json + "\"wakeup_p999_us\":{" +
                             f.groups_json + "},\"worst_cycle_us\":{" + f.nodes_json + "}}\n";
    if (!write_text(options.summary, json, error)) {
      std::fprintf(err, "traverse-vehicle: %s\n", error.c_str());
      exit_code = 1;
    }
  }
  remove_marker(file.state_dir);
  std::fflush(out);
  return exit_code;
}

}  // namespace traverse::boards
