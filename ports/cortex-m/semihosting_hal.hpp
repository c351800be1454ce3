#pragma once
// The HAL's Log, Clock and Storage on top of ARM semihosting (QEMU, or a debug probe on a
// real board). All objects are plain data and can be statics; nothing allocates.
#include <cstddef>
#include <cstdint>

#include "hal/clock.hpp"
#include "hal/log.hpp"
#include "hal/storage.hpp"

namespace revisit::cortexm {

// Writes "[level] message\n" to the host console. Messages longer than the line buffer are cut.
class SemihostingLog final : public hal::Log {
 public:
  void write(hal::LogLevel level, const char* message) override;
};

// Host elapsed time (SYS_ELAPSED / SYS_TICKFREQ): monotonic, microsecond resolution.
class SemihostingClock final : public hal::Clock {
 public:
  std::uint64_t now_us() const override;
};

// Blobs are host files "<directory>/<name>" (relative paths are relative to QEMU's working
// directory). A write goes to "<name>.new" and commit renames it over "<name>" (rename(2)
// replaces atomically on the host), so the previous version stays readable until the commit.
// Semihosting has no fsync: sync() is a no-op and durability is the host's close().
class SemihostingStorage final : public hal::Storage {
 public:
  // `directory` must outlive the storage; "" or nullptr means QEMU's working directory.
  explicit SemihostingStorage(const char* directory = "") : directory_(directory) {}

  Status begin_write(const char* name, ByteSink** sink) override;
  Status commit_write() override;
  void abort_write() override;
  Status open_read(const char* name, ByteSource** source) override;
  void close_read() override;

 private:
  static constexpr std::size_t kPathCapacity = 160;

  class FileSink final : public ByteSink {
   public:
    Status write(const void* data, std::size_t bytes) override;
    Status sync() override { return handle >= 0 ? Status::kOk : Status::kWrongState; }
    int handle = -1;
  };
  class FileSource final : public ByteSource {
   public:
    Status read(void* data, std::size_t bytes, std::size_t* got) override;
    int handle = -1;
  };

  // "<directory>/<name><suffix>" into `out`; false if it does not fit.
  bool make_path(char* out, const char* name, const char* suffix) const;

  const char* directory_;
  FileSink sink_;
  FileSource source_;
  char final_path_[kPathCapacity] = {};
  char temp_path_[kPathCapacity] = {};
};

}  // namespace revisit::cortexm
