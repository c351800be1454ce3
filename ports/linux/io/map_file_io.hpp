#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "core/map/dynamic_map.hpp"

namespace revisit::io {

// Saves the map as a .rvm file (core/map/map_file.hpp) so that a crash at any point leaves the
// previous file intact: writes PATH.tmp-PID, fsyncs it, renames it over PATH, fsyncs the folder.
bool save_map_file(const map::DynamicMap& map, const std::string& path, std::string* error);

// A map loaded from a .rvm file, with the memory it lives in.
struct LoadedMap {
  std::unique_ptr<std::uint8_t[]> memory;
  map::DynamicMap map;
};

// Reads the header, sizes a map for the file (config_for) plus `extra_blocks` of room to grow,
// and loads it (validated completely before the map is touched).
bool load_map_file(const std::string& path, std::uint32_t extra_blocks, LoadedMap* loaded,
                   std::string* error);

}  // namespace revisit::io
