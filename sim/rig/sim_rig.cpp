#include "sim/rig/sim_rig.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_map.hpp"
#include "sim/vehicle/vehicle_params.hpp"
#include "sim/world/world_builder.hpp"

namespace traverse::sim {
namespace {

void close_fd(int& fd) {
  if (fd >= 0)
    ::close(fd);
  fd = -1;
}

// A socketpair of `type`, both ends non-blocking: ours writes, the controller's reads.
bool make_link(int type, int& ours, int& theirs, std::string& error, const char* what) {
  int fds[2];
  if (::socketpair(AF_UNIX, type | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds) != 0) {
    error = std::string("sim: cannot create the ") + what + " link: " + std::strerror(errno);
    return false;
  }
  ours = fds[0];
  theirs = fds[1];
  // Room for a few seconds of the stream, so a controller that falls behind loses nothing.
  const int bytes = 1 << 18;
  ::setsockopt(ours, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
  ::setsockopt(theirs, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  return true;
}

}  // namespace

std::string resolve_course_path(const std::string& config_dir, const std::string& name) {
  if (name.find('/') != std::string::npos || name.ends_with(".toml"))
    return name;
  return config_dir + "/courses/" + name + ".toml";
}

SimRig::SimRig() = default;

SimRig::~SimRig() {
  drive_base_.reset();  // closes its CAN end
  close_fd(can_spare_);
  close_fd(controller_.can_fd);
  close_fd(controller_.gps_fd);
  close_fd(controller_.imu_fd);
  if (!external_links_) {
    close_fd(sim_.gps_fd);
    close_fd(sim_.imu_fd);
  }
}

bool SimRig::open(const SimRigOptions& options, std::string& error) {
  options_ = options;
  rcs::ConfigError config_error;
  const std::string course_path = resolve_course_path(options.config_dir, options.course);
  if (!load_course(course_path, course_, config_error)) {
    error = config_error.to_string();
    return false;
  }
  geo_ = GeoFrame(course_.origin);
  world_ = std::make_unique<World>();
  build_world(course_.world, *world_);

  if (!load_vehicle_limits(options.config_dir + "/comms.toml", vehicle_params_, config_error)) {
    error = config_error.to_string();
    return false;
  }
  vehicle_.reset(vehicle_params_, *world_, course_.start_x, course_.start_y, course_.start_yaw_rad);

  dbc_ = std::make_unique<drivers::vehicle::Dbc>();
  signals_ = std::make_unique<drivers::vehicle::SignalMap>();
  if (!dbc_->load_file(options.config_dir + "/vehicle.dbc", config_error) ||
      !drivers::vehicle::load_signal_map(options.config_dir + "/vehicle_signals.toml", *dbc_,
                                         *signals_, config_error)) {
    error = config_error.to_string();
    return false;
  }
  int can_ours = -1;
  if (!make_link(SOCK_SEQPACKET, can_ours, controller_.can_fd, error, "CAN") ||
      !make_link(SOCK_STREAM, sim_.gps_fd, controller_.gps_fd, error, "GPS") ||
      !make_link(SOCK_STREAM, sim_.imu_fd, controller_.imu_fd, error, "IMU"))
    return false;
  sim_.can_fd = can_ours;
  drive_base_ = std::make_unique<SimDriveBase>();
  if (!drive_base_->configure(*dbc_, *signals_, DriveBaseParams{}, can_ours, vehicle_, *world_,
                              config_error)) {
    error = config_error.to_string();
    return false;
  }

  GpsSpec gps_spec = course_.gps;
  gps_spec.seed += options.seed;
  gps_.configure(gps_spec, geo_, options.utc_start_ms);
  ImuSpec imu_spec;
  imu_spec.seed += options.seed;
  imu_.configure(imu_spec);

  CameraRigConfig rig_config = default_camera_rig();
  const std::string rig_path = options.config_dir + "/sim_cameras.toml";
  std::error_code ec;  // not the throwing exists: a symlink loop would end the program
  const bool has_rig = std::filesystem::exists(rig_path, ec);
  if (ec) {
    error = rig_path + ": cannot check: " + ec.message();
    return false;
  }
  if (has_rig && !load_camera_rig(rig_path, rig_config, config_error)) {
    error = config_error.to_string();
    return false;
  }
  if (options.image_width > 0 && options.image_height > 0) {
    rig_config.width = options.image_width;
    rig_config.height = options.image_height;
  }
  camera_rig_ = CameraRig(rig_config);
  if (!renderer_.open(*world_, camera_rig_, error))
    return false;
  format_ = renderer_.format();
  if (!rendered_.allocate(format_, kEyeCount)) {
    error = "sim: cannot allocate the rendered frames";
    return false;
  }
  for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
    rendered_pairs_[eye] = &rendered_.slot(eye);
    camera_state_.rendered[eye] = rendered_pairs_[eye];
    sources_[eye] = std::make_unique<SimFrameSource>(renderer_, camera_state_, eye);
  }
  camera_period_ = options.camera_rate_hz > 0.0
                       ? static_cast<rcs::Nanos>(std::llround(1e9 / options.camera_rate_hz))
                       : 0;
  next_frame_ = 0;
  return true;
}

void SimRig::use_external_links(const SimLinks& sim_ends) {
  close_fd(sim_.gps_fd);
  close_fd(sim_.imu_fd);
  sim_.gps_fd = sim_ends.gps_fd;
  sim_.imu_fd = sim_ends.imu_fd;
  external_links_ = true;
}

bool SimRig::attach_can(int fd, std::string& error) {
  if (sim_.can_fd < 0) {
    error = "sim: attach_can before open";
    return false;
  }
  if (can_spare_ < 0) {
    can_spare_ = ::fcntl(sim_.can_fd, F_DUPFD_CLOEXEC, 0);
    if (can_spare_ < 0) {
      error = std::string("sim: cannot keep the CAN link's end: ") + std::strerror(errno);
      return false;
    }
  }
  const int source = fd >= 0 ? fd : can_spare_;
  if (::dup3(source, sim_.can_fd, O_CLOEXEC) < 0) {
    error = std::string("sim: cannot attach the CAN link: ") + std::strerror(errno);
    return false;
  }
  // The drive base drains with MSG_DONTWAIT and sends non-blocking: a slow client loses frames,
  // as on a real bus, and never stalls the physics.
  ::fcntl(sim_.can_fd, F_SETFL, ::fcntl(sim_.can_fd, F_GETFL) | O_NONBLOCK);
  return true;
}

double SimRig::distance_to_goal() const {
  const VehicleState& s = vehicle_.state();
  return std::hypot(course_.goal_x - s.x, course_.goal_y - s.y);
}

void SimRig::hash_bytes(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash_ ^= p[i];
    hash_ *= 1099511628211ull;
  }
}

void SimRig::write_stream(int fd, const void* data, std::size_t size, std::uint64_t& count) {
  hash_bytes(data, size);
  count += size;
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {  // the controller is not reading: a real serial line would drop these too
      ++write_failures_;
      return;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void SimRig::render_eyes(rcs::Nanos now) {
  const double t_s = static_cast<double>(now) * 1e-9;
  camera_state_.set(vehicle_.state(), now);
  for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
    drivers::camera::StereoFrame& pair = *rendered_pairs_[eye];
    renderer_.render_into(camera_state_.pose, t_s, eye, pair.left, pair.right, nullptr, nullptr);
    pair.timestamp = now;
    ++pairs_rendered_;
    for (int y = 0; y < pair.left.height; ++y)
      hash_bytes(pair.left.row(y), static_cast<std::size_t>(pair.left.width) * 3);
  }
}

void SimRig::step(rcs::Nanos now) {
  const double dt = last_step_ < 0 ? 0.0 : static_cast<double>(now - last_step_) * 1e-9;
  last_step_ = now;
  drive_base_->step(now);
  if (dt > 0.0)
    vehicle_.step(dt);
  const VehicleState& truth = vehicle_.state();
  const double t_s = static_cast<double>(now) * 1e-9;
  if (const std::size_t n = gps_.step(t_s, truth, gps_buffer_); n > 0)
    write_stream(sim_.gps_fd, gps_buffer_.data(), n, gps_bytes_);
  if (const std::size_t n = imu_.step(t_s, truth, imu_buffer_); n > 0)
    write_stream(sim_.imu_fd, imu_buffer_.data(), n, imu_bytes_);
  if (camera_period_ > 0 && now >= next_frame_) {
    render_eyes(now);
    next_frame_ += camera_period_;
  }
  hash_bytes(&truth.x, sizeof truth.x);
  hash_bytes(&truth.y, sizeof truth.y);
  hash_bytes(&truth.yaw, sizeof truth.yaw);
}

}  // namespace traverse::sim
