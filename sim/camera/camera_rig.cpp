#include "sim/camera/camera_rig.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace traverse::sim {
namespace {

constexpr double kDeg = kRadiansPerDegree;

constexpr rcs::Param<CameraRigConfig> kImageParams[] = {
    rcs::param<&CameraRigConfig::width>("width", "px", 16, 4096, "image width"),
    rcs::param<&CameraRigConfig::height>("height", "px", 16, 4096, "image height"),
    rcs::param<&CameraRigConfig::horizontal_fov_deg>(
        "horizontal_fov_deg", "deg", 10.0, 150.0,
        "of the undistorted pinhole; focal = width/2 / tan(fov/2)"),
};

constexpr rcs::Param<CameraRigConfig> kLensParams[] = {
    rcs::param<&CameraRigConfig::k1>("k1", "", -1.0, 1.0,
                                     "radial distortion (OpenCV model), applied when rendering"),
    rcs::param<&CameraRigConfig::k2>("k2", "", -1.0, 1.0, "its r^4 term"),
};

constexpr rcs::Param<CameraRigConfig> kRenderParams[] = {
    rcs::param<&CameraRigConfig::max_range_m>("max_range_m", "m", 1.0, 500.0,
                                              "rays that meet nothing this close see the sky"),
};

// The file writes an eye's angles in degrees, EyeMount holds radians: these rows have their own
// read and text functions. The member is always rewritten from degrees, as the loader always did.
template <double EyeMount::*Member>
bool read_degrees(const rcs::Param<EyeMount>& row, const rcs::ConfigTable& t, EyeMount& eye,
                  rcs::ConfigError& error) {
  double degrees = eye.*Member / kDeg;
  if (!t.optional_number(row.key, row.min_number, row.max_number, degrees, error))
    return false;
  eye.*Member = degrees * kDeg;
  return true;
}

template <double EyeMount::*Member>
std::string degrees_value(const rcs::Param<EyeMount>&, const EyeMount& eye) {
  // Rounded for the docs only: radians and back need not give the degrees exactly.
  return rcs::params_detail::number_text(std::round(eye.*Member / kDeg * 1e9) / 1e9);
}

template <double EyeMount::*Member>
constexpr rcs::Param<EyeMount> degrees_param(std::string_view key, double min, double max,
                                             std::string_view meaning) {
  rcs::Param<EyeMount> p{};
  p.key = key;
  p.unit = "deg";
  p.meaning = meaning;
  p.min_number = min;
  p.max_number = max;
  p.read = &read_degrees<Member>;
  p.value_text = &degrees_value<Member>;
  p.range_text = &rcs::params_detail::number_range<EyeMount>;
  return p;
}

// An eye's left camera in the vehicle frame: x forward, y left, z up, from the body origin at
// ground level; R = Rz(yaw) Ry(pitch) Rx(roll).
constexpr rcs::Param<EyeMount> kEyeParams[] = {
    rcs::param<&EyeMount::x_m>("x_m", "m", -5.0, 5.0,
                               "the eye's left camera, forward of the body origin"),
    rcs::param<&EyeMount::y_m>("y_m", "m", -5.0, 5.0, "to the left"),
    rcs::param<&EyeMount::z_m>("z_m", "m", 0.05, 5.0, "above the ground"),
    degrees_param<&EyeMount::roll_rad>("roll_deg", -90.0, 90.0, "roll"),
    degrees_param<&EyeMount::pitch_rad>("pitch_deg", -60.0, 80.0, "pitch; positive tilts down"),
    degrees_param<&EyeMount::yaw_rad>("yaw_deg", -180.0, 180.0, "yaw; positive looks left"),
    rcs::param<&EyeMount::baseline_m>("baseline_m", "m", 0.01, 2.0,
                                      "the right camera, along the left one's own -y"),
};

// [left_eye] and [right_eye] fill elements of `eyes`, which rcs::section cannot name: their read,
// describe and keys functions are written here over the rows.
template <std::size_t Eye>
bool read_eye(const rcs::Section<CameraRigConfig>&, const rcs::ConfigTable& t, CameraRigConfig& c,
              rcs::ConfigError& error) {
  for (const rcs::Param<EyeMount>& row : kEyeParams) {
    if (!row.read(row, t, c.eyes[Eye], error))
      return false;
  }
  return true;
}

template <std::size_t Eye>
void describe_eye(const rcs::Section<CameraRigConfig>& section, const CameraRigConfig& c,
                  std::vector<rcs::ParamDoc>& out) {
  for (const rcs::Param<EyeMount>& row : kEyeParams) {
    out.push_back(rcs::ParamDoc{std::string(section.name) + "." + std::string(row.key),
                                std::string(row.unit), row.range_text(row),
                                row.value_text(row, c.eyes[Eye]), std::string(row.meaning)});
  }
}

void eye_keys(const rcs::Section<CameraRigConfig>&, std::vector<std::string_view>& out) {
  for (const rcs::Param<EyeMount>& row : kEyeParams)
    out.push_back(row.key);
}

template <std::size_t Eye>
constexpr rcs::Section<CameraRigConfig> eye_section(std::string_view name) {
  return rcs::Section<CameraRigConfig>{name,           kEyeParams,         std::size(kEyeParams),
                                       &read_eye<Eye>, &describe_eye<Eye>, &eye_keys};
}

constexpr rcs::Section<CameraRigConfig> kCameraRigParams[] = {
    rcs::section<CameraRigConfig>("image", kImageParams),
    rcs::section<CameraRigConfig>("lens", kLensParams),
    rcs::section<CameraRigConfig>("render", kRenderParams),
    eye_section<0>("left_eye"),
    eye_section<1>("right_eye"),
};

}  // namespace

CameraRigConfig default_camera_rig() {
  return CameraRigConfig{};
}

std::span<const rcs::Section<CameraRigConfig>> camera_rig_params() {
  return kCameraRigParams;
}

bool parse_camera_rig(std::string_view text, const std::string& source_name, CameraRigConfig& out,
                      rcs::ConfigError& error) {
  CameraRigConfig c = default_camera_rig();
  if (!rcs::parse_params(text, source_name, camera_rig_params(), c, error))
    return false;
  out = c;
  return true;
}

bool load_camera_rig(const std::string& path, CameraRigConfig& out, rcs::ConfigError& error) {
  CameraRigConfig c = default_camera_rig();
  if (!rcs::load_params(path, camera_rig_params(), c, error))
    return false;
  out = c;
  return true;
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
