#pragma once
#include <cstddef>
#include <cstdint>

namespace revisit {

// Hands out aligned pieces of one caller-owned buffer, front to back, at init time only.
// Core objects take their fixed capacities from an arena; nothing is ever returned.
class MemoryArena {
 public:
  constexpr MemoryArena() = default;
  constexpr MemoryArena(void* buffer, std::size_t bytes)
      : base_(static_cast<std::uint8_t*>(buffer)), capacity_(bytes) {}

  // nullptr when the buffer is exhausted; the arena is unchanged then.
  void* take(std::size_t bytes, std::size_t alignment) {
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(base_) + used_;
    const std::uintptr_t aligned = (start + alignment - 1) & ~(std::uintptr_t{alignment} - 1);
    const std::size_t pad = static_cast<std::size_t>(aligned - start);
    if (base_ == nullptr || pad > capacity_ - used_ || bytes > capacity_ - used_ - pad) {
      return nullptr;
    }
    used_ += pad + bytes;
    return reinterpret_cast<void*>(aligned);
  }

  template <typename T>
  T* take_array(std::size_t count) {
    if (count > (~std::size_t{0}) / sizeof(T)) return nullptr;
    return static_cast<T*>(take(count * sizeof(T), alignof(T)));
  }

  std::size_t used() const { return used_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t remaining() const { return capacity_ - used_; }

 private:
  std::uint8_t* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
};

}  // namespace revisit
