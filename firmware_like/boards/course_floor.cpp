#include "firmware_like/boards/course_floor.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "planning/astar/grid_astar.hpp"
#include "planning/astar/movingai.hpp"

namespace traverse::boards {
namespace {

namespace astar = planning::astar;

// The path tool's planner size (1024 cells a side) serves here too.
using FloorSearch = astar::GridAStar<astar::kMaxMovingAiSide, astar::kMaxMovingAiSide>;
constexpr double kFinestCell_m = 0.2;

using Point = std::array<double, 2>;

bool clear(const sim::World& world, double x, double y, double clearance_m) {
  sim::ObjectContact contact;
  return world.contains(x, y) && !world.disc_contact(x, y, clearance_m, contact) &&
         world.slope(x, y) < sim::kLethalSlope;
}

// The straight line a-b, sampled every `step_m`, keeps the body clear.
bool line_clear(const sim::World& world, Point a, Point b, double clearance_m, double step_m) {
  const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
  const int samples = static_cast<int>(std::ceil(length / step_m));
  for (int i = 1; i < samples; ++i) {
    const double t = static_cast<double>(i) / samples;
    if (!clear(world, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), clearance_m))
      return false;
  }
  return true;
}

// Each point joins the last kept one directly while the line stays clear (string pulling).
std::vector<Point> pulled_straight(const sim::World& world, const std::vector<Point>& grid_path,
                                   double clearance_m, double step_m) {
  std::vector<Point> kept{grid_path.front()};
  for (std::size_t i = 1; i + 1 < grid_path.size(); ++i)
    if (!line_clear(world, kept.back(), grid_path[i + 1], clearance_m, step_m))
      kept.push_back(grid_path[i]);
  if (grid_path.size() > 1)
    kept.push_back(grid_path.back());
  return kept;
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
  std::vector<float> factors(static_cast<std::size_t>(cols) * rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      factors[static_cast<std::size_t>(r) * cols + c] =
          clear(world, g.x_min + c * cell, g.y_min + r * cell, clearance_m) ? 1.0f
                                                                            : astar::kBlocked;
  const auto cell_of = [&](double x, double y) {
    return astar::GridCell{static_cast<std::int32_t>(std::lround((x - g.x_min) / cell)),
                           static_cast<std::int32_t>(std::lround((y - g.y_min) / cell))};
  };
  auto search = std::make_unique<FloorSearch>();
  std::vector<astar::GridCell> cells(factors.size());
  const astar::PlanResult planned =
      search->search({factors.data(), cols, rows, 1.0f}, cell_of(course.start_x, course.start_y),
                     cell_of(course.goal_x, course.goal_y), cells);
  if (planned.status != astar::PlanStatus::kFound)
    return floor;

  std::vector<Point> grid_path{{course.start_x, course.start_y}};
  for (std::size_t i = 1; i + 1 < planned.path_cells; ++i)
    grid_path.push_back({g.x_min + cells[i].x * cell, g.y_min + cells[i].y * cell});
  grid_path.push_back({course.goal_x, course.goal_y});
  floor.path = pulled_straight(world, grid_path, clearance_m, 0.25 * cell);
  cut_at_circle(floor.path, {course.goal_x, course.goal_y}, course.goal_radius_m);
  for (std::size_t i = 0; i + 1 < floor.path.size(); ++i)
    floor.path_m += std::hypot(floor.path[i + 1][0] - floor.path[i][0],
                               floor.path[i + 1][1] - floor.path[i][1]);
  floor.found = true;
  floor.time_s = top_speed_mps > 0.0 ? floor.path_m / top_speed_mps : 0.0;
  return floor;
}

}  // namespace traverse::boards
