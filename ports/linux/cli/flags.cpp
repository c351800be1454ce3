#include "ports/linux/cli/flags.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace revisit::cli {

bool parse_int(const std::string& text, std::int64_t* out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;  // from_chars rejects a leading '+', people type it
  std::int64_t value = 0;
  const auto result = std::from_chars(first, last, value);
  if (result.ec != std::errc() || result.ptr != last) return false;
  *out = value;
  return true;
}

bool parse_finite_double(const std::string& text, double* out) {
  if (text.empty()) return false;
  // strtod skips leading white space and accepts "inf"/"nan"/hex; we accept only what a person
  // means by a finite decimal number.
  const unsigned char c0 = static_cast<unsigned char>(text[0]);
  if (std::isspace(c0)) return false;
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return false;
  if (errno == ERANGE && std::fabs(value) > 1.0) return false;  // overflow (underflow is fine)
  if (!std::isfinite(value)) return false;
  if (text.find_first_of("xXnNiI") != std::string::npos) return false;  // hex, nan, inf
  *out = value;
  return true;
}

std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string format_float(float value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

FlagSet::FlagSet(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

FlagSet::Flag& FlagSet::declare(const std::string& name, Kind kind, const std::string& help) {
  if (name.empty() || name == "help" || find(name) != nullptr) {
    std::fprintf(stderr, "internal error: flag --%s declared twice or reserved\n", name.c_str());
    std::abort();
  }
  Flag flag;
  flag.name = name;
  flag.kind = kind;
  flag.help = help;
  flags_.push_back(flag);
  return flags_.back();
}

void FlagSet::add_string(const std::string& name, const std::string& default_value,
                         const std::string& help) {
  Flag& f = declare(name, Kind::kString, help);
  f.text = default_value;
  f.default_text = default_value.empty() ? "\"\"" : default_value;
}

void FlagSet::add_required_string(const std::string& name, const std::string& help) {
  Flag& f = declare(name, Kind::kString, help);
  f.required = true;
}

void FlagSet::add_int(const std::string& name, std::int64_t default_value, const std::string& help,
                      std::int64_t min_value, std::int64_t max_value) {
  Flag& f = declare(name, Kind::kInt, help);
  f.int_value = default_value;
  f.int_min = min_value;
  f.int_max = max_value;
  f.default_text = std::to_string(default_value);
}

void FlagSet::add_required_int(const std::string& name, const std::string& help,
                               std::int64_t min_value, std::int64_t max_value) {
  Flag& f = declare(name, Kind::kInt, help);
  f.required = true;
  f.int_min = min_value;
  f.int_max = max_value;
}

void FlagSet::add_double(const std::string& name, double default_value, const std::string& help,
                         double min_value, double max_value) {
  Flag& f = declare(name, Kind::kDouble, help);
  f.double_value = default_value;
  f.double_min = min_value;
  f.double_max = max_value;
  f.default_text = format_double(default_value);
}

void FlagSet::add_required_double(const std::string& name, const std::string& help,
                                  double min_value, double max_value) {
  Flag& f = declare(name, Kind::kDouble, help);
  f.required = true;
  f.double_min = min_value;
  f.double_max = max_value;
}

void FlagSet::add_bool(const std::string& name, bool default_value, const std::string& help) {
  Flag& f = declare(name, Kind::kBool, help);
  f.bool_value = default_value;
  f.default_text = default_value ? "true" : "false";
}

void FlagSet::add_enum(const std::string& name, const std::string& default_value,
                       const std::vector<std::string>& choices, const std::string& help) {
  Flag& f = declare(name, Kind::kEnum, help);
  f.choices = choices;
  f.text = default_value;
  f.default_text = default_value;
}

void FlagSet::add_output_file(const std::string& name, const std::string& default_value,
                              const std::string& help) {
  Flag& f = declare(name, Kind::kOutputFile, help);
  f.text = default_value;
  f.default_text = default_value.empty() ? "none" : default_value;
}

void FlagSet::add_output_dir(const std::string& name, const std::string& default_value,
                             const std::string& help) {
  Flag& f = declare(name, Kind::kOutputDir, help);
  f.text = default_value;
  f.default_text = default_value.empty() ? "none" : default_value;
}

FlagSet::Flag* FlagSet::find(const std::string& name) {
  for (Flag& f : flags_) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

const FlagSet::Flag& FlagSet::find_checked(const std::string& name, bool (*kind_ok)(Kind)) const {
  for (const Flag& f : flags_) {
    if (f.name == name) {
      if (!kind_ok(f.kind)) break;
      return f;
    }
  }
  std::fprintf(stderr, "internal error: command %s reads flag --%s with the wrong type\n",
               command_.c_str(), name.c_str());
  std::abort();
}

std::string printable_text(const std::string& text, std::size_t max_chars) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max_chars; ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    out += (ch < 0x20 || ch == 0x7f) ? '?' : static_cast<char>(ch);
  }
  if (text.size() > max_chars) out += "...";
  return out;
}

static std::string printable(const std::string& text) { return printable_text(text, 60); }

static std::string quoted(const std::string& text) { return "'" + printable(text) + "'"; }

bool FlagSet::assign(Flag& flag, const std::string& value, std::string* error) {
  const std::string where = "revisit " + command_ + ": --" + flag.name + ": ";
  switch (flag.kind) {
    case Kind::kString:
    case Kind::kOutputFile:
    case Kind::kOutputDir:
      flag.text = value;
      break;
    case Kind::kInt: {
      std::int64_t v = 0;
      if (!parse_int(value, &v)) {
        *error = where + quoted(value) + " is not an integer";
        return false;
      }
      if (v < flag.int_min || v > flag.int_max) {
        *error = where + std::to_string(v) + " is outside [" + std::to_string(flag.int_min) + ", " +
                 std::to_string(flag.int_max) + "]";
        return false;
      }
      flag.int_value = v;
      break;
    }
    case Kind::kDouble: {
      double v = 0.0;
      if (!parse_finite_double(value, &v)) {
        *error = where + quoted(value) + " is not a finite number";
        return false;
      }
      if (v < flag.double_min || v > flag.double_max) {
        std::string range = "must be";
        if (std::isfinite(flag.double_min)) range += " >= " + format_double(flag.double_min);
        if (std::isfinite(flag.double_min) && std::isfinite(flag.double_max)) range += " and";
        if (std::isfinite(flag.double_max)) range += " <= " + format_double(flag.double_max);
        *error = where + format_double(v) + " " + range;
        return false;
      }
      flag.double_value = v;
      break;
    }
    case Kind::kBool:
      if (value == "true" || value == "1" || value == "yes") {
        flag.bool_value = true;
      } else if (value == "false" || value == "0" || value == "no") {
        flag.bool_value = false;
      } else {
        *error = where + quoted(value) + " is not true or false";
        return false;
      }
      break;
    case Kind::kEnum: {
      bool known = false;
      std::string list;
      for (const std::string& c : flag.choices) {
        known = known || c == value;
        list += (list.empty() ? "" : "|") + c;
      }
      if (!known) {
        *error = where + quoted(value) + " is not one of " + list;
        return false;
      }
      flag.text = value;
      break;
    }
  }
  flag.set = true;
  return true;
}

bool FlagSet::parse(const std::vector<std::string>& args, std::string* error,
                    bool* help_requested) {
  *help_requested = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      *help_requested = true;
      return true;
    }
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      *error = "revisit " + command_ + ": unexpected argument " + quoted(arg) +
               " (flags are --name value; see --help)";
      return false;
    }
    const std::size_t eq = arg.find('=');
    const std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    Flag* flag = find(name);
    if (flag == nullptr) {
      *error = "revisit " + command_ + ": unknown flag --" + printable(name) + " (see --help)";
      return false;
    }
    std::string value;
    if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
    } else if (flag->kind == Kind::kBool) {
      value = "true";
    } else {
      // A following "--x" is the next flag, not a value; "-1" is a value.
      if (i + 1 >= args.size() || args[i + 1].compare(0, 2, "--") == 0) {
        *error = "revisit " + command_ + ": --" + name + " needs a value";
        return false;
      }
      value = args[++i];
    }
    if (!assign(*flag, value, error)) return false;
  }
  for (const Flag& f : flags_) {
    if (f.required && !f.set) {
      *error = "revisit " + command_ + ": --" + f.name + " is required";
      return false;
    }
  }
  return true;
}

const std::string& FlagSet::get_string(const std::string& name) const {
  return find_checked(name,
                      [](Kind k) {
                        return k == Kind::kString || k == Kind::kEnum || k == Kind::kOutputFile ||
                               k == Kind::kOutputDir;
                      })
      .text;
}

std::int64_t FlagSet::get_int(const std::string& name) const {
  return find_checked(name, [](Kind k) { return k == Kind::kInt; }).int_value;
}

double FlagSet::get_double(const std::string& name) const {
  return find_checked(name, [](Kind k) { return k == Kind::kDouble; }).double_value;
}

bool FlagSet::get_bool(const std::string& name) const {
  return find_checked(name, [](Kind k) { return k == Kind::kBool; }).bool_value;
}

bool FlagSet::is_set(const std::string& name) const {
  return find_checked(name, [](Kind) { return true; }).set;
}

bool FlagSet::create_output_folders(std::string* error) const {
  for (const Flag& f : flags_) {
    if (f.text.empty()) continue;
    std::filesystem::path folder;
    if (f.kind == Kind::kOutputDir) {
      folder = f.text;
    } else if (f.kind == Kind::kOutputFile) {
      folder = std::filesystem::path(f.text).parent_path();
    } else {
      continue;
    }
    if (folder.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) {
      *error = "revisit " + command_ + ": --" + f.name + ": cannot create folder " +
               quoted(folder.string()) + ": " + ec.message();
      return false;
    }
  }
  return true;
}

std::string FlagSet::help_text() const {
  std::string out = "usage: revisit " + command_ + " [flags]\n" + summary_ + "\n\nflags:\n";
  for (const Flag& f : flags_) {
    std::string left = "  --" + f.name;
    switch (f.kind) {
      case Kind::kString:
        left += " TEXT";
        break;
      case Kind::kInt:
        left += " INT";
        break;
      case Kind::kDouble:
        left += " NUMBER";
        break;
      case Kind::kBool:
        break;
      case Kind::kOutputFile:
        left += " FILE";
        break;
      case Kind::kOutputDir:
        left += " DIR";
        break;
      case Kind::kEnum: {
        std::string list;
        for (const std::string& c : f.choices) list += (list.empty() ? "" : "|") + c;
        left += " " + list;
        break;
      }
    }
    if (left.size() < 32)
      left.resize(32, ' ');
    else
      left += "  ";
    out += left + f.help;
    out += f.required ? " (required)" : " (default: " + f.default_text + ")";
    out += "\n";
  }
  out += "  --help                        this text\n";
  return out;
}

}  // namespace revisit::cli
