// `revisit COMMAND [flags]`: the host tool. Each command lives in command_<name>.cpp.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ports/linux/cli/command.hpp"
#include "ports/linux/cli/flags.hpp"

// The command table: one X(name) line per command; command_<name>.cpp defines
// `const revisit::cli::Command& revisit::cli::command_<name>()`.
#define REVISIT_COMMANDS(X) X(insert) X(mapping_experiment) X(explore) X(experiments)

namespace revisit::cli {
#define REVISIT_DECLARE_COMMAND(name) const Command& command_##name();
REVISIT_COMMANDS(REVISIT_DECLARE_COMMAND)
#undef REVISIT_DECLARE_COMMAND
}  // namespace revisit::cli

namespace {

using revisit::cli::Command;

std::vector<const Command*> command_table() {
  std::vector<const Command*> table;
#define REVISIT_LIST_COMMAND(name) table.push_back(&revisit::cli::command_##name());
  REVISIT_COMMANDS(REVISIT_LIST_COMMAND)
#undef REVISIT_LIST_COMMAND
  return table;
}

void print_overview(std::FILE* out, const std::vector<const Command*>& table) {
  std::fprintf(out, "usage: revisit COMMAND [flags]\n\ncommands:\n");
  for (const Command* c : table) std::fprintf(out, "  %-22s %s\n", c->name, c->summary);
  std::fprintf(out, "\n`revisit COMMAND --help` lists the command's flags with their defaults;\n");
  std::fprintf(out, "`revisit --version` prints the version.\n");
  std::fprintf(out, "Exit status: 0 ok, 1 the command failed, 2 bad command line.\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace revisit::cli;
  const std::vector<const Command*> table = command_table();
  if (argc < 2) {
    print_overview(stderr, table);
    return kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_overview(stdout, table);
    return kExitOk;
  }
  if (name == "--version") {
    std::printf("revisit %s\n", REVISIT_VERSION);
    return kExitOk;
  }
  const Command* command = nullptr;
  for (const Command* c : table) {
    if (name == c->name) command = c;
  }
  if (command == nullptr) {
    std::fprintf(stderr, "revisit: unknown command '%s' (see revisit --help)\n", name.c_str());
    return kExitUsage;
  }

  FlagSet flags(command->name, command->summary);
  command->declare(flags);
  const std::vector<std::string> args(argv + 2, argv + argc);
  std::string error;
  bool help = false;
  if (!flags.parse(args, &error, &help)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return kExitUsage;
  }
  if (help) {
    std::fputs(flags.help_text().c_str(), stdout);
    return kExitOk;
  }
  if (!flags.create_output_folders(&error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return kExitFailure;
  }

  OutputLog outputs;
  CommandContext context{flags, outputs};
  const int status = command->run(context);
  std::fflush(stderr);
  outputs.print();
  return status;
}
