// The remembered route of BG2 (paper section 5, "learning in the BG module takes the form of
// saving successful paths"; DESIGN.md section 7): a fixed-capacity list of points in the global
// (UTM) frame, about 0.6 m apart, recorded while driving, cleaned at the goal and saved for the
// next run. See docs/route-memory.md.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/rcs/static_vector.hpp"
#include "mapping/pose_estimation/frame_transform.hpp"

namespace traverse::planning::route {

using mapping::Point2d;

// 4096 points at 0.6 m is about 2.4 km of driving: ten times a LAGR course, loops included.
constexpr std::size_t kRouteCapacity = msg::kRouteCapacity;
constexpr double kRouteSpacing = 0.6;

using RoutePoints = rcs::StaticVector<Point2d, kRouteCapacity>;

struct Route {
  int utm_zone = 0;  // 1..60; 0 while nothing has been recorded
  bool north = true;
  RoutePoints points;
};

// Appends the vehicle's global position whenever it has moved `spacing_m` from the last recorded
// point. When the buffer is full it stops recording and counts the points it could not keep: the
// route then ends where recording stopped, and the caller should not save it as a route to the
// goal (full() says so).
class RouteRecorder {
 public:
  explicit RouteRecorder(double spacing_m = kRouteSpacing) : spacing_m_(spacing_m) {}

  // Starts a new route in the given UTM zone.
  void start(int utm_zone, bool north);
  // True when the point was appended. Called every pose cycle; allocates nothing.
  bool record(Point2d global);
  // Appends `global` even if closer than the spacing (the goal itself, at the end of a run).
  bool record_final(Point2d global);

  const Route& route() const { return route_; }
  bool full() const { return dropped_ > 0; }
  std::uint64_t dropped() const { return dropped_; }

 private:
  bool append(Point2d global);

  double spacing_m_;
  Route route_;
  std::uint64_t dropped_ = 0;
};

}  // namespace traverse::planning::route
