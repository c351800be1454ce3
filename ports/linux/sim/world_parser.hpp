#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "ports/linux/sim/world.hpp"

namespace revisit::sim {

// One problem in a world file; text() is "file:line: message", or "file: message" for line 0.
struct WorldError {
  std::string file;
  int line = 0;  // 0: the whole file (it cannot be read)
  std::string message;
  std::string text() const;
};

// World file format (plain text, metres, one statement per line, '#' starts a comment):
//   world NAME                                   optional, at most once
//   home X Y Z                                   at most once; default 0 0 1
//   box NAME XMIN YMIN ZMIN XMAX YMAX ZMAX [dynamic [p=P]]   solid; dynamic default p=0.5
//   region NAME XMIN YMIN ZMIN XMAX YMAX ZMAX    a named part of the world for metrics
// NAME is [A-Za-z0-9_.-]{1,64} and unique among boxes and among regions. Numbers are decimal
// (digits, sign, '.', exponent), finite, |v| <= 10000. A box or region needs min < max on every
// axis; 0 <= P <= 1. The home position must not lie inside any box.
// Every bad line is reported (parsing goes on after an error); any error means no world.
// Safe on arbitrary bytes (fuzz target): never throws, never reads out of bounds.
struct WorldParseResult {
  bool ok = false;
  World world;
  std::vector<WorldError> errors;
};

WorldParseResult parse_world(std::string_view text, const std::string& file_name);

}  // namespace revisit::sim
