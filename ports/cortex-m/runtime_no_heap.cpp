// The C/C++ runtime pieces a heap-free, stdio-free image still needs. Each replaces a
// library version that would drag in newlib's stdio or allocator (abort -> signals,
// __assert_func -> fiprintf, the verbose terminate handler -> malloc).
#include <cstddef>
#include <new>

#include "ports/cortex-m/semihosting.hpp"

namespace {
// Distinct exit codes: 4 = runtime misuse (pure virtual call, delete without a heap), 5 = abort.
[[noreturn]] void die(const char* why, int code) {
  revisit::cortexm::semihost::write0(why);
  revisit::cortexm::semihost::exit(code);
}
}  // namespace

extern "C" {

void* __dso_handle = nullptr;

// Static destructors never run on the board (the firmware never returns), so registering
// them is a no-op; newlib's version keeps a list and can allocate for it.
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }

[[noreturn]] void __cxa_pure_virtual() { die("FAULT pure virtual function called\n", 4); }

[[noreturn]] void abort() { die("FAULT abort()\n", 5); }

[[noreturn]] void __assert_func(const char* file, int, const char*, const char* expression) {
  revisit::cortexm::semihost::write0("FAULT assertion failed: ");
  revisit::cortexm::semihost::write0(expression);
  revisit::cortexm::semihost::write0(" in ");
  die(file, 5);
}

}  // extern "C"

// Nothing is ever allocated, so nothing can be deleted; these exist because vtables of classes
// with virtual destructors name them. operator new is deliberately NOT defined: the library one
// calls malloc, which the link wraps to an undefined symbol, so any `new` fails the link.
void operator delete(void*) noexcept { die("FAULT operator delete without a heap\n", 4); }
void operator delete(void*, std::size_t) noexcept {
  die("FAULT operator delete without a heap\n", 4);
}
void operator delete[](void*) noexcept { die("FAULT operator delete[] without a heap\n", 4); }
void operator delete[](void*, std::size_t) noexcept {
  die("FAULT operator delete[] without a heap\n", 4);
}
