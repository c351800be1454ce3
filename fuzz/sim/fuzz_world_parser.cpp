// Bytes in -> a world or file:line errors out; never a crash, a hang or an inconsistent result.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "ports/linux/sim/world_parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const revisit::sim::WorldParseResult r = revisit::sim::parse_world(text, "fuzz.world");
  if (r.ok != r.errors.empty()) std::abort();
  for (const revisit::sim::WorldError& e : r.errors) {
    if (e.line < 1 || e.message.empty()) std::abort();
  }
  if (r.ok) {
    // Accepted worlds satisfy the documented invariants.
    for (const revisit::sim::WorldBox& b : r.world.boxes) {
      if (!b.min.allFinite() || !b.max.allFinite()) std::abort();
      if (!(b.min.array() < b.max.array()).all()) std::abort();
      if (!(b.presence >= 0.0 && b.presence <= 1.0)) std::abort();
    }
    if (r.world.present.size() != r.world.boxes.size()) std::abort();
  }
  return 0;
}
