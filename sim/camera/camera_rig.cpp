#include "sim/camera/camera_rig.hpp"

#include <cmath>
#include <numbers>

namespace traverse::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool load_eye(const rcs::ConfigTable& root, std::string_view key, EyeMount& eye,
              rcs::ConfigError& error) {
  if (!root.has(key))
    return true;
  rcs::ConfigTable t;
  if (!root.required_table(key, t, error))
    return false;
  static constexpr std::string_view kKeys[] = {"x_m",       "y_m",     "z_m",       "roll_deg",
                                               "pitch_deg", "yaw_deg", "baseline_m"};
  double roll = eye.roll_rad / kDeg;
  double pitch = eye.pitch_rad / kDeg;
  double yaw = eye.yaw_rad / kDeg;
  if (!t.check_keys(kKeys, error) || !t.optional_number("x_m", -5.0, 5.0, eye.x_m, error) ||
      !t.optional_number("y_m", -5.0, 5.0, eye.y_m, error) ||
      !t.optional_number("z_m", 0.05, 5.0, eye.z_m, error) ||
      !t.optional_number("roll_deg", -90.0, 90.0, roll, error) ||
      !t.optional_number("pitch_deg", -60.0, 80.0, pitch, error) ||
      !t.optional_number("yaw_deg", -180.0, 180.0, yaw, error) ||
      !t.optional_number("baseline_m", 0.01, 2.0, eye.baseline_m, error)) {
    return false;
  }
  eye.roll_rad = roll * kDeg;
  eye.pitch_rad = pitch * kDeg;
  eye.yaw_rad = yaw * kDeg;
  return true;
}

}  // namespace

CameraRigConfig default_camera_rig() {
  CameraRigConfig c;
  c.eyes[0] = EyeMount{"left", 0.35, 0.10, 1.0, 0.0, 12.0 * kDeg, -35.0 * kDeg, 0.12};
  c.eyes[1] = EyeMount{"right", 0.35, -0.10, 1.0, 0.0, 12.0 * kDeg, 35.0 * kDeg, 0.12};
  return c;
}

static bool read_rig(const rcs::ConfigTable& root, CameraRigConfig& out, rcs::ConfigError& error) {
  static constexpr std::string_view kRootKeys[] = {"image", "lens", "render", "left_eye",
                                                   "right_eye"};
  if (!root.check_keys(kRootKeys, error))
    return false;
  CameraRigConfig c = default_camera_rig();
  if (root.has("image")) {
    rcs::ConfigTable t;
    static constexpr std::string_view kKeys[] = {"width", "height", "horizontal_fov_deg"};
    if (!root.required_table("image", t, error) || !t.check_keys(kKeys, error) ||
        !t.optional_integer("width", 16, 4096, c.width, error) ||
        !t.optional_integer("height", 16, 4096, c.height, error) ||
        !t.optional_number("horizontal_fov_deg", 10.0, 150.0, c.horizontal_fov_deg, error)) {
      return false;
    }
  }
  if (root.has("lens")) {
    rcs::ConfigTable t;
    static constexpr std::string_view kKeys[] = {"k1", "k2"};
    if (!root.required_table("lens", t, error) || !t.check_keys(kKeys, error) ||
        !t.optional_number("k1", -1.0, 1.0, c.k1, error) ||
        !t.optional_number("k2", -1.0, 1.0, c.k2, error)) {
      return false;
    }
  }
  if (root.has("render")) {
    rcs::ConfigTable t;
    static constexpr std::string_view kKeys[] = {"max_range_m"};
    if (!root.required_table("render", t, error) || !t.check_keys(kKeys, error) ||
        !t.optional_number("max_range_m", 1.0, 500.0, c.max_range_m, error)) {
      return false;
    }
  }
  if (!load_eye(root, "left_eye", c.eyes[0], error) ||
      !load_eye(root, "right_eye", c.eyes[1], error)) {
    return false;
  }
  out = c;
  return true;
}

bool parse_camera_rig(std::string_view text, const std::string& source_name, CameraRigConfig& out,
                      rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_rig(document.root(), out, error);
}

bool load_camera_rig(const std::string& path, CameraRigConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_rig(document.root(), out, error);
}

CameraRig::CameraRig(const CameraRigConfig& config) : config_(config) {
  focal_px_ = 0.5 * config.width / std::tan(0.5 * config.horizontal_fov_deg * kDeg);
  cx_ = 0.5 * (config.width - 1);
  cy_ = 0.5 * (config.height - 1);
}

void CameraRig::project(double xn, double yn, double& u, double& v) const {
  const double r2 = xn * xn + yn * yn;
  const double k = 1.0 + config_.k1 * r2 + config_.k2 * r2 * r2;
  u = cx_ + focal_px_ * xn * k;
  v = cy_ + focal_px_ * yn * k;
}

void CameraRig::unproject(double u, double v, double& xn, double& yn) const {
  const double xd = (u - cx_) / focal_px_;
  const double yd = (v - cy_) / focal_px_;
  xn = xd;
  yn = yd;
  if (config_.k1 == 0.0 && config_.k2 == 0.0)
    return;
  for (int i = 0; i < 50; ++i) {
    const double r2 = xn * xn + yn * yn;
    const double k = 1.0 + config_.k1 * r2 + config_.k2 * r2 * r2;
    xn = xd / k;
    yn = yd / k;
  }
}

std::array<double, 9> rotation_zyx(double yaw, double pitch, double roll) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cr = std::cos(roll), sr = std::sin(roll);
  const std::array<double, 9> rz = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
  const std::array<double, 9> ry = {cp, 0, sp, 0, 1, 0, -sp, 0, cp};
  const std::array<double, 9> rx = {1, 0, 0, 0, cr, -sr, 0, sr, cr};
  return multiply(multiply(rz, ry), rx);
}

std::array<double, 9> multiply(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> m{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k)
        s += a[static_cast<std::size_t>(r * 3 + k)] * b[static_cast<std::size_t>(k * 3 + c)];
      m[static_cast<std::size_t>(r * 3 + c)] = s;
    }
  }
  return m;
}

CameraPose CameraRig::mount(std::size_t eye, std::size_t side) const {
  const EyeMount& e = config_.eyes[eye < kEyeCount ? eye : 0];
  CameraPose p;
  p.rotation = rotation_zyx(e.yaw_rad, e.pitch_rad, e.roll_rad);
  p.position = {e.x_m, e.y_m, e.z_m};
  if (side == kRightCamera) {
    // Along the camera's own -y (its right): minus the second column times the baseline.
    for (std::size_t i = 0; i < 3; ++i)
      p.position[i] -= e.baseline_m * p.rotation[i * 3 + 1];
  }
  return p;
}

}  // namespace traverse::sim
