#pragma once
// Runs the real `revisit` executable (REVISIT_CLI_PATH) for end-to-end CLI tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#ifndef REVISIT_CLI_PATH
#error "REVISIT_CLI_PATH must name the revisit executable"
#endif

namespace revisit::test {

struct CliOutcome {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

inline CliOutcome run_cli(const std::string& args) {
  const std::string command = std::string("'") + REVISIT_CLI_PATH + "' " + args + " 2>&1";
  CliOutcome o;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return o;
  std::array<char, 4096> buffer;
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    o.out.append(buffer.data(), got);
  }
  const int status = ::pclose(pipe);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

}  // namespace revisit::test
