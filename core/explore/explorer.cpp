#include "core/explore/explorer.hpp"

#include <algorithm>
#include <cmath>

namespace revisit::explore {
namespace {

// Holds the checker's map for a batch of edge checks on a map that does not change meanwhile.
struct HeldMap {
  explicit HeldMap(plan::EdgeChecker* checker) : checker_(checker) { checker_->hold_map(); }
  ~HeldMap() { checker_->release_map(); }
  HeldMap(const HeldMap&) = delete;
  HeldMap& operator=(const HeldMap&) = delete;
  plan::EdgeChecker* checker_;
};

constexpr std::size_t kPad = 16;

}  // namespace

std::size_t Explorer::required_bytes(const ExplorerConfig& c, float resolution_m) {
  const std::size_t gain = GainEvaluator::required_bytes(c.gain, resolution_m);
  if (gain == 0 || !plan::RrtStar::config_valid(c.planner)) return 0;
  const std::size_t revisit = c.revisit.enabled ? RevisitViewFinder::required_bytes(c.revisit) : 0;
  return plan::RrtStar::required_bytes(c.planner) + gain + revisit +
         2 * sizeof(plan::NodeIndex) * c.planner.capacity +
         sizeof(std::uint64_t) * c.planner.capacity + sizeof(plan::Vec3f) * c.blacklist_capacity +
         4 * kPad;
}

Status Explorer::init(const ExplorerConfig& config, float resolution_m, MemoryArena& arena,
                      plan::EdgeChecker* checker, const VoxelSource* map) {
  if (checker == nullptr || map == nullptr || config.nodes_per_replan < 2 ||
      config.nodes_per_replan > config.planner.capacity || !(config.lambda >= 0.0f) ||
      !std::isfinite(config.min_score) || !(config.blacklist_radius_m >= 0.0f) ||
      map->resolution_m() != resolution_m) {
    return Status::kInvalidArgument;
  }
  if (required_bytes(config, resolution_m) == 0) return Status::kInvalidArgument;
  if (arena.remaining() < required_bytes(config, resolution_m)) return Status::kCapacity;
  Status s = planner_.init(config.planner, arena, checker);
  if (s != Status::kOk) return s;
  s = gain_.init(config.gain, resolution_m, arena);
  if (s != Status::kOk) return s;
  if (config.revisit.enabled) {
    s = revisit_.init(config.revisit, config.gain, resolution_m, config.planner.bounds, arena);
    if (s != Status::kOk) return s;
  }
  order_ = arena.take_array<plan::NodeIndex>(config.planner.capacity);
  branch_ = arena.take_array<plan::NodeIndex>(config.planner.capacity);
  gain_order_ = arena.take_array<std::uint64_t>(config.planner.capacity);
  blacklist_ =
      arena.take_array<plan::Vec3f>(config.blacklist_capacity == 0 ? 1 : config.blacklist_capacity);
  if (order_ == nullptr || branch_ == nullptr || gain_order_ == nullptr || blacklist_ == nullptr) {
    return Status::kCapacity;
  }
  config_ = config;
  checker_ = checker;
  map_ = map;
  begin_session();
  stats_ = ExplorerStats{};
  return Status::kOk;
}

void Explorer::begin_session() {
  blacklist_count_ = 0;
  keep_branch_ = false;
  target_ = plan::kNoNode;
  best_ = plan::kNoNode;
}

void Explorer::arrived() { keep_branch_ = target_ != plan::kNoNode; }

void Explorer::abandon() {
  keep_branch_ = false;
  target_ = plan::kNoNode;
  best_ = plan::kNoNode;
}

Status Explorer::blacklist(const plan::Vec3f& p) {
  if (!plan::is_finite(p)) return Status::kInvalidArgument;
  if (blacklist_count_ >= config_.blacklist_capacity) {
    ++stats_.blacklist_full;
    return Status::kCapacity;
  }
  blacklist_[blacklist_count_++] = p;
  ++stats_.blacklisted;
  return Status::kOk;
}

bool Explorer::blacklisted(const plan::Vec3f& p) const {
  const float r2 = config_.blacklist_radius_m * config_.blacklist_radius_m;
  for (std::uint32_t i = 0; i < blacklist_count_; ++i) {
    if (plan::squared_norm(p - blacklist_[i]) <= r2) return true;
  }
  return false;
}

Status Explorer::replan(const plan::Vec3f& position, float yaw_rad, Rng& rng, ReplanResult* out) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = ReplanResult{};
  if (order_ == nullptr) return Status::kNotInitialised;
  ++stats_.replans;
  bool kept = false;
  if (keep_branch_ && planner_.tree().live(target_) && planner_.tree().live(best_) &&
      planner_.tree().is_ancestor(target_, best_)) {
    plan::NodeIndex kept_end = plan::kNoNode;
    if (planner_.reroot(target_, best_, &kept_end) == Status::kOk) {
      kept = true;
      ++stats_.rerooted;
    }
  }
  keep_branch_ = false;
  target_ = plan::kNoNode;
  best_ = plan::kNoNode;
  if (!kept) {
    const Status s = planner_.reset(position, yaw_rad);
    if (s != Status::kOk) return s;
    ++stats_.fresh_trees;
  }
  out->kept_nodes = kept ? planner_.tree().size() : 0u;
  {
    const HeldMap held(checker_);  // the map does not change during the replan
    planner_.grow_to(rng, config_.nodes_per_replan, config_.max_iterations_per_replan);
  }

  // Gains of every node on the current map (the kept branch too: the map changed under it).
  const plan::NodeTree& tree = planner_.tree();
  gain_.hold_map(*map_);  // the map does not change during the loop
  // Nodes in Z-order of their 1 m cells: consecutive views then read mostly the same map
  // blocks, which stay in cache (slot order is random in space). Gains do not depend on order.
  const std::uint32_t count = sort_nodes_by_cell(tree);
  for (std::uint32_t k = 0; k < count; ++k) {
    const plan::NodeIndex i = static_cast<plan::NodeIndex>(gain_order_[k] & 0xFFFFu);
    float g = 0.0f;
    float yaw = tree.node(i).yaw_rad;
    if (i != tree.root() && !blacklisted(tree.node(i).position)) {
      GainResult r;
      if (gain_.evaluate(*map_, tree.node(i).position, &r) == Status::kOk) {
        g = r.gain;
        yaw = r.yaw_rad;
      }
      ++out->gains_evaluated;
    }
    planner_.set_gain(i, g);
    planner_.set_yaw(i, yaw);
  }
  gain_.release_map();
  stats_.gains_evaluated += out->gains_evaluated;
  score_tree(out);
  out->nodes = tree.size();
  if (out->best == plan::kNoNode || !(out->best_score > config_.min_score)) {
    ++stats_.no_gain;
    out->best = plan::kNoNode;
    return Status::kNotFound;
  }
  const std::uint32_t n = planner_.branch(out->best, branch_, config_.planner.capacity);
  if (n < 2) return Status::kNotFound;
  out->target = branch_[1];
  out->target_position = tree.node(out->target).position;
  out->target_yaw_rad = tree.node(out->target).yaw_rad;
  out->best_gain = tree.node(out->best).gain;
  target_ = out->target;
  best_ = out->best;
  planner_.set_protected(best_);
  return Status::kOk;
}

// Fills gain_order_ with (Z-order key of the node's 1 m cell around the root << 16 | slot) for
// every live node, sorted; returns how many.
std::uint32_t Explorer::sort_nodes_by_cell(const plan::NodeTree& tree) {
  const plan::Vec3f o = tree.node(tree.root()).position;
  auto cell = [](float v) -> std::uint64_t {
    const float c = std::floor(v) + 512.0f;  // 1 m cells, 1024 of them per axis
    return c < 0.0f ? 0u : (c > 1023.0f ? 1023u : static_cast<std::uint64_t>(c));
  };
  auto spread = [](std::uint64_t v) {  // bit k of v to bit 2k
    std::uint64_t r = 0;
    for (std::uint32_t b = 0; b < 10; ++b) r |= ((v >> b) & 1u) << (2u * b);
    return r;
  };
  std::uint32_t count = 0;
  for (std::uint32_t s = 0; s < tree.slot_count(); ++s) {
    const plan::NodeIndex i = static_cast<plan::NodeIndex>(s);
    if (!tree.live(i)) continue;
    const plan::Vec3f p = tree.node(i).position;
    const std::uint64_t z = spread(cell(p.x - o.x)) | (spread(cell(p.y - o.y)) << 1u);
    gain_order_[count++] = (z << 16u) | s;
  }
  std::sort(gain_order_, gain_order_ + count);
  return count;
}

// Scores in breadth-first order, so that a parent is always scored before its children.
void Explorer::score_tree(ReplanResult* out) {
  const plan::NodeTree& tree = planner_.tree();
  std::uint32_t head = 0;
  std::uint32_t tail = 0;
  const plan::NodeIndex root = tree.root();
  planner_.set_score(root, 0.0f);
  order_[tail++] = root;
  float best_score = 0.0f;
  plan::NodeIndex best = plan::kNoNode;
  while (head < tail) {
    const plan::NodeIndex p = order_[head++];
    const float sp = tree.node(p).score;
    for (plan::NodeIndex c = tree.node(p).first_child; c != plan::kNoNode;
         c = tree.node(c).next_sibling) {
      const plan::Node& node = tree.node(c);
      const float s = sp + node.gain * std::exp(-config_.lambda * node.edge_m);
      planner_.set_score(c, s);
      if (best == plan::kNoNode || s > best_score) {
        best_score = s;
        best = c;
      }
      if (tail < config_.planner.capacity) order_[tail++] = c;
    }
  }
  out->best = best;
  out->best_score = best_score;
}

Status Explorer::find_revisit_view(const plan::Vec3f& position, Rng& rng, RevisitView* out,
                                   const plan::Vec3f* then_to) {
  if (out == nullptr) return Status::kInvalidArgument;
  *out = RevisitView{};
  if (!config_.revisit.enabled) return Status::kNotFound;
  ++stats_.revisit_searches;
  const Status s = revisit_.find(*map_, *checker_, position, rng, out, then_to);
  if (s == Status::kOk) ++stats_.revisit_views;
  return s;
}

Status Explorer::revisit_park_yaw(const plan::Vec3f& home, float* yaw_rad) {
  if (yaw_rad == nullptr) return Status::kInvalidArgument;
  if (!config_.revisit.enabled || !config_.revisit.park_facing_changes) return Status::kNotFound;
  return revisit_.park_yaw(*map_, home, yaw_rad, nullptr);
}

Status Explorer::plan_home(const plan::Vec3f& position, const plan::Vec3f& home, Rng& rng,
                           plan::Vec3f* waypoints, std::uint32_t capacity, std::uint32_t* count) {
  ++stats_.home_searches;
  const Status s = plan_path(position, home, rng, waypoints, capacity, count);
  if (s == Status::kNotFound) ++stats_.home_not_found;
  return s;
}

Status Explorer::plan_path(const plan::Vec3f& position, const plan::Vec3f& goal, Rng& rng,
                           plan::Vec3f* waypoints, std::uint32_t capacity, std::uint32_t* count) {
  if (count != nullptr) *count = 0;
  if (waypoints == nullptr || count == nullptr) return Status::kInvalidArgument;
  abandon();
  Status s = planner_.reset(position, 0.0f);
  if (s != Status::kOk) return s;
  plan::GoalQuery q = config_.home_query;
  q.goal = goal;
  const HeldMap held(checker_);  // the map does not change during the search
  plan::NodeIndex reached = plan::kNoNode;
  s = planner_.find_path(q, rng, &reached);
  if (s != Status::kOk || reached == plan::kNoNode) return Status::kNotFound;
  const std::uint32_t n = planner_.branch(reached, branch_, config_.planner.capacity);
  if (n == 0) return Status::kNotFound;
  const plan::Vec3f last = planner_.tree().node(reached).position;
  const bool exact_goal = last != goal && checker_->edge_free(last, goal);
  const std::uint32_t needed = (n - 1) + (exact_goal ? 1u : 0u);
  if (needed > capacity) return Status::kCapacity;
  std::uint32_t k = 0;
  for (std::uint32_t i = 1; i < n; ++i) waypoints[k++] = planner_.tree().node(branch_[i]).position;
  if (exact_goal) waypoints[k++] = goal;
  *count = k;
  return Status::kOk;
}

}  // namespace revisit::explore
