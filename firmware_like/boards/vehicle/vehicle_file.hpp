// The vehicle file (config/vehicle/NAME.toml, docs/vehicle.md): which devices the vehicle image
// talks to and how it runs (DESIGN.md section 5, the vehicle boundary; paper section 2: the LAGR
// robot's CAN drive base, GPS, IMU and two stereo eyes). Read once at start-up; relative paths
// are taken from the file's own folder. Every key is documented in the shipped files.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware_like/boards/controller_board.hpp"
#include "firmware_like/rcs/config_file.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::boards {

enum class CameraKind : std::uint8_t { kNone, kV4l2, kShm, kRecorded };
const char* to_string(CameraKind kind);

// One stereo eye (a camera pair).
struct EyeDevice {
  CameraKind kind = CameraKind::kNone;
  std::string source;              // the key's text, for messages
  std::string left, right;         // v4l2: the two device paths
  std::string location;            // shm: the segment name; recorded: the folder
  std::string calibration;         // the pair's OpenCV calibration file (stereo_rectifier's keys)
  perception::MountingPose mount;  // the left camera on the vehicle
  int fps = 15;                    // v4l2: frames per second asked of the cameras
};

struct SerialDevice {
  std::string port;  // a tty (a udev name such as /dev/lagr-gps), or a link to one
  std::uint32_t baud = 115200;
};

// [operator] (docs/vehicle.md "The operator link"; docs/security.md): authenticated operator
// commands by UDP. Absent: the vehicle takes no operator commands.
struct OperatorLinkFile {
  bool present = false;
  std::string listen = "127.0.0.1:47200";  // a.b.c.d:port
  std::string key_file;                    // read by the vehicle image at start-up
  double control_lease_s = 10.0;
  double stop_on_link_loss_s = 0.0;   // 0: a lost link never stops the vehicle
  std::vector<std::string> writable;  // channels write_buffer may change (none by default)
};

struct VehicleFile {
  std::string path;  // as given
  std::string name;
  std::string config_dir;   // the controller's config folder (supervisor.toml, planner.toml...)
  std::string rate_groups;  // which node runs in which thread (rate_group_table.hpp)
  std::string state_dir;    // what it learns: map memory, route, colour and terrain models
  std::string can;          // "can0"-style SocketCAN interface, or "unix:PATH" (traverse-sim)
  SerialDevice gps;
  SerialDevice imu;
  std::array<EyeDevice, 2> eyes;  // [camera.left] and [camera.right]: the SP1 eyes
  bool sched_fifo = true;
  bool lock_memory = true;
  double status_period_s = 5.0;  // the progress line
  // The board split ([[board]] tables, docs/vehicle.md "The board split"): empty when the file
  // has none. Used only with --board NAME; without it one process runs every node.
  std::vector<BoardSpec> boards;
  // [bridge] key_file (docs/security.md "The channel bridge"): the split's pre-shared key, in the
  // operator key file's format; required when the file has a split, since every datagram between
  // boards is authenticated.
  std::string bridge_key_file;
  // [ocu] (docs/vehicle.md "Shared memory for the operator station"): every channel in shared
  // memory by rcs::share_channels, so traverse-ocu attaches read-only; `instance` ("" none) tells
  // two vehicle images on one machine apart. Off when the file has no [ocu] table.
  bool share_channels = false;
  std::string share_instance;
  OperatorLinkFile operator_link;
  // [record] (docs/recording.md): the channel recorder; record.path "" (no table) is off. With
  // --board NAME the files are PATH-stem_NAME.mcap, one recording per board.
  record::RecorderOptions record;
};

// The instance the vehicle image shares its channels under: the file's, with "-BOARD" appended
// (or BOARD alone) when it runs one board of the split, since each board process makes every
// channel of the placement. The operator station attaches with the same value.
std::string share_instance_for(const VehicleFile& file, const std::string& board);

// The board named `name` in the file's split, or null.
const BoardSpec* find_board(const VehicleFile& file, const std::string& name);

// Reads and checks `path`: unknown keys, a bad camera source, a baud the serial driver does not
// support, a missing calibration for a camera are refused with file:line; so are a split's
// mistakes: a board name or address given twice, an address that is not a.b.c.d:port, an unknown
// node, a node on two boards or on none.
bool load_vehicle_file(const std::string& path, VehicleFile& out, rcs::ConfigError& error);

}  // namespace traverse::boards
