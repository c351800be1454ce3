#pragma once
#include <cstddef>

#include "core/common/status.hpp"

namespace revisit {

// Where core writes a serialised object (a map file). The Storage HAL hands these out for a
// named blob; tests use in-memory and fault-injecting implementations.
class ByteSink {
 public:
  // Appends bytes; kIoError if the medium refused (some bytes may have been written).
  virtual Status write(const void* data, std::size_t bytes) = 0;
  // Makes everything written so far durable.
  virtual Status sync() = 0;

 protected:
  ~ByteSink() = default;
};

// Where core reads a serialised object from, front to back.
class ByteSource {
 public:
  // Reads up to `bytes`; *got receives the count (0 at end). kIoError if the medium failed.
  virtual Status read(void* data, std::size_t bytes, std::size_t* got) = 0;

 protected:
  ~ByteSource() = default;
};

}  // namespace revisit
