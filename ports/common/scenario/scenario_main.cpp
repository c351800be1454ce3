// The scenario as a Linux program (host and aarch64): prints the lines the firmware prints.
#include <cstdio>
#include <string>
#include <vector>

#include "ports/common/scenario/scenario.hpp"

namespace {

class StdoutSink final : public revisit::scenario::LineSink {
 public:
  void line(const char* text) override { std::printf("%s\n", text); }
};

}  // namespace

// Usage: scenario_runner [--planner-only]
int main(int argc, char** argv) {
  revisit::scenario::ScenarioConfig config;
  if (argc > 1 && std::string(argv[1]) == "--planner-only") config.use_explorer = false;
  std::vector<unsigned char> memory(revisit::scenario::scenario_arena_bytes(config));
  StdoutSink out;
  const revisit::Status s = revisit::scenario::run(config, memory.data(), memory.size(), out);
  if (s != revisit::Status::kOk) {
    std::printf("scenario failed: %s\n", revisit::status_name(s));
    return 1;
  }
  return 0;
}
