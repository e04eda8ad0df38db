#include "sim/camera/sim_frame_source.hpp"

namespace traverse::sim {
namespace {

bool copy_image(const drivers::camera::Image& from, drivers::camera::Image& to) {
  return drivers::camera::copy_into(from.data, from.stride, from.width, from.height, from.format,
                                    to);
}

}  // namespace

using drivers::camera::GrabError;
using drivers::camera::GrabResult;
using drivers::camera::GrabStatus;

SimFrameSource::SimFrameSource(const StereoRenderer& renderer, const SimCameraState& state,
                               std::size_t eye)
    : renderer_(renderer), state_(state), eye_(eye) {}

bool SimFrameSource::open(drivers::camera::OpenError& error) {
  open_ = false;
  if (!renderer_.ready()) {
    error = {"sim camera", 0, "the stereo renderer is not open"};
    return false;
  }
  if (eye_ >= kEyeCount) {
    error = {"sim camera", 0, "eye " + std::to_string(eye_) + " does not exist (0 or 1)"};
    return false;
  }
  format_ = renderer_.format();
  counters_ = {};
  delivered_ = false;
  sequence_ = 0;
  open_ = true;
  return true;
}

GrabResult SimFrameSource::grab(drivers::camera::StereoFrame& out) {
  if (!open_)
    return {GrabStatus::kError, GrabError::kNotOpen};
  // As the recorded source: a wrong slot is the caller's mistake, not a dropped pair.
  if (!out.left.matches(format_) || !out.right.matches(format_))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  if (delivered_ && state_.time == last_time_)
    return {GrabStatus::kNone, GrabError::kNone};
  if (const drivers::camera::StereoFrame* pair = state_.rendered[eye_]; pair != nullptr) {
    if (!copy_image(pair->left, out.left) || !copy_image(pair->right, out.right))
      return {GrabStatus::kError, GrabError::kSlotMismatch};
  } else {
    const double t_s = static_cast<double>(state_.time) * 1e-9;
    if (!renderer_.render_into(state_.pose, t_s, eye_, out.left, out.right, nullptr, nullptr))
      return {GrabStatus::kError, GrabError::kSlotMismatch};
  }
  const std::uint64_t sequence = sequence_++;
  out.timestamp = state_.time;
  out.sequence = sequence;
  last_time_ = state_.time;
  delivered_ = true;
  ++counters_.frames;
  return {GrabStatus::kFrame, GrabError::kNone};
}

}  // namespace traverse::sim
