// The objects standing on the simulated ground (DESIGN.md section 8; paper section 3.1 figure 7:
// trees along a road, an orange plastic fence): what the renderer draws and what the vehicle's
// bumper and infrared sensors meet. Solid parts are discs (trunks, bushes, rocks) and capsules
// (fence segments) in the horizontal plane, each with a height above the ground.
#pragma once

#include <cstddef>
#include <cstdint>

namespace traverse::sim {

// The trunk is solid up to `height`; the canopy (from canopy_base to height, canopy_radius wide)
// is cover only: it hides the ground from the cameras but the vehicle passes beneath it.
struct Tree {
  double x = 0.0;
  double y = 0.0;
  double trunk_radius = 0.15;
  double canopy_radius = 2.0;
  double canopy_base = 1.5;
  double height = 6.0;
};

// Dense bushes are solid to the bumper (the LAGR cul-de-sac was made of them).
struct Bush {
  double x = 0.0;
  double y = 0.0;
  double radius = 0.8;
  double height = 1.5;
};

struct Rock {
  double x = 0.0;
  double y = 0.0;
  double radius = 0.3;
  double height = 0.4;
};

// One straight piece of the orange fence (a fence with a gap is two segments).
struct FenceSegment {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 0.0;
  double y1 = 0.0;
  double height = 1.0;
  double thickness = 0.05;
};

enum class ObjectKind : std::uint8_t { kNone, kTree, kBush, kRock, kFence };

const char* to_string(ObjectKind kind);

// A solid object met by a disc or a ray.
struct ObjectContact {
  ObjectKind kind = ObjectKind::kNone;
  std::size_t index = 0;  // into World::trees(), bushes(), rocks() or fences()
  double distance = 0.0;  // disc: gap to the object's surface (negative: overlap); ray: range
  double x = 0.0;         // the nearest point of the object's surface
  double y = 0.0;
  double height = 0.0;  // how tall the object is there
};

}  // namespace traverse::sim
