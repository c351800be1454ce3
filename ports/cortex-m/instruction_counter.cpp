#include "ports/cortex-m/instruction_counter.hpp"

namespace revisit::cortexm {
namespace {

volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kSysTickCsr = 0xE000E010;
constexpr std::uintptr_t kSysTickRvr = 0xE000E014;
constexpr std::uintptr_t kSysTickCvr = 0xE000E018;
constexpr std::uintptr_t kIcsr = 0xE000ED04;
constexpr std::uint32_t kPendSysTick = 1u << 26;
constexpr std::uint32_t kReload = 0x00FFFFFF;

volatile std::uint32_t g_wraps = 0;

}  // namespace

void InstructionCounter::start() {
  reg(kSysTickCsr) = 0;
  reg(kSysTickRvr) = kReload;
  reg(kSysTickCvr) = 0;
  g_wraps = 0;
  reg(kSysTickCsr) = 0x7;  // enable, interrupt on wrap, processor clock
}

std::uint64_t InstructionCounter::cycles() {
  // Re-read until no wrap was counted in between, so high and low parts belong together.
  std::uint32_t wraps, value;
  bool pending;
  do {
    wraps = g_wraps;
    value = reg(kSysTickCvr);
    pending = (reg(kIcsr) & kPendSysTick) != 0;
  } while (wraps != g_wraps);
  // From enable the counter reads 0, then R, R-1, ..., 1, 0 (wrap interrupt), R, ...: each
  // period is R+1 cycles. A wrap whose interrupt is still pending (the handler has not run
  // yet) shows as 0 or a just-reloaded value: count it here.
  if (pending && (value == 0 || value > kReload / 2)) ++wraps;
  const std::uint64_t whole_periods = std::uint64_t{wraps} * (std::uint64_t{kReload} + 1);
  return value == 0 ? whole_periods : whole_periods + (kReload - value) + 1;
}

}  // namespace revisit::cortexm

extern "C" void SysTick_Handler() { revisit::cortexm::g_wraps = revisit::cortexm::g_wraps + 1; }
