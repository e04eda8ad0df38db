#include "perception/rectify/stereo_rectification.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

namespace traverse::perception::rectify {
namespace {

using Mat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Mat3 mat3(const std::array<double, 9>& a) {
  return Eigen::Map<const Mat3>(a.data());
}

std::array<double, 9> array_of(const Mat3& m) {
  std::array<double, 9> a{};
  Eigen::Map<Mat3>(a.data()) = m;
  return a;
}

// cv::undistortPoints with R and P: the undistorted normalised point, then through P[0:3,0:3] R.
void undistort_with(const CameraIntrinsics& camera, const Mat3& rr, double u, double v, double& x,
                    double& y) {
  const std::array<double, kMaxDistortion>& k = camera.distortion;
  const double fx = camera.matrix[0], fy = camera.matrix[4];
  const double cx = camera.matrix[2], cy = camera.matrix[5];
  const double ifx = 1.0 / fx, ify = 1.0 / fy;
  x = (u - cx) * ifx;
  y = (v - cy) * ify;
  const double x0 = x, y0 = y;
  // OpenCV's criterion for undistortPoints without one given: 5 iterations, no epsilon test.
  for (int j = 0; j < 5; ++j) {
    const double r2 = x * x + y * y;
    const double icdist =
        (1 + ((k[7] * r2 + k[6]) * r2 + k[5]) * r2) / (1 + ((k[4] * r2 + k[1]) * r2 + k[0]) * r2);
    if (icdist < 0) {  // OpenCV's guard (its regression 14583): give the distorted point back
      x = (u - cx) * ifx;
      y = (v - cy) * ify;
      break;
    }
    const double delta_x = 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r2 * r2;
    const double delta_y =
        k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r2 * r2;
    x = (x0 - delta_x) * icdist;
    y = (y0 - delta_y) * icdist;
  }
  const double xx = rr(0, 0) * x + rr(0, 1) * y + rr(0, 2);
  const double yy = rr(1, 0) * x + rr(1, 1) * y + rr(1, 2);
  const double ww = 1.0 / (rr(2, 0) * x + rr(2, 1) * y + rr(2, 2));
  x = xx * ww;
  y = yy * ww;
}

struct Rect {
  double x = 0, y = 0, width = 0, height = 0;
};

// OpenCV's icvGetRectangles: a 9x9 grid over the raw image, undistorted and rectified into the
// new camera; the largest rectangle inside it (inner) and the smallest around it (outer).
void get_rectangles(const CameraIntrinsics& camera, const std::array<double, 9>& rotation,
                    const std::array<double, 12>& projection, int width, int height, Rect& inner,
                    Rect& outer) {
  constexpr int kN = 9;
  Mat3 p;
  p << projection[0], projection[1], projection[2], projection[4], projection[5], projection[6],
      projection[8], projection[9], projection[10];
  const Mat3 rr = p * mat3(rotation);
  float ix0 = -FLT_MAX, ix1 = FLT_MAX, iy0 = -FLT_MAX, iy1 = FLT_MAX;
  float ox0 = FLT_MAX, ox1 = -FLT_MAX, oy0 = FLT_MAX, oy1 = -FLT_MAX;
  for (int y = 0; y < kN; ++y) {
    for (int x = 0; x < kN; ++x) {
      // OpenCV 4.6 spans the grid over 0..width (not width - 1) and keeps the points in float.
      const float u = static_cast<float>(x) * static_cast<float>(width) / (kN - 1);
      const float v = static_cast<float>(y) * static_cast<float>(height) / (kN - 1);
      double px = 0, py = 0;
      undistort_with(camera, rr, u, v, px, py);
      const float fx = static_cast<float>(px), fy = static_cast<float>(py);
      ox0 = std::min(ox0, fx);
      ox1 = std::max(ox1, fx);
      oy0 = std::min(oy0, fy);
      oy1 = std::max(oy1, fy);
      if (x == 0)
        ix0 = std::max(ix0, fx);
      if (x == kN - 1)
        ix1 = std::min(ix1, fx);
      if (y == 0)
        iy0 = std::max(iy0, fy);
      if (y == kN - 1)
        iy1 = std::min(iy1, fy);
    }
  }
  // cv::Rect_<float>: the sizes are float differences too.
  inner = {ix0, iy0, ix1 - ix0, iy1 - iy0};
  outer = {ox0, oy0, ox1 - ox0, oy1 - oy0};
}

}  // namespace

void undistort_point(const CameraIntrinsics& camera, double u, double v, double& x, double& y) {
  undistort_with(camera, Mat3::Identity(), u, v, x, y);
}

Rectification stereo_rectify(const StereoCalibration& c, double alpha) {
  const double nx = c.width, ny = c.height;
  // Half the rotation each way, so both cameras turn by the same amount (Bouguet).
  std::array<double, 3> om = vector_from_rotation(c.rotation);
  for (double& v : om)
    v *= -0.5;
  const Mat3 r_r = mat3(rotation_from_vector(om));
  const Eigen::Vector3d translation(c.translation[0], c.translation[1], c.translation[2]);
  Eigen::Vector3d t = r_r * translation;

  const int idx = std::fabs(t[0]) > std::fabs(t[1]) ? 0 : 1;  // 0: horizontal stereo
  const double cc = t[idx], nt = t.norm();
  Eigen::Vector3d uu = Eigen::Vector3d::Zero();
  uu[idx] = cc > 0 ? 1 : -1;
  // The global rotation that puts the baseline on the image x axis.
  Eigen::Vector3d ww = t.cross(uu);
  const double nw = ww.norm();
  if (nw > 0.0)
    ww *= std::acos(std::fabs(cc) / nt) / nw;
  const Mat3 w_r = mat3(rotation_from_vector({ww[0], ww[1], ww[2]}));

  Rectification out;
  const Mat3 r1 = w_r * r_r.transpose();
  const Mat3 r2 = w_r * r_r;
  out.rotation[0] = array_of(r1);
  out.rotation[1] = array_of(r2);
  t = r2 * translation;

  // The new focal length: the mean of the two (OpenCV 4.6, with the new size the old one).
  const std::size_t f_index = static_cast<std::size_t>((idx ^ 1) * 4);
  double fc_new = (c.camera[0].matrix[f_index] + c.camera[1].matrix[f_index]) * 0.5;

  // Principal points that centre the undistorted, rotated image corners.
  double cc_new[2][2] = {};
  for (int k = 0; k < 2; ++k) {
    const CameraIntrinsics& cam = c.camera[static_cast<std::size_t>(k)];
    const Mat3& rk = k == 0 ? r1 : r2;
    double sum_x = 0.0, sum_y = 0.0;
    for (int i = 0; i < 4; ++i) {
      const float u = static_cast<float>((i % 2) * (nx - 1));
      const float v = static_cast<float>((i < 2 ? 0 : 1) * (ny - 1));
      double x = 0, y = 0;
      undistort_point(cam, u, v, x, y);
      // OpenCV stores these points as float, then projects them with fc_new and no offset.
      const Eigen::Vector3d p =
          rk * Eigen::Vector3d(static_cast<float>(x), static_cast<float>(y), 1.0);
      sum_x += static_cast<float>(fc_new * (p[0] / p[2]));
      sum_y += static_cast<float>(fc_new * (p[1] / p[2]));
    }
    cc_new[k][0] = (nx - 1) / 2 - sum_x / 4;
    cc_new[k][1] = (ny - 1) / 2 - sum_y / 4;
  }
  // CALIB_ZERO_DISPARITY: both principal points the average, so disparity 0 is at infinity.
  for (int a = 0; a < 2; ++a)
    cc_new[0][a] = cc_new[1][a] = (cc_new[0][a] + cc_new[1][a]) * 0.5;

  std::array<double, 12> pp{};
  pp[0] = pp[5] = fc_new;
  pp[2] = cc_new[0][0];
  pp[6] = cc_new[0][1];
  pp[10] = 1;
  out.projection[0] = pp;
  pp[2] = cc_new[1][0];
  pp[6] = cc_new[1][1];
  pp[static_cast<std::size_t>(idx * 4 + 3)] = t[idx] * fc_new;  // baseline * focal length
  out.projection[1] = pp;

  alpha = std::min(alpha, 1.0);
  Rect inner1, outer1, inner2, outer2;
  get_rectangles(c.camera[0], out.rotation[0], out.projection[0], c.width, c.height, inner1,
                 outer1);
  get_rectangles(c.camera[1], out.rotation[1], out.projection[1], c.width, c.height, inner2,
                 outer2);
  // The new image size is the calibrated one, so the principal points stay.
  const double w = nx, h = ny;
  const double cx1 = cc_new[0][0], cy1 = cc_new[0][1], cx2 = cc_new[1][0], cy2 = cc_new[1][1];
  double s = 1.0;
  if (alpha >= 0) {
    double s0 = std::max({cx1 / (cx1 - inner1.x), cy1 / (cy1 - inner1.y),
                          (w - cx1) / (inner1.x + inner1.width - cx1),
                          (h - cy1) / (inner1.y + inner1.height - cy1)});
    s0 = std::max({cx2 / (cx2 - inner2.x), cy2 / (cy2 - inner2.y),
                   (w - cx2) / (inner2.x + inner2.width - cx2),
                   (h - cy2) / (inner2.y + inner2.height - cy2), s0});
    double s1 = std::min({cx1 / (cx1 - outer1.x), cy1 / (cy1 - outer1.y),
                          (w - cx1) / (outer1.x + outer1.width - cx1),
                          (h - cy1) / (outer1.y + outer1.height - cy1)});
    s1 = std::min({cx2 / (cx2 - outer2.x), cy2 / (cy2 - outer2.y),
                   (w - cx2) / (outer2.x + outer2.width - cx2),
                   (h - cy2) / (outer2.y + outer2.height - cy2), s1});
    s = s0 * (1 - alpha) + s1 * alpha;
  }
  fc_new *= s;
  for (int k = 0; k < 2; ++k) {
    std::array<double, 12>& p = out.projection[static_cast<std::size_t>(k)];
    p[0] = p[5] = fc_new;
  }
  out.projection[1][static_cast<std::size_t>(idx * 4 + 3)] *= s;

  out.q = {1,
           0,
           0,
           -cx1,
           0,
           1,
           0,
           -cy1,
           0,
           0,
           0,
           fc_new,
           0,
           0,
           -1.0 / t[idx],
           (idx == 0 ? cx1 - cx2 : cy1 - cy2) / t[idx]};
  return out;
}

CameraModel rectified_camera(const Rectification& r) {
  CameraModel camera;
  camera.focal_px = r.projection[0][0];
  camera.cx = r.projection[0][2];
  camera.cy = r.projection[0][6];
  // P2(0,3) = Tx * f with Tx the right camera's x in the rectified left frame (negative).
  camera.baseline_m = -r.projection[1][3] / r.projection[1][0];
  return camera;
}

std::array<double, 9> inverse_new_camera(const std::array<double, 9>& rotation,
                                         const std::array<double, 12>& projection) {
  Mat3 p;
  p << projection[0], projection[1], projection[2], projection[4], projection[5], projection[6],
      projection[8], projection[9], projection[10];
  // OpenCV inverts with DECOMP_LU; a 3x3 inverse by either method agrees to rounding.
  return array_of((p * mat3(rotation)).inverse());
}

void rectified_to_raw(const CameraIntrinsics& camera, const std::array<double, 9>& ir, double u,
                      double v, double& x_out, double& y_out) {
  const std::array<double, kMaxDistortion>& k = camera.distortion;
  const double fx = camera.matrix[0], fy = camera.matrix[4];
  const double u0 = camera.matrix[2], v0 = camera.matrix[5];
  const double xh = u * ir[0] + v * ir[1] + ir[2];
  const double yh = u * ir[3] + v * ir[4] + ir[5];
  const double wh = u * ir[6] + v * ir[7] + ir[8];
  const double w = 1.0 / wh, x = xh * w, y = yh * w;
  const double x2 = x * x, y2 = y * y;
  const double r2 = x2 + y2, two_xy = 2 * x * y;
  const double kr =
      (1 + ((k[4] * r2 + k[1]) * r2 + k[0]) * r2) / (1 + ((k[7] * r2 + k[6]) * r2 + k[5]) * r2);
  const double xd = x * kr + k[2] * two_xy + k[3] * (r2 + 2 * x2) + k[8] * r2 + k[9] * r2 * r2;
  const double yd = y * kr + k[2] * (r2 + 2 * y2) + k[3] * two_xy + k[10] * r2 + k[11] * r2 * r2;
  x_out = fx * xd + u0;
  y_out = fy * yd + v0;
}

void build_rectify_map(const StereoCalibration& c, const Rectification& r, int side,
                       RectifyMap& out) {
  const std::size_t s = side == 0 ? 0 : 1;
  const CameraIntrinsics& camera = c.camera[s];
  const std::array<double, 9> ir = inverse_new_camera(r.rotation[s], r.projection[s]);
  const std::size_t pixels = static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height);
  out.width = c.width;
  out.height = c.height;
  out.xy = std::make_unique<std::int16_t[]>(2 * pixels);
  out.fraction = std::make_unique<std::uint16_t[]>(pixels);
  auto to_int = [](double v) {
    // saturate_cast<int>(double): round to nearest, ties to even (lrint), clamped to int.
    constexpr double kMax = static_cast<double>(std::numeric_limits<int>::max());
    constexpr double kMin = static_cast<double>(std::numeric_limits<int>::min());
    if (!(v > kMin))
      return std::numeric_limits<int>::min();
    if (v >= kMax)
      return std::numeric_limits<int>::max();
    return static_cast<int>(std::lrint(v));
  };
  auto to_short = [](int v) {
    return static_cast<std::int16_t>(std::clamp<int>(v, std::numeric_limits<std::int16_t>::min(),
                                                     std::numeric_limits<std::int16_t>::max()));
  };
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      double x = 0, y = 0;
      rectified_to_raw(camera, ir, u, v, x, y);
      const int iu = to_int(x * kInterTabSize);
      const int iv = to_int(y * kInterTabSize);
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(c.width) +
                            static_cast<std::size_t>(u);
      // Saturating like OpenCV's vectorised path (its scalar tail wraps instead); only pixels far
      // outside the raw image differ, and those sample nothing either way.
      out.xy[2 * i] = to_short(iu >> kInterBits);
      out.xy[2 * i + 1] = to_short(iv >> kInterBits);
      out.fraction[i] = static_cast<std::uint16_t>((iv & (kInterTabSize - 1)) * kInterTabSize +
                                                   (iu & (kInterTabSize - 1)));
    }
  }
}

}  // namespace traverse::perception::rectify
