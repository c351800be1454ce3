#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/rng.hpp"

namespace revisit::sim {

// An axis-aligned solid box, metres, world frame. Static boxes are always present; a dynamic
// box is present in a session with probability `presence`, drawn at the start of the session.
struct WorldBox {
  std::string name;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool dynamic = false;
  double presence = 1.0;
  int line = 0;  // where it was defined (for messages)
};

// A named part of the world (a room, a corner) for metrics; not solid.
struct WorldRegion {
  std::string name;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  int line = 0;
};

// The true world of a simulation: boxes, regions, the home position, and which boxes are
// present in the current session. Built by parse_world(); the sensor and the drone read it.
struct World {
  std::string name;    // from the `world` line, or the file name
  std::string source;  // file name used in messages
  std::vector<WorldBox> boxes;
  std::vector<WorldRegion> regions;
  Eigen::Vector3d home{0.0, 0.0, 1.0};
  std::vector<std::uint8_t> present;  // one per box; static boxes always 1

  // Redraws every dynamic box (file order, one uniform draw each): present iff u < presence.
  // Static boxes stay present. Call at the start of every session.
  void redraw_dynamic(Rng& rng);
  // Makes every box present (the state right after parsing).
  void reset_presence();

  bool is_present(std::size_t box) const { return present[box] != 0; }
  std::size_t dynamic_count() const;
  // Index of the first box/region with this name, or -1.
  int find_box(const std::string& box_name) const;
  int find_region(const std::string& region_name) const;
  // Bounding box of all boxes (present or not); zero box if there are none.
  void bounds(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;
  // True if the point lies inside (or on) any present box.
  bool occupied(const Eigen::Vector3d& p) const;
  // Ground truth for a voxel: true if any present box overlaps the cube [lo, hi] with positive
  // volume (more than 1 micrometre on every axis), so a voxel that a surface only touches on
  // its face is free, and a voxel holding part of a box is occupied.
  bool cube_occupied(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const;
  // The same for voxel (kx, ky, kz) of a grid with resolution res_m (voxel k spans
  // [k * res, (k + 1) * res), as map::VoxelKey).
  bool voxel_occupied(std::int32_t kx, std::int32_t ky, std::int32_t kz, double res_m) const;
};

// Squared distance from p to the closed box [lo, hi] (0 inside).
double squared_distance_to_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                               const Eigen::Vector3d& hi);

}  // namespace revisit::sim
