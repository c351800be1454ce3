#include "ports/linux/sim/file_storage.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace revisit::sim {
namespace {

bool fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

FileStorage::~FileStorage() {
  abort_write();
  close_read();
}

Status FileStorage::Sink::write(const void* data, std::size_t bytes) {
  if (file == nullptr || failed) return Status::kIoError;
  if (bytes > 0 && std::fwrite(data, 1, bytes, file) != bytes) {
    failed = true;
    return Status::kIoError;
  }
  return Status::kOk;
}

Status FileStorage::Sink::sync() {
  if (file == nullptr || failed) return Status::kIoError;
  if (std::fflush(file) != 0 || ::fsync(::fileno(file)) != 0) {
    failed = true;
    return Status::kIoError;
  }
  return Status::kOk;
}

Status FileStorage::Source::read(void* data, std::size_t bytes, std::size_t* got) {
  if (got != nullptr) *got = 0;
  if (file == nullptr) return Status::kIoError;
  const std::size_t n = std::fread(data, 1, bytes, file);
  if (got != nullptr) *got = n;
  return std::ferror(file) ? Status::kIoError : Status::kOk;
}

Status FileStorage::begin_write(const char* name, ByteSink** sink) {
  if (!hal::is_valid_blob_name(name) || sink == nullptr) return Status::kInvalidArgument;
  if (!writing_.empty()) return Status::kWrongState;
  sink_.file = std::fopen((path_of(name) + ".tmp").c_str(), "wb");
  sink_.failed = false;
  if (sink_.file == nullptr) return Status::kIoError;
  writing_ = name;
  *sink = &sink_;
  return Status::kOk;
}

Status FileStorage::commit_write() {
  if (writing_.empty()) return Status::kWrongState;
  const std::string final_path = path_of(writing_.c_str());
  const std::string tmp_path = final_path + ".tmp";
  bool ok = sink_.sync() == Status::kOk;
  ok = std::fclose(sink_.file) == 0 && ok;
  sink_.file = nullptr;
  ok = ok && std::rename(tmp_path.c_str(), final_path.c_str()) == 0;
  ok = ok && fsync_path(dir_, O_RDONLY | O_DIRECTORY);
  if (!ok) std::remove(tmp_path.c_str());
  writing_.clear();
  return ok ? Status::kOk : Status::kIoError;
}

void FileStorage::abort_write() {
  if (writing_.empty()) return;
  if (sink_.file != nullptr) std::fclose(sink_.file);
  sink_.file = nullptr;
  std::remove((path_of(writing_.c_str()) + ".tmp").c_str());
  writing_.clear();
}

Status FileStorage::open_read(const char* name, ByteSource** source) {
  if (!hal::is_valid_blob_name(name) || source == nullptr) return Status::kInvalidArgument;
  if (source_.file != nullptr) return Status::kWrongState;
  source_.file = std::fopen(path_of(name).c_str(), "rb");
  if (source_.file == nullptr) return Status::kNotFound;
  *source = &source_;
  return Status::kOk;
}

void FileStorage::close_read() {
  if (source_.file != nullptr) std::fclose(source_.file);
  source_.file = nullptr;
}

}  // namespace revisit::sim
