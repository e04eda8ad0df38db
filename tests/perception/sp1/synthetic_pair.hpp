// Test helper for the SP1 node tests (paper section 3.1.1): an exactly ray-cast rectified stereo
// pair of a flat textured ground with a box on it, seen by a camera 1.2 m up pitched 20 degrees
// down, and a frame source that hands out that pair (grey, or as BGR with a colour tint).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "drivers/camera/frame_source.hpp"
#include "perception/sp1/sp1_node.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception::synthetic {

namespace camera = drivers::camera;

constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr rcs::Nanos kStep = 200 * rcs::kNanosPerMilli;  // 5 Hz
const CameraModel kCamera{300.0, 159.5, 119.5, 0.2};
const MountingPose kMount{0.0, 0.0, 1.2, 0.0, 0.35, 0.0};  // 1.2 m up, pitched 20 degrees down

// The box, in the vehicle frame.
constexpr double kBoxX0 = 4.0, kBoxX1 = 4.6, kBoxY = 0.4, kBoxTop = 0.5;

inline double hash01(int x, int y, int z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^
                    static_cast<std::uint32_t>(y) * 19349663u ^
                    static_cast<std::uint32_t>(z) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<double>(h & 0xFFFF) / 65535.0;
}

// Trilinear value noise: a texture fixed to the surfaces, so both views see the same pattern.
inline double noise(double x, double y, double z, double cell) {
  const double fx = x / cell, fy = y / cell, fz = z / cell;
  const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy)),
            iz = static_cast<int>(std::floor(fz));
  const double tx = fx - ix, ty = fy - iy, tz = fz - iz;
  double v = 0.0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        v += hash01(ix + dx, iy + dy, iz + dz) * (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) *
             (dz ? tz : 1 - tz);
  return v;
}

// Nearest hit of the ray origin + t * dir with the ground (z = 0) or the box; false for sky.
inline bool cast(const Point3& o, const Point3& d, bool with_box, Point3& hit) {
  double best = 1e30;
  if (d.z < -1e-9)
    best = -o.z / d.z;
  if (with_box) {
    const double lo[3] = {kBoxX0, -kBoxY, 0.0}, hi[3] = {kBoxX1, kBoxY, kBoxTop};
    const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
    double t0 = 0.0, t1 = 1e30;
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (std::fabs(dd[a]) < 1e-12) {
        miss = oo[a] < lo[a] || oo[a] > hi[a];
        continue;
      }
      double ta = (lo[a] - oo[a]) / dd[a], tb = (hi[a] - oo[a]) / dd[a];
      if (ta > tb)
        std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1;
    }
    if (!miss && t0 > 0.0 && t0 < best)
      best = t0;
  }
  if (best >= 1e29)
    return false;
  hit = {o.x + best * d.x, o.y + best * d.y, o.z + best * d.z};
  return true;
}

// One rectified view: the left camera, or the right one B to the optical +x side.
inline std::vector<std::uint8_t> render(bool right_eye, bool with_box) {
  const Reprojector frame(kCamera, kMount, 1, 1, 100.0);
  const Point3 centre = frame.to_vehicle({right_eye ? kCamera.baseline_m : 0.0, 0.0, 0.0});
  const Point3 origin = frame.to_vehicle({0.0, 0.0, 0.0});
  std::vector<std::uint8_t> image(static_cast<std::size_t>(kWidth) * kHeight, 0);
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const Point3 p = frame.to_vehicle(
          {(u - kCamera.cx) / kCamera.focal_px, (v - kCamera.cy) / kCamera.focal_px, 1.0});
      const Point3 dir{p.x - origin.x, p.y - origin.y, p.z - origin.z};
      Point3 hit;
      if (!cast(centre, dir, with_box, hit))
        continue;  // sky: flat, no texture, no match
      const double t = 0.65 * noise(hit.x, hit.y, hit.z, 0.05) +
                       0.35 * noise(hit.x + 7.0, hit.y + 3.0, hit.z, 0.017);
      image[static_cast<std::size_t>(v) * kWidth + u] = static_cast<std::uint8_t>(20 + 215 * t);
    }
  return image;
}

// A frame source over one fixed pair in memory; can drop the next pair on request.
class PairSource final : public camera::FrameSource {
 public:
  // Grey pair; with `bgr`, each grey value v becomes (v, v, v) so that its luma is v again; with
  // `tint` too, (B, G, R) = (v / 4, v, v / 2): three different channels whose luma still grows
  // with v, so both eyes still match.
  PairSource(std::vector<std::uint8_t> left, std::vector<std::uint8_t> right, bool bgr = false,
             bool tint = false)
      : left_(std::move(left)), right_(std::move(right)) {
    if (!bgr)
      return;
    format_.format = camera::PixelFormat::kBgr8;
    for (auto* image : {&left_, &right_}) {
      std::vector<std::uint8_t> colour(image->size() * 3);
      for (std::size_t i = 0; i < image->size(); ++i) {
        const std::uint8_t v = (*image)[i];
        colour[3 * i] = tint ? static_cast<std::uint8_t>(v / 4) : v;
        colour[3 * i + 1] = v;
        colour[3 * i + 2] = tint ? static_cast<std::uint8_t>(v / 2) : v;
      }
      *image = std::move(colour);
    }
  }
  // The left image as handed out (grey, or BGR rows of 3 * kWidth bytes).
  const std::vector<std::uint8_t>& left_image() const { return left_; }
  bool open(camera::OpenError&) override { return true; }
  camera::GrabResult grab(camera::StereoFrame& out) override {
    ++sequence_;
    if (fail_next_) {
      fail_next_ = false;
      ++counters_.dropped;
      ++counters_.read_errors;
      return {camera::GrabStatus::kError, camera::GrabError::kRead};
    }
    camera::copy_into(left_.data(), format_.stride(), kWidth, kHeight, format_.format, out.left);
    camera::copy_into(right_.data(), format_.stride(), kWidth, kHeight, format_.format, out.right);
    out.sequence = sequence_;
    out.timestamp = static_cast<rcs::Nanos>(sequence_) * kStep;
    ++counters_.frames;
    return {camera::GrabStatus::kFrame, camera::GrabError::kNone};
  }
  void close() override {}
  const camera::ImageFormat& format() const override { return format_; }
  const camera::FrameCounters& counters() const override { return counters_; }
  void fail_next() { fail_next_ = true; }

 private:
  std::vector<std::uint8_t> left_, right_;
  camera::ImageFormat format_{kWidth, kHeight, camera::PixelFormat::kGrey8};
  camera::FrameCounters counters_;
  std::uint64_t sequence_ = 0;
  bool fail_next_ = false;
};

// The SP1 configuration for this scene.
inline Sp1Config test_config() {
  Sp1Config c;
  // PairSource repeats one pair by design: a frozen camera by construction (sp1_node_test checks
  // the frozen-camera check itself).
  c.frozen_check = false;
  c.matcher.num_disparities = 48;  // nearest ground (bottom row, 1.7 m deep) is 36 px
  c.matcher.window_size = 9;
  c.camera = kCamera;
  c.mount = kMount;
  c.max_range_m = 12.0;
  // At this resolution a row of the box's front face 4 m out is 1.3 cm high: under the default
  // 2 cm ground tolerance and 0.5 slope over the 5 cm minimum run, the ground reference would
  // creep up the face row by row. Thresholds below one row's height see the face.
  c.obstacles.labeler.ground_tolerance_m = 0.005;
  c.obstacles.labeler.min_run_m = 0.01;
  c.obstacles.cells.max_x_m = 8.0;
  c.obstacles.cells.half_width_m = 4.0;
  return c;
}

}  // namespace traverse::perception::synthetic
