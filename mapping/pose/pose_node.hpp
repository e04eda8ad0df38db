// The POSE node (paper section 4; DESIGN.md sections 1, 5 and 6): at 50 Hz it reads the wheel
// encoders from VehicleStatus, the IMU's binary frames and the GPS receiver's NMEA sentences from
// two non-blocking file descriptors (serial ports on the vehicle; pipes or socketpairs in tests),
// runs the local pose estimator every cycle and the global one on every GPS fix, and publishes
// LocalPose and GlobalPose (with the local-to-global transform) every cycle, and, when bound, the
// PoseHistory of the last valid local poses (SP1 places each frame with the pose at its exposure
// time, docs/pose.md "Pose history"). Damaged bytes are
// counted and dropped by the parsers; a GPS silence longer than the timeout clears gps_ok and the
// global pose rides on odometry. Start-up may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "drivers/imu/imu_frame.hpp"
#include "drivers/serial/nmea.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "mapping/pose_estimation/global_pose_estimator.hpp"
#include "mapping/pose_estimation/local_pose_estimator.hpp"
#include "mapping/pose_estimation/pose_config.hpp"

namespace traverse::mapping {

// Bytes read per call and calls per port per cycle: 4 KiB per 20 ms is far above what a 115200
// baud port can deliver (230 bytes), so a normal cycle drains the port and a flood cannot hold it.
constexpr std::size_t kPoseReadChunk = 256;
constexpr int kPoseMaxReadsPerCycle = 16;

struct PoseNodeConfig {
  PoseConfig pose;
  // No GPS fix for this long: gps_ok = 0 (the global pose goes on from odometry).
  double gps_timeout_s = 2.0;
};

struct PoseNodeCounters {
  std::uint64_t cycles = 0;
  std::uint64_t status_messages = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t gps_fixes = 0;          // reporting cycles with a position
  std::uint64_t gps_no_position = 0;    // reporting cycles without one (receiver has no fix)
  std::uint64_t gps_accepted = 0;       // accepted or used to initialise / reset
  std::uint64_t gps_rejected_gate = 0;  // outliers
  std::uint64_t gps_resets = 0;  // of the accepted: resets to the fix after too many outliers
  std::uint64_t gps_bad = 0;     // not convertible to UTM
  std::uint64_t local_input_errors = 0;
  std::uint64_t global_input_errors = 0;
  std::uint64_t read_errors = 0;  // read() failed with something other than EAGAIN
  std::uint64_t port_closed = 0;  // read() returned end of file
  std::uint64_t bytes_imu = 0;
  std::uint64_t bytes_gps = 0;
  std::uint64_t compass_starts = 0;  // tracking started from the magnetometer heading
};

class PoseNode : public rcs::Node {
 public:
  explicit PoseNode(const PoseNodeConfig& config = {});

  // Start-up. The descriptors are the caller's (set O_NONBLOCK on them); -1 leaves a port unused.
  void bind(rcs::ChannelReader<msg::VehicleStatus> status, rcs::ChannelWriter<msg::LocalPose> local,
            rcs::ChannelWriter<msg::GlobalPose> global);
  // Optional: the history of the last msg::kPoseHistoryLength valid local poses, every cycle.
  void bind_history(rcs::ChannelWriter<msg::PoseHistory> history) { history_out_ = history; }
  void set_ports(int imu_fd, int gps_fd) {
    imu_fd_ = imu_fd;
    gps_fd_ = gps_fd;
  }
  // For receivers that send no date (no RMC or ZDA).
  void set_gps_date(int year, int month, int day) { nmea_.set_date(year, month, day); }

  const PoseNodeCounters& counters() const { return counters_; }
  const drivers::gps::NmeaCounters& nmea_counters() const { return nmea_.counters(); }
  const drivers::imu::ImuFrameParser& imu_parser() const { return imu_; }
  const msg::LocalPose& last_local() const { return local_out_msg_; }
  const msg::GlobalPose& last_global() const { return global_out_msg_; }
  const msg::PoseHistory& last_history() const { return *history_msg_; }

 protected:
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  template <class Fn>
  void drain(int fd, std::uint64_t& byte_count, Fn&& consume);
  void read_wheels(LocalPoseInput& in);
  void read_imu(LocalPoseInput& in);
  void read_gps();
  void publish(const rcs::CycleContext& context);
  void publish_history();

  PoseNodeConfig config_;
  LocalPoseEstimator local_;
  GlobalPoseEstimator global_;
  drivers::imu::ImuFrameParser imu_;
  drivers::gps::NmeaParser nmea_;
  rcs::ChannelReader<msg::VehicleStatus> status_in_;
  rcs::ChannelWriter<msg::LocalPose> local_out_;
  rcs::ChannelWriter<msg::GlobalPose> global_out_;
  rcs::ChannelWriter<msg::PoseHistory> history_out_;
  int imu_fd_ = -1;
  int gps_fd_ = -1;
  std::array<std::uint8_t, kPoseReadChunk> buffer_{};

  rcs::Nanos last_now_ = 0;
  bool started_ = false;
  bool have_status_ = false;
  msg::VehicleStatus previous_status_;
  bool local_valid_ = false;
  bool fix_pending_ = false;
  bool have_compass_ = false;
  double compass_yaw_ = 0.0;  // heading from the IMU magnetometer, counter-clockwise from east
  GpsFix pending_fix_;
  rcs::Nanos last_fix_arrival_ns_ = 0;  // any fix with a position (gps_ok)
  rcs::Nanos last_fix_used_ns_ = 0;     // a fix the filter used
  bool have_fix_ = false;
  std::uint64_t sequence_ = 0;
  msg::LocalPose local_out_msg_;
  msg::GlobalPose global_out_msg_;
  std::unique_ptr<msg::PoseHistory> history_msg_;  // 3 KiB, taken at start-up
  PoseNodeCounters counters_;
};

}  // namespace traverse::mapping
