#pragma once
#include "core/common/byte_stream.hpp"
#include "core/common/status.hpp"

namespace revisit::hal {

// Named blobs (e.g. "map") on a persistent medium. Writing is transactional: the previous
// version of a blob stays readable until commit_write() returns kOk, so a crash or power loss
// mid-write never loses the last good copy. At most one writer and one reader are open at a
// time; the sink/source belong to the storage and are valid until commit/abort/close.
// Names are short NUL-terminated ASCII ([A-Za-z0-9_.-], at most 31 characters).
class Storage {
 public:
  // Starts a new version of `name`. kInvalidArgument for a bad name, kWrongState if a writer
  // is already open, kIoError if the medium refused.
  virtual Status begin_write(const char* name, ByteSink** sink) = 0;
  // Syncs the new version and makes it the current one atomically.
  virtual Status commit_write() = 0;
  // Drops the new version; the previous one stays current.
  virtual void abort_write() = 0;

  // Opens the current version of `name`; kNotFound if there is none.
  virtual Status open_read(const char* name, ByteSource** source) = 0;
  virtual void close_read() = 0;

 protected:
  ~Storage() = default;
};

// Shared check for the name rule above, so every port rejects the same names.
inline bool is_valid_blob_name(const char* name) {
  if (name == nullptr || name[0] == '\0') return false;
  int length = 0;
  for (const char* c = name; *c != '\0'; ++c) {
    const bool ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                    (*c >= '0' && *c <= '9') || *c == '_' || *c == '.' || *c == '-';
    if (!ok || ++length > 31) return false;
  }
  return true;
}

}  // namespace revisit::hal
