// The host's file-backed Storage: atomic replace through NAME.tmp + rename, and map files
// through it.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "ports/linux/storage/file_storage.hpp"
#include "tests/persist/persist_util.hpp"
#include "tests/support/map_snapshot.hpp"

namespace revisit::test {
namespace {

struct FileStorageTest : ::testing::Test {
  std::string dir;
  void SetUp() override {
    char templ[] = "/tmp/revisit-storage-XXXXXX";
    ASSERT_NE(::mkdtemp(templ), nullptr);
    dir = templ;
  }
  void TearDown() override {
    const std::string cmd = "rm -rf '" + dir + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  bool exists(const std::string& name) const {
    struct stat st;
    return ::stat((dir + "/" + name).c_str(), &st) == 0;
  }
  std::string contents(const std::string& name) const {
    std::ifstream in(dir + "/" + name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  static Status put(hal::Storage& s, const char* name, const std::string& bytes) {
    ByteSink* sink = nullptr;
    Status st = s.begin_write(name, &sink);
    if (st != Status::kOk) return st;
    st = sink->write(bytes.data(), bytes.size());
    if (st != Status::kOk) return st;
    return s.commit_write();
  }
  static std::string get(hal::Storage& s, const char* name) {
    ByteSource* src = nullptr;
    if (s.open_read(name, &src) != Status::kOk) return "<none>";
    std::string out;
    char buf[7];
    std::size_t got = 0;
    while (src->read(buf, sizeof buf, &got) == Status::kOk && got > 0) out.append(buf, got);
    s.close_read();
    return out;
  }
};

TEST_F(FileStorageTest, CommittedBlobIsReadBack) {
  ports::FileStorage s(dir);
  ASSERT_EQ(put(s, "a", "hello world"), Status::kOk);
  EXPECT_EQ(get(s, "a"), "hello world");
  EXPECT_EQ(contents("a"), "hello world");
  EXPECT_FALSE(exists("a.tmp"));
}

TEST_F(FileStorageTest, UncommittedWriteGoesToTheTmpFileOnly) {
  ports::FileStorage s(dir);
  ASSERT_EQ(put(s, "a", "old"), Status::kOk);
  ByteSink* sink = nullptr;
  ASSERT_EQ(s.begin_write("a", &sink), Status::kOk);
  ASSERT_EQ(sink->write("new!", 4), Status::kOk);
  ASSERT_EQ(sink->sync(), Status::kOk);
  EXPECT_EQ(contents("a.tmp"), "new!");
  EXPECT_EQ(get(s, "a"), "old");
  s.abort_write();
  EXPECT_FALSE(exists("a.tmp"));
  EXPECT_EQ(get(s, "a"), "old");
}

TEST_F(FileStorageTest, AStaleTmpFileFromACrashDoesNotMatter) {
  {
    ports::FileStorage s(dir);
    ASSERT_EQ(put(s, "a", "old"), Status::kOk);
  }
  std::ofstream(dir + "/a.tmp") << "half a write";  // what a crash mid-write leaves
  ports::FileStorage s(dir);
  EXPECT_EQ(get(s, "a"), "old");
  ASSERT_EQ(put(s, "a", "new"), Status::kOk);
  EXPECT_EQ(get(s, "a"), "new");
  EXPECT_FALSE(exists("a.tmp"));
}

TEST_F(FileStorageTest, MissingBlobIsNotFound) {
  ports::FileStorage s(dir);
  ByteSource* src = nullptr;
  EXPECT_EQ(s.open_read("nothing", &src), Status::kNotFound);
}

TEST_F(FileStorageTest, BadNamesAreRefused) {
  ports::FileStorage s(dir);
  ByteSink* sink = nullptr;
  ByteSource* src = nullptr;
  EXPECT_EQ(s.begin_write("../escape", &sink), Status::kInvalidArgument);
  EXPECT_EQ(s.begin_write("", &sink), Status::kInvalidArgument);
  EXPECT_EQ(s.open_read("a/b", &src), Status::kInvalidArgument);
}

TEST_F(FileStorageTest, OneWriterAtATime) {
  ports::FileStorage s(dir);
  ByteSink* sink = nullptr;
  ASSERT_EQ(s.begin_write("a", &sink), Status::kOk);
  EXPECT_EQ(s.begin_write("b", &sink), Status::kWrongState);
  s.abort_write();
  EXPECT_EQ(s.commit_write(), Status::kWrongState);
}

TEST_F(FileStorageTest, AMissingDirectoryIsAnIoError) {
  ports::FileStorage s(dir + "/does-not-exist");
  ByteSink* sink = nullptr;
  EXPECT_EQ(s.begin_write("a", &sink), Status::kIoError);
}

TEST_F(FileStorageTest, MapsRoundTripThroughFiles) {
  TestMap a(persist_config());
  build_history(a.map, 61);
  ports::FileStorage s(dir);
  ASSERT_EQ(map::save_map(a.map, s, "map.rvm"), Status::kOk);
  TestMap b(persist_config());
  ASSERT_EQ(map::load_map(b.map, s, "map.rvm"), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(b.map), MapSnapshot::of(a.map));
  EXPECT_EQ(contents("map.rvm").size(), map::map_file_bytes(a.map));
}

TEST_F(FileStorageTest, ATruncatedMapFileIsRefusedAndTheMapKept) {
  TestMap a(persist_config());
  build_history(a.map, 62);
  ports::FileStorage s(dir);
  ASSERT_EQ(map::save_map(a.map, s, "map.rvm"), Status::kOk);
  ASSERT_EQ(::truncate((dir + "/map.rvm").c_str(), 200), 0);
  TestMap b(persist_config());
  build_history(b.map, 63);
  const std::uint32_t before = fingerprint(b.map);
  EXPECT_EQ(map::load_map(b.map, s, "map.rvm"), Status::kTruncated);
  EXPECT_EQ(fingerprint(b.map), before);
}

// Forwards to a real storage, but its sink kills the whole process after `budget` bytes: a
// power cut in the middle of a save, at a byte offset of our choosing.
class DyingStorage final : public hal::Storage {
 public:
  DyingStorage(hal::Storage& real, std::size_t budget) : real_(real), budget_(budget) {}
  Status begin_write(const char* name, ByteSink** sink) override {
    const Status s = real_.begin_write(name, &sink_.real);
    sink_.left = budget_;
    *sink = &sink_;
    return s;
  }
  Status commit_write() override { return real_.commit_write(); }
  void abort_write() override { real_.abort_write(); }
  Status open_read(const char* name, ByteSource** source) override {
    return real_.open_read(name, source);
  }
  void close_read() override { real_.close_read(); }

 private:
  struct Sink final : ByteSink {
    Status write(const void* data, std::size_t n) override {
      const auto* p = static_cast<const std::uint8_t*>(data);
      const std::size_t now = n < left ? n : left;
      if (now > 0 && real->write(p, now) != Status::kOk) return Status::kIoError;
      left -= now;
      if (now < n) ::raise(SIGKILL);
      return Status::kOk;
    }
    Status sync() override { return real->sync(); }
    ByteSink* real = nullptr;
    std::size_t left = 0;
  };
  hal::Storage& real_;
  std::size_t budget_;
  Sink sink_;
};

TEST_F(FileStorageTest, AProcessKilledMidSaveLeavesThePreviousMapLoadable) {
  TestMap old_map(persist_config());
  build_history(old_map.map, 71);
  TestMap new_map(persist_config());
  build_history(new_map.map, 72, 6);
  const std::size_t size = map::map_file_bytes(new_map.map);
  {
    ports::FileStorage s(dir);
    ASSERT_EQ(map::save_map(old_map.map, s, "map"), Status::kOk);
  }
  for (std::size_t k :
       {std::size_t{0}, std::size_t{1}, std::size_t{95}, std::size_t{96}, size / 2, size - 1}) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ports::FileStorage s(dir);
      DyingStorage dying(s, k);
      (void)map::save_map(new_map.map, dying, "map");
      ::_exit(0);  // not reached: the sink kills the process
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << k;
    EXPECT_TRUE(exists("map.tmp")) << k;  // the torn new version, never switched to
    ports::FileStorage s(dir);
    TestMap loaded(persist_config());
    ASSERT_EQ(map::load_map(loaded.map, s, "map"), Status::kOk) << k;
    EXPECT_EQ(MapSnapshot::of(loaded.map), MapSnapshot::of(old_map.map)) << k;
  }
  ports::FileStorage s(dir);
  ASSERT_EQ(map::save_map(new_map.map, s, "map"), Status::kOk);
  TestMap loaded(persist_config());
  ASSERT_EQ(map::load_map(loaded.map, s, "map"), Status::kOk);
  EXPECT_EQ(MapSnapshot::of(loaded.map), MapSnapshot::of(new_map.map));
}

}  // namespace
}  // namespace revisit::test
