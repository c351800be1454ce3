#pragma once
#include <cstddef>
#include <cstdint>

// ARM semihosting (the debugger/QEMU call interface, `bkpt 0xAB` on M-profile). QEMU serves
// these with -semihosting-config enable=on,target=native: console output, host files relative
// to QEMU's working directory, clocks and the exit status of the run.
namespace revisit::cortexm::semihost {

// Writes a NUL-terminated string to the host console.
void write0(const char* text);
// Writes `bytes` bytes to an open handle; returns the number NOT written (0 on success).
std::size_t write(int handle, const void* data, std::size_t bytes);
// Reads up to `bytes` bytes; returns the number NOT read (bytes on end of file), or -1 on error.
long read(int handle, void* data, std::size_t bytes);

// Open modes as ISO C fopen() strings: "rb", "wb", "ab", "r+b".
enum class OpenMode : std::uint32_t {
  kReadBinary = 1,
  kReadWriteBinary = 3,
  kWriteBinary = 5,
  kAppendBinary = 9
};
// Returns a handle >= 0, or -1 if the host refused.
int open(const char* path, OpenMode mode);
int close(int handle);
// Absolute seek; 0 on success.
int seek(int handle, std::size_t position);
// File length in bytes, or -1.
long file_length(int handle);
int remove(const char* path);
int rename(const char* from, const char* to);

// Centiseconds since the run started (host CPU time in QEMU).
std::uint32_t clock_cs();
// Host ticks since the run started and their frequency (QEMU: nanoseconds of host real time).
std::uint64_t elapsed_ticks();
std::uint32_t tick_frequency_hz();

// Ends the run; QEMU exits with `code` as its process status.
[[noreturn]] void exit(int code);

}  // namespace revisit::cortexm::semihost
