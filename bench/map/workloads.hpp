#pragma once
#include <string>
#include <vector>

namespace revisit::bench {

// A shared workload of ../shared/bench/README.md: the scangen arguments that make it and the
// md5 the README publishes (empty when none is published).
struct WorkloadFile {
  std::string name;  // "W1", "W2", "W1-small"
  std::vector<std::string> scangen_args;
  std::string md5;
};

const WorkloadFile* find_workload(const std::string& name);

// Makes sure DIR/NAME.graph exists (runs scangen when it is missing) and, when the README
// publishes an md5 for it, that the file matches. false with a message otherwise.
bool ensure_workload(const WorkloadFile& workload, const std::string& dir, std::string* path,
                     std::string* error);

// md5 of a file as 32 hex digits (via md5sum), or "" on error.
std::string md5_of(const std::string& path);

}  // namespace revisit::bench
