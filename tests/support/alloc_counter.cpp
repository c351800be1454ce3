// Allocation counting for the "no heap after init" tests. Two mechanisms, chosen at build time:
// sanitizer builds ask the sanitizer runtime for malloc hooks (it owns malloc there); plain
// builds replace malloc/calloc/realloc and forward to glibc's internal entry points. Operator
// new is replaced in both, so a std::vector::push_back is seen either way.
#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define REVISIT_SANITIZER_HOOKS 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define REVISIT_SANITIZER_HOOKS 1
#endif

namespace {
std::atomic<std::size_t> g_count{0};
std::atomic<int> g_open_scopes{0};

inline void note_allocation() {
  if (g_open_scopes.load(std::memory_order_relaxed) > 0) {
    g_count.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

#if defined(REVISIT_SANITIZER_HOOKS)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) { note_allocation(); }
void on_free(const volatile void*) {}
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  note_allocation();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

#if !defined(REVISIT_SANITIZER_HOOKS)
// operator new goes through malloc, so it is counted there once. (Sanitizer runtimes own
// operator new and report it through the same hooks.)
void* operator new(std::size_t n) {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace revisit::test {

AllocationScope::AllocationScope() : start_(g_count.load()) { g_open_scopes.fetch_add(1); }
AllocationScope::~AllocationScope() { g_open_scopes.fetch_sub(1); }
std::size_t AllocationScope::count() const { return g_count.load() - start_; }
std::size_t allocations_counted() { return g_count.load(); }

}  // namespace revisit::test
