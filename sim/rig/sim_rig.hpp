// The whole simulated vehicle on a course (DESIGN.md section 8; paper section 3: the LAGR test
// courses): the course's world, the vehicle's dynamics, and every sensor speaking its real
// protocol on the simulator's end of a link: the drive base over CAN frames, the GPS as NMEA and
// the IMU as binary frames over byte streams, and both stereo eyes as frame sources. The links
// are socketpairs whose other ends the controller's drivers read exactly as they read a CAN
// socket or a serial port. One step() advances the world by the physics step; the caller (the
// lockstep runner, or the real-time `traverse-sim` process) owns time. Everything is sized in
// open(); step() allocates nothing. The rig knows only ground truth, never the controller's
// state.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "drivers/camera/frame.hpp"
#include "firmware_like/rcs/time.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/camera/sim_frame_source.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/course/course.hpp"
#include "sim/course/geo_frame.hpp"
#include "sim/sensors/drive_base_sim.hpp"
#include "sim/sensors/gps_sensor.hpp"
#include "sim/sensors/imu_sensor.hpp"
#include "sim/vehicle/vehicle_model.hpp"
#include "sim/world/world.hpp"

namespace traverse::drivers::vehicle {
class Dbc;
class SignalMap;
}  // namespace traverse::drivers::vehicle

namespace traverse::sim {

struct SimRigOptions {
  std::string config_dir =
      "config";           // vehicle.dbc, vehicle_signals.toml, comms.toml, sim_cameras.toml
  std::string course;     // a course file (config/courses/NAME.toml)
  int image_width = 256;  // 0: the size in sim_cameras.toml
  int image_height = 192;
  double camera_rate_hz = 5.0;  // pairs per second per eye (0: no cameras)
  std::uint32_t seed = 0;       // added to the sensors' noise seeds; the world keeps the course's
  rcs::Nanos physics_step = 10 * rcs::kNanosPerMilli;
  std::int64_t utc_start_ms = 1781611200000;  // 2026-06-16 12:00 UTC: a LAGR-like summer noon
};

// The controller's ends of the links (the rig owns and closes them).
struct SimLinks {
  int can_fd = -1;  // SOCK_SEQPACKET carrying struct can_frame, as a raw CAN socket does
  int gps_fd = -1;  // NMEA byte stream, as the GPS serial port
  int imu_fd = -1;  // IMU frame byte stream, as the IMU serial port
};

class SimRig {
 public:
  SimRig();
  ~SimRig();
  SimRig(const SimRig&) = delete;
  SimRig& operator=(const SimRig&) = delete;

  // Start-up: loads the course and the vehicle's config, builds the world, places the vehicle at
  // the start, creates the links and opens the renderer. `error` names the file and the line.
  bool open(const SimRigOptions& options, std::string& error);

  // The controller's link ends, for its drivers. When `external` is set the rig writes to those
  // fds instead of its own socketpairs (the real-time process's ptys and sockets); call before
  // the first step.
  const SimLinks& controller_links() const { return controller_; }
  void use_external_links(const SimLinks& sim_ends);

  // Puts `fd` (a connected SOCK_SEQPACKET carrying struct can_frame, e.g. a client of the
  // real-time process) in place of the drive base's end of the CAN link; the caller keeps `fd`
  // and closes it after detaching. -1 detaches: the drive base talks to its socketpair again,
  // where nobody sends commands, so its watchdog stops the wheels. The drive base keeps its fd
  // number (the new socket is dup3'd onto it), so it needs no change and lockstep is untouched.
  bool attach_can(int fd, std::string& error);

  // One physics step ending at `now` (multiples of options.physics_step from 0): the drive base
  // reads commands and answers, the vehicle moves, the GPS and IMU write what is due, and at the
  // camera rate both eyes are rendered for the controller's frame sources.
  void step(rcs::Nanos now);

  drivers::camera::FrameSource& frame_source(std::size_t eye) { return *sources_[eye]; }
  const drivers::camera::ImageFormat& image_format() const { return format_; }

  const Course& course() const { return course_; }
  const World& world() const { return *world_; }
  const VehicleParams& vehicle_params() const { return vehicle_params_; }
  const GeoFrame& geo_frame() const { return geo_; }
  const VehicleState& truth() const { return vehicle_.state(); }
  const SimDriveBase& drive_base() const { return *drive_base_; }
  const GpsSensor& gps() const { return gps_; }
  const StereoRenderer& renderer() const { return renderer_; }
  const SimRigOptions& options() const { return options_; }
  double distance_to_goal() const;
  bool at_goal() const { return distance_to_goal() <= course_.goal_radius_m; }

  // FNV-1a over every byte the rig sent on the GPS and IMU links, every rendered pixel and the
  // true vehicle state after each step: two runs with the same seed and the same commands give
  // the same value, bit for bit.
  std::uint64_t stream_hash() const { return hash_; }
  std::uint64_t gps_bytes() const { return gps_bytes_; }
  std::uint64_t imu_bytes() const { return imu_bytes_; }
  std::uint64_t link_write_failures() const { return write_failures_; }
  std::uint64_t pairs_rendered() const { return pairs_rendered_; }

 private:
  void write_stream(int fd, const void* data, std::size_t size, std::uint64_t& count);
  void render_eyes(rcs::Nanos now);
  void hash_bytes(const void* data, std::size_t size);

  SimRigOptions options_;
  Course course_;
  GeoFrame geo_;
  std::unique_ptr<World> world_;
  VehicleParams vehicle_params_;
  VehicleModel vehicle_;
  std::unique_ptr<drivers::vehicle::Dbc> dbc_;
  std::unique_ptr<drivers::vehicle::SignalMap> signals_;
  std::unique_ptr<SimDriveBase> drive_base_;
  GpsSensor gps_;
  ImuSensor imu_;
  CameraRig camera_rig_;
  StereoRenderer renderer_;
  drivers::camera::ImageFormat format_;
  drivers::camera::FrameRing rendered_;  // one pair per eye, rendered by step()
  std::array<drivers::camera::StereoFrame*, kEyeCount> rendered_pairs_{};
  SimCameraState camera_state_;
  std::array<std::unique_ptr<SimFrameSource>, kEyeCount> sources_;
  rcs::Nanos camera_period_ = 0;
  rcs::Nanos next_frame_ = 0;

  SimLinks controller_;  // the controller's ends
  SimLinks sim_;         // ours
  bool external_links_ = false;
  int can_spare_ = -1;  // keeps the socketpair's own end while a client is attached
  std::array<char, kGpsCycleBytes> gps_buffer_{};
  std::array<std::byte, 256> imu_buffer_{};
  rcs::Nanos last_step_ = -1;
  std::uint64_t hash_ = 1469598103934665603ull;
  std::uint64_t gps_bytes_ = 0;
  std::uint64_t imu_bytes_ = 0;
  std::uint64_t write_failures_ = 0;
  std::uint64_t pairs_rendered_ = 0;
};

// config/courses/NAME.toml under `config_dir`, or NAME itself when it names a file.
std::string resolve_course_path(const std::string& config_dir, const std::string& name);

}  // namespace traverse::sim
