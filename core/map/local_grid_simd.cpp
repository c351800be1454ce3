// DynamicMap's dense-grid SIMD kernels (x86-64 GCC/Clang: AVX2 set-up and four lanes, AVX-512
// eight lanes); elsewhere the scalar loop of local_grid.cpp.
#include <cfloat>
#include <cstring>

#include "core/map/dynamic_map.hpp"
#include "core/map/dynamic_map_detail.hpp"
#include "core/map/voxel_ray.hpp"

namespace revisit::map {

using namespace detail;  // NOLINT(google-build-using-namespace): the implementation's own helpers

#if defined(REVISIT_MAP_AVX2)
// After a set-up stored the lanes with steps (with_steps) at the queue's end: they join the
// queue, and a full queue is traced.
__attribute__((always_inline)) inline void DynamicMap::commit_lanes(unsigned with_steps) {
  local_queued_ += static_cast<std::uint32_t>(__builtin_popcount(with_steps));
  if (local_queued_ >= kLocalBatch) trace_local_batch(false);
}

// note_local_end for the ends of eight lanes (those in lanes; hits: those whose end is a hit),
// with the indices computed side by side: the box in y and z grows lane by lane
// (local_box_lanes_). kb: [3][8], lane l of axis i at i * 8 + l.
__attribute__((target("avx2,bmi,bmi2"))) void DynamicMap::note_local_ends8(unsigned lanes,
                                                                           unsigned hits,
                                                                           const std::int32_t* kb) {
  if (lanes == 0) return;
  const __m256i bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  const __m256i in =
      _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int>(lanes)), bits), bits);
  const __m256i y = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kb + 8));
  const __m256i z = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kb + 16));
  __m256i* const box = reinterpret_cast<__m256i*>(local_box_lanes_);
  const __m256i box_ylo = _mm256_loadu_si256(box + 0);
  const __m256i box_yhi = _mm256_loadu_si256(box + 1);
  const __m256i box_zlo = _mm256_loadu_si256(box + 2);
  const __m256i box_zhi = _mm256_loadu_si256(box + 3);
  _mm256_storeu_si256(box + 0, _mm256_min_epi32(box_ylo, _mm256_blendv_epi8(box_ylo, y, in)));
  _mm256_storeu_si256(box + 1, _mm256_max_epi32(box_yhi, _mm256_blendv_epi8(box_yhi, y, in)));
  _mm256_storeu_si256(box + 2, _mm256_min_epi32(box_zlo, _mm256_blendv_epi8(box_zlo, z, in)));
  _mm256_storeu_si256(box + 3, _mm256_max_epi32(box_zhi, _mm256_blendv_epi8(box_zhi, z, in)));
  if (hits == 0) return;
  // mark_local_hit's indices: block (x >> 3) + dim ((y >> 3) + dim (z >> 3)) of the grid
  // coordinates, word z & 7 of its hits, bit (x & 7) | (y & 7) << 3.
  const __m256i gx = _mm256_sub_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(kb)),
                                      _mm256_set1_epi32(8 * local_lo_[0]));
  const __m256i gy = _mm256_sub_epi32(y, _mm256_set1_epi32(8 * local_lo_[1]));
  const __m256i gz = _mm256_sub_epi32(z, _mm256_set1_epi32(8 * local_lo_[2]));
  const __m256i dim = _mm256_set1_epi32(static_cast<int>(local_dim_));
  const __m256i seven = _mm256_set1_epi32(7);
  const __m256i block = _mm256_add_epi32(
      _mm256_srli_epi32(gx, 3),
      _mm256_mullo_epi32(dim, _mm256_add_epi32(_mm256_srli_epi32(gy, 3),
                                               _mm256_mullo_epi32(dim, _mm256_srli_epi32(gz, 3)))));
  alignas(32) std::uint32_t blocks[8];
  alignas(32) std::uint32_t words[8];
  alignas(32) std::uint32_t shifts[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(blocks), block);
  _mm256_store_si256(reinterpret_cast<__m256i*>(words),
                     _mm256_add_epi32(_mm256_slli_epi32(block, 3), _mm256_and_si256(gz, seven)));
  _mm256_store_si256(reinterpret_cast<__m256i*>(shifts),
                     _mm256_or_si256(_mm256_and_si256(gx, seven),
                                     _mm256_slli_epi32(_mm256_and_si256(gy, seven), 3)));
  std::uint64_t* const hit_masks = local_masks_ + local_hit_words_;
  for (unsigned rest = hits; rest != 0; rest &= rest - 1u) {
    const int l = __builtin_ctz(rest);
    hit_masks[words[l]] |= std::uint64_t{1} << shifts[l];
    local_dirty_[blocks[l]] = 1;
  }
}

namespace {

// The set-ups' float stage for eight points (xyz: x, y, z of each in turn, 24 floats): the length
// as the general path computes it, the lanes with one in (0, limit] (*direct) and with a finite
// one beyond it (*cut: the ray is cut at limit, which is then max range), and each lane's end:
// the point, or for a cut lane o + (d / |d|) * limit in the general path's float operations.
__attribute__((target("avx2"))) inline void float_ends8(const float o[3], const float* xyz,
                                                        float limit, float end[3][8],
                                                        unsigned* direct, unsigned* cut) {
  // The points' coordinates apart: two blends put each one's eight values in one register, in
  // the order a permute undoes (x0 x3 x6 x1 x4 x7 x2 x5 for x).
  const __m256 v0 = _mm256_loadu_ps(xyz);       // x0 y0 z0 x1 y1 z1 x2 y2
  const __m256 v1 = _mm256_loadu_ps(xyz + 8);   // z2 x3 y3 z3 x4 y4 z4 x5
  const __m256 v2 = _mm256_loadu_ps(xyz + 16);  // y5 z5 x6 y6 z6 x7 y7 z7
  const __m256 x =
      _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x92), v2, 0x24),
                               _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
  const __m256 y =
      _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x24), v2, 0x49),
                               _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
  const __m256 z =
      _mm256_permutevar8x32_ps(_mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x49), v2, 0x92),
                               _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
  const __m256 ox = _mm256_set1_ps(o[0]);
  const __m256 oy = _mm256_set1_ps(o[1]);
  const __m256 oz = _mm256_set1_ps(o[2]);
  const __m256 dx = _mm256_sub_ps(x, ox);
  const __m256 dy = _mm256_sub_ps(y, oy);
  const __m256 dz = _mm256_sub_ps(z, oz);
  const __m256 dist = _mm256_sqrt_ps(_mm256_add_ps(
      _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz)));
  const __m256 lim = _mm256_set1_ps(limit);
  const __m256 in_range = _mm256_and_ps(_mm256_cmp_ps(dist, _mm256_setzero_ps(), _CMP_GT_OQ),
                                        _mm256_cmp_ps(dist, lim, _CMP_LE_OQ));
  const __m256 beyond = _mm256_and_ps(_mm256_cmp_ps(dist, lim, _CMP_GT_OQ),
                                      _mm256_cmp_ps(dist, _mm256_set1_ps(FLT_MAX), _CMP_LE_OQ));
  *direct = static_cast<unsigned>(_mm256_movemask_ps(in_range));
  *cut = static_cast<unsigned>(_mm256_movemask_ps(beyond));
  const __m256 e[3] = {
      _mm256_blendv_ps(x, _mm256_add_ps(ox, _mm256_mul_ps(_mm256_div_ps(dx, dist), lim)), beyond),
      _mm256_blendv_ps(y, _mm256_add_ps(oy, _mm256_mul_ps(_mm256_div_ps(dy, dist), lim)), beyond),
      _mm256_blendv_ps(z, _mm256_add_ps(oz, _mm256_mul_ps(_mm256_div_ps(dz, dist), lim)), beyond)};
  for (int k = 0; k < 3; ++k) _mm256_store_ps(end[k], e[k]);
}

// The 64-bit lanes of v in mask (4 bits) moved to the front, in order (AVX2 has no compress).
__attribute__((target("avx2"))) inline __m256i compress4(__m256i v, unsigned mask) {
  alignas(32) static constexpr std::int32_t kFront[16][8] = {
      {0, 1, 2, 3, 4, 5, 6, 7}, {0, 1, 2, 3, 4, 5, 6, 7}, {2, 3, 0, 1, 4, 5, 6, 7},
      {0, 1, 2, 3, 4, 5, 6, 7}, {4, 5, 0, 1, 2, 3, 6, 7}, {0, 1, 4, 5, 2, 3, 6, 7},
      {2, 3, 4, 5, 0, 1, 6, 7}, {0, 1, 2, 3, 4, 5, 6, 7}, {6, 7, 0, 1, 2, 3, 4, 5},
      {0, 1, 6, 7, 2, 3, 4, 5}, {2, 3, 6, 7, 0, 1, 4, 5}, {0, 1, 2, 3, 6, 7, 4, 5},
      {4, 5, 6, 7, 0, 1, 2, 3}, {0, 1, 4, 5, 6, 7, 2, 3}, {2, 3, 4, 5, 6, 7, 0, 1},
      {0, 1, 2, 3, 4, 5, 6, 7}};
  return _mm256_permutevar8x32_epi32(
      v, _mm256_load_si256(reinterpret_cast<const __m256i*>(kFront[mask & 15u])));
}

}  // namespace

// queue_local for four rays of float_ends8 (ends ex..ez + 4; direct and cut lanes of it, 4 bits):
// with max range <= local_range_m both kinds fit the grid (insert_scan's uncut_fit). The same
// double expressions per lane as the general path, so the same queued rays. Returns the lanes
// queued; the others are left to the general path.
__attribute__((target("avx2"))) unsigned DynamicMap::queue_ends4(const double a[3],
                                                                 const std::int32_t ka[3],
                                                                 const float* ex, const float* ey,
                                                                 const float* ez, unsigned direct,
                                                                 unsigned cut, std::int32_t* kb) {
  unsigned lanes = direct | cut;
  if (lanes == 0) return 0;
  const float* const p[3] = {ex, ey, ez};
  const std::int64_t g = local_edge_;
  const std::int64_t unit[3] = {1, g, g * g};
  __m256d t[3], dt[3];
  __m256i stride[3];
  __m256i total = _mm256_setzero_si256();
  const __m256d never = _mm256_set1_pd(VoxelRay::kNever);
  const __m256d neg_zero = _mm256_set1_pd(-0.0);
  __m256d clear = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (int i = 0; i < 3; ++i) {
    const __m256d b = _mm256_mul_pd(_mm256_cvtps_pd(_mm_load_ps(p[i])), _mm256_set1_pd(inv_res_));
    const __m128i k = _mm256_cvttpd_epi32(_mm256_floor_pd(b));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(kb + 8 * i), k);
    const __m256i diff = _mm256_sub_epi64(_mm256_cvtepi32_epi64(k), _mm256_set1_epi64x(ka[i]));
    const __m256i pos = _mm256_cmpgt_epi64(diff, _mm256_setzero_si256());
    const __m256i neg = _mm256_cmpgt_epi64(_mm256_setzero_si256(), diff);
    const __m256d posd = _mm256_castsi256_pd(pos);
    const __m256d negd = _mm256_castsi256_pd(neg);
    // |kb - ka|, and the stride with the step's sign.
    const __m256i absdiff = _mm256_sub_epi64(_mm256_xor_si256(diff, neg), neg);
    total = _mm256_add_epi64(total, absdiff);
    const __m256i u = _mm256_set1_epi64x(unit[i]);
    stride[i] = _mm256_or_si256(_mm256_and_si256(pos, u),
                                _mm256_and_si256(neg, _mm256_sub_epi64(_mm256_setzero_si256(), u)));
    // VoxelRay::init: going up dt = 1 / d, t = (ka + 1 - a) / d; going down dt = -1 / d,
    // t = (a - ka) / -d (a negation of the quotient: IEEE division is sign-symmetric).
    const __m256d d = _mm256_sub_pd(b, _mm256_set1_pd(a[i]));
    const __m256d inv = _mm256_div_pd(_mm256_set1_pd(1.0), d);
    const __m256d up = _mm256_div_pd(_mm256_set1_pd(local_up_[i]), d);
    const __m256d down = _mm256_xor_pd(_mm256_div_pd(_mm256_set1_pd(local_down_[i]), d), neg_zero);
    const __m256d dt_i =
        _mm256_or_pd(_mm256_and_pd(posd, inv), _mm256_and_pd(negd, _mm256_xor_pd(inv, neg_zero)));
    dt[i] = dt_i;
    t[i] = _mm256_blendv_pd(_mm256_blendv_pd(never, down, negd), up, posd);
    // The end's clearance from the crossing after it on this axis (kernels: why it matters).
    const __m256d fb = _mm256_floor_pd(b);
    const __m256d m = _mm256_set1_pd(kEndClearance);
    const __m256d up_clear =
        _mm256_cmp_pd(_mm256_sub_pd(_mm256_add_pd(fb, _mm256_set1_pd(1.0)), b), m, _CMP_GE_OQ);
    const __m256d down_clear = _mm256_cmp_pd(_mm256_sub_pd(b, fb), m, _CMP_GE_OQ);
    const __m256d still = _mm256_castsi256_pd(_mm256_cmpeq_epi64(diff, _mm256_setzero_si256()));
    clear =
        _mm256_and_pd(clear, _mm256_or_pd(still, _mm256_or_pd(_mm256_and_pd(posd, up_clear),
                                                              _mm256_and_pd(negd, down_clear))));
  }
  lanes &= static_cast<unsigned>(_mm256_movemask_pd(clear));
  // The lanes with steps, stored whole at the queue's end (a ray ending in the origin's voxel
  // has only its hit).
  const unsigned with_steps = lanes & ~static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(
                                          _mm256_cmpeq_epi64(total, _mm256_setzero_si256()))));
  LocalQueue& q = *local_queue_;
  const std::uint32_t n = local_queued_;
  for (int i = 0; i < 3; ++i) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(q.t[i] + n),
                        compress4(_mm256_castpd_si256(t[i]), with_steps));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(q.dt[i] + n),
                        compress4(_mm256_castpd_si256(dt[i]), with_steps));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(q.stride[i] + n),
                        compress4(stride[i], with_steps));
  }
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(q.total + n), compress4(total, with_steps));
  commit_lanes(with_steps);
  return lanes;
}

// Eight points (xyz as float_ends8 takes them; valid: the lanes that hold one) through the AVX2
// set-up: the float stage, then twice four lanes. Returns the lanes queued.
__attribute__((target("avx2"))) unsigned DynamicMap::queue_local8_avx2(
    const float o[3], const double a[3], const std::int32_t ka[3], const float* xyz, float limit,
    unsigned valid) {
  alignas(32) float end[3][8];
  unsigned direct, cut;
  float_ends8(o, xyz, limit, end, &direct, &cut);
  direct &= valid;
  cut &= valid;
  alignas(32) std::int32_t kb[3][8] = {};
  unsigned queued = queue_ends4(a, ka, end[0], end[1], end[2], direct & 15u, cut & 15u, &kb[0][0]);
  if ((valid >> 4) != 0) {
    queued |=
        queue_ends4(a, ka, end[0] + 4, end[1] + 4, end[2] + 4, direct >> 4, cut >> 4, &kb[0][4])
        << 4;
  }
  note_local_ends8(queued, queued & direct, &kb[0][0]);
  return queued;
}
#endif

#if defined(REVISIT_MAP_AVX2)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12's AVX-512 set1 intrinsics
#endif
// queue_ends4 for eight rays with AVX-512 (ends end[axis][lane]): the same double expressions per
// lane, so the same queued rays; one division for t instead of two (a ray goes up or down on an
// axis, and (a - ka) / -d is -(a - ka) / d exactly).
__attribute__((target("avx512f"), always_inline)) inline unsigned DynamicMap::queue_ends8(
    const double a[3], const std::int32_t ka[3], const float end[3][8], unsigned direct,
    unsigned cut) {
  unsigned lanes = direct | cut;
  if (lanes == 0) return 0;
  const float* const p[3] = {end[0], end[1], end[2]};
  const std::int64_t g = local_edge_;
  const std::int64_t unit[3] = {1, g, g * g};
  __m512d t[3], dt[3];
  __m512i stride[3];
  __m512i total = _mm512_setzero_si512();
  alignas(32) std::int32_t kb[3][8];
  __mmask8 clear = 0xFF;
  for (int i = 0; i < 3; ++i) {
    const __m512d b =
        _mm512_mul_pd(_mm512_cvtps_pd(_mm256_load_ps(p[i])), _mm512_set1_pd(inv_res_));
    const __m512d fb = _mm512_floor_pd(b);
    const __m256i k = _mm512_cvttpd_epi32(fb);
    _mm256_store_si256(reinterpret_cast<__m256i*>(kb[i]), k);
    const __m512i diff = _mm512_sub_epi64(_mm512_cvtepi32_epi64(k), _mm512_set1_epi64(ka[i]));
    const __mmask8 pos = _mm512_cmpgt_epi64_mask(diff, _mm512_setzero_si512());
    const __mmask8 neg = _mm512_cmplt_epi64_mask(diff, _mm512_setzero_si512());
    total = _mm512_add_epi64(total, _mm512_abs_epi64(diff));
    const __m512i u = _mm512_set1_epi64(unit[i]);
    stride[i] =
        _mm512_mask_sub_epi64(_mm512_maskz_mov_epi64(pos, u), neg, _mm512_setzero_si512(), u);
    const __m512d d = _mm512_sub_pd(b, _mm512_set1_pd(a[i]));
    const __m512d inv = _mm512_div_pd(_mm512_set1_pd(1.0), d);
    // Up: (ka + 1 - a) / d; down: (a - ka) / -d = -(a - ka) / d; still: kNever.
    const __m512d num =
        _mm512_mask_blend_pd(neg, _mm512_set1_pd(local_up_[i]), _mm512_set1_pd(-local_down_[i]));
    const __m512d ti = _mm512_div_pd(num, d);
    t[i] = _mm512_mask_blend_pd(static_cast<__mmask8>(pos | neg), _mm512_set1_pd(VoxelRay::kNever),
                                ti);
    // dt = 1 / d going up, -1 / d going down, 0 still.
    const __m512d dti =
        _mm512_mask_blend_pd(neg, inv,
                             _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(inv),
                                                                  _mm512_set1_epi64(INT64_MIN))));
    dt[i] = _mm512_maskz_mov_pd(static_cast<__mmask8>(pos | neg), dti);
    // The end's clearance from the crossing after it on this axis (kernels: why it matters).
    const __m512d m = _mm512_set1_pd(kEndClearance);
    const __mmask8 up_clear =
        _mm512_cmp_pd_mask(_mm512_sub_pd(_mm512_add_pd(fb, _mm512_set1_pd(1.0)), b), m, _CMP_GE_OQ);
    const __mmask8 down_clear = _mm512_cmp_pd_mask(_mm512_sub_pd(b, fb), m, _CMP_GE_OQ);
    clear = static_cast<__mmask8>(
        clear & (static_cast<__mmask8>(~(pos | neg)) | (pos & up_clear) | (neg & down_clear)));
  }
  lanes &= clear;
  // The lanes with steps, compressed to the queue's end.
  const __mmask8 with_steps = static_cast<__mmask8>(lanes & _mm512_test_epi64_mask(total, total));
  LocalQueue& q = *local_queue_;
  const std::uint32_t n = local_queued_;
  for (int i = 0; i < 3; ++i) {
    _mm512_storeu_pd(q.t[i] + n, _mm512_maskz_compress_pd(with_steps, t[i]));
    _mm512_storeu_pd(q.dt[i] + n, _mm512_maskz_compress_pd(with_steps, dt[i]));
    _mm512_storeu_si512(q.stride[i] + n, _mm512_maskz_compress_epi64(with_steps, stride[i]));
  }
  _mm512_storeu_si512(q.total + n, _mm512_maskz_compress_epi64(with_steps, total));
  commit_lanes(with_steps);
  note_local_ends8(lanes, lanes & direct, &kb[0][0]);
  return lanes;
}

// queue_local8_avx2 with the AVX-512 set-up for the eight lanes.
__attribute__((target("avx512f"))) unsigned DynamicMap::queue_local8_avx512(
    const float o[3], const double a[3], const std::int32_t ka[3], const float* xyz, float limit,
    unsigned valid) {
  alignas(32) float end[3][8];
  unsigned direct, cut;
  float_ends8(o, xyz, limit, end, &direct, &cut);
  return queue_ends8(a, ka, end, direct & valid, cut & valid);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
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

// The queue index of the next of the n queued rays (*next counts those handed out). A full
// queue's first 256 are handed out in the order 0, 16, 32, ..., 240, 1, 17, ...: rays queued one
// after the other are mostly neighbours in the sensor's image, so their marks would hit the same
// bitmap word in the same step, each read-modify-write waiting for the last one's store
// (W1-small: 20.6 against 18.3 Mpts/s in queue order).
std::uint32_t DynamicMap::next_queued(std::uint32_t* next, std::uint32_t n) {
  static_assert(kLocalBatch == 256, "the hand-out order interleaves 16 runs of 16 rays");
  const std::uint32_t k = (*next)++;
  return n >= kLocalBatch && k < kLocalBatch ? (k & 15u) * 16u + (k >> 4) : k;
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
      r.left[i] = L.rem[l] + 1;  // no kNever: the kernels' stepping, exact for clear ends
      r.stride[i] = L.stride[i][l];
    }
    r.total = L.rem[l];
    trace_local_resume(r, L.bit[l]);
    L.rem[l] = 0;
  }
}

// Four rays at a time, one per 64-bit lane, with VoxelRay's choice made branch-free: x where
// tx < ty and tx < tz, else y where ty < tz, else z (the same comparisons, so ties go the same
// way); the chosen t gets + dt (the others + 0.0, exact). Unlike VoxelRay, an axis whose steps
// are done is not parked at kNever: its next crossing lies beyond the ray's end, at least
// kEndClearance / |d| later in t than any crossing still to come (queue_local hands rays whose end
// is closer to a crossing to the exact scalar walk), and the doubles' rounding over a ray is
// below 1e-12, so it is never the smallest before the steps run out. That spares per-axis step
// counts (W1-small: 741 instead of 928 instructions per point under callgrind). The branch-free
// choice is what pays: the scalar loop's time is in mispredicted axis choices. Steps left are
// counted down in a register, and a lane whose ray ends takes the next queued ray in place (a
// broadcast blended into that lane), so the other lanes run on without a store and reload. Lanes
// keep their rays across batches; `finish` (end of the scan) completes the last ones one by one.
__attribute__((target("avx2,bmi,bmi2"))) void DynamicMap::trace_local_batch4(bool finish) {
  constexpr int kWidth = 4;
  const std::uint32_t n = take_queue();
  const LocalQueue& q = *local_queue_;
  const long long origin_bit = local_origin_bit();
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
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
  __m256i sx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[0]));
  __m256i sy = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[1]));
  __m256i sz = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.stride[2]));
  __m256i bit = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.bit));
  // Steps left, negated: a lane is done when its count's sign bit clears, which one movemask
  // reads (no compare).
  __m256i rem = _mm256_sub_epi64(zero, _mm256_load_si256(reinterpret_cast<const __m256i*>(L.rem)));
  unsigned signs = static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(rem)));
  unsigned idle = 15u & ~signs;
  for (;;) {
    // Idle lanes (steps left 0) take the next queued rays with steps; the walk runs while every
    // lane has one.
    while (idle != 0) {
      if (next == n) break;
      const std::uint32_t r = next_queued(&next, n);
      const int l = __builtin_ctz(idle);
      const __m256i lane = _mm256_cmpeq_epi64(_mm256_set_epi64x(3, 2, 1, 0), _mm256_set1_epi64x(l));
      const __m256d laned = _mm256_castsi256_pd(lane);
      tx = _mm256_blendv_pd(tx, _mm256_broadcast_sd(&q.t[0][r]), laned);
      ty = _mm256_blendv_pd(ty, _mm256_broadcast_sd(&q.t[1][r]), laned);
      tz = _mm256_blendv_pd(tz, _mm256_broadcast_sd(&q.t[2][r]), laned);
      dx = _mm256_blendv_pd(dx, _mm256_broadcast_sd(&q.dt[0][r]), laned);
      dy = _mm256_blendv_pd(dy, _mm256_broadcast_sd(&q.dt[1][r]), laned);
      dz = _mm256_blendv_pd(dz, _mm256_broadcast_sd(&q.dt[2][r]), laned);
      sx = _mm256_blendv_epi8(sx, _mm256_set1_epi64x(q.stride[0][r]), lane);
      sy = _mm256_blendv_epi8(sy, _mm256_set1_epi64x(q.stride[1][r]), lane);
      sz = _mm256_blendv_epi8(sz, _mm256_set1_epi64x(q.stride[2][r]), lane);
      bit = _mm256_blendv_epi8(bit, _mm256_set1_epi64x(origin_bit), lane);
      rem = _mm256_blendv_epi8(rem, _mm256_set1_epi64x(-q.total[r]), lane);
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
      const __m256d not_z = _mm256_or_pd(mx, c3);  // z where neither x nor y
      const __m256i ix = _mm256_castpd_si256(mx);
      const __m256i iy = _mm256_castpd_si256(my);
      // The chosen axis's stride: x where mx, else y where my, else z.
      bit = _mm256_add_epi64(bit, _mm256_blendv_epi8(_mm256_blendv_epi8(sz, sy, iy), sx, ix));
      tx = _mm256_add_pd(tx, _mm256_and_pd(mx, dx));
      ty = _mm256_add_pd(ty, _mm256_and_pd(my, dy));
      tz = _mm256_add_pd(tz, _mm256_andnot_pd(not_z, dz));
      rem = _mm256_add_epi64(rem, one);
      signs = static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(rem)));
    } while (signs == 15u);  // every lane still negative: stepping
    idle = 15u & ~signs;
  }
  _mm256_store_pd(L.t[0], tx);
  _mm256_store_pd(L.t[1], ty);
  _mm256_store_pd(L.t[2], tz);
  _mm256_store_pd(L.dt[0], dx);
  _mm256_store_pd(L.dt[1], dy);
  _mm256_store_pd(L.dt[2], dz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[0]), sx);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[1]), sy);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.stride[2]), sz);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.bit), bit);
  _mm256_store_si256(reinterpret_cast<__m256i*>(L.rem), _mm256_sub_epi64(zero, rem));
  if (finish) finish_lanes(kWidth);
}

#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's AVX-512 headers trip its own maybe-uninitialized check (_mm512_undefined_* inside
// the set1 intrinsics); the kernel initialises everything it reads.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
namespace {

// Eight rays' t and dt per axis in AVX-512 registers (the AVX-512 kernels' double half of a
// lane). Named fields, not per-axis arrays, and so the loads and stores below spelt out: GCC
// keeps arrays of vectors in memory (two sets as an array: 9.4 against 16.5 Mpts/s on W1 at
// 0.1 m).
struct Times8 {
  __m512d tx, ty, tz, dx, dy, dz;
};

#define REVISIT_AVX512 __attribute__((target("avx512f,bmi,bmi2"), always_inline)) inline

// Lanes is DynamicMap's LocalLanes (deduced: a private type); first: the set's first lane.
template <class Lanes>
REVISIT_AVX512 void load_times(Times8& s, const Lanes& L, int first) {
  s.tx = _mm512_loadu_pd(L.t[0] + first);
  s.ty = _mm512_loadu_pd(L.t[1] + first);
  s.tz = _mm512_loadu_pd(L.t[2] + first);
  s.dx = _mm512_loadu_pd(L.dt[0] + first);
  s.dy = _mm512_loadu_pd(L.dt[1] + first);
  s.dz = _mm512_loadu_pd(L.dt[2] + first);
}

template <class Lanes>
REVISIT_AVX512 void store_times(const Times8& s, Lanes& L, int first) {
  _mm512_storeu_pd(L.t[0] + first, s.tx);
  _mm512_storeu_pd(L.t[1] + first, s.ty);
  _mm512_storeu_pd(L.t[2] + first, s.tz);
  _mm512_storeu_pd(L.dt[0] + first, s.dx);
  _mm512_storeu_pd(L.dt[1] + first, s.dy);
  _mm512_storeu_pd(L.dt[2] + first, s.dz);
}

// The lanes in k take queued ray r's t and dt (masked broadcasts).
template <class Queue>
REVISIT_AVX512 void give_times(Times8& s, __mmask8 k, const Queue& q, std::uint32_t r) {
  s.tx = _mm512_mask_broadcastsd_pd(s.tx, k, _mm_load_sd(&q.t[0][r]));
  s.ty = _mm512_mask_broadcastsd_pd(s.ty, k, _mm_load_sd(&q.t[1][r]));
  s.tz = _mm512_mask_broadcastsd_pd(s.tz, k, _mm_load_sd(&q.t[2][r]));
  s.dx = _mm512_mask_broadcastsd_pd(s.dx, k, _mm_load_sd(&q.dt[0][r]));
  s.dy = _mm512_mask_broadcastsd_pd(s.dy, k, _mm_load_sd(&q.dt[1][r]));
  s.dz = _mm512_mask_broadcastsd_pd(s.dz, k, _mm_load_sd(&q.dt[2][r]));
}

// VoxelRay's choice, branch-free (see trace_local_batch4), as all-ones lanes of the axis stepped.
// A lane's t are never negative (nor -0.0: the set-ups' quotients are +0.0 at the least) and
// never NaN, so their bits order as signed 64-bit integers do, and the sign of a difference is
// VoxelRay's "<". Integer lanes, not compare masks: AVX-512's double compares only write mask
// registers, and with their and/or/not and masked adds the kernel ran at 19.7 Mpts/s on W1-small
// with eight lanes, 25.4 with these (the mask register operations, not the doubles, were the
// bottleneck).
struct Choice8 {
  __m512i x;           // lanes that step x
  __m512i y_if_not_x;  // of the others, those that step y (the rest step z)
};
// a - b as integers: negative where a < b.
REVISIT_AVX512 __m512i minus(__m512d a, __m512d b) {
  return _mm512_sub_epi64(_mm512_castpd_si512(a), _mm512_castpd_si512(b));
}
REVISIT_AVX512 Choice8 choose(const Times8& s) {
  // x where both differences are negative: the sign of their and.
  const __m512i x = _mm512_and_si512(minus(s.tx, s.ty), minus(s.tx, s.tz));
  return {_mm512_srai_epi64(x, 63), _mm512_srai_epi64(minus(s.ty, s.tz), 63)};
}

// m ? a : b, bit by bit.
REVISIT_AVX512 __m512i select(__m512i m, __m512i a, __m512i b) {
  return _mm512_ternarylogic_epi64(m, a, b, 0xCA);
}

// The stride of the chosen axis (strides and choice in lanes of the same width).
REVISIT_AVX512 __m512i chosen(__m512i x, __m512i y_if_not_x, __m512i sx, __m512i sy, __m512i sz) {
  return select(x, sx, select(y_if_not_x, sy, sz));
}

// The chosen axis's t gets + dt, the others + 0.0 (exact: t is not -0.0). The y and z increments
// each in one ternary-logic operation: dt & ~x & y_if_not_x, dt & ~x & ~y_if_not_x.
REVISIT_AVX512 __m512d plus_bits(__m512d t, __m512i dt_bits) {
  return _mm512_add_pd(t, _mm512_castsi512_pd(dt_bits));
}
REVISIT_AVX512 void advance(Times8& s, const Choice8& c) {
  const __m512i y = c.y_if_not_x;
  s.tx = plus_bits(s.tx, _mm512_and_si512(c.x, _mm512_castpd_si512(s.dx)));
  s.ty = plus_bits(s.ty, _mm512_ternarylogic_epi64(c.x, y, _mm512_castpd_si512(s.dy), 0x08));
  s.tz = plus_bits(s.tz, _mm512_ternarylogic_epi64(c.x, y, _mm512_castpd_si512(s.dz), 0x02));
}

// Two sets' 64-bit lane masks as one register of sixteen 32-bit lane masks (set a: lanes 0-7).
REVISIT_AVX512 __m512i masks16(__m512i a, __m512i b) {
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  return _mm512_permutex2var_epi32(a, even, b);
}

// Sixteen lanes' 64-bit values (strides, bit indices, steps left) as 32-bit lanes, and back.
REVISIT_AVX512 __m512i narrow16(const std::int64_t* v) {
  return _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtepi64_epi32(_mm512_loadu_si512(v))),
                            _mm512_cvtepi64_epi32(_mm512_loadu_si512(v + 8)), 1);
}
REVISIT_AVX512 void widen16(__m512i x, std::int64_t* v) {
  _mm512_storeu_si512(v, _mm512_cvtepi32_epi64(_mm512_castsi512_si256(x)));
  _mm512_storeu_si512(v + 8, _mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(x, 1)));
}

#undef REVISIT_AVX512

}  // namespace

// The kernel with AVX-512 on eight lanes: integer comparisons of the t give lane masks (choose),
// and the chosen axis's t and the bit index are updated under them (the same double operations
// per lane). A lane whose
// ray ends takes the next queued ray in place (masked broadcasts), so the others run on without
// a store and reload. (Loops, not lambdas: a lambda would not get this function's target.)
__attribute__((target("avx512f,bmi,bmi2"))) void DynamicMap::trace_local_batch8(bool finish) {
  const std::uint32_t n = take_queue();
  const LocalQueue& q = *local_queue_;
  const long long origin_bit = local_origin_bit();
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
  std::uint64_t* const lin = local_masks_;
  Times8 s;
  load_times(s, L, 0);
  __m512i sx = _mm512_loadu_si512(L.stride[0]);
  __m512i sy = _mm512_loadu_si512(L.stride[1]);
  __m512i sz = _mm512_loadu_si512(L.stride[2]);
  __m512i bit = _mm512_loadu_si512(L.bit);
  __m512i rem = _mm512_loadu_si512(L.rem);
  const __m512i one = _mm512_set1_epi64(1);
  const __m512i low6 = _mm512_set1_epi64(63);
  unsigned idle = _mm512_testn_epi64_mask(rem, rem);
  for (;;) {
    // Idle lanes take the next queued rays with steps; the walk runs while every lane has one.
    while (idle != 0) {
      if (next == n) break;
      const std::uint32_t r = next_queued(&next, n);
      const __mmask8 k = static_cast<__mmask8>(idle & (0u - idle));
      give_times(s, k, q, r);
      sx = _mm512_mask_set1_epi64(sx, k, q.stride[0][r]);
      sy = _mm512_mask_set1_epi64(sy, k, q.stride[1][r]);
      sz = _mm512_mask_set1_epi64(sz, k, q.stride[2][r]);
      bit = _mm512_mask_set1_epi64(bit, k, origin_bit);
      rem = _mm512_mask_set1_epi64(rem, k, q.total[r]);
      idle &= idle - 1u;
    }
    if (idle != 0) break;  // the queue is empty
    do {
      // Mark the current voxels: word bit / 64, bit bit % 64 of the linear miss bitmap.
      alignas(64) std::int64_t word[8];
      alignas(64) std::uint64_t mask[8];
      _mm512_store_si512(word, _mm512_srli_epi64(bit, 6));
      _mm512_store_si512(mask, _mm512_sllv_epi64(one, _mm512_and_si512(bit, low6)));
      // Read back as scalars: GCC otherwise turns the loads into lane extractions, two or three
      // instructions each (W1-small: +3 % with eight lanes, +6 % with four).
      asm volatile("" : : "r"(word), "r"(mask) : "memory");
      for (int l = 0; l < 8; ++l) lin[word[l]] |= mask[l];
      const Choice8 c = choose(s);
      bit = _mm512_add_epi64(bit, chosen(c.x, c.y_if_not_x, sx, sy, sz));
      advance(s, c);
      rem = _mm512_sub_epi64(rem, one);
      idle = _mm512_testn_epi64_mask(rem, rem);
    } while (idle == 0);
  }
  store_times(s, L, 0);
  _mm512_storeu_si512(L.stride[0], sx);
  _mm512_storeu_si512(L.stride[1], sy);
  _mm512_storeu_si512(L.stride[2], sz);
  _mm512_storeu_si512(L.bit, bit);
  _mm512_storeu_si512(L.rem, rem);
  if (finish) finish_lanes(8);
}

// trace_local_batch8 on sixteen lanes, for a grid whose bit indices fit 32 bits (init picks it):
// the rays' t and dt in two sets of eight doubles that step in turn, so each set's
// choose-and-add chain runs while the other's marks are stored (W1 at 0.05 m +10 % over one
// set); their strides, bit indices and steps left in one register of sixteen 32-bit lanes, so
// one add, one subtraction and one test serve both sets (W1-small 27.8 against 26.5 Mpts/s with
// 64-bit lanes). The bitmap is marked in 32-bit words. A lane whose ray ends waits until a
// second lane is idle too (half the loop exits, each a mispredicted branch and a restart, for
// 2.8 % of lane steps spent waiting: 24.2 against 22.6), marking the spare line after the hits.
__attribute__((target("avx512f,bmi,bmi2"))) void DynamicMap::trace_local_batch16(bool finish) {
  using Word32 = std::uint32_t __attribute__((may_alias));  // the bitmap's 64-bit words, halved
  const std::uint32_t n = take_queue();
  const LocalQueue& q = *local_queue_;
  const int origin_bit = static_cast<int>(local_origin_bit());
  LocalLanes& L = *local_lanes_;
  std::uint32_t next = 0;
  Word32* const lin = reinterpret_cast<Word32*>(local_masks_);
  // Two named sets, not an array: GCC keeps them in registers only so.
  Times8 s0, s1;
  load_times(s0, L, 0);
  load_times(s1, L, 8);
  __m512i sx = narrow16(L.stride[0]);
  __m512i sy = narrow16(L.stride[1]);
  __m512i sz = narrow16(L.stride[2]);
  __m512i bit = narrow16(L.bit);
  __m512i rem = narrow16(L.rem);
  const __m512i one = _mm512_set1_epi32(1);
  const __m512i low5 = _mm512_set1_epi32(31);
  const __m512i zero = _mm512_setzero_si512();
  const __m512i spare = _mm512_set1_epi32(static_cast<int>(local_spare_bit()));
  unsigned word_shift = 32;  // the marks' shrx count, unknown to GCC (see below)
  asm("" : "+r"(word_shift));
  unsigned idle = _mm512_cmple_epi32_mask(rem, zero);
  for (;;) {
    while (idle != 0) {
      if (next == n) break;
      const std::uint32_t r = next_queued(&next, n);
      const unsigned lowest = idle & (0u - idle);
      // Both sets' masked broadcasts (one mask is empty): no branch on the set.
      give_times(s0, static_cast<__mmask8>(lowest), q, r);
      give_times(s1, static_cast<__mmask8>(lowest >> 8), q, r);
      const __mmask16 k = static_cast<__mmask16>(lowest);
      sx = _mm512_mask_set1_epi32(sx, k, static_cast<int>(q.stride[0][r]));
      sy = _mm512_mask_set1_epi32(sy, k, static_cast<int>(q.stride[1][r]));
      sz = _mm512_mask_set1_epi32(sz, k, static_cast<int>(q.stride[2][r]));
      bit = _mm512_mask_set1_epi32(bit, k, origin_bit);
      rem = _mm512_mask_set1_epi32(rem, k, static_cast<int>(q.total[r]));
      idle &= idle - 1u;
    }
    if (idle != 0) break;  // the queue is empty
    do {
      alignas(64) std::uint64_t pair[16];
      const __m512i w = _mm512_srli_epi32(bit, 5);
      const __m512i m = _mm512_sllv_epi32(one, _mm512_and_si512(bit, low5));
      _mm512_store_si512(pair, _mm512_unpacklo_epi32(m, w));
      _mm512_store_si512(pair + 8, _mm512_unpackhi_epi32(m, w));
      // Each lane's mask and word as one 64-bit pair (mask low, word high): one load and a shift
      // per mark, not two loads (W1-small 30.1 against 26.8 Mpts/s). The word comes out by shrx
      // with the count in a register GCC cannot see is 32: with a constant it copies and shifts,
      // and the mask low needs no zero extension, so a mark is three instructions, not four
      // (W1-small +2.4 % over six alternating rounds in a slow hour of the VM, within noise in a
      // fast one).
      asm volatile("" : : "r"(pair) : "memory");  // as in trace_local_batch8
      for (int l = 0; l < 16; ++l) {
        lin[pair[l] >> word_shift] |= static_cast<std::uint32_t>(pair[l]);
      }
      const Choice8 c0 = choose(s0);
      const Choice8 c1 = choose(s1);
      bit = _mm512_add_epi32(
          bit, chosen(masks16(c0.x, c1.x), masks16(c0.y_if_not_x, c1.y_if_not_x), sx, sy, sz));
      advance(s0, c0);
      advance(s1, c1);
      rem = _mm512_sub_epi32(rem, one);
      idle = _mm512_cmple_epi32_mask(rem, zero);
      bit = _mm512_mask_mov_epi32(bit, static_cast<__mmask16>(idle), spare);
    } while ((idle & (idle - 1u)) == 0);
  }
  rem = _mm512_max_epi32(rem, zero);  // a waiting lane: no ray, 0
  store_times(s0, L, 0);
  store_times(s1, L, 8);
  widen16(sx, L.stride[0]);
  widen16(sy, L.stride[1]);
  widen16(sz, L.stride[2]);
  widen16(bit, L.bit);
  widen16(rem, L.rem);
  if (finish) finish_lanes(16);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

void DynamicMap::trace_local_batch(bool finish) {
  if (local_simd_lanes_ == 16) {
    trace_local_batch16(finish);
  } else if (local_simd_lanes_ == 8) {
    trace_local_batch8(finish);
  } else {
    trace_local_batch4(finish);
  }
}
#else
void DynamicMap::trace_local_batch(bool /*finish*/) {
  const std::uint32_t n = local_queued_;
  local_queued_ = 0;
  local_scan_all_ = true;
  const LocalQueue& q = *local_queue_;
  for (std::uint32_t i = 0; i < n; ++i) {
    LocalRay r;
    for (int a = 0; a < 3; ++a) {
      r.t[a] = q.t[a][i];
      r.dt[a] = q.dt[a][i];
      r.left[a] = q.total[i] + 1;  // no kNever: the kernels' stepping, exact for clear ends
      r.stride[a] = q.stride[a][i];
    }
    r.total = q.total[i];
    trace_local_resume(r, local_origin_bit());
  }
}
#endif

}  // namespace revisit::map
