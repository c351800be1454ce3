// GainEvaluator's rays walked on the map's blocks (without a term grid), and the choice of walk.
#include "core/explore/gain.hpp"
#include "core/explore/gain_detail.hpp"

namespace revisit::explore {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

// Walks one ray (end_t = where counting stops) and returns its gain. The walker and the ray
// state are copies: locals whose address never escapes stay in registers (through references,
// every byte store to the near field would force them back to memory).
template <class Walker>
float GainEvaluator::walk_ray(Walker w, RayState r, RayTime end_t, std::uint32_t* steps) {
  const std::int32_t side = static_cast<std::int32_t>(near_side_);
  const std::int32_t near_step[3] = {r.step[0], r.step[1] * side, r.step[2] * side * side};
  const RayTime near_t = to_ray_time(near_radius_m_ * inv_res_);
  const float unknown_term = unknown_term_;

  // A free voxel's dynamic term counts once, from the first ray that passes it with no
  // occupied voxel within `inflation` steps after it (bit 1 of its near-field byte); its other
  // terms count from the first ray that enters it (bit 0).
  std::uint8_t* const near = near_field_;
  float sum = 0.0f;      // terms that count at once
  float dyn_sum = 0.0f;  // free voxels' dynamic terms, less those an occupied voxel cancels
  // The dynamic terms of the last kMaxInflation steps (slot = step & kRingMask), and for steps in
  // the near field the voxel's near-field index (its claim, if the term is not zero).
  constexpr std::uint32_t kRingMask = kMaxInflation - 1u;
  static_assert((kMaxInflation & kRingMask) == 0, "the ring's size is a power of two");
  float ring[kMaxInflation];
  std::uint32_t ring_voxel[kMaxInflation];
  const std::int32_t inflation = static_cast<std::int32_t>(config_.inflation_steps);
  std::int32_t near_idx = near_origin_index_;
  std::int32_t n = 0;
  std::int32_t near_last = 0;  // last step taken inside the near field
  // Free voxels within `inflation` steps before the occupied one at step n carry no dynamic
  // term; in the near field their claims are given back for later rays.
  auto cancel_before = [&]() {
    for (std::int32_t s = n - inflation > 1 ? n - inflation : 1; s < n; ++s) {
      const std::uint32_t k = static_cast<std::uint32_t>(s) & kRingMask;
      dyn_sum -= ring[k];
      if (s <= near_last && ring[k] != 0.0f) {
        near[ring_voxel[k]] = static_cast<std::uint8_t>(near[ring_voxel[k]] & ~2u);
      }
    }
    *steps += static_cast<std::uint32_t>(n);
    return sum + dyn_sum;
  };
  // Voxels that may be shared with other rays: each is claimed in its near-field byte.
  const RayTime near_end = near_t < end_t ? near_t : end_t;
  while (r.t < near_end) {
    ++n;
    near_last = n;
    const std::uint32_t idx = static_cast<std::uint32_t>(near_idx);
    const std::uint32_t held = near[idx];
    // Claims both bits: a voxel whose dynamic term is zero may hold bit 1 for good (the term is
    // the voxel's own, zero for every ray). Another ray's claims make the terms +0: a product
    // with 1 or 0, no branch.
    near[idx] = static_cast<std::uint8_t>(held | 3u);
    float now, dyn;
    const bool occupied = w.terms(&now, &dyn);
    sum += now * kKeep[held & 1u];
    if (occupied) return cancel_before();
    dyn *= kKeep[(held >> 1) & 1u];
    const std::uint32_t k = static_cast<std::uint32_t>(n) & kRingMask;
    ring[k] = dyn;
    ring_voxel[k] = idx;
    dyn_sum += dyn;
    const std::uint32_t axis = r.advance();
    near_idx += near_step[axis];
    w.move(axis);
  }
  // Beyond the near field no voxel is shared: nothing to claim.
  while (r.t < end_t) {
    if (w.in_unknown_block()) {
      // An unobserved block is unknown throughout: count the voxels to where the ray leaves it
      // without reading any.
      std::uint32_t k = 0;
      bool left = false;
      do {
        ++k;
        left = w.move_in_block(r.advance());
      } while (!left && r.t < end_t);
      const std::int32_t first = n + 1;
      n += static_cast<std::int32_t>(k);
      sum += unknown_term * static_cast<float>(k);
      // The skipped steps hold no dynamic term.
      for (std::int32_t s = n - inflation + 1 > first ? n - inflation + 1 : first; s <= n; ++s) {
        ring[static_cast<std::uint32_t>(s) & kRingMask] = 0.0f;
      }
      if (left && r.t < end_t) w.enter_block();
      continue;
    }
    ++n;
    float now, dyn;
    const bool occupied = w.terms(&now, &dyn);
    sum += now;
    if (occupied) return cancel_before();
    ring[static_cast<std::uint32_t>(n) & kRingMask] = dyn;
    dyn_sum += dyn;
    w.move(r.advance());
  }
  *steps += static_cast<std::uint32_t>(n);
  return sum + dyn_sum;
}

float GainEvaluator::cast_ray(const VoxelSource& map, std::uint32_t ray, const float origin[3],
                              const std::int32_t okey[3], float t_end, std::uint32_t* steps) {
  const RayTime end_t = to_ray_time(t_end);
  // The origin is a voxel centre, where the templates start.
  if (grid_ready_) return walk_template(ray, end_t, steps);
  const RayState r = ray_from(ray_setup_[ray], origin, okey);
  BlockWalker w{this,
                &map,
                origin_block_,
                config_.dynamic_on && !origin_block_checked_,
                (okey[0] & 7) | ((okey[1] & 7) << 3) | ((okey[2] & 7) << 6),
                {okey[0] >> 3, okey[1] >> 3, okey[2] >> 3},
                {r.step[0], r.step[1] * 8, r.step[2] * 64},
                {r.step[0] > 0 ? 7 : 0, r.step[1] > 0 ? 7 << 3 : 0, r.step[2] > 0 ? 7 << 6 : 0},
                r.step};
  return walk_ray(w, r, end_t, steps);
}

}  // namespace revisit::explore
