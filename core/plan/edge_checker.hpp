#pragma once
#include "core/plan/plan_types.hpp"

namespace revisit::plan {

// What the planner asks before it adds or rewires an edge: can the robot's body move in a
// straight line from `from` to `to` without touching blocked space? The map-based checker is
// MapEdgeChecker; benchmarks and tests plug in exact analytic worlds.
class EdgeChecker {
 public:
  virtual bool edge_free(const Vec3f& from, const Vec3f& to) = 0;
  // A batch of checks on a map that does not change until release_map() (one replan): the
  // checker may precompute from it. Verdicts are the same either way.
  virtual void hold_map() {}
  virtual void release_map() {}

 protected:
  ~EdgeChecker() = default;
};

}  // namespace revisit::plan
