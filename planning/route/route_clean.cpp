#include "planning/route/route_clean.hpp"

#include <cmath>

namespace traverse::planning::route {

namespace {

double distance(Point2d a, Point2d b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

double cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

// Proper crossing of segments ab and cd (touching ends and collinear overlaps do not count:
// those are near returns, which the tolerance test catches). Fills the crossing point.
bool segments_cross(Point2d a, Point2d b, Point2d c, Point2d d, Point2d& at) {
  const double abx = b.x - a.x, aby = b.y - a.y, cdx = d.x - c.x, cdy = d.y - c.y;
  const double d1 = cross(abx, aby, c.x - a.x, c.y - a.y);
  const double d2 = cross(abx, aby, d.x - a.x, d.y - a.y);
  const double d3 = cross(cdx, cdy, a.x - c.x, a.y - c.y);
  const double d4 = cross(cdx, cdy, b.x - c.x, b.y - c.y);
  if (!((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) || !((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return false;
  const double t = cross(c.x - a.x, c.y - a.y, cdx, cdy) / cross(abx, aby, cdx, cdy);
  at = {a.x + t * abx, a.y + t * aby};
  return true;
}

void shrink_to(RoutePoints& points, std::size_t size) {
  while (points.size() > size)
    points.pop_back();
}

}  // namespace

bool valid(const CleanParams& p) {
  return p.loop_tolerance_m > 0 && p.min_loop_length_m > 2 * p.loop_tolerance_m &&
         p.excursion_max_length_m > 0 && p.excursion_ratio > 1 && p.excursion_min_saving_m >= 0;
}

// In place: kept points are written at w, the route is read ahead at r + 1 and beyond; w <= r
// always holds, so a write never overtakes a point still to be read.
std::size_t remove_loops(RoutePoints& points, const CleanParams& params, ShortcutCheck check,
                         const void* context) {
  const std::size_t n = points.size();
  if (n < 3)
    return 0;
  Point2d* p = points.data();
  std::size_t w = 0, r = 0, loops = 0;
  Point2d c = p[0];
  while (r + 1 < n) {
    std::size_t best = 0;
    bool best_crosses = false;
    Point2d best_at{};
    double arc = distance(c, p[r + 1]);
    for (std::size_t j = r + 2; j < n; ++j) {
      arc += distance(p[j - 1], p[j]);
      if (arc >= params.min_loop_length_m && distance(c, p[j]) <= params.loop_tolerance_m &&
          (check == nullptr || check(context, c, p[j]))) {
        best = j;
        best_crosses = false;
      }
      // Segment (j-1, j) against the one leaving c; the segment right after it shares a point.
      Point2d at{};
      if (j >= r + 3 && segments_cross(c, p[r + 1], p[j - 1], p[j], at)) {
        best = j;
        best_crosses = true;
        best_at = at;
      }
    }
    if (best == 0) {
      p[++w] = p[r + 1];
      c = p[w];
      ++r;
      continue;
    }
    ++loops;
    if (best_crosses) {
      // c, then the crossing, then on from the far end of the crossing segment.
      p[++w] = best_at;
      c = best_at;
    } else {
      // The later visit replaces c: the route goes on from where it last left this place.
      p[w] = p[best];
      c = p[best];
      ++best;
    }
    r = best - 1;
  }
  shrink_to(points, w + 1);
  return loops;
}

std::size_t remove_excursions(RoutePoints& points, const CleanParams& params, ShortcutCheck check,
                              const void* context) {
  const std::size_t n = points.size();
  if (n < 3)
    return 0;
  Point2d* p = points.data();
  std::size_t w = 0, r = 0, excursions = 0;
  while (r + 1 < n) {
    const Point2d c = p[w];
    std::size_t best = 0;
    double arc = distance(c, p[r + 1]);
    for (std::size_t j = r + 2; j < n; ++j) {
      arc += distance(p[j - 1], p[j]);
      if (arc > params.excursion_max_length_m)
        break;
      const double straight = distance(c, p[j]);
      if (arc >= params.excursion_ratio * straight &&
          arc - straight >= params.excursion_min_saving_m &&
          (check == nullptr || check(context, c, p[j]))) {
        best = j;
      }
    }
    if (best == 0) {
      p[++w] = p[r + 1];
      ++r;
    } else {
      // Drop the stretch; the next look from c starts at the far end of the shortcut.
      ++excursions;
      r = best - 1;
    }
  }
  shrink_to(points, w + 1);
  return excursions;
}

CleanStats clean_route(RoutePoints& points, const CleanParams& params, ShortcutCheck check,
                       const void* context) {
  CleanStats stats;
  stats.points_before = points.size();
  stats.points_after = points.size();
  if (!valid(params))
    return stats;
  stats.ok = true;
  stats.loops_removed = remove_loops(points, params, check, context);
  stats.excursions_removed = remove_excursions(points, params, check, context);
  stats.points_after = points.size();
  return stats;
}

}  // namespace traverse::planning::route
