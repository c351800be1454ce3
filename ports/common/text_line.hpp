#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace revisit::port {

// One line of text in a fixed buffer, formatted without stdio (firmware images must not pull
// in newlib's printf, which allocates). Host and firmware both print scenario results through
// it, so their lines compare byte for byte. Overlong content is cut, never overflows.
class TextLine {
 public:
  static constexpr std::size_t kCapacity = 200;

  TextLine& text(const char* s) {
    while (*s != '\0') put(*s++);
    return *this;
  }
  // Any integer type, in decimal (int32_t is `long` on arm-none-eabi, so no fixed overloads).
  template <typename Int>
  TextLine& dec(Int v) {
    static_assert(std::is_integral<Int>::value, "dec() formats integers");
    if constexpr (std::is_signed<Int>::value) {
      if (v < 0) {
        put('-');
        return unsigned_dec(std::uint64_t{0} - static_cast<std::uint64_t>(v));
      }
    }
    return unsigned_dec(static_cast<std::uint64_t>(v));
  }
  // Zero-padded hexadecimal with exactly `digits` digits (lowest ones kept).
  TextLine& hex(std::uint64_t v, int digits) {
    for (int i = digits - 1; i >= 0; --i) put("0123456789abcdef"[(v >> (4 * i)) & 0xFu]);
    return *this;
  }
  TextLine& hex32(std::uint32_t v) { return hex(v, 8); }
  // A float as its exact IEEE-754 bit pattern: the form compared between platforms.
  TextLine& bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return hex32(u);
  }
  // A float for people, rounded to `decimals` (<= 6) places; not used for comparisons.
  TextLine& fixed(float f, int decimals) {
    if (f != f) return text("nan");
    if (f < 0.0f) {
      put('-');
      f = -f;
    }
    std::uint64_t scale = 1;
    for (int i = 0; i < decimals; ++i) scale *= 10;
    if (f > 1e12f) return text("huge");
    const auto scaled = static_cast<std::uint64_t>(f * static_cast<float>(scale) + 0.5f);
    unsigned_dec(scaled / scale);
    if (decimals > 0) {
      put('.');
      std::uint64_t frac = scaled % scale;
      for (std::uint64_t d = scale / 10; d > 0; d /= 10) {
        put(static_cast<char>('0' + (frac / d) % 10));
      }
    }
    return *this;
  }

  const char* c_str() const { return buffer_; }
  std::size_t size() const { return size_; }
  void clear() {
    size_ = 0;
    buffer_[0] = '\0';
  }

 private:
  TextLine& unsigned_dec(std::uint64_t v) {
    char digits[20];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (n > 0) put(digits[--n]);
    return *this;
  }
  void put(char c) {
    if (size_ + 1 < kCapacity) {
      buffer_[size_++] = c;
      buffer_[size_] = '\0';
    }
  }

  char buffer_[kCapacity] = {};
  std::size_t size_ = 0;
};

}  // namespace revisit::port
