// The flat-world geometry of SP1's colour classifier (paper section 3.1.2: "the projection of a
// 1 m wide by 2 m long area in front of the vehicle under the assumption that the vehicle is on a
// plane defined by its current pose", and "a 3D location determined using the assumption of a flat
// ground plane"; DESIGN.md section 1). A pinhole camera on a mount (yaw then pitch, no roll; the
// conventions of perception/stereo/reprojection.hpp's MountingPose: vehicle x forward, y left,
// z up, positive pitch tilts down), the ground trapezoid rasterised as a polygon, and pixel rays
// intersected with z = 0. OpenCV-free; nothing here allocates.
#pragma once

#include <array>
#include <cstdint>

namespace traverse::perception {

constexpr int kColourMaxImageWidth = 2048;
constexpr int kColourMaxImageHeight = 2048;

// Full-resolution colour camera of one eye. Pixel (u, v) has its centre at integer coordinates
// (OpenCV's convention), so cx = (width - 1) / 2 is the image centre.
struct GroundCamera {
  int width = 640;
  int height = 480;
  double focal_px = 400.0;
  double cx = 319.5;
  double cy = 239.5;
  double x_m = 0.0;  // optical centre in the vehicle frame
  double y_m = 0.0;
  double z_m = 1.0;
  double pitch_rad = 0.0;  // positive tilts the camera down
  double yaw_rad = 0.0;    // positive turns it to the left
};

struct GroundPoint {
  double x = 0.0;
  double y = 0.0;
};

struct PixelPoint {
  double u = 0.0;
  double v = 0.0;
};

// Projects a vehicle-frame point; false when it is not in front of the camera.
bool project_to_image(const GroundCamera& camera, double x, double y, double z, PixelPoint& out);

// The ray through (u, v) meets z = 0 ahead of the camera and within max_range_m of the vehicle
// origin: false otherwise (above the horizon, or too far for the flat-world assumption).
bool pixel_to_ground(const GroundCamera& camera, double u, double v, double max_range_m,
                     GroundPoint& out);

// Image row of the horizon of the vehicle's own plane, tilted by the vehicle's pitch (nose up
// moves it down the image). Rows above it see no ground. May lie outside the image.
double horizon_row(const GroundCamera& camera, double vehicle_pitch_rad);

// The ground rectangle in front of the vehicle: x from near_m to near_m + length_m, y within
// +-width_m / 2.
struct GroundArea {
  double near_m = 1.5;
  double length_m = 2.0;
  double width_m = 1.0;
};

// Which pixels of each row lie inside a convex polygon: [begin[y], end[y]) for y in [y0, y1).
struct RowSpans {
  int y0 = 0;
  int y1 = 0;
  std::array<std::int16_t, kColourMaxImageHeight> begin{};
  std::array<std::int16_t, kColourMaxImageHeight> end{};

  int pixel_count() const;
  bool empty() const { return y1 <= y0; }
};

// Pixel centres inside the polygon (corners in order, either winding), clipped to the image.
// A pixel on a left or top edge is inside, on a right or bottom edge outside, so two polygons
// sharing an edge share no pixel.
void rasterise_convex_polygon(const PixelPoint* corners, int count, int width, int height,
                              RowSpans& out);

// The trapezoid: the four corners of `area` projected (near left, near right, far right, far
// left) and rasterised. False, with empty spans, when a corner is behind the camera.
bool ground_trapezoid(const GroundCamera& camera, const GroundArea& area,
                      std::array<PixelPoint, 4>& corners, RowSpans& spans);

}  // namespace traverse::perception
