#include "ports/linux/io/map_file_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/map/map_file.hpp"

namespace revisit::io {
namespace {

class FileSink final : public ByteSink {
 public:
  explicit FileSink(std::FILE* f) : f_(f) {}
  Status write(const void* data, std::size_t bytes) override {
    return std::fwrite(data, 1, bytes, f_) == bytes ? Status::kOk : Status::kIoError;
  }
  Status sync() override {
    if (std::fflush(f_) != 0 || ::fsync(::fileno(f_)) != 0) return Status::kIoError;
    return Status::kOk;
  }

 private:
  std::FILE* f_;
};

class FileSource final : public ByteSource {
 public:
  explicit FileSource(std::FILE* f) : f_(f) {}
  Status read(void* data, std::size_t bytes, std::size_t* got) override {
    *got = std::fread(data, 1, bytes, f_);
    return std::ferror(f_) != 0 ? Status::kIoError : Status::kOk;
  }

 private:
  std::FILE* f_;
};

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string errno_text() { return std::strerror(errno); }

}  // namespace

bool save_map_file(const map::DynamicMap& map, const std::string& path, std::string* error) {
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  File f(std::fopen(temp.c_str(), "wb"));
  if (f == nullptr) {
    *error = "cannot write " + temp + ": " + errno_text();
    return false;
  }
  FileSink sink(f.get());
  const Status s = map::save_map(map, sink);
  if (s != Status::kOk || std::fclose(f.release()) != 0) {
    std::remove(temp.c_str());
    *error = "cannot save the map to " + temp + ": " + status_name(s);
    return false;
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    *error = "cannot rename " + temp + " to " + path + ": " + errno_text();
    std::remove(temp.c_str());
    return false;
  }
  // Make the rename itself durable.
  std::string folder = std::filesystem::path(path).parent_path().string();
  if (folder.empty()) folder = ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  return true;
}

bool load_map_file(const std::string& path, std::uint32_t extra_blocks, LoadedMap* loaded,
                   std::string* error) {
  File header_file(std::fopen(path.c_str(), "rb"));
  if (header_file == nullptr) {
    *error = "cannot open " + path + ": " + errno_text();
    return false;
  }
  FileSource header_source(header_file.get());
  map::MapFileHeader header;
  Status s = map::read_map_header(header_source, header);
  if (s != Status::kOk) {
    *error = path + ": " + status_name(s);
    return false;
  }
  map::MapConfig config = map::config_for(header);
  config.block_capacity += extra_blocks;
  const std::size_t bytes = map::DynamicMap::required_bytes(config);
  if (bytes == 0) {
    *error = path + ": the header describes an invalid map";
    return false;
  }
  loaded->memory.reset(new std::uint8_t[bytes]);
  s = loaded->map.init(config, loaded->memory.get(), bytes);
  if (s != Status::kOk) {
    *error = path + ": map init: " + status_name(s);
    return false;
  }
  File verify_file(std::fopen(path.c_str(), "rb"));
  File restore_file(std::fopen(path.c_str(), "rb"));
  if (verify_file == nullptr || restore_file == nullptr) {
    *error = "cannot open " + path + ": " + errno_text();
    return false;
  }
  FileSource verify(verify_file.get());
  FileSource restore(restore_file.get());
  s = map::load_map(loaded->map, verify, restore);
  if (s != Status::kOk) {
    *error = path + ": " + status_name(s);
    return false;
  }
  return true;
}

}  // namespace revisit::io
