#include "core/plan/map_edge_checker.hpp"

#include <cmath>

#include "core/common/floor_int.hpp"

namespace revisit::plan {
namespace {

// libccd objects. Everything is converted to ccd_real_t (double on the host package, float in
// the single-precision cross builds) inside the support functions.
struct SweptBody {
  ccd_real_t a[3];
  ccd_real_t b[3];
  BodyConfig::Shape shape;
  ccd_real_t radius;   // sphere / cylinder, grown by the margin
  ccd_real_t half[3];  // box half extents (or cylinder half height in half[2]), grown
};

struct VoxelCube {
  ccd_real_t centre[3];
  ccd_real_t half;
};

ccd_real_t sign_of(ccd_real_t v) { return v >= CCD_ZERO ? CCD_ONE : -CCD_ONE; }

void swept_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const SweptBody& s = *static_cast<const SweptBody*>(obj);
  const ccd_real_t* d = dir->v;
  // The segment's support point: whichever end lies farther along dir.
  const ccd_real_t along =
      (s.b[0] - s.a[0]) * d[0] + (s.b[1] - s.a[1]) * d[1] + (s.b[2] - s.a[2]) * d[2];
  const ccd_real_t* end = along > CCD_ZERO ? s.b : s.a;
  ccd_real_t body[3] = {CCD_ZERO, CCD_ZERO, CCD_ZERO};
  switch (s.shape) {
    case BodyConfig::Shape::kSphere: {
      const ccd_real_t len = CCD_SQRT(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (len > CCD_ZERO) {
        for (int k = 0; k < 3; ++k) body[k] = d[k] * (s.radius / len);
      }
      break;
    }
    case BodyConfig::Shape::kBox:
      for (int k = 0; k < 3; ++k) body[k] = sign_of(d[k]) * s.half[k];
      break;
    case BodyConfig::Shape::kCylinder: {
      const ccd_real_t len = CCD_SQRT(d[0] * d[0] + d[1] * d[1]);
      if (len > CCD_ZERO) {
        body[0] = d[0] * (s.radius / len);
        body[1] = d[1] * (s.radius / len);
      }
      body[2] = sign_of(d[2]) * s.half[2];
      break;
    }
  }
  for (int k = 0; k < 3; ++k) out->v[k] = end[k] + body[k];
}

void cube_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const VoxelCube& c = *static_cast<const VoxelCube*>(obj);
  for (int k = 0; k < 3; ++k) out->v[k] = c.centre[k] + sign_of(dir->v[k]) * c.half;
}

// First GJK direction: from the cube towards the segment's midpoint (any non-zero one works).
void first_dir(const void* o1, const void* o2, ccd_vec3_t* dir) {
  const SweptBody& s = *static_cast<const SweptBody*>(o1);
  const VoxelCube& c = *static_cast<const VoxelCube*>(o2);
  ccd_real_t len2 = CCD_ZERO;
  for (int k = 0; k < 3; ++k) {
    dir->v[k] = (s.a[k] + s.b[k]) * CCD_REAL(0.5) - c.centre[k];
    len2 += dir->v[k] * dir->v[k];
  }
  if (!(len2 > CCD_ZERO)) {
    dir->v[0] = CCD_ONE;
    dir->v[1] = CCD_ZERO;
    dir->v[2] = CCD_ZERO;
  }
}

// ---- exact tests of the swept body against the voxel cube, in the voxel's frame ----
// The cube is [-1/2, 1/2]^3 and the body is swept along a + t (b - a), t in [0, 1]. They meet iff
// the segment meets cube + body (the body is symmetric): for the cylinder that is (square +
// disk) x slab, for the box a larger box. A verdict is only settled with a clearance of kBand
// (voxel units) either way, far above the rounding of these few operations and of GJK; the
// cases in between go to GJK as before, so no verdict changes.
enum class Exact { kMiss, kHit, kUnsure };
constexpr ccd_real_t kHalf = CCD_REAL(0.5);
constexpr ccd_real_t kBand = CCD_REAL(1e-4);

// Narrows [t0, t1] to the parameters where p0 + t*d lies in [lo, hi]; false when empty.
template <typename Real>
bool clip(Real p0, Real d, Real lo, Real hi, Real* t0, Real* t1) {
  if (d == Real(0)) return p0 >= lo && p0 <= hi && *t0 <= *t1;
  Real ta = (lo - p0) / d;
  Real tb = (hi - p0) / d;
  if (ta > tb) {
    const Real t = ta;
    ta = tb;
    tb = t;
  }
  if (ta > *t0) *t0 = ta;
  if (tb < *t1) *t1 = tb;
  return *t0 <= *t1;
}

// Narrows [*t0, *t1] to where |p0 + t d| <= h; false when that is empty.
bool clip_centred(ccd_real_t p0, ccd_real_t d, ccd_real_t h, ccd_real_t* t0, ccd_real_t* t1) {
  return clip(p0, d, -h, h, t0, t1);
}

// Squared distance from (x, y) to the square [-1/2, 1/2]^2.
ccd_real_t square_distance2(ccd_real_t x, ccd_real_t y) {
  const ccd_real_t dx = CCD_FABS(x) > kHalf ? CCD_FABS(x) - kHalf : CCD_ZERO;
  const ccd_real_t dy = CCD_FABS(y) > kHalf ? CCD_FABS(y) - kHalf : CCD_ZERO;
  return dx * dx + dy * dy;
}

// Squared distance from (cx, cy) to the 2-D segment p q.
ccd_real_t segment_distance2(ccd_real_t cx, ccd_real_t cy, const ccd_real_t p[2],
                             const ccd_real_t q[2]) {
  const ccd_real_t vx = q[0] - p[0], vy = q[1] - p[1];
  const ccd_real_t len2 = vx * vx + vy * vy;
  ccd_real_t t = CCD_ZERO;
  if (len2 > CCD_ZERO) {
    t = ((cx - p[0]) * vx + (cy - p[1]) * vy) / len2;
    t = t < CCD_ZERO ? CCD_ZERO : (t > CCD_ONE ? CCD_ONE : t);
  }
  const ccd_real_t ex = p[0] + t * vx - cx, ey = p[1] + t * vy - cy;
  return ex * ex + ey * ey;
}

// Squared distance in the xy plane between the square and the segment's part t in [u0, u1]:
// zero if they cross, else attained at an end of the segment or at a corner of the square.
ccd_real_t square_segment_distance2(const ccd_real_t a[3], const ccd_real_t d[3], ccd_real_t u0,
                                    ccd_real_t u1) {
  ccd_real_t c0 = u0, c1 = u1;
  if (clip_centred(a[0], d[0], kHalf, &c0, &c1) && clip_centred(a[1], d[1], kHalf, &c0, &c1)) {
    return CCD_ZERO;
  }
  const ccd_real_t p[2] = {a[0] + u0 * d[0], a[1] + u0 * d[1]};
  const ccd_real_t q[2] = {a[0] + u1 * d[0], a[1] + u1 * d[1]};
  ccd_real_t best = square_distance2(p[0], p[1]);
  const ccd_real_t at_q = square_distance2(q[0], q[1]);
  if (at_q < best) best = at_q;
  for (int corner = 0; corner < 4; ++corner) {
    const ccd_real_t cx = (corner & 1) != 0 ? kHalf : -kHalf;
    const ccd_real_t cy = (corner & 2) != 0 ? kHalf : -kHalf;
    const ccd_real_t e = segment_distance2(cx, cy, p, q);
    if (e < best) best = e;
  }
  return best;
}

Exact cylinder_exact(const SweptBody& s) {
  const ccd_real_t d[3] = {s.b[0] - s.a[0], s.b[1] - s.a[1], s.b[2] - s.a[2]};
  const ccd_real_t slab = kHalf + s.half[2];
  ccd_real_t o0 = CCD_ZERO, o1 = CCD_ONE;
  if (!clip_centred(s.a[2], d[2], slab + kBand, &o0, &o1)) return Exact::kMiss;
  const ccd_real_t outer = s.radius + kBand;
  if (square_segment_distance2(s.a, d, o0, o1) > outer * outer) return Exact::kMiss;
  ccd_real_t i0 = CCD_ZERO, i1 = CCD_ONE;
  const ccd_real_t inner = s.radius - kBand;
  if (inner > CCD_ZERO && clip_centred(s.a[2], d[2], slab - kBand, &i0, &i1) &&
      square_segment_distance2(s.a, d, i0, i1) < inner * inner) {
    return Exact::kHit;
  }
  return Exact::kUnsure;
}

Exact box_exact(const SweptBody& s) {
  ccd_real_t o0 = CCD_ZERO, o1 = CCD_ONE, i0 = CCD_ZERO, i1 = CCD_ONE;
  bool inner = true;
  for (int k = 0; k < 3; ++k) {
    const ccd_real_t d = s.b[k] - s.a[k];
    const ccd_real_t h = kHalf + s.half[k];
    if (!clip_centred(s.a[k], d, h + kBand, &o0, &o1)) return Exact::kMiss;
    inner = inner && clip_centred(s.a[k], d, h - kBand, &i0, &i1);
  }
  return inner ? Exact::kHit : Exact::kUnsure;
}

// Within keys_in_range() (checked before any voxel is enumerated).
std::int32_t floor_index(float v, float inv_res) { return floor_int(v * inv_res); }

bool keys_in_range(const Vec3f& lo, const Vec3f& hi, float inv_res) {
  const float lim = static_cast<float>(map::kMaxVoxelCoord);
  return std::fabs(lo.x * inv_res) < lim && std::fabs(lo.y * inv_res) < lim &&
         std::fabs(lo.z * inv_res) < lim && std::fabs(hi.x * inv_res) < lim &&
         std::fabs(hi.y * inv_res) < lim && std::fabs(hi.z * inv_res) < lim;
}

// The grid's voxel range [lo, lo + dim) over bounds grown by `reach`; false if not finite or
// beyond the key range.
bool column_extent(const Aabb& bounds, float reach, float res, std::int32_t lo[3],
                   std::int32_t dim[3]) {
  const float mins[3] = {bounds.min.x, bounds.min.y, bounds.min.z};
  const float maxs[3] = {bounds.max.x, bounds.max.y, bounds.max.z};
  for (int a = 0; a < 3; ++a) {
    const double l = std::floor(static_cast<double>(mins[a] - reach) / static_cast<double>(res));
    const double h = std::floor(static_cast<double>(maxs[a] + reach) / static_cast<double>(res));
    if (!(l >= -static_cast<double>(map::kMaxVoxelCoord)) ||
        !(h <= static_cast<double>(map::kMaxVoxelCoord)) || !(h >= l)) {
      return false;
    }
    lo[a] = static_cast<std::int32_t>(l);
    dim[a] = static_cast<std::int32_t>(h - l) + 1;
  }
  return true;
}

// MapCheckerConfig::margin_m, where negative: 1% of the voxel size.
float effective_margin(float margin_m, float res) {
  return margin_m >= 0.0f ? margin_m : 0.01f * res;
}

// The body's reach beyond the segment that edge_free() enumerates voxels within.
float enumeration_radius(const BodyConfig& body, float margin_m) {
  return body.bounding_radius_m() + margin_m;
}

}  // namespace

Status MapEdgeChecker::init(const MapCheckerConfig& config, const map::OccupancyQuery* map) {
  if (!config.body.valid() || !config.bounds.valid() || !is_finite(config.bounds.min) ||
      !is_finite(config.bounds.max) || !std::isfinite(config.margin_m) ||
      config.max_voxels_per_edge == 0) {
    return Status::kInvalidArgument;
  }
  const MapCheckerConfig old = config_;
  config_ = config;
  const Status s = set_map(map);
  if (s != Status::kOk) {
    config_ = old;
    return s;
  }
  CCD_INIT(&ccd_);
  ccd_.first_dir = first_dir;
  ccd_.support1 = swept_support;
  ccd_.support2 = cube_support;
  // Touching contacts are settled by the margin; 64 iterations are plenty for these shapes.
  ccd_.max_iterations = 64;
  stats_ = MapCheckerStats{};
  return Status::kOk;
}

Status MapEdgeChecker::set_map(const map::OccupancyQuery* map) {
  if (map == nullptr) return Status::kInvalidArgument;
  const float res = map->resolution_m();
  if (!(res > 0.0f) || !std::isfinite(res)) return Status::kInvalidArgument;
  map_ = map;
  blocks_ = nullptr;
  columns_ready_ = false;
  res_m_ = res;
  margin_m_ = effective_margin(config_.margin_m, res);
  enum_radius_m_ = enumeration_radius(config_.body, margin_m_);
  skip_dist_m_ = enum_radius_m_ + 0.5f * std::sqrt(3.0f) * res;
  sure_dist_m_ = config_.body.inscribed_radius_m();
  return Status::kOk;
}

const map::Voxel* MapEdgeChecker::block_at(std::int32_t bx, std::int32_t by, std::int32_t bz) {
  const std::uint32_t h =
      (static_cast<std::uint32_t>(bx) * 73856093u ^ static_cast<std::uint32_t>(by) * 19349663u ^
       static_cast<std::uint32_t>(bz) * 83492791u) &
      (kBlockCacheSize - 1u);
  BlockCacheEntry& e = block_cache_[h];
  if (e.generation != generation_ || e.x != bx || e.y != by || e.z != bz) {
    e.generation = generation_;
    e.x = bx;
    e.y = by;
    e.z = bz;
    e.voxels = blocks_->block(map::VoxelKey{bx, by, bz});
    ++stats_.block_lookups;
  }
  return e.voxels;
}

std::size_t MapEdgeChecker::column_words(const Aabb& bounds, const BodyConfig& body, float margin_m,
                                         float resolution_m) {
  if (!(resolution_m > 0.0f) || !bounds.valid()) return 0;
  std::int32_t lo[3], dim[3];
  if (!column_extent(
          bounds, enumeration_radius(body, effective_margin(margin_m, resolution_m)) + resolution_m,
          resolution_m, lo, dim) ||
      dim[2] > 64) {
    return 0;
  }
  return static_cast<std::size_t>(dim[0]) * static_cast<std::size_t>(dim[1]);
}

void MapEdgeChecker::set_column_memory(std::uint64_t* words, std::size_t count) {
  columns_ = count == 0 ? nullptr : words;
  column_capacity_ = words == nullptr ? 0 : count;
  columns_ready_ = false;
}

void MapEdgeChecker::hold_map() {
  columns_ready_ = false;
  if (columns_ == nullptr || map_ == nullptr) return;
  // One voxel more than the enumeration reaches, so rounding at the edge never leaves it.
  if (!column_extent(config_.bounds, enum_radius_m_ + res_m_, res_m_, column_lo_, column_dim_) ||
      column_dim_[2] > 64 ||
      static_cast<std::uint64_t>(column_dim_[0]) * static_cast<std::uint64_t>(column_dim_[1]) >
          column_capacity_) {
    return;
  }
  const std::int32_t* lo = column_lo_;
  const std::int32_t hi[3] = {lo[0] + column_dim_[0] - 1, lo[1] + column_dim_[1] - 1,
                              lo[2] + column_dim_[2] - 1};
  const std::size_t row = static_cast<std::size_t>(column_dim_[0]);
  for (std::int32_t iy = lo[1]; iy <= hi[1]; ++iy) {
    for (std::int32_t ix = lo[0]; ix <= hi[0]; ++ix) {
      columns_[static_cast<std::size_t>(ix - lo[0]) + static_cast<std::size_t>(iy - lo[1]) * row] =
          0;
    }
  }
  if (++generation_ == 0) {  // a fresh block cache for the fill
    for (BlockCacheEntry& e : block_cache_) e.generation = 0;
    generation_ = 1;
  }
  // Block by block (one look-up each with a block source), then its voxels in the grid.
  for (std::int32_t bz = lo[2] >> 3; bz <= hi[2] >> 3; ++bz) {
    for (std::int32_t by = lo[1] >> 3; by <= hi[1] >> 3; ++by) {
      for (std::int32_t bx = lo[0] >> 3; bx <= hi[0] >> 3; ++bx) {
        const map::Voxel* voxels = blocks_ != nullptr ? block_at(bx, by, bz) : nullptr;
        const std::int32_t z0 = bz * 8 > lo[2] ? bz * 8 : lo[2];
        const std::int32_t z1 = bz * 8 + 7 < hi[2] ? bz * 8 + 7 : hi[2];
        for (std::int32_t iy = by * 8 > lo[1] ? by * 8 : lo[1]; iy <= by * 8 + 7 && iy <= hi[1];
             ++iy) {
          for (std::int32_t ix = bx * 8 > lo[0] ? bx * 8 : lo[0]; ix <= bx * 8 + 7 && ix <= hi[0];
               ++ix) {
            std::uint64_t word = 0;
            for (std::int32_t iz = z0; iz <= z1; ++iz) {
              const map::VoxelState state =
                  blocks_ == nullptr ? map_->state(map::VoxelKey{ix, iy, iz})
                  : voxels == nullptr
                      ? map::VoxelState::kUnknown
                      : map::state_of(voxels[(ix & 7) | ((iy & 7) << 3) | ((iz & 7) << 6)]);
              if (blocked(state))
                word |= std::uint64_t{1} << static_cast<std::uint32_t>(iz - lo[2]);
            }
            columns_[static_cast<std::size_t>(ix - lo[0]) +
                     static_cast<std::size_t>(iy - lo[1]) * row] |= word;
          }
        }
      }
    }
  }
  columns_ready_ = true;
}

const std::uint64_t* MapEdgeChecker::column_at(std::int32_t ix, std::int32_t iy) const {
  const std::int32_t x = ix - column_lo_[0];
  const std::int32_t y = iy - column_lo_[1];
  if (x < 0 || y < 0 || x >= column_dim_[0] || y >= column_dim_[1]) return nullptr;
  return columns_ + static_cast<std::size_t>(x) +
         static_cast<std::size_t>(y) * static_cast<std::size_t>(column_dim_[0]);
}

bool MapEdgeChecker::blocked_at(const map::VoxelKey& key) {
  if (columns_ready_) {
    const std::uint64_t* column = column_at(key.x, key.y);
    const std::int32_t z = key.z - column_lo_[2];
    if (column != nullptr && z >= 0 && z < column_dim_[2]) {
      return ((*column >> static_cast<std::uint32_t>(z)) & 1u) != 0;
    }
  }
  return blocked(state_at(key));
}

map::VoxelState MapEdgeChecker::state_at(const map::VoxelKey& key) {
  if (blocks_ == nullptr) return map_->state(key);
  const map::Voxel* voxels = block_at(key.x >> 3, key.y >> 3, key.z >> 3);
  if (voxels == nullptr) return map::VoxelState::kUnknown;
  return map::state_of(voxels[(key.x & 7) | ((key.y & 7) << 3) | ((key.z & 7) << 6)]);
}

bool MapEdgeChecker::voxel_hits(const Vec3f& a, const Vec3f& b, const map::VoxelKey& key) {
  const Vec3f centre{(static_cast<float>(key.x) + 0.5f) * res_m_,
                     (static_cast<float>(key.y) + 0.5f) * res_m_,
                     (static_cast<float>(key.z) + 0.5f) * res_m_};
  const float d2 = squared_distance_to_segment(centre, a, b);
  if (d2 > skip_dist_m_ * skip_dist_m_) return false;
  if (d2 < sure_dist_m_ * sure_dist_m_) {
    ++stats_.voxels_sure_hit;
    return true;
  }
  // GJK runs in the voxel's own frame, scaled to voxel units (the voxel is the unit cube at the
  // origin): same geometry, but no large absolute coordinates, and cross products of order one,
  // far above libccd's zero tests (FLT_EPSILON in the single-precision build, which at metre
  // scale and 0.1 m voxels would report "no intersection" for some real overlaps).
  const ccd_real_t k = static_cast<ccd_real_t>(1.0f / res_m_);
  SweptBody body{};
  body.a[0] = static_cast<ccd_real_t>(a.x - centre.x) * k;
  body.a[1] = static_cast<ccd_real_t>(a.y - centre.y) * k;
  body.a[2] = static_cast<ccd_real_t>(a.z - centre.z) * k;
  body.b[0] = static_cast<ccd_real_t>(b.x - centre.x) * k;
  body.b[1] = static_cast<ccd_real_t>(b.y - centre.y) * k;
  body.b[2] = static_cast<ccd_real_t>(b.z - centre.z) * k;
  body.shape = config_.body.shape;
  const ccd_real_t m = static_cast<ccd_real_t>(margin_m_);
  body.radius = (static_cast<ccd_real_t>(config_.body.radius_m) + m) * k;
  if (config_.body.shape == BodyConfig::Shape::kBox) {
    body.half[0] = (static_cast<ccd_real_t>(config_.body.half_extents_m.x) + m) * k;
    body.half[1] = (static_cast<ccd_real_t>(config_.body.half_extents_m.y) + m) * k;
    body.half[2] = (static_cast<ccd_real_t>(config_.body.half_extents_m.z) + m) * k;
  } else {
    body.half[2] = (static_cast<ccd_real_t>(config_.body.half_height_m) + m) * k;
  }
  const Exact exact = config_.body.shape == BodyConfig::Shape::kCylinder ? cylinder_exact(body)
                      : config_.body.shape == BodyConfig::Shape::kBox    ? box_exact(body)
                                                                         : Exact::kUnsure;
  if (exact != Exact::kUnsure) {
    ++stats_.voxels_exact;
    return exact == Exact::kHit;
  }
  VoxelCube cube{};
  cube.half = static_cast<ccd_real_t>(0.5);
  ++stats_.gjk_calls;
  return ccdGJKIntersect(&body, &cube, &ccd_) != 0;
}

bool MapEdgeChecker::edge_free(const Vec3f& a, const Vec3f& b) {
  ++stats_.edges_checked;
  if (++generation_ == 0) {  // wrapped: forget every entry explicitly
    for (BlockCacheEntry& e : block_cache_) e.generation = 0;
    generation_ = 1;
  }
  if (map_ == nullptr || !is_finite(a) || !is_finite(b) || !config_.bounds.contains(a) ||
      !config_.bounds.contains(b)) {
    ++stats_.edges_out_of_bounds;
    ++stats_.edges_blocked;
    return false;
  }
  const float r = enum_radius_m_;
  const float inv_res = 1.0f / res_m_;
  const Vec3f lo{(a.x < b.x ? a.x : b.x) - r, (a.y < b.y ? a.y : b.y) - r,
                 (a.z < b.z ? a.z : b.z) - r};
  const Vec3f hi{(a.x > b.x ? a.x : b.x) + r, (a.y > b.y ? a.y : b.y) + r,
                 (a.z > b.z ? a.z : b.z) + r};
  if (!keys_in_range(lo, hi, inv_res)) {
    ++stats_.edges_out_of_bounds;
    ++stats_.edges_blocked;
    return false;
  }
  const Vec3f d = b - a;
  std::uint32_t visited = 0;
  // Most blocked edges cross a blocked voxel with the segment itself: walk it first (half-voxel
  // samples; the verdict per voxel is the same exact test as below, so only the order changes).
  {
    const float len = std::sqrt(squared_norm(d));
    const std::uint32_t samples = static_cast<std::uint32_t>(2.0f * len * inv_res) + 2u;
    map::VoxelKey last{floor_index(a.x, inv_res) + 1, 0, 0};
    for (std::uint32_t i = 0; i <= samples; ++i) {
      const float t = static_cast<float>(i) / static_cast<float>(samples);
      const map::VoxelKey key{floor_index(a.x + d.x * t, inv_res),
                              floor_index(a.y + d.y * t, inv_res),
                              floor_index(a.z + d.z * t, inv_res)};
      if (key == last) continue;
      last = key;
      ++stats_.voxels_visited;
      if (blocked_at(key) && voxel_hits(a, b, key)) {
        ++stats_.edges_blocked;
        return false;
      }
    }
  }
  // Nested slab clipping: for each x column of voxels, the part of the segment within r of that
  // column bounds the y range; within each (x, y) column, it bounds the z range.
  const std::int32_t x_lo = floor_index(lo.x, inv_res);
  const std::int32_t x_hi = floor_index(hi.x, inv_res);
  for (std::int32_t ix = x_lo; ix <= x_hi; ++ix) {
    float tx0 = 0.0f, tx1 = 1.0f;
    const float vx = static_cast<float>(ix) * res_m_;
    if (!clip(a.x, d.x, vx - r, vx + res_m_ + r, &tx0, &tx1)) continue;
    const float ya = a.y + d.y * tx0, yb = a.y + d.y * tx1;
    const std::int32_t y_lo = floor_index((ya < yb ? ya : yb) - r, inv_res);
    const std::int32_t y_hi = floor_index((ya > yb ? ya : yb) + r, inv_res);
    for (std::int32_t iy = y_lo; iy <= y_hi; ++iy) {
      float t0 = tx0, t1 = tx1;
      const float vy = static_cast<float>(iy) * res_m_;
      if (!clip(a.y, d.y, vy - r, vy + res_m_ + r, &t0, &t1)) continue;
      const float za = a.z + d.z * t0, zb = a.z + d.z * t1;
      const std::int32_t z_lo = floor_index((za < zb ? za : zb) - r, inv_res);
      const std::int32_t z_hi = floor_index((za > zb ? za : zb) + r, inv_res);
      // With a block source, a column reads its block once per 8 voxels (same states).
      const map::Voxel* column_block = nullptr;
      const std::int32_t column_offset = (ix & 7) | ((iy & 7) << 3);
      const std::uint32_t column_voxels =
          z_hi >= z_lo ? static_cast<std::uint32_t>(z_hi - z_lo) + 1u : 0u;
      const std::uint64_t* column = columns_ready_ ? column_at(ix, iy) : nullptr;
      if (column != nullptr && column_voxels > 0 && z_lo >= column_lo_[2] &&
          z_hi < column_lo_[2] + column_dim_[2] &&
          column_voxels <= config_.max_voxels_per_edge - visited) {
        // The held column grid: the blocked voxels of the run, lowest first (same voxels, same
        // order and verdicts as reading them one by one).
        const std::uint32_t from = static_cast<std::uint32_t>(z_lo - column_lo_[2]);
        const std::uint64_t run =
            (column_voxels == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << column_voxels) - 1u)
            << from;
        for (std::uint64_t hits = *column & run; hits != 0; hits &= hits - 1u) {
          const std::int32_t iz = column_lo_[2] + static_cast<std::int32_t>(__builtin_ctzll(hits));
          if (voxel_hits(a, b, map::VoxelKey{ix, iy, iz})) {
            stats_.voxels_visited += visited + static_cast<std::uint32_t>(iz - z_lo) + 1u;
            ++stats_.edges_blocked;
            return false;
          }
        }
        visited += column_voxels;
        continue;
      }
      if (blocks_ != nullptr && column_voxels <= config_.max_voxels_per_edge - visited) {
        // The whole column is within the budget: block by block, with no per-voxel budget or
        // block test (same voxels, same order).
        for (std::int32_t iz = z_lo; iz <= z_hi;) {
          const std::int32_t run_end = (iz | 7) < z_hi ? (iz | 7) : z_hi;
          const map::Voxel* voxels = block_at(ix >> 3, iy >> 3, iz >> 3);
          if (voxels == nullptr && config_.unknown_traversable) {
            iz = run_end + 1;
            continue;
          }
          for (; iz <= run_end; ++iz) {
            const bool hit_candidate =
                voxels == nullptr ||
                blocked(map::state_of(voxels[column_offset | ((iz & 7) << 6)]));
            if (hit_candidate && voxel_hits(a, b, map::VoxelKey{ix, iy, iz})) {
              stats_.voxels_visited += visited + static_cast<std::uint32_t>(iz - z_lo) + 1u;
              ++stats_.edges_blocked;
              return false;
            }
          }
        }
        visited += column_voxels;
        continue;
      }
      for (std::int32_t iz = z_lo; iz <= z_hi; ++iz) {
        if (++visited > config_.max_voxels_per_edge) {
          stats_.voxels_visited += visited - 1;
          ++stats_.edges_too_big;
          ++stats_.edges_blocked;
          return false;
        }
        const map::VoxelKey key{ix, iy, iz};
        map::VoxelState state;
        if (blocks_ != nullptr) {
          if (iz == z_lo || (iz & 7) == 0) {
            column_block = block_at(ix >> 3, iy >> 3, iz >> 3);
          }
          state = column_block == nullptr
                      ? map::VoxelState::kUnknown
                      : map::state_of(column_block[column_offset | ((iz & 7) << 6)]);
        } else {
          state = map_->state(key);
        }
        if (!blocked(state)) continue;
        if (voxel_hits(a, b, key)) {
          stats_.voxels_visited += visited;
          ++stats_.edges_blocked;
          return false;
        }
      }
    }
  }
  stats_.voxels_visited += visited;
  return true;
}

}  // namespace revisit::plan
