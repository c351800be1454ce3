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

RayHit cast_ray(const World& world, const int* candidates, std::size_t count,
                const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) {
  const double o[3] = {origin.x(), origin.y(), origin.z()};
  const double d[3] = {dir.x(), dir.y(), dir.z()};
  const double inv[3] = {1.0 / d[0], 1.0 / d[1], 1.0 / d[2]};
  RayHit best;
  double limit = t_max;
  for (std::size_t k = 0; k < count; ++k) {
    const WorldBox& b = world.boxes[static_cast<std::size_t>(candidates[k])];
    const double* lo = b.min.data();
    const double* hi = b.max.data();
    double t0 = 0.0;
    double t1 = limit;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (d[a] == 0.0) {
        hit = o[a] >= lo[a] && o[a] <= hi[a];
        continue;
      }
      double near = (lo[a] - o[a]) * inv[a];
      double far = (hi[a] - o[a]) * inv[a];
      if (near > far) std::swap(near, far);
      t0 = near > t0 ? near : t0;
      t1 = far < t1 ? far : t1;
      hit = t0 <= t1;
    }
    if (hit && (!best.hit || t0 < best.t)) {
      best.hit = true;
      best.t = t0;
      best.box = candidates[k];
      limit = t0;
    }
  }
  return best;
}

void boxes_within_range(const World& world, const Eigen::Vector3d& origin, double range,
                        std::vector<int>* out) {
  out->clear();
  for (std::size_t i = 0; i < world.boxes.size(); ++i) {
    if (!world.is_present(i)) continue;
    if (squared_distance_to_box(origin, world.boxes[i].min, world.boxes[i].max) <= range * range) {
      out->push_back(static_cast<int>(i));
    }
  }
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
