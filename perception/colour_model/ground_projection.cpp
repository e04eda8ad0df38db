#include "perception/colour_model/ground_projection.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::perception {

namespace {

// Camera body axes (x along the optical axis, y left, z up) in vehicle axes: R = Rz(yaw) Ry(pitch).
struct Rotation {
  double m[3][3];
};

Rotation body_to_vehicle(const GroundCamera& c) {
  const double cy = std::cos(c.yaw_rad), sy = std::sin(c.yaw_rad);
  const double cp = std::cos(c.pitch_rad), sp = std::sin(c.pitch_rad);
  return {{{cy * cp, -sy, cy * sp}, {sy * cp, cy, sy * sp}, {-sp, 0.0, cp}}};
}

}  // namespace

bool project_to_image(const GroundCamera& camera, double x, double y, double z, PixelPoint& out) {
  const Rotation r = body_to_vehicle(camera);
  const double d[3] = {x - camera.x_m, y - camera.y_m, z - camera.z_m};
  double body[3];
  for (int i = 0; i < 3; ++i)
    body[i] = r.m[0][i] * d[0] + r.m[1][i] * d[1] + r.m[2][i] * d[2];  // R^T d
  // Optical frame: x right = -body y, y down = -body z, z forward = body x.
  if (body[0] <= 1e-9)
    return false;
  out.u = camera.cx + camera.focal_px * (-body[1]) / body[0];
  out.v = camera.cy + camera.focal_px * (-body[2]) / body[0];
  return true;
}

bool pixel_to_ground(const GroundCamera& camera, double u, double v, double max_range_m,
                     GroundPoint& out) {
  const Rotation r = body_to_vehicle(camera);
  // Ray in body axes from the optical direction ((u - cx) / f, (v - cy) / f, 1).
  const double body[3] = {1.0, -(u - camera.cx) / camera.focal_px,
                          -(v - camera.cy) / camera.focal_px};
  double d[3];
  for (int i = 0; i < 3; ++i)
    d[i] = r.m[i][0] * body[0] + r.m[i][1] * body[1] + r.m[i][2] * body[2];
  if (d[2] >= -1e-9 || camera.z_m <= 0.0)
    return false;
  const double s = -camera.z_m / d[2];
  const double x = camera.x_m + s * d[0];
  const double y = camera.y_m + s * d[1];
  if (x * x + y * y > max_range_m * max_range_m)
    return false;
  out = {x, y};
  return true;
}

double horizon_row(const GroundCamera& camera, double vehicle_pitch_rad) {
  // The camera's pitch relative to the plane (the vehicle's pitch counts nose-up positive).
  return camera.cy - camera.focal_px * std::tan(camera.pitch_rad - vehicle_pitch_rad);
}

int RowSpans::pixel_count() const {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    n += end[y] - begin[y];
  return n;
}

void rasterise_convex_polygon(const PixelPoint* corners, int count, int width, int height,
                              RowSpans& out) {
  out.y0 = 0;
  out.y1 = 0;
  if (count < 3)
    return;
  double top = corners[0].v, bottom = corners[0].v;
  for (int i = 1; i < count; ++i) {
    top = std::min(top, corners[i].v);
    bottom = std::max(bottom, corners[i].v);
  }
  const int y_first = std::max(0, static_cast<int>(std::ceil(top)));
  const int y_last = std::min(std::min(height, kColourMaxImageHeight),
                              static_cast<int>(std::ceil(bottom)));  // exclusive
  int first_set = -1, last_set = -1;
  for (int y = y_first; y < y_last; ++y) {
    // A convex polygon crosses a row at most twice: the span between the outermost crossings.
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < count; ++i) {
      const PixelPoint& a = corners[i];
      const PixelPoint& b = corners[(i + 1) % count];
      const double ymin = std::min(a.v, b.v), ymax = std::max(a.v, b.v);
      // Half-open in y so a vertex between two edges counts once and the bottom edge is outside.
      if (!(y >= ymin && y < ymax))
        continue;
      const double x = a.u + (y - a.v) * (b.u - a.u) / (b.v - a.v);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    int x0 = 0, x1 = 0;
    if (lo <= hi) {
      x0 = std::max(0, static_cast<int>(std::ceil(lo)));
      x1 = std::min(width, static_cast<int>(std::ceil(hi)));
    }
    if (x1 <= x0)
      x0 = x1 = 0;
    out.begin[y] = static_cast<std::int16_t>(x0);
    out.end[y] = static_cast<std::int16_t>(x1);
    if (x1 > x0) {
      if (first_set < 0)
        first_set = y;
      last_set = y;
    }
  }
  if (first_set >= 0) {
    out.y0 = first_set;
    out.y1 = last_set + 1;
  }
}

bool ground_trapezoid(const GroundCamera& camera, const GroundArea& area,
                      std::array<PixelPoint, 4>& corners, RowSpans& spans) {
  const double x0 = area.near_m, x1 = area.near_m + area.length_m, half = area.width_m / 2.0;
  const double ground[4][2] = {{x0, half}, {x0, -half}, {x1, -half}, {x1, half}};
  spans.y0 = spans.y1 = 0;
  for (int i = 0; i < 4; ++i) {
    if (!project_to_image(camera, ground[i][0], ground[i][1], 0.0, corners[i]))
      return false;
  }
  rasterise_convex_polygon(corners.data(), 4, camera.width, camera.height, spans);
  return true;
}

}  // namespace traverse::perception
