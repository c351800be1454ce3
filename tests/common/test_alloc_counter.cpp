#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "tests/support/alloc_counter.hpp"

namespace {

TEST(AllocationScope, SeesVectorPushBack) {
  revisit::test::AllocationScope scope;
  std::vector<int> v;
  v.push_back(1);
  EXPECT_GE(scope.count(), 1u);
}

TEST(AllocationScope, SeesMallocCallocRealloc) {
  revisit::test::AllocationScope scope;
  // volatile: the compiler may otherwise elide an allocation whose result is unused.
  void* volatile a = std::malloc(16);
  const std::size_t after_malloc = scope.count();
  void* volatile b = std::calloc(4, 4);
  const std::size_t after_calloc = scope.count();
  a = std::realloc(a, 64);
  const std::size_t after_realloc = scope.count();
  std::free(a);
  std::free(b);
  EXPECT_EQ(after_malloc, 1u);
  EXPECT_EQ(after_calloc, 2u);
  EXPECT_EQ(after_realloc, 3u);
}

TEST(AllocationScope, SeesOperatorNew) {
  revisit::test::AllocationScope scope;
  auto p = std::make_unique<long>(7);
  EXPECT_EQ(scope.count(), 1u);
  EXPECT_EQ(*p, 7);
}

TEST(AllocationScope, CountsNothingForStackWork) {
  revisit::test::AllocationScope scope;
  volatile int sum = 0;
  for (int i = 0; i < 100; ++i) sum = sum + i;
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(sum, 4950);
}

}  // namespace
