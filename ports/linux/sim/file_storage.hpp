#pragma once
#include <cstdio>
#include <string>

#include "hal/storage.hpp"

namespace revisit::sim {

// hal::Storage on a POSIX folder: blob NAME is the file DIR/NAME. A write goes to DIR/NAME.tmp;
// commit_write() flushes and fsyncs it, renames it over DIR/NAME (atomic on POSIX) and fsyncs
// the folder, so a crash at any point leaves either the old or the new version readable.
class FileStorage final : public hal::Storage {
 public:
  explicit FileStorage(std::string dir) : dir_(std::move(dir)) {}
  ~FileStorage();
  FileStorage(const FileStorage&) = delete;
  FileStorage& operator=(const FileStorage&) = delete;

  Status begin_write(const char* name, ByteSink** sink) override;
  Status commit_write() override;
  void abort_write() override;
  Status open_read(const char* name, ByteSource** source) override;
  void close_read() override;

  std::string path_of(const char* name) const { return dir_ + "/" + name; }

 private:
  class Sink final : public ByteSink {
   public:
    std::FILE* file = nullptr;
    bool failed = false;
    Status write(const void* data, std::size_t bytes) override;
    Status sync() override;
  };
  class Source final : public ByteSource {
   public:
    std::FILE* file = nullptr;
    Status read(void* data, std::size_t bytes, std::size_t* got) override;
  };

  std::string dir_;
  std::string writing_;  // blob name being written, "" if none
  Sink sink_;
  Source source_;
};

}  // namespace revisit::sim
