#include "sim/world/material.hpp"

namespace traverse::sim {
namespace {

// Rolling resistance coefficients are the usual ones for a small wheeled robot: short grass
// 0.05-0.08, tall grass several times that, hard dirt 0.03, soft mulch 0.08, mud 0.12.
constexpr std::array<MaterialProperties, kMaterialCount> kMaterials = {{
    {"short_grass", {70, 120, 45}, 0.25, 0.3, 0.03, 0.08, 0.2, 0.06, 0.0, 10},
    {"tall_grass", {120, 140, 60}, 0.35, 0.5, 0.6, 1.0, 0.9, 0.25, 0.1, 90},
    {"dirt_road", {130, 105, 75}, 0.15, 0.5, 0.0, 0.0, 0.0, 0.03, 0.05, 0},
    {"mulch_path", {95, 60, 35}, 0.3, 0.15, 0.0, 0.0, 0.1, 0.08, 0.05, 5},
    {"lime_path", {225, 225, 215}, 0.1, 0.4, 0.0, 0.0, 0.0, 0.04, 0.05, 0},
    {"mud", {75, 55, 40}, 0.2, 0.8, 0.0, 0.0, 0.3, 0.12, 0.6, 120},
}};

constexpr std::array<std::string_view, kMaterialCount> kNames = {
    kMaterials[0].name, kMaterials[1].name, kMaterials[2].name,
    kMaterials[3].name, kMaterials[4].name, kMaterials[5].name,
};

}  // namespace

const MaterialProperties& material_properties(Material material) {
  const auto i = static_cast<std::size_t>(material);
  return kMaterials[i < kMaterialCount ? i : 0];
}

std::span<const std::string_view> material_names() {
  return kNames;
}

}  // namespace traverse::sim
