#pragma once
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace revisit::cli {

// Progress of a long run on stderr. On a terminal: one redrawn bar
// "label [#####.....]  45%  45/100 scans  3.2 s  eta 3.9 s", at most 10 redraws per second.
// Otherwise (logs, CI): a plain line at most every `plain_interval_s` seconds, so logs stay short.
class Progress {
 public:
  Progress(std::string label, std::uint64_t total, std::string unit, double plain_interval_s = 5.0,
           std::FILE* out = stderr);
  // Forces the terminal or plain style (tests; normally detected with isatty).
  Progress(std::string label, std::uint64_t total, std::string unit, bool terminal,
           double plain_interval_s, std::FILE* out);
  ~Progress();

  void update(std::uint64_t done);
  // Prints the final state (a newline after the bar); called by the destructor if not before.
  void finish();

 private:
  void draw(std::uint64_t done, double elapsed_s);

  std::string label_;
  std::uint64_t total_;
  std::string unit_;
  bool terminal_;
  double plain_interval_s_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_;
  double last_draw_s_ = -1.0;
  std::uint64_t done_ = 0;
  std::uint64_t drawn_done_ = 0;  // the count the last line drawn showed
  bool finished_ = false;
};

}  // namespace revisit::cli
