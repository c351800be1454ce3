// Reset, vector table and fault reporting for the Cortex-M7 on QEMU mps2-an500.
#include <cstdint>

#include "ports/common/text_line.hpp"
#include "ports/cortex-m/semihosting.hpp"

extern "C" {
extern std::uint32_t __data_start[], __data_end[], __data_load[];
extern std::uint32_t __bss_start[], __bss_end[];
extern std::uint32_t __stack_top[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
// The firmware's main, called by its assembler name (C++ forbids calling ::main).
int revisit_firmware_main() __asm__("main");
void Reset_Handler();
void revisit_fault_entry();
void revisit_fault_report(const std::uint32_t* frame, std::uint32_t exc_return);
}

namespace {

namespace reg {
volatile std::uint32_t& at(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kCpacr = 0xE000ED88;  // coprocessor access (FPU enable)
constexpr std::uintptr_t kIcsr = 0xE000ED04;   // active exception number in bits 0..8
constexpr std::uintptr_t kCcr = 0xE000ED14;    // configuration: divide-by-zero trap
constexpr std::uintptr_t kShcsr = 0xE000ED24;  // enables for MemManage/BusFault/UsageFault
constexpr std::uintptr_t kCfsr = 0xE000ED28;
constexpr std::uintptr_t kHfsr = 0xE000ED2C;
constexpr std::uintptr_t kMmfar = 0xE000ED34;
constexpr std::uintptr_t kBfar = 0xE000ED38;
}  // namespace reg

// Exit status of a run that died in a fault handler (distinct from test failures, which exit 1).
constexpr int kFaultExitCode = 3;

const char* exception_name(std::uint32_t number) {
  switch (number) {
    case 2:
      return "NMI";
    case 3:
      return "HardFault";
    case 4:
      return "MemManage";
    case 5:
      return "BusFault";
    case 6:
      return "UsageFault";
    case 11:
      return "SVCall";
    case 14:
      return "PendSV";
    case 15:
      return "SysTick";
    default:
      return number >= 16 ? "IRQ" : "reserved exception";
  }
}

}  // namespace

// Every exception we do not expect lands here: report what and where, then end the run
// with a non-zero status so the ctest fails instead of hanging.
extern "C" void revisit_fault_report(const std::uint32_t* frame, std::uint32_t exc_return) {
  using revisit::port::TextLine;
  const std::uint32_t number = reg::at(reg::kIcsr) & 0x1FFu;
  TextLine line;
  line.text("FAULT ").text(exception_name(number)).text(" (exception ").dec(number).text(")");
  line.text(" pc=").hex32(frame[6]).text(" lr=").hex32(frame[5]).text(" xpsr=").hex32(frame[7]);
  line.text("\n");
  revisit::cortexm::semihost::write0(line.c_str());
  line.clear();
  line.text("      cfsr=").hex32(reg::at(reg::kCfsr)).text(" hfsr=").hex32(reg::at(reg::kHfsr));
  line.text(" mmfar=").hex32(reg::at(reg::kMmfar)).text(" bfar=").hex32(reg::at(reg::kBfar));
  line.text(" exc_return=").hex32(exc_return).text("\n");
  revisit::cortexm::semihost::write0(line.c_str());
  revisit::cortexm::semihost::exit(kFaultExitCode);
}

// Finds the stacked exception frame (main or process stack, per EXC_RETURN bit 2).
extern "C" __attribute__((naked)) void revisit_fault_entry() {
  __asm__ volatile(
      "tst lr, #4\n"
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "mov r1, lr\n"
      "b revisit_fault_report\n");
}

extern "C" void Reset_Handler() {
  // The FPU must be on before any floating-point instruction runs (CP10 and CP11 full access).
  reg::at(reg::kCpacr) |= (0xFu << 20);
  __asm__ volatile("dsb\n isb" ::: "memory");

  for (std::uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;

  // Report MemManage/BusFault/UsageFault under their own names instead of as HardFault, and
  // make integer division by zero a fault rather than a silent 0.
  reg::at(reg::kShcsr) |= (1u << 16) | (1u << 17) | (1u << 18);
  reg::at(reg::kCcr) |= (1u << 4);
  __asm__ volatile("dsb\n isb" ::: "memory");

  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  revisit::cortexm::semihost::exit(revisit_firmware_main());
}

// Handlers a firmware may provide (e.g. SysTick for the instruction counter); the weak
// defaults report the exception like a fault.
extern "C" __attribute__((weak, naked)) void SysTick_Handler() {
  __asm__ volatile("b revisit_fault_entry");
}
extern "C" __attribute__((weak, naked)) void SVC_Handler() {
  __asm__ volatile("b revisit_fault_entry");
}
extern "C" __attribute__((weak, naked)) void PendSV_Handler() {
  __asm__ volatile("b revisit_fault_entry");
}

namespace {
using Handler = void (*)();
constexpr int kExternalInterrupts = 32;  // mps2-an500 uses 32 external IRQ lines (UARTs, timers)
}  // namespace

// Word 0: initial stack pointer; then the handlers in exception-number order.
extern "C" __attribute__((section(".vectors"), used))
const Handler revisit_vector_table[16 + kExternalInterrupts] = {
    reinterpret_cast<Handler>(__stack_top),
    Reset_Handler,
    revisit_fault_entry,  // NMI
    revisit_fault_entry,  // HardFault
    revisit_fault_entry,  // MemManage
    revisit_fault_entry,  // BusFault
    revisit_fault_entry,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    SVC_Handler,
    revisit_fault_entry,  // DebugMonitor
    nullptr,
    PendSV_Handler,
    SysTick_Handler,
    // External interrupts: none are enabled; if one fires it is reported.
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
    revisit_fault_entry,
};
