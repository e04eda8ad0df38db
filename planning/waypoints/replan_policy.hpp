// When the BG2 waypoint generator should plan again (paper section 5; DESIGN.md section 1: 5 Hz
// or on map change): at most once per minimum period, and only when the WM2 map changed (its
// generation counter moved) or the vehicle left the current path by more than a threshold.
// Cycle path: plain arithmetic.
#pragma once

#include <cstdint>
#include <span>

#include "firmware_like/rcs/time.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::planning::waypoints {

struct ReplanConfig {
  rcs::Nanos min_period = 200 * rcs::kNanosPerMilli;  // 5 Hz
  double off_path_m = 1.5;                            // more than two WM2 cells away from the path
};

enum class ReplanReason : unsigned char {
  kNone = 0,   // nothing changed
  kFirst = 1,  // no plan yet
  kMapChanged = 2,
  kOffPath = 3,
  kRateLimited = 4,  // a reason holds but the last plan is younger than min_period
};
const char* to_string(ReplanReason reason);

class ReplanPolicy {
 public:
  explicit ReplanPolicy(const ReplanConfig& config = {}) : config_(config) {}

  // kFirst, kMapChanged or kOffPath mean "plan now"; call planned() when it was done.
  ReplanReason check(rcs::Nanos now, std::uint64_t map_generation, mapping::Point2d vehicle,
                     std::span<const mapping::Point2d> current_path) const;
  void planned(rcs::Nanos now, std::uint64_t map_generation);

  static bool should_plan(ReplanReason r) {
    return r == ReplanReason::kFirst || r == ReplanReason::kMapChanged ||
           r == ReplanReason::kOffPath;
  }

 private:
  ReplanConfig config_;
  bool has_plan_ = false;
  rcs::Nanos last_plan_ = 0;
  std::uint64_t planned_generation_ = 0;
};

}  // namespace traverse::planning::waypoints
