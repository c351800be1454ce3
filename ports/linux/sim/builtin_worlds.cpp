#include "ports/linux/sim/builtin_worlds.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace revisit::sim {

// Generated from ports/linux/worlds/*.world by embed_worlds.cmake.
extern const BuiltinWorld kBuiltinWorldTable[];
extern const std::size_t kBuiltinWorldCount;

const std::vector<BuiltinWorld>& builtin_worlds() {
  static const std::vector<BuiltinWorld> all(kBuiltinWorldTable,
                                             kBuiltinWorldTable + kBuiltinWorldCount);
  return all;
}

const BuiltinWorld* find_builtin_world(std::string_view name) {
  for (const BuiltinWorld& w : builtin_worlds()) {
    if (name == w.name) return &w;
  }
  return nullptr;
}

WorldParseResult load_world(const std::string& name_or_path) {
  if (const BuiltinWorld* w = find_builtin_world(name_or_path)) {
    return parse_world(w->text, std::string(w->name) + ".world");
  }
  std::ifstream in(name_or_path, std::ios::binary);
  if (!in) {
    WorldParseResult r;
    std::string why = errno != 0 ? std::strerror(errno) : "cannot open";
    r.errors.push_back(WorldError{
        name_or_path, 0, "cannot read world file (" + why + "); not a built-in world either"});
    return r;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_world(text.str(), name_or_path);
}

}  // namespace revisit::sim
