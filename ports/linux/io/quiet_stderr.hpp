#pragma once
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace revisit::io {

// Debian's liboctomap is built with its debug messages on: it prints a line per node read and
// per tree written on stderr, which would shred the progress bar. While one of these is alive,
// stderr goes to /dev/null; our own checks report every problem themselves. Not thread-safe
// (it redirects the process's stderr), which the single-threaded tools do not need.
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null_fd >= 0) ::dup2(null_fd, STDERR_FILENO);
    if (null_fd >= 0) ::close(null_fd);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace revisit::io
