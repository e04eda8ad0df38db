#include "sim/runner/course_floor.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "planning/astar/grid_astar.hpp"
#include "planning/astar/movingai.hpp"

namespace traverse::runner {
namespace {

namespace astar = planning::astar;

// The path tool's planner size (1024 cells a side) serves here too.
using FloorSearch = astar::GridAStar<astar::kMaxMovingAiSide, astar::kMaxMovingAiSide>;
constexpr double kFinestCell_m = 0.2;

using Point = std::array<double, 2>;

// Where the vehicle's reference point may be: inside the world with the body's centre disc clear of
// every solid and the slope below the lethal one; anywhere in the goal circle (the run ends on
// entering it, so what stands inside does not matter); and within a grid cell of the start (the
// vehicle stands there, even if an object is closer than the clearance).
struct FreeSpace {
  const sim::World& world;
  double clearance_m;
  Point goal;
  double goal_radius_m;
  Point start;
  double start_radius_m;

  bool in_goal_circle(double x, double y) const {
    return std::hypot(x - goal[0], y - goal[1]) <= goal_radius_m;
  }
  bool free(double x, double y) const {
    if (in_goal_circle(x, y) || std::hypot(x - start[0], y - start[1]) <= start_radius_m)
      return true;
    sim::ObjectContact contact;
    return world.contains(x, y) && !world.disc_contact(x, y, clearance_m, contact) &&
           world.slope(x, y) < sim::kLethalSlope;
  }
  // The straight line a-b, sampled every `step_m`, stays free.
  bool line_free(Point a, Point b, double step_m) const {
    const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
    const int samples = static_cast<int>(std::ceil(length / step_m));
    for (int i = 1; i < samples; ++i) {
      const double t = static_cast<double>(i) / samples;
      if (!free(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])))
        return false;
    }
    return true;
  }
};

// Each point joins the last kept one directly while the line stays free (string pulling).
std::vector<Point> pulled_straight(const FreeSpace& space, const std::vector<Point>& grid_path,
                                   double step_m) {
  std::vector<Point> kept{grid_path.front()};
  for (std::size_t i = 1; i + 1 < grid_path.size(); ++i)
    if (!space.line_free(kept.back(), grid_path[i + 1], step_m))
      kept.push_back(grid_path[i]);
  if (grid_path.size() > 1)
    kept.push_back(grid_path.back());
  return kept;
}

double length_m(const std::vector<Point>& path) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    length += std::hypot(path[i + 1][0] - path[i][0], path[i + 1][1] - path[i][1]);
  return length;
}

// Cuts the path where it first enters the circle (centre, radius): the run ends there.
void cut_at_circle(std::vector<Point>& path, Point centre, double radius) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Point a = path[i], b = path[i + 1];
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double fx = a[0] - centre[0], fy = a[1] - centre[1];
    const double aa = dx * dx + dy * dy, bb = 2.0 * (fx * dx + fy * dy),
                 cc = fx * fx + fy * fy - radius * radius;
    if (cc <= 0.0) {  // a is inside already
      path.resize(i + 1);
      return;
    }
    const double disc = bb * bb - 4.0 * aa * cc;
    if (aa <= 0.0 || disc < 0.0)
      continue;
    const double t = (-bb - std::sqrt(disc)) / (2.0 * aa);
    if (t >= 0.0 && t <= 1.0) {
      path.resize(i + 1);
      path.push_back({a[0] + t * dx, a[1] + t * dy});
      return;
    }
  }
}

}  // namespace

CourseFloor course_floor(const sim::World& world, const sim::Course& course, double clearance_m,
                         double top_speed_mps) {
  CourseFloor floor;
  const sim::GridGeometry& g = world.geometry();
  const double extent = std::max(g.x_max() - g.x_min, g.y_max() - g.y_min);
  const double cell = std::max(kFinestCell_m, extent / (astar::kMaxMovingAiSide - 1));
  const int cols = std::min(astar::kMaxMovingAiSide,
                            static_cast<int>(std::floor((g.x_max() - g.x_min) / cell)) + 1);
  const int rows = std::min(astar::kMaxMovingAiSide,
                            static_cast<int>(std::floor((g.y_max() - g.y_min) / cell)) + 1);
  const FreeSpace space{world,
                        clearance_m,
                        {course.goal_x, course.goal_y},
                        course.goal_radius_m,
                        {course.start_x, course.start_y},
                        cell};
  // The whole goal circle is free, so the shortest way to its centre is the shortest way to the
  // circle and then its radius, straight in: the search goes to the centre and the path is cut
  // where it enters the circle. (Steps into the circle at no cost would need Dijkstra, whose
  // choice among grid paths of equal cost pulls straight less well: 3 % longer on fence_gap.)
  std::vector<float> factors(static_cast<std::size_t>(cols) * rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      factors[static_cast<std::size_t>(r) * cols + c] =
          space.free(g.x_min + c * cell, g.y_min + r * cell) ? 1.0f : astar::kBlocked;
  const auto cell_of = [&](double x, double y) {
    return astar::GridCell{
        std::clamp(static_cast<std::int32_t>(std::lround((x - g.x_min) / cell)), 0, cols - 1),
        std::clamp(static_cast<std::int32_t>(std::lround((y - g.y_min) / cell)), 0, rows - 1)};
  };
  const astar::GridCell start = cell_of(course.start_x, course.start_y);
  const astar::GridCell goal = cell_of(course.goal_x, course.goal_y);
  // Both free by definition, but rounding may put either grid point just outside.
  factors[static_cast<std::size_t>(start.y) * cols + start.x] = 1.0f;
  factors[static_cast<std::size_t>(goal.y) * cols + goal.x] = 1.0f;

  auto search = std::make_unique<FloorSearch>();
  std::vector<astar::GridCell> cells(factors.size());
  const astar::PlanResult planned =
      search->search({factors.data(), cols, rows, 1.0f}, start, goal, cells);
  floor.status = planned.status;
  if (planned.status != astar::PlanStatus::kFound)
    return floor;

  // The grid path up to its first point in the goal circle, from the exact start.
  std::vector<Point> grid_path{{course.start_x, course.start_y}};
  for (std::size_t i = 1; i < planned.path_cells; ++i) {
    const Point p{g.x_min + cells[i].x * cell, g.y_min + cells[i].y * cell};
    grid_path.push_back(p);
    if (space.in_goal_circle(p[0], p[1]))
      break;
  }
  // Greedy pulling depends on where it starts: pulled from either end, the shorter one is kept.
  floor.path = pulled_straight(space, grid_path, 0.25 * cell);
  std::reverse(grid_path.begin(), grid_path.end());
  std::vector<Point> backwards = pulled_straight(space, grid_path, 0.25 * cell);
  std::reverse(backwards.begin(), backwards.end());
  if (length_m(backwards) < length_m(floor.path))
    floor.path = std::move(backwards);
  cut_at_circle(floor.path, space.goal, course.goal_radius_m);
  floor.path_m = length_m(floor.path);
  floor.time_s = top_speed_mps > 0.0 ? floor.path_m / top_speed_mps : 0.0;
  return floor;
}

}  // namespace traverse::runner
