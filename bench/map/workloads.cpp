#include "bench/map/workloads.hpp"

#include <cstdio>
#include <filesystem>

#ifndef REVISIT_SCANGEN
#define REVISIT_SCANGEN ""
#endif
#ifndef REVISIT_SCANGEN_SOURCE
#define REVISIT_SCANGEN_SOURCE "../shared/bench/scangen.cpp"
#endif

namespace revisit::bench {

const WorkloadFile* find_workload(const std::string& name) {
  static const std::vector<WorkloadFile> kWorkloads = {
      {"W1",
       {"--scene", "apartment", "--seed", "1", "--scans", "100", "--width", "320", "--height",
        "240", "--hfov", "90", "--vfov", "60", "--max-range", "6"},
       "a6ebf9c389ec042a9d46d68849fa984e"},
      {"W2",
       {"--scene", "lidar-yard", "--seed", "1", "--scans", "50"},
       "3b123aacbc65443cc3a857342b104ee9"},
      {"W1-small", {"--scene", "apartment", "--seed", "1", "--scans", "10"}, ""},
  };
  for (const WorkloadFile& w : kWorkloads) {
    if (w.name == name) return &w;
  }
  return nullptr;
}

std::string md5_of(const std::string& path) {
  const std::string command = "md5sum '" + path + "'";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return "";
  char digest[33] = {0};
  const std::size_t got = std::fread(digest, 1, 32, pipe);
  ::pclose(pipe);
  return got == 32 ? std::string(digest, 32) : std::string();
}

bool ensure_workload(const WorkloadFile& workload, const std::string& dir, std::string* path,
                     std::string* error) {
  *path = (std::filesystem::path(dir) / (workload.name + ".graph")).string();
  if (!std::filesystem::exists(*path)) {
    const std::string scangen = REVISIT_SCANGEN;
    if (scangen.empty() || !std::filesystem::exists(scangen)) {
      *error = *path + " is missing and scangen is not built: its source " +
               std::string(REVISIT_SCANGEN_SOURCE) +
               " was not found at configure time (put a copy of shared/ beside the repository "
               "and reconfigure, or pass --workloads-dir with the .graph files)";
      return false;
    }
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    const std::string partial = *path + ".partial";
    std::string command = "'" + scangen + "' -o '" + partial + "'";
    for (const std::string& a : workload.scangen_args) command += " " + a;
    std::fprintf(stderr, "generating %s: %s\n", workload.name.c_str(), command.c_str());
    if (std::system(command.c_str()) != 0) {
      *error = "scangen failed for " + workload.name;
      return false;
    }
    std::filesystem::rename(partial, *path, ec);
    if (ec) {
      *error = "cannot rename " + partial + ": " + ec.message();
      return false;
    }
  }
  if (!workload.md5.empty()) {
    const std::string md5 = md5_of(*path);
    if (md5 != workload.md5) {
      *error = *path + " has md5 " + (md5.empty() ? "(unreadable)" : md5) + ", the README says " +
               workload.md5 + " (delete it to regenerate)";
      return false;
    }
  }
  return true;
}

}  // namespace revisit::bench
