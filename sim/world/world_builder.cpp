#include "sim/world/world_builder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace traverse::sim {
namespace {

double segment_distance(double px, double py, const Feature& f) {
  const double dx = f.x1 - f.x0;
  const double dy = f.y1 - f.y0;
  const double len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0 ? std::clamp(((px - f.x0) * dx + (py - f.y0) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - (f.x0 + t * dx), py - (f.y0 + t * dy));
}

// Calls fn(col, row, x, y) for every node in the box [x0, x1] x [y0, y1].
template <class Fn>
void for_nodes_in(const GridGeometry& g, double x0, double y0, double x1, double y1, Fn&& fn) {
  const double lo_c = std::max(0.0, std::ceil((std::min(x0, x1) - g.x_min) / g.cell));
  const double hi_c =
      std::min(static_cast<double>(g.cols - 1), std::floor((std::max(x0, x1) - g.x_min) / g.cell));
  const double lo_r = std::max(0.0, std::ceil((std::min(y0, y1) - g.y_min) / g.cell));
  const double hi_r =
      std::min(static_cast<double>(g.rows - 1), std::floor((std::max(y0, y1) - g.y_min) / g.cell));
  if (lo_c > hi_c || lo_r > hi_r)
    return;
  for (auto r = static_cast<std::size_t>(lo_r); r <= static_cast<std::size_t>(hi_r); ++r) {
    for (auto c = static_cast<std::size_t>(lo_c); c <= static_cast<std::size_t>(hi_c); ++c)
      fn(c, r, g.x_min + g.cell * static_cast<double>(c),
         g.y_min + g.cell * static_cast<double>(r));
  }
}

void procedural_terrain(const WorldSpec& spec, World& world) {
  const GridGeometry& g = world.geometry();
  const ValueNoise hills(spec.seed);
  const ValueNoise rough(spec.seed + 101u);
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t c = 0; c < g.cols; ++c) {
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      double h = spec.tilt_x * x + spec.tilt_y * y;
      if (spec.hill_amplitude_m != 0.0)
        h += spec.hill_amplitude_m * hills.fractal(x, y, spec.hill_scale_m, 3);
      if (spec.roughness_m != 0.0)
        h += spec.roughness_m * rough.fractal(x, y, spec.roughness_scale_m, 2);
      world.heights().at(c, r) = static_cast<float>(h);
    }
  }
}

void procedural_patches(const WorldSpec& spec, World& world) {
  if (spec.patch_fraction <= 0.0)
    return;
  const GridGeometry& g = world.geometry();
  const ValueNoise noise(spec.seed + 202u);
  // The threshold is the noise's (1 - fraction) quantile over a sample of the nodes, so the
  // patches cover about `fraction` of the area whatever the noise's distribution.
  std::vector<double> sample;
  for (std::size_t r = 0; r < g.rows; r += 7) {
    for (std::size_t c = 0; c < g.cols; c += 7)
      sample.push_back(noise.fractal(g.x_min + g.cell * static_cast<double>(c),
                                     g.y_min + g.cell * static_cast<double>(r), spec.patch_scale_m,
                                     3));
  }
  const auto k = static_cast<std::size_t>(
      std::clamp((1.0 - spec.patch_fraction) * static_cast<double>(sample.size()), 0.0,
                 static_cast<double>(sample.size() - 1)));
  std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(k), sample.end());
  const double threshold = sample[k];
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t c = 0; c < g.cols; ++c) {
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      if (noise.fractal(x, y, spec.patch_scale_m, 3) > threshold)
        world.materials().at(c, r) = spec.patch_material;
    }
  }
}

void vegetation(const WorldSpec& spec, World& world) {
  const GridGeometry& g = world.geometry();
  const ValueNoise noise(spec.seed + 303u);
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t c = 0; c < g.cols; ++c) {
      const MaterialProperties& m = material_properties(world.materials().at(c, r));
      if (m.vegetation_max_m <= 0.0) {
        world.vegetation_cm().at(c, r) = 0;
        continue;
      }
      const double x = g.x_min + g.cell * static_cast<double>(c);
      const double y = g.y_min + g.cell * static_cast<double>(r);
      const double t = 0.5 + 0.5 * noise.at(x / 1.5, y / 1.5);
      const double h = m.vegetation_min_m + (m.vegetation_max_m - m.vegetation_min_m) * t;
      world.vegetation_cm().at(c, r) = static_cast<std::uint8_t>(std::lround(h * 100.0));
    }
  }
}

double uniform(std::mt19937& rng, double lo, double hi) {
  // Written out (not std::uniform_real_distribution) so the sequence is the same with every
  // standard library.
  return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
}

void scatter(const WorldSpec& spec, const Feature& f, std::size_t feature_index, World& world) {
  std::mt19937 rng(spec.seed * 7919u + static_cast<std::uint32_t>(feature_index));
  for (int n = 0; n < f.count; ++n) {
    double x = 0.0;
    double y = 0.0;
    bool clear = false;
    for (int attempt = 0; attempt < 32 && !clear; ++attempt) {
      x = uniform(rng, std::min(f.x0, f.x1), std::max(f.x0, f.x1));
      y = uniform(rng, std::min(f.y0, f.y1), std::max(f.y0, f.y1));
      clear = true;
      for (const auto& [px, py] : spec.keep_clear_points)
        clear = clear && std::hypot(x - px, y - py) > spec.keep_clear_m;
      // Scattered objects stay off paths and patches (ground painted by earlier features),
      // with a margin so a path keeps its full width.
      constexpr double kMargin = 1.5;
      const double probes[5][2] = {
          {0, 0}, {kMargin, 0}, {-kMargin, 0}, {0, kMargin}, {0, -kMargin}};
      for (const auto& p : probes)
        clear = clear && world.material_at(x + p[0], y + p[1]) == spec.base_material;
    }
    if (!clear)
      continue;
    switch (f.object) {
      case ObjectKind::kTree: {
        const double height = uniform(rng, 4.0, 9.0);
        world.mutable_trees().push_back(Tree{x, y, uniform(rng, 0.1, 0.25), uniform(rng, 1.5, 3.0),
                                             uniform(rng, 1.6, 2.5), height});
        break;
      }
      case ObjectKind::kBush:
        world.mutable_bushes().push_back(
            Bush{x, y, uniform(rng, 0.5, 1.2), uniform(rng, 1.0, 2.0)});
        break;
      case ObjectKind::kRock:
        world.mutable_rocks().push_back(Rock{x, y, uniform(rng, 0.2, 0.5), uniform(rng, 0.2, 0.5)});
        break;
      case ObjectKind::kNone:
      case ObjectKind::kFence:
        break;
    }
  }
}

void fence(const Feature& f, World& world) {
  const double length = std::hypot(f.x1 - f.x0, f.y1 - f.y0);
  const double ux = length > 0.0 ? (f.x1 - f.x0) / length : 0.0;
  const double uy = length > 0.0 ? (f.y1 - f.y0) / length : 0.0;
  const double height = f.height > 0.0 ? f.height : 1.0;
  auto add = [&](double s0, double s1) {
    if (s1 - s0 > 1e-6)
      world.mutable_fences().push_back(FenceSegment{f.x0 + ux * s0, f.y0 + uy * s0, f.x0 + ux * s1,
                                                    f.y0 + uy * s1, height, 0.05});
  };
  if (f.gap_width <= 0.0) {
    add(0.0, length);
    return;
  }
  add(0.0, std::clamp(f.gap_at - f.gap_width * 0.5, 0.0, length));
  add(std::clamp(f.gap_at + f.gap_width * 0.5, 0.0, length), length);
}

void apply(const WorldSpec& spec, const Feature& f, std::size_t index, World& world) {
  const GridGeometry& g = world.geometry();
  switch (f.kind) {
    case FeatureKind::kHill:
      for_nodes_in(g, f.x - f.radius, f.y - f.radius, f.x + f.radius, f.y + f.radius,
                   [&](std::size_t c, std::size_t r, double x, double y) {
                     const double d = std::hypot(x - f.x, y - f.y);
                     if (d < f.radius)
                       world.heights().at(c, r) += static_cast<float>(
                           f.height * 0.5 * (1.0 + std::cos(std::numbers::pi * d / f.radius)));
                   });
      break;
    case FeatureKind::kDitch: {
      const double half = f.width * 0.5;
      for_nodes_in(g, std::min(f.x0, f.x1) - half, std::min(f.y0, f.y1) - half,
                   std::max(f.x0, f.x1) + half, std::max(f.y0, f.y1) + half,
                   [&](std::size_t c, std::size_t r, double x, double y) {
                     // Flat bottom over the inner half of the width, straight banks outside.
                     const double d = segment_distance(x, y, f);
                     if (d >= half)
                       return;
                     const double k = d <= half * 0.5 ? 1.0 : (half - d) / (half * 0.5);
                     world.heights().at(c, r) -= static_cast<float>(f.depth * k);
                   });
      break;
    }
    case FeatureKind::kPath: {
      const double half = f.width * 0.5;
      for_nodes_in(g, std::min(f.x0, f.x1) - half, std::min(f.y0, f.y1) - half,
                   std::max(f.x0, f.x1) + half, std::max(f.y0, f.y1) + half,
                   [&](std::size_t c, std::size_t r, double x, double y) {
                     if (segment_distance(x, y, f) <= half)
                       world.materials().at(c, r) = f.material;
                   });
      break;
    }
    case FeatureKind::kPatch:
      for_nodes_in(g, f.x0, f.y0, f.x1, f.y1, [&](std::size_t c, std::size_t r, double, double) {
        world.materials().at(c, r) = f.material;
      });
      break;
    case FeatureKind::kTree:
      world.mutable_trees().push_back(
          Tree{f.x, f.y, f.trunk_radius, f.canopy_radius, f.canopy_base, f.height});
      break;
    case FeatureKind::kBush:
      world.mutable_bushes().push_back(Bush{f.x, f.y, f.radius, f.height});
      break;
    case FeatureKind::kRock:
      world.mutable_rocks().push_back(Rock{f.x, f.y, f.radius, f.height});
      break;
    case FeatureKind::kFence:
      fence(f, world);
      break;
    case FeatureKind::kScatter:
      scatter(spec, f, index, world);
      break;
    case FeatureKind::kHedge: {
      const double length = std::hypot(f.x1 - f.x0, f.y1 - f.y0);
      const double spacing = f.spacing > 0.0 ? f.spacing : f.radius;
      const auto n = static_cast<int>(std::floor(length / spacing + 1e-9));
      for (int i = 0; i <= n; ++i) {
        const double t = length > 0.0 ? std::min(1.0, i * spacing / length) : 0.0;
        world.mutable_bushes().push_back(
            Bush{f.x0 + t * (f.x1 - f.x0), f.y0 + t * (f.y1 - f.y0), f.radius, f.height});
      }
      break;
    }
    case FeatureKind::kCount:
      break;
  }
}

}  // namespace

void build_world(const WorldSpec& spec, World& world) {
  GridGeometry g;
  g.x_min = spec.x_min;
  g.y_min = spec.y_min;
  g.cell = spec.cell;
  g.cols = static_cast<std::size_t>(std::lround(spec.width / spec.cell)) + 1;
  g.rows = static_cast<std::size_t>(std::lround(spec.depth / spec.cell)) + 1;
  world.reset(g, spec.base_material, spec.seed);
  world.set_sky(spec.sky);
  procedural_terrain(spec, world);
  procedural_patches(spec, world);
  for (std::size_t i = 0; i < spec.features.size(); ++i)
    apply(spec, spec.features[i], i, world);
  vegetation(spec, world);
  world.index_objects();
}

}  // namespace traverse::sim
