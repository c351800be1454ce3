// The semihosting HAL on target: Log, Clock and Storage behave as hal/*.hpp specify.
// Exit status 0 only if every check holds. Runs in a scratch folder of the build tree.
#include <cstdint>
#include <cstring>

#include "core/common/crc32.hpp"
#include "ports/common/text_line.hpp"
#include "ports/cortex-m/instruction_counter.hpp"
#include "ports/cortex-m/semihosting.hpp"
#include "ports/cortex-m/semihosting_hal.hpp"

namespace {

namespace sh = revisit::cortexm::semihost;
using revisit::Status;

int g_failures = 0;

void check(bool ok, const char* what) {
  sh::write0(ok ? "ok   " : "FAIL ");
  sh::write0(what);
  sh::write0("\n");
  if (!ok) ++g_failures;
}

// Writes `text` as blob `name` and commits it.
Status save(revisit::hal::Storage& storage, const char* name, const char* text) {
  revisit::ByteSink* sink = nullptr;
  Status s = storage.begin_write(name, &sink);
  if (s != Status::kOk) return s;
  s = sink->write(text, std::strlen(text));
  if (s == Status::kOk) s = sink->sync();
  if (s != Status::kOk) {
    storage.abort_write();
    return s;
  }
  return storage.commit_write();
}

// Reads blob `name` whole into `out` (NUL-terminated); false if missing or too long.
bool load(revisit::hal::Storage& storage, const char* name, char* out, std::size_t capacity) {
  revisit::ByteSource* source = nullptr;
  if (storage.open_read(name, &source) != Status::kOk) return false;
  std::size_t total = 0;
  for (;;) {
    std::size_t got = 0;
    // Small reads on purpose: exercises partial reads and the end-of-file report.
    if (source->read(out + total, capacity - 1 - total < 5 ? capacity - 1 - total : 5, &got) !=
        Status::kOk) {
      storage.close_read();
      return false;
    }
    total += got;
    if (got == 0 || total == capacity - 1) break;
  }
  out[total] = '\0';
  storage.close_read();
  return true;
}

}  // namespace

int main() {
  revisit::cortexm::SemihostingLog log;
  log.write(revisit::hal::LogLevel::kInfo, "firmware_hal: semihosting Log, Clock and Storage");

  revisit::cortexm::SemihostingClock clock;
  const std::uint64_t t0 = clock.now_us();
  std::uint64_t previous = t0;
  bool monotonic = true;
  for (int i = 0; i < 50; ++i) {
    const std::uint64_t t = clock.now_us();
    monotonic = monotonic && t >= previous;
    previous = t;
  }
  check(monotonic, "clock never goes back");

  revisit::cortexm::InstructionCounter::start();
  const std::uint64_t c0 = revisit::cortexm::InstructionCounter::cycles();
  std::uint32_t crc = 0;
  for (std::uint32_t i = 0; i < 20000; ++i) crc = revisit::crc32(&i, sizeof i, crc);
  const std::uint64_t c1 = revisit::cortexm::InstructionCounter::cycles();
  // No check on the count: without -icount SysTick follows host time and QEMU updates it only
  // when its main loop runs, so on a loaded host it may stand still or miss a wrap. The exact
  // count under -icount is checked by the footprint report's calibration (control_icount).

  revisit::cortexm::SemihostingStorage storage;
  sh::remove("hal_blob");
  sh::remove("hal_blob.new");
  char text[64];
  revisit::ByteSource* source = nullptr;
  check(storage.open_read("hal_blob", &source) == Status::kNotFound, "missing blob: kNotFound");
  check(save(storage, "hal_blob", "first version") == Status::kOk, "save and commit");
  check(load(storage, "hal_blob", text, sizeof text) && std::strcmp(text, "first version") == 0,
        "read back what was committed");

  revisit::ByteSink* sink = nullptr;
  check(storage.begin_write("hal_blob", &sink) == Status::kOk, "begin second version");
  revisit::ByteSink* second = nullptr;
  check(storage.begin_write("other", &second) == Status::kWrongState, "one writer at a time");
  check(sink->write("half-written", 12) == Status::kOk, "write uncommitted bytes");
  check(load(storage, "hal_blob", text, sizeof text) && std::strcmp(text, "first version") == 0,
        "uncommitted write leaves the previous version readable");
  storage.abort_write();
  check(load(storage, "hal_blob", text, sizeof text) && std::strcmp(text, "first version") == 0,
        "abort keeps the previous version");
  check(save(storage, "hal_blob", "second version") == Status::kOk, "save a new version");
  check(load(storage, "hal_blob", text, sizeof text) && std::strcmp(text, "second version") == 0,
        "commit replaces the version");
  check(storage.begin_write("../escape", &sink) == Status::kInvalidArgument, "bad name refused");
  check(storage.open_read("", &source) == Status::kInvalidArgument, "empty name refused");

  revisit::port::TextLine line;
  line.text("firmware_hal: ").dec(g_failures).text(" failures, crc ").hex32(crc).text(", ");
  line.dec(c1 > c0 ? c1 - c0 : 0).text(" SysTick cycles\n");
  sh::write0(line.c_str());
  return g_failures == 0 ? 0 : 1;
}
