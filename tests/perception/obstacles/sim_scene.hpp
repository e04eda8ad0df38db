// Test helper: one rendered simulator frame (sim/camera) turned into SP1's vehicle-frame points,
// through the real matcher and reprojection or from the renderer's true depth, for the obstacle
// and negative-obstacle tests on rendered scenes (paper section 3.1.1). One eye 1 m up, 0.35 m
// ahead of the vehicle origin, pitched 12 degrees down, as the sim rig; the vehicle at `pose`
// (default the origin, facing +x). Test code: allocates freely.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/reprojection.hpp"
#include "perception/stereo/sgm_matcher.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/camera/stereo_renderer.hpp"
#include "sim/world/world.hpp"

namespace traverse::perception::testing {

inline constexpr double kRigPitch = 12.0 * std::numbers::pi / 180.0;  // the sim rig's pitch

enum class Source { kTrueDepth, kMatcher };

// Flat short grass without vegetation, x from -10 to 70 m, y within 40 m; `slope` > 0 tilts the
// ground up (rise over run) from x = 3 m on.
inline std::unique_ptr<sim::World> flat_world(double slope = 0.0) {
  auto w = std::make_unique<sim::World>();
  w->reset(sim::GridGeometry{-10.0, -40.0, 0.1, 801, 801}, sim::Material::kShortGrass, 7);
  if (slope > 0.0) {
    const sim::GridGeometry& g = w->geometry();
    for (std::size_t r = 0; r < g.rows; ++r)
      for (std::size_t c = 0; c < g.cols; ++c) {
        const double x = g.x_min + g.cell * static_cast<double>(c);
        w->heights().at(c, r) = static_cast<float>(std::max(0.0, x - 3.0) * slope);
      }
  }
  return w;
}

// The matcher's disparity error on short-grass pixels against the renderer's depth (pixels):
// median absolute error, robust sigma (1.4826 x median absolute deviation), share beyond 1 px.
struct DisparityError {
  double median_abs_px = 0.0;
  double sigma_px = 0.0;
  double outliers = 0.0;
};

class SimScene {
 public:
  SimScene(std::unique_ptr<sim::World> world, int width, int height,
           const sim::VehiclePose& pose = {})
      : world_(std::move(world)) {
    world_->index_objects();
    sim::CameraRigConfig c = sim::default_camera_rig();
    c.width = width;
    c.height = height;
    c.eyes[0] = sim::EyeMount{"test", 0.35, 0.0, 1.0, 0.0, kRigPitch, 0.0, 0.12};
    rig_ = std::make_unique<sim::CameraRig>(c);
    std::string error;
    EXPECT_TRUE(renderer_.open(*world_, *rig_, error)) << error;
    EXPECT_TRUE(renderer_.render(pose, 0.0, 0));
    reprojector_ = std::make_unique<Reprojector>(camera(), mount(), width, height, 20.0);
  }

  // Renders the frame again with the vehicle at `pose`: one world, many frames.
  void move_to(const sim::VehiclePose& pose) { EXPECT_TRUE(renderer_.render(pose, 0.0, 0)); }

  int width() const { return rig_->width(); }
  int height() const { return rig_->height(); }
  CameraModel camera() const { return CameraModel{rig_->focal_px(), rig_->cx(), rig_->cy(), 0.12}; }
  static MountingPose mount() { return MountingPose{0.35, 0.0, 1.0, 0.0, kRigPitch, 0.0}; }
  const sim::CameraTruth& truth() const { return renderer_.truth(sim::kLeftCamera); }

  // The true surface point seen at pixel (u, v), in the vehicle frame; false where the renderer
  // saw nothing (sky).
  bool true_point(int u, int v, Point3& out) const {
    const double d = truth().depth_at(u, v, width());
    if (d <= 0.0)
      return false;
    out = reprojector_->to_vehicle(Point3{(u - rig_->cx()) / rig_->focal_px() * d,
                                          (v - rig_->cy()) / rig_->focal_px() * d, d});
    return true;
  }

  // The frame's points. With the matcher, `error` (if given) receives its disparity error;
  // `matcher` (if given) replaces the block matcher's defaults below, and its method picks the
  // block or the semi-global matcher.
  std::vector<VehiclePoint> points(Source source, DisparityError* error = nullptr,
                                   const MatcherParams* matcher = nullptr) const {
    const int w = width(), h = height();
    std::vector<VehiclePoint> points;
    if (source == Source::kTrueDepth) {
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          Point3 p;
          if (truth().depth_at(u, v, w) > 20.0 || !true_point(u, v, p))
            continue;
          points.push_back(VehiclePoint{static_cast<float>(p.x), static_cast<float>(p.y),
                                        static_cast<float>(p.z), static_cast<std::uint16_t>(u),
                                        static_cast<std::uint16_t>(v)});
        }
      return points;
    }
    std::vector<std::uint8_t> grey[2];
    for (std::size_t side = 0; side < 2; ++side) {
      const drivers::camera::Image& im = renderer_.image(side);
      grey[side].resize(static_cast<std::size_t>(w) * h);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const std::uint8_t* p = im.row(v) + 3 * u;  // BT.601 luma, as the SP1 node
          grey[side][static_cast<std::size_t>(v) * w + u] =
              static_cast<std::uint8_t>((p[0] * 1868 + p[1] * 9617 + p[2] * 4899 + 8192) >> 14);
        }
    }
    MatcherParams mp;
    mp.num_disparities = w >= 512 ? 64 : (w >= 256 ? 32 : 16);
    mp.window_size = w >= 512 ? 9 : (w >= 256 ? 7 : 5);
    if (matcher != nullptr)
      mp = *matcher;
    std::vector<std::int16_t> disparity(static_cast<std::size_t>(w) * h);
    const GreyView left{grey[0].data(), w, h, w}, right{grey[1].data(), w, h, w};
    if (mp.method == MatcherMethod::kSemiGlobal) {
      SgmMatcher sgm(w, h, mp);
      EXPECT_TRUE(sgm.ready()) << sgm.why();
      sgm.match(left, right, DisparityView{disparity.data(), w, h, w});
    } else {
      DisparityMatcher block(w, h, mp);
      EXPECT_TRUE(block.ready()) << block.why();
      block.match(left, right, DisparityView{disparity.data(), w, h, w});
    }
    const int n = reprojector_->reproject(DisparityView{disparity.data(), w, h, w});
    points.assign(reprojector_->points().begin(), reprojector_->points().begin() + n);
    if (error != nullptr)
      *error = disparity_error(disparity);
    return points;
  }

 private:
  DisparityError disparity_error(const std::vector<std::int16_t>& disparity) const {
    const int w = width(), h = height();
    std::vector<double> errors;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const std::int16_t d = disparity[static_cast<std::size_t>(v) * w + u];
        const double depth = truth().depth_at(u, v, w);
        if (d <= 0 || depth <= 0.0 || truth().label_at(u, v, w) != sim::PixelLabel::kShortGrass)
          continue;
        errors.push_back(static_cast<double>(d) / kDisparityScale -
                         rig_->focal_px() * 0.12 / depth);
      }
    DisparityError r;
    if (errors.empty())
      return r;
    const auto median = [](std::vector<double> x) {
      std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
      return x[x.size() / 2];
    };
    const double m = median(errors);
    std::vector<double> dev, abs_err;
    int outliers = 0;
    for (double e : errors) {
      dev.push_back(std::abs(e - m));
      abs_err.push_back(std::abs(e));
      outliers += std::abs(e) > 1.0;
    }
    r.median_abs_px = median(abs_err);
    r.sigma_px = 1.4826 * median(dev);
    r.outliers = static_cast<double>(outliers) / static_cast<double>(errors.size());
    return r;
  }

  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::CameraRig> rig_;
  sim::StereoRenderer renderer_;
  std::unique_ptr<Reprojector> reprojector_;  // reproject() fills its own point buffer
};

}  // namespace traverse::perception::testing
