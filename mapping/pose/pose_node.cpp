#include "mapping/pose/pose_node.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "firmware_like/msg/module_status_layouts.hpp"

namespace traverse::mapping {

PoseNode::PoseNode(const PoseNodeConfig& config)
    : Node("pose"),
      config_(config),
      local_(config.pose.local),
      global_(config.pose.global),
      history_msg_(std::make_unique<msg::PoseHistory>()) {
  local_.reset(Pose2d{});
}

void PoseNode::bind(rcs::ChannelReader<msg::VehicleStatus> status,
                    rcs::ChannelWriter<msg::LocalPose> local,
                    rcs::ChannelWriter<msg::GlobalPose> global) {
  status_in_ = status;
  local_out_ = local;
  global_out_ = global;
}

// Reads what the port holds now, in chunks, without waiting.
template <class Fn>
void PoseNode::drain(int fd, std::uint64_t& byte_count, Fn&& consume) {
  if (fd < 0)
    return;
  for (int i = 0; i < kPoseMaxReadsPerCycle; ++i) {
    const ssize_t n = ::read(fd, buffer_.data(), buffer_.size());
    if (n > 0) {
      byte_count += static_cast<std::uint64_t>(n);
      consume(std::span<const std::uint8_t>(buffer_.data(), static_cast<std::size_t>(n)));
      continue;
    }
    if (n == 0) {
      ++counters_.port_closed;
      return;
    }
    if (errno == EINTR)
      continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK)
      ++counters_.read_errors;
    return;
  }
}

// Wheel speeds from the encoder increments between two status messages over the time between
// their stamps (the counters wrap; the unsigned difference takes that in its stride).
void PoseNode::read_wheels(LocalPoseInput& in) {
  msg::VehicleStatus status;
  if (!status_in_.read(status).is_new())
    return;
  ++counters_.status_messages;
  if (have_status_) {
    const auto dl =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(status.encoder_left) -
                                  static_cast<std::uint32_t>(previous_status_.encoder_left));
    const auto dr =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(status.encoder_right) -
                                  static_cast<std::uint32_t>(previous_status_.encoder_right));
    const double dt = rcs::to_seconds(status.stamp_ns - previous_status_.stamp_ns);
    if (dt > 0.0 && dt <= config_.pose.local.max_dt_s) {
      wheel_speeds_from_ticks(dl, dr, dt, config_.pose.local.ticks_per_metre, in.left_mps,
                              in.right_mps);
      in.has_wheels = true;
    }
  }
  previous_status_ = status;
  have_status_ = true;
}

// IMU axes: x forward, y left, z up (gyro z counter-clockwise positive), as docs/imu-frame.md.
// Several frames in one cycle are averaged.
void PoseNode::read_imu(LocalPoseInput& in) {
  double gyro_y = 0.0, gyro_z = 0.0, accel_x = 0.0, accel_z = 0.0, mag_x = 0.0, mag_y = 0.0;
  int samples = 0, mag_samples = 0;
  drain(imu_fd_, counters_.bytes_imu, [&](std::span<const std::uint8_t> bytes) {
    std::span<const std::byte> rest = std::as_bytes(bytes);
    while (!rest.empty()) {
      drivers::imu::ImuSample sample;
      const drivers::imu::ImuFeedResult r = imu_.feed(rest, sample);
      rest = rest.subspan(r.consumed);
      if (r.frame) {
        gyro_y += sample.gyro_rad_s[1];
        gyro_z += sample.gyro_rad_s[2];
        accel_x += sample.accel_m_s2[0];
        accel_z += sample.accel_m_s2[2];
        ++samples;
        if (sample.has_magnetometer) {
          mag_x += sample.mag_ut[0];
          mag_y += sample.mag_ut[1];
          ++mag_samples;
        }
      } else if (r.consumed == 0) {
        break;
      }
    }
  });
  if (samples == 0)
    return;
  counters_.imu_samples += static_cast<std::uint64_t>(samples);
  in.has_gyro = true;
  in.yaw_rate_rad_s = gyro_z / samples;
  in.has_accel = true;
  in.accel_forward_mps2 = accel_x / samples;
  in.has_attitude = true;
  in.accel_up_mps2 = accel_z / samples;
  in.pitch_gyro_rad_s = gyro_y / samples;
  // Body x forward, y left: the field's northward part reads H sin(yaw) on x and H cos(yaw) on y.
  if (mag_samples > 0 && (mag_x != 0.0 || mag_y != 0.0)) {
    have_compass_ = true;
    compass_yaw_ = std::atan2(mag_x, mag_y);
  }
}

void PoseNode::read_gps() {
  drain(gps_fd_, counters_.bytes_gps, [&](std::span<const std::uint8_t> bytes) {
    nmea_.feed(
        bytes, [](drivers::gps::NmeaEvent, const drivers::gps::NmeaParser&) {},
        [&](const drivers::gps::GpsFix& f) {
          const bool no_fix = (f.has_quality && f.quality == 0) || (f.has_mode && f.mode < 2);
          if (!f.has_position || no_fix) {
            ++counters_.gps_no_position;
            return;
          }
          ++counters_.gps_fixes;
          GpsFix fix;
          fix.lat_deg = f.lat_deg;
          fix.lon_deg = f.lon_deg;
          // GST's one-sigma errors when sent; otherwise the configured sigma.
          fix.sigma_m = f.has_error ? std::fmax(f.lat_sigma_m, f.lon_sigma_m) : 0.0;
          fix.has_velocity = f.has_speed && f.has_course;
          fix.speed_mps = f.speed_mps;
          fix.course_deg = f.course_deg;
          pending_fix_ = fix;  // the newest of the cycle wins
          fix_pending_ = true;
        });
  });
}

// Every cycle from boot, not only once the mission runs: the pose must be current when the
// start comes (a POSE that first ran at a start one supervisor cycle late lagged the vehicle and
// made a 19 s smoke run time out), and the operator sees it while the vehicle waits.
void PoseNode::always(const rcs::CycleContext& context) {
  ++counters_.cycles;
  const double dt =
      started_ ? rcs::to_seconds(context.now - last_now_) : rcs::to_seconds(context.period);
  last_now_ = context.now;
  started_ = true;

  LocalPoseInput in;
  in.dt_s = dt;
  read_wheels(in);
  read_imu(in);
  read_gps();

  if (local_.step(in) == PoseInputError::kNone)
    local_valid_ = true;
  else
    ++counters_.local_input_errors;
  const LocalPose lp = local_.pose();
  if (global_.predict(lp.pose, dt) != PoseInputError::kNone)
    ++counters_.global_input_errors;
  if (fix_pending_) {
    fix_pending_ = false;
    last_fix_arrival_ns_ = context.now;
    have_fix_ = true;
    const GpsResult r = global_.update_gps(pending_fix_);
    switch (r.outcome) {
      case GpsOutcome::kAccepted:
      case GpsOutcome::kInitialising:
      case GpsOutcome::kReset:
        ++counters_.gps_accepted;
        counters_.gps_resets += r.outcome == GpsOutcome::kReset ? 1u : 0u;
        last_fix_used_ns_ = context.now;
        break;
      case GpsOutcome::kRejectedGate:
        ++counters_.gps_rejected_gate;
        break;
      case GpsOutcome::kBadFix:
        ++counters_.gps_bad;
        break;
    }
  }
  // Only used while the heading is still unknown (a position from GPS, the vehicle at rest).
  if (have_compass_ && global_.update_compass(compass_yaw_))
    ++counters_.compass_starts;
  publish(context);
}

rcs::NodeState PoseNode::execute(const rcs::CycleContext&) {
  return rcs::NodeState::kExec;
}

void PoseNode::publish(const rcs::CycleContext& context) {
  const LocalPose lp = local_.pose();
  msg::LocalPose& l = local_out_msg_;
  l.stamp_ns = context.now;
  l.sequence = ++sequence_;
  l.x_m = lp.pose.x;
  l.y_m = lp.pose.y;
  l.yaw_rad = lp.pose.yaw;
  l.speed_mps = lp.speed_mps;
  l.yaw_rate_rad_s = lp.yaw_rate_rad_s;
  l.pitch_rad = lp.pitch_rad;  // BG1's hill climb and slip tests need it (roll is not estimated)
  l.slip_ratio = lp.slip_ratio;
  l.sigma_xy_m = static_cast<float>(lp.sigma_xy_m);
  l.sigma_yaw_rad = static_cast<float>(lp.sigma_yaw_rad);
  l.slipping = lp.slipping ? 1 : 0;
  l.valid = local_valid_ ? 1 : 0;
  local_out_.write(l);
  if (l.valid != 0)
    publish_history();

  const GlobalPose gp = global_.pose();
  const FrameTransform& t = global_.local_to_global();
  msg::GlobalPose& g = global_out_msg_;
  g.stamp_ns = context.now;
  g.sequence = sequence_;
  g.easting_m = gp.pose.x;
  g.northing_m = gp.pose.y;
  g.yaw_rad = gp.pose.yaw;
  g.transform_x_m = t.x;
  g.transform_y_m = t.y;
  g.transform_yaw_rad = t.yaw;
  g.last_fix_ns = last_fix_used_ns_;
  g.sigma_xy_m = static_cast<float>(gp.sigma_xy_m);
  g.sigma_yaw_rad = static_cast<float>(gp.sigma_yaw_rad);
  g.fixes_used = gp.fixes_accepted;
  g.fixes_rejected = gp.fixes_rejected;
  g.utm_zone = static_cast<std::uint8_t>(gp.utm_zone);
  g.north = gp.north ? 1 : 0;
  // Valid once heading is known too: only then is the transform usable (WM2, the planner).
  g.valid = gp.state == GlobalState::kTracking ? 1 : 0;
  g.gps_ok =
      have_fix_ && rcs::to_seconds(context.now - last_fix_arrival_ns_) <= config_.gps_timeout_s ? 1
                                                                                                : 0;
  global_out_.write(g);
}

// Appends the newest pose and drops the oldest once full: 3 KiB moved at 50 Hz, so every written
// message is already in time order and a reader interpolates without unwrapping a ring.
void PoseNode::publish_history() {
  msg::PoseHistory& h = *history_msg_;
  if (h.count == msg::kPoseHistoryLength) {
    std::memmove(&h.samples[0], &h.samples[1], sizeof(msg::LocalPose) * (h.count - 1));
    --h.count;
  }
  h.samples[h.count++] = local_out_msg_;
  h.stamp_ns = local_out_msg_.stamp_ns;
  ++h.sequence;
  if (history_out_.valid())
    history_out_.write(h);
}

void PoseNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  namespace at = msg::pose_status;
  msg::put_status_u32(bytes, at::kGpsFixes, counters_.gps_fixes);
  msg::put_status_u32(bytes, at::kGpsAccepted, counters_.gps_accepted);
  msg::put_status_u32(bytes, at::kGpsRejectedGate, counters_.gps_rejected_gate);
  msg::put_status_u32(bytes, at::kNmeaRejected, nmea_.counters().rejected_total());
  msg::put_status_u32(bytes, at::kNmeaGarbageBytes, nmea_.counters().garbage_bytes);
  msg::put_status_u32(bytes, at::kImuFrames, imu_.frames());
  msg::put_status_u32(bytes, at::kImuRejected, imu_.rejected_total());
  msg::put_status_u32(bytes, at::kImuSkippedBytes, imu_.skipped_bytes());
  msg::put_status_u32(bytes, at::kLocalInputErrors, counters_.local_input_errors);
  msg::put_status_u32(bytes, at::kReadErrors, counters_.read_errors + counters_.port_closed);
  bytes[at::kGpsOk] = global_out_msg_.gps_ok;
  bytes[at::kSlipping] = local_out_msg_.slipping;
  msg::put_status_u32(bytes, at::kGpsResets, counters_.gps_resets);
}

}  // namespace traverse::mapping
