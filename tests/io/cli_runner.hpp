#pragma once
// Runs the real `revisit` executable (REVISIT_CLI_PATH) for end-to-end CLI tests, in a folder
// of their own.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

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

// A fresh folder PREFIX<pid> under the system's temporary folder, removed with the object.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix)
      : dir_(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // The whole file (empty if it cannot be read).
  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace revisit::test
