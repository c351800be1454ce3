#include <gtest/gtest.h>

#include <cstdint>

#include "core/common/memory_arena.hpp"

namespace {

TEST(MemoryArena, HandsOutAlignedNonOverlappingPieces) {
  alignas(16) std::uint8_t buffer[256];
  revisit::MemoryArena arena(buffer, sizeof(buffer));
  auto* a = static_cast<std::uint8_t*>(arena.take(3, 1));
  auto* b = static_cast<std::uint8_t*>(arena.take(8, 8));
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b) % 8, 0u);
  EXPECT_GE(b, a + 3);
  EXPECT_EQ(arena.used(), 16u);
}

TEST(MemoryArena, ExhaustionReturnsNullAndKeepsState) {
  alignas(8) std::uint8_t buffer[32];
  revisit::MemoryArena arena(buffer, sizeof(buffer));
  ASSERT_NE(arena.take(24, 8), nullptr);
  EXPECT_EQ(arena.take(16, 8), nullptr);
  EXPECT_EQ(arena.used(), 24u);
  EXPECT_NE(arena.take(8, 8), nullptr);
  EXPECT_EQ(arena.remaining(), 0u);
}

TEST(MemoryArena, TakeArrayRejectsOverflowingCounts) {
  alignas(8) std::uint8_t buffer[64];
  revisit::MemoryArena arena(buffer, sizeof(buffer));
  EXPECT_EQ(arena.take_array<std::uint64_t>(~std::size_t{0} / 4), nullptr);
  EXPECT_EQ(arena.used(), 0u);
}

TEST(MemoryArena, DefaultArenaGivesNothing) {
  revisit::MemoryArena arena;
  EXPECT_EQ(arena.take(1, 1), nullptr);
}

}  // namespace
