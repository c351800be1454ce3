#include "ports/linux/cli/command.hpp"

#include <cstdio>

namespace revisit::cli {

void OutputLog::print() const {
  if (entries_.empty()) {
    std::printf("wrote nothing\n");
    return;
  }
  for (const Entry& e : entries_) std::printf("wrote %s  (%s)\n", e.path.c_str(), e.what.c_str());
}

int usage_error(const CommandContext& context, const std::string& flag,
                const std::string& message) {
  std::fprintf(stderr, "revisit %s: --%s: %s\n", context.flags.command().c_str(), flag.c_str(),
               message.c_str());
  return kExitUsage;
}

int failure(const CommandContext& context, const std::string& message) {
  std::fprintf(stderr, "revisit %s: %s\n", context.flags.command().c_str(), message.c_str());
  return kExitFailure;
}

}  // namespace revisit::cli
