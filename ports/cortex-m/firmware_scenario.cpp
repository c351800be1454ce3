// The issue-7 scenario on the Cortex-M7: map, planner and scratch in static memory, scans
// ray-cast on target, one "session"/"replan" line per step (compared with the host and
// aarch64 runs by the host preset's scenario_same_answers_everywhere test) and "cost" lines
// with instruction counts (meaningful under qemu-system-arm -icount shift=0).
#include <cstddef>
#include <cstdint>

#include "ports/common/scenario/scenario.hpp"
#include "ports/common/text_line.hpp"
#include "ports/cortex-m/instruction_counter.hpp"
#include "ports/cortex-m/semihosting.hpp"

namespace {

namespace sh = revisit::cortexm::semihost;

// The map and planner arena: fixed at build time; main() checks it covers what the scenario's
// configuration needs (see scenario_map_config / scenario_planner_config).
constexpr std::size_t kArenaBytes = 1184 * 1024;
alignas(64) std::uint8_t g_arena[kArenaBytes];

class SemihostingSink final : public revisit::scenario::LineSink {
 public:
  void line(const char* text) override {
    sh::write0(text);
    sh::write0("\n");
  }
};

class SysTickMeter final : public revisit::scenario::CostMeter {
 public:
  std::uint64_t instructions() override {
    return revisit::cortexm::InstructionCounter::instructions();
  }
};

}  // namespace

int main() {
  SemihostingSink out;
  const revisit::scenario::ScenarioConfig config;
  const std::size_t needed = revisit::scenario::scenario_arena_bytes(config);
  if (needed > kArenaBytes) {
    revisit::port::TextLine line;
    line.text("firmware_scenario: arena too small: need ").dec(needed).text(" bytes, have ");
    line.dec(kArenaBytes);
    out.line(line.c_str());
    return 2;
  }
  revisit::cortexm::InstructionCounter::start();
  SysTickMeter meter;
  const revisit::Status s = revisit::scenario::run(config, g_arena, kArenaBytes, out, &meter);
  revisit::port::TextLine line;
  line.text("firmware_scenario: ").text(revisit::status_name(s));
  out.line(line.c_str());
  return s == revisit::Status::kOk ? 0 : 1;
}
