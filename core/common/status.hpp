#pragma once
#include <cstdint>

namespace revisit {

// Every fallible core call returns one of these; nothing in core throws.
enum class Status : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  // a parameter outside its documented range (NaN, zero size, ...)
  kOutOfBounds,      // a coordinate outside the representable extent
  kCapacity,         // a fixed pool, arena or buffer is full; the call did what fitted
  kNotInitialised,   // init() has not succeeded yet
  kWrongState,       // e.g. end_session() without begin_session()
  kNotFound,         // a query found nothing (no path, no such key)
  kTruncated,        // an input stream ended early
  kCorrupt,          // a checksum or structural check failed
  kVersion,          // a file from an unsupported format version
  kIoError,          // the storage below failed
};

// Short stable name for logs and CLI messages.
constexpr const char* status_name(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kOutOfBounds: return "out of bounds";
    case Status::kCapacity: return "capacity exhausted";
    case Status::kNotInitialised: return "not initialised";
    case Status::kWrongState: return "wrong state";
    case Status::kNotFound: return "not found";
    case Status::kTruncated: return "truncated input";
    case Status::kCorrupt: return "corrupt input";
    case Status::kVersion: return "unsupported version";
    case Status::kIoError: return "i/o error";
  }
  return "unknown status";
}

}  // namespace revisit
