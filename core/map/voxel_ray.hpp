#pragma once
#include <cstdint>

namespace revisit::map {

// Exact voxel traversal (Amanatides & Woo) of the segment a -> b given in voxel units
// (coordinate / resolution), voxel k = [k, k+1). Starts in floor(a), ends in floor(b), and visits
// a face-connected path of exactly remaining() + 1 voxels: every voxel whose interior the segment
// crosses, in order; at exact edge/corner crossings one of the voxels touching the edge is added
// (steps are per axis). Steps in an axis stop once its end coordinate is reached, so rounding
// can never overshoot the end voxel. The caller keeps both endpoints within +-2^20 voxels.
class VoxelRay {
 public:
  VoxelRay(const double a[3], const double b[3]) {
    const std::int32_t ka[3] = {floor_i(a[0]), floor_i(a[1]), floor_i(a[2])};
    const std::int32_t kb[3] = {floor_i(b[0]), floor_i(b[1]), floor_i(b[2])};
    init(a, b, ka, kb);
  }
  // Same, with ka = floor(a) and kb = floor(b) already known.
  VoxelRay(const double a[3], const double b[3], const std::int32_t ka[3],
           const std::int32_t kb[3]) {
    init(a, b, ka, kb);
  }

  // floor() for |x| < 2^31 (without a libm call on targets lacking a rounding instruction).
  static std::int32_t floor_i(double x) {
    const std::int32_t i = static_cast<std::int32_t>(x);
    return static_cast<double>(i) > x ? i - 1 : i;
  }

  // Steps still to take until key() is floor(b).
  std::uint32_t remaining() const { return remaining_; }
  const std::int32_t* key() const { return key_; }
  std::int32_t step_of(int axis) const { return step_[axis]; }
  // Steps left on one axis, the parameter of its next crossing (kNever once exhausted) and the
  // parameter distance between its crossings: for specialised loops that must step identically.
  std::uint32_t left(int axis) const { return left_[axis]; }
  double t_max(int axis) const { return t_max_[axis]; }
  double t_delta(int axis) const { return t_delta_[axis]; }
  static constexpr double kNever = 1e300;

  // Segment parameter (0..1) at which the current voxel was entered.
  double t_entry() const { return t_entry_; }

  // Moves into the next voxel and returns the axis crossed. Precondition: remaining() > 0.
  int step() {
    int axis =
        t_max_[0] < t_max_[1] ? (t_max_[0] < t_max_[2] ? 0 : 2) : (t_max_[1] < t_max_[2] ? 1 : 2);
    // An exhausted axis has t_max_ kNever, so a live axis (finite t_max_) always wins.
    t_entry_ = t_max_[axis];
    key_[axis] += step_[axis];
    --remaining_;
    if (--left_[axis] == 0) {
      t_max_[axis] = kNever;
    } else {
      t_max_[axis] += t_delta_[axis];
    }
    return axis;
  }

 private:
  void init(const double a[3], const double b[3], const std::int32_t ka[3],
            const std::int32_t kb[3]) {
    remaining_ = 0;
    for (int i = 0; i < 3; ++i) {
      key_[i] = ka[i];
      const std::int32_t end = kb[i];
      const double d = b[i] - a[i];
      if (end > key_[i]) {
        step_[i] = 1;
        left_[i] = static_cast<std::uint32_t>(end - key_[i]);
        t_delta_[i] = 1.0 / d;
        t_max_[i] = (static_cast<double>(key_[i]) + 1.0 - a[i]) / d;
      } else if (end < key_[i]) {
        step_[i] = -1;
        left_[i] = static_cast<std::uint32_t>(key_[i] - end);
        t_delta_[i] = -1.0 / d;
        t_max_[i] = (a[i] - static_cast<double>(key_[i])) / -d;
      } else {
        step_[i] = d < 0.0 ? -1 : 1;
        left_[i] = 0;
        t_delta_[i] = 0.0;
        t_max_[i] = kNever;
      }
      remaining_ += left_[i];
    }
  }

  std::int32_t key_[3];
  std::int32_t step_[3];
  std::uint32_t left_[3];
  double t_max_[3];
  double t_delta_[3];
  double t_entry_ = 0.0;
  std::uint32_t remaining_;
};

}  // namespace revisit::map
