#pragma once
// A GainEvaluator with its own arena, for the gain tests.
#include <vector>

#include "core/common/memory_arena.hpp"
#include "core/explore/gain.hpp"

namespace revisit::test {

struct Evaluator {
  explicit Evaluator(const explore::GainConfig& c, float res = 0.1f)
      : buffer(explore::GainEvaluator::required_bytes(c, res)),
        arena(buffer.data(), buffer.size()) {
    status = gain.init(c, res, arena);
  }
  std::vector<unsigned char> buffer;
  MemoryArena arena;
  explore::GainEvaluator gain;
  Status status;
};

}  // namespace revisit::test
