// Calibration of the instruction counter: a loop of exactly 2 instructions per iteration
// (subs + bne), measured with the SysTick counter. Under qemu-system-arm -icount shift=0 the
// reported count must match 2 x iterations (to the counter's 40-instruction resolution plus the
// few instructions around the loop); the footprint report checks it.
#include <cstdint>

#include "ports/common/text_line.hpp"
#include "ports/cortex-m/instruction_counter.hpp"
#include "ports/cortex-m/semihosting.hpp"

int main() {
  constexpr std::uint32_t kIterations = 1000000;
  revisit::cortexm::InstructionCounter::start();
  const std::uint64_t before = revisit::cortexm::InstructionCounter::instructions();
  std::uint32_t n = kIterations;
  __asm__ volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(n)
      :
      : "cc");
  const std::uint64_t after = revisit::cortexm::InstructionCounter::instructions();
  revisit::port::TextLine line;
  line.text("calibration expected=").dec(std::uint64_t{2} * kIterations).text(" measured=");
  line.dec(after - before).text("\n");
  revisit::cortexm::semihost::write0(line.c_str());
  return 0;
}
