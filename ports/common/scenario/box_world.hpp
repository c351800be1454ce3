#pragma once
#include <cstddef>

#include "core/plan/plan_types.hpp"

namespace revisit::scenario {

using plan::Vec3f;

// An axis-aligned solid box of the scenario world, [min, max] in metres.
struct Box {
  Vec3f min;
  Vec3f max;
};

// Exact ray cast against boxes with plain IEEE float operations (no libm), so that host, aarch64
// and Cortex-M7 find the same hits bit for bit. The ray is origin + t * direction, t > 0
// (direction need not be unit length). Returns true and the smallest entry t below max_t if a
// box is hit; a ray starting inside a box does not hit that box.
bool cast_ray(const Box* boxes, std::size_t count, const Vec3f& origin, const Vec3f& direction,
              float max_t, float* t_hit);

}  // namespace revisit::scenario
