#pragma once

namespace revisit::hal {

enum class LogLevel : unsigned char { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3 };

constexpr const char* log_level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kError:
      return "error";
  }
  return "?";
}

// A text sink for human-readable events. Core formats into its own fixed buffers; the port
// must not keep the pointer after write() returns. Must be safe to call from the control loop
// (no blocking beyond a bounded write).
class Log {
 public:
  virtual void write(LogLevel level, const char* message) = 0;

 protected:
  ~Log() = default;
};

}  // namespace revisit::hal
