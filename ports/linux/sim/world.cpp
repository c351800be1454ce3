#include "ports/linux/sim/world.hpp"

#include <algorithm>

namespace revisit::sim {

void World::redraw_dynamic(Rng& rng) {
  present.resize(boxes.size(), 1);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i].dynamic) {
      present[i] = 1;
      continue;
    }
    const double u = static_cast<double>(rng.uniform01());
    present[i] = u < boxes[i].presence ? 1 : 0;
  }
}

void World::reset_presence() { present.assign(boxes.size(), 1); }

std::size_t World::dynamic_count() const {
  return static_cast<std::size_t>(
      std::count_if(boxes.begin(), boxes.end(), [](const WorldBox& b) { return b.dynamic; }));
}

int World::find_box(const std::string& box_name) const {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (boxes[i].name == box_name) return static_cast<int>(i);
  }
  return -1;
}

int World::find_region(const std::string& region_name) const {
  for (std::size_t i = 0; i < regions.size(); ++i) {
    if (regions[i].name == region_name) return static_cast<int>(i);
  }
  return -1;
}

void World::bounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
  if (boxes.empty()) {
    *lo = *hi = Eigen::Vector3d::Zero();
    return;
  }
  *lo = boxes[0].min;
  *hi = boxes[0].max;
  for (const WorldBox& b : boxes) {
    *lo = lo->cwiseMin(b.min);
    *hi = hi->cwiseMax(b.max);
  }
}

bool World::occupied(const Eigen::Vector3d& p) const {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!is_present(i)) continue;
    const WorldBox& b = boxes[i];
    if ((p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all()) return true;
  }
  return false;
}

bool World::cube_occupied(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
  constexpr double kMinOverlap_m = 1e-6;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!is_present(i)) continue;
    const Eigen::Vector3d overlap = hi.cwiseMin(boxes[i].max) - lo.cwiseMax(boxes[i].min);
    if ((overlap.array() > kMinOverlap_m).all()) return true;
  }
  return false;
}

bool World::voxel_occupied(std::int32_t kx, std::int32_t ky, std::int32_t kz, double res_m) const {
  const Eigen::Vector3d lo(kx * res_m, ky * res_m, kz * res_m);
  return cube_occupied(lo, lo + Eigen::Vector3d::Constant(res_m));
}

double squared_distance_to_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                               const Eigen::Vector3d& hi) {
  const Eigen::Vector3d nearest = p.cwiseMax(lo).cwiseMin(hi);
  return (p - nearest).squaredNorm();
}

}  // namespace revisit::sim
