#include "ports/cortex-m/semihosting.hpp"

#include <cstring>

namespace revisit::cortexm::semihost {
namespace {

// Operation numbers from ARM's "Semihosting for AArch32 and AArch64" specification.
enum Op : std::uint32_t {
  kSysOpen = 0x01,
  kSysClose = 0x02,
  kSysWrite0 = 0x04,
  kSysWrite = 0x05,
  kSysRead = 0x06,
  kSysSeek = 0x0A,
  kSysFlen = 0x0C,
  kSysRemove = 0x0E,
  kSysRename = 0x0F,
  kSysClock = 0x10,
  kSysExit = 0x18,
  kSysExitExtended = 0x20,
  kSysElapsed = 0x30,
  kSysTickFreq = 0x31,
};
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

// The parameter block pointer goes in r1; the host writes the result into r0.
std::int32_t call(std::uint32_t op, const void* args) {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = args;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::int32_t>(r0);
}

std::uint32_t word(const void* p) {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace

void write0(const char* text) { call(kSysWrite0, text); }

std::size_t write(int handle, const void* data, std::size_t bytes) {
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(handle), word(data),
                                 static_cast<std::uint32_t>(bytes)};
  return static_cast<std::size_t>(call(kSysWrite, args));
}

long read(int handle, void* data, std::size_t bytes) {
  const std::uint32_t args[3] = {static_cast<std::uint32_t>(handle), word(data),
                                 static_cast<std::uint32_t>(bytes)};
  return call(kSysRead, args);
}

int open(const char* path, OpenMode mode) {
  const std::uint32_t args[3] = {word(path), static_cast<std::uint32_t>(mode),
                                 static_cast<std::uint32_t>(std::strlen(path))};
  return call(kSysOpen, args);
}

int close(int handle) {
  const std::uint32_t args[1] = {static_cast<std::uint32_t>(handle)};
  return call(kSysClose, args);
}

int seek(int handle, std::size_t position) {
  const std::uint32_t args[2] = {static_cast<std::uint32_t>(handle),
                                 static_cast<std::uint32_t>(position)};
  return call(kSysSeek, args);
}

long file_length(int handle) {
  const std::uint32_t args[1] = {static_cast<std::uint32_t>(handle)};
  return call(kSysFlen, args);
}

int remove(const char* path) {
  const std::uint32_t args[2] = {word(path), static_cast<std::uint32_t>(std::strlen(path))};
  return call(kSysRemove, args);
}

int rename(const char* from, const char* to) {
  const std::uint32_t args[4] = {word(from), static_cast<std::uint32_t>(std::strlen(from)),
                                 word(to), static_cast<std::uint32_t>(std::strlen(to))};
  return call(kSysRename, args);
}

std::uint32_t clock_cs() { return static_cast<std::uint32_t>(call(kSysClock, nullptr)); }

std::uint64_t elapsed_ticks() {
  std::uint32_t ticks[2] = {0, 0};  // little-endian 64-bit count, low word first
  if (call(kSysElapsed, ticks) != 0) return 0;
  return (std::uint64_t{ticks[1]} << 32) | ticks[0];
}

std::uint32_t tick_frequency_hz() {
  return static_cast<std::uint32_t>(call(kSysTickFreq, nullptr));
}

void exit(int code) {
  // SYS_EXIT_EXTENDED carries the status on 32-bit targets; plain SYS_EXIT only says
  // "success" or "failure", so it is the fallback if the host does not know the former.
  const std::uint32_t args[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  call(kSysExitExtended, args);
  call(kSysExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(
                     code == 0 ? kAdpStoppedApplicationExit : 0x20023)));
  for (;;) {
  }
}

}  // namespace revisit::cortexm::semihost
