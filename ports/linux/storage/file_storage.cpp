#include "ports/linux/storage/file_storage.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace revisit::ports {

FileStorage::FileStorage(std::string directory) : directory_(std::move(directory)) {}

FileStorage::~FileStorage() {
  abort_write();
  close_read();
}

std::string FileStorage::path_of(const char* name) const { return directory_ + "/" + name; }

Status FileStorage::begin_write(const char* name, ByteSink** sink) {
  if (!hal::is_valid_blob_name(name) || sink == nullptr) return Status::kInvalidArgument;
  if (sink_.fd >= 0) return Status::kWrongState;
  const std::string tmp = path_of(name) + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::kIoError;
  sink_.fd = fd;
  sink_.failed = false;
  writing_name_ = name;
  *sink = &sink_;
  return Status::kOk;
}

Status FileStorage::Sink::write(const void* data, std::size_t bytes) {
  if (fd < 0 || failed) return Status::kIoError;
  const auto* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      failed = true;
      return Status::kIoError;
    }
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return Status::kOk;
}

Status FileStorage::Sink::sync() {
  if (fd < 0 || failed) return Status::kIoError;
  if (::fsync(fd) != 0) {
    failed = true;
    return Status::kIoError;
  }
  return Status::kOk;
}

Status FileStorage::commit_write() {
  if (sink_.fd < 0) return Status::kWrongState;
  const std::string final_path = path_of(writing_name_.c_str());
  const std::string tmp = final_path + ".tmp";
  bool ok = !sink_.failed && ::fsync(sink_.fd) == 0;
  ok = (::close(sink_.fd) == 0) && ok;
  sink_.fd = -1;
  if (ok) ok = ::rename(tmp.c_str(), final_path.c_str()) == 0;
  if (!ok) {
    ::unlink(tmp.c_str());
    return Status::kIoError;
  }
  // The rename is durable once the directory entry is.
  const int dir = ::open(directory_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return Status::kOk;
}

void FileStorage::abort_write() {
  if (sink_.fd < 0) return;
  ::close(sink_.fd);
  sink_.fd = -1;
  ::unlink((path_of(writing_name_.c_str()) + ".tmp").c_str());
}

Status FileStorage::open_read(const char* name, ByteSource** source) {
  if (!hal::is_valid_blob_name(name) || source == nullptr) return Status::kInvalidArgument;
  if (source_.fd >= 0) return Status::kWrongState;
  const int fd = ::open(path_of(name).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? Status::kNotFound : Status::kIoError;
  source_.fd = fd;
  *source = &source_;
  return Status::kOk;
}

Status FileStorage::Source::read(void* data, std::size_t bytes, std::size_t* got) {
  *got = 0;
  if (fd < 0) return Status::kIoError;
  for (;;) {
    const ssize_t n = ::read(fd, data, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Status::kIoError;
    *got = static_cast<std::size_t>(n);
    return Status::kOk;
  }
}

void FileStorage::close_read() {
  if (source_.fd < 0) return;
  ::close(source_.fd);
  source_.fd = -1;
}

}  // namespace revisit::ports
