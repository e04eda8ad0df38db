#include "planning/route/route.hpp"

#include <cmath>

namespace traverse::planning::route {

void RouteRecorder::start(int utm_zone, bool north) {
  route_.utm_zone = utm_zone;
  route_.north = north;
  route_.points.clear();
  dropped_ = 0;
}

bool RouteRecorder::append(Point2d global) {
  if (!std::isfinite(global.x) || !std::isfinite(global.y))
    return false;
  // Once full, stay stopped: a route with a gap in the middle would be worse than a short one.
  if (dropped_ > 0 || !route_.points.push_back(global)) {
    ++dropped_;
    return false;
  }
  return true;
}

bool RouteRecorder::record(Point2d global) {
  if (!route_.points.empty()) {
    const Point2d& last = route_.points.back();
    if (std::hypot(global.x - last.x, global.y - last.y) < spacing_m_)
      return false;
  }
  return append(global);
}

bool RouteRecorder::record_final(Point2d global) {
  if (!route_.points.empty()) {
    const Point2d& last = route_.points.back();
    if (last.x == global.x && last.y == global.y)
      return false;
  }
  return append(global);
}

}  // namespace traverse::planning::route
