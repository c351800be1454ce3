#include "core/map/map_file.hpp"

#include <cstring>

#include "core/common/crc32.hpp"

namespace revisit::map {
namespace {

constexpr std::int32_t kMinBlockCoord = -(1 << 17);
constexpr std::int32_t kMaxBlockCoord = (1 << 17) - 1;
constexpr std::uint16_t kVersion1 = 1;  // 8-byte voxels (read, converted; never written)
constexpr std::size_t kVersion1VoxelBytes = 8;
constexpr std::uint32_t kVersion1MaxSessionCounter = 0xFFFFu;

std::size_t voxel_bytes_of(std::uint16_t version) {
  return version == kVersion1 ? kVersion1VoxelBytes : kMapFileVoxelBytes;
}
constexpr std::uint32_t kVoxelChunk = 64;  // voxels read per source call when loading

// ---- little-endian fields ----------------------------------------------------------------

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
float bits_float(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

void put_voxel(std::uint8_t* p, const Voxel& v) {
  put_u16(p, static_cast<std::uint16_t>(v.occupancy));
  put_u32(p + 2, history(v));
}
Voxel get_voxel(const std::uint8_t* p) {
  Voxel v;
  v.occupancy = static_cast<std::int16_t>(get_u16(p));
  set_history(v, get_u32(p + 2));
  return v;
}

// A version-1 record (i16 log-odds at 1/4096, u16 last session, u32: 7-bit n_free, n_fo, n_occ,
// n_of from bit 0, the start state at bits 28-29, bits 30-31 zero) as today's voxel: log-odds
// rounded to the 1/256 grid and clamped, counters halved (all four, as saturation does) until
// they fit their narrower fields. A record version 1 would not have accepted decodes unknown,
// which voxel_valid() refuses.
Voxel get_voxel_v1(const std::uint8_t* p, const FixedLogOdds& fixed) {
  const std::int32_t lo = static_cast<std::int16_t>(get_u16(p));
  const std::uint32_t session = get_u16(p + 2);
  const std::uint32_t markov = get_u32(p + 4);
  std::uint32_t c[4];
  for (int i = 0; i < 4; ++i) c[i] = (markov >> (7 * i)) & 127u;
  const std::uint32_t start = (markov >> 28) & 3u;
  Voxel bad = kUnknownVoxel;
  bad.history_lo = 1;
  if (lo == kUnknownOccupancy || (markov >> 30) != 0 || start == 3u || c[0] >= 127u ||
      c[2] >= 127u || c[1] > c[0] || c[3] > c[2] || session > kMaxSessionNumber ||
      lo < fixed.min - (kLogOddsStep - 1) || lo > fixed.max + (kLogOddsStep - 1)) {
    return bad;  // out of version 1's own range (its clamp was on the 1/4096 grid)
  }
  // To the nearest grid value (halves up): floor((lo + step / 2) / step) * step.
  const std::int32_t t = lo + kLogOddsStep / 2;
  std::int32_t q =
      (t >= 0 ? t / kLogOddsStep : -((kLogOddsStep - 1 - t) / kLogOddsStep)) * kLogOddsStep;
  q = q < fixed.min ? fixed.min : (q > fixed.max ? fixed.max : q);
  while (counters_saturated(c[0], c[1], c[2], c[3])) {
    for (std::uint32_t& n : c) n >>= 1;
  }
  Voxel v{};
  v.occupancy = static_cast<std::int16_t>(q);
  set_history(v, pack_counters(c[0], c[1], c[2], c[3]));
  set_session(v, session, static_cast<VoxelState>(start));
  return v;
}

// A voxel that is not bit-identical to kUnknownVoxel is written out.
bool is_stored(const Voxel& v) { return v.occupancy != kUnknownOccupancy || history(v) != 0; }

// ---- writing ----------------------------------------------------------------------------------

// Buffers bytes for a sink (or, with no sink, only measures them) and keeps their CRC.
class PayloadWriter {
 public:
  explicit PayloadWriter(ByteSink* sink) : sink_(sink) {}

  void put(const std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      std::size_t take = sizeof(buffer_) - used_;
      if (take > n) take = n;
      std::memcpy(buffer_ + used_, p, take);
      used_ += take;
      p += take;
      n -= take;
      if (used_ == sizeof(buffer_)) flush();
    }
  }
  Status finish() {
    flush();
    return status_;
  }
  std::uint32_t crc() const { return crc_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  void flush() {
    if (used_ == 0) return;
    crc_ = crc32(buffer_, used_, crc_);
    bytes_ += used_;
    if (sink_ != nullptr && status_ == Status::kOk) {
      const Status s = sink_->write(buffer_, used_);
      if (s != Status::kOk) status_ = s;
    }
    used_ = 0;
  }

  ByteSink* sink_;
  std::uint8_t buffer_[1024];
  std::size_t used_ = 0;
  std::uint32_t crc_ = 0;
  std::uint64_t bytes_ = 0;
  Status status_ = Status::kOk;
};

// Writes every block record in allocation order; returns the number of known voxels written.
std::uint64_t write_payload(const DynamicMap& map, PayloadWriter& out) {
  std::uint64_t known = 0;
  for (std::uint32_t i = 0; i < map.block_count(); ++i) {
    const VoxelKey key = map.block_key(i);
    const Voxel* v = map.block_voxels(i);
    std::uint8_t head[kMapFileBlockHeaderBytes] = {};
    put_u32(head, static_cast<std::uint32_t>(key.x));
    put_u32(head + 4, static_cast<std::uint32_t>(key.y));
    put_u32(head + 8, static_cast<std::uint32_t>(key.z));
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      if (is_stored(v[j])) {
        head[kMapFileBlockKeyBytes + (j >> 3)] |= static_cast<std::uint8_t>(1u << (j & 7));
      }
    }
    out.put(head, sizeof head);
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      if (!is_stored(v[j])) continue;
      std::uint8_t b[kMapFileVoxelBytes];
      put_voxel(b, v[j]);
      out.put(b, sizeof b);
      if (is_known(v[j])) ++known;
    }
  }
  return known;
}

void encode_header(const MapFileHeader& h, std::uint8_t out[kMapFileHeaderBytes]) {
  std::memset(out, 0, kMapFileHeaderBytes);
  std::memcpy(out, kMapFileMagic, sizeof kMapFileMagic);
  put_u16(out + 8, h.version);
  put_u16(out + 10, static_cast<std::uint16_t>(kMapFileHeaderBytes));
  put_u32(out + 12, float_bits(h.resolution_m));
  put_u32(out + 16, float_bits(h.params.prob_hit));
  put_u32(out + 20, float_bits(h.params.prob_miss));
  put_u32(out + 24, float_bits(h.params.clamp_min));
  put_u32(out + 28, float_bits(h.params.clamp_max));
  put_u32(out + 32, h.session_counter);
  put_u32(out + 36, h.block_count);
  put_u32(out + 40, h.saved_capacity);
  put_u32(out + 44, static_cast<std::uint32_t>(kMapFileVoxelBytes));
  put_u64(out + 48, h.known_voxels);
  put_u64(out + 56, h.payload_bytes);
  put_u32(out + 64, h.payload_crc);
  put_u32(out + 68, h.saved_hash);
  put_u32(out + 72, h.saved_probe);
  put_u32(out + kMapFileHeaderCrcOffset, crc32(out, kMapFileHeaderCrcOffset));
}

// ---- reading ----------------------------------------------------------------------------------

// Fills exactly n bytes: kTruncated if the source ends first, the source's error otherwise.
Status read_exact(ByteSource& source, std::uint8_t* p, std::size_t n) {
  std::size_t done = 0;
  while (done < n) {
    std::size_t got = 0;
    const Status s = source.read(p + done, n - done, &got);
    if (s != Status::kOk) return s;
    if (got > n - done) return Status::kIoError;  // a source that overran our buffer
    if (got == 0) return Status::kTruncated;
    done += got;
  }
  return Status::kOk;
}

// kOk if the source has no byte left, kCorrupt if it has.
Status expect_end(ByteSource& source) {
  std::uint8_t extra = 0;
  std::size_t got = 0;
  const Status s = source.read(&extra, 1, &got);
  if (s != Status::kOk) return s;
  return got == 0 ? Status::kOk : Status::kCorrupt;
}

class PayloadReader {
 public:
  explicit PayloadReader(ByteSource& source) : source_(source) {}
  Status read(std::uint8_t* p, std::size_t n) {
    const Status s = read_exact(source_, p, n);
    if (s != Status::kOk) return s;
    crc_ = crc32(p, n, crc_);
    bytes_ += n;
    return Status::kOk;
  }
  std::uint32_t crc() const { return crc_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  ByteSource& source_;
  std::uint32_t crc_ = 0;
  std::uint64_t bytes_ = 0;
};

Status decode_header(const std::uint8_t raw[kMapFileHeaderBytes], MapFileHeader& h) {
  if (std::memcmp(raw, kMapFileMagic, sizeof kMapFileMagic) != 0) return Status::kCorrupt;
  const std::uint16_t version = get_u16(raw + 8);
  if (version != kMapFileVersion && version != kVersion1) return Status::kVersion;
  if (get_u16(raw + 10) != kMapFileHeaderBytes) return Status::kCorrupt;
  if (get_u32(raw + kMapFileHeaderCrcOffset) != crc32(raw, kMapFileHeaderCrcOffset)) {
    return Status::kCorrupt;
  }
  for (std::size_t i = 76; i < kMapFileHeaderCrcOffset; ++i) {
    if (raw[i] != 0) return Status::kCorrupt;
  }
  MapFileHeader d;
  d.version = version;
  d.resolution_m = bits_float(get_u32(raw + 12));
  d.params.prob_hit = bits_float(get_u32(raw + 16));
  d.params.prob_miss = bits_float(get_u32(raw + 20));
  d.params.clamp_min = bits_float(get_u32(raw + 24));
  d.params.clamp_max = bits_float(get_u32(raw + 28));
  d.session_counter = get_u32(raw + 32);
  d.block_count = get_u32(raw + 36);
  d.saved_capacity = get_u32(raw + 40);
  d.known_voxels = get_u64(raw + 48);
  d.payload_bytes = get_u64(raw + 56);
  d.payload_crc = get_u32(raw + 64);
  d.saved_hash = get_u32(raw + 68);
  d.saved_probe = get_u32(raw + 72);
  const std::uint64_t blocks = d.block_count;
  const std::size_t voxel_bytes = voxel_bytes_of(version);
  const std::uint64_t max_record =
      kMapFileBlockHeaderBytes + std::uint64_t{kBlockVoxels} * voxel_bytes;
  const std::uint32_t max_sessions =
      version == kVersion1 ? kVersion1MaxSessionCounter : kMaxSessionNumber;
  if (get_u32(raw + 44) != voxel_bytes || d.session_counter > max_sessions ||
      d.known_voxels > blocks * kBlockVoxels ||
      d.payload_bytes < blocks * kMapFileBlockHeaderBytes ||
      d.payload_bytes > blocks * max_record) {
    return Status::kCorrupt;
  }
  h = d;
  return Status::kOk;
}

bool same_bits(float a, float b) { return float_bits(a) == float_bits(b); }

Status check_compatible(const MapFileHeader& h, const DynamicMap& target) {
  const MapConfig& c = target.config();
  if (!same_bits(h.resolution_m, c.resolution_m) ||
      !same_bits(h.params.prob_hit, c.params.prob_hit) ||
      !same_bits(h.params.prob_miss, c.params.prob_miss) ||
      !same_bits(h.params.clamp_min, c.params.clamp_min) ||
      !same_bits(h.params.clamp_max, c.params.clamp_max)) {
    return Status::kInvalidArgument;
  }
  if (h.block_count > c.block_capacity) return Status::kCapacity;
  // A version-1 map may have numbered more sessions than a voxel can now hold.
  if (h.session_counter > kMaxSessionNumber) return Status::kCapacity;
  return Status::kOk;
}

// One block record's key and stored mask.
struct BlockHead {
  VoxelKey key;
  std::uint8_t mask[kMapFileMaskBytes];
  std::uint32_t stored = 0;
};

Status read_block_head(PayloadReader& in, BlockHead& b) {
  std::uint8_t raw[kMapFileBlockHeaderBytes];
  const Status s = in.read(raw, sizeof raw);
  if (s != Status::kOk) return s;
  b.key = {static_cast<std::int32_t>(get_u32(raw)), static_cast<std::int32_t>(get_u32(raw + 4)),
           static_cast<std::int32_t>(get_u32(raw + 8))};
  std::memcpy(b.mask, raw + kMapFileBlockKeyBytes, kMapFileMaskBytes);
  b.stored = 0;
  for (std::uint8_t m : b.mask) b.stored += static_cast<std::uint32_t>(__builtin_popcount(m));
  return Status::kOk;
}

bool block_in_range(const VoxelKey& b) {
  return b.x >= kMinBlockCoord && b.x <= kMaxBlockCoord && b.y >= kMinBlockCoord &&
         b.y <= kMaxBlockCoord && b.z >= kMinBlockCoord && b.z <= kMaxBlockCoord;
}

// Reads the stored voxels of one block in chunks, calling f(local index, voxel) for each (a
// version-1 file's voxels converted).
template <typename F>
Status read_block_voxels(PayloadReader& in, const BlockHead& b, const MapFileHeader& h,
                         const FixedLogOdds& fixed, F&& f) {
  const std::size_t size = voxel_bytes_of(h.version);
  std::uint8_t chunk[kVoxelChunk * kVersion1VoxelBytes];
  std::uint32_t j = 0;
  std::uint32_t left = b.stored;
  while (left > 0) {
    const std::uint32_t n = left < kVoxelChunk ? left : kVoxelChunk;
    const Status s = in.read(chunk, std::size_t{n} * size);
    if (s != Status::kOk) return s;
    for (std::uint32_t c = 0; c < n; ++c) {
      while ((b.mask[j >> 3] & (1u << (j & 7))) == 0) ++j;
      const std::uint8_t* p = chunk + std::size_t{c} * size;
      const Status fs = f(j, h.version == kVersion1 ? get_voxel_v1(p, fixed) : get_voxel(p));
      if (fs != Status::kOk) return fs;
      ++j;
    }
    left -= n;
  }
  return Status::kOk;
}

// Whether a stored voxel is one the map can hold: known and within the clamp range, counters
// consistent and below saturation, a valid start state, a session not after the file's.
bool voxel_valid(const Voxel& v, const FixedLogOdds& fixed, std::uint32_t session_counter) {
  if (!is_known(v)) return false;  // unknown voxels are never stored (and never carry data)
  if (log_odds(v) < fixed.min || log_odds(v) > fixed.max) return false;
  if (last_session(v) > session_counter) return false;
  if ((v.occupancy & kStartMask) == kStartMask) return false;
  const std::uint32_t free = n_free(v), fo = n_fo(v), occ = n_occ(v), of = n_of(v);
  return !counters_saturated(free, fo, occ, of) && fo <= free && of <= occ;
}

// A voxel of block b at local index j lies inside the extent |k| < 2^20 (only the lowest
// block on an axis reaches outside it).
bool voxel_in_extent(const VoxelKey& b, std::uint32_t j) {
  const VoxelKey o = block_origin(b);
  const VoxelKey k{o.x + static_cast<std::int32_t>(j & 7),
                   o.y + static_cast<std::int32_t>((j >> 3) & 7),
                   o.z + static_cast<std::int32_t>(j >> 6)};
  return DynamicMap::in_extent(k);
}

Status check_target(const DynamicMap& target) {
  if (!target.initialised()) return Status::kNotInitialised;
  if (target.in_session()) return Status::kWrongState;
  return Status::kOk;
}

// The first pass; raw receives the header bytes so that the second pass can compare them.
Status verify_impl(ByteSource& source, const DynamicMap& target, MapFileHeader& h,
                   std::uint8_t raw[kMapFileHeaderBytes]) {
  Status s = check_target(target);
  if (s != Status::kOk) return s;
  s = read_exact(source, raw, kMapFileHeaderBytes);
  if (s != Status::kOk) return s;
  s = decode_header(raw, h);
  if (s != Status::kOk) return s;
  s = check_compatible(h, target);
  if (s != Status::kOk) return s;

  const FixedLogOdds& fixed = target.fixed_log_odds();
  PayloadReader in(source);
  std::uint64_t known = 0;
  for (std::uint32_t i = 0; i < h.block_count; ++i) {
    if (in.bytes() + kMapFileBlockHeaderBytes > h.payload_bytes) return Status::kCorrupt;
    BlockHead b;
    s = read_block_head(in, b);
    if (s != Status::kOk) return s;
    if (!block_in_range(b.key)) return Status::kCorrupt;
    if (in.bytes() + std::uint64_t{b.stored} * voxel_bytes_of(h.version) > h.payload_bytes) {
      return Status::kCorrupt;
    }
    s = read_block_voxels(in, b, h, fixed, [&](std::uint32_t j, const Voxel& v) {
      if (!voxel_valid(v, fixed, h.session_counter) || !voxel_in_extent(b.key, j)) {
        return Status::kCorrupt;
      }
      ++known;
      return Status::kOk;
    });
    if (s != Status::kOk) return s;
  }
  if (in.bytes() != h.payload_bytes || in.crc() != h.payload_crc || known != h.known_voxels) {
    return Status::kCorrupt;
  }
  return expect_end(source);
}

// The second pass: replaces the map's contents. On failure the map is left empty.
Status restore_impl(DynamicMap& map, ByteSource& source, const MapFileHeader& h,
                    const std::uint8_t verified_raw[kMapFileHeaderBytes]) {
  map.clear();
  Status s = map.restore_session_counter(h.session_counter);
  std::uint8_t raw[kMapFileHeaderBytes];
  if (s == Status::kOk) s = read_exact(source, raw, kMapFileHeaderBytes);
  if (s == Status::kOk && std::memcmp(raw, verified_raw, kMapFileHeaderBytes) != 0) {
    s = Status::kIoError;  // the medium changed between the passes
  }
  PayloadReader in(source);
  Voxel block[kBlockVoxels];
  for (std::uint32_t i = 0; s == Status::kOk && i < h.block_count; ++i) {
    BlockHead b;
    s = read_block_head(in, b);
    if (s != Status::kOk) break;
    for (Voxel& v : block) v = kUnknownVoxel;
    s = read_block_voxels(in, b, h, map.fixed_log_odds(), [&](std::uint32_t j, const Voxel& v) {
      block[j] = v;
      return Status::kOk;
    });
    if (s != Status::kOk) break;
    // A repeated key (only a forged file has one) would overwrite the earlier block.
    const VoxelKey probe{b.key.x * kBlockDim + 1, b.key.y * kBlockDim + 1, b.key.z * kBlockDim + 1};
    if (map.find_voxel(probe) != nullptr) {
      s = Status::kCorrupt;
      break;
    }
    s = map.restore_block(b.key, block);
  }
  if (s == Status::kOk && (in.bytes() != h.payload_bytes || in.crc() != h.payload_crc)) {
    s = Status::kIoError;
  }
  if (s == Status::kTruncated) s = Status::kIoError;
  if (s != Status::kOk) map.clear();
  return s;
}

}  // namespace

std::uint64_t map_file_bytes(const DynamicMap& map) {
  std::uint64_t bytes = kMapFileHeaderBytes;
  for (std::uint32_t i = 0; i < map.block_count(); ++i) {
    const Voxel* v = map.block_voxels(i);
    bytes += kMapFileBlockHeaderBytes;
    for (std::uint32_t j = 0; j < kBlockVoxels; ++j) {
      if (is_stored(v[j])) bytes += kMapFileVoxelBytes;
    }
  }
  return bytes;
}

Status save_map(const DynamicMap& map, ByteSink& sink) {
  if (!map.initialised()) return Status::kNotInitialised;
  if (map.in_session()) return Status::kWrongState;
  // The header carries the payload's size and CRC, and a sink cannot seek back: measure first.
  PayloadWriter measure(nullptr);
  const std::uint64_t known = write_payload(map, measure);
  (void)measure.finish();

  MapFileHeader h;
  h.version = kMapFileVersion;
  h.resolution_m = map.config().resolution_m;
  h.params = map.config().params;
  h.session_counter = map.current_session();
  h.block_count = map.block_count();
  h.saved_capacity = map.config().block_capacity;
  h.saved_hash = map.config().hash_capacity != 0 ? map.config().hash_capacity
                                                 : 2 * map.config().block_capacity;
  h.saved_probe = map.config().max_probe;
  h.known_voxels = known;
  h.payload_bytes = measure.bytes();
  h.payload_crc = measure.crc();
  std::uint8_t raw[kMapFileHeaderBytes];
  encode_header(h, raw);
  Status s = sink.write(raw, sizeof raw);
  if (s != Status::kOk) return s;

  PayloadWriter out(&sink);
  (void)write_payload(map, out);
  s = out.finish();
  if (s != Status::kOk) return s;
  return sink.sync();
}

Status save_map(const DynamicMap& map, hal::Storage& storage, const char* name) {
  if (!map.initialised()) return Status::kNotInitialised;
  if (map.in_session()) return Status::kWrongState;
  ByteSink* sink = nullptr;
  Status s = storage.begin_write(name, &sink);
  if (s != Status::kOk) return s;
  if (sink == nullptr) {
    storage.abort_write();
    return Status::kIoError;
  }
  s = save_map(map, *sink);
  if (s != Status::kOk) {
    storage.abort_write();
    return s;
  }
  return storage.commit_write();
}

Status read_map_header(ByteSource& source, MapFileHeader& header) {
  std::uint8_t raw[kMapFileHeaderBytes];
  const Status s = read_exact(source, raw, kMapFileHeaderBytes);
  if (s != Status::kOk) return s;
  return decode_header(raw, header);
}

MapConfig config_for(const MapFileHeader& header) {
  MapConfig c;
  c.resolution_m = header.resolution_m;
  c.params = header.params;
  c.block_capacity =
      header.saved_capacity > header.block_count ? header.saved_capacity : header.block_count;
  if (c.block_capacity == 0) c.block_capacity = 1;
  c.hash_capacity = header.saved_hash >= c.block_capacity ? header.saved_hash : 0;
  if (header.saved_probe != 0) c.max_probe = header.saved_probe;
  return c;
}

Status verify_map_file(ByteSource& source, const DynamicMap& target, MapFileHeader* header) {
  MapFileHeader h;
  std::uint8_t raw[kMapFileHeaderBytes];
  const Status s = verify_impl(source, target, h, raw);
  if (header != nullptr) *header = h;
  return s;
}

Status load_map(DynamicMap& map, ByteSource& verify_pass, ByteSource& restore_pass) {
  MapFileHeader h;
  std::uint8_t raw[kMapFileHeaderBytes];
  const Status s = verify_impl(verify_pass, map, h, raw);
  if (s != Status::kOk) return s;
  return restore_impl(map, restore_pass, h, raw);
}

Status load_map(DynamicMap& map, hal::Storage& storage, const char* name) {
  Status s = check_target(map);
  if (s != Status::kOk) return s;
  MapFileHeader h;
  std::uint8_t raw[kMapFileHeaderBytes];
  ByteSource* source = nullptr;
  s = storage.open_read(name, &source);
  if (s != Status::kOk) return s;
  if (source == nullptr) {
    storage.close_read();
    return Status::kIoError;
  }
  s = verify_impl(*source, map, h, raw);
  storage.close_read();
  if (s != Status::kOk) return s;
  source = nullptr;
  s = storage.open_read(name, &source);
  if (s != Status::kOk) return s == Status::kNotFound ? Status::kIoError : s;
  if (source == nullptr) {
    storage.close_read();
    return Status::kIoError;
  }
  s = restore_impl(map, *source, h, raw);
  storage.close_read();
  return s;
}

}  // namespace revisit::map
