// Builds a World from its WorldSpec at start-up (DESIGN.md section 8): procedural terrain and
// material patches from the seed, then the explicit features in file order (later features
// paint over earlier ones). Deterministic: the same spec gives the same world, bit for bit.
#pragma once

#include "sim/world/world.hpp"
#include "sim/world/world_spec.hpp"

namespace traverse::sim {

// The spec is assumed valid (the course loader checks it).
void build_world(const WorldSpec& spec, World& world);

}  // namespace traverse::sim
