#include "ports/linux/explore/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace revisit::explore_port {
namespace {

constexpr double kEps = 1e-6;

bool centre_inside(const Eigen::Vector3d& c, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (c.array() >= lo.array() - kEps).all() && (c.array() <= hi.array() + kEps).all();
}

}  // namespace

MissionMetrics::MissionMetrics(const sim::World& world, float resolution_m, double region_share,
                               double box_share)
    : res_(resolution_m), region_share_(region_share), box_share_(box_share) {
  Eigen::Vector3d lo, hi;
  world.bounds(&lo, &hi);
  const double r = resolution_m;
  auto fl = [&](double v) { return static_cast<std::int32_t>(std::floor(v / r)); };
  k0_ = {fl(lo.x()), fl(lo.y()), fl(lo.z())};
  const map::VoxelKey k1{fl(hi.x()), fl(hi.y()), fl(hi.z())};
  nx_ = k1.x - k0_.x + 1;
  ny_ = k1.y - k0_.y + 1;
  nz_ = k1.z - k0_.z + 1;
  const std::size_t n = std::size_t(nx_) * ny_ * nz_;
  static_.assign(n, 0);
  visits_.assign(n, 0);

  auto centre = [&](const map::VoxelKey& k) {
    return Eigen::Vector3d((k.x + 0.5) * r, (k.y + 0.5) * r, (k.z + 0.5) * r);
  };
  auto for_box_range = [&](const Eigen::Vector3d& bmin, const Eigen::Vector3d& bmax, auto&& f) {
    const map::VoxelKey a{std::max(fl(bmin.x()), k0_.x), std::max(fl(bmin.y()), k0_.y),
                          std::max(fl(bmin.z()), k0_.z)};
    const map::VoxelKey b{std::min(fl(bmax.x()), k1.x), std::min(fl(bmax.y()), k1.y),
                          std::min(fl(bmax.z()), k1.z)};
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) {
          const map::VoxelKey k{x, y, z};
          std::size_t idx;
          if (index_of(k, &idx)) f(k, idx);
        }
  };
  for (const sim::WorldBox& box : world.boxes) {
    if (box.dynamic) continue;
    for_box_range(box.min, box.max, [&](const map::VoxelKey& k, std::size_t idx) {
      const Eigen::Vector3d c = centre(k);
      if (centre_inside(c, box.min, box.max)) {
        static_[idx] = 1;
      } else if (static_[idx] == 0) {
        // Partly covered (strict overlap of the cube with the box)?
        const Eigen::Vector3d vlo = c.array() - 0.5 * r, vhi = c.array() + 0.5 * r;
        if ((vlo.array() < box.max.array() - kEps).all() &&
            (vhi.array() > box.min.array() + kEps).all()) {
          static_[idx] = 2;
        }
      }
    });
  }
  truth_ = static_;
  for (std::size_t i = 0; i < world.boxes.size(); ++i) {
    const sim::WorldBox& box = world.boxes[i];
    if (!box.dynamic) continue;
    Box b;
    b.name = box.name;
    for_box_range(box.min, box.max, [&](const map::VoxelKey& k, std::size_t idx) {
      const Eigen::Vector3d c = centre(k);
      if (!centre_inside(c, box.min, box.max) || static_[idx] != 0) return;
      b.inside.push_back(idx);
      const Eigen::Vector3d dlo = c - box.min, dhi = box.max - c;
      const double d = std::min(dlo.minCoeff(), dhi.minCoeff());
      if (d <= 0.5 * r + kEps) b.shell.push_back(idx);
    });
    dynamic_box_index_.push_back(i);
    latencies_by_box_[b.name];  // listed even if it never changes
    boxes_.push_back(std::move(b));
    if (dynamic_region_.empty()) {
      const Eigen::Vector3d mid = 0.5 * (box.min + box.max);
      for (const sim::WorldRegion& reg : world.regions) {
        if (centre_inside(mid, reg.min, reg.max)) {
          dynamic_region_ = reg.name;
          break;
        }
      }
    }
  }
  for (const sim::WorldRegion& reg : world.regions) {
    Region g;
    g.name = reg.name;
    for_box_range(reg.min, reg.max, [&](const map::VoxelKey& k, std::size_t idx) {
      if (centre_inside(centre(k), reg.min, reg.max) && static_[idx] == 0) g.voxels.push_back(idx);
    });
    regions_.push_back(std::move(g));
  }
}

bool MissionMetrics::index_of(const map::VoxelKey& k, std::size_t* idx) const {
  const int x = k.x - k0_.x, y = k.y - k0_.y, z = k.z - k0_.z;
  if (x < 0 || y < 0 || z < 0 || x >= nx_ || y >= ny_ || z >= nz_) return false;
  *idx = (std::size_t(z) * ny_ + y) * nx_ + x;
  return true;
}

map::VoxelKey MissionMetrics::key_of_index(std::size_t idx) const {
  const std::size_t plane = std::size_t(nx_) * std::size_t(ny_);
  const int z = int(idx / plane);
  const int y = int((idx % plane) / std::size_t(nx_));
  const int x = int(idx % std::size_t(nx_));
  return {k0_.x + x, k0_.y + y, k0_.z + z};
}

void MissionMetrics::session_start(const map::DynamicMap& map, const sim::World& world,
                                   int session) {
  truth_ = static_;
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const bool present = world.is_present(dynamic_box_index_[b]);
    if (present) {
      for (std::size_t idx : boxes_[b].inside) truth_[idx] = 1;
    }
    if (session > 1 && present != boxes_[b].present_before) boxes_[b].pending.push_back(session);
    boxes_[b].present_before = present;
  }
  SessionNumbers numbers;
  std::uint64_t wrong = 0, compared = 0;
  map.for_each_known_voxel([&](const map::VoxelKey& k, const map::Voxel& v) {
    std::size_t idx;
    if (!index_of(k, &idx) || truth_[idx] == 2) return;
    const bool map_occ = map::state_of(v) == map::VoxelState::kOccupied;
    const bool true_occ = truth_[idx] == 1;
    ++compared;
    if (map_occ != true_occ) ++wrong;
    if (map::last_session(v) == 0) return;
    if (map_occ) {
      const double e = double(map::p_of(v)) - (true_occ ? 0.0 : 1.0);
      brier_of_sum_ += e * e;
      ++brier_of_n_;
    } else {
      const double e = double(map::p_fo(v)) - (true_occ ? 1.0 : 0.0);
      brier_fo_sum_ += e * e;
      ++brier_fo_n_;
    }
  });
  numbers.stale_compared = compared;
  numbers.staleness = compared ? double(wrong) / double(compared) : 0.0;
  sessions_.push_back(numbers);
}

bool MissionMetrics::box_observed(const Box& b, const std::vector<std::uint8_t>& seen) const {
  std::size_t n = 0;
  for (std::size_t idx : b.shell) n += seen[idx];
  return !b.shell.empty() && double(n) >= box_share_ * double(b.shell.size());
}

void MissionMetrics::session_progress(const map::DynamicMap& map, int session, double elapsed_s) {
  for (Box& b : boxes_) {
    if (b.pending.empty() || b.observed_at_s >= 0.0 || b.shell.empty()) continue;
    std::size_t n = 0;
    for (std::size_t idx : b.shell) {
      n += map.info(key_of_index(idx)).last_seen_session == std::uint32_t(session) ? 1u : 0u;
    }
    if (double(n) >= box_share_ * double(b.shell.size())) b.observed_at_s = elapsed_s;
  }
}

void MissionMetrics::session_end(const map::DynamicMap& map, int session, double duration_s) {
  std::vector<std::uint8_t> seen(visits_.size(), 0);
  std::uint64_t observed = 0;
  map.for_each_known_voxel([&](const map::VoxelKey& k, const map::Voxel& v) {
    std::size_t idx;
    if (map::last_session(v) != static_cast<std::uint32_t>(session) || !index_of(k, &idx)) return;
    seen[idx] = 1;
    ++visits_[idx];
    ++observed;
  });
  ++sessions_ended_;
  SessionNumbers& numbers = sessions_.back();
  numbers.observed = observed;
  for (Region& g : regions_) {
    std::size_t n = 0;
    for (std::size_t idx : g.voxels) n += seen[idx];
    if (!g.voxels.empty() && double(n) >= region_share_ * double(g.voxels.size())) {
      ++g.visited;
      numbers.regions_visited.push_back(g.name);
    }
  }
  for (Box& b : boxes_) {
    const double at_s = b.observed_at_s;
    b.observed_at_s = -1.0;
    if (!box_observed(b, seen)) continue;
    // Seen by the end but not noted on the way (no progress call): counts as the whole session.
    const double share =
        at_s >= 0.0 && duration_s > 0.0 ? std::min(1.0, std::max(0.0, at_s / duration_s)) : 1.0;
    std::vector<double>& box_latencies = latencies_by_box_[b.name];
    for (int k : b.pending) {
      const double latency = double(session - k) + share;
      latencies_.push_back(latency);
      box_latencies.push_back(latency);
      latencies_whole_.push_back(session - k + 1);
    }
    b.pending.clear();
  }
}

std::map<std::string, double> MissionMetrics::region_rates() const {
  std::map<std::string, double> out;
  for (const Region& g : regions_) {
    out[g.name] = sessions_ended_ ? double(g.visited) / double(sessions_ended_) : 0.0;
  }
  return out;
}

std::map<std::string, double> MissionMetrics::region_voxel_rates() const {
  std::map<std::string, double> out;
  for (const Region& g : regions_) {
    double sum = 0.0;
    for (const std::size_t i : g.voxels) sum += double(visits_[i]);
    const double denom = double(g.voxels.size()) * double(sessions_ended_);
    out[g.name] = denom > 0.0 ? sum / denom : 0.0;
  }
  return out;
}

int MissionMetrics::unresolved_changes() const {
  int n = 0;
  for (const Box& b : boxes_) n += int(b.pending.size());
  return n;
}

double MissionMetrics::staleness_mean() const {
  if (sessions_.empty()) return 0.0;
  double s = 0.0;
  for (const SessionNumbers& n : sessions_) s += n.staleness;
  return s / double(sessions_.size());
}

MissionMetrics::Slice MissionMetrics::slice(const map::DynamicMap& map, double z,
                                            int sessions) const {
  Slice s;
  s.nx = nx_;
  s.ny = ny_;
  s.res = res_;
  s.x0 = k0_.x * double(res_);
  s.y0 = k0_.y * double(res_);
  const int kz = static_cast<int>(std::floor(z / res_));
  s.z = (kz + 0.5) * res_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = std::size_t(nx_) * ny_;
  s.visitation.assign(n, nan);
  s.p_fo.assign(n, nan);
  s.p_of.assign(n, nan);
  s.solid.assign(n, 0);
  std::vector<std::uint8_t> dyn(visits_.size(), 0);
  for (const Box& b : boxes_)
    for (std::size_t idx : b.inside) dyn[idx] = 1;
  for (int y = 0; y < ny_; ++y) {
    for (int x = 0; x < nx_; ++x) {
      const map::VoxelKey k{k0_.x + x, k0_.y + y, kz};
      const std::size_t j = std::size_t(y) * nx_ + x;
      std::size_t idx;
      if (!index_of(k, &idx)) continue;
      if (static_[idx] != 0) {
        s.solid[j] = 1;
        continue;
      }
      if (dyn[idx]) s.solid[j] = 2;
      s.visitation[j] = visits_[idx] == 0 ? -1.0 : double(visits_[idx]) / std::max(1, sessions);
      const map::Voxel* v = map.find_voxel(k);
      if (v != nullptr && map::is_known(*v)) {
        if (map::state_of(*v) == map::VoxelState::kOccupied) {
          s.p_of[j] = map::p_of(*v);
        } else {
          s.p_fo[j] = map::p_fo(*v);
        }
      }
    }
  }
  return s;
}

}  // namespace revisit::explore_port
