// The simulator's stereo renderer (DESIGN.md sections 3, 5 and 8; paper section 3.1.1: stereo
// pairs from each eye): ray casts every pixel of an eye's left and right cameras into the World
// at the vehicle pose. The ground (height field plus vegetation, so tall grass stands up like an
// obstacle for stereo) is marched in the horizontal plane a grid cell at a time, skipping
// blocks the ray passes above; objects are hit exactly through the ObjectIndex. Shading: material
// or object colour, world-anchored texture noise (both cameras see the same texture at the same
// world point, which stereo matching needs), Lambert sun plus ambient, sky beyond max range.
// Ground truth (depth along the optical axis, surface label) is a separate output for tests and
// benchmarks, never sent to the controller. Everything is sized in open(); rendering allocates
// nothing, so it runs in lockstep beside the controller's counted cycles.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera/frame.hpp"
#include "sim/camera/camera_rig.hpp"
#include "sim/world/world.hpp"

namespace traverse::sim {

// The vehicle's pose in the world: x east, y north, z of the body origin (ground level), yaw
// counter-clockwise from east, pitch nose up positive, roll right side down positive (the
// VehicleState conventions).
struct VehiclePose {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;
  double pitch = 0.0;
  double roll = 0.0;
};

// What a pixel sees: a ground material (Material's values), an object part, or the sky.
enum class PixelLabel : std::uint8_t {
  kShortGrass = 0,
  kTallGrass,
  kDirtRoad,
  kMulchPath,
  kLimePath,
  kMud,
  kTrunk = 16,
  kCanopy,
  kBush,
  kRock,
  kFence,
  kSky = 255,
};
constexpr PixelLabel label_of(Material m) {
  return static_cast<PixelLabel>(m);
}
const char* to_string(PixelLabel label);

// Ground truth for one camera, row-major, width x height.
struct CameraTruth {
  std::vector<float> depth;  // metres along the optical axis; 0 for the sky
  std::vector<PixelLabel> label;

  float depth_at(int u, int v, int width) const {
    return depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(u)];
  }
  PixelLabel label_at(int u, int v, int width) const {
    return label[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(u)];
  }
};

// A camera's world pose from the vehicle pose and its mounting.
CameraPose camera_in_world(const VehiclePose& vehicle, const CameraPose& mount);

class StereoRenderer {
 public:
  StereoRenderer() = default;
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  // Start-up: keeps references to `world` and `rig` (both must outlive the renderer), builds the
  // surface grid (heights plus vegetation), its block maxima (12.8, 3.2 and 0.4 m), the per-pixel
  // ray table and the owned output images and truth buffers. The world must not change afterwards.
  bool open(const World& world, const CameraRig& rig, std::string& error);
  bool ready() const { return world_ != nullptr; }
  const CameraRig& rig() const { return *rig_; }
  drivers::camera::ImageFormat format() const;

  // Renders eye `eye` at `pose` and time `t_s` (the sky's light change) into two BGR8 images of
  // the rig's size (e.g. a FrameRing slot); truth outputs may be null. False when an image does
  // not match. Allocation-free; const, so several sources may share one renderer.
  bool render_into(const VehiclePose& pose, double t_s, std::size_t eye,
                   drivers::camera::Image& left, drivers::camera::Image& right,
                   CameraTruth* left_truth, CameraTruth* right_truth) const;
  // The same into the renderer's own images and truth (for tests, benchmarks and recordings).
  bool render(const VehiclePose& pose, double t_s, std::size_t eye);

  const drivers::camera::Image& image(std::size_t side) const { return images_[side]; }
  const CameraTruth& truth(std::size_t side) const { return truth_[side]; }

  // One camera (side of `eye`) at `pose`: BGR8 into `out`, truth optional. Allocation-free.
  void render_camera(const VehiclePose& pose, double t_s, std::size_t eye, std::size_t side,
                     drivers::camera::Image& out, CameraTruth* truth) const;

  // Block sizes (in grid cells) of the height maxima the ground march skips with, coarse first.
  static constexpr std::size_t kLevels = 3;
  static constexpr int kLevelCells[kLevels] = {128, 32, 4};

 private:
  struct Hit {
    double t = 0.0;  // ray parameter; the ray's forward (optical) component is 1, so t is depth
    std::array<double, 3> normal{0, 0, 1};
    PixelLabel label = PixelLabel::kSky;
    double tex_u = 0.0;  // world-anchored texture coordinates (metres)
    double tex_v = 0.0;
  };
  bool trace(const std::array<double, 3>& o, const std::array<double, 3>& d, double t_max,
             Hit& hit) const;
  bool march_ground(const std::array<double, 3>& o, const std::array<double, 3>& d, double t_max,
                    double& t_hit) const;
  double surface(double x, double y) const;
  std::array<double, 3> surface_normal(double x, double y) const;
  Material ground_material(double x, double y) const;

  const World* world_ = nullptr;
  const CameraRig* rig_ = nullptr;
  GridGeometry geometry_;
  std::vector<float> surface_;  // ground height plus vegetation height at each node
  struct BlockLevel {
    double size_m = 0.0;
    std::size_t cols = 0;
    std::size_t rows = 0;
    std::vector<float> max;  // highest surface node of each block
  };
  BlockLevel levels_[kLevels];
  std::vector<double> tree_base_;
  std::vector<double> bush_base_;
  std::vector<double> rock_base_;
  double surface_max_ = 0.0;
  std::vector<float> rays_;  // per pixel: normalised undistorted (x, y)
  std::vector<std::uint8_t> pixels_[2];
  drivers::camera::Image images_[2];
  CameraTruth truth_[2];
};

}  // namespace traverse::sim
