#include "planning/waypoints/replan_policy.hpp"

#include "planning/waypoints/path_cost.hpp"

namespace traverse::planning::waypoints {

const char* to_string(ReplanReason reason) {
  switch (reason) {
    case ReplanReason::kNone:
      return "none";
    case ReplanReason::kFirst:
      return "first";
    case ReplanReason::kMapChanged:
      return "map_changed";
    case ReplanReason::kOffPath:
      return "off_path";
    case ReplanReason::kRateLimited:
      return "rate_limited";
  }
  return "?";
}

ReplanReason ReplanPolicy::check(rcs::Nanos now, std::uint64_t map_generation,
                                 mapping::Point2d vehicle,
                                 std::span<const mapping::Point2d> current_path) const {
  if (!has_plan_)
    return ReplanReason::kFirst;
  ReplanReason reason = ReplanReason::kNone;
  if (map_generation != planned_generation_)
    reason = ReplanReason::kMapChanged;
  else if (distance_to_polyline(vehicle, current_path) > config_.off_path_m)
    reason = ReplanReason::kOffPath;
  if (reason != ReplanReason::kNone && now - last_plan_ < config_.min_period)
    return ReplanReason::kRateLimited;
  return reason;
}

void ReplanPolicy::planned(rcs::Nanos now, std::uint64_t map_generation) {
  has_plan_ = true;
  last_plan_ = now;
  planned_generation_ = map_generation;
}

}  // namespace traverse::planning::waypoints
