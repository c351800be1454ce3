#pragma once
#include <cstddef>

namespace revisit::test {

// Counts every heap allocation (operator new, malloc, calloc, realloc) made by this process
// while at least one AllocationScope is alive. Link revisit_test_support to get the hooks.
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  // Allocations seen since this scope began.
  std::size_t count() const;

 private:
  std::size_t start_;
};

// Total allocations counted while any scope was open (for diagnostics).
std::size_t allocations_counted();

}  // namespace revisit::test
