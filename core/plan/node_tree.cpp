#include "core/plan/node_tree.hpp"

namespace revisit::plan {

std::size_t NodeTree::required_bytes(std::uint32_t capacity) {
  return static_cast<std::size_t>(capacity) * sizeof(Node) + alignof(Node);
}

Status NodeTree::init(std::uint32_t capacity, MemoryArena& arena) {
  if (capacity == 0 || capacity > kMaxNodes) return Status::kInvalidArgument;
  Node* nodes = arena.take_array<Node>(capacity);
  if (nodes == nullptr) return Status::kCapacity;
  nodes_ = nodes;
  capacity_ = capacity;
  clear();
  return Status::kOk;
}

void NodeTree::clear() {
  for (std::uint32_t i = 0; i < high_water_; ++i) nodes_[i] = Node{};
  high_water_ = 0;
  size_ = 0;
  free_head_ = kNoNode;
  root_ = kNoNode;
}

Status NodeTree::reset(const Vec3f& root_position, float yaw_rad) {
  if (!initialised()) return Status::kNotInitialised;
  if (!is_finite(root_position)) return Status::kInvalidArgument;
  clear();
  root_ = take_slot();
  Node& r = nodes_[root_];
  r.position = root_position;
  r.yaw_rad = yaw_rad;
  return Status::kOk;
}

NodeIndex NodeTree::take_slot() {
  NodeIndex i = kNoNode;
  if (free_head_ != kNoNode) {
    i = free_head_;
    free_head_ = nodes_[i].next_sibling;
  } else if (high_water_ < capacity_) {
    i = static_cast<NodeIndex>(high_water_++);
  } else {
    return kNoNode;
  }
  nodes_[i] = Node{};
  nodes_[i].flags = Node::kInUse;
  ++size_;
  return i;
}

void NodeTree::free_slot(NodeIndex node) {
  nodes_[node] = Node{};
  nodes_[node].next_sibling = free_head_;
  free_head_ = node;
  --size_;
}

void NodeTree::unlink_from_parent(NodeIndex node) {
  Node& n = nodes_[node];
  if (n.prev_sibling != kNoNode) {
    nodes_[n.prev_sibling].next_sibling = n.next_sibling;
  } else if (n.parent != kNoNode) {
    nodes_[n.parent].first_child = n.next_sibling;
  }
  if (n.next_sibling != kNoNode) nodes_[n.next_sibling].prev_sibling = n.prev_sibling;
  n.parent = kNoNode;
  n.next_sibling = kNoNode;
  n.prev_sibling = kNoNode;
}

void NodeTree::link_under(NodeIndex node, NodeIndex parent) {
  Node& n = nodes_[node];
  Node& p = nodes_[parent];
  n.parent = parent;
  n.prev_sibling = kNoNode;
  n.next_sibling = p.first_child;
  if (p.first_child != kNoNode) nodes_[p.first_child].prev_sibling = node;
  p.first_child = node;
  n.edge_m = distance(p.position, n.position);
  n.cost_m = p.cost_m + n.edge_m;
}

NodeIndex NodeTree::add_leaf(NodeIndex parent, const Vec3f& position) {
  if (!live(parent) || !is_finite(position)) return kNoNode;
  const NodeIndex i = take_slot();
  if (i == kNoNode) return kNoNode;
  nodes_[i].position = position;
  link_under(i, parent);
  return i;
}

Status NodeTree::remove_leaf(NodeIndex node) {
  if (!live(node) || node == root_ || nodes_[node].first_child != kNoNode) {
    return Status::kInvalidArgument;
  }
  unlink_from_parent(node);
  free_slot(node);
  return Status::kOk;
}

bool NodeTree::is_ancestor(NodeIndex ancestor, NodeIndex node) const {
  if (!live(ancestor) || !live(node)) return false;
  // Bounded by the capacity even if links were corrupt.
  for (std::uint32_t steps = 0; node != kNoNode && steps <= capacity_; ++steps) {
    if (node == ancestor) return true;
    node = nodes_[node].parent;
  }
  return false;
}

std::uint32_t NodeTree::depth(NodeIndex node) const {
  if (!live(node)) return 0;
  std::uint32_t d = 0;
  while (nodes_[node].parent != kNoNode && d <= capacity_) {
    node = nodes_[node].parent;
    ++d;
  }
  return d;
}

Status NodeTree::reparent(NodeIndex node, NodeIndex new_parent) {
  if (!live(node) || !live(new_parent) || node == root_) return Status::kInvalidArgument;
  if (is_ancestor(node, new_parent)) return Status::kInvalidArgument;
  reparent_acyclic(node, new_parent);
  return Status::kOk;
}

void NodeTree::reparent_acyclic(NodeIndex node, NodeIndex new_parent) {
  unlink_from_parent(node);
  link_under(node, new_parent);
  propagate_costs(node);
}

void NodeTree::propagate_costs(NodeIndex top) {
  // Pre-order walk over the subtree through child/sibling/parent links: O(subtree), no stack.
  NodeIndex i = nodes_[top].first_child;
  while (i != kNoNode) {
    Node& n = nodes_[i];
    n.cost_m = nodes_[n.parent].cost_m + n.edge_m;
    if (n.first_child != kNoNode) {
      i = n.first_child;
      continue;
    }
    while (i != top && nodes_[i].next_sibling == kNoNode) i = nodes_[i].parent;
    i = (i == top) ? kNoNode : nodes_[i].next_sibling;
  }
}

NodeIndex NodeTree::preorder_next(NodeIndex i) const {
  if (!live(i)) return kNoNode;
  if (nodes_[i].first_child != kNoNode) return nodes_[i].first_child;
  while (i != root_ && nodes_[i].next_sibling == kNoNode) i = nodes_[i].parent;
  return i == root_ ? kNoNode : nodes_[i].next_sibling;
}

Status NodeTree::remove_subtree(NodeIndex top) {
  if (!live(top) || top == root_) return Status::kInvalidArgument;
  unlink_from_parent(top);
  // Post-order: free leaves first, climbing back up through parent links.
  NodeIndex i = top;
  while (true) {
    while (nodes_[i].first_child != kNoNode) i = nodes_[i].first_child;
    if (i == top) {
      free_slot(top);
      return Status::kOk;
    }
    const NodeIndex up = nodes_[i].parent;
    unlink_from_parent(i);
    free_slot(i);
    i = up;
  }
}

Status NodeTree::keep_branch(NodeIndex new_root, NodeIndex branch_end) {
  if (!is_ancestor(new_root, branch_end)) return Status::kInvalidArgument;
  for (NodeIndex i = branch_end;; i = nodes_[i].parent) {
    nodes_[i].flags = static_cast<std::uint8_t>(nodes_[i].flags | Node::kMark);
    if (i == new_root) break;
  }
  for (std::uint32_t s = 0; s < high_water_; ++s) {
    const NodeIndex i = static_cast<NodeIndex>(s);
    if (live(i) && (nodes_[i].flags & Node::kMark) == 0) free_slot(i);
  }
  // Relink the chain bottom-up: each kept node is the only child of its kept parent.
  NodeIndex child = kNoNode;
  for (NodeIndex i = branch_end; i != kNoNode;) {
    Node& n = nodes_[i];
    n.flags = static_cast<std::uint8_t>(n.flags & ~Node::kMark);
    n.first_child = child;
    n.next_sibling = kNoNode;
    n.prev_sibling = kNoNode;
    child = i;
    const NodeIndex up = (i == new_root) ? kNoNode : n.parent;
    if (i == new_root) n.parent = kNoNode;
    i = up;
  }
  root_ = new_root;
  nodes_[root_].cost_m = 0.0f;
  nodes_[root_].edge_m = 0.0f;
  propagate_costs(root_);
  return Status::kOk;
}

std::uint32_t NodeTree::branch(NodeIndex node, NodeIndex* out, std::uint32_t capacity) const {
  if (!live(node)) return 0;
  const std::uint32_t n = depth(node) + 1;
  if (n > capacity) return 0;
  std::uint32_t k = n;
  for (NodeIndex i = node; i != kNoNode; i = nodes_[i].parent) out[--k] = i;
  return n;
}

}  // namespace revisit::plan
