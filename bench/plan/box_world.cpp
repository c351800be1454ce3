#include "bench/plan/box_world.hpp"

#include <algorithm>

namespace revisit::bench {

BoxWorld::BoxWorld() {
  // Two cross walls with doors (door openings 2 m wide, 2.2 m high), a corridor wall, pillars,
  // tables and a low beam.
  boxes_ = {
      // wall x = 6 with a door at y in [8, 10]
      {{6.0, 0.0, 0.0}, {6.3, 8.0, 3.0}},
      {{6.0, 10.0, 0.0}, {6.3, 12.0, 3.0}},
      {{6.0, 8.0, 2.2}, {6.3, 10.0, 3.0}},
      // wall x = 13 with a door at y in [2, 4]
      {{13.0, 0.0, 0.0}, {13.3, 2.0, 3.0}},
      {{13.0, 4.0, 0.0}, {13.3, 12.0, 3.0}},
      {{13.0, 2.0, 2.2}, {13.3, 4.0, 3.0}},
      // corridor wall in the middle room, y = 6, x in [6.3, 11]
      {{6.3, 5.9, 0.0}, {11.0, 6.1, 3.0}},
      // pillars
      {{2.5, 3.0, 0.0}, {3.0, 3.5, 3.0}},
      {{3.5, 8.0, 0.0}, {4.0, 8.5, 3.0}},
      {{9.0, 2.5, 0.0}, {9.5, 3.0, 3.0}},
      {{10.0, 9.0, 0.0}, {10.5, 9.5, 3.0}},
      {{16.0, 6.0, 0.0}, {16.5, 6.5, 3.0}},
      {{17.5, 2.5, 0.0}, {18.0, 3.0, 3.0}},
      // tables
      {{1.0, 5.0, 0.0}, {2.5, 6.0, 0.9}},
      {{15.0, 9.0, 0.0}, {17.0, 10.0, 0.9}},
      // a low beam across the last room
      {{13.3, 7.0, 1.6}, {20.0, 7.3, 2.0}},
  };
  grown_ = boxes_;
  for (Box& b : grown_) {
    for (int k = 0; k < 3; ++k) {
      b.min[k] -= kRobotHalf_m;
      b.max[k] += kRobotHalf_m;
    }
  }
}

void BoxWorld::bounds(double lo[3], double hi[3]) const {
  for (int k = 0; k < 3; ++k) {
    lo[k] = kRobotHalf_m;
    hi[k] = kSize_m[k] - kRobotHalf_m;
  }
}

bool BoxWorld::segment_free(const double a[3], const double b[3]) const {
  const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  for (const Box& box : grown_) {
    // Slab test of the closed segment against the open grown box.
    double t0 = 0.0, t1 = 1.0;
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (d[k] == 0.0) {
        hit = a[k] > box.min[k] && a[k] < box.max[k];
        continue;
      }
      double ta = (box.min[k] - a[k]) / d[k];
      double tb = (box.max[k] - a[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 < t1;
    }
    if (hit) return false;
  }
  return true;
}

}  // namespace revisit::bench
