#pragma once
// The map file: a DynamicMap saved as bytes, and loaded back bit-exactly.
//
// Byte layout, version 2. Version 1 (8-byte voxels: i16 log-odds at 1/4096, u16 last session,
// u32 7-bit counters and start state) is still read and converted (log-odds to the nearest
// 1/256, counters halved together until they fit; a version-1 map with more than 4095
// sessions gives kCapacity); save_map() writes version 2 only.
//
// Every integer is little-endian and every float is its IEEE-754 binary32 bit pattern, written
// byte by byte (independent of the host's endianness and of struct padding; nothing is memcpy'd
// as a struct).
//
//   Header, kMapFileHeaderBytes = 96 bytes:
//     off size field
//       0    8 magic            "RVMAP\r\n\x1a" (detects text-mode mangling like PNG's)
//       8    2 version          kMapFileVersion
//      10    2 header_bytes     96 (a reader of version 2 accepts exactly this)
//      12    4 resolution_m     f32
//      16   16 params           f32 prob_hit, prob_miss, clamp_min, clamp_max
//      32    4 session_counter  u32, the last session begun (<= 4095)
//      36    4 block_count      u32, blocks in the payload = block capacity the loader needs
//      40    4 saved_capacity   u32, block capacity of the map that was saved
//      44    4 voxel_bytes      u32, 6 (bytes per stored voxel)
//      48    8 known_voxels     u64, voxels that are not unknown
//      56    8 payload_bytes    u64, bytes after the header
//      64    4 payload_crc      u32, CRC-32 (core/common/crc32.hpp) of the payload
//      68    4 saved_hash       u32, requested index slots of that map (0 resolved to 2 x capacity)
//      72    4 saved_probe      u32, its longest probe (MapConfig::max_probe)
//      76   16 reserved         zero
//      92    4 header_crc       u32, CRC-32 of bytes 0..91
//
//   Payload: block_count block records in the map's allocation order (block_key(0), (1), ...).
//   Restoring them in that order into a map of the same index geometry (capacity, hash slots,
//   max probe: config_for()) rebuilds the identical index, so a load can never run out of probe
//   length where the saved map did not, and block iteration order survives too. A block record is
//       12 bytes  block key: i32 x, y, z (voxel = 8 * block + local)
//       64 bytes  stored mask: bit (j & 7) of byte (j >> 3) is set when voxel j (local_index())
//                 is stored; a clear bit means the voxel is exactly kUnknownVoxel
//        6 bytes  per stored voxel, in increasing j: i16 occupancy, u32 history (voxel.hpp)
//   and nothing follows the last block.
//
// Loading validates the whole file before it touches the map (first pass: header, structure,
// every voxel's fields against the map's model, CRCs, exact end), then clears the map and
// restores it (second pass over the same bytes). Any failure of the first pass leaves the map
// exactly as it was. The second pass can still fail, and then leaves the map empty (consistent)
// with a status saying why, in three cases only: the medium fails or changes between the passes
// (kIoError; the second pass re-checks the CRC); the file repeats a block key, which a reader
// cannot see without memory and only a forged file with valid CRCs can do (kCorrupt); or the
// target's index geometry differs from the saved map's and runs out of probe length (kCapacity;
// use config_for() to avoid it). Saving and loading allocate nothing; loading uses about 5 KiB
// of stack.
#include <cstddef>
#include <cstdint>

#include "core/common/byte_stream.hpp"
#include "core/common/status.hpp"
#include "core/map/dynamic_map.hpp"
#include "hal/storage.hpp"

namespace revisit::map {

constexpr std::uint8_t kMapFileMagic[8] = {'R', 'V', 'M', 'A', 'P', '\r', '\n', 0x1A};
constexpr std::uint16_t kMapFileVersion = 2;
constexpr std::size_t kMapFileHeaderBytes = 96;
constexpr std::size_t kMapFileHeaderCrcOffset = 92;
constexpr std::size_t kMapFileBlockKeyBytes = 12;
constexpr std::size_t kMapFileMaskBytes = kBlockVoxels / 8;
constexpr std::size_t kMapFileBlockHeaderBytes = kMapFileBlockKeyBytes + kMapFileMaskBytes;
constexpr std::size_t kMapFileVoxelBytes = 6;
static_assert(kMapFileHeaderCrcOffset + 4 == kMapFileHeaderBytes, "header CRC ends the header");
static_assert(kMapFileBlockHeaderBytes == 76, "block record header: key + 512-bit mask");
static_assert(sizeof(Voxel) == kMapFileVoxelBytes, "a stored voxel is the whole 6-byte voxel");

// The decoded header of a map file.
struct MapFileHeader {
  std::uint16_t version = 0;
  float resolution_m = 0.0f;
  OccupancyParams params{};
  std::uint32_t session_counter = 0;
  std::uint32_t block_count = 0;
  std::uint32_t saved_capacity = 0;
  std::uint32_t saved_hash = 0;
  std::uint32_t saved_probe = 0;
  std::uint64_t known_voxels = 0;
  std::uint64_t payload_bytes = 0;
  std::uint32_t payload_crc = 0;
};

// Bytes save_map() writes for this map (header + payload).
std::uint64_t map_file_bytes(const DynamicMap& map);

// Writes the map to the sink, then syncs it. kNotInitialised; kWrongState inside a session
// (save between sessions); otherwise the sink's first error (kIoError).
Status save_map(const DynamicMap& map, ByteSink& sink);

// Crash-safe save as blob `name`: begin_write, write, commit_write. On any error the write is
// aborted and that error returned; the previous version of the blob stays current.
Status save_map(const DynamicMap& map, hal::Storage& storage, const char* name);

// Reads and checks the header only (magic, version, header CRC, reserved bytes): kTruncated,
// kCorrupt, kVersion, kIoError. Lets a tool size and configure a map before loading into it.
Status read_map_header(ByteSource& source, MapFileHeader& header);

// The config of the saved map as far as the file knows it: resolution, params, block capacity
// (at least block_count), hash slots and max probe; other fields default.
MapConfig config_for(const MapFileHeader& header);

// First pass only: checks the whole file against `target` without changing anything.
// kOk; kTruncated (ends early); kCorrupt (bad magic, CRC, structure, field or trailing bytes);
// kVersion; kInvalidArgument (resolution or occupancy params differ from target's);
// kCapacity (more blocks than target's capacity); kNotInitialised; kWrongState (target is in a
// session); kIoError. `header` (optional) receives the header when it could be read.
Status verify_map_file(ByteSource& source, const DynamicMap& target,
                       MapFileHeader* header = nullptr);

// Loads a map file into `map`, replacing its contents, blocks, session counter and counters
// (counters start from zero). The same bytes must be readable twice: `verify_pass` is read by
// verify_map_file(), `restore_pass` only if that succeeded. Statuses as verify_map_file().
Status load_map(DynamicMap& map, ByteSource& verify_pass, ByteSource& restore_pass);

// Loads blob `name` (opened twice). kNotFound if there is none.
Status load_map(DynamicMap& map, hal::Storage& storage, const char* name);

}  // namespace revisit::map
