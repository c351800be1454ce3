#include "ports/cortex-m/semihosting_hal.hpp"

#include "ports/common/text_line.hpp"
#include "ports/cortex-m/semihosting.hpp"

namespace revisit::cortexm {

void SemihostingLog::write(hal::LogLevel level, const char* message) {
  port::TextLine line;
  line.text("[").text(hal::log_level_name(level)).text("] ").text(message).text("\n");
  semihost::write0(line.c_str());
}

std::uint64_t SemihostingClock::now_us() const {
  const std::uint64_t ticks = semihost::elapsed_ticks();
  const std::uint64_t hz = semihost::tick_frequency_hz();
  if (hz == 0) return 0;
  // Split so that ticks * 1e6 cannot overflow for any realistic run length.
  return (ticks / hz) * 1000000u + (ticks % hz) * 1000000u / hz;
}

bool SemihostingStorage::make_path(char* out, const char* name, const char* suffix) const {
  std::size_t n = 0;
  auto append = [&](const char* s) {
    for (; *s != '\0'; ++s) {
      if (n + 1 >= kPathCapacity) return false;
      out[n++] = *s;
    }
    return true;
  };
  const bool has_directory = directory_ != nullptr && directory_[0] != '\0';
  const bool ok =
      (!has_directory || (append(directory_) && append("/"))) && append(name) && append(suffix);
  out[n] = '\0';
  return ok;
}

Status SemihostingStorage::begin_write(const char* name, ByteSink** sink) {
  if (!hal::is_valid_blob_name(name) || sink == nullptr) return Status::kInvalidArgument;
  if (sink_.handle >= 0) return Status::kWrongState;
  if (!make_path(final_path_, name, "") || !make_path(temp_path_, name, ".new")) {
    return Status::kInvalidArgument;
  }
  sink_.handle = semihost::open(temp_path_, semihost::OpenMode::kWriteBinary);
  if (sink_.handle < 0) return Status::kIoError;
  *sink = &sink_;
  return Status::kOk;
}

Status SemihostingStorage::commit_write() {
  if (sink_.handle < 0) return Status::kWrongState;
  const int closed = semihost::close(sink_.handle);
  sink_.handle = -1;
  if (closed != 0 || semihost::rename(temp_path_, final_path_) != 0) {
    semihost::remove(temp_path_);
    return Status::kIoError;
  }
  return Status::kOk;
}

void SemihostingStorage::abort_write() {
  if (sink_.handle < 0) return;
  semihost::close(sink_.handle);
  sink_.handle = -1;
  semihost::remove(temp_path_);
}

Status SemihostingStorage::open_read(const char* name, ByteSource** source) {
  if (!hal::is_valid_blob_name(name) || source == nullptr) return Status::kInvalidArgument;
  if (source_.handle >= 0) return Status::kWrongState;
  char path[kPathCapacity];
  if (!make_path(path, name, "")) return Status::kInvalidArgument;
  source_.handle = semihost::open(path, semihost::OpenMode::kReadBinary);
  if (source_.handle < 0) return Status::kNotFound;
  *source = &source_;
  return Status::kOk;
}

void SemihostingStorage::close_read() {
  if (source_.handle < 0) return;
  semihost::close(source_.handle);
  source_.handle = -1;
}

Status SemihostingStorage::FileSink::write(const void* data, std::size_t bytes) {
  if (handle < 0) return Status::kWrongState;
  return semihost::write(handle, data, bytes) == 0 ? Status::kOk : Status::kIoError;
}

Status SemihostingStorage::FileSource::read(void* data, std::size_t bytes, std::size_t* got) {
  if (got == nullptr) return Status::kInvalidArgument;
  *got = 0;
  if (handle < 0) return Status::kWrongState;
  const long not_read = semihost::read(handle, data, bytes);
  if (not_read < 0 || static_cast<std::size_t>(not_read) > bytes) return Status::kIoError;
  *got = bytes - static_cast<std::size_t>(not_read);
  return Status::kOk;
}

}  // namespace revisit::cortexm
