#pragma once
// hal::Storage on a directory of the host file system: blob NAME is the file DIR/NAME.
// A write goes to DIR/NAME.tmp; commit_write() fsyncs it, renames it over DIR/NAME (atomic on
// POSIX file systems) and fsyncs the directory, so after a crash at any point DIR/NAME is either
// the previous version or the new one, never a mix. A stale NAME.tmp left by a crash is simply
// overwritten by the next write.
#include <string>

#include "hal/storage.hpp"

namespace revisit::ports {

class FileStorage final : public hal::Storage {
 public:
  // The directory must exist; it is not created.
  explicit FileStorage(std::string directory);
  ~FileStorage();
  FileStorage(const FileStorage&) = delete;
  FileStorage& operator=(const FileStorage&) = delete;

  Status begin_write(const char* name, ByteSink** sink) override;
  Status commit_write() override;
  void abort_write() override;
  Status open_read(const char* name, ByteSource** source) override;
  void close_read() override;

  // Path of blob `name` (for tools and tests).
  std::string path_of(const char* name) const;

 private:
  struct Sink final : ByteSink {
    Status write(const void* data, std::size_t bytes) override;
    Status sync() override;
    int fd = -1;
    bool failed = false;
  };
  struct Source final : ByteSource {
    Status read(void* data, std::size_t bytes, std::size_t* got) override;
    int fd = -1;
  };

  std::string directory_;
  std::string writing_name_;
  Sink sink_;
  Source source_;
};

}  // namespace revisit::ports
