#pragma once
#include <cmath>
#include <cstdint>

namespace revisit::plan {

// A point or direction in the world frame, metres. Float everywhere so that host and ARM
// compute the same bits (no double promotion in core).
struct Vec3f {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;

  friend constexpr Vec3f operator+(const Vec3f& a, const Vec3f& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
  }
  friend constexpr Vec3f operator-(const Vec3f& a, const Vec3f& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
  }
  friend constexpr Vec3f operator*(const Vec3f& a, float s) { return {a.x * s, a.y * s, a.z * s}; }
  friend constexpr bool operator==(const Vec3f& a, const Vec3f& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend constexpr bool operator!=(const Vec3f& a, const Vec3f& b) { return !(a == b); }
};

constexpr float dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr float squared_norm(const Vec3f& a) { return dot(a, a); }
inline float norm(const Vec3f& a) { return std::sqrt(squared_norm(a)); }
inline float distance(const Vec3f& a, const Vec3f& b) { return norm(a - b); }
inline bool is_finite(const Vec3f& a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

// Squared distance from p to the closest point of segment [a, b] (a == b allowed).
inline float squared_distance_to_segment(const Vec3f& p, const Vec3f& a, const Vec3f& b) {
  const Vec3f ab = b - a;
  const float len2 = squared_norm(ab);
  float t = 0.0f;
  if (len2 > 0.0f) {
    t = dot(p - a, ab) / len2;
    t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
  }
  return squared_norm(p - (a + ab * t));
}

// Closed axis-aligned box [min, max].
struct Aabb {
  Vec3f min;
  Vec3f max;

  constexpr bool contains(const Vec3f& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z &&
           p.z <= max.z;
  }
  constexpr bool valid() const { return min.x <= max.x && min.y <= max.y && min.z <= max.z; }
};

// Index of a node in the planner's arena. kNoNode marks "none" (no parent, end of a list).
using NodeIndex = std::uint16_t;
constexpr NodeIndex kNoNode = 0xFFFF;
constexpr std::uint32_t kMaxNodes = 0xFFFF;  // every index below kNoNode is usable

}  // namespace revisit::plan
