// Control for the fault handlers: an integer division by zero (trapped, see startup.cpp) must
// be reported as a UsageFault and end the run with status 3 instead of hanging.
#include <cstdint>

#include "ports/cortex-m/semihosting.hpp"

namespace {
volatile std::uint32_t g_zero = 0;
}

int main() {
  revisit::cortexm::semihost::write0("control_fault: dividing by zero\n");
  volatile std::uint32_t q = 100u / g_zero;
  return static_cast<int>(q);
}
