#include "sim/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/world/ray_cylinder.hpp"

namespace traverse::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Cell {
  std::size_t col;
  std::size_t row;
  double u;  // fraction towards col + 1
  double v;  // fraction towards row + 1
};

Cell locate(const GridGeometry& g, double x, double y) {
  const double fx = std::clamp((x - g.x_min) / g.cell, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) / g.cell, 0.0, static_cast<double>(g.rows - 1));
  const auto col = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto row = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  return {col, row, fx - static_cast<double>(col), fy - static_cast<double>(row)};
}

// Nearest point of segment a-b to p.
void closest_on_segment(double px, double py, double ax, double ay, double bx, double by,
                        double& cx, double& cy) {
  const double dx = bx - ax;
  const double dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  cx = ax + t * dx;
  cy = ay + t * dy;
}

// Entry distance of a 2D ray (unit direction) into a disc, or kInf; 0 when it starts inside.
double ray_disc(double ox, double oy, double dx, double dy, double cx, double cy, double r) {
  const double fx = ox - cx;
  const double fy = oy - cy;
  const double b = fx * dx + fy * dy;
  const double c = fx * fx + fy * fy - r * r;
  if (c <= 0.0)
    return 0.0;
  const double disc = b * b - c;
  if (disc < 0.0 || b > 0.0)
    return kInf;
  return -b - std::sqrt(disc);
}

// First point at or after the ray's origin inside the cylinder (0 when the origin is inside).
bool ray_hits_cylinder(const std::array<double, 3>& o, const std::array<double, 3>& d, double cx,
                       double cy, double r, double z0, double z1, double& t_hit) {
  CylinderSpan span;
  if (!ray_cylinder(o, d, cx, cy, r, z0, z1, span) || span.t_out < 0.0)
    return false;
  t_hit = std::max(0.0, span.t_in);
  return true;
}

}  // namespace

void World::reset(const GridGeometry& geometry, Material base, std::uint32_t seed) {
  heights_.reset(geometry, 0.0f);
  materials_.reset(geometry, base);
  vegetation_cm_.reset(geometry, 0);
  trees_.clear();
  bushes_.clear();
  rocks_.clear();
  fences_.clear();
  texture_noise_ = ValueNoise(seed ^ 0x7E47u);
  index_objects();
}

void World::index_objects() {
  index_.build(geometry(), trees_, bushes_, rocks_, fences_);
}

double World::height(double x, double y) const {
  const Cell c = locate(geometry(), x, y);
  const double h00 = heights_.at(c.col, c.row);
  const double h10 = heights_.at(c.col + 1, c.row);
  const double h01 = heights_.at(c.col, c.row + 1);
  const double h11 = heights_.at(c.col + 1, c.row + 1);
  const double bottom = h00 + (h10 - h00) * c.u;
  const double top = h01 + (h11 - h01) * c.u;
  return bottom + (top - bottom) * c.v;
}

std::array<double, 3> World::normal(double x, double y) const {
  const Cell c = locate(geometry(), x, y);
  const double cell = geometry().cell;
  const double h00 = heights_.at(c.col, c.row);
  const double h10 = heights_.at(c.col + 1, c.row);
  const double h01 = heights_.at(c.col, c.row + 1);
  const double h11 = heights_.at(c.col + 1, c.row + 1);
  const double gx = ((h10 - h00) * (1.0 - c.v) + (h11 - h01) * c.v) / cell;
  const double gy = ((h01 - h00) * (1.0 - c.u) + (h11 - h10) * c.u) / cell;
  const double n = std::sqrt(gx * gx + gy * gy + 1.0);
  return {-gx / n, -gy / n, 1.0 / n};
}

double World::slope(double x, double y) const {
  const std::array<double, 3> n = normal(x, y);
  return std::sqrt(n[0] * n[0] + n[1] * n[1]) / n[2];
}

Material World::material_at(double x, double y) const {
  return materials_.nearest(x, y);
}

double World::vegetation_height(double x, double y) const {
  return vegetation_cm_.nearest(x, y) * 0.01;
}

bool World::disc_contact(double x, double y, double radius, ObjectContact& contact) const {
  double best = kInf;
  auto consider = [&](ObjectKind kind, std::size_t index, double cx, double cy, double r,
                      double height) {
    const double dx = x - cx;
    const double dy = y - cy;
    const double centre = std::sqrt(dx * dx + dy * dy);
    const double gap = centre - r - radius;
    if (gap > 0.0 || gap >= best)
      return;
    best = gap;
    const double k = centre > 1e-9 ? r / centre : 0.0;
    contact = ObjectContact{kind, index, gap, cx + dx * k, cy + dy * k, height};
  };
  index_.for_box(x - radius, y - radius, x + radius, y + radius, [&](const ObjectRef& ref) {
    const std::size_t i = ref.index;
    switch (ref.kind) {
      case ObjectKind::kTree:
        consider(ObjectKind::kTree, i, trees_[i].x, trees_[i].y, trees_[i].trunk_radius,
                 trees_[i].height);
        break;
      case ObjectKind::kBush:
        consider(ObjectKind::kBush, i, bushes_[i].x, bushes_[i].y, bushes_[i].radius,
                 bushes_[i].height);
        break;
      case ObjectKind::kRock:
        consider(ObjectKind::kRock, i, rocks_[i].x, rocks_[i].y, rocks_[i].radius,
                 rocks_[i].height);
        break;
      case ObjectKind::kFence: {
        const FenceSegment& f = fences_[i];
        double cx = 0.0;
        double cy = 0.0;
        closest_on_segment(x, y, f.x0, f.y0, f.x1, f.y1, cx, cy);
        consider(ObjectKind::kFence, i, cx, cy, f.thickness * 0.5, f.height);
        break;
      }
      case ObjectKind::kNone:
        break;
    }
  });
  return best <= 0.0;
}

bool World::horizontal_ray(double x, double y, double heading_rad, double z_above_ground,
                           double max_range, ObjectContact& contact) const {
  const double dx = std::cos(heading_rad);
  const double dy = std::sin(heading_rad);
  double best = max_range;
  bool found = false;
  auto consider = [&](ObjectKind kind, std::size_t index, double t, double height) {
    if (t >= best || height <= z_above_ground)
      return;
    best = t;
    found = true;
    contact = ObjectContact{kind, index, t, x + dx * t, y + dy * t, height};
  };
  index_.for_ray(x, y, dx, dy, max_range, best, [&](const ObjectRef& ref) {
    const std::size_t i = ref.index;
    switch (ref.kind) {
      case ObjectKind::kTree:
        consider(ObjectKind::kTree, i,
                 ray_disc(x, y, dx, dy, trees_[i].x, trees_[i].y, trees_[i].trunk_radius),
                 trees_[i].height);
        break;
      case ObjectKind::kBush:
        consider(ObjectKind::kBush, i,
                 ray_disc(x, y, dx, dy, bushes_[i].x, bushes_[i].y, bushes_[i].radius),
                 bushes_[i].height);
        break;
      case ObjectKind::kRock:
        consider(ObjectKind::kRock, i,
                 ray_disc(x, y, dx, dy, rocks_[i].x, rocks_[i].y, rocks_[i].radius),
                 rocks_[i].height);
        break;
      case ObjectKind::kFence: {
        // The fence is thin: intersect the ray with its centre line.
        const FenceSegment& f = fences_[i];
        const double ex = f.x1 - f.x0;
        const double ey = f.y1 - f.y0;
        const double denom = dx * ey - dy * ex;
        if (std::abs(denom) < 1e-12)
          break;
        const double wx = f.x0 - x;
        const double wy = f.y0 - y;
        const double t = (wx * ey - wy * ex) / denom;
        const double s = (wx * dy - wy * dx) / denom;
        if (t >= 0.0 && s >= 0.0 && s <= 1.0)
          consider(ObjectKind::kFence, i, t, f.height);
        break;
      }
      case ObjectKind::kNone:
        break;
    }
  });
  return found;
}

bool World::ray_cast(const std::array<double, 3>& origin, const std::array<double, 3>& direction,
                     double max_range, RayHit& hit) const {
  const double norm = std::sqrt(direction[0] * direction[0] + direction[1] * direction[1] +
                                direction[2] * direction[2]);
  if (norm <= 0.0)
    return false;
  const std::array<double, 3> d = {direction[0] / norm, direction[1] / norm, direction[2] / norm};
  double best = max_range;
  hit = RayHit{};
  auto take = [&](double t, ObjectKind kind, std::size_t index) {
    if (t < best) {
      best = t;
      hit.hit = true;
      hit.object = kind;
      hit.index = index;
    }
  };
  double t = 0.0;
  index_.for_ray(origin[0], origin[1], d[0], d[1], max_range, best, [&](const ObjectRef& ref) {
    const std::size_t i = ref.index;
    switch (ref.kind) {
      case ObjectKind::kTree: {
        const Tree& tr = trees_[i];
        const double base = height(tr.x, tr.y);
        if (ray_hits_cylinder(origin, d, tr.x, tr.y, tr.trunk_radius, base - 0.5, base + tr.height,
                              t))
          take(t, ObjectKind::kTree, i);
        if (ray_hits_cylinder(origin, d, tr.x, tr.y, tr.canopy_radius, base + tr.canopy_base,
                              base + tr.height, t))
          take(t, ObjectKind::kTree, i);
        break;
      }
      case ObjectKind::kBush: {
        const Bush& b = bushes_[i];
        const double base = height(b.x, b.y);
        if (ray_hits_cylinder(origin, d, b.x, b.y, b.radius, base - 0.5, base + b.height, t))
          take(t, ObjectKind::kBush, i);
        break;
      }
      case ObjectKind::kRock: {
        const Rock& r = rocks_[i];
        const double base = height(r.x, r.y);
        if (ray_hits_cylinder(origin, d, r.x, r.y, r.radius, base - 0.5, base + r.height, t))
          take(t, ObjectKind::kRock, i);
        break;
      }
      case ObjectKind::kFence: {
        const FenceSegment& f = fences_[i];
        const double ex = f.x1 - f.x0;
        const double ey = f.y1 - f.y0;
        const double denom = d[0] * ey - d[1] * ex;
        if (std::abs(denom) < 1e-12)
          break;
        const double wx = f.x0 - origin[0];
        const double wy = f.y0 - origin[1];
        const double tf = (wx * ey - wy * ex) / denom;
        const double s = (wx * d[1] - wy * d[0]) / denom;
        if (tf < 0.0 || s < 0.0 || s > 1.0)
          break;
        const double px = origin[0] + d[0] * tf;
        const double py = origin[1] + d[1] * tf;
        const double z = origin[2] + d[2] * tf;
        const double ground = height(px, py);
        if (z >= ground - 0.5 && z <= ground + f.height)
          take(tf, ObjectKind::kFence, i);
        break;
      }
      case ObjectKind::kNone:
        break;
    }
  });
  // March the ground up to the nearest object, then refine the crossing by bisection.
  const double step = geometry().cell * 0.5;
  double prev_t = 0.0;
  double prev_above = origin[2] - height(origin[0], origin[1]);
  for (double s = step; s <= best + step; s += step) {
    const double ts = std::min(s, best);
    const double px = origin[0] + d[0] * ts;
    const double py = origin[1] + d[1] * ts;
    const double above = origin[2] + d[2] * ts - height(px, py);
    if (above <= 0.0 && prev_above > 0.0) {
      double lo = prev_t;
      double hi = ts;
      for (int k = 0; k < 20; ++k) {
        const double mid = 0.5 * (lo + hi);
        const double a =
            origin[2] + d[2] * mid - height(origin[0] + d[0] * mid, origin[1] + d[1] * mid);
        (a > 0.0 ? lo : hi) = mid;
      }
      if (hi <= best) {
        best = hi;
        hit.hit = true;
        hit.object = ObjectKind::kNone;
        hit.index = 0;
      }
      break;
    }
    prev_t = ts;
    prev_above = above;
    if (ts >= best)
      break;
  }
  if (hit.hit) {
    hit.range = best;
    hit.point = {origin[0] + d[0] * best, origin[1] + d[1] * best, origin[2] + d[2] * best};
  }
  return hit.hit;
}

mapping::Cost World::true_cost(double x, double y) const {
  ObjectContact contact;
  if (disc_contact(x, y, 0.0, contact))
    return mapping::kCostLethal;
  const double s = slope(x, y);
  if (s >= kLethalSlope)
    return mapping::kCostLethal;
  const double cost = properties_at(x, y).true_cost + 120.0 * s / kLethalSlope;
  return static_cast<mapping::Cost>(std::min(cost, double{mapping::kCostMaxTraversable}));
}

const char* to_string(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kNone:
      return "none";
    case ObjectKind::kTree:
      return "tree";
    case ObjectKind::kBush:
      return "bush";
    case ObjectKind::kRock:
      return "rock";
    case ObjectKind::kFence:
      return "fence";
  }
  return "?";
}

}  // namespace traverse::sim
