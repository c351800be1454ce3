#pragma once
#include "core/plan/plan_types.hpp"

namespace revisit::plan {

// The robot's body for collision checking, centred on the node position and aligned with the
// world axes (it does not turn with yaw: for a drone the sphere or a vertical cylinder is the
// usual choice, and a box stays conservative if it covers the body at every yaw).
struct BodyConfig {
  enum class Shape : unsigned char { kSphere, kBox, kCylinder };
  Shape shape = Shape::kSphere;
  float radius_m = 0.3f;                    // sphere and cylinder
  float half_height_m = 0.15f;              // cylinder, along z
  Vec3f half_extents_m{0.3f, 0.3f, 0.15f};  // box

  // Radius of the smallest sphere around the centre that holds the body.
  float bounding_radius_m() const;
  // Radius of the largest sphere around the centre inside the body.
  float inscribed_radius_m() const;
  bool valid() const;
};

}  // namespace revisit::plan
