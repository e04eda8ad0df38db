#include "sim/camera/stereo_renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "sim/world/ray_cylinder.hpp"

namespace traverse::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinT = 1e-6;
constexpr double kStandingVegetationM = 0.1;
constexpr int kBundleStartLevel = 2;  // above this, a ground hit is on the vegetation

struct Look {
  Rgb colour;
  double amplitude;  // texture contrast, relative brightness
  double scale_m;    // wavelength of the texture's first octave
};

// Object colours: bark, foliage, bush, rock, the orange plastic fence of paper figure 7.
constexpr Look kTrunkLook{{90, 65, 45}, 0.35, 0.12};
constexpr Look kCanopyLook{{40, 85, 30}, 0.45, 0.3};
constexpr Look kBushLook{{50, 100, 35}, 0.45, 0.2};
constexpr Look kRockLook{{125, 120, 112}, 0.35, 0.15};
constexpr Look kFenceLook{{240, 110, 20}, 0.4, 0.1};

Look look_of(PixelLabel label) {
  switch (label) {
    case PixelLabel::kTrunk:
      return kTrunkLook;
    case PixelLabel::kCanopy:
      return kCanopyLook;
    case PixelLabel::kBush:
      return kBushLook;
    case PixelLabel::kRock:
      return kRockLook;
    case PixelLabel::kFence:
      return kFenceLook;
    default: {
      const MaterialProperties& p = material_properties(static_cast<Material>(label));
      return {p.colour, p.texture_amplitude, p.texture_scale_m};
    }
  }
}

// Fractal value noise at a world point whose octaves fade out as their wavelength approaches the
// pixel's footprint (a cheap, continuous stand-in for a lens's averaging, so distant texture
// greys out instead of aliasing differently in the two cameras). In about [-1, 1].
constexpr int kOctaves = 5;
using NoiseCaches = std::array<ValueNoise::CellCache, kOctaves>;

// `caches`: one lattice cell per octave kept from the previous pixel (the same values).
double texture(const ValueNoise& noise, double u, double v, double scale, double footprint,
               NoiseCaches* caches) {
  // Octave i's wavelength is scale / 2^i exactly, so one division serves all of them.
  const double inv_scale = 1.0 / scale;
  const double scale_over_footprint = scale / footprint;
  double sum = 0.0;
  double norm = 0.0;
  double amplitude = 1.0;
  double octave = 1.0;  // 2^i
  double inv_octave = 1.0;
  for (int i = 0; i < kOctaves; ++i) {
    const double w = std::clamp(scale_over_footprint * inv_octave * 0.5 - 1.0, 0.0, 1.0);
    if (w > 0.0) {
      const double offset = 17.31 * i;
      const double x = u * inv_scale * octave + offset;
      const double y = v * inv_scale * octave - offset;
      sum += amplitude * w *
             (caches != nullptr ? noise.at_cached(x, y, (*caches)[static_cast<std::size_t>(i)])
                                : noise.at_inline(x, y));
    }
    norm += amplitude;
    amplitude *= 0.65;
    octave *= 2.0;
    inv_octave *= 0.5;
  }
  return 1.8 * sum / norm;
}

// Entry into a cylinder in front of the camera; `cap` tells whether through a flat end. A camera
// inside the cylinder draws nothing of it.
bool ray_enters_cylinder(const std::array<double, 3>& o, const std::array<double, 3>& d, double cx,
                         double cy, double r, double z0, double z1, double& t_hit, bool& cap) {
  CylinderSpan span;
  if (!ray_cylinder(o, d, cx, cy, r, z0, z1, span) || span.t_in < kMinT)
    return false;
  t_hit = span.t_in;
  cap = span.through_cap;
  return true;
}

}  // namespace

const char* to_string(PixelLabel label) {
  switch (label) {
    case PixelLabel::kTrunk:
      return "trunk";
    case PixelLabel::kCanopy:
      return "canopy";
    case PixelLabel::kBush:
      return "bush";
    case PixelLabel::kRock:
      return "rock";
    case PixelLabel::kFence:
      return "fence";
    case PixelLabel::kSky:
      return "sky";
    default:
      break;
  }
  const auto m = static_cast<std::size_t>(label);
  return m < kMaterialCount ? material_properties(static_cast<Material>(m)).name.data() : "?";
}

CameraPose camera_in_world(const VehiclePose& vehicle, const CameraPose& mount) {
  // Nose-up pitch is a negative rotation about the body's y (left) axis.
  const std::array<double, 9> rv = rotation_zyx(vehicle.yaw, -vehicle.pitch, vehicle.roll);
  CameraPose p;
  p.rotation = multiply(rv, mount.rotation);
  const std::array<double, 3>& m = mount.position;
  p.position = {vehicle.x + rv[0] * m[0] + rv[1] * m[1] + rv[2] * m[2],
                vehicle.y + rv[3] * m[0] + rv[4] * m[1] + rv[5] * m[2],
                vehicle.z + rv[6] * m[0] + rv[7] * m[1] + rv[8] * m[2]};
  return p;
}

bool StereoRenderer::open(const World& world, const CameraRig& rig, std::string& error) {
  world_ = nullptr;
  const GridGeometry& g = world.geometry();
  if (g.cols < 2 || g.rows < 2) {
    error = "stereo renderer: the world has no grid";
    return false;
  }
  if (rig.width() <= 0 || rig.height() <= 0 || rig.width() > 8192 || rig.height() > 8192) {
    error = "stereo renderer: invalid image size";
    return false;
  }
  rig_ = &rig;
  geometry_ = g;
  inv_cell_ = 1.0 / g.cell;
  surface_.assign(g.cols * g.rows, 0.0f);
  surface_max_ = -kInf;
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t c = 0; c < g.cols; ++c) {
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      const double s = world.height(x, y) + world.vegetation_height(x, y);
      surface_[g.index(c, r)] = static_cast<float>(s);
      surface_max_ = std::max(surface_max_, s);
    }
  }
  // Block b of a level spans nodes b*B .. b*B+B: the shared edge nodes bound the bilinear
  // surface inside it. Fine blocks are built from the nodes, coarse ones from the fine ones.
  for (std::size_t level = 0; level < kLevels; ++level) {
    BlockLevel& l = levels_[level];
    const auto block = static_cast<std::size_t>(kLevelCells[level]);
    l.size_m = g.cell * static_cast<double>(block);
    l.cols = (g.cols - 2) / block + 1;
    l.rows = (g.rows - 2) / block + 1;
    l.max.assign(l.cols * l.rows, -std::numeric_limits<float>::infinity());
    for (std::size_t br = 0; br < l.rows; ++br) {
      for (std::size_t bc = 0; bc < l.cols; ++bc) {
        float m = -std::numeric_limits<float>::infinity();
        for (std::size_t r = br * block; r <= std::min(br * block + block, g.rows - 1); ++r) {
          for (std::size_t c = bc * block; c <= std::min(bc * block + block, g.cols - 1); ++c)
            m = std::max(m, surface_[g.index(c, r)]);
        }
        l.max[br * l.cols + bc] = m;
      }
    }
  }
  // Cells whose vegetation is short at all four corners: their bilinear vegetation stays below
  // the standing threshold, so ground_material needs no height lookups there.
  {
    std::vector<std::uint8_t> tall(g.cols * g.rows, 0);
    for (std::size_t r = 0; r < g.rows; ++r) {
      for (std::size_t c = 0; c < g.cols; ++c) {
        const double bare = world.height(g.x_min + g.cell * static_cast<double>(c),
                                         g.y_min + g.cell * static_cast<double>(r));
        tall[g.index(c, r)] = surface_[g.index(c, r)] - bare > kStandingVegetationM - 0.01;
      }
    }
    standing_.assign((g.cols - 1) * (g.rows - 1), 0);
    for (std::size_t r = 0; r + 1 < g.rows; ++r) {
      for (std::size_t c = 0; c + 1 < g.cols; ++c) {
        const std::size_t n = g.index(c, r);
        standing_[r * (g.cols - 1) + c] = static_cast<std::uint8_t>(
            tall[n] | tall[n + 1] | tall[n + g.cols] | tall[n + g.cols + 1]);
      }
    }
  }
  // The pyramid: level 1 from the nodes, each further level from the one below (block b of level
  // k spans cells b*2^k .. b*2^k + 2^k and the nodes on its edges).
  const std::size_t cells_x = g.cols - 1;
  const std::size_t cells_y = g.rows - 1;
  for (int k = 1; k < kPyramidLevels; ++k) {
    PyramidLevel& l = pyramid_[k];
    const std::size_t block = std::size_t{1} << k;
    l.cols = (cells_x + block - 1) / block;
    l.rows = (cells_y + block - 1) / block;
    l.max.assign(l.cols * l.rows, -std::numeric_limits<float>::infinity());
    for (std::size_t br = 0; br < l.rows; ++br) {
      for (std::size_t bc = 0; bc < l.cols; ++bc) {
        float m = -std::numeric_limits<float>::infinity();
        if (k == 1) {
          for (std::size_t r = br * 2; r <= std::min(br * 2 + 2, g.rows - 1); ++r) {
            for (std::size_t c = bc * 2; c <= std::min(bc * 2 + 2, g.cols - 1); ++c)
              m = std::max(m, surface_[g.index(c, r)]);
          }
        } else {
          const PyramidLevel& f = pyramid_[k - 1];
          for (std::size_t r = br * 2; r < std::min(br * 2 + 2, f.rows); ++r) {
            for (std::size_t c = bc * 2; c < std::min(bc * 2 + 2, f.cols); ++c)
              m = std::max(m, f.max[r * f.cols + c]);
          }
        }
        l.max[br * l.cols + bc] = m;
      }
    }
  }
  // Object bases, so that rays need no height lookups per candidate.
  tree_base_.clear();
  bush_base_.clear();
  rock_base_.clear();
  for (const Tree& t : world.trees())
    tree_base_.push_back(world.height(t.x, t.y));
  for (const Bush& b : world.bushes())
    bush_base_.push_back(world.height(b.x, b.y));
  for (const Rock& r : world.rocks())
    rock_base_.push_back(world.height(r.x, r.y));
  // Bounding boxes for the tile lists (0.5 m below the base, as the cylinders are).
  boxes_.clear();
  for (std::size_t i = 0; i < world.trees().size(); ++i) {
    const Tree& t = world.trees()[i];
    const double r = std::max(t.trunk_radius, t.canopy_radius);
    boxes_.push_back({{ObjectKind::kTree, static_cast<std::uint32_t>(i)},
                      {t.x - r, t.y - r, tree_base_[i] - 0.5},
                      {t.x + r, t.y + r, tree_base_[i] + t.height}});
  }
  for (std::size_t i = 0; i < world.bushes().size(); ++i) {
    const Bush& b = world.bushes()[i];
    boxes_.push_back({{ObjectKind::kBush, static_cast<std::uint32_t>(i)},
                      {b.x - b.radius, b.y - b.radius, bush_base_[i] - 0.5},
                      {b.x + b.radius, b.y + b.radius, bush_base_[i] + b.height}});
  }
  for (std::size_t i = 0; i < world.rocks().size(); ++i) {
    const Rock& r = world.rocks()[i];
    boxes_.push_back({{ObjectKind::kRock, static_cast<std::uint32_t>(i)},
                      {r.x - r.radius, r.y - r.radius, rock_base_[i] - 0.5},
                      {r.x + r.radius, r.y + r.radius, rock_base_[i] + r.height}});
  }
  for (std::size_t i = 0; i < world.fences().size(); ++i) {
    // The bilinear ground along the segment stays within the nodes of the cells it crosses.
    const FenceSegment& f = world.fences()[i];
    const double x0 = std::min(f.x0, f.x1), x1 = std::max(f.x0, f.x1);
    const double y0 = std::min(f.y0, f.y1), y1 = std::max(f.y0, f.y1);
    auto node = [](double v, double lo, double cell, std::size_t n) {
      return static_cast<std::size_t>(std::clamp((v - lo) / cell, 0.0, static_cast<double>(n - 1)));
    };
    const std::size_t c0 = node(x0, g.x_min, g.cell, g.cols);
    const std::size_t c1 = std::min(node(x1, g.x_min, g.cell, g.cols) + 1, g.cols - 1);
    const std::size_t r0 = node(y0, g.y_min, g.cell, g.rows);
    const std::size_t r1 = std::min(node(y1, g.y_min, g.cell, g.rows) + 1, g.rows - 1);
    double lo = kInf, hi = -kInf;
    for (std::size_t r = r0; r <= r1; ++r) {
      for (std::size_t c = c0; c <= c1; ++c) {
        const double z = world.height(g.x_min + g.cell * static_cast<double>(c),
                                      g.y_min + g.cell * static_cast<double>(r));
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    }
    boxes_.push_back({{ObjectKind::kFence, static_cast<std::uint32_t>(i)},
                      {x0, y0, lo - 0.5 - 1e-3},
                      {x1, y1, hi + f.height + 1e-3}});
  }
  const auto w = static_cast<std::size_t>(rig.width());
  const auto h = static_cast<std::size_t>(rig.height());
  rays_.assign(w * h * 2, 0.0f);
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      double xn = 0.0, yn = 0.0;
      rig.unproject(static_cast<double>(u), static_cast<double>(v), xn, yn);
      rays_[(v * w + u) * 2] = static_cast<float>(xn);
      rays_[(v * w + u) * 2 + 1] = static_cast<float>(yn);
    }
  }
  // Tile bounds of the rays' normalised coordinates, for the per-frame object lists.
  tiles_x_ = (w + kTilePx - 1) / kTilePx;
  tiles_y_ = (h + kTilePx - 1) / kTilePx;
  const float kBig = std::numeric_limits<float>::max();
  tile_bounds_.assign(tiles_x_ * tiles_y_ * 4, 0.0f);
  tile_col_bounds_.assign(tiles_x_ * 2, 0.0f);
  tile_row_bounds_.assign(tiles_y_ * 2, 0.0f);
  for (std::size_t i = 0; i < tiles_x_; ++i) {
    tile_col_bounds_[i * 2] = kBig;
    tile_col_bounds_[i * 2 + 1] = -kBig;
  }
  for (std::size_t j = 0; j < tiles_y_; ++j) {
    tile_row_bounds_[j * 2] = kBig;
    tile_row_bounds_[j * 2 + 1] = -kBig;
  }
  for (std::size_t k = 0; k < tiles_x_ * tiles_y_; ++k) {
    tile_bounds_[k * 4] = kBig;
    tile_bounds_[k * 4 + 1] = -kBig;
    tile_bounds_[k * 4 + 2] = kBig;
    tile_bounds_[k * 4 + 3] = -kBig;
  }
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      const float xn = rays_[(v * w + u) * 2];
      const float yn = rays_[(v * w + u) * 2 + 1];
      const std::size_t tx = u / kTilePx, ty = v / kTilePx;
      float* b = &tile_bounds_[(ty * tiles_x_ + tx) * 4];
      b[0] = std::min(b[0], xn);
      b[1] = std::max(b[1], xn);
      b[2] = std::min(b[2], yn);
      b[3] = std::max(b[3], yn);
      tile_col_bounds_[tx * 2] = std::min(tile_col_bounds_[tx * 2], xn);
      tile_col_bounds_[tx * 2 + 1] = std::max(tile_col_bounds_[tx * 2 + 1], xn);
      tile_row_bounds_[ty * 2] = std::min(tile_row_bounds_[ty * 2], yn);
      tile_row_bounds_[ty * 2 + 1] = std::max(tile_row_bounds_[ty * 2 + 1], yn);
    }
  }
  bundles_x_ = (w + kBundlePx - 1) / kBundlePx;
  const std::size_t bundles_y = (h + kBundlePx - 1) / kBundlePx;
  bundle_bounds_.assign(bundles_x_ * bundles_y * 4, 0.0f);
  for (std::size_t k = 0; k < bundles_x_ * bundles_y; ++k) {
    bundle_bounds_[k * 4] = kBig;
    bundle_bounds_[k * 4 + 1] = -kBig;
    bundle_bounds_[k * 4 + 2] = kBig;
    bundle_bounds_[k * 4 + 3] = -kBig;
  }
  for (std::size_t v = 0; v < h; ++v) {
    for (std::size_t u = 0; u < w; ++u) {
      float* b = &bundle_bounds_[((v / kBundlePx) * bundles_x_ + u / kBundlePx) * 4];
      b[0] = std::min(b[0], rays_[(v * w + u) * 2]);
      b[1] = std::max(b[1], rays_[(v * w + u) * 2]);
      b[2] = std::min(b[2], rays_[(v * w + u) * 2 + 1]);
      b[3] = std::max(b[3], rays_[(v * w + u) * 2 + 1]);
    }
  }
  bundle_safe_.assign(bundles_x_ * bundles_y, 0.0);
  tile_count_.assign(tiles_x_ * tiles_y_, 0);
  tile_refs_.assign(tiles_x_ * tiles_y_ * kTileCapacity, TileEntry{});
  const drivers::camera::ImageFormat f{rig.width(), rig.height(),
                                       drivers::camera::PixelFormat::kBgr8};
  for (std::size_t i = 0; i < 2; ++i) {
    pixels_[i].assign(f.bytes(), 0);
    images_[i] = drivers::camera::Image{pixels_[i].data(), f.width, f.height, f.stride(),
                                        drivers::camera::PixelFormat::kBgr8};
    truth_[i].depth.assign(w * h, 0.0f);
    truth_[i].label.assign(w * h, PixelLabel::kSky);
  }
  world_ = &world;
  return true;
}

drivers::camera::ImageFormat StereoRenderer::format() const {
  if (rig_ == nullptr)
    return {};
  return {rig_->width(), rig_->height(), drivers::camera::PixelFormat::kBgr8};
}

double StereoRenderer::surface(double x, double y) const {
  const GridGeometry& g = geometry_;
  const double fx = std::clamp((x - g.x_min) * inv_cell_, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) * inv_cell_, 0.0, static_cast<double>(g.rows - 1));
  const auto c = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto r = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  const double u = fx - static_cast<double>(c);
  const double v = fy - static_cast<double>(r);
  const float* p = surface_.data() + r * g.cols + c;
  const double bottom = p[0] + (p[1] - p[0]) * u;
  const double top = p[g.cols] + (p[g.cols + 1] - p[g.cols]) * u;
  return bottom + (top - bottom) * v;
}

Material StereoRenderer::ground_material(double x, double y) const {
  const World& w = *world_;
  const GridGeometry& g = geometry_;
  const double fx = std::clamp((x - g.x_min) * inv_cell_, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) * inv_cell_, 0.0, static_cast<double>(g.rows - 1));
  const auto c = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto r = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  if (standing_[r * (g.cols - 1) + c] == 0 || surface(x, y) - w.height(x, y) < kStandingVegetationM)
    return w.material_at(x, y);
  // Standing vegetation: the bilinear surface rises towards the tallest corner of the cell, so
  // a hit on that slope belongs to the vegetation there, not to the nearest (bare) node.
  std::size_t best_c = c, best_r = r;
  float best = -std::numeric_limits<float>::infinity();
  for (std::size_t j = 0; j < 2; ++j) {
    for (std::size_t i = 0; i < 2; ++i) {
      const float s = surface_[g.index(c + i, r + j)];
      if (s > best) {
        best = s;
        best_c = c + i;
        best_r = r + j;
      }
    }
  }
  return w.material_at(g.x_min + g.cell * static_cast<double>(best_c),
                       g.y_min + g.cell * static_cast<double>(best_r));
}

std::array<double, 3> StereoRenderer::surface_normal(double x, double y) const {
  const GridGeometry& g = geometry_;
  const double fx = std::clamp((x - g.x_min) * inv_cell_, 0.0, static_cast<double>(g.cols - 1));
  const double fy = std::clamp((y - g.y_min) * inv_cell_, 0.0, static_cast<double>(g.rows - 1));
  const auto c = std::min(static_cast<std::size_t>(fx), g.cols - 2);
  const auto r = std::min(static_cast<std::size_t>(fy), g.rows - 2);
  const double u = fx - static_cast<double>(c);
  const double v = fy - static_cast<double>(r);
  const float* p = surface_.data() + r * g.cols + c;
  const double gx = ((p[1] - p[0]) * (1.0 - v) + (p[g.cols + 1] - p[g.cols]) * v) * inv_cell_;
  const double gy = ((p[g.cols] - p[0]) * (1.0 - u) + (p[g.cols + 1] - p[1]) * u) * inv_cell_;
  const double n = std::sqrt(gx * gx + gy * gy + 1.0);
  const double inv_n = 1.0 / n;
  return {-gx * inv_n, -gy * inv_n, inv_n};
}

bool StereoRenderer::march_ground(const std::array<double, 3>& o, const std::array<double, 3>& d,
                                  double t_max, double& t_hit) const {
  const GridGeometry& g = geometry_;
  const double dxy = std::sqrt(d[0] * d[0] + d[1] * d[1]);
  const double dt = g.cell / std::max(dxy, 1e-9);  // one grid cell in the horizontal plane
  auto z_at = [&](double t) { return o[2] + d[2] * t; };
  auto above_at = [&](double t) { return z_at(t) - surface(o[0] + d[0] * t, o[1] + d[1] * t); };

  double t = 0.0;
  double above_prev = above_at(0.0);
  if (above_prev <= 0.0) {
    t_hit = kMinT;  // the lens is inside vegetation: it sees the grass right in front
    return true;
  }
  bool prev_valid = true;
  while (t < t_max) {
    const double x = o[0] + d[0] * t;
    const double y = o[1] + d[1] * t;
    if (x < g.x_min || y < g.y_min || x > g.x_max() || y > g.y_max())
      return false;  // off the world: the sky (or haze) beyond
    // Skip the largest block the ray passes wholly above (a ray is straight, so its lowest
    // point over a block is at the entry or the exit). Found from a point just past t, so a
    // ray standing on a block edge looks into the block ahead.
    const double xs = x + d[0] * dt * 1e-4;
    const double ys = y + d[1] * dt * 1e-4;
    bool skipped = false;
    for (const BlockLevel& l : levels_) {
      const double fx = std::max((xs - g.x_min) / l.size_m, 0.0);
      const double fy = std::max((ys - g.y_min) / l.size_m, 0.0);
      const auto bc = std::min(static_cast<std::size_t>(fx), l.cols - 1);
      const auto br = std::min(static_cast<std::size_t>(fy), l.rows - 1);
      const double x0 = g.x_min + l.size_m * static_cast<double>(bc);
      const double y0 = g.y_min + l.size_m * static_cast<double>(br);
      double t_exit = t_max;
      if (d[0] > 0.0)
        t_exit = std::min(t_exit, (x0 + l.size_m - o[0]) / d[0]);
      else if (d[0] < 0.0)
        t_exit = std::min(t_exit, (x0 - o[0]) / d[0]);
      if (d[1] > 0.0)
        t_exit = std::min(t_exit, (y0 + l.size_m - o[1]) / d[1]);
      else if (d[1] < 0.0)
        t_exit = std::min(t_exit, (y0 - o[1]) / d[1]);
      if (t_exit > t && std::min(z_at(t), z_at(t_exit)) > l.max[br * l.cols + bc]) {
        if (t_exit >= t_max)
          return false;
        t = t_exit;
        skipped = true;
        break;
      }
    }
    if (skipped) {
      prev_valid = false;  // above the block's highest node at its edge: still above ground
      continue;
    }
    if (!prev_valid) {
      above_prev = above_at(t);
      prev_valid = true;
      if (above_prev <= 0.0) {
        t_hit = t;
        return true;
      }
    }
    double t_next = std::min(t + dt, t_max);
    double above = above_at(t_next);
    if (above <= 0.0) {
      // Regula falsi inside the bracket: exact at once for a plane.
      double lo = t, a_lo = above_prev, hi = t_next, a_hi = above;
      double tm = hi;
      for (int k = 0; k < 6; ++k) {
        tm = lo + (hi - lo) * a_lo / (a_lo - a_hi);
        const double am = above_at(tm);
        if (std::abs(am) < 1e-7)
          break;
        if (am > 0.0) {
          lo = tm;
          a_lo = am;
        } else {
          hi = tm;
          a_hi = am;
        }
      }
      t_hit = tm;
      return true;
    }
    if (d[2] >= 0.0 && z_at(t_next) > surface_max_)
      return false;  // climbing above everything
    t = t_next;
    above_prev = above;
  }
  return false;
}

bool StereoRenderer::cell_crossing(std::size_t c, std::size_t r, const std::array<double, 3>& o,
                                   const std::array<double, 3>& d,
                                   const std::array<double, 4>& grid, double t0, double t1,
                                   double& t_hit) const {
  // Along the ray the cell's bilinear patch is a quadratic in t, so the first crossing is a
  // root of f(s) = z - h = A s^2 + B s + C, s = t - t0 in [0, t1 - t0] (exact; linear on planes).
  const GridGeometry& g = geometry_;
  const float* p = surface_.data() + r * g.cols + c;
  const double p00 = p[0], p10 = p[1], p01 = p[g.cols], p11 = p[g.cols + 1];
  if (std::min(o[2] + d[2] * t0, o[2] + d[2] * t1) > std::max({p00, p10, p01, p11}))
    return false;  // above the cell's highest corner
  const double a = p10 - p00, b = p01 - p00, k = p11 - p10 - p01 + p00;
  const double ua = grid[0] + grid[2] * t0 - static_cast<double>(c);
  const double va = grid[1] + grid[3] * t0 - static_cast<double>(r);
  const double gdx = grid[2], gdy = grid[3];
  const double C = o[2] + d[2] * t0 - (p00 + a * ua + b * va + k * ua * va);
  const double B = d[2] - (a * gdx + b * gdy + k * (ua * gdy + va * gdx));
  const double A = -k * gdx * gdy;
  const double S = t1 - t0;
  if (C <= 0.0) {
    t_hit = std::max(t0, kMinT);
    return true;
  }
  double hi = S;  // a bracket end where f <= 0
  if ((A * S + B) * S + C > 0.0) {
    // Both ends above: only a dip (A > 0, a minimum inside) can cross.
    if (A <= 0.0)
      return false;
    const double sm = -B / (2.0 * A);
    if (sm <= 0.0 || sm >= S || (A * sm + B) * sm + C > 0.0)
      return false;
    hi = sm;
  }
  double s = -1.0;
  if (std::abs(A) * hi <= 1e-12 * std::abs(B)) {
    s = -C / B;
  } else {
    const double disc = std::max(B * B - 4.0 * A * C, 0.0);
    const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
    const double r1 = q != 0.0 ? q / A : -1.0;
    const double r2 = q != 0.0 ? C / q : -1.0;
    for (const double root : {r1, r2}) {
      if (root >= 0.0 && root <= hi * (1.0 + 1e-9) && (s < 0.0 || root < s))
        s = root;
    }
  }
  if (!(s >= 0.0 && s <= hi)) {
    // Rounding left no root in the bracket: bisect it.
    double lo = 0.0;
    double up = hi;
    for (int i = 0; i < 60; ++i) {
      const double m = 0.5 * (lo + up);
      ((A * m + B) * m + C > 0.0 ? lo : up) = m;
    }
    s = up;
  }
  t_hit = std::max(t0 + s, kMinT);
  return true;
}

int StereoRenderer::camera_start_level(const std::array<double, 3>& o) const {
  const GridGeometry& g = geometry_;
  const double gx0 = (o[0] - g.x_min) / g.cell;
  const double gy0 = (o[1] - g.y_min) / g.cell;
  int level = kPyramidLevels - 1;
  for (; level > 0; --level) {
    // Every block that a ray leaving the lens may start in (two per axis on a boundary).
    const PyramidLevel& l = pyramid_[level];
    const double bx = gx0 / static_cast<double>(1 << level);
    const double by = gy0 / static_cast<double>(1 << level);
    bool all_taller = true;
    for (const double cx : {std::floor(bx), std::ceil(bx) - 1.0}) {
      for (const double cy : {std::floor(by), std::ceil(by) - 1.0}) {
        const auto bc =
            static_cast<std::size_t>(std::clamp(cx, 0.0, static_cast<double>(l.cols - 1)));
        const auto br =
            static_cast<std::size_t>(std::clamp(cy, 0.0, static_cast<double>(l.rows - 1)));
        all_taller = all_taller && o[2] <= l.max[br * l.cols + bc];
      }
    }
    if (!all_taller)
      break;
  }
  return level;
}

bool StereoRenderer::march_pyramid(const std::array<double, 3>& o, const std::array<double, 3>& d,
                                   double t_max, double t_start, int start_level, bool lens_buried,
                                   double& t_hit) const {
  // Maximum-mipmap traversal: at level k the ray skips a 2^k-cell block whose highest node it
  // passes above (its lowest point over the block is at an end), else descends; at level 0 it
  // solves the cell's crossing. After a skip it climbs by the block boundaries it crossed.
  if (t_start >= t_max && !lens_buried)
    return false;  // the ray's bundle is clear of the ground up to its range
  const GridGeometry& g = geometry_;
  const double gx0 = (o[0] - g.x_min) * inv_cell_;
  const double gy0 = (o[1] - g.y_min) * inv_cell_;
  const double gdx = d[0] * inv_cell_;
  const double gdy = d[1] * inv_cell_;
  const double cells_x = static_cast<double>(g.cols - 1);
  const double cells_y = static_cast<double>(g.rows - 1);
  if (gx0 < 0.0 || gy0 < 0.0 || gx0 > cells_x || gy0 > cells_y)
    return false;  // a camera off the world sees only the sky
  if (lens_buried) {
    t_hit = kMinT;  // the lens is inside vegetation: it sees the grass right in front
    return true;
  }
  const double inv_x = gdx != 0.0 ? 1.0 / gdx : 0.0;
  const double inv_y = gdy != 0.0 ? 1.0 / gdy : 0.0;
  double t_end = t_max;
  if (gdx > 0.0)
    t_end = std::min(t_end, (cells_x - gx0) * inv_x);
  else if (gdx < 0.0)
    t_end = std::min(t_end, -gx0 * inv_x);
  if (gdy > 0.0)
    t_end = std::min(t_end, (cells_y - gy0) * inv_y);
  else if (gdy < 0.0)
    t_end = std::min(t_end, -gy0 * inv_y);
  const bool climbing = d[2] >= 0.0;
  if (climbing && o[2] > surface_max_)
    return false;
  constexpr int kTop = kPyramidLevels - 1;
  int level = start_level;
  double t = t_start;
  while (t < t_end) {
    const double fx = gx0 + gdx * t;
    const double fy = gy0 + gdy * t;
    const double size = static_cast<double>(1 << level);
    const double inv_size = 1.0 / size;  // a power of two: exact
    const std::size_t cols = level == 0 ? g.cols - 1 : pyramid_[level].cols;
    const std::size_t rows = level == 0 ? g.rows - 1 : pyramid_[level].rows;
    // The block the ray is entering: on a boundary, the one in the direction of travel.
    const double bx = fx * inv_size;
    const double by = fy * inv_size;
    auto ix = static_cast<std::int64_t>(bx);  // fx, fy >= 0 up to rounding (clamped below)
    auto iy = static_cast<std::int64_t>(by);
    if (gdx < 0.0 && static_cast<double>(ix) == bx)
      --ix;
    if (gdy < 0.0 && static_cast<double>(iy) == by)
      --iy;
    const auto bc = static_cast<std::size_t>(
        std::clamp<std::int64_t>(ix, 0, static_cast<std::int64_t>(cols) - 1));
    const auto br = static_cast<std::size_t>(
        std::clamp<std::int64_t>(iy, 0, static_cast<std::int64_t>(rows) - 1));
    double tx = t_end;
    double ty = t_end;
    if (gdx > 0.0)
      tx = (static_cast<double>(bc + 1) * size - gx0) * inv_x;
    else if (gdx < 0.0)
      tx = (static_cast<double>(bc) * size - gx0) * inv_x;
    if (gdy > 0.0)
      ty = (static_cast<double>(br + 1) * size - gy0) * inv_y;
    else if (gdy < 0.0)
      ty = (static_cast<double>(br) * size - gy0) * inv_y;
    double t_exit = std::min({tx, ty, t_end});
    if (t_exit <= t)
      t_exit = std::min(t + 1e-9, t_end);  // rounding on a boundary: keep moving
    bool skip = true;
    if (level == 0) {
      if (cell_crossing(bc, br, o, d, {gx0, gy0, gdx, gdy}, t, t_exit, t_hit))
        return true;
    } else {
      const double z_low = std::min(o[2] + d[2] * t, o[2] + d[2] * t_exit);
      skip = z_low > pyramid_[level].max[br * pyramid_[level].cols + bc];
      if (skip && climbing && o[2] + d[2] * t_exit > surface_max_)
        return false;  // climbing above everything
    }
    if (!skip) {
      --level;
      continue;
    }
    // Past the block: climb as many levels as block boundaries were crossed. A descending ray
    // still inside the parent would only fail the parent's test again (its lowest point there,
    // the parent's exit, is unchanged); a climbing ray may pass it now, so it climbs at least one.
    // (Levels only change the speed: every skip is tested.)
    t = t_exit;
    int up = 0;
    if (tx <= ty)
      up = std::countr_zero(static_cast<std::uint64_t>(gdx > 0.0 ? bc + 1 : bc));
    if (ty <= tx)
      up = std::max(up, std::countr_zero(static_cast<std::uint64_t>(gdy > 0.0 ? br + 1 : br)));
    if (climbing)
      up = std::max(up, 1);
    level = std::min(level + up, kTop);
  }
  return false;
}

void StereoRenderer::ground_hit(const std::array<double, 3>& o, const std::array<double, 3>& d,
                                double tg, Hit& hit) const {
  hit.t = tg;
  const double px = o[0] + d[0] * tg;
  const double py = o[1] + d[1] * tg;
  hit.label = label_of(ground_material(px, py));
  hit.normal = surface_normal(px, py);
  hit.tex_u = px;
  hit.tex_v = py;
}

void StereoRenderer::hit_object(const ObjectRef& ref, const std::array<double, 3>& o,
                                const std::array<double, 3>& d, double& best, Hit& hit) const {
  const World& w = *world_;
  const std::size_t i = ref.index;
  double t = 0.0;
  bool cap = false;
  auto take_cylinder = [&](PixelLabel label, double cx, double cy, double r, bool is_cap) {
    best = t;
    hit.t = t;
    hit.label = label;
    const double px = o[0] + d[0] * t;
    const double py = o[1] + d[1] * t;
    const double pz = o[2] + d[2] * t;
    if (is_cap) {
      hit.normal = {0.0, 0.0, d[2] < 0.0 ? 1.0 : -1.0};
      hit.tex_u = px;
      hit.tex_v = py;
    } else {
      const double ex = px - cx;
      const double ey = py - cy;
      const double n = std::max(std::sqrt(ex * ex + ey * ey), 1e-12);
      hit.normal = {ex / n, ey / n, 0.0};
      hit.tex_u = r * std::atan2(ey, ex);
      hit.tex_v = pz;
    }
  };
  switch (ref.kind) {
    case ObjectKind::kTree: {
      const Tree& tr = w.trees()[i];
      const double base = tree_base_[i];
      if (ray_enters_cylinder(o, d, tr.x, tr.y, tr.trunk_radius, base - 0.5, base + tr.height, t,
                              cap) &&
          t < best) {
        take_cylinder(PixelLabel::kTrunk, tr.x, tr.y, tr.trunk_radius, cap);
      }
      if (ray_enters_cylinder(o, d, tr.x, tr.y, tr.canopy_radius, base + tr.canopy_base,
                              base + tr.height, t, cap) &&
          t < best) {
        take_cylinder(PixelLabel::kCanopy, tr.x, tr.y, tr.canopy_radius, cap);
      }
      break;
    }
    case ObjectKind::kBush: {
      const Bush& b = w.bushes()[i];
      const double base = bush_base_[i];
      if (ray_enters_cylinder(o, d, b.x, b.y, b.radius, base - 0.5, base + b.height, t, cap) &&
          t < best) {
        take_cylinder(PixelLabel::kBush, b.x, b.y, b.radius, cap);
      }
      break;
    }
    case ObjectKind::kRock: {
      const Rock& r = w.rocks()[i];
      const double base = rock_base_[i];
      if (ray_enters_cylinder(o, d, r.x, r.y, r.radius, base - 0.5, base + r.height, t, cap) &&
          t < best) {
        take_cylinder(PixelLabel::kRock, r.x, r.y, r.radius, cap);
      }
      break;
    }
    case ObjectKind::kFence: {
      // Thin: the vertical plane through the centre line, as World::ray_cast has it.
      const FenceSegment& f = w.fences()[i];
      const double ex = f.x1 - f.x0;
      const double ey = f.y1 - f.y0;
      const double denom = d[0] * ey - d[1] * ex;
      if (std::abs(denom) < 1e-12)
        break;
      const double wx = f.x0 - o[0];
      const double wy = f.y0 - o[1];
      const double tf = (wx * ey - wy * ex) / denom;
      const double s = (wx * d[1] - wy * d[0]) / denom;
      if (tf < kMinT || tf >= best || s < 0.0 || s > 1.0)
        break;
      const double px = o[0] + d[0] * tf;
      const double py = o[1] + d[1] * tf;
      const double z = o[2] + d[2] * tf;
      const double ground = w.height(px, py);
      if (z < ground - 0.5 || z > ground + f.height)
        break;
      best = tf;
      hit.t = tf;
      hit.label = PixelLabel::kFence;
      const double len = std::max(std::sqrt(ex * ex + ey * ey), 1e-12);
      double nx = ey / len;
      double ny = -ex / len;
      if (nx * d[0] + ny * d[1] > 0.0) {
        nx = -nx;
        ny = -ny;
      }
      hit.normal = {nx, ny, 0.0};
      hit.tex_u = s * len;
      hit.tex_v = z - ground;
      break;
    }
    case ObjectKind::kNone:
      break;
  }
}

bool StereoRenderer::trace(const std::array<double, 3>& o, const std::array<double, 3>& d,
                           double t_max, Hit& hit) const {
  // The ground first: the object walk then stops at the ground hit instead of max range.
  double best = t_max;
  bool found = false;
  double tg = 0.0;
  if (march_ground(o, d, t_max, tg)) {
    found = true;
    best = tg;
    ground_hit(o, d, tg, hit);
  }
  const double ground_best = best;
  world_->object_index().for_ray(o[0], o[1], d[0], d[1], t_max, best,
                                 [&](const ObjectRef& ref) { hit_object(ref, o, d, best, hit); });
  return found || best < ground_best;
}

bool StereoRenderer::trace_tile(const std::array<double, 3>& o, const std::array<double, 3>& d,
                                double t_max, std::size_t tile, double t_start, int start_level,
                                bool lens_buried, Hit& hit) const {
  double best = t_max;
  bool found = false;
  double tg = 0.0;
  if (march_pyramid(o, d, t_max, t_start, start_level, lens_buried, tg)) {
    found = true;
    best = tg;
    ground_hit(o, d, tg, hit);
  }
  const double ground_best = best;
  const std::uint32_t n = tile_count_[tile];
  if (n > kTileCapacity) {
    world_->object_index().for_ray(o[0], o[1], d[0], d[1], t_max, best,
                                   [&](const ObjectRef& ref) { hit_object(ref, o, d, best, hit); });
  } else {
    const TileEntry* entries = tile_refs_.data() + tile * kTileCapacity;
    for (std::uint32_t k = 0; k < n; ++k) {
      if (entries[k].t_min < best)
        hit_object(entries[k].ref, o, d, best, hit);
    }
  }
  return found || best < ground_best;
}

bool StereoRenderer::box_above_ground(double x0, double y0, double x1, double y1, double z) const {
  // The ground over the rectangle is bounded by the nodes of the cells it overlaps, all inside
  // the (at most 2 x 2) pyramid blocks at the level whose blocks are as wide as the rectangle.
  const GridGeometry& g = geometry_;
  const double cx = static_cast<double>(g.cols - 1);
  const double cy = static_cast<double>(g.rows - 1);
  const double fx0 = std::max((x0 - g.x_min) / g.cell, 0.0);
  const double fy0 = std::max((y0 - g.y_min) / g.cell, 0.0);
  const double fx1 = std::min((x1 - g.x_min) / g.cell, cx);
  const double fy1 = std::min((y1 - g.y_min) / g.cell, cy);
  if (fx0 > fx1 || fy0 > fy1)
    return true;  // off the world: no ground
  const double extent = std::max(fx1 - fx0, fy1 - fy0);
  int level = 1;
  while (level < kPyramidLevels - 1 && static_cast<double>(1 << level) < extent)
    ++level;
  if (static_cast<double>(1 << level) < extent)
    return z > surface_max_;
  const PyramidLevel& l = pyramid_[level];
  const double inv = 1.0 / static_cast<double>(1 << level);
  const auto c0 = std::min(static_cast<std::size_t>(fx0 * inv), l.cols - 1);
  const auto c1 = std::min(static_cast<std::size_t>(fx1 * inv), l.cols - 1);
  const auto r0 = std::min(static_cast<std::size_t>(fy0 * inv), l.rows - 1);
  const auto r1 = std::min(static_cast<std::size_t>(fy1 * inv), l.rows - 1);
  for (std::size_t r = r0; r <= r1; ++r) {
    for (std::size_t c = c0; c <= c1; ++c) {
      if (!(z > l.max[r * l.cols + c]))
        return false;
    }
  }
  return true;
}

void StereoRenderer::fill_safe_depths(const CameraPose& cam, double max_depth) const {
  // The rays of a bundle at depth t lie in the rectangle of its (xn, yn) bounds scaled by t, so
  // between depths a and b they stay inside the hull of the eight corner points: above the
  // ground there if the lowest corner is above every node under the hull's box. The depth step
  // grows while the bundle is clear and shrinks when it is not.
  const std::array<double, 9>& m = cam.rotation;
  const std::array<double, 3>& o = cam.position;
  constexpr double kMinStep = 0.05;
  for (std::size_t k = 0; k < bundle_safe_.size(); ++k) {
    const float* b = &bundle_bounds_[k * 4];
    std::array<std::array<double, 3>, 4> dir{};
    for (int j = 0; j < 4; ++j) {
      const double xn = b[j & 1];
      const double yn = b[2 + (j >> 1)];
      dir[j] = {m[0] - m[1] * xn - m[2] * yn, m[3] - m[4] * xn - m[5] * yn,
                m[6] - m[7] * xn - m[8] * yn};
    }
    double ta = 0.0;
    double step = 0.5;
    while (ta < max_depth && step >= kMinStep) {
      const double tb = std::min(ta + step, max_depth);
      double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf, z0 = kInf;
      for (const double t : {ta, tb}) {
        for (const auto& d : dir) {
          const double x = o[0] + d[0] * t, y = o[1] + d[1] * t, z = o[2] + d[2] * t;
          x0 = std::min(x0, x);
          x1 = std::max(x1, x);
          y0 = std::min(y0, y);
          y1 = std::max(y1, y);
          z0 = std::min(z0, z);
        }
      }
      if (box_above_ground(x0, y0, x1, y1, z0)) {
        ta = tb;
        step *= 2.0;
      } else {
        step *= 0.5;
      }
    }
    bundle_safe_[k] = ta;
  }
}

void StereoRenderer::fill_tiles(const CameraPose& cam, double max_range) const {
  // A ray hits an object only inside its bounding box, and the box's corners (all in front of
  // the camera) project to normalised coordinates whose range holds every such ray's (xn, yn).
  // A box reaching behind the camera is clipped at the nearest depth a hit can have.
  std::fill(tile_count_.begin(), tile_count_.end(), 0u);
  const std::array<double, 9>& m = cam.rotation;
  const std::array<double, 3>& c = cam.position;
  constexpr double kFront = kMinT;
  for (const ObjectBox& box : boxes_) {
    const double gx = std::max({box.lo[0] - c[0], c[0] - box.hi[0], 0.0});
    const double gy = std::max({box.lo[1] - c[1], c[1] - box.hi[1], 0.0});
    if (gx * gx + gy * gy > max_range * max_range)
      continue;  // every point of it beyond range
    // Corners in the camera frame (forward, left, up: the rotation's columns).
    std::array<double, 8> qf{}, ql{}, qu{};
    double t_min = kInf;
    int in_front = 0;
    for (int k = 0; k < 8; ++k) {
      const double px = ((k & 1) ? box.hi[0] : box.lo[0]) - c[0];
      const double py = ((k & 2) ? box.hi[1] : box.lo[1]) - c[1];
      const double pz = ((k & 4) ? box.hi[2] : box.lo[2]) - c[2];
      qf[k] = m[0] * px + m[3] * py + m[6] * pz;
      ql[k] = m[1] * px + m[4] * py + m[7] * pz;
      qu[k] = m[2] * px + m[5] * py + m[8] * pz;
      t_min = std::min(t_min, qf[k]);
      in_front += qf[k] >= kFront;
    }
    if (in_front == 0)
      continue;  // wholly behind the lens (a hit's depth is at least kMinT)
    // The part of the box in front of the plane depth = kFront is the hull of the corners in
    // front and of the points where the box's edges cross that plane.
    double xn_lo = kInf, xn_hi = -kInf, yn_lo = kInf, yn_hi = -kInf;
    auto add = [&](double f, double l, double up) {
      xn_lo = std::min(xn_lo, -l / f);
      xn_hi = std::max(xn_hi, -l / f);
      yn_lo = std::min(yn_lo, -up / f);
      yn_hi = std::max(yn_hi, -up / f);
    };
    for (int k = 0; k < 8; ++k) {
      if (qf[k] >= kFront)
        add(qf[k], ql[k], qu[k]);
      for (int bit = 1; bit < 8; bit <<= 1) {
        const int j = k | bit;
        if (j == k || (qf[k] >= kFront) == (qf[j] >= kFront))
          continue;
        const double s = (kFront - qf[k]) / (qf[j] - qf[k]);
        add(kFront, ql[k] + s * (ql[j] - ql[k]), qu[k] + s * (qu[j] - qu[k]));
      }
    }
    for (std::size_t ty = 0; ty < tiles_y_; ++ty) {
      if (tile_row_bounds_[ty * 2] > yn_hi || tile_row_bounds_[ty * 2 + 1] < yn_lo)
        continue;
      for (std::size_t tx = 0; tx < tiles_x_; ++tx) {
        if (tile_col_bounds_[tx * 2] > xn_hi || tile_col_bounds_[tx * 2 + 1] < xn_lo)
          continue;
        const std::size_t tile = ty * tiles_x_ + tx;
        const float* b = &tile_bounds_[tile * 4];
        if (b[0] > xn_hi || b[1] < xn_lo || b[2] > yn_hi || b[3] < yn_lo)
          continue;
        std::uint32_t& n = tile_count_[tile];
        if (n < kTileCapacity)
          tile_refs_[tile * kTileCapacity + n] = {box.ref, std::max(t_min, 0.0) - 1e-9};
        if (n <= kTileCapacity)
          ++n;  // kTileCapacity + 1: overflowed, the tile walks the index
      }
    }
  }
}

void StereoRenderer::render_camera(const VehiclePose& pose, double t_s, std::size_t eye,
                                   std::size_t side, drivers::camera::Image& out,
                                   CameraTruth* truth) const {
  const CameraRig& rig = *rig_;
  const World& w = *world_;
  const CameraPose cam = camera_in_world(pose, rig.mount(eye, side));
  const std::array<double, 9>& m = cam.rotation;
  const SkyLighting& sky = w.sky();
  const std::array<double, 3> sun = sky.sun_direction();
  const double direct = sky.sun_intensity * sky.illumination(t_s);
  const double f = rig.focal_px();
  const double max_range = rig.config().max_range_m;
  const int width = rig.width();
  const int height = rig.height();
  const ValueNoise& noise = w.texture_noise();
  const bool fast = path_ == Path::kFast;
  int start_level = 0;
  bool lens_buried = false;
  NoiseCaches caches{};
  if (fast) {
    fill_tiles(cam, max_range);
    start_level = camera_start_level(cam.position);
    lens_buried = cam.position[2] - surface(cam.position[0], cam.position[1]) <= 0.0;
    if (!lens_buried)
      fill_safe_depths(cam, max_range);
  }
  for (int v = 0; v < height; ++v) {
    std::uint8_t* row = out.row(v);
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(u);
      const double xn = rays_[i * 2];
      const double yn = rays_[i * 2 + 1];
      // Body-frame direction (forward 1, left -xn, up -yn): the hit parameter is the depth.
      const std::array<double, 3> d = {m[0] - m[1] * xn - m[2] * yn, m[3] - m[4] * xn - m[5] * yn,
                                       m[6] - m[7] * xn - m[8] * yn};
      const double len = std::sqrt(1.0 + xn * xn + yn * yn);
      Hit hit;
      double r = 0.0, g = 0.0, b = 0.0;
      const std::size_t tile =
          static_cast<std::size_t>(v / kTilePx) * tiles_x_ + static_cast<std::size_t>(u / kTilePx);
      const double t_max = max_range / len;
      const double t_safe =
          fast && !lens_buried
              ? std::min(bundle_safe_[static_cast<std::size_t>(v / kBundlePx) * bundles_x_ +
                                      static_cast<std::size_t>(u / kBundlePx)],
                         t_max)
              : 0.0;
      const bool found =
          fast ? trace_tile(cam.position, d, t_max, tile, t_safe,
                            t_safe > 0.0 ? kBundleStartLevel : start_level, lens_buried, hit)
               : trace(cam.position, d, t_max, hit);
      if (found) {
        const Look look = look_of(hit.label);
        const double cos_view =
            std::abs(hit.normal[0] * d[0] + hit.normal[1] * d[1] + hit.normal[2] * d[2]) / len;
        const double footprint = hit.t * len / f / std::max(cos_view, 0.25);
        const double tex =
            texture(noise, hit.tex_u, hit.tex_v, look.scale_m, footprint, fast ? &caches : nullptr);
        const double lambert =
            std::max(0.0, hit.normal[0] * sun[0] + hit.normal[1] * sun[1] + hit.normal[2] * sun[2]);
        const double k = (1.0 + look.amplitude * tex) * (sky.ambient + direct * lambert);
        r = look.colour.r * k;
        g = look.colour.g * k;
        b = look.colour.b * k;
        if (truth != nullptr) {
          truth->depth[i] = static_cast<float>(hit.t);
          truth->label[i] = hit.label;
        }
      } else {
        // Lighter towards the horizon; untextured, so stereo finds nothing to match there.
        const double elevation = d[2] / len;
        const double haze = 0.35 * (1.0 - std::clamp(elevation * 4.0, 0.0, 1.0));
        r = sky.sky_colour.r + (255.0 - sky.sky_colour.r) * haze;
        g = sky.sky_colour.g + (255.0 - sky.sky_colour.g) * haze;
        b = sky.sky_colour.b + (255.0 - sky.sky_colour.b) * haze;
        if (truth != nullptr) {
          truth->depth[i] = 0.0f;
          truth->label[i] = PixelLabel::kSky;
        }
      }
      std::uint8_t* p = row + static_cast<std::ptrdiff_t>(u) * 3;
      p[0] = static_cast<std::uint8_t>(std::clamp(b + 0.5, 0.0, 255.0));
      p[1] = static_cast<std::uint8_t>(std::clamp(g + 0.5, 0.0, 255.0));
      p[2] = static_cast<std::uint8_t>(std::clamp(r + 0.5, 0.0, 255.0));
    }
  }
}

bool StereoRenderer::render_into(const VehiclePose& pose, double t_s, std::size_t eye,
                                 drivers::camera::Image& left, drivers::camera::Image& right,
                                 CameraTruth* left_truth, CameraTruth* right_truth) const {
  if (!ready() || eye >= kEyeCount)
    return false;
  const drivers::camera::ImageFormat f = format();
  if (!left.matches(f) || !right.matches(f))
    return false;
  render_camera(pose, t_s, eye, kLeftCamera, left, left_truth);
  render_camera(pose, t_s, eye, kRightCamera, right, right_truth);
  return true;
}

bool StereoRenderer::render(const VehiclePose& pose, double t_s, std::size_t eye) {
  return render_into(pose, t_s, eye, images_[0], images_[1], &truth_[0], &truth_[1]);
}

}  // namespace traverse::sim
