// Ground materials of the simulated world (DESIGN.md section 8; paper sections 3.1 and 3.2: mulch
// and white lime paths, tall grass that looks like an obstacle but is traversable, mud). Each
// material carries what the renderer needs (colour, texture), what the vehicle feels (rolling
// resistance, compliance, slipperiness) and the true traversability cost used by the reports.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "mapping/cost/cost.hpp"

namespace traverse::sim {

enum class Material : std::uint8_t {
  kShortGrass,
  kTallGrass,
  kDirtRoad,
  kMulchPath,
  kLimePath,
  kMud,
  kCount,
};

constexpr std::size_t kMaterialCount = static_cast<std::size_t>(Material::kCount);

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

struct MaterialProperties {
  std::string_view name;     // as written in course files
  Rgb colour;                // base albedo
  double texture_amplitude;  // 0..1, relative brightness variation of the texture noise
  double texture_scale_m;    // wavelength of the texture noise
  double vegetation_min_m;   // vegetation height varies between min and max over the ground
  double vegetation_max_m;
  double compliance;          // 0 rigid .. 1 fully bends away (tall grass)
  double rolling_resistance;  // coefficient: resisting force / normal force
  double slipperiness;        // 0 dry grip .. 1 ice; scales the available traction down
  mapping::Cost true_cost;    // ground truth for the reports (0 free .. 250)
};

const MaterialProperties& material_properties(Material material);

// The names in enum order, for config choices.
std::span<const std::string_view> material_names();

}  // namespace traverse::sim
