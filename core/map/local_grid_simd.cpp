// DynamicMap's dense-grid SIMD kernels (x86-64 GCC/Clang: AVX2 set-up and four lanes, AVX-512
// eight lanes); elsewhere the scalar loop of local_grid.cpp.
#include <cstring>

#include "core/map/dynamic_map.hpp"
#include "core/map/dynamic_map_detail.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

#if defined(REVISIT_MAP_AVX2)
// queue_local for four points whose rays are not cut and fit the grid (length in (0, limit]): the
// same float length and the same double expressions per lane, so the same queued rays. Returns
// the lanes queued; the others are left to the general path.
__attribute__((target("avx2"))) unsigned DynamicMap::queue_local4(const float o[3],
                                                                  const double a[3],
                                                                  const std::int32_t ka[3],
                                                                  const float* px, const float* py,
                                                                  const float* pz, float limit) {
  const __m128 dx = _mm_sub_ps(_mm_load_ps(px), _mm_set1_ps(o[0]));
  const __m128 dy = _mm_sub_ps(_mm_load_ps(py), _mm_set1_ps(o[1]));
  const __m128 dz = _mm_sub_ps(_mm_load_ps(pz), _mm_set1_ps(o[2]));
  const __m128 dist = _mm_sqrt_ps(
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
  const __m128 direct = _mm_and_ps(_mm_cmp_ps(dist, _mm_setzero_ps(), _CMP_GT_OQ),
                                   _mm_cmp_ps(dist, _mm_set1_ps(limit), _CMP_LE_OQ));
  const unsigned lanes = static_cast<unsigned>(_mm_movemask_ps(direct));
  if (lanes == 0) return 0;
  const float* const p[3] = {px, py, pz};
  const std::int64_t g = local_edge_;
  const std::int64_t unit[3] = {1, g, g * g};
  alignas(32) double t[3][4], dt[3][4];
  alignas(32) std::int64_t left[3][4], stride[3][4];
  alignas(16) std::int32_t kb[3][4];
  const __m256d never = _mm256_set1_pd(VoxelRay::kNever);
  const __m256d neg_zero = _mm256_set1_pd(-0.0);
  for (int i = 0; i < 3; ++i) {
    const __m256d b = _mm256_mul_pd(_mm256_cvtps_pd(_mm_load_ps(p[i])), _mm256_set1_pd(inv_res_));
    const __m128i k = _mm256_cvttpd_epi32(_mm256_floor_pd(b));
    _mm_store_si128(reinterpret_cast<__m128i*>(kb[i]), k);
    const __m256i diff = _mm256_sub_epi64(_mm256_cvtepi32_epi64(k), _mm256_set1_epi64x(ka[i]));
    const __m256i pos = _mm256_cmpgt_epi64(diff, _mm256_setzero_si256());
    const __m256i neg = _mm256_cmpgt_epi64(_mm256_setzero_si256(), diff);
    const __m256d posd = _mm256_castsi256_pd(pos);
    const __m256d negd = _mm256_castsi256_pd(neg);
    // |kb - ka|, and the stride with the step's sign.
    const __m256i absdiff = _mm256_sub_epi64(_mm256_xor_si256(diff, neg), neg);
    _mm256_store_si256(reinterpret_cast<__m256i*>(left[i]), absdiff);
    const __m256i u = _mm256_set1_epi64x(unit[i]);
    _mm256_store_si256(
        reinterpret_cast<__m256i*>(stride[i]),
        _mm256_or_si256(_mm256_and_si256(pos, u),
                        _mm256_and_si256(neg, _mm256_sub_epi64(_mm256_setzero_si256(), u))));
    // VoxelRay::init: going up dt = 1 / d, t = (ka + 1 - a) / d; going down dt = -1 / d,
    // t = (a - ka) / -d (a negation of the quotient: IEEE division is sign-symmetric).
    const __m256d d = _mm256_sub_pd(b, _mm256_set1_pd(a[i]));
    const __m256d inv = _mm256_div_pd(_mm256_set1_pd(1.0), d);
    const __m256d up = _mm256_div_pd(_mm256_set1_pd(local_up_[i]), d);
    const __m256d down = _mm256_xor_pd(_mm256_div_pd(_mm256_set1_pd(local_down_[i]), d), neg_zero);
    const __m256d dt_i =
        _mm256_or_pd(_mm256_and_pd(posd, inv), _mm256_and_pd(negd, _mm256_xor_pd(inv, neg_zero)));
    _mm256_store_pd(dt[i], dt_i);
    _mm256_store_pd(t[i], _mm256_blendv_pd(_mm256_blendv_pd(never, down, negd), up, posd));
  }
  for (unsigned rest = lanes; rest != 0; rest &= rest - 1u) {
    const int l = __builtin_ctz(rest);
    LocalRay& r = local_rays_[local_queued_];
    for (int i = 0; i < 3; ++i) {
      r.t[i] = t[i][l];
      r.dt[i] = dt[i][l];
      r.left[i] = left[i][l];
      r.stride[i] = stride[i][l];
    }
    r.total = left[0][l] + left[1][l] + left[2][l];
    const std::int32_t end[3] = {kb[0][l], kb[1][l], kb[2][l]};
    commit_local_ray(end, true);
  }
  return lanes;
}
#endif

#if defined(REVISIT_MAP_AVX2)
// Empties the queue for a kernel: returns how many rays it holds (the flush then reads the
// kernel's bitmap).
std::uint32_t DynamicMap::take_queue() {
  const std::uint32_t n = local_queued_;
  local_queued_ = 0;
  local_scan_all_ = true;
  return n;
}

// The next of the first n queued rays from *next on that has a step (the others only had their
// hit, marked already), or nullptr.
const DynamicMap::LocalRay* DynamicMap::next_ray_with_steps(std::uint32_t* next,
                                                            std::uint32_t n) const {
  while (*next < n && local_rays_[*next].total == 0) ++*next;
  return *next < n ? &local_rays_[(*next)++] : nullptr;
}

// The scan's last rays: finish them one by one.
void DynamicMap::finish_lanes(int lanes) {
  LocalLanes& L = *local_lanes_;
  for (int l = 0; l < lanes; ++l) {
    if (L.rem[l] == 0) continue;
    LocalRay r;
    for (int i = 0; i < 3; ++i) {
      r.t[i] = L.t[i][l];
      r.dt[i] = L.dt[i][l];
      r.left[i] = L.left[i][l];
      r.stride[i] = L.stride[i][l];
    }
    r.total = L.rem[l];
    trace_local_resume(r, L.bit[l]);
    L.rem[l] = 0;
  }
}

void DynamicMap::trace_local_batch(bool finish) {
  if (local_simd_lanes_ == 8) {
    trace_local_batch8(finish);
  } else {
    trace_local_batch4(finish);
  }
}

// Four rays at a time, one per 64-bit lane, with VoxelRay's choice made branch-free: x where
// tx < ty and tx < tz, else y where ty < tz, else z (the same comparisons, so ties go the same
// way); the chosen t gets + dt (the others + 0.0, exact), and on an axis's last step + kNever
// instead, which leaves exactly kNever as VoxelRay's exhausted axis. The branch-free choice is
// what pays: the scalar loop's time is in mispredicted axis choices. Steps left are counted down
// in a register, and a lane whose ray ends takes the next queued ray in place (a broadcast
// blended into that lane), so the other lanes run on without a store and reload. Lanes keep
// their rays across batches; `finish` (end of the scan) completes the last ones one by one.
__attribute__((target("avx2,bmi,bmi2"))) void DynamicMap::trace_local_batch4(bool finish) {
  constexpr int kWidth = 4;
  const std::uint32_t n = take_queue();
  const long long origin_bit = local_origin_bit();
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
  const __m256d never = _mm256_set1_pd(VoxelRay::kNever);
  const __m256i one = _mm256_set1_epi64x(1);
  const __m256i zero = _mm256_setzero_si256();
  const __m256i low6 = _mm256_set1_epi64x(63);
  std::uint64_t* const lin = local_masks_;
  __m256d tx = _mm256_load_pd(L.t[0]);
  __m256d ty = _mm256_load_pd(L.t[1]);
  __m256d tz = _mm256_load_pd(L.t[2]);
  __m256d dx = _mm256_load_pd(L.dt[0]);
  __m256d dy = _mm256_load_pd(L.dt[1]);
  __m256d dz = _mm256_load_pd(L.dt[2]);
  __m256i lx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.left[0]));
  __m256i ly = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.left[1]));
  __m256i lz = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.left[2]));
  __m256i sx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[0]));
  __m256i sy = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[1]));
  __m256i sz = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[2]));
  __m256i bit = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.bit));
  __m256i rem = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.rem));
  unsigned idle =
      static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(rem, zero))));
  for (;;) {
    // Idle lanes (steps left 0) take the next queued rays with steps; the walk runs while every
    // lane has one.
    while (idle != 0) {
      const LocalRay* const ray = next_ray_with_steps(&next, n);
      if (ray == nullptr) break;
      const LocalRay& r = *ray;
      const int l = __builtin_ctz(idle);
      const __m256i lane = _mm256_cmpeq_epi64(_mm256_set_epi64x(3, 2, 1, 0), _mm256_set1_epi64x(l));
      const __m256d laned = _mm256_castsi256_pd(lane);
      tx = _mm256_blendv_pd(tx, _mm256_broadcast_sd(&r.t[0]), laned);
      ty = _mm256_blendv_pd(ty, _mm256_broadcast_sd(&r.t[1]), laned);
      tz = _mm256_blendv_pd(tz, _mm256_broadcast_sd(&r.t[2]), laned);
      dx = _mm256_blendv_pd(dx, _mm256_broadcast_sd(&r.dt[0]), laned);
      dy = _mm256_blendv_pd(dy, _mm256_broadcast_sd(&r.dt[1]), laned);
      dz = _mm256_blendv_pd(dz, _mm256_broadcast_sd(&r.dt[2]), laned);
      lx = _mm256_blendv_epi8(lx, _mm256_set1_epi64x(r.left[0]), lane);
      ly = _mm256_blendv_epi8(ly, _mm256_set1_epi64x(r.left[1]), lane);
      lz = _mm256_blendv_epi8(lz, _mm256_set1_epi64x(r.left[2]), lane);
      sx = _mm256_blendv_epi8(sx, _mm256_set1_epi64x(r.stride[0]), lane);
      sy = _mm256_blendv_epi8(sy, _mm256_set1_epi64x(r.stride[1]), lane);
      sz = _mm256_blendv_epi8(sz, _mm256_set1_epi64x(r.stride[2]), lane);
      bit = _mm256_blendv_epi8(bit, _mm256_set1_epi64x(origin_bit), lane);
      rem = _mm256_blendv_epi8(rem, _mm256_set1_epi64x(r.total), lane);
      idle &= idle - 1u;
    }
    if (idle != 0) break;  // the queue is empty
    do {
      // Mark the current voxels: word bit / 64, bit bit % 64 of the linear miss bitmap.
      alignas(32) std::int64_t word[kWidth];
      alignas(32) std::uint64_t mask[kWidth];
      _mm256_store_si256(reinterpret_cast<__m256i*>(word), _mm256_srli_epi64(bit, 6));
      _mm256_store_si256(reinterpret_cast<__m256i*>(mask),
                         _mm256_sllv_epi64(one, _mm256_and_si256(bit, low6)));
      // Read back as scalars: GCC otherwise turns the loads into lane extractions, two or three
      // instructions each (W1-small: +3 % with eight lanes, +6 % with four).
      asm volatile("" : : "r"(word), "r"(mask) : "memory");
      for (int l = 0; l < kWidth; ++l) {
        lin[word[l]] |= mask[l];
      }
      const __m256d c1 = _mm256_cmp_pd(tx, ty, _CMP_LT_OQ);
      const __m256d c2 = _mm256_cmp_pd(tx, tz, _CMP_LT_OQ);
      const __m256d c3 = _mm256_cmp_pd(ty, tz, _CMP_LT_OQ);
      const __m256d mx = _mm256_and_pd(c1, c2);
      const __m256d my = _mm256_andnot_pd(mx, c3);
      const __m256d mz =
          _mm256_xor_pd(_mm256_or_pd(mx, c3), _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
      const __m256i ix = _mm256_castpd_si256(mx);
      const __m256i iy = _mm256_castpd_si256(my);
      const __m256i iz = _mm256_castpd_si256(mz);
      // One axis is chosen per lane, so the three masked strides add up to that axis's stride.
      bit = _mm256_add_epi64(
          bit, _mm256_or_si256(_mm256_or_si256(_mm256_and_si256(ix, sx), _mm256_and_si256(iy, sy)),
                               _mm256_and_si256(iz, sz)));
      // The axis's last step (left == 1) adds kNever: t + 1e300 rounds to exactly 1e300.
      const __m256d ddx =
          _mm256_blendv_pd(dx, never, _mm256_castsi256_pd(_mm256_cmpeq_epi64(lx, one)));
      const __m256d ddy =
          _mm256_blendv_pd(dy, never, _mm256_castsi256_pd(_mm256_cmpeq_epi64(ly, one)));
      const __m256d ddz =
          _mm256_blendv_pd(dz, never, _mm256_castsi256_pd(_mm256_cmpeq_epi64(lz, one)));
      lx = _mm256_add_epi64(lx, ix);  // the mask is -1 where chosen
      ly = _mm256_add_epi64(ly, iy);
      lz = _mm256_add_epi64(lz, iz);
      tx = _mm256_add_pd(tx, _mm256_and_pd(mx, ddx));
      ty = _mm256_add_pd(ty, _mm256_and_pd(my, ddy));
      tz = _mm256_add_pd(tz, _mm256_and_pd(mz, ddz));
      rem = _mm256_sub_epi64(rem, one);
      idle = static_cast<unsigned>(
          _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(rem, zero))));
    } while (idle == 0);
  }
  _mm256_store_pd(L.t[0], tx);
  _mm256_store_pd(L.t[1], ty);
  _mm256_store_pd(L.t[2], tz);
  _mm256_store_pd(L.dt[0], dx);
  _mm256_store_pd(L.dt[1], dy);
  _mm256_store_pd(L.dt[2], dz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.left[0]), lx);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.left[1]), ly);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.left[2]), lz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[0]), sx);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[1]), sy);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[2]), sz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.bit), bit);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.rem), rem);
  if (finish) finish_lanes(kWidth);
}

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's AVX-512 headers trip its own maybe-uninitialized check (_mm512_undefined_* inside
// the set1 intrinsics); the kernel initialises everything it reads.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// The same kernel on eight lanes with AVX-512: comparisons give lane masks, and the chosen axis's
// t, steps left and bit index are updated under them (the same double operations per lane). The
// lanes' steps left are counted down in a register too, and a lane whose ray ends takes the next
// queued ray in place (masked broadcasts), so the other seven run on without a store and reload.
__attribute__((target("avx512f,bmi,bmi2"))) void DynamicMap::trace_local_batch8(bool finish) {
  constexpr int kWidth = 8;
  const std::uint32_t n = take_queue();
  const long long origin_bit = local_origin_bit();
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
  const __m512d never = _mm512_set1_pd(VoxelRay::kNever);
  const __m512i one = _mm512_set1_epi64(1);
  const __m512i zero = _mm512_setzero_si512();
  const __m512i low6 = _mm512_set1_epi64(63);
  std::uint64_t* const lin = local_masks_;
  __m512d tx = _mm512_load_pd(L.t[0]);
  __m512d ty = _mm512_load_pd(L.t[1]);
  __m512d tz = _mm512_load_pd(L.t[2]);
  __m512d dx = _mm512_load_pd(L.dt[0]);
  __m512d dy = _mm512_load_pd(L.dt[1]);
  __m512d dz = _mm512_load_pd(L.dt[2]);
  __m512i lx = _mm512_load_si512(L.left[0]);
  __m512i ly = _mm512_load_si512(L.left[1]);
  __m512i lz = _mm512_load_si512(L.left[2]);
  __m512i sx = _mm512_load_si512(L.stride[0]);
  __m512i sy = _mm512_load_si512(L.stride[1]);
  __m512i sz = _mm512_load_si512(L.stride[2]);
  __m512i bit = _mm512_load_si512(L.bit);
  __m512i rem = _mm512_load_si512(L.rem);
  // Lanes without a ray (steps left 0) take the next queued rays with steps; the walk runs while
  // every lane has one. (A loop, not a lambda: a lambda would not get this function's target.)
  unsigned idle = _mm512_cmpeq_epi64_mask(rem, zero);
  for (;;) {
    while (idle != 0) {
      const LocalRay* const ray = next_ray_with_steps(&next, n);
      if (ray == nullptr) break;
      const LocalRay& r = *ray;
      const __mmask8 k = static_cast<__mmask8>(idle & (0u - idle));
      tx = _mm512_mask_broadcastsd_pd(tx, k, _mm_load_sd(&r.t[0]));
      ty = _mm512_mask_broadcastsd_pd(ty, k, _mm_load_sd(&r.t[1]));
      tz = _mm512_mask_broadcastsd_pd(tz, k, _mm_load_sd(&r.t[2]));
      dx = _mm512_mask_broadcastsd_pd(dx, k, _mm_load_sd(&r.dt[0]));
      dy = _mm512_mask_broadcastsd_pd(dy, k, _mm_load_sd(&r.dt[1]));
      dz = _mm512_mask_broadcastsd_pd(dz, k, _mm_load_sd(&r.dt[2]));
      lx = _mm512_mask_set1_epi64(lx, k, r.left[0]);
      ly = _mm512_mask_set1_epi64(ly, k, r.left[1]);
      lz = _mm512_mask_set1_epi64(lz, k, r.left[2]);
      sx = _mm512_mask_set1_epi64(sx, k, r.stride[0]);
      sy = _mm512_mask_set1_epi64(sy, k, r.stride[1]);
      sz = _mm512_mask_set1_epi64(sz, k, r.stride[2]);
      bit = _mm512_mask_set1_epi64(bit, k, origin_bit);
      rem = _mm512_mask_set1_epi64(rem, k, r.total);
      idle &= idle - 1u;
    }
    if (idle != 0) break;  // the queue is empty
    do {
      alignas(64) std::int64_t word[kWidth];
      alignas(64) std::uint64_t mask[kWidth];
      _mm512_store_si512(word, _mm512_srli_epi64(bit, 6));
      _mm512_store_si512(mask, _mm512_sllv_epi64(one, _mm512_and_si512(bit, low6)));
      // Read back as scalars: GCC otherwise turns the loads into lane extractions, two or three
      // instructions each (W1-small: +3 % with eight lanes, +6 % with four).
      asm volatile("" : : "r"(word), "r"(mask) : "memory");
      for (int l = 0; l < kWidth; ++l) {
        lin[word[l]] |= mask[l];
      }
      const __mmask8 c1 = _mm512_cmp_pd_mask(tx, ty, _CMP_LT_OQ);
      const __mmask8 c2 = _mm512_cmp_pd_mask(tx, tz, _CMP_LT_OQ);
      const __mmask8 c3 = _mm512_cmp_pd_mask(ty, tz, _CMP_LT_OQ);
      const __mmask8 mx = static_cast<__mmask8>(c1 & c2);
      const __mmask8 my = static_cast<__mmask8>(~mx & c3);
      const __mmask8 mz = static_cast<__mmask8>(~(mx | c3));
      const __m512i stride = _mm512_mask_blend_epi64(mx, _mm512_mask_blend_epi64(my, sz, sy), sx);
      bit = _mm512_add_epi64(bit, stride);
      const __m512d ddx = _mm512_mask_mov_pd(dx, _mm512_cmpeq_epi64_mask(lx, one), never);
      const __m512d ddy = _mm512_mask_mov_pd(dy, _mm512_cmpeq_epi64_mask(ly, one), never);
      const __m512d ddz = _mm512_mask_mov_pd(dz, _mm512_cmpeq_epi64_mask(lz, one), never);
      lx = _mm512_mask_sub_epi64(lx, mx, lx, one);
      ly = _mm512_mask_sub_epi64(ly, my, ly, one);
      lz = _mm512_mask_sub_epi64(lz, mz, lz, one);
      tx = _mm512_mask_add_pd(tx, mx, tx, ddx);
      ty = _mm512_mask_add_pd(ty, my, ty, ddy);
      tz = _mm512_mask_add_pd(tz, mz, tz, ddz);
      rem = _mm512_sub_epi64(rem, one);
      idle = _mm512_cmpeq_epi64_mask(rem, zero);
    } while (idle == 0);
  }
  _mm512_store_pd(L.t[0], tx);
  _mm512_store_pd(L.t[1], ty);
  _mm512_store_pd(L.t[2], tz);
  _mm512_store_pd(L.dt[0], dx);
  _mm512_store_pd(L.dt[1], dy);
  _mm512_store_pd(L.dt[2], dz);
  _mm512_store_si512(L.left[0], lx);
  _mm512_store_si512(L.left[1], ly);
  _mm512_store_si512(L.left[2], lz);
  _mm512_store_si512(L.stride[0], sx);
  _mm512_store_si512(L.stride[1], sy);
  _mm512_store_si512(L.stride[2], sz);
  _mm512_store_si512(L.bit, bit);
  _mm512_store_si512(L.rem, rem);
  if (finish) finish_lanes(kWidth);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#else
void DynamicMap::trace_local_batch(bool /*finish*/) {
  const std::uint32_t n = local_queued_;
  local_queued_ = 0;
  local_scan_all_ = true;
  for (std::uint32_t i = 0; i < n; ++i) trace_local_resume(local_rays_[i], local_origin_bit());
}
#endif

}  // namespace revisit::map
