// Smallest useful firmware: core code runs on the Cortex-M7 and its results are printed and
// checked from inside QEMU. Exit status 0 only if every check holds.
#include <cstdint>

#include "core/common/crc32.hpp"
#include "core/common/memory_arena.hpp"
#include "core/common/rng.hpp"
#include "ports/common/text_line.hpp"
#include "ports/cortex-m/semihosting.hpp"

namespace {

namespace sh = revisit::cortexm::semihost;
using revisit::port::TextLine;

int g_failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    ++g_failures;
    sh::write0("FAIL ");
    sh::write0(what);
    sh::write0("\n");
  }
}

alignas(16) std::uint8_t g_arena_buffer[4096];

}  // namespace

int main() {
  // The CRC-32 check value of "123456789" is part of the CRC's definition.
  const char kCheckInput[] = "123456789";
  const std::uint32_t crc = revisit::crc32(kCheckInput, sizeof kCheckInput - 1);
  check(crc == 0xCBF43926u, "crc32 check value");

  // splitmix64 is defined by 64-bit integer arithmetic; the sequence is printed so the host
  // run can be compared with this one.
  revisit::Rng rng(42);
  TextLine line;
  line.text("revisit firmware: crc32(\"123456789\")=").hex32(crc).text(" rng(42):");
  for (int i = 0; i < 3; ++i) line.text(" ").hex(rng.next_u64(), 16);
  line.text("\n");
  sh::write0(line.c_str());

  // Floats through the hard-float ABI: uniform01 has 24 random bits, so scaling back is exact.
  revisit::Rng frng(7);
  for (int i = 0; i < 100; ++i) {
    revisit::Rng copy = frng;
    const float u = frng.uniform01();
    check(static_cast<std::uint64_t>(u * 16777216.0f) == (copy.next_u64() >> 40),
          "uniform01 exact");
  }

  revisit::MemoryArena arena(g_arena_buffer, sizeof g_arena_buffer);
  check(arena.take_array<std::uint64_t>(100) != nullptr, "arena take");
  check(arena.take_array<std::uint64_t>(1000) == nullptr, "arena refuses oversize");

  line.clear();
  line.text("revisit firmware: ")
      .text(g_failures == 0 ? "all checks passed" : "CHECKS FAILED")
      .text("\n");
  sh::write0(line.c_str());
  return g_failures == 0 ? 0 : 1;
}
