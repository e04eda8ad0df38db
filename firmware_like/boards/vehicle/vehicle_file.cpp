#include "firmware_like/boards/vehicle/vehicle_file.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "drivers/serial/serial_port.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "firmware_like/rcs/channel_config.hpp"

namespace traverse::boards {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Relative to the vehicle file's folder, so a file works from any working directory.
std::string resolve(const std::string& file, const std::string& path) {
  if (path.empty() || path.front() == '/')
    return path;
  const std::size_t slash = file.find_last_of('/');
  return slash == std::string::npos ? path : file.substr(0, slash + 1) + path;
}

bool read_serial(const rcs::ConfigTable& root, const char* key, const std::string& file,
                 SerialDevice& out, rcs::ConfigError& error) {
  rcs::ConfigTable t;
  if (!root.required_table(key, t, error))
    return false;
  constexpr std::string_view kKeys[] = {"port", "baud"};
  if (!t.check_keys(kKeys, error) || !t.required_string("port", out.port, error) ||
      !t.optional_integer<std::uint32_t>("baud", 4800, 921600, out.baud, error))
    return false;
  unsigned speed = 0;
  if (!drivers::serial::baud_to_speed(out.baud, speed)) {
    error = t.error_at("baud",
                       "not a baud rate the serial driver supports (4800, 9600, 19200, "
                       "38400, 57600, 115200, 230400, 460800, 921600)");
    return false;
  }
  out.port = resolve(file, out.port);
  return true;
}

bool read_eye(const rcs::ConfigTable& cameras, const char* key, const std::string& file,
              EyeDevice& out, rcs::ConfigError& error) {
  if (!cameras.has(key))
    return true;  // no such eye: SP1 for it does not run
  rcs::ConfigTable t;
  if (!cameras.required_table(key, t, error))
    return false;
  constexpr std::string_view kKeys[] = {"source", "calibration", "fps",       "x_m",    "y_m",
                                        "z_m",    "roll_deg",    "pitch_deg", "yaw_deg"};
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  if (!t.check_keys(kKeys, error) || !t.required_string("source", out.source, error) ||
      !t.required_string("calibration", out.calibration, error) ||
      !t.optional_integer<int>("fps", 1, 120, out.fps, error) ||
      !t.required_number("x_m", -5.0, 5.0, out.mount.x_m, error) ||
      !t.required_number("y_m", -5.0, 5.0, out.mount.y_m, error) ||
      !t.required_number("z_m", 0.0, 5.0, out.mount.z_m, error) ||
      !t.optional_number("roll_deg", -180.0, 180.0, roll, error) ||
      !t.required_number("pitch_deg", -90.0, 90.0, pitch, error) ||
      !t.required_number("yaw_deg", -180.0, 180.0, yaw, error))
    return false;
  out.mount.roll_rad = roll * kDegToRad;
  out.mount.pitch_rad = pitch * kDegToRad;
  out.mount.yaw_rad = yaw * kDegToRad;
  out.calibration = resolve(file, out.calibration);
  const std::string_view s = out.source;
  if (s.starts_with("v4l2:")) {
    const std::string_view pair = s.substr(5);
    const std::size_t comma = pair.find(',');
    if (comma == std::string_view::npos || comma == 0 || comma + 1 == pair.size()) {
      error = t.error_at("source", "v4l2 needs both cameras: \"v4l2:/dev/LEFT,/dev/RIGHT\"");
      return false;
    }
    out.kind = CameraKind::kV4l2;
    out.left = std::string(pair.substr(0, comma));
    out.right = std::string(pair.substr(comma + 1));
  } else if (s.starts_with("shm:/") && s.size() > 5) {
    out.kind = CameraKind::kShm;
    out.location = std::string(s.substr(4));
  } else if (s.starts_with("recorded:") && s.size() > 9) {
    out.kind = CameraKind::kRecorded;
    out.location = resolve(file, std::string(s.substr(9)));
  } else {
    error = t.error_at("source",
                       "must be \"v4l2:/dev/LEFT,/dev/RIGHT\", \"shm:/NAME\" or \"recorded:DIR\"");
    return false;
  }
  return true;
}

// [[board]] tables: name, address, nodes. Every node of kBoardNodeNames on exactly one board.
bool read_boards(const rcs::ConfigTable& root, std::vector<BoardSpec>& out,
                 rcs::ConfigError& error) {
  std::vector<rcs::ConfigTable> tables;
  if (!root.table_array("board", tables, error))
    return false;
  constexpr std::string_view kKeys[] = {"name", "address", "nodes"};
  for (const rcs::ConfigTable& t : tables) {
    BoardSpec board;
    if (!t.check_keys(kKeys, error) || !t.required_string("name", board.name, error) ||
        !t.required_string("address", board.address, error) ||
        !t.string_array("nodes", true, board.nodes, error))
      return false;
    const bool name_ok =
        !board.name.empty() && board.name.size() <= 31 &&
        board.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") == std::string::npos;
    if (!name_ok) {
      error = t.error_at("name", "a board name is 1 to 31 of [a-z0-9_]");
      return false;
    }
    drivers::udp::UdpEndpoint endpoint;
    if (!drivers::udp::parse_endpoint(board.address, endpoint) || endpoint.port == 0) {
      error = t.error_at(
          "address", "must be \"a.b.c.d:port\" with port 1..65535 (got \"" + board.address + "\")");
      return false;
    }
    for (const BoardSpec& other : out) {
      if (other.name == board.name) {
        error = t.error_at("name", "board " + board.name + " is given twice");
        return false;
      }
      drivers::udp::UdpEndpoint other_endpoint;
      drivers::udp::parse_endpoint(other.address, other_endpoint);
      if (other_endpoint == endpoint) {
        error = t.error_at("address", board.address + " is board " + other.name + "'s too");
        return false;
      }
    }
    for (const std::string& node : board.nodes) {
      if (std::find(std::begin(kBoardNodeNames), std::end(kBoardNodeNames), node) ==
          std::end(kBoardNodeNames)) {
        error = t.error_at("nodes", "unknown node " + node +
                                        " (comms pose spc wm1 follower sp1_left sp1_right sp2 "
                                        "wm2 planner supervisor)");
        return false;
      }
      for (const BoardSpec& other : out) {
        if (std::find(other.nodes.begin(), other.nodes.end(), node) != other.nodes.end()) {
          error = t.error_at("nodes", "node " + node + " is on board " + other.name + " already");
          return false;
        }
      }
      if (std::count(board.nodes.begin(), board.nodes.end(), node) > 1) {
        error = t.error_at("nodes", "node " + node + " is listed twice");
        return false;
      }
    }
    out.push_back(std::move(board));
  }
  if (out.empty())
    return true;
  for (std::string_view node : kBoardNodeNames) {
    bool placed = false;
    for (const BoardSpec& board : out)
      placed =
          placed || std::find(board.nodes.begin(), board.nodes.end(), node) != board.nodes.end();
    if (!placed) {
      error = tables.back().error_at(
          "nodes", "node " + std::string(node) + " is on no board (every node runs somewhere)");
      return false;
    }
  }
  return true;
}

// [operator]: the key file is only named here (the vehicle image reads it at start-up).
bool read_operator(const rcs::ConfigTable& root, const std::string& file, OperatorLinkFile& out,
                   rcs::ConfigError& error) {
  if (!root.has("operator"))
    return true;
  rcs::ConfigTable t;
  constexpr std::string_view kKeys[] = {"listen", "key_file", "control_lease_s",
                                        "stop_on_link_loss_s", "writable"};
  if (!root.required_table("operator", t, error) || !t.check_keys(kKeys, error) ||
      !t.optional_string("listen", out.listen, error) ||
      !t.required_string("key_file", out.key_file, error) ||
      !t.optional_number("control_lease_s", 0.5, 3600.0, out.control_lease_s, error) ||
      !t.optional_number("stop_on_link_loss_s", 0.0, 3600.0, out.stop_on_link_loss_s, error) ||
      !t.string_array("writable", false, out.writable, error))
    return false;
  drivers::udp::UdpEndpoint endpoint;
  if (!drivers::udp::parse_endpoint(out.listen, endpoint)) {
    error = t.error_at("listen", "not a.b.c.d:port");
    return false;
  }
  if (out.key_file.empty()) {
    error = t.error_at("key_file", "empty: the key file's path (traverse-ocu keygen makes one)");
    return false;
  }
  out.key_file = resolve(file, out.key_file);
  out.present = true;
  return true;
}

// [bridge]: the board split's key file, named only (the vehicle image reads it with --board).
bool read_bridge(const rcs::ConfigTable& root, const std::string& file, VehicleFile& out,
                 rcs::ConfigError& error) {
  if (out.boards.empty() && !root.has("bridge"))
    return true;
  rcs::ConfigTable t;
  constexpr std::string_view kKeys[] = {"key_file"};
  // A split without one is refused: its datagrams must be authenticated (docs/security.md).
  if (!root.required_table("bridge", t, error) || !t.check_keys(kKeys, error) ||
      !t.required_string("key_file", out.bridge_key_file, error))
    return false;
  if (out.bridge_key_file.empty()) {
    error = t.error_at("key_file", "empty: the board split's key (traverse-ocu keygen makes one)");
    return false;
  }
  out.bridge_key_file = resolve(file, out.bridge_key_file);
  return true;
}

// [record]: sizes in MiB (ring, rotation, budget) and KiB (chunk), as an operator thinks of them.
bool read_record(const rcs::ConfigTable& root, const std::string& file,
                 record::RecorderOptions& out, rcs::ConfigError& error) {
  if (!root.has("record"))
    return true;
  rcs::ConfigTable t;
  constexpr std::string_view kKeys[] = {
      "path",       "channels", "compression",     "ring_mib",       "chunk_kib",
      "rotate_mib", "rotate_s", "disk_budget_mib", "image_period_s", "pair_period_s"};
  std::string compression = "zstd";
  double ring_mib = 64, chunk_kib = 1024, rotate_mib = 0, budget_mib = 0;
  if (!root.required_table("record", t, error) || !t.check_keys(kKeys, error) ||
      !t.required_string("path", out.path, error) ||
      !t.string_array("channels", false, out.channels, error) ||
      !t.optional_string("compression", compression, error) ||
      !t.optional_number("ring_mib", 1.0, 4096.0, ring_mib, error) ||
      !t.optional_number("chunk_kib", 4.0, 65536.0, chunk_kib, error) ||
      !t.optional_number("rotate_mib", 0.0, 1048576.0, rotate_mib, error) ||
      !t.optional_number("rotate_s", 0.0, 86400.0, out.rotate_s, error) ||
      !t.optional_number("disk_budget_mib", 0.0, 16777216.0, budget_mib, error) ||
      !t.optional_number("image_period_s", 0.0, 3600.0, out.image_period_s, error) ||
      !t.optional_number("pair_period_s", 0.0, 3600.0, out.pair_period_s, error))
    return false;
  if (out.path.empty()) {
    error = t.error_at("path", "empty: the recording's file (NAME.mcap)");
    return false;
  }
  if (compression == "zstd")
    out.compression = record::Compression::kZstd;
  else if (compression == "lz4")
    out.compression = record::Compression::kLz4;
  else if (compression == "none")
    out.compression = record::Compression::kNone;
  else {
    error = t.error_at("compression", "zstd, lz4 or none");
    return false;
  }
  out.path = resolve(file, out.path);
  constexpr double kMiB = 1024.0 * 1024.0;
  out.ring_bytes = static_cast<std::size_t>(ring_mib * kMiB);
  out.chunk_bytes = static_cast<std::size_t>(chunk_kib * 1024.0);
  out.rotate_bytes = static_cast<std::uint64_t>(rotate_mib * kMiB);
  out.disk_budget_bytes = static_cast<std::uint64_t>(budget_mib * kMiB);
  out.wait_for_room = false;  // real time: drop and count, never wait
  return true;
}

}  // namespace

const BoardSpec* find_board(const VehicleFile& file, const std::string& name) {
  for (const BoardSpec& board : file.boards)
    if (board.name == name)
      return &board;
  return nullptr;
}

const char* to_string(CameraKind kind) {
  switch (kind) {
    case CameraKind::kNone:
      return "none";
    case CameraKind::kV4l2:
      return "v4l2";
    case CameraKind::kShm:
      return "shm";
    case CameraKind::kRecorded:
      return "recorded";
  }
  return "?";
}

bool load_vehicle_file(const std::string& path, VehicleFile& out, rcs::ConfigError& error) {
  out = VehicleFile{};
  out.path = path;
  rcs::ConfigDocument doc;
  if (!doc.load_file(path, error))
    return false;
  const rcs::ConfigTable root = doc.root();
  constexpr std::string_view kRootKeys[] = {"vehicle",  "can",    "gps",   "imu",
                                            "camera",   "timing", "board", "ocu",
                                            "operator", "bridge", "record"};
  rcs::ConfigTable vehicle, can, timing, cameras;
  constexpr std::string_view kVehicleKeys[] = {"name", "config_dir", "rate_groups", "state_dir"};
  constexpr std::string_view kCanKeys[] = {"interface"};
  if (!root.check_keys(kRootKeys, error) || !root.required_table("vehicle", vehicle, error) ||
      !vehicle.check_keys(kVehicleKeys, error) ||
      !vehicle.required_string("name", out.name, error) ||
      !vehicle.required_string("config_dir", out.config_dir, error) ||
      !vehicle.required_string("rate_groups", out.rate_groups, error) ||
      !vehicle.required_string("state_dir", out.state_dir, error) ||
      !root.required_table("can", can, error) || !can.check_keys(kCanKeys, error) ||
      !can.required_string("interface", out.can, error) ||
      !read_serial(root, "gps", path, out.gps, error) ||
      !read_serial(root, "imu", path, out.imu, error))
    return false;
  out.config_dir = resolve(path, out.config_dir);
  out.rate_groups = resolve(path, out.rate_groups);
  out.state_dir = resolve(path, out.state_dir);
  if (out.can.starts_with("unix:")) {
    if (out.can.size() == 5) {
      error = can.error_at("interface", "unix: needs the socket's path");
      return false;
    }
    out.can = "unix:" + resolve(path, out.can.substr(5));
  } else if (out.can.empty() || out.can.size() > 15) {
    error = can.error_at("interface", "a SocketCAN interface name is 1 to 15 characters");
    return false;
  }
  if (root.has("camera")) {
    constexpr std::string_view kEyeKeys[] = {"left", "right"};
    if (!root.required_table("camera", cameras, error) || !cameras.check_keys(kEyeKeys, error) ||
        !read_eye(cameras, "left", path, out.eyes[0], error) ||
        !read_eye(cameras, "right", path, out.eyes[1], error))
      return false;
  }
  if (root.has("timing")) {
    constexpr std::string_view kTimingKeys[] = {"sched_fifo", "lock_memory", "status_period_s"};
    if (!root.required_table("timing", timing, error) || !timing.check_keys(kTimingKeys, error) ||
        !timing.optional_bool("sched_fifo", out.sched_fifo, error) ||
        !timing.optional_bool("lock_memory", out.lock_memory, error) ||
        !timing.optional_number("status_period_s", 0.5, 3600.0, out.status_period_s, error))
      return false;
  }
  if (root.has("ocu")) {
    constexpr std::string_view kOcuKeys[] = {"share_channels", "instance"};
    rcs::ConfigTable ocu;
    if (!root.required_table("ocu", ocu, error) || !ocu.check_keys(kOcuKeys, error) ||
        !ocu.optional_bool("share_channels", out.share_channels, error) ||
        !ocu.optional_string("instance", out.share_instance, error))
      return false;
    // At most 32, so that "-BOARD" (a board of the split) still fits rcs::share_channels' 64.
    if (!out.share_instance.empty() &&
        (out.share_instance.size() > 32 || !rcs::valid_share_instance(out.share_instance))) {
      error = ocu.error_at("instance", "an instance is \"\" or 1 to 32 of [A-Za-z0-9_-]");
      return false;
    }
  }
  return read_operator(root, path, out.operator_link, error) &&
         read_record(root, path, out.record, error) && read_boards(root, out.boards, error) &&
         read_bridge(root, path, out, error);
}

std::string share_instance_for(const VehicleFile& file, const std::string& board) {
  if (board.empty())
    return file.share_instance;
  return file.share_instance.empty() ? board : file.share_instance + "-" + board;
}

}  // namespace traverse::boards
