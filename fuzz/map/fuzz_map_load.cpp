// fuzz_map_load: arbitrary bytes as a saved map. Either the load fails and the target map is
// exactly as it was (and still works), or it succeeds and the map re-saves to the same bytes.
// The first input byte is a mode: bit 0 set = the fuzz target re-seals the rest (fixes the
// payload size, payload CRC and header CRC) so that mutations reach the structural checks behind
// the checksums; bits 1-2 choose the short-read size.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/common/crc32.hpp"
#include "core/map/dynamic_map.hpp"
#include "core/map/map_file.hpp"
#include "tests/support/map_invariants.hpp"
#include "tests/support/map_snapshot.hpp"
#include "tests/support/memory_streams.hpp"

namespace {

using namespace revisit;
using namespace revisit::map;

[[noreturn]] void fail(const char* what, const char* detail = "") {
  std::fprintf(stderr, "fuzz_map_load: %s %s\n", what, detail);
  std::abort();
}

void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void reseal(std::vector<std::uint8_t>& f) {
  if (f.size() < kMapFileHeaderBytes) return;
  const std::uint64_t payload = f.size() - kMapFileHeaderBytes;
  put32(f.data() + 56, static_cast<std::uint32_t>(payload));
  put32(f.data() + 60, static_cast<std::uint32_t>(payload >> 32));
  put32(f.data() + 64, crc32(f.data() + kMapFileHeaderBytes, payload));
  put32(f.data() + kMapFileHeaderCrcOffset, crc32(f.data(), kMapFileHeaderCrcOffset));
}

// Targets: the resolution and params the seeds use; capacity from the file when it is small
// (so a successful load can re-save to identical bytes), else a fixed one.
MapConfig target_config(const std::vector<std::uint8_t>& f) {
  MapConfig c;
  c.resolution_m = 0.1f;
  c.block_capacity = 32;
  test::SpanSource src(f);
  MapFileHeader h;
  if (read_map_header(src, h) == Status::kOk) {
    const MapConfig from_file = config_for(h);
    if (h.saved_capacity >= 1 && h.saved_capacity <= 64 && h.saved_hash <= 256 &&
        DynamicMap::required_bytes(from_file) != 0) {
      c = from_file;
    }
  }
  return c;
}

// Something for the target to hold before the load, so "unchanged" means something.
void fill(DynamicMap& m) {
  const float r = m.config().resolution_m;
  const Eigen::Vector3f o(0.5f * r, 0.5f * r, 0.5f * r);
  const Eigen::Vector3f pts[2] = {{5.5f * r, 0.5f * r, 0.5f * r}, {0.5f * r, -9.5f * r, 2.5f * r}};
  (void)m.begin_session();
  (void)m.insert_scan(o, pts, 2, 100.0f * r);
  (void)m.end_session();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> file(data + 1, data + size);
  if (mode & 1u) reseal(file);
  static const std::size_t kChunks[4] = {~std::size_t{0}, 1, 7, 100};
  const std::size_t chunk = kChunks[(mode >> 1) & 3u];

  const MapConfig config = target_config(file);
  // One buffer for all inputs: the map needs no zeroed memory, and a fresh one per input would
  // cost more than the load.
  static std::vector<std::uint8_t> buffer;
  if (buffer.size() < DynamicMap::required_bytes(config)) {
    buffer.resize(DynamicMap::required_bytes(config));
  }
  DynamicMap m;
  if (m.init(config, buffer.data(), buffer.size()) != Status::kOk) fail("target init");
  fill(m);
  const test::MapSnapshot before = test::MapSnapshot::of(m);
  const MapStats stats_before = m.stats();

  test::SpanSource a(file, chunk), b(file, chunk);
  const Status s = load_map(m, a, b);
  const std::string broken = test::check_map_invariants(m);
  if (!broken.empty()) fail("invariant after load:", broken.c_str());
  if (s != Status::kOk) {
    if (s == Status::kIoError || s == Status::kNotInitialised || s == Status::kWrongState) {
      fail("unexpected status from memory:", status_name(s));
    }
    // Verification depends only on the target's config, so it can be repeated now.
    test::SpanSource again_source(file, chunk);
    const Status first_pass = verify_map_file(again_source, m);
    if (first_pass == Status::kOk) {
      // The documented second-pass failures (a repeated block key, an index geometry that runs
      // out of probes): the map is emptied, never half-loaded.
      if (s != Status::kCorrupt && s != Status::kCapacity) fail("second pass:", status_name(s));
      if (m.block_count() != 0 || m.stats().known_voxels != 0) fail("second pass left blocks");
    } else {
      if (first_pass != s) fail("verify and load disagree:", status_name(s));
      if (test::MapSnapshot::of(m) != before) fail("failed load changed the map:", status_name(s));
      if (m.stats().points_inserted != stats_before.points_inserted) fail("counters changed");
    }
    fill(m);  // still works
    return 0;
  }
  test::VectorSink again;
  if (save_map(m, again) != Status::kOk) fail("re-save failed");
  if (file.size() >= 10 && file[8] == 1 && file[9] == 0) {
    // A version-1 file loads converted and saves as version 2: the new file must load back to
    // the same map.
    static std::vector<std::uint8_t> second_buffer;
    if (second_buffer.size() < buffer.size()) second_buffer.resize(buffer.size());
    DynamicMap copy;
    if (copy.init(config, second_buffer.data(), second_buffer.size()) != Status::kOk) {
      fail("copy init");
    }
    test::SpanSource c1(again.bytes), c2(again.bytes);
    if (load_map(copy, c1, c2) != Status::kOk) fail("a converted map does not reload");
    if (test::MapSnapshot::of(copy) != test::MapSnapshot::of(m))
      fail("converted map reloads differently");
    fill(m);
    return 0;
  }
  // A target of another geometry writes its own capacity, hash slots and probe into the header.
  if (again.bytes.size() >= kMapFileHeaderBytes && file.size() >= kMapFileHeaderBytes) {
    std::memcpy(again.bytes.data() + 40, file.data() + 40, 4);
    std::memcpy(again.bytes.data() + 68, file.data() + 68, 8);
    put32(again.bytes.data() + kMapFileHeaderCrcOffset,
          crc32(again.bytes.data(), kMapFileHeaderCrcOffset));
  }
  if (again.bytes != file) fail("a loaded map re-saves to different bytes");
  fill(m);  // keeps working after a load
  const std::string broken_after = test::check_map_invariants(m);
  if (!broken_after.empty()) fail("invariant after use:", broken_after.c_str());
  return 0;
}
