#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace revisit::cli {

// Exit codes shared by every command.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // the command ran and failed (I/O, capacity, bad input file)
constexpr int kExitUsage = 2;    // bad command line: unknown flag, missing or bad value

// The flags of one command: each is declared with its type, default and help text, then parsed
// from argv. Values are `--name value` or `--name=value`; a bool flag is `--name` (true) or
// `--name=true|false`. Numbers must parse completely and be finite; enums must be one of their
// choices. Flags declared without a default are required. After parse() the getters return the
// parsed value or the default; asking for an undeclared flag or the wrong type aborts (a
// programming error, not a user error).
class FlagSet {
 public:
  FlagSet(std::string command, std::string summary);

  void add_string(const std::string& name, const std::string& default_value,
                  const std::string& help);
  void add_required_string(const std::string& name, const std::string& help);
  void add_int(const std::string& name, std::int64_t default_value, const std::string& help,
               std::int64_t min_value = INT64_MIN, std::int64_t max_value = INT64_MAX);
  void add_required_int(const std::string& name, const std::string& help,
                        std::int64_t min_value = INT64_MIN, std::int64_t max_value = INT64_MAX);
  // min/max are inclusive bounds; pass -inf/+inf (the defaults) for none.
  void add_double(const std::string& name, double default_value, const std::string& help,
                  double min_value = -kInf, double max_value = kInf);
  void add_required_double(const std::string& name, const std::string& help,
                           double min_value = -kInf, double max_value = kInf);
  void add_bool(const std::string& name, bool default_value, const std::string& help);
  void add_enum(const std::string& name, const std::string& default_value,
                const std::vector<std::string>& choices, const std::string& help);
  // A file the command writes; "" means "not written". The parent folder is created by
  // create_output_folders() when the flag is set.
  void add_output_file(const std::string& name, const std::string& default_value,
                       const std::string& help);
  // A folder the command writes into; created by create_output_folders().
  void add_output_dir(const std::string& name, const std::string& default_value,
                      const std::string& help);

  // Parses argv (the command's arguments, without the program and command names).
  // Returns false with a one-line message naming the flag in *error; sets *help_requested for
  // --help / -h (and returns true).
  bool parse(const std::vector<std::string>& args, std::string* error, bool* help_requested);

  const std::string& get_string(const std::string& name) const;  // string, enum, file, dir
  std::int64_t get_int(const std::string& name) const;
  double get_double(const std::string& name) const;
  bool get_bool(const std::string& name) const;
  // True when the user gave the flag (even if equal to the default).
  bool is_set(const std::string& name) const;

  // Creates the folders of every set output file/dir flag; false with a message on failure.
  bool create_output_folders(std::string* error) const;

  // "usage: revisit COMMAND [flags]", the summary, and one line per flag with its default.
  std::string help_text() const;
  const std::string& command() const { return command_; }
  const std::string& summary() const { return summary_; }

  static constexpr double kInf = __builtin_inf();

 private:
  enum class Kind { kString, kInt, kDouble, kBool, kEnum, kOutputFile, kOutputDir };
  struct Flag {
    std::string name;
    Kind kind = Kind::kString;
    std::string help;
    bool required = false;
    bool set = false;
    std::string text;  // string/enum/file/dir value
    std::int64_t int_value = 0;
    double double_value = 0.0;
    bool bool_value = false;
    std::int64_t int_min = INT64_MIN, int_max = INT64_MAX;
    double double_min = -kInf, double_max = kInf;
    std::vector<std::string> choices;
    std::string default_text;  // as shown in --help
  };

  Flag& declare(const std::string& name, Kind kind, const std::string& help);
  const Flag& find_checked(const std::string& name, bool (*kind_ok)(Kind)) const;
  Flag* find(const std::string& name);
  bool assign(Flag& flag, const std::string& value, std::string* error);

  std::string command_;
  std::string summary_;
  std::vector<Flag> flags_;
};

// Strict number parsing shared by the flag parser and commands: the whole text must be a
// number; doubles must be finite; ints must fit. Exposed for tests.
bool parse_int(const std::string& text, std::int64_t* out);
bool parse_finite_double(const std::string& text, double* out);
// Shortest text that reads back as the same double ("0.1", "1e-05", "6").
std::string format_double(double value);
// The same for a float ("0.1", not the double 0.100000001490116).
std::string format_float(float value);
// User text for a message: control characters (terminal escapes) become '?', UTF-8 stays, and
// more than max_chars bytes are cut with "...".
std::string printable_text(const std::string& text, std::size_t max_chars);

}  // namespace revisit::cli
