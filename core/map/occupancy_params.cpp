#include "core/map/occupancy_params.hpp"

#include <cmath>

namespace revisit::map {
namespace {

constexpr double kMaxAbsLogit = 7.9;  // int16 at scale 4096 holds +-8.0

double logit(float p) {
  const double q = static_cast<double>(p);
  return std::log(q / (1.0 - q));
}

// To the voxel's 1/256 grid, in 1/4096 units (the low four bits of a voxel's word hold other data).
std::int32_t quantise(double log_odds) {
  constexpr double kSteps = static_cast<double>(kLogOddsScale) / 16.0;
  return 16 * static_cast<std::int32_t>(std::lround(log_odds * kSteps));
}

bool open_interval(float v, float lo, float hi) { return v > lo && v < hi; }  // false for NaN

}  // namespace

Status to_fixed_log_odds(const OccupancyParams& p, FixedLogOdds& out) {
  if (!open_interval(p.prob_miss, 0.0f, 0.5f) || !(p.prob_hit > 0.5f) ||
      !open_interval(p.clamp_min, 0.0f, 0.5f) || !open_interval(p.clamp_max, 0.5f, 1.0f)) {
    return Status::kInvalidArgument;
  }
  const double lmin = logit(p.clamp_min);
  const double lmax = logit(p.clamp_max);
  if (lmin < -kMaxAbsLogit || lmax > kMaxAbsLogit) return Status::kInvalidArgument;
  FixedLogOdds f;
  f.min = quantise(lmin);
  f.max = quantise(lmax);
  // A certain hit (p >= 1) is infinite log-odds: the full clamp range reaches max from anywhere.
  // Steps beyond the clamp range act like the range itself.
  const std::int32_t range = f.max - f.min;
  const std::int32_t hit = p.prob_hit >= 1.0f ? range : quantise(logit(p.prob_hit));
  const std::int32_t miss = quantise(logit(p.prob_miss));
  f.hit = hit > range ? range : hit;
  f.miss = miss < -range ? -range : miss;
  if (f.hit <= 0 || f.miss >= 0) return Status::kInvalidArgument;
  out = f;
  return Status::kOk;
}

}  // namespace revisit::map
