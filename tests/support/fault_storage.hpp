#pragma once
// A transactional in-memory hal::Storage that injects faults: a write torn at byte k, the n-th
// sink call failing, a failing sync / begin / commit, a read failing at byte k, short reads.
// Committed blobs only change in commit_write(), exactly as the Storage contract promises, so a
// test can check that whatever the fault, the previous version stays loadable. Header-only.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "hal/storage.hpp"

namespace revisit::test {

struct StorageFaults {
  static constexpr std::size_t kNever = ~std::size_t{0};
  std::size_t tear_write_at_byte = kNever;  // bytes before it are written, that write fails
  std::size_t fail_sink_call = kNever;  // the n-th write/sync call (from 0) fails, writes nothing
  bool fail_begin = false;
  bool fail_commit = false;                // commit reports kIoError, previous version kept
  std::size_t fail_read_at_byte = kNever;  // a read reaching this byte fails with kIoError
  int fail_reads_from_open = 0;            // ... in the n-th open_read (from 0) and later ones
  std::size_t read_chunk = kNever;         // at most this many bytes per read call
};

class FaultStorage final : public hal::Storage {
 public:
  StorageFaults faults;

  // Committed blobs (what a reboot would find).
  std::map<std::string, std::vector<std::uint8_t>> blobs;
  // Observations for the tests.
  int begins = 0, commits = 0, aborts = 0, opens = 0, closes = 0;
  bool writer_open() const { return writing_; }
  bool reader_open() const { return reading_; }
  const std::vector<std::uint8_t>& pending() const { return sink_.bytes; }

  Status begin_write(const char* name, ByteSink** sink) override {
    if (!hal::is_valid_blob_name(name) || sink == nullptr) return Status::kInvalidArgument;
    if (writing_) return Status::kWrongState;
    if (faults.fail_begin) return Status::kIoError;
    ++begins;
    writing_ = true;
    name_ = name;
    sink_.reset(&faults);
    *sink = &sink_;
    return Status::kOk;
  }
  Status commit_write() override {
    if (!writing_) return Status::kWrongState;
    writing_ = false;
    if (faults.fail_commit || sink_.failed) return Status::kIoError;
    blobs[name_] = sink_.bytes;
    ++commits;
    return Status::kOk;
  }
  void abort_write() override {
    if (writing_) ++aborts;
    writing_ = false;
  }
  Status open_read(const char* name, ByteSource** source) override {
    if (!hal::is_valid_blob_name(name) || source == nullptr) return Status::kInvalidArgument;
    if (reading_) return Status::kWrongState;
    auto it = blobs.find(name);
    if (it == blobs.end()) return Status::kNotFound;
    ++opens;
    reading_ = true;
    source_.reset(&it->second, &faults, opens - 1 >= faults.fail_reads_from_open);
    *source = &source_;
    return Status::kOk;
  }
  void close_read() override {
    if (reading_) ++closes;
    reading_ = false;
  }

 private:
  struct Sink final : ByteSink {
    void reset(const StorageFaults* f) {
      faults = f;
      bytes.clear();
      calls = 0;
      failed = false;
    }
    Status write(const void* data, std::size_t n) override {
      if (failed || calls++ == faults->fail_sink_call) return fail();
      const auto* p = static_cast<const std::uint8_t*>(data);
      const std::size_t at = bytes.size();
      if (faults->tear_write_at_byte != StorageFaults::kNever &&
          at + n > faults->tear_write_at_byte) {
        const std::size_t keep =
            faults->tear_write_at_byte > at ? faults->tear_write_at_byte - at : 0;
        bytes.insert(bytes.end(), p, p + keep);
        return fail();
      }
      bytes.insert(bytes.end(), p, p + n);
      return Status::kOk;
    }
    Status sync() override {
      if (failed || calls++ == faults->fail_sink_call) return fail();
      return Status::kOk;
    }
    Status fail() {
      failed = true;
      return Status::kIoError;
    }
    const StorageFaults* faults = nullptr;
    std::vector<std::uint8_t> bytes;
    std::size_t calls = 0;
    bool failed = false;
  };
  struct Source final : ByteSource {
    void reset(const std::vector<std::uint8_t>* b, const StorageFaults* f, bool faulty) {
      blob = b;
      faults = f;
      pos = 0;
      fail_at = faulty ? f->fail_read_at_byte : StorageFaults::kNever;
    }
    Status read(void* out, std::size_t n, std::size_t* got) override {
      *got = 0;
      std::size_t take = std::min({n, blob->size() - pos, faults->read_chunk});
      if (fail_at != StorageFaults::kNever && take > 0 && pos + take > fail_at) {
        return Status::kIoError;
      }
      if (take > 0) std::memcpy(out, blob->data() + pos, take);
      pos += take;
      *got = take;
      return Status::kOk;
    }
    const std::vector<std::uint8_t>* blob = nullptr;
    const StorageFaults* faults = nullptr;
    std::size_t pos = 0;
    std::size_t fail_at = StorageFaults::kNever;
  };

  Sink sink_;
  Source source_;
  std::string name_;
  bool writing_ = false;
  bool reading_ = false;
};

}  // namespace revisit::test
