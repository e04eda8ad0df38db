// What a world is made of, as a course file states it (DESIGN.md section 8; docs/courses.md):
// the area, the seed and procedural parameters, the sky, and an ordered list of explicit
// features. build_world() turns it into a World at start-up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/material.hpp"
#include "sim/world/objects.hpp"
#include "sim/world/sky.hpp"

namespace traverse::sim {

enum class FeatureKind : std::uint8_t {
  kHill,   // cosine-profiled bump (or hollow, with a negative height) at x, y
  kDitch,  // negative obstacle carved along x0,y0 - x1,y1: flat bottom, sloped banks
  kTree,
  kBush,
  kRock,
  kFence,    // x0,y0 - x1,y1 with an optional gap
  kPath,     // a strip of `material` along x0,y0 - x1,y1, `width` wide
  kPatch,    // a rectangle x0..x1, y0..y1 of `material`
  kScatter,  // `count` random objects of `object` in the rectangle x0..x1, y0..y1, off paths
  kHedge,    // a row of bushes along x0,y0 - x1,y1, one every `spacing` metres
  kCount,
};

struct Feature {
  FeatureKind kind = FeatureKind::kHill;
  int line = 0;  // in the course file, for messages
  double x = 0.0, y = 0.0;
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double radius = 0.0;
  double height = 0.0;
  double width = 0.0;
  double depth = 0.0;
  double trunk_radius = 0.15;
  double canopy_radius = 2.0;
  double canopy_base = 1.5;
  double gap_at = 0.0;  // fence: distance of the gap's centre from x0,y0
  double gap_width = 0.0;
  double spacing = 0.0;  // hedge: between bush centres
  Material material = Material::kShortGrass;
  ObjectKind object = ObjectKind::kTree;  // scatter
  int count = 0;
};

struct WorldSpec {
  double x_min = -75.0;
  double y_min = -75.0;
  double width = 150.0;  // along x
  double depth = 150.0;  // along y
  double cell = 0.1;
  std::uint32_t seed = 1;
  Material base_material = Material::kShortGrass;
  // Procedural terrain: small roughness, rolling hills, and a plane tilt (rise per metre).
  double roughness_m = 0.03;
  double roughness_scale_m = 2.0;
  double hill_amplitude_m = 0.5;
  double hill_scale_m = 40.0;
  double tilt_x = 0.0;
  double tilt_y = 0.0;
  // Procedural patches of a second material where the noise exceeds a threshold.
  Material patch_material = Material::kTallGrass;
  double patch_fraction = 0.0;  // 0..1 of the area, roughly
  double patch_scale_m = 15.0;
  // Scattered objects stay this far from these points (the start and the goal).
  double keep_clear_m = 3.0;
  std::vector<std::pair<double, double>> keep_clear_points;
  SkyLighting sky;
  std::vector<Feature> features;
};

}  // namespace traverse::sim
