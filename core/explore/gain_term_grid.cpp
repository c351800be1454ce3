// GainEvaluator's term grid: the map's terms held in a dense grid for a replan, and the rays
// walked on it from their templates.
#include <cmath>

#include "core/explore/gain.hpp"
#include "core/explore/gain_detail.hpp"

namespace revisit::explore {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

void GainEvaluator::hold_map(const VoxelSource& map) {
  forget_blocks();
  hold_blocks_ = true;
  build_term_grid(map);
}

void GainEvaluator::release_map() {
  forget_blocks();
  hold_blocks_ = false;
  grid_ready_ = false;
}

bool GainEvaluator::term_grid_geometry() {
  const float lo_m[3] = {config_.bounds.min.x, config_.bounds.min.y, config_.bounds.min.z};
  const float hi_m[3] = {config_.bounds.max.x, config_.bounds.max.y, config_.bounds.max.z};
  std::uint64_t voxels = 1;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor(static_cast<double>(lo_m[a]) / static_cast<double>(res_m_)) - 1.0;
    const double hi = std::floor(static_cast<double>(hi_m[a]) / static_cast<double>(res_m_)) + 1.0;
    if (!(hi - lo + 1.0 <= static_cast<double>(grid_capacity_)) ||
        !(lo >= -static_cast<double>(map::kMaxVoxelCoord))) {
      return false;
    }
    grid_lo_[a] = static_cast<std::int32_t>(lo);
    grid_dim_[a] = static_cast<std::int32_t>(hi - lo + 1.0);
    voxels *= static_cast<std::uint64_t>(grid_dim_[a]);
  }
  if (voxels > grid_capacity_) return false;
  grid_stride_[0] = 1;
  grid_stride_[1] = grid_dim_[0];
  grid_stride_[2] = grid_dim_[0] * grid_dim_[1];
  return true;
}

void GainEvaluator::build_term_grid(const VoxelSource& map) {
  grid_ready_ = false;
  if (grid_ == nullptr || map.resolution_m() != res_m_) return;
  if (!grid_fits_) {
    ++stats_.term_grid_too_small;
    return;
  }
  read_sessions(map);
  // Block by block: one look-up per block, then its voxels that lie in the grid.
  const std::int32_t* lo = grid_lo_;
  const std::int32_t hi[3] = {lo[0] + grid_dim_[0] - 1, lo[1] + grid_dim_[1] - 1,
                              lo[2] + grid_dim_[2] - 1};
  for (std::int32_t bz = lo[2] >> 3; bz <= hi[2] >> 3; ++bz) {
    for (std::int32_t by = lo[1] >> 3; by <= hi[1] >> 3; ++by) {
      for (std::int32_t bx = lo[0] >> 3; bx <= hi[0] >> 3; ++bx) {
        bool checked = false;
        const map::Voxel* block = lookup_block(map, bx, by, bz, &checked);
        const bool dynamic_here = config_.dynamic_on && !checked;
        const std::int32_t x0 = bx * 8 > lo[0] ? bx * 8 : lo[0];
        const std::int32_t x1 = bx * 8 + 7 < hi[0] ? bx * 8 + 7 : hi[0];
        const std::int32_t y0 = by * 8 > lo[1] ? by * 8 : lo[1];
        const std::int32_t y1 = by * 8 + 7 < hi[1] ? by * 8 + 7 : hi[1];
        const std::int32_t z0 = bz * 8 > lo[2] ? bz * 8 : lo[2];
        const std::int32_t z1 = bz * 8 + 7 < hi[2] ? bz * 8 + 7 : hi[2];
        for (std::int32_t z = z0; z <= z1; ++z) {
          for (std::int32_t y = y0; y <= y1; ++y) {
            VoxelTerms* row = grid_ + ((z - lo[2]) * grid_stride_[2] +
                                       (y - lo[1]) * grid_stride_[1] + (x0 - lo[0]));
            if (block == nullptr) {  // never observed: unknown throughout (most of the grid)
              const VoxelTerms unknown{unknown_term_, 0.0f};
              for (std::int32_t x = x0; x <= x1; ++x, ++row) *row = unknown;
              continue;
            }
            const map::Voxel* row_voxels = block + (((y & 7) << 3) | ((z & 7) << 6));
            for (std::int32_t x = x0; x <= x1; ++x, ++row) {
              float now, dyn;
              if (voxel_terms(row_voxels[x & 7], dynamic_here, &now, &dyn)) dyn = -1.0f;
              *row = VoxelTerms{now, dyn};
            }
          }
        }
      }
    }
  }
  grid_ready_ = true;
  ++stats_.term_grids_built;
}

// A ray on the term grid, its voxels read from its template instead of stepped: the same voxels
// in the same order as walk_ray on the blocks, and the same sums up to rounding (walk_ray adds
// the voxels of an unobserved block at once). No load waits on the traversal of the steps
// before it.
float GainEvaluator::walk_template(std::uint32_t ray, RayTime end_t, std::uint32_t* steps) {
  const RayTemplate& tp = templates_[ray];
  // Most rays run to range; only those the bounds cut count their steps.
  std::uint32_t n_end = tp.steps;
  if (end_t < range_end_t_) {
    const std::uint32_t n = count_steps(tp.t0, ray_setup_[ray].t_delta, end_t);
    if (n < n_end) n_end = n;
  }
  const std::uint32_t n_near = n_end < tp.near_steps ? n_end : tp.near_steps;
  const VoxelTerms* const grid = grid_ + grid_origin_index_;
  const std::int32_t* const at = step_grid_ + tp.first;
  const std::int32_t* const near_at = step_near_ + tp.near_first;
  std::uint8_t* const near = near_field_ + near_origin_index_;
  const std::uint32_t inflation = config_.inflation_steps;
  constexpr std::uint32_t kRingMask = kMaxInflation - 1u;
  float ring[kMaxInflation];  // near steps' dynamic terms as added (0 where another ray held it)
  float sum = 0.0f;
  float dyn_sum = 0.0f;
  // An occupied voxel at step k: the free voxels up to `inflation` steps before it carry no
  // dynamic term; near-field claims of those that added one are given back.
  auto cancel_before = [&](std::uint32_t k) {
    for (std::uint32_t j = k > inflation ? k - inflation : 0u; j < k; ++j) {
      if (j < n_near) {
        const float d = ring[j & kRingMask];
        dyn_sum -= d;
        if (d != 0.0f) {
          std::uint8_t& b = near[near_at[j]];
          b = static_cast<std::uint8_t>(b & ~2u);
        }
      } else {
        dyn_sum -= grid[at[j]].dyn;
      }
    }
    *steps += k + 1u;
    return sum + dyn_sum;
  };
  std::uint32_t k = 0;
  for (; k < n_near; ++k) {
    std::uint8_t& b = near[near_at[k]];
    const std::uint32_t held = b;
    b = static_cast<std::uint8_t>(held | 3u);
    const VoxelTerms e = grid[at[k]];
    sum += e.now * kKeep[held & 1u];
    if (e.dyn < 0.0f) return cancel_before(k);
    const float dyn = e.dyn * kKeep[(held >> 1) & 1u];
    ring[k & kRingMask] = dyn;
    dyn_sum += dyn;
  }
  for (; k < n_end; ++k) {
    const VoxelTerms e = grid[at[k]];
    sum += e.now;
    if (e.dyn < 0.0f) return cancel_before(k);
    dyn_sum += e.dyn;
  }
  *steps += n_end;
  return sum + dyn_sum;
}

}  // namespace revisit::explore
