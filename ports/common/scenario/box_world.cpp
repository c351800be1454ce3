#include "ports/common/scenario/box_world.hpp"

namespace revisit::scenario {
namespace {

// Narrows [t0, t1] to the parameters where the ray is between lo and hi on one axis.
// false if it never is. A zero direction component is handled without dividing by it.
bool clip_slab(float origin, float direction, float lo, float hi, float& t0, float& t1) {
  if (direction == 0.0f) return origin >= lo && origin <= hi;
  const float inv = 1.0f / direction;
  float a = (lo - origin) * inv;
  float b = (hi - origin) * inv;
  if (a > b) {
    const float swap = a;
    a = b;
    b = swap;
  }
  if (a > t0) t0 = a;
  if (b < t1) t1 = b;
  return t0 <= t1;
}

}  // namespace

bool cast_ray(const Box* boxes, std::size_t count, const Vec3f& origin, const Vec3f& direction,
              float max_t, float* t_hit) {
  bool found = false;
  float best = max_t;
  for (std::size_t i = 0; i < count; ++i) {
    const Box& b = boxes[i];
    float t0 = 0.0f;
    float t1 = best;
    if (!clip_slab(origin.x, direction.x, b.min.x, b.max.x, t0, t1) ||
        !clip_slab(origin.y, direction.y, b.min.y, b.max.y, t0, t1) ||
        !clip_slab(origin.z, direction.z, b.min.z, b.max.z, t0, t1)) {
      continue;
    }
    if (t0 > 0.0f && t0 < best) {
      best = t0;
      found = true;
    }
  }
  if (found) *t_hit = best;
  return found;
}

}  // namespace revisit::scenario
