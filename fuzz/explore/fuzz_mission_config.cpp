// fuzz_mission_config: arbitrary bytes as a mission parameter file. Either an error that names
// the source ("fuzz.cfg:LINE: ..." with a line that exists, or "fuzz.cfg: ..." for a rule
// between parameters), without control characters, with the config left exactly as it was; or a
// config that keeps every range and rule and whose description parses back to the same config.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ports/linux/explore/mission_config.hpp"

namespace {

using revisit::explore_port::MissionConfig;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_mission_config: %s %s\n", what, detail.c_str());
  std::abort();
}

std::size_t line_count(const std::string& text) {
  std::size_t lines = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    ++lines;
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return lines;
}

void check_error(const std::string& text, const std::string& error) {
  for (char ch : error) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) fail("control character in error", error);
  }
  const std::string prefix = "fuzz.cfg:";
  if (error.rfind(prefix, 0) != 0) fail("error without its source", error);
  if (error.size() > prefix.size() && error[prefix.size()] == ' ') return;  // a rule
  const std::size_t colon = error.find(": ", prefix.size());
  if (colon == std::string::npos) fail("error without a message", error);
  const std::string number = error.substr(prefix.size(), colon - prefix.size());
  if (number.empty() || number.size() > 9 ||
      number.find_first_not_of("0123456789") != number.npos) {
    fail("bad line number in", error);
  }
  const std::size_t line = std::stoul(number);
  if (line < 1 || line > line_count(text)) fail("line outside the input:", error);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  MissionConfig c = revisit::explore_port::default_mission_config();
  const std::string before = revisit::explore_port::describe_config(c);
  std::string error;
  if (!revisit::explore_port::parse_config_text(text, "fuzz.cfg", c, &error)) {
    if (error.empty()) fail("failed without a message", "");
    check_error(text, error);
    if (revisit::explore_port::describe_config(c) != before) fail("a failed parse changed", error);
    return 0;
  }
  if (!revisit::explore_port::validate_mission_config(c, &error)) fail("accepted but", error);
  const std::string described = revisit::explore_port::describe_config(c);
  MissionConfig back = revisit::explore_port::default_mission_config();
  if (!revisit::explore_port::parse_config_text(described, "described.cfg", back, &error)) {
    fail("description does not parse:", error);
  }
  if (revisit::explore_port::describe_config(back) != described) fail("round trip differs", "");
  return 0;
}
