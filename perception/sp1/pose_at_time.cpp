// Pose interpolation in a PoseHistory (pose_at_time.hpp).
#include "perception/sp1/pose_at_time.hpp"

#include <cmath>
#include <numbers>

namespace traverse::perception {

const char* to_string(PoseLookup lookup) {
  switch (lookup) {
    case PoseLookup::kExact:
      return "exact";
    case PoseLookup::kInterpolated:
      return "interpolated";
    case PoseLookup::kBeforeHistory:
      return "before history";
    case PoseLookup::kAfterHistory:
      return "after history";
    case PoseLookup::kEmpty:
      return "empty";
  }
  return "?";
}

PoseLookup pose_at(const msg::PoseHistory& history, rcs::Nanos t, msg::LocalPose& out,
                   rcs::Nanos newer_tolerance) {
  const std::uint32_t count = history.count <= msg::kPoseHistoryLength
                                  ? history.count
                                  : static_cast<std::uint32_t>(msg::kPoseHistoryLength);
  if (count == 0)
    return PoseLookup::kEmpty;
  const msg::LocalPose& oldest = history.samples[0];
  const msg::LocalPose& newest = history.samples[count - 1];
  if (t < oldest.stamp_ns)
    return PoseLookup::kBeforeHistory;
  if (t >= newest.stamp_ns) {
    if (t - newest.stamp_ns > newer_tolerance)
      return PoseLookup::kAfterHistory;
    out = newest;  // the sample itself, bit for bit: a lockstep frame stamped at the cycle
    return PoseLookup::kExact;
  }
  // The first sample newer than t (count is small: a linear scan from the newest end, where a
  // real-time frame usually lands).
  std::uint32_t hi = count - 1;
  while (hi > 0 && history.samples[hi - 1].stamp_ns > t)
    --hi;
  const msg::LocalPose& b = history.samples[hi];
  const msg::LocalPose& a = history.samples[hi - 1];  // a.stamp_ns <= t < b.stamp_ns
  if (a.stamp_ns == t) {
    out = a;
    return PoseLookup::kExact;
  }
  const double f =
      static_cast<double>(t - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  const auto lerp = [f](double p, double q) { return p + f * (q - p); };
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  out = f < 0.5 ? a : b;
  out.stamp_ns = t;
  out.x_m = lerp(a.x_m, b.x_m);
  out.y_m = lerp(a.y_m, b.y_m);
  out.yaw_rad =
      std::remainder(a.yaw_rad + f * std::remainder(b.yaw_rad - a.yaw_rad, kTwoPi), kTwoPi);
  out.pitch_rad = lerp(a.pitch_rad, b.pitch_rad);
  out.roll_rad = lerp(a.roll_rad, b.roll_rad);
  out.speed_mps = lerp(a.speed_mps, b.speed_mps);
  out.yaw_rate_rad_s = lerp(a.yaw_rate_rad_s, b.yaw_rate_rad_s);
  return PoseLookup::kInterpolated;
}

}  // namespace traverse::perception
