#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "ports/linux/sim/file_storage.hpp"

namespace revisit::sim {
namespace {

class FileStorageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/revisit-storage-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string read_all(FileStorage& s, const char* name) {
    ByteSource* src = nullptr;
    if (s.open_read(name, &src) != Status::kOk) return "<none>";
    std::string out;
    char buf[4];
    std::size_t got = 0;
    while (src->read(buf, sizeof buf, &got) == Status::kOk && got > 0) out.append(buf, got);
    s.close_read();
    return out;
  }

  Status write_all(FileStorage& s, const char* name, const std::string& text) {
    ByteSink* sink = nullptr;
    Status st = s.begin_write(name, &sink);
    if (st != Status::kOk) return st;
    st = sink->write(text.data(), text.size());
    if (st != Status::kOk) return st;
    return s.commit_write();
  }

  std::string dir_;
};

TEST_F(FileStorageTest, CommittedBlobReadsBack) {
  FileStorage s(dir_);
  ASSERT_EQ(write_all(s, "map", "hello world"), Status::kOk);
  EXPECT_EQ(read_all(s, "map"), "hello world");
  ASSERT_EQ(write_all(s, "map", "second"), Status::kOk);
  EXPECT_EQ(read_all(s, "map"), "second");
}

TEST_F(FileStorageTest, MissingBlobIsNotFound) {
  FileStorage s(dir_);
  ByteSource* src = nullptr;
  EXPECT_EQ(s.open_read("map", &src), Status::kNotFound);
}

TEST_F(FileStorageTest, AbortedOrUnfinishedWriteKeepsThePreviousVersion) {
  {
    FileStorage s(dir_);
    ASSERT_EQ(write_all(s, "map", "old"), Status::kOk);
    ByteSink* sink = nullptr;
    ASSERT_EQ(s.begin_write("map", &sink), Status::kOk);
    sink->write("new-partial", 11);
    s.abort_write();
    EXPECT_EQ(read_all(s, "map"), "old");
    ASSERT_EQ(s.begin_write("map", &sink), Status::kOk);
    sink->write("new-partial", 11);
    // Destroyed mid-write, as in a crash before commit.
  }
  FileStorage again(dir_);
  EXPECT_EQ(read_all(again, "map"), "old");
}

TEST_F(FileStorageTest, BadNamesAndSecondWriterAreRefused) {
  FileStorage s(dir_);
  ByteSink* sink = nullptr;
  EXPECT_EQ(s.begin_write("../escape", &sink), Status::kInvalidArgument);
  ASSERT_EQ(s.begin_write("a", &sink), Status::kOk);
  EXPECT_EQ(s.begin_write("b", &sink), Status::kWrongState);
  EXPECT_EQ(s.commit_write(), Status::kOk);
  EXPECT_EQ(s.commit_write(), Status::kWrongState);
}

TEST_F(FileStorageTest, UnwritableFolderIsAnIoError) {
  FileStorage s(dir_ + "/does-not-exist");
  ByteSink* sink = nullptr;
  EXPECT_EQ(s.begin_write("map", &sink), Status::kIoError);
}

}  // namespace
}  // namespace revisit::sim
