// The real-time simulator's camera server (camera_server.hpp).
#include "sim/realtime/camera_server.hpp"

#include <cmath>

namespace traverse::sim {

bool CameraServer::open(const StereoRenderer& renderer, const std::string& prefix, double rate_hz,
                        std::string& error) {
  close();
  if (!renderer.ready()) {
    error = "cameras: the stereo renderer is not open";
    return false;
  }
  if (!(rate_hz > 0.0)) {
    error = "cameras: the camera rate must be above 0";
    return false;
  }
  format_ = renderer.format();
  for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
    if (!pairs_[eye].allocate(format_, 1)) {
      error = "cameras: cannot allocate the frames";
      return false;
    }
    const drivers::camera::ShmFrameWriterConfig config{
        drivers::camera::shm_eye_segment_name(prefix, eye), format_,
        drivers::camera::kShmFrameDefaultSlots};
    drivers::camera::OpenError open_error;
    if (!writers_[eye].open(config, open_error)) {
      error = "--camera-shm: " + open_error.to_string();
      for (auto& writer : writers_)
        writer.close();
      return false;
    }
  }
  renderer_ = &renderer;
  period_ = static_cast<rcs::Nanos>(std::llround(1e9 / rate_hz));
  next_due_ = 0;
  skipped_ = 0;
  published_.store(0);
  busy_.store(false);
  stop_.store(false);
  thread_ = std::thread([this] { render_loop(); });
  return true;
}

void CameraServer::step(rcs::Nanos now, const VehicleState& truth, rcs::Nanos stamp) {
  if (!thread_.joinable() || now < next_due_)
    return;
  // Due times stay on the 0, period, 2 period grid however late the step that reaches them.
  while (next_due_ <= now)
    next_due_ += period_;
  if (lost_) {
    ++withheld_;
    return;
  }
  if (busy_.load(std::memory_order_acquire)) {
    ++skipped_;
    return;
  }
  request_pose_ = VehiclePose{truth.x, truth.y, truth.z, truth.yaw, truth.pitch, truth.roll};
  request_time_ = now;
  request_stamp_ = stamp < 0 ? now : stamp;
  request_eye0_frozen_ = eye0_frozen_;
  busy_.store(true, std::memory_order_release);
  wake_.release();
}

void CameraServer::render_loop() {
  for (;;) {
    wake_.acquire();
    if (stop_.load(std::memory_order_acquire))
      return;
    const VehiclePose pose = request_pose_;
    const rcs::Nanos time = request_time_;
    const rcs::Nanos stamp = request_stamp_;
    const bool eye0_frozen = request_eye0_frozen_;
    const double t_s = static_cast<double>(time) * 1e-9;
    for (std::size_t eye = 0; eye < kEyeCount; ++eye) {
      drivers::camera::StereoFrame& pair = pairs_[eye].slot(0);
      // A frozen eye sends the pixels it last rendered again, stamped as new.
      if (!(eye == 0 && eye0_frozen))
        renderer_->render_into(pose, t_s, eye, pair.left, pair.right, nullptr, nullptr);
      pair.timestamp = stamp;
      writers_[eye].publish(pair);
    }
    published_.fetch_add(1, std::memory_order_release);
    busy_.store(false, std::memory_order_release);
  }
}

void CameraServer::close() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    wake_.release();
    thread_.join();
  }
  for (auto& writer : writers_)
    writer.close();
  renderer_ = nullptr;
}

}  // namespace traverse::sim
