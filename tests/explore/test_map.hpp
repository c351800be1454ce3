#pragma once
// A hand-built map for explore tests: blocks of raw voxels in a std::map, behind VoxelSource.
#include <array>
#include <map>
#include <tuple>

#include "core/explore/voxel_source.hpp"
#include "core/map/voxel.hpp"

namespace revisit::test {

class HandMap final : public explore::VoxelSource {
 public:
  explicit HandMap(float res = 0.1f) : res_(res) {}

  float resolution_m() const override { return res_; }
  const map::Voxel* block(const map::VoxelKey& b) const override {
    auto it = blocks_.find({b.x, b.y, b.z});
    return it == blocks_.end() ? nullptr : it->second.data();
  }
  std::uint32_t open_session() const override { return open_ ? session_ : 0u; }
  std::uint32_t current_session() const override { return session_; }

  void set_session(std::uint32_t session, bool open) {
    session_ = session;
    open_ = open;
  }
  // Occupied / free voxel with given counters and last-seen session.
  void set(const map::VoxelKey& k, bool occupied, std::uint32_t last_session = 0,
           std::uint32_t n_free = 0, std::uint32_t n_fo = 0, std::uint32_t n_occ = 0,
           std::uint32_t n_of = 0) {
    map::Voxel& v = voxel(k);
    v = map::make_voxel(occupied ? 100 : -100, last_session,
                        map::pack_counters(n_free, n_fo, n_occ, n_of));
  }
  // Makes a voxel unknown again (its block stays allocated).
  void set_unknown(const map::VoxelKey& k) { voxel(k) = map::kUnknownVoxel; }
  map::VoxelKey key(float x, float y, float z) const {
    auto f = [&](float v) { return static_cast<std::int32_t>(std::floor(v / res_)); };
    return {f(x), f(y), f(z)};
  }
  // Visits every allocated voxel.
  template <typename F>
  void for_each(F&& f) const {
    for (const auto& [bk, vox] : blocks_) {
      for (std::uint32_t i = 0; i < 512; ++i) {
        const map::VoxelKey k{std::get<0>(bk) * 8 + static_cast<std::int32_t>(i & 7),
                              std::get<1>(bk) * 8 + static_cast<std::int32_t>((i >> 3) & 7),
                              std::get<2>(bk) * 8 + static_cast<std::int32_t>(i >> 6)};
        f(k, vox[i]);
      }
    }
  }
  const map::Voxel& get(const map::VoxelKey& k) const {
    static const map::Voxel unknown = map::kUnknownVoxel;
    const map::Voxel* b = block(map::block_of(k));
    return b == nullptr ? unknown : b[map::local_index(k)];
  }

 private:
  map::Voxel& voxel(const map::VoxelKey& k) {
    auto [it, inserted] = blocks_.try_emplace(std::make_tuple(k.x >> 3, k.y >> 3, k.z >> 3));
    if (inserted) it->second.fill(map::kUnknownVoxel);
    return it->second[map::local_index(k)];
  }

  float res_;
  std::uint32_t session_ = 0;
  bool open_ = false;
  std::map<std::tuple<int, int, int>, std::array<map::Voxel, 512>> blocks_;
};

}  // namespace revisit::test
