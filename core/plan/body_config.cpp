#include "core/plan/body_config.hpp"

#include <cmath>

namespace revisit::plan {
namespace {
float min3(float a, float b, float c) { return a < b ? (a < c ? a : c) : (b < c ? b : c); }
bool positive(float v) { return v > 0.0f && std::isfinite(v); }
}  // namespace

float BodyConfig::bounding_radius_m() const {
  switch (shape) {
    case Shape::kSphere:
      return radius_m;
    case Shape::kBox:
      return norm(half_extents_m);
    case Shape::kCylinder:
      return std::sqrt(radius_m * radius_m + half_height_m * half_height_m);
  }
  return radius_m;
}

float BodyConfig::inscribed_radius_m() const {
  switch (shape) {
    case Shape::kSphere:
      return radius_m;
    case Shape::kBox:
      return min3(half_extents_m.x, half_extents_m.y, half_extents_m.z);
    case Shape::kCylinder:
      return radius_m < half_height_m ? radius_m : half_height_m;
  }
  return radius_m;
}

bool BodyConfig::valid() const {
  switch (shape) {
    case Shape::kSphere:
      return positive(radius_m);
    case Shape::kBox:
      return positive(half_extents_m.x) && positive(half_extents_m.y) && positive(half_extents_m.z);
    case Shape::kCylinder:
      return positive(radius_m) && positive(half_height_m);
  }
  return false;
}

}  // namespace revisit::plan
