// The local pose at a frame's exposure time (paper section 3.1.1: SP1 places what it sees with
// the vehicle's pose; DESIGN.md section 6). POSE publishes the last valid local poses as a
// msg::PoseHistory; SP1 looks each frame's timestamp up in it, so a vehicle turning at 1 rad/s
// does not smear a frame taken 100 ms before the cycle by 0.1 rad. Linear in x, y (and pitch,
// speed, turn rate), shortest arc in yaw; the other fields come from the nearer sample.
// Allocation-free; docs/sp1-nodes.md "Pose at exposure time".
#pragma once

#include <cstdint>

#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::perception {

enum class PoseLookup : std::uint8_t {
  kExact,          // a sample has the frame's stamp
  kInterpolated,   // between two samples
  kBeforeHistory,  // older than the oldest sample: the frame is stale or on another clock
  kAfterHistory,   // newer than the newest sample (by more than the tolerance)
  kEmpty,          // no sample yet
};
const char* to_string(PoseLookup lookup);

constexpr bool found(PoseLookup lookup) {
  return lookup == PoseLookup::kExact || lookup == PoseLookup::kInterpolated;
}

// A stamp up to `newer_tolerance` past the newest sample takes the newest sample (kExact): in
// real time a frame exposed after POSE's last cycle is closer to that pose than to any other.
// Otherwise, when found(), `out` is the pose at `t` with out.stamp_ns = t; else `out` is untouched.
PoseLookup pose_at(const msg::PoseHistory& history, rcs::Nanos t, msg::LocalPose& out,
                   rcs::Nanos newer_tolerance = 0);

}  // namespace traverse::perception
