#pragma once
// A cluttered room in a DynamicMap and the checker configuration the MapEdgeChecker tests
// share.
#include <gtest/gtest.h>

#include <vector>

#include "core/common/rng.hpp"
#include "core/map/block_source.hpp"
#include "core/map/dynamic_map.hpp"
#include "core/plan/map_edge_checker.hpp"

namespace revisit::plan::test {

// The dynamic map's blocks, as the explorer's DynamicMapSource hands them out.
class MapBlocks final : public map::BlockSource {
 public:
  explicit MapBlocks(const map::DynamicMap* m) : map_(m) {}
  const map::Voxel* block(const map::VoxelKey& b) const override {
    const map::VoxelKey origin = map::block_origin(b);
    return map::DynamicMap::in_extent(origin) ? map_->find_voxel(origin) : nullptr;
  }

 private:
  const map::DynamicMap* map_;
};

// Scans of a 6 x 6 x 2.5 m room around the origin (negative coordinates, many block
// boundaries) with some clutter, from random poses: free, occupied and unknown voxels side by
// side.
inline void fill_random(map::DynamicMap& m, Rng& rng) {
  for (int s = 0; s < 12; ++s) {
    const Eigen::Vector3f o(rng.uniform(-1.0f, 1.0f), rng.uniform(-1.0f, 1.0f),
                            rng.uniform(0.5f, 1.5f));
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 1500; ++i) {
      Eigen::Vector3f p(rng.uniform(-3.0f, 3.0f), rng.uniform(-3.0f, 3.0f),
                        rng.uniform(0.0f, 2.5f));
      const std::uint32_t face = rng.below(i % 25 == 0 ? 7u : 6u);  // 6: clutter inside
      if (face < 2) p.x() = face == 0 ? -3.0f : 3.0f;
      if (face == 2 || face == 3) p.y() = face == 2 ? -3.0f : 3.0f;
      if (face == 4 || face == 5) p.z() = face == 4 ? 0.0f : 2.5f;
      pts.push_back(p);
    }
    ASSERT_EQ(m.insert_scan(o, pts.data(), pts.size(), 10.0f), Status::kOk);
  }
}

inline MapCheckerConfig cylinder_config(bool unknown_traversable) {
  MapCheckerConfig c;
  c.body.shape = BodyConfig::Shape::kCylinder;
  c.body.radius_m = 0.2f;
  c.body.half_height_m = 0.15f;
  c.bounds = {{-3.0f, -3.0f, 0.2f}, {3.0f, 3.0f, 2.3f}};
  c.unknown_traversable = unknown_traversable;
  return c;
}

}  // namespace revisit::plan::test
