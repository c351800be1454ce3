#pragma once
// A slow, obviously correct model of DynamicMap's occupancy and session semantics, for
// differential tests and fuzzers: a std::unordered_map from voxel key to cell, per scan a free
// set (every voxel of the ray but the last, by plain Amanatides-Woo stepping) and an occupied
// set (end voxels of points within range), occupied wins, one update per voxel per scan; at
// end_session each voxel observed in the session updates its counters once. It mirrors the map's
// float arithmetic for the cut at max range (OctoMap's), so results must be identical.
// Header-only. Valid only while the map drops nothing and never flushes mid-scan.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "core/map/dynamic_map.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::test {

class ReferenceMap {
 public:
  struct Cell {
    std::int32_t log_odds = 0;
    std::uint16_t last_session = 0;
    map::VoxelState start = map::VoxelState::kUnknown;
    std::uint32_t n[4] = {0, 0, 0, 0};  // n_free, n_fo, n_occ, n_of
  };

  ReferenceMap(float resolution_m, const map::FixedLogOdds& fixed)
      : inv_res_(1.0 / static_cast<double>(resolution_m)), f_(fixed) {}

  static std::uint64_t pack(std::int32_t x, std::int32_t y, std::int32_t z) {
    auto u = [](std::int32_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFu; };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  }

  void insert(const Eigen::Vector3f& o, const Eigen::Vector3f* points, std::size_t count,
              float max_range) {
    if (!(max_range > 0.0f) || !o.allFinite()) return;
    const double a[3] = {o.x() * inv_res_, o.y() * inv_res_, o.z() * inv_res_};
    if (!in_extent(a)) return;
    std::unordered_set<std::uint64_t> free_keys, occupied_keys;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3f& p = points[i];
      if (!p.allFinite()) continue;
      const float dx = p.x() - o.x(), dy = p.y() - o.y(), dz = p.z() - o.z();
      if (dx == 0.0f && dy == 0.0f && dz == 0.0f) continue;
      const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
      const bool within = dist <= max_range;
      Eigen::Vector3f end = p;
      if (!within && std::isfinite(dist)) {
        end = Eigen::Vector3f(o.x() + (dx / dist) * max_range, o.y() + (dy / dist) * max_range,
                              o.z() + (dz / dist) * max_range);
      } else if (!within) {  // the float length overflowed: cut along the ray in double
        const Eigen::Vector3d d = p.cast<double>() - o.cast<double>();
        end = (o.cast<double>() + d * (static_cast<double>(max_range) / d.norm())).cast<float>();
      }
      const double b[3] = {end.x() * inv_res_, end.y() * inv_res_, end.z() * inv_res_};
      if (!in_extent(b)) continue;
      map::VoxelRay ray(a, b);
      while (ray.remaining() > 0) {
        free_keys.insert(pack(ray.key()[0], ray.key()[1], ray.key()[2]));
        ray.step();
      }
      if (within) occupied_keys.insert(pack(ray.key()[0], ray.key()[1], ray.key()[2]));
    }
    for (std::uint64_t k : free_keys) {
      if (!occupied_keys.count(k)) update(k, f_.miss);
    }
    for (std::uint64_t k : occupied_keys) update(k, f_.hit);
  }

  bool begin_session() {
    if (in_session_ || session_ >= map::kMaxSessionNumber) return false;
    ++session_;
    in_session_ = true;
    return true;
  }
  bool end_session() {
    if (!in_session_) return false;
    for (std::uint64_t k : touched_) {
      Cell& c = cells_[k];
      const map::VoxelState now = state(c);
      std::uint32_t* n = c.n;
      if (c.start == map::VoxelState::kFree) {
        ++n[0];
        if (now == map::VoxelState::kOccupied) ++n[1];
      } else if (c.start == map::VoxelState::kOccupied) {
        ++n[2];
        if (now == map::VoxelState::kFree) ++n[3];
      } else {
        continue;
      }
      if (n[0] == map::kVisitCounterMax || n[1] == map::kSwitchCounterMax ||
          n[2] == map::kVisitCounterMax || n[3] == map::kSwitchCounterMax) {
        for (int i = 0; i < 4; ++i) n[i] >>= 1;
      }
    }
    touched_.clear();
    in_session_ = false;
    return true;
  }

  // Empty when every known voxel of `m` equals the model and vice versa; else the first
  // difference.
  std::string compare(const map::DynamicMap& m) const {
    std::string diff;
    std::size_t known = 0;
    m.for_each_known_voxel([&](const map::VoxelKey& k, const map::Voxel& v) {
      ++known;
      if (!diff.empty()) return;
      auto it = cells_.find(pack(k.x, k.y, k.z));
      if (it == cells_.end()) {
        diff = "map knows a voxel the reference does not: " + str(k);
        return;
      }
      const Cell& c = it->second;
      if (map::log_odds(v) != c.log_odds || map::last_session(v) != c.last_session ||
          map::n_free(v) != c.n[0] || map::n_fo(v) != c.n[1] || map::n_occ(v) != c.n[2] ||
          map::n_of(v) != c.n[3]) {
        diff = "voxel " + str(k) + " differs: map lo=" + std::to_string(map::log_odds(v)) +
               " s=" + std::to_string(map::last_session(v)) +
               " history=" + std::to_string(map::history(v)) +
               ", reference lo=" + std::to_string(c.log_odds) +
               " s=" + std::to_string(c.last_session) + " n=" + std::to_string(c.n[0]) + "," +
               std::to_string(c.n[1]) + "," + std::to_string(c.n[2]) + "," + std::to_string(c.n[3]);
      }
    });
    if (diff.empty() && known != cells_.size()) {
      diff = "map knows " + std::to_string(known) + " voxels, reference " +
             std::to_string(cells_.size());
    }
    return diff;
  }

  std::size_t size() const { return cells_.size(); }

 private:
  static map::VoxelState state(const Cell& c) {
    return c.log_odds >= 0 ? map::VoxelState::kOccupied : map::VoxelState::kFree;
  }
  static bool in_extent(const double u[3]) {
    for (int i = 0; i < 3; ++i) {
      const double f = std::floor(u[i]);
      if (!(f >= -static_cast<double>(map::kMaxVoxelCoord) &&
            f <= static_cast<double>(map::kMaxVoxelCoord))) {
        return false;
      }
    }
    return true;
  }
  static std::string str(const map::VoxelKey& k) {
    return "(" + std::to_string(k.x) + "," + std::to_string(k.y) + "," + std::to_string(k.z) + ")";
  }
  void update(std::uint64_t k, std::int32_t delta) {
    auto it = cells_.find(k);
    if (it == cells_.end()) {
      it = cells_.emplace(k, Cell{}).first;
      it->second.start = map::VoxelState::kUnknown;
      if (in_session_) mark(it->second, k, map::VoxelState::kUnknown);
    } else if (in_session_ && it->second.last_session != session_) {
      mark(it->second, k, state(it->second));
    }
    Cell& c = it->second;
    c.log_odds += delta;
    if (c.log_odds < f_.min) c.log_odds = f_.min;
    if (c.log_odds > f_.max) c.log_odds = f_.max;
  }
  void mark(Cell& c, std::uint64_t k, map::VoxelState start) {
    c.start = start;
    c.last_session = static_cast<std::uint16_t>(session_);
    touched_.insert(k);
  }

  double inv_res_;
  map::FixedLogOdds f_;
  std::unordered_map<std::uint64_t, Cell> cells_;
  std::unordered_set<std::uint64_t> touched_;
  std::uint32_t session_ = 0;
  bool in_session_ = false;
};

}  // namespace revisit::test
