// The simulator's stereo renderer (DESIGN.md sections 3, 5 and 8; paper section 3.1.1: stereo
// pairs from each eye): ray casts every pixel of an eye's left and right cameras into the World
// at the vehicle pose. The ground (height field plus vegetation, so tall grass stands up like an
// obstacle for stereo) is marched through a max-height pyramid, skipping blocks the ray passes
// above, rays of 8x8 pixel tiles together as far as they are all clear, and the crossing of a
// cell's bilinear patch is solved exactly; objects are hit exactly, the candidates coming from
// per-frame lists of the objects whose projected bounding box covers each 16x16 pixel tile.
// Shading: material or object colour, world-anchored texture noise (both cameras see the same
// texture at the same world point, which stereo matching needs), Lambert sun plus ambient, sky
// beyond max range. Ground truth (depth along the optical axis, surface label) is a separate output
// for tests and benchmarks, never sent to the controller. Everything is sized in open(); rendering
// allocates nothing, so it runs in lockstep beside the controller's counted cycles.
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
  // The rendered ground surface (height plus vegetation, bilinear on the grid), for tests.
  double surface_height(double x, double y) const { return surface(x, y); }
  const CameraTruth& truth(std::size_t side) const { return truth_[side]; }

  // One camera (side of `eye`) at `pose`: BGR8 into `out`, truth optional. Allocation-free.
  void render_camera(const VehiclePose& pose, double t_s, std::size_t eye, std::size_t side,
                     drivers::camera::Image& out, CameraTruth* truth) const;

  // Which algorithm renders. kFast (the default): the pyramid march and the per-tile object
  // lists. kReference: the original per-pixel march (steps of one cell, skipping kLevelCells
  // blocks, regula falsi) and the ObjectIndex walk, kept so that tests can compare the two.
  enum class Path : std::uint8_t { kFast, kReference };
  void set_path(Path path) { path_ = path; }
  Path path() const { return path_; }

  // Block sizes (in grid cells) of the height maxima the reference march skips with, coarse first.
  static constexpr std::size_t kLevels = 3;
  static constexpr int kLevelCells[kLevels] = {128, 32, 4};
  // The fast march's pyramid: level k holds the highest node of each 2^k x 2^k cell block
  // (level 0, single cells, is read from the nodes themselves).
  static constexpr int kPyramidLevels = 8;
  // Image tiles for the per-frame object lists, and how many objects a tile lists before it
  // falls back to the ObjectIndex walk.
  static constexpr int kTilePx = 16;
  static constexpr std::size_t kTileCapacity = 32;
  // Ray bundles: the rays of a kBundlePx square tile are marched together (through their
  // bounding frustum) as far as they are all above the ground; each ray then marches alone.
  static constexpr int kBundlePx = 8;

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
  // `start_level`: the march may begin at this level (every higher level's block around the
  // lens is taller than the lens, so its test would fail for any ray); `lens_buried`: the lens
  // is inside vegetation. Both per frame (camera_start_level).
  bool march_pyramid(const std::array<double, 3>& o, const std::array<double, 3>& d, double t_max,
                     double t_start, int start_level, bool lens_buried, double& t_hit) const;
  // Per frame: for each kBundlePx tile, a depth up to which all its rays are above the ground.
  void fill_safe_depths(const CameraPose& cam, double max_depth) const;
  bool box_above_ground(double x0, double y0, double x1, double y1, double z) const;
  int camera_start_level(const std::array<double, 3>& o) const;
  // `grid`: the ray's origin and direction in grid cells (x0, y0, dx, dy).
  bool cell_crossing(std::size_t c, std::size_t r, const std::array<double, 3>& o,
                     const std::array<double, 3>& d, const std::array<double, 4>& grid, double t0,
                     double t1, double& t_hit) const;
  void ground_hit(const std::array<double, 3>& o, const std::array<double, 3>& d, double tg,
                  Hit& hit) const;
  // Tests one object; on a hit nearer than `best` updates best and hit.
  void hit_object(const ObjectRef& ref, const std::array<double, 3>& o,
                  const std::array<double, 3>& d, double& best, Hit& hit) const;
  // The fast path's trace: candidates from tile `tile`'s list.
  bool trace_tile(const std::array<double, 3>& o, const std::array<double, 3>& d, double t_max,
                  std::size_t tile, double t_start, int start_level, bool lens_buried,
                  Hit& hit) const;
  void fill_tiles(const CameraPose& cam, double max_range) const;
  double surface(double x, double y) const;
  std::array<double, 3> surface_normal(double x, double y) const;
  Material ground_material(double x, double y) const;

  const World* world_ = nullptr;
  const CameraRig* rig_ = nullptr;
  GridGeometry geometry_;
  double inv_cell_ = 10.0;
  std::vector<float> surface_;  // ground height plus vegetation height at each node
  struct BlockLevel {
    double size_m = 0.0;
    std::size_t cols = 0;
    std::size_t rows = 0;
    std::vector<float> max;  // highest surface node of each block
  };
  BlockLevel levels_[kLevels];
  struct PyramidLevel {
    std::size_t cols = 0;
    std::size_t rows = 0;
    std::vector<float> max;
  };
  PyramidLevel pyramid_[kPyramidLevels];
  // World bounding box of every object (trees: trunk and canopy together), for the tile lists.
  struct ObjectBox {
    ObjectRef ref;
    std::array<double, 3> lo;
    std::array<double, 3> hi;
  };
  std::vector<ObjectBox> boxes_;
  std::size_t tiles_x_ = 0;
  std::size_t tiles_y_ = 0;
  std::vector<float> tile_bounds_;      // per tile: min/max of the rays' xn, then of yn
  std::vector<float> tile_col_bounds_;  // per tile column: xn min, max over its pixels
  std::vector<float> tile_row_bounds_;  // per tile row: yn min, max
  // Per-frame scratch of the fast path (render_camera is const but not reentrant: one thread
  // renders at a time, as in lockstep). A count above kTileCapacity means "walk the index".
  mutable std::vector<std::uint32_t> tile_count_;
  struct TileEntry {
    ObjectRef ref;
    double t_min = 0.0;  // nearest depth of the object's box: no hit behind a nearer one
  };
  mutable std::vector<TileEntry> tile_refs_;
  std::vector<std::uint8_t> standing_;  // per cell: a corner's vegetation may stand (> 9 cm)
  std::size_t bundles_x_ = 0;
  std::vector<float> bundle_bounds_;         // per bundle tile: xn min, max, yn min, max
  mutable std::vector<double> bundle_safe_;  // per frame: the bundle's ground-free depth
  Path path_ = Path::kFast;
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
