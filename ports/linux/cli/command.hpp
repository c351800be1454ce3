#pragma once
#include <string>
#include <vector>

#include "ports/linux/cli/flags.hpp"

namespace revisit::cli {

// What a command wrote, printed by main after the command returns ("wrote FILE  (what)").
class OutputLog {
 public:
  void wrote(const std::string& path, const std::string& what) { entries_.push_back({path, what}); }
  void print() const;

 private:
  struct Entry {
    std::string path;
    std::string what;
  };
  std::vector<Entry> entries_;
};

// Everything a command's run function gets: its parsed flags and the output log.
struct CommandContext {
  const FlagSet& flags;
  OutputLog& outputs;
};

// One `revisit COMMAND`: declare() adds its flags, run() does the work and returns an exit code
// (kExitOk, kExitFailure, or kExitUsage for a flag combination that parsing cannot catch; print
// usage_error() first). To add a command: write ports/linux/cli/command_<name>.cpp defining
// `const Command& command_<name>()` and add one X(<name>) line to the table in main.cpp.
struct Command {
  const char* name;     // as typed: "insert", "mapping-experiment"
  const char* summary;  // one line for `revisit --help`
  void (*declare)(FlagSet& flags);
  int (*run)(CommandContext& context);
};

// Prints "revisit COMMAND: --flag: message" on stderr and returns kExitUsage.
int usage_error(const CommandContext& context, const std::string& flag, const std::string& message);
// Prints "revisit COMMAND: message" on stderr and returns kExitFailure.
int failure(const CommandContext& context, const std::string& message);

}  // namespace revisit::cli
