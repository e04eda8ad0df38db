// The simulated world's ground truth (DESIGN.md section 8): the height field, the material and
// vegetation maps on one 0.1 m grid, the objects and the sky. Everything the renderer, the
// vehicle model and the sensors need is a query here; queries never allocate. Coordinates are
// local metres: x east, y north (UTM grid axes), z up, origin at the course's UTM origin.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mapping/cost/cost.hpp"
#include "sim/world/grid.hpp"
#include "sim/world/material.hpp"
#include "sim/world/object_index.hpp"
#include "sim/world/objects.hpp"
#include "sim/world/sky.hpp"
#include "sim/world/value_noise.hpp"

namespace traverse::sim {

struct RayHit {
  bool hit = false;
  double range = 0.0;
  std::array<double, 3> point{};
  ObjectKind object = ObjectKind::kNone;  // kNone: the ground
  std::size_t index = 0;
};

class World {
 public:
  // Start-up: sizes the grids (heights 0, `base` material, no vegetation, no objects).
  void reset(const GridGeometry& geometry, Material base, std::uint32_t seed);

  const GridGeometry& geometry() const { return heights_.geometry(); }
  bool contains(double x, double y) const { return geometry().contains(x, y); }

  // Bilinear between the four surrounding nodes; clamped at the border.
  double height(double x, double y) const;
  // Upward unit normal from the bilinear surface's gradient.
  std::array<double, 3> normal(double x, double y) const;
  // Steepest slope at (x, y) as rise over run.
  double slope(double x, double y) const;
  Material material_at(double x, double y) const;
  const MaterialProperties& properties_at(double x, double y) const {
    return material_properties(material_at(x, y));
  }
  double vegetation_height(double x, double y) const;

  std::span<const Tree> trees() const { return trees_; }
  std::span<const Bush> bushes() const { return bushes_; }
  std::span<const Rock> rocks() const { return rocks_; }
  std::span<const FenceSegment> fences() const { return fences_; }
  const SkyLighting& sky() const { return sky_; }
  // For the renderer's ground texture, seeded with the world.
  const ValueNoise& texture_noise() const { return texture_noise_; }

  // The solid object nearest to the disc (x, y, radius) among those it touches or overlaps;
  // false when the disc is clear of every solid.
  bool disc_contact(double x, double y, double radius, ObjectContact& contact) const;
  // First solid object along a horizontal ray from (x, y) at `z_above_ground` (objects lower
  // than that are passed over); false when none within max_range.
  bool horizontal_ray(double x, double y, double heading_rad, double z_above_ground,
                      double max_range, ObjectContact& contact) const;
  // First intersection of a 3D ray with the ground or a solid object or a tree canopy (marched
  // at half a cell over the ground, exact against objects); for the renderer and range sensors.
  bool ray_cast(const std::array<double, 3>& origin, const std::array<double, 3>& direction,
                double max_range, RayHit& hit) const;

  // Ground truth for the reports: material cost, raised on slopes, lethal on steep slopes
  // (ditch banks) and under solid objects.
  mapping::Cost true_cost(double x, double y) const;

  // Start-up editing, used by build_world().
  Grid<float>& heights() { return heights_; }
  Grid<Material>& materials() { return materials_; }
  Grid<std::uint8_t>& vegetation_cm() { return vegetation_cm_; }
  std::vector<Tree>& mutable_trees() { return trees_; }
  std::vector<Bush>& mutable_bushes() { return bushes_; }
  std::vector<Rock>& mutable_rocks() { return rocks_; }
  std::vector<FenceSegment>& mutable_fences() { return fences_; }
  void set_sky(const SkyLighting& sky) { sky_ = sky; }
  // Rebuilds the object index; call after editing the object lists (build_world does).
  void index_objects();
  const ObjectIndex& object_index() const { return index_; }

 private:
  Grid<float> heights_;
  Grid<Material> materials_;
  Grid<std::uint8_t> vegetation_cm_;
  std::vector<Tree> trees_;
  std::vector<Bush> bushes_;
  std::vector<Rock> rocks_;
  std::vector<FenceSegment> fences_;
  SkyLighting sky_;
  ValueNoise texture_noise_;
  ObjectIndex index_;
};

// Slopes steeper than this are lethal in the true cost (the vehicle tips or cannot climb).
constexpr double kLethalSlope = 0.6;

}  // namespace traverse::sim
