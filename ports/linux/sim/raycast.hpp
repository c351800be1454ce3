#pragma once
#include <Eigen/Core>
#include <vector>

#include "ports/linux/sim/world.hpp"

namespace revisit::sim {

// Entry distance of the ray origin + t * dir (t >= 0) into the closed box [lo, hi] by the slab
// method, exact up to rounding. A ray starting inside the box enters at t = 0. Axes where
// dir is 0 are handled explicitly (no 0 * inf). Returns false if the ray misses the box or
// enters it only beyond t_max.
bool ray_box_entry(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                   const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double t_max,
                   double* t_enter);

struct RayHit {
  bool hit = false;
  double t = 0.0;  // distance along the (unit) direction
  int box = -1;    // index into World::boxes
};

// Nearest present box along the ray within t_max (dir need not be unit; t is in its units).
RayHit cast_ray(const World& world, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                double t_max);

// Same, against only the boxes listed in candidates[0..count) (indices into World::boxes, all
// present): for callers that cull boxes once per scan.
RayHit cast_ray(const World& world, const int* candidates, std::size_t count,
                const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max);

// Present boxes that a ray from `origin` of length <= range can reach: the box's nearest point
// is within range. Appends their indices to *out (cleared first).
void boxes_within_range(const World& world, const Eigen::Vector3d& origin, double range,
                        std::vector<int>* out);

}  // namespace revisit::sim
