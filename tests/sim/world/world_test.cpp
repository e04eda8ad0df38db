// World queries with known answers (DESIGN.md section 8): explicit features on a flat world, so
// every expected value follows from the feature's definition by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "sim/world/true_cost_export.hpp"
#include "sim/world/world.hpp"
#include "sim/world/world_builder.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::sim {
namespace {

// A flat 20 m x 20 m world centred on the origin, no procedural relief.
WorldSpec flat_spec() {
  WorldSpec spec;
  spec.x_min = -10.0;
  spec.y_min = -10.0;
  spec.width = 20.0;
  spec.depth = 20.0;
  spec.cell = 0.1;
  spec.seed = 5;
  spec.roughness_m = 0.0;
  spec.hill_amplitude_m = 0.0;
  return spec;
}

Feature feature(FeatureKind kind) {
  Feature f;
  f.kind = kind;
  return f;
}

TEST(World, GeometryIsTenCentimetreNodes) {
  World world;
  build_world(flat_spec(), world);
  EXPECT_EQ(world.geometry().cols, 201u);
  EXPECT_EQ(world.geometry().rows, 201u);
  EXPECT_DOUBLE_EQ(world.geometry().x_max(), 10.0);
  EXPECT_TRUE(world.contains(0.0, 0.0));
  EXPECT_FALSE(world.contains(10.5, 0.0));
}

TEST(World, HillHeightAtTopAndHalfRadius) {
  WorldSpec spec = flat_spec();
  Feature hill = feature(FeatureKind::kHill);
  hill.x = 3.0;
  hill.y = -2.0;
  hill.radius = 4.0;
  hill.height = 1.5;
  spec.features.push_back(hill);
  World world;
  build_world(spec, world);
  // Profile height * (1 + cos(pi d / r)) / 2: 1.5 at the top, 0.75 at d = 2, 0 from d = 4.
  EXPECT_NEAR(world.height(3.0, -2.0), 1.5, 1e-6);
  EXPECT_NEAR(world.height(5.0, -2.0), 0.75, 1e-6);
  EXPECT_NEAR(world.height(3.0, 2.0), 0.0, 1e-6);
  EXPECT_NEAR(world.height(-5.0, 5.0), 0.0, 1e-9);
  // Bilinear between nodes: halfway between 5.0 and 5.1 is the mean of the two node values.
  const double h50 = 0.75;
  const double h51 = 1.5 * 0.5 * (1.0 + std::cos(std::numbers::pi * 2.1 / 4.0));
  EXPECT_NEAR(world.height(5.05, -2.0), 0.5 * (h50 + h51), 1e-6);
  // At the top the surface is level; on the flank the normal leans away from the top.
  EXPECT_NEAR(world.normal(3.0, -2.0)[2], 1.0, 1e-3);
  EXPECT_GT(world.normal(5.0, -2.0)[0], 0.3);
}

TEST(World, TiltIsAPlaneWithExactNormal) {
  WorldSpec spec = flat_spec();
  spec.tilt_x = 0.2;
  World world;
  build_world(spec, world);
  EXPECT_NEAR(world.height(5.0, 3.0), 1.0, 1e-6);
  EXPECT_NEAR(world.height(-2.55, 0.0), -0.51, 1e-6);
  const auto n = world.normal(1.23, 4.56);
  const double k = 1.0 / std::sqrt(1.04);
  EXPECT_NEAR(n[0], -0.2 * k, 1e-6);
  EXPECT_NEAR(n[1], 0.0, 1e-6);
  EXPECT_NEAR(n[2], k, 1e-6);
  EXPECT_NEAR(world.slope(1.23, 4.56), 0.2, 1e-6);
}

TEST(World, DitchDepthAndBanks) {
  WorldSpec spec = flat_spec();
  Feature ditch = feature(FeatureKind::kDitch);
  ditch.x0 = 0.0;
  ditch.y0 = -5.0;
  ditch.x1 = 0.0;
  ditch.y1 = 5.0;
  ditch.width = 2.0;
  ditch.depth = 0.8;
  spec.features.push_back(ditch);
  World world;
  build_world(spec, world);
  // Flat bottom 1 m wide (|x| <= 0.5), straight banks to the rim at |x| = 1.
  EXPECT_NEAR(world.height(0.0, 0.0), -0.8, 1e-6);
  EXPECT_NEAR(world.height(0.5, 2.0), -0.8, 1e-6);
  EXPECT_NEAR(world.height(-0.7, 2.0), -0.48, 1e-6);
  EXPECT_NEAR(world.height(1.2, 0.0), 0.0, 1e-9);
  // Banks rise 0.8 m over 0.5 m: lethal. The bottom is level short grass.
  EXPECT_NEAR(world.slope(0.75, 0.0), 1.6, 1e-6);
  EXPECT_EQ(world.true_cost(0.75, 0.0), mapping::kCostLethal);
  EXPECT_EQ(world.true_cost(0.05, 0.0), material_properties(Material::kShortGrass).true_cost);
}

TEST(World, MaterialOnLimePathAndVegetation) {
  WorldSpec spec = flat_spec();
  Feature path = feature(FeatureKind::kPath);
  path.x0 = -8.0;
  path.y0 = 0.0;
  path.x1 = 8.0;
  path.y1 = 0.0;
  path.width = 2.0;
  path.material = Material::kLimePath;
  Feature grass = feature(FeatureKind::kPatch);
  grass.x0 = -9.0;
  grass.y0 = 5.0;
  grass.x1 = -5.0;
  grass.y1 = 9.0;
  grass.material = Material::kTallGrass;
  spec.features = {path, grass};
  World world;
  build_world(spec, world);
  EXPECT_EQ(world.material_at(0.0, 0.0), Material::kLimePath);
  EXPECT_EQ(world.material_at(3.0, -0.9), Material::kLimePath);
  EXPECT_EQ(world.material_at(3.0, 1.2), Material::kShortGrass);
  EXPECT_EQ(world.material_at(-8.9, 0.0), Material::kLimePath);  // round end cap
  EXPECT_EQ(world.material_at(-7.0, 7.0), Material::kTallGrass);
  EXPECT_EQ(world.properties_at(0.0, 0.0).name, "lime_path");
  EXPECT_EQ(world.vegetation_height(0.0, 0.0), 0.0);
  for (double y = 5.0; y <= 9.0; y += 0.37) {
    const double v = world.vegetation_height(-7.0, y);
    EXPECT_GE(v, 0.6);
    EXPECT_LE(v, 1.0);
  }
}

TEST(World, TreeTrunkCollisionRadiusAndCanopy) {
  WorldSpec spec = flat_spec();
  Feature tree = feature(FeatureKind::kTree);
  tree.x = 2.0;
  tree.y = 3.0;
  tree.trunk_radius = 0.2;
  tree.canopy_radius = 2.0;
  tree.canopy_base = 1.5;
  tree.height = 6.0;
  spec.features.push_back(tree);
  World world;
  build_world(spec, world);
  ASSERT_EQ(world.trees().size(), 1u);
  ObjectContact contact;
  // A 0.25 m disc touches the 0.2 m trunk when its centre is within 0.45 m.
  EXPECT_FALSE(world.disc_contact(2.5, 3.0, 0.25, contact));
  ASSERT_TRUE(world.disc_contact(2.4, 3.0, 0.25, contact));
  EXPECT_EQ(contact.kind, ObjectKind::kTree);
  EXPECT_NEAR(contact.distance, -0.05, 1e-12);
  EXPECT_NEAR(contact.x, 2.2, 1e-12);
  EXPECT_NEAR(contact.y, 3.0, 1e-12);
  EXPECT_EQ(world.true_cost(2.1, 3.0), mapping::kCostLethal);
  // The canopy is cover, not a solid: under it the ground is free.
  EXPECT_FALSE(world.disc_contact(3.5, 3.0, 0.3, contact));

  // A horizontal ray at 0.3 m from 5 m away meets the trunk at 4.8 m.
  ASSERT_TRUE(world.horizontal_ray(-3.0, 3.0, 0.0, 0.3, 10.0, contact));
  EXPECT_NEAR(contact.distance, 4.8, 1e-9);
  EXPECT_FALSE(world.horizontal_ray(-3.0, 3.0, std::numbers::pi, 0.3, 10.0, contact));

  // 3D: a level ray at 1 m hits the trunk; one at 3 m hits the canopy's edge at 2 m radius.
  RayHit hit;
  ASSERT_TRUE(world.ray_cast({-3.0, 3.0, 1.0}, {1.0, 0.0, 0.0}, 20.0, hit));
  EXPECT_EQ(hit.object, ObjectKind::kTree);
  EXPECT_NEAR(hit.range, 4.8, 1e-9);
  ASSERT_TRUE(world.ray_cast({-3.0, 3.0, 3.0}, {1.0, 0.0, 0.0}, 20.0, hit));
  EXPECT_NEAR(hit.range, 3.0, 1e-9);
  // Looking down 45 degrees from 2 m over open ground: the ground 2 m ahead, range 2 sqrt 2.
  ASSERT_TRUE(world.ray_cast({-6.0, -6.0, 2.0}, {1.0, 0.0, -1.0}, 20.0, hit));
  EXPECT_EQ(hit.object, ObjectKind::kNone);
  EXPECT_NEAR(hit.range, 2.0 * std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(hit.point[0], -4.0, 1e-5);
}

TEST(World, FenceWithGapIsTwoSegments) {
  WorldSpec spec = flat_spec();
  Feature fence = feature(FeatureKind::kFence);
  fence.x0 = 0.0;
  fence.y0 = -5.0;
  fence.x1 = 0.0;
  fence.y1 = 5.0;
  fence.height = 1.0;
  fence.gap_at = 5.0;
  fence.gap_width = 2.0;
  spec.features.push_back(fence);
  World world;
  build_world(spec, world);
  ASSERT_EQ(world.fences().size(), 2u);
  EXPECT_NEAR(world.fences()[0].y1, -1.0, 1e-12);
  EXPECT_NEAR(world.fences()[1].y0, 1.0, 1e-12);
  ObjectContact contact;
  EXPECT_FALSE(world.disc_contact(0.0, 0.0, 0.9, contact));
  ASSERT_TRUE(world.disc_contact(0.1, 2.0, 0.1, contact));
  EXPECT_EQ(contact.kind, ObjectKind::kFence);
  ASSERT_TRUE(world.horizontal_ray(-4.0, 3.0, 0.0, 0.3, 10.0, contact));
  EXPECT_NEAR(contact.distance, 4.0, 1e-9);
  EXPECT_FALSE(world.horizontal_ray(-4.0, 0.0, 0.0, 0.3, 10.0, contact));
}

TEST(World, HedgeAndScatterPlaceObjects) {
  WorldSpec spec = flat_spec();
  Feature path = feature(FeatureKind::kPath);
  path.x0 = -10.0;
  path.x1 = 10.0;
  path.width = 3.0;
  path.material = Material::kMulchPath;
  Feature hedge = feature(FeatureKind::kHedge);
  hedge.x0 = -4.0;
  hedge.y0 = 6.0;
  hedge.x1 = 4.0;
  hedge.y1 = 6.0;
  hedge.radius = 0.8;
  hedge.height = 2.0;
  hedge.spacing = 0.8;
  Feature scatter = feature(FeatureKind::kScatter);
  scatter.object = ObjectKind::kRock;
  scatter.count = 200;
  scatter.x0 = -9.0;
  scatter.y0 = -9.0;
  scatter.x1 = 9.0;
  scatter.y1 = 9.0;
  spec.features = {path, hedge, scatter};
  spec.keep_clear_points = {{-8.0, -8.0}};
  spec.keep_clear_m = 3.0;
  World world;
  build_world(spec, world);
  // 8 m at 0.8 m spacing: 11 bushes including both ends.
  EXPECT_EQ(world.bushes().size(), 11u);
  EXPECT_GT(world.rocks().size(), 100u);
  for (const Rock& r : world.rocks()) {
    EXPECT_GT(std::abs(r.y), 1.5 + 1.5 - 1e-9);  // off the path, with the 1.5 m margin
    EXPECT_GT(std::hypot(r.x + 8.0, r.y + 8.0), 3.0);
  }
}

TEST(World, SameSeedSameWorldOtherSeedOther) {
  WorldSpec spec = flat_spec();
  spec.roughness_m = 0.05;
  spec.hill_amplitude_m = 0.5;
  spec.hill_scale_m = 8.0;
  spec.patch_fraction = 0.3;
  World a;
  World b;
  World c;
  build_world(spec, a);
  build_world(spec, b);
  spec.seed = 6;
  build_world(spec, c);
  bool same = true;
  bool differs = false;
  std::size_t patches = 0;
  const GridGeometry& g = a.geometry();
  for (std::size_t r = 0; r < g.rows; ++r) {
    for (std::size_t col = 0; col < g.cols; ++col) {
      same = same && std::memcmp(&a.heights().at(col, r), &b.heights().at(col, r), 4) == 0 &&
             a.materials().at(col, r) == b.materials().at(col, r);
      differs = differs || a.heights().at(col, r) != c.heights().at(col, r);
      patches += a.materials().at(col, r) == Material::kTallGrass;
    }
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  const double fraction = static_cast<double>(patches) / static_cast<double>(g.cols * g.rows);
  EXPECT_NEAR(fraction, 0.3, 0.1);
  // Relief stays within the amplitudes.
  for (double x = -9.0; x < 9.0; x += 0.77)
    EXPECT_LE(std::abs(a.height(x, 1.0)), 0.55);
}

TEST(World, SunDirectionAndIllumination) {
  SkyLighting sky;
  sky.sun_azimuth_deg = 90.0;
  sky.sun_elevation_deg = 0.0;
  const auto east = sky.sun_direction();
  EXPECT_NEAR(east[0], 1.0, 1e-12);
  EXPECT_NEAR(east[1], 0.0, 1e-12);
  sky.sun_elevation_deg = 90.0;
  EXPECT_NEAR(sky.sun_direction()[2], 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(sky.illumination(12.0), 1.0);
  sky.change_period_s = 60.0;
  sky.change_amplitude = 0.4;
  EXPECT_NEAR(sky.illumination(0.0), 1.0, 1e-12);
  EXPECT_NEAR(sky.illumination(30.0), 0.6, 1e-12);
}

TEST(World, TrueCostRasterWritesPgm) {
  WorldSpec spec = flat_spec();
  Feature rock = feature(FeatureKind::kRock);
  rock.x = 0.0;
  rock.y = 5.0;
  rock.radius = 0.5;
  Feature mud = feature(FeatureKind::kPatch);
  mud.x0 = -9.0;
  mud.y0 = -9.0;
  mud.x1 = -5.0;
  mud.y1 = -5.0;
  mud.material = Material::kMud;
  spec.features = {rock, mud};
  World world;
  build_world(spec, world);
  const CostRaster raster = true_cost_raster(world, 0.2);
  ASSERT_EQ(raster.cols, 101u);
  ASSERT_EQ(raster.rows, 101u);
  // Row 0 is north (y = 10): the rock at y = 5 is row 25, x = 0 is column 50.
  EXPECT_EQ(raster.cells[25 * 101 + 50], mapping::kCostLethal);
  EXPECT_EQ(raster.cells[50 * 101 + 50], 10);   // short grass
  EXPECT_EQ(raster.cells[85 * 101 + 10], 120);  // mud at (-8, -7)
  test::TempDir dir;
  const std::string path = (dir.path() / "cost.pgm").string();
  std::string error;
  ASSERT_TRUE(write_pgm(path, raster, error)) << error;
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header = "P5\n101 101\n255\n";
  ASSERT_EQ(bytes.size(), header.size() + 101u * 101u);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  EXPECT_EQ(static_cast<unsigned char>(bytes[header.size() + 25 * 101 + 50]), 255);
  EXPECT_FALSE(write_pgm((dir.path() / "missing" / "x.pgm").string(), raster, error));
  EXPECT_NE(error.find("missing/x.pgm: cannot create"), std::string::npos) << error;
}

// The bucket index must find exactly what a scan over every object finds.
TEST(World, IndexedQueriesMatchABruteForceScan) {
  WorldSpec spec = flat_spec();
  spec.x_min = -30.0;
  spec.y_min = -30.0;
  spec.width = 60.0;
  spec.depth = 60.0;
  spec.cell = 0.2;
  for (ObjectKind kind : {ObjectKind::kTree, ObjectKind::kBush, ObjectKind::kRock}) {
    Feature scatter = feature(FeatureKind::kScatter);
    scatter.object = kind;
    scatter.count = 150;
    scatter.x0 = -32.0;  // a little beyond the world: border buckets
    scatter.y0 = -30.0;
    scatter.x1 = 30.0;
    scatter.y1 = 32.0;
    spec.features.push_back(scatter);
  }
  World world;
  build_world(spec, world);
  struct Disc {
    double x, y, r, h;
  };
  std::vector<Disc> solids;
  for (const Tree& t : world.trees())
    solids.push_back({t.x, t.y, t.trunk_radius, t.height});
  for (const Bush& b : world.bushes())
    solids.push_back({b.x, b.y, b.radius, b.height});
  for (const Rock& r : world.rocks())
    solids.push_back({r.x, r.y, r.radius, r.height});
  ASSERT_GT(solids.size(), 300u);
  std::mt19937 rng(4);
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng()) / 4294967296.0);
  };
  int hits = 0;
  for (int n = 0; n < 2000; ++n) {
    const double x = uniform(-29.0, 29.0);
    const double y = uniform(-29.0, 29.0);
    const double r = uniform(0.05, 1.5);
    double deepest = 1e9;
    for (const Disc& d : solids)
      deepest = std::min(deepest, std::hypot(x - d.x, y - d.y) - d.r - r);
    ObjectContact contact;
    ASSERT_EQ(world.disc_contact(x, y, r, contact), deepest <= 0.0) << x << "," << y;
    if (deepest <= 0.0) {
      EXPECT_NEAR(contact.distance, deepest, 1e-12);
    }

    const double heading = uniform(-3.2, 3.2);
    const double z = uniform(0.1, 1.0);
    const double dx = std::cos(heading);
    const double dy = std::sin(heading);
    double nearest = 25.0;
    for (const Disc& d : solids) {
      if (d.h <= z)
        continue;
      const double along = (d.x - x) * dx + (d.y - y) * dy;
      const double off2 = std::pow(std::hypot(d.x - x, d.y - y), 2) - along * along;
      if (std::hypot(d.x - x, d.y - y) <= d.r) {
        nearest = 0.0;
      } else if (along > 0.0 && off2 <= d.r * d.r) {
        nearest = std::min(nearest, along - std::sqrt(d.r * d.r - off2));
      }
    }
    const bool found = world.horizontal_ray(x, y, heading, z, 25.0, contact);
    ASSERT_EQ(found, nearest < 25.0) << x << "," << y << " heading " << heading;
    if (found) {
      EXPECT_NEAR(contact.distance, nearest, 1e-9);
      ++hits;
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(World, QueriesDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());  // so a zero below means something
  WorldSpec spec = flat_spec();
  Feature tree = feature(FeatureKind::kTree);
  tree.x = 1.0;
  spec.features.push_back(tree);
  World world;
  build_world(spec, world);
  double sink = 0.0;
  const auto allocations = test::allocations_in_steady_state(2, 100, [&] {
    ObjectContact contact;
    RayHit hit;
    sink += world.height(0.3, 0.4) + world.normal(0.3, 0.4)[2] + world.vegetation_height(1, 1);
    sink += world.disc_contact(0.0, 0.0, 0.5, contact) ? 1.0 : 0.0;
    sink += world.horizontal_ray(-5.0, 0.0, 0.0, 0.3, 10.0, contact) ? contact.distance : 0.0;
    sink += world.ray_cast({-5.0, 0.0, 1.0}, {1.0, 0.0, -0.1}, 20.0, hit) ? hit.range : 0.0;
    sink += world.true_cost(2.0, 2.0);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(sink, 0.0);
}

}  // namespace
}  // namespace traverse::sim
