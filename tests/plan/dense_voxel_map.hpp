#pragma once
// A small dense voxel map behind OccupancyQuery, for planner tests and the planner benchmark,
// plus brute-force collision references for the robot body.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/map/map_types.hpp"
#include "core/plan/body_config.hpp"
#include "core/plan/plan_types.hpp"

namespace revisit::test {

class DenseVoxelMap final : public map::OccupancyQuery {
 public:
  // Voxels with keys in [lo, lo + dims) are stored, all `fill`; everything else is `outside`.
  DenseVoxelMap(float res_m, map::VoxelKey lo, map::VoxelKey dims,
                map::VoxelState fill = map::VoxelState::kFree,
                map::VoxelState outside = map::VoxelState::kUnknown)
      : res_(res_m),
        lo_(lo),
        dims_(dims),
        outside_(outside),
        cells_(static_cast<std::size_t>(dims.x) * dims.y * dims.z, fill) {}

  float resolution_m() const override { return res_; }
  map::VoxelState state(const map::VoxelKey& k) const override {
    const std::int64_t i = index(k);
    return i < 0 ? outside_ : cells_[static_cast<std::size_t>(i)];
  }

  void set(const map::VoxelKey& k, map::VoxelState s) {
    const std::int64_t i = index(k);
    if (i >= 0) cells_[static_cast<std::size_t>(i)] = s;
  }
  // Every voxel overlapping the open box (min, max) gets state s.
  void fill_box(const plan::Vec3f& mn, const plan::Vec3f& mx, map::VoxelState s) {
    const auto lo = [&](float v) { return static_cast<std::int32_t>(std::floor(v / res_)); };
    const auto hi = [&](float v) { return static_cast<std::int32_t>(std::ceil(v / res_)) - 1; };
    for (std::int32_t x = lo(mn.x); x <= hi(mx.x); ++x)
      for (std::int32_t y = lo(mn.y); y <= hi(mx.y); ++y)
        for (std::int32_t z = lo(mn.z); z <= hi(mx.z); ++z) set({x, y, z}, s);
  }
  // Keys of every stored voxel in the given state.
  std::vector<map::VoxelKey> keys_in(map::VoxelState s) const {
    std::vector<map::VoxelKey> out;
    for (std::int32_t x = 0; x < dims_.x; ++x)
      for (std::int32_t y = 0; y < dims_.y; ++y)
        for (std::int32_t z = 0; z < dims_.z; ++z) {
          const map::VoxelKey k{lo_.x + x, lo_.y + y, lo_.z + z};
          if (state(k) == s) out.push_back(k);
        }
    return out;
  }

 private:
  std::int64_t index(const map::VoxelKey& k) const {
    const std::int64_t x = k.x - lo_.x, y = k.y - lo_.y, z = k.z - lo_.z;
    if (x < 0 || y < 0 || z < 0 || x >= dims_.x || y >= dims_.y || z >= dims_.z) return -1;
    return (x * dims_.y + y) * dims_.z + z;
  }

  float res_;
  map::VoxelKey lo_;
  map::VoxelKey dims_;
  map::VoxelState outside_;
  std::vector<map::VoxelState> cells_;
};

// Exact overlap of the body, centred at c and grown by `grow`, with voxel k (closed sets,
// compared with a strict inequality on the distance: touching is not overlapping).
inline bool body_overlaps_voxel(const plan::BodyConfig& body, double grow, const double c[3],
                                const map::VoxelKey& k, double res) {
  const double lo[3] = {k.x * res, k.y * res, k.z * res};
  double gap[3];
  for (int a = 0; a < 3; ++a) {
    const double q = std::clamp(c[a], lo[a], lo[a] + res);
    gap[a] = std::fabs(c[a] - q);
  }
  switch (body.shape) {
    case plan::BodyConfig::Shape::kSphere: {
      const double r = body.radius_m + grow;
      return gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2] < r * r;
    }
    case plan::BodyConfig::Shape::kBox:
      return gap[0] < body.half_extents_m.x + grow && gap[1] < body.half_extents_m.y + grow &&
             gap[2] < body.half_extents_m.z + grow;
    case plan::BodyConfig::Shape::kCylinder: {
      const double r = body.radius_m + grow;
      return gap[0] * gap[0] + gap[1] * gap[1] < r * r && gap[2] < body.half_height_m + grow;
    }
  }
  return true;
}

// Brute force: samples the segment every step_m and tests the grown body against every voxel
// in `blocked`. With grow = 0 a reported hit is a real collision.
inline bool brute_force_edge_hits(const plan::BodyConfig& body, double grow,
                                  const std::vector<map::VoxelKey>& blocked, double res,
                                  const plan::Vec3f& a, const plan::Vec3f& b, double step_m) {
  const double d[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const int n = std::max(1, static_cast<int>(std::ceil(len / step_m)));
  const double reach = body.bounding_radius_m() + grow + res;  // generous prefilter
  for (const auto& k : blocked) {
    const double vc[3] = {(k.x + 0.5) * res, (k.y + 0.5) * res, (k.z + 0.5) * res};
    // Prefilter: distance from the voxel centre to the segment.
    double t = 0.0;
    if (len > 0) {
      t = ((vc[0] - a.x) * d[0] + (vc[1] - a.y) * d[1] + (vc[2] - a.z) * d[2]) / (len * len);
      t = std::clamp(t, 0.0, 1.0);
    }
    const double e[3] = {a.x + t * d[0] - vc[0], a.y + t * d[1] - vc[1], a.z + t * d[2] - vc[2]};
    if (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > reach * reach) continue;
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n;
      const double c[3] = {a.x + s * d[0], a.y + s * d[1], a.z + s * d[2]};
      if (body_overlaps_voxel(body, grow, c, k, res)) return true;
    }
  }
  return false;
}

}  // namespace revisit::test
