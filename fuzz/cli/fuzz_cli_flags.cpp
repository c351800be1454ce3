// fuzz_cli_flags: arbitrary bytes as a command line (arguments split at NUL bytes) for a command
// with one flag of every kind. Either --help; or one error line without control characters that
// starts with "revisit demo: "; or every flag holds a value of its kind within its declared
// range, and the required flag was given.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ports/linux/cli/flags.hpp"

namespace {

using revisit::cli::FlagSet;

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_cli_flags: %s %s\n", what, detail.c_str());
  std::abort();
}

FlagSet make_flags() {
  FlagSet flags("demo", "every kind of flag");
  flags.add_required_string("graph", "input");
  flags.add_string("name", "x", "free text");
  flags.add_int("scans", 100, "count", 1, 1000);
  flags.add_required_int("seed", "seed", -5, INT64_MAX);
  flags.add_double("res", 0.1, "voxel size", 0.001, 10.0);
  flags.add_double("offset", 0.0, "any finite number");
  flags.add_bool("quiet", false, "less output");
  flags.add_enum("preset", "default", {"default", "fast"}, "preset");
  flags.add_output_file("out", "", "file");
  flags.add_output_dir("dir", "", "folder");
  return flags;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  std::vector<std::string> args(1);
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.emplace_back();
    } else {
      args.back() += static_cast<char>(data[i]);
    }
  }
  if (size == 0) args.clear();
  FlagSet flags = make_flags();
  std::string error;
  bool help = false;
  if (!flags.parse(args, &error, &help)) {
    if (error.rfind("revisit demo: ", 0) != 0) fail("error without the command", error);
    for (char ch : error) {
      const unsigned char u = static_cast<unsigned char>(ch);
      if (u < 0x20 || u == 0x7f) fail("control character in error", error);
    }
    return 0;
  }
  if (help) return 0;
  if (!flags.is_set("graph") || !flags.is_set("seed")) fail("required flag missing", "");
  const std::int64_t scans = flags.get_int("scans");
  if (scans < 1 || scans > 1000) fail("int outside its range", std::to_string(scans));
  if (flags.get_int("seed") < -5) fail("int below its range", "");
  const double res = flags.get_double("res");
  if (!(res >= 0.001 && res <= 10.0)) fail("double outside its range", "");
  if (!std::isfinite(flags.get_double("offset"))) fail("double not finite", "");
  const std::string& preset = flags.get_string("preset");
  if (preset != "default" && preset != "fast") fail("enum outside its choices", preset);
  (void)flags.get_bool("quiet");
  (void)flags.get_string("out");
  (void)flags.get_string("dir");
  return 0;
}
