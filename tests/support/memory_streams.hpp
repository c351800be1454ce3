#pragma once
// In-memory ByteSink / ByteSource doubles for persistence tests and fuzzers (header-only, so that
// fuzz targets can use them without the gtest support library).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/common/byte_stream.hpp"

namespace revisit::test {

// Appends to a vector (allocates: not for no-allocation tests).
class VectorSink final : public ByteSink {
 public:
  Status write(const void* data, std::size_t n) override {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + n);
    return Status::kOk;
  }
  Status sync() override {
    ++syncs;
    return Status::kOk;
  }
  std::vector<std::uint8_t> bytes;
  int syncs = 0;
};

// Writes into caller memory; kIoError (after filling what fits) when it is full. Allocates nothing.
class FixedSink final : public ByteSink {
 public:
  FixedSink(std::uint8_t* buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {}
  Status write(const void* data, std::size_t n) override {
    const std::size_t fits = std::min(n, capacity_ - used_);
    std::memcpy(buffer_ + used_, data, fits);
    used_ += fits;
    return fits == n ? Status::kOk : Status::kIoError;
  }
  Status sync() override { return Status::kOk; }
  std::size_t used() const { return used_; }

 private:
  std::uint8_t* buffer_;
  std::size_t capacity_;
  std::size_t used_ = 0;
};

// Reads caller memory front to back, at most `chunk` bytes per call (to exercise short reads).
class SpanSource final : public ByteSource {
 public:
  SpanSource(const std::uint8_t* data, std::size_t size, std::size_t chunk = ~std::size_t{0})
      : data_(data), size_(size), chunk_(chunk == 0 ? 1 : chunk) {}
  explicit SpanSource(const std::vector<std::uint8_t>& v, std::size_t chunk = ~std::size_t{0})
      : SpanSource(v.data(), v.size(), chunk) {}
  Status read(void* out, std::size_t n, std::size_t* got) override {
    const std::size_t take = std::min({n, size_ - pos_, chunk_});
    if (take > 0) std::memcpy(out, data_ + pos_, take);
    pos_ += take;
    *got = take;
    return Status::kOk;
  }
  std::size_t position() const { return pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t chunk_;
  std::size_t pos_ = 0;
};

}  // namespace revisit::test
