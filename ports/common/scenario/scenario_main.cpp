// The scenario as a Linux program (host and aarch64): prints the lines the firmware prints.
#include <cstdio>
#include <vector>

#include "ports/common/scenario/scenario.hpp"

namespace {

class StdoutSink final : public revisit::scenario::LineSink {
 public:
  void line(const char* text) override { std::printf("%s\n", text); }
};

}  // namespace

int main() {
  std::vector<unsigned char> memory(revisit::scenario::scenario_arena_bytes());
  StdoutSink out;
  const revisit::Status s = revisit::scenario::run(revisit::scenario::ScenarioConfig{},
                                                   memory.data(), memory.size(), out);
  if (s != revisit::Status::kOk) {
    std::printf("scenario failed: %s\n", revisit::status_name(s));
    return 1;
  }
  return 0;
}
