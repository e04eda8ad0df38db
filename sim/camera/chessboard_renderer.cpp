#include "sim/camera/chessboard_renderer.hpp"

#include <cmath>

namespace traverse::sim {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 add(const Vec3& a, const Vec3& b, double s = 1.0) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The camera's centre in the left camera's optical frame.
Vec3 camera_centre(const CameraRig& rig, std::size_t eye, std::size_t side) {
  return {side == kRightCamera ? rig.config().eyes[eye].baseline_m : 0.0, 0.0, 0.0};
}

// Grey level where the ray from `c` along `d` meets the board's plane.
double shade(const Chessboard& board, const BoardPose& pose, const Vec3& c, const Vec3& d) {
  const Vec3 n = cross(pose.x_axis, pose.y_axis);
  const double denominator = dot(n, d);
  if (std::fabs(denominator) < 1e-12)
    return kBackground;
  const double t = dot(n, add(pose.origin, c, -1.0)) / denominator;
  if (t <= 0.0)
    return kBackground;
  const Vec3 p = add(add(c, d, t), pose.origin, -1.0);
  // Board coordinates in squares from the first inner corner: the squares span -1..cols and
  // -1..rows, the white margin one more square each way.
  const double a = dot(p, pose.x_axis) / board.square_m;
  const double b = dot(p, pose.y_axis) / board.square_m;
  if (a < -2.0 || b < -2.0 || a > board.cols + 1.0 || b > board.rows + 1.0)
    return kBackground;
  if (a < -1.0 || b < -1.0 || a > board.cols || b > board.rows)
    return kBoardWhite;
  const long parity = static_cast<long>(std::floor(a)) + static_cast<long>(std::floor(b));
  return (parity & 1) != 0 ? kBoardWhite : kBoardBlack;
}

}  // namespace

BoardPose board_pose_facing(const Chessboard& board, double x_m, double y_m, double distance_m,
                            double tilt_x, double tilt_y, double roll) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  Vec3 ex = {cr, sr, 0.0};
  Vec3 ey = {-sr, cr, 0.0};
  auto about_x = [&](Vec3 v) {
    const double c = std::cos(tilt_x), s = std::sin(tilt_x);
    return Vec3{v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]};
  };
  auto about_y = [&](Vec3 v) {
    const double c = std::cos(tilt_y), s = std::sin(tilt_y);
    return Vec3{c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]};
  };
  ex = about_y(about_x(ex));
  ey = about_y(about_x(ey));
  const Vec3 centre = {x_m, y_m, distance_m};
  BoardPose pose;
  pose.x_axis = ex;
  pose.y_axis = ey;
  pose.origin = add(add(centre, ex, -0.5 * (board.cols - 1) * board.square_m), ey,
                    -0.5 * (board.rows - 1) * board.square_m);
  return pose;
}

std::vector<std::uint8_t> render_chessboard(const CameraRig& rig, std::size_t eye, std::size_t side,
                                            const Chessboard& board, const BoardPose& pose) {
  constexpr int kSamples = 4;  // per axis
  const int w = rig.width(), h = rig.height();
  std::vector<std::uint8_t> image(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  const Vec3 c = camera_centre(rig, eye, side);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      double sum = 0.0;
      for (int sy = 0; sy < kSamples; ++sy) {
        for (int sx = 0; sx < kSamples; ++sx) {
          // Pixel (u, v) covers u - 0.5 .. u + 0.5 (OpenCV's convention: centres on integers).
          const double pu = u - 0.5 + (sx + 0.5) / kSamples;
          const double pv = v - 0.5 + (sy + 0.5) / kSamples;
          double xn = 0, yn = 0;
          rig.unproject(pu, pv, xn, yn);
          sum += shade(board, pose, c, {xn, yn, 1.0});
        }
      }
      image[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
            static_cast<std::size_t>(u)] =
          static_cast<std::uint8_t>(std::lround(sum / (kSamples * kSamples)));
    }
  }
  return image;
}

bool project_board_corner(const CameraRig& rig, std::size_t eye, std::size_t side,
                          const Chessboard& board, const BoardPose& pose, int i, int j, double& u,
                          double& v) {
  const Vec3 corner =
      add(add(pose.origin, pose.x_axis, i * board.square_m), pose.y_axis, j * board.square_m);
  const Vec3 p = add(corner, camera_centre(rig, eye, side), -1.0);
  if (p[2] <= 0.0)
    return false;
  rig.project(p[0] / p[2], p[1] / p[2], u, v);
  return true;
}

}  // namespace traverse::sim
