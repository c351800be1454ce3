#pragma once
#include <Eigen/Core>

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

}  // namespace revisit::sim
