// The simulator's cameras as a frame source (DESIGN.md section 5: "A frame source is live (V4L2),
// recorded (a log or directory), or the simulator"; section 8: sensors through the real
// interfaces). In lockstep the simulation loop writes the vehicle pose and the sim time into a
// SimCameraState, then the controller's camera node grabs: each grab renders that pose's pair for
// one eye straight into the ring slot (or copies the pair the loop rendered), stamped with the sim
// time. Allocation-free after open().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/camera/frame_source.hpp"
#include "firmware_like/rcs/time.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/vehicle/vehicle_model.hpp"

namespace traverse::sim {

// Written by the simulation loop before the controller's cycle; read by every SimFrameSource.
// When the loop renders an eye itself (so that the render time counts against the simulator, not
// against the SP1 node's cycle), it points `rendered[eye]` at that pair: the source then copies it
// instead of rendering.
struct SimCameraState {
  VehiclePose pose;
  rcs::Nanos time = 0;
  std::array<const drivers::camera::StereoFrame*, kEyeCount> rendered{};

  void set(const VehicleState& state, rcs::Nanos t) {
    pose = VehiclePose{state.x, state.y, state.z, state.yaw, state.pitch, state.roll};
    time = t;
  }
};

class SimFrameSource final : public drivers::camera::FrameSource {
 public:
  // `renderer` (already open) and `state` must outlive the source; `eye` is 0 or 1.
  SimFrameSource(const StereoRenderer& renderer, const SimCameraState& state, std::size_t eye);

  // Checks the renderer is ready and the eye exists; takes nothing else.
  bool open(drivers::camera::OpenError& error) override;
  // kFrame with the pair at the state's pose and time; kNone when the time has not moved since
  // the last pair (nothing new in lockstep); kError (counted as dropped) for a slot of another
  // format or before open().
  drivers::camera::GrabResult grab(drivers::camera::StereoFrame& out) override;
  void close() override { open_ = false; }

  const drivers::camera::ImageFormat& format() const override { return format_; }
  const drivers::camera::FrameCounters& counters() const override { return counters_; }
  std::size_t eye() const { return eye_; }

 private:
  const StereoRenderer& renderer_;
  const SimCameraState& state_;
  std::size_t eye_;
  drivers::camera::ImageFormat format_;
  drivers::camera::FrameCounters counters_;
  bool open_ = false;
  bool delivered_ = false;
  rcs::Nanos last_time_ = 0;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::sim
