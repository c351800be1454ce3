#include "core/plan/rrt_star.hpp"

#include <algorithm>
#include <cmath>

namespace revisit::plan {
namespace {

bool positive_finite(float v) { return v > 0.0f && std::isfinite(v); }

Aabb intersect(const Aabb& a, const Aabb& b) {
  return {{std::max(a.min.x, b.min.x), std::max(a.min.y, b.min.y), std::max(a.min.z, b.min.z)},
          {std::min(a.max.x, b.max.x), std::min(a.max.y, b.max.y), std::min(a.max.z, b.max.z)}};
}

Vec3f clamp_into(const Vec3f& p, const Aabb& box) {
  return {std::min(std::max(p.x, box.min.x), box.max.x),
          std::min(std::max(p.y, box.min.y), box.max.y),
          std::min(std::max(p.z, box.min.z), box.max.z)};
}

constexpr std::size_t kPad = 16;

float grid_cell_m(const PlannerConfig& c) {
  return c.connection_radius_m / static_cast<float>(c.grid_cells_per_radius);
}

// Grid cell coordinates of every point in the bounds (and a margin of rings) fit in int16.
bool bounds_fit_grid(const PlannerConfig& c) {
  if (!(c.connection_radius_m > 0.0f) || c.grid_cells_per_radius == 0) return false;
  const float limit = (NodeGrid::kMaxCellCoord - 1000.0f) * grid_cell_m(c);
  const Vec3f& a = c.bounds.min;
  const Vec3f& b = c.bounds.max;
  return std::fabs(a.x) < limit && std::fabs(a.y) < limit && std::fabs(a.z) < limit &&
         std::fabs(b.x) < limit && std::fabs(b.y) < limit && std::fabs(b.z) < limit;
}  // alignment slack per array taken from the arena

}  // namespace

bool RrtStar::config_valid(const PlannerConfig& c) {
  const bool buckets_ok = c.grid_buckets > 0 && c.grid_buckets <= (1u << 20) &&
                          (c.grid_buckets & (c.grid_buckets - 1)) == 0;
  return c.capacity >= 2 && c.capacity <= kMaxNodes && c.bounds.valid() &&
         is_finite(c.bounds.min) && is_finite(c.bounds.max) &&
         positive_finite(c.sampling_half_extents_m.x) &&
         positive_finite(c.sampling_half_extents_m.y) &&
         positive_finite(c.sampling_half_extents_m.z) && positive_finite(c.sampling_radius_m) &&
         positive_finite(c.extension_range_m) && positive_finite(c.connection_radius_m) &&
         c.max_neighbours >= 1 && c.max_neighbours < kMaxNodes && buckets_ok &&
         c.min_rewire_gain_m >= 0.0f && std::isfinite(c.min_rewire_gain_m) &&
         c.min_step_m >= 0.0f && c.min_step_m < c.extension_range_m &&
         c.grid_cells_per_radius >= 1 && c.grid_cells_per_radius <= 8 && bounds_fit_grid(c);
}

std::size_t RrtStar::required_bytes(const PlannerConfig& c) {
  const std::size_t n = static_cast<std::size_t>(c.max_neighbours) + 1;
  return NodeTree::required_bytes(c.capacity) +
         NodeGrid::required_bytes(c.capacity, c.grid_buckets, grid_cell_m(c), c.bounds) +
         n * (sizeof(NodeIndex) + 2 * sizeof(float) + sizeof(std::uint8_t) +
              sizeof(std::uint16_t)) +
         5 * kPad;
}

Status RrtStar::init(const PlannerConfig& config, MemoryArena& arena, EdgeChecker* checker) {
  if (!config_valid(config) || checker == nullptr) return Status::kInvalidArgument;
  if (arena.remaining() < required_bytes(config)) return Status::kCapacity;
  config_ = config;
  checker_ = checker;
  Status s = tree_.init(config.capacity, arena);
  if (s != Status::kOk) return s;
  s = grid_.init(config.grid_buckets, grid_cell_m(config), config.bounds, tree_, arena);
  if (s != Status::kOk) return s;
  grid_.set_wide_scans(config.grid_wide_scans);
  const std::uint32_t n = config.max_neighbours + 1;
  nb_ = arena.take_array<NodeIndex>(n);
  nb_cost_ = arena.take_array<float>(n);
  nb_dist_ = arena.take_array<float>(n);
  nb_state_ = arena.take_array<std::uint8_t>(n);
  order_ = arena.take_array<std::uint16_t>(n);
  if (nb_ == nullptr || nb_cost_ == nullptr || nb_dist_ == nullptr || nb_state_ == nullptr ||
      order_ == nullptr) {
    return Status::kCapacity;
  }
  protected_ = kNoNode;
  stats_ = PlannerStats{};
  return Status::kOk;
}

Status RrtStar::reset(const Vec3f& root_position, float yaw_rad) {
  if (!tree_.initialised()) return Status::kNotInitialised;
  if (!is_finite(root_position)) return Status::kInvalidArgument;
  if (!config_.bounds.contains(root_position)) return Status::kOutOfBounds;
  const Status s = tree_.reset(root_position, yaw_rad);
  if (s != Status::kOk) return s;
  grid_.clear();
  grid_.insert(tree_.root());
  protected_ = kNoNode;
  goal_active_ = false;
  return Status::kOk;
}

Status RrtStar::set_checker(EdgeChecker* checker) {
  if (checker == nullptr) return Status::kInvalidArgument;
  checker_ = checker;
  return Status::kOk;
}

bool RrtStar::edge_free(const Vec3f& a, const Vec3f& b) {
  ++stats_.edges_checked;
  return checker_->edge_free(a, b);
}

Aabb RrtStar::root_sampling_box() const {
  const Vec3f c = tree_.node(tree_.root()).position;
  const Vec3f h =
      config_.sampling_shape == PlannerConfig::SamplingShape::kBox
          ? config_.sampling_half_extents_m
          : Vec3f{config_.sampling_radius_m, config_.sampling_radius_m, config_.sampling_radius_m};
  return intersect({c - h, c + h}, config_.bounds);
}

Vec3f RrtStar::sample(const Aabb& box, Rng& rng) const {
  auto draw = [&]() {
    const float x = rng.uniform(box.min.x, box.max.x);
    const float y = rng.uniform(box.min.y, box.max.y);
    const float z = rng.uniform(box.min.z, box.max.z);
    return Vec3f{x, y, z};
  };
  Vec3f p = draw();
  if (config_.sampling_shape == PlannerConfig::SamplingShape::kSphere) {
    const Vec3f c = tree_.node(tree_.root()).position;
    const float r2 = config_.sampling_radius_m * config_.sampling_radius_m;
    for (std::uint32_t k = 1; k < config_.sphere_sample_attempts && squared_norm(p - c) > r2; ++k) {
      p = draw();
    }
  }
  return p;
}

Status RrtStar::iterate(Rng& rng, NodeIndex* added) {
  if (!tree_.initialised() || tree_.root() == kNoNode) return Status::kNotInitialised;
  return iterate_in(root_sampling_box(), nullptr, 0.0f, rng, added);
}

Status RrtStar::grow(Rng& rng, std::uint32_t iterations) {
  for (std::uint32_t i = 0; i < iterations; ++i) {
    const Status s = iterate(rng);
    if (s != Status::kOk) return s;
  }
  return Status::kOk;
}

Status RrtStar::grow_to(Rng& rng, std::uint32_t target_nodes, std::uint32_t max_iterations) {
  for (std::uint32_t i = 0; i < max_iterations && tree_.size() < target_nodes; ++i) {
    const Status s = iterate(rng);
    if (s != Status::kOk) return s;
  }
  return Status::kOk;
}

bool RrtStar::prune_leaf(Rng& rng, NodeIndex keep) {
  const std::uint32_t slots = tree_.slot_count();
  const std::uint32_t start = rng.below(slots);
  for (std::uint32_t k = 0; k < slots; ++k) {
    const NodeIndex i = static_cast<NodeIndex>((start + k) % slots);
    if (!tree_.live(i) || i == tree_.root() || i == keep || i == protected_ ||
        tree_.node(i).first_child != kNoNode) {
      continue;
    }
    grid_.remove(i);
    tree_.remove_leaf(i);
    return true;
  }
  return false;
}

Status RrtStar::iterate_in(const Aabb& box, const Vec3f* goal, float goal_bias, Rng& rng,
                           NodeIndex* added) {
  ++stats_.iterations;
  if (added != nullptr) *added = kNoNode;
  const bool to_goal = goal != nullptr && rng.uniform01() < goal_bias;
  const Vec3f s = to_goal ? *goal : sample(box, rng);

  // Neighbours of the sample first: when some node lies within the connection radius of it,
  // the nearest node is among them (the exact nearest, same tie rule as NodeGrid::nearest),
  // and when the sample is not steered they are also the neighbours of the added node, so
  // one radius query usually does the work of a nearest and a radius query.
  const float radius = config_.connection_radius_m;
  bool truncated = false;
  NodeIndex nearest = kNoNode;
  std::uint32_t n =
      grid_.within(s, radius, nb_, nb_dist_, config_.max_neighbours, &truncated, &nearest);

  // Steer from the nearest node.
  const Vec3f from = tree_.node(nearest).position;
  const Vec3f dir = s - from;
  const float d = norm(dir);
  if (d < config_.min_step_m) {
    ++stats_.samples_too_close;
    return Status::kOk;
  }
  const float range = config_.extension_range_m;
  const Vec3f x = clamp_into(d > range ? from + dir * (range / d) : s, config_.bounds);
  if (!edge_free(from, x)) {
    ++stats_.steer_blocked;
    return Status::kOk;
  }

  // Neighbours within the radius (those of the sample if it was not moved); the nearest is
  // always a candidate (its edge is known free).
  if (!(x == s)) {
    // A node within the radius of x lies within radius + |x - s| of s (triangle inequality;
    // the bound is widened by 1e-5 relative, far more than the rounding of the float
    // distances). When the grid's scan of s saw no node but the nearest that close, x has
    // no other neighbour: the query at x would give the nearest or nothing, and the nearest
    // is added below either way, with the same distance.
    const float reach = radius + norm(x - s);
    if (!grid_.others_near(s, nearest, reach * reach * (1.0f + 1.0e-5f))) {
      n = 0;
      truncated = false;
    } else {
      n = grid_.within(x, radius, nb_, nb_dist_, config_.max_neighbours, &truncated);
    }
  }
  if (truncated) ++stats_.neighbours_truncated;
  // One pass: edge lengths, costs through each neighbour, states and the cheapest candidate
  // (cost, ties by index: a strict order over distinct nodes, so the pass order is irrelevant).
  auto cheaper = [this](std::uint32_t a, std::uint32_t b) {
    return nb_cost_[a] < nb_cost_[b] || (nb_cost_[a] == nb_cost_[b] && nb_[a] < nb_[b]);
  };
  bool has_nearest = false;
  std::uint32_t first_pick = 0;
  auto prepare = [&](std::uint32_t k) {
    const bool is_nearest = nb_[k] == nearest;
    has_nearest = has_nearest || is_nearest;
    nb_dist_[k] = std::sqrt(nb_dist_[k]);  // the same bits as distance(neighbour, x)
    nb_cost_[k] = tree_.node(nb_[k]).cost_m + nb_dist_[k];
    nb_state_[k] = is_nearest ? kValid : kUnchecked;
    if (k != 0 && cheaper(k, first_pick)) first_pick = k;
  };
  for (std::uint32_t k = 0; k < n; ++k) prepare(k);
  if (!has_nearest) {
    nb_[n] = nearest;
    nb_dist_[n] = squared_norm(from - x);
    prepare(n);
    ++n;
  }
  // Choose parent: the cheapest neighbour with a free edge, checked lazily in order of cost
  // (ties by index). Usually the first candidate is free, so a few rounds of selection beat a
  // sort; after kSelectRounds the rest is sorted. The nearest is valid, so this terminates.
  constexpr std::uint32_t kSelectRounds = 8;
  std::uint32_t parent_k = n;
  for (std::uint32_t round = 0; round < kSelectRounds && parent_k == n; ++round) {
    std::uint32_t pick = first_pick;
    if (round != 0) {
      pick = n;
      for (std::uint32_t k = 0; k < n; ++k) {
        if (nb_state_[k] != kBlocked && (pick == n || cheaper(k, pick))) pick = k;
      }
    }
    if (nb_state_[pick] == kValid || edge_free(tree_.node(nb_[pick]).position, x)) {
      nb_state_[pick] = kValid;
      parent_k = pick;
    } else {
      nb_state_[pick] = kBlocked;
    }
  }
  if (parent_k == n) {
    std::uint32_t m = 0;
    for (std::uint32_t k = 0; k < n; ++k) {
      if (nb_state_[k] != kBlocked) order_[m++] = static_cast<std::uint16_t>(k);
    }
    std::sort(order_, order_ + m, cheaper);
    for (std::uint32_t o = 0; o < m && parent_k == n; ++o) {
      const std::uint32_t k = order_[o];
      if (nb_state_[k] == kValid || edge_free(tree_.node(nb_[k]).position, x)) {
        nb_state_[k] = kValid;
        parent_k = k;
      } else {
        nb_state_[k] = kBlocked;
      }
    }
  }
  const NodeIndex parent = nb_[parent_k];

  if (tree_.full()) {
    if (!prune_leaf(rng, parent)) {
      ++stats_.capacity_failures;
      return Status::kCapacity;
    }
    ++stats_.leaves_pruned;
    for (std::uint32_t k = 0; k < n; ++k) {
      if (!tree_.live(nb_[k])) nb_state_[k] = kGone;
    }
  }
  const NodeIndex id = tree_.add_leaf(parent, x);
  grid_.insert(id);
  ++stats_.nodes_added;
  if (added != nullptr) *added = id;

  // Rewire: neighbours whose path gets shorter through the added node.
  const float cost_new = tree_.node(id).cost_m;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (k == parent_k || nb_state_[k] == kGone || nb_state_[k] == kBlocked) continue;
    const NodeIndex j = nb_[k];
    const float via = cost_new + nb_dist_[k];
    if (!(via < tree_.node(j).cost_m - config_.min_rewire_gain_m)) continue;
    if (nb_state_[k] == kUnchecked) {
      nb_state_[k] = edge_free(x, tree_.node(j).position) ? kValid : kBlocked;
      if (nb_state_[k] != kValid) continue;
    }
    // j cannot be an ancestor of the added node: an ancestor's cost is <= cost_new (float
    // addition of non-negative lengths is monotone), so it never passes the test above.
    tree_.reparent_acyclic(j, id);
    ++stats_.rewires;
  }
  return Status::kOk;
}

void RrtStar::rebuild_grid() {
  grid_.clear();
  for (std::uint32_t s = 0; s < tree_.slot_count(); ++s) {
    const NodeIndex i = static_cast<NodeIndex>(s);
    if (tree_.live(i)) grid_.insert(i);
  }
}

Status RrtStar::reroot(NodeIndex new_root, NodeIndex branch_end, NodeIndex* kept_end) {
  if (!tree_.initialised()) return Status::kNotInitialised;
  const Status s = tree_.keep_branch(new_root, branch_end);
  if (s != Status::kOk) return s;
  goal_active_ = false;
  NodeIndex last = tree_.root();
  for (NodeIndex c = tree_.node(last).first_child; c != kNoNode; c = tree_.node(c).first_child) {
    if (!edge_free(tree_.node(last).position, tree_.node(c).position)) {
      tree_.remove_subtree(c);
      ++stats_.reroot_cuts;
      break;
    }
    last = c;
  }
  rebuild_grid();
  protected_ = last;
  if (kept_end != nullptr) *kept_end = last;
  return Status::kOk;
}

NodeIndex RrtStar::best_node_near(const Vec3f& goal, float tolerance_m) const {
  NodeIndex best = kNoNode;
  const float tol2 = tolerance_m * tolerance_m;
  for (std::uint32_t s = 0; s < tree_.slot_count(); ++s) {
    const NodeIndex i = static_cast<NodeIndex>(s);
    if (!tree_.live(i) || squared_norm(tree_.node(i).position - goal) > tol2) continue;
    if (best == kNoNode || tree_.node(i).cost_m < tree_.node(best).cost_m) best = i;
  }
  return best;
}

Status RrtStar::begin_goal_search(const GoalQuery& q) {
  goal_active_ = false;
  if (!tree_.initialised() || tree_.root() == kNoNode) return Status::kNotInitialised;
  if (!is_finite(q.goal) || !positive_finite(q.tolerance_m) || !(q.goal_bias >= 0.0f) ||
      !(q.goal_bias <= 1.0f) || !(q.sampling_margin_m >= 0.0f) ||
      !std::isfinite(q.sampling_margin_m)) {
    return Status::kInvalidArgument;
  }
  if (!config_.bounds.contains(q.goal)) return Status::kOutOfBounds;
  const Vec3f r = tree_.node(tree_.root()).position;
  const Vec3f m{q.sampling_margin_m, q.sampling_margin_m, q.sampling_margin_m};
  const Aabb around{{std::min(r.x, q.goal.x), std::min(r.y, q.goal.y), std::min(r.z, q.goal.z)},
                    {std::max(r.x, q.goal.x), std::max(r.y, q.goal.y), std::max(r.z, q.goal.z)}};
  goal_box_ = intersect({around.min - m, around.max + m}, config_.bounds);
  goal_query_ = q;
  goal_best_ = best_node_near(q.goal, q.tolerance_m);
  if (goal_best_ != kNoNode) protected_ = goal_best_;
  goal_steps_ = 0;
  goal_active_ = true;
  return Status::kOk;
}

Status RrtStar::goal_search_step(Rng& rng, NodeIndex* added) {
  if (added != nullptr) *added = kNoNode;
  if (!goal_active_) return Status::kWrongState;
  const bool reached = goal_best_ != kNoNode && tree_.live(goal_best_);
  if (goal_steps_ >= goal_query_.max_iterations || (reached && goal_query_.stop_at_first)) {
    return Status::kNotFound;
  }
  ++goal_steps_;
  NodeIndex id = kNoNode;
  // Once the goal is reached, sampling it again would only add duplicates.
  const Status s =
      iterate_in(goal_box_, reached ? nullptr : &goal_query_.goal, goal_query_.goal_bias, rng, &id);
  if (added != nullptr) *added = id;
  if (s != Status::kOk) return s;
  const float tol2 = goal_query_.tolerance_m * goal_query_.tolerance_m;
  if (id != kNoNode && squared_norm(tree_.node(id).position - goal_query_.goal) <= tol2 &&
      (!reached || tree_.node(id).cost_m < tree_.node(goal_best_).cost_m)) {
    goal_best_ = id;
    protected_ = id;
  }
  return Status::kOk;
}

Status RrtStar::finish_goal_search(NodeIndex* reached) {
  if (reached != nullptr) *reached = kNoNode;
  if (!goal_active_) return Status::kWrongState;
  goal_active_ = false;
  const NodeIndex best = best_node_near(goal_query_.goal, goal_query_.tolerance_m);
  if (best == kNoNode) return Status::kNotFound;
  protected_ = best;
  if (reached != nullptr) *reached = best;
  return Status::kOk;
}

Status RrtStar::find_path(const GoalQuery& q, Rng& rng, NodeIndex* reached) {
  if (reached != nullptr) *reached = kNoNode;
  const Status s = begin_goal_search(q);
  if (s != Status::kOk) return s;
  while (goal_search_step(rng) == Status::kOk) {
  }
  return finish_goal_search(reached);
}

Status RrtStar::set_protected(NodeIndex node) {
  if (node != kNoNode && !tree_.live(node)) return Status::kInvalidArgument;
  protected_ = node;
  return Status::kOk;
}

Status RrtStar::set_gain(NodeIndex node, float gain) {
  if (!tree_.live(node)) return Status::kInvalidArgument;
  Node& n = tree_.node(node);
  n.gain = gain;
  n.flags = static_cast<std::uint8_t>(n.flags | Node::kGainCached);
  return Status::kOk;
}

Status RrtStar::set_score(NodeIndex node, float score) {
  if (!tree_.live(node)) return Status::kInvalidArgument;
  tree_.node(node).score = score;
  return Status::kOk;
}

Status RrtStar::set_yaw(NodeIndex node, float yaw_rad) {
  if (!tree_.live(node)) return Status::kInvalidArgument;
  tree_.node(node).yaw_rad = yaw_rad;
  return Status::kOk;
}

}  // namespace revisit::plan
