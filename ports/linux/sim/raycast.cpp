#include "ports/linux/sim/raycast.hpp"

namespace revisit::sim {

bool ray_box_entry(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                   const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double t_max,
                   double* t_enter) {
  double t0 = 0.0;
  double t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / dir[a];
    double near = (lo[a] - origin[a]) * inv;
    double far = (hi[a] - origin[a]) * inv;
    if (near > far) std::swap(near, far);
    if (near > t0) t0 = near;
    if (far < t1) t1 = far;
    if (t0 > t1) return false;
  }
  *t_enter = t0;
  return true;
}

RayHit cast_ray(const World& world, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                double t_max) {
  RayHit best;
  double limit = t_max;
  for (std::size_t i = 0; i < world.boxes.size(); ++i) {
    if (!world.is_present(i)) continue;
    double t = 0.0;
    if (ray_box_entry(origin, dir, world.boxes[i].min, world.boxes[i].max, limit, &t)) {
      if (!best.hit || t < best.t) {
        best.hit = true;
        best.t = t;
        best.box = static_cast<int>(i);
        limit = t;
      }
    }
  }
  return best;
}

}  // namespace revisit::sim
