#include "ports/linux/cli/progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace revisit::cli {

Progress::Progress(std::string label, std::uint64_t total, std::string unit,
                   double plain_interval_s, std::FILE* out)
    : Progress(std::move(label), total, std::move(unit), isatty(fileno(out)) == 1, plain_interval_s,
               out) {}

Progress::Progress(std::string label, std::uint64_t total, std::string unit, bool terminal,
                   double plain_interval_s, std::FILE* out)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      terminal_(terminal),
      plain_interval_s_(plain_interval_s),
      out_(out),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

void Progress::update(std::uint64_t done) {
  if (finished_) return;
  done_ = std::min(done, total_);
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double interval_s = terminal_ ? 0.1 : plain_interval_s_;
  if (last_draw_s_ >= 0.0 && elapsed_s - last_draw_s_ < interval_s) return;
  last_draw_s_ = elapsed_s;
  draw(done_, elapsed_s);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // A log already holds the last count's line; a terminal redraws it with the final time.
  if (terminal_ || last_draw_s_ < 0.0 || drawn_done_ != done_) draw(done_, elapsed_s);
  if (terminal_) std::fputc('\n', out_);
  std::fflush(out_);
}

void Progress::draw(std::uint64_t done, double elapsed_s) {
  drawn_done_ = done;
  const double fraction =
      total_ == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total_);
  const int percent = static_cast<int>(fraction * 100.0);
  char eta[48] = "";
  if (done > 0 && done < total_) {
    std::snprintf(eta, sizeof(eta), "  eta %.1f s", elapsed_s / fraction - elapsed_s);
  }
  if (terminal_) {
    constexpr int kWidth = 30;
    char bar[kWidth + 1];
    const int filled = static_cast<int>(fraction * kWidth);
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    std::fprintf(out_, "\r%s [%s] %3d%%  %llu/%llu %s  %.1f s%s\033[K", label_.c_str(), bar,
                 percent, static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total_), unit_.c_str(), elapsed_s, eta);
  } else {
    std::fprintf(out_, "%s: %d%%  %llu/%llu %s  %.1f s%s\n", label_.c_str(), percent,
                 static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_),
                 unit_.c_str(), elapsed_s, eta);
  }
  std::fflush(out_);
}

}  // namespace revisit::cli
