#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "ports/linux/sim/world_parser.hpp"

namespace revisit::sim {

// The world files in ports/linux/worlds/*.world, compiled into the binary.
struct BuiltinWorld {
  const char* name;  // file name without ".world"
  const char* text;
};

const std::vector<BuiltinWorld>& builtin_worlds();
// nullptr if there is no built-in world of that name.
const BuiltinWorld* find_builtin_world(std::string_view name);

// A built-in world by name, else a world file by path. A missing or unreadable file gives one
// error "PATH: cannot read ..." (line 0).
WorldParseResult load_world(const std::string& name_or_path);

}  // namespace revisit::sim
