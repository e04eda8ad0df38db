// The real-time simulator's cameras (DESIGN.md sections 5 and 8; docs/simulator.md "Real time:
// traverse-sim"): both stereo eyes rendered at the camera rate of simulated time and published
// in POSIX shared memory (drivers/camera's ShmFrameWriter, segments PREFIX0 and PREFIX1), where
// a controller in another process grabs them with ShmFrameSource as it grabs V4L2 or recorded
// frames. Each pair carries the sim time of the pose it was rendered at.
//
// Rendering takes far longer than a 10 ms physics step (about 0.2 s an image at 256x192 in the
// debug build), so it runs on a thread of its own: the physics loop only hands it the vehicle
// pose when a pair is due and never waits; a pair that falls due while the renderer is still busy
// is skipped and counted, as a real camera drops frames when its consumer is late. The renderer
// keeps per-frame scratch, so nothing else may render with it meanwhile (the rig is opened with
// a camera rate of 0 and never does). open() allocates; step() and the render loop do not.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <semaphore>
#include <string>
#include <thread>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/shm_frame_writer.hpp"
#include "firmware_like/rcs/time.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/vehicle/vehicle_model.hpp"

namespace traverse::sim {

class CameraServer {
 public:
  CameraServer() = default;
  ~CameraServer() { close(); }
  CameraServer(const CameraServer&) = delete;
  CameraServer& operator=(const CameraServer&) = delete;

  // Start-up: creates both eyes' segments (`prefix` + eye) for the renderer's format and starts
  // the render thread. `renderer` (open) must outlive the server. `error` names the segment.
  bool open(const StereoRenderer& renderer, const std::string& prefix, double rate_hz,
            std::string& error);
  // Physics loop, after the step ending at `now` (multiples of the step from 0): when a pair is
  // due (at 0, 1/rate, 2/rate, ...), hands `truth`'s pose and `now` to the render thread, or
  // counts the pair as skipped when it is still rendering the last one. Never waits or allocates.
  // `stamp` is the pair's exposure time as the controller's clock reads it (traverse-sim passes
  // CLOCK_MONOTONIC at the step, so SP1 finds the pose of that moment); -1: `now`.
  void step(rcs::Nanos now, const VehicleState& truth, rcs::Nanos stamp = -1);
  // traverse-sim's camera faults (docs/faults.md), for the pairs handed over from now on:
  // `eye0_frozen` republishes eye 0's last pair with fresh stamps instead of rendering it (a
  // camera whose image stopped changing); `lost` publishes nothing on either eye (counted in
  // withheld()). Physics thread only.
  void set_faults(bool eye0_frozen, bool lost) {
    eye0_frozen_ = eye0_frozen;
    lost_ = lost;
  }
  // Stops the render thread (after the pair in progress), marks the segments closed and removes
  // their names.
  void close();

  bool is_open() const { return thread_.joinable(); }
  // Pairs published per eye, and pairs skipped because the renderer was busy (any thread).
  std::uint64_t published() const { return published_.load(std::memory_order_acquire); }
  std::uint64_t skipped() const { return skipped_; }
  std::uint64_t withheld() const { return withheld_; }  // due while cameras-lost was active
  bool idle() const { return !busy_.load(std::memory_order_acquire); }
  const std::string& segment(std::size_t eye) const { return writers_[eye].name(); }
  const drivers::camera::ImageFormat& format() const { return format_; }

 private:
  void render_loop();

  const StereoRenderer* renderer_ = nullptr;
  drivers::camera::ImageFormat format_;
  std::array<drivers::camera::FrameRing, kEyeCount> pairs_;  // render targets, one pair each
  std::array<drivers::camera::ShmFrameWriter, kEyeCount> writers_;
  rcs::Nanos period_ = 0;
  rcs::Nanos next_due_ = 0;
  std::uint64_t skipped_ = 0;   // physics thread only
  std::uint64_t withheld_ = 0;  // physics thread only
  bool eye0_frozen_ = false;    // physics thread only
  bool lost_ = false;           // physics thread only

  // The hand-over: the physics thread writes the request only while the renderer is idle, then
  // sets busy and wakes it; the renderer clears busy when both eyes are published.
  VehiclePose request_pose_;
  rcs::Nanos request_stamp_ = 0;
  rcs::Nanos request_time_ = 0;
  bool request_eye0_frozen_ = false;
  std::atomic<bool> busy_{false};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> published_{0};
  std::counting_semaphore<2> wake_{0};  // a request, and close()'s stop on top of it
  std::thread thread_;
};

}  // namespace traverse::sim
