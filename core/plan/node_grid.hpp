#pragma once
#include <cstddef>
#include <cstdint>

#include "core/common/memory_arena.hpp"
#include "core/common/status.hpp"
#include "core/plan/node_tree.hpp"

namespace revisit::plan {

// Fixed-capacity uniform grid over tree nodes for radius and nearest queries. Space is cut into
// cubic cells of `cell_m` (a fraction of the connection radius). When the cells covering the
// given bounds fit in `bucket_count`, each cell is its own bucket (dense mode); otherwise cell
// coordinates are hashed into the fixed table (never resized). A cell keeps its nodes in
// blocks of kBlockSlots positions (structure of arrays, empty slots +inf), so that a query
// tests a whole block with a few vector operations instead of chasing one link per node. Each
// block belongs to one cell (blocks of cells sharing a bucket are chained together and told
// apart by their cell); only a cell's first block may be partly filled, so the blocks taken
// from the fixed pool never exceed (nodes + (kBlockSlots - 1) * min(nodes, cells)) /
// kBlockSlots. Insert and remove are O(blocks in the bucket); results are exact and, per cell,
// in the same order in both modes. Nodes outside the bounds given at init are kept in the
// nearest cell of the bounds (they are not meant to be there). Small trees are scanned instead
// (a vectorised pass over per-slot position arrays beats visiting mostly empty cells).
class NodeGrid {
 public:
  static constexpr float kMaxCellCoord = 32000.0f;
  static constexpr std::uint32_t kBlockSlots = 8;

  // Bytes init() takes for these arguments (0 if they are invalid).
  static std::size_t required_bytes(std::uint32_t node_capacity, std::uint32_t bucket_count,
                                    float cell_m, const Aabb& bounds);
  // bucket_count: a power of two in [1, 2^20]; cell_m > 0; the bounds' cell coordinates must
  // fit in int16 (|coordinate| / cell_m < 31000); node capacity at most kMaxNodes.
  Status init(std::uint32_t bucket_count, float cell_m, const Aabb& bounds, NodeTree& tree,
              MemoryArena& arena);

  void clear();
  // Eight-lane scans where the CPU has them (the default after init); false keeps the portable
  // pass. Both give the same results bit for bit.
  void set_wide_scans(bool on);
  bool wide_scans() const { return avx_; }
  // A node already in the grid (insert) or not in it (remove) is ignored.
  void insert(NodeIndex node);
  void remove(NodeIndex node);

  // Live nodes within radius_m of p (distance <= radius_m), in cell order (slot order when the
  // slots are scanned; either way a deterministic function of the grid's history), with their
  // squared distances in out_d2 (if given). Keeps at most `capacity`; *truncated (if given) tells
  // whether more were in range. Visits the cells that intersect the ball. *nearest (if given)
  // receives what nearest(p) would return: the closest hit when all hits fit (then nothing
  // more is searched), otherwise it is found along (scans) or by nearest() afterwards.
  // out and out_d2 must hold `capacity` entries; those past the count may be overwritten.
  std::uint32_t within(const Vec3f& p, float radius_m, NodeIndex* out, float* out_d2,
                       std::uint32_t capacity, bool* truncated = nullptr,
                       NodeIndex* nearest = nullptr) const;
  // After within(p, ..., &nearest) answered by a scan, the grid unchanged since (any number of
  // other queries in between): false when no node but `nearest` lies within squared distance
  // d2 of p, true when some other node does or when that scan's minima are not at hand.
  bool others_near(const Vec3f& p, NodeIndex nearest, float d2) const;
  // The live node nearest to p (ties: lowest index), kNoNode for an empty tree. Searches rings
  // of cells outward, skipping cells farther than the best so far, while that is cheaper than
  // a scan over all nodes, then scans: bounded by O(tree slots) either way.
  NodeIndex nearest(const Vec3f& p) const;

  float cell_m() const { return cell_m_; }
  bool dense() const { return dense_; }
  std::uint32_t block_capacity() const { return block_capacity_; }
  std::uint32_t blocks_in_use() const { return blocks_in_use_; }

 private:
  struct Cell {
    std::int32_t x, y, z;
  };
  struct CellKey {
    std::int16_t x, y, z;
    bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  // Empty slots (index >= count) hold +inf positions and kNoNode.
  struct alignas(64) Block {
    float x[kBlockSlots];
    float y[kBlockSlots];
    float z[kBlockSlots];
    NodeIndex node[kBlockSlots];
    CellKey cell;
    std::uint16_t next;  // next block of the bucket, or of the free list
    std::uint8_t count;
  };
  static constexpr std::uint16_t kNoBlock = 0xFFFF;
  static constexpr std::uint32_t kNotInGrid = 0xFFFFFFFFu;

  // Blocks the pool needs for node_capacity nodes (0 for invalid arguments).
  static std::uint32_t blocks_needed(std::uint32_t node_capacity, float cell_m, const Aabb& bounds);
  static bool arguments_valid(std::uint32_t bucket_count, float cell_m, const Aabb& bounds);

  inline Cell cell_of(const Vec3f& p) const;
  // Bucket of a cell, or -1 for a cell outside the dense extent (it holds no nodes).
  std::int32_t bucket_of(std::int32_t x, std::int32_t y, std::int32_t z) const;
  std::int32_t bucket_of(const CellKey& k) const { return bucket_of(k.x, k.y, k.z); }
  // The cell's first block (the only one that may be partly filled) and the block before it
  // in the bucket's chain (kNoBlock: it is the head).
  std::uint16_t first_block(std::int32_t bucket, const CellKey& key, std::uint16_t* before) const;
  float gap2(float v, std::int32_t k) const;
  // Whether the scan minima at hand are those of a scan about p.
  bool has_scan_of(const Vec3f& p) const { return memo_->valid && memo_->p == p; }
  // The scan's first pass (see within()): notes the steps with a slot within r2 of p in
  // hit_steps_ and hit_d2_ and returns their count; `track`: also the step minima and the memo,
  // and the least squared distance in *least.
  std::uint32_t note_hit_steps(const Vec3f& p, float r2, bool track, float* least) const;
  // within() scans the slots of a tree with at most this many slots (cost model below).
  std::uint64_t scan_limit(float radius_m) const;
  NodeIndex nearest_by_scan(const Vec3f& p) const;
  // The lowest slot whose squared distance to p is exactly d2, the least over all slots
  // (kNoNode if none); reads the step minima of the last scan, which must have been about p.
  NodeIndex first_slot_at(const Vec3f& p, float d2) const;

  // Cost model for choosing between cells and a scan (measured on x86-64; only speed depends
  // on them, never results): one cell visit ~ this many slot distances.
  static constexpr std::uint32_t kScanNodesPerCell = 16;
  static constexpr std::uint32_t kScanNearestSlots = 256;
  static constexpr std::int32_t kMaxAxisCells = 32;  // within(): wider balls are scanned
  static constexpr std::int32_t kMaxRingSide = 63;   // nearest(): wider rings end in a scan

  NodeTree* tree_ = nullptr;
  std::uint16_t* heads_ = nullptr;  // first block of each bucket
  Block* blocks_ = nullptr;
  std::uint32_t block_capacity_ = 0;
  std::uint32_t blocks_in_use_ = 0;
  std::uint32_t blocks_touched_ = 0;  // pool blocks handed out at least once since clear()
  std::uint16_t free_blocks_ = kNoBlock;
  // Per node slot (padded to whole vectors), positions as separate arrays so that scans
  // vectorise; +inf for a slot not in the grid, so that scans need no liveness test.
  float* x_ = nullptr;
  float* y_ = nullptr;
  float* z_ = nullptr;
  CellKey* cell_ = nullptr;       // the node's cell
  std::uint32_t* loc_ = nullptr;  // block * kBlockSlots + slot, kNotInGrid
  // Scratch of the scans in within(): the steps with hits and their squared distances, and per
  // step the lane minima of its two vectors, kept for others_near() with the scan's point and
  // step count (memo, cleared by any change of the grid).
  struct ScanMemo {
    Vec3f p;
    std::uint32_t steps;
    bool valid;
    float limit_radius;  // scan_limit(limit_radius) (NaN: none yet)
    std::uint64_t scan_limit;
  };
  std::uint16_t* hit_steps_ = nullptr;
  float* hit_d2_ = nullptr;
  float* step_min_ = nullptr;
  ScanMemo* memo_ = nullptr;
  std::uint32_t bucket_count_ = 0;
  float cell_m_ = 1.0f;
  float inv_cell_ = 1.0f;
  bool dense_ = false;
  bool avx_ = false;    // scans with eight-lane vectors (x86-64 with AVX)
  Cell lo_{0, 0, 0};    // cells of the bounds: first cell
  Cell dims_{0, 0, 0};  // cells of the bounds: cells per axis
};

}  // namespace revisit::plan
