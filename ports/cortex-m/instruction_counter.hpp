#pragma once
#include <cstdint>

namespace revisit::cortexm {

// Counts processor clock cycles with SysTick (24-bit, reloaded, wraps counted in its
// interrupt). QEMU does not model the DWT cycle counter, but under `-icount shift=0` every
// instruction advances virtual time by 1 ns and SysTick runs from that virtual time, so
// cycles convert into executed instructions exactly up to one SysTick period (see
// instructions()). On a real board it measures cycles.
class InstructionCounter {
 public:
  // Starts SysTick and takes over its interrupt (defines SysTick_Handler).
  static void start();
  // Processor clock cycles since start(), monotonic.
  static std::uint64_t cycles();
  // Instructions executed under QEMU -icount shift=0, from cycles: 1 ns per instruction at
  // the board's 25 MHz clock, i.e. 40 instructions per cycle; resolution 40 instructions.
  static std::uint64_t instructions() { return cycles() * kInstructionsPerCycle; }

  static constexpr std::uint32_t kCpuHz = 25000000;  // mps2 SYSCLK
  static constexpr std::uint64_t kInstructionsPerCycle = 1000000000ull / kCpuHz;
};

}  // namespace revisit::cortexm
