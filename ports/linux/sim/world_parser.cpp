#include "ports/linux/sim/world_parser.hpp"

#include <cmath>
#include <cstdlib>
#include <set>

namespace revisit::sim {
namespace {

constexpr double kMaxCoordinate_m = 10000.0;
constexpr std::size_t kMaxNameLength = 64;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

// Printable form of a token for messages: bytes outside printable ASCII become '?', long
// tokens are cut, so an error message is always one readable line.
std::string shown(std::string_view token) {
  std::string out;
  for (char c : token.substr(0, 40)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (token.size() > 40) out += "...";
  return out;
}

bool valid_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

class LineParser {
 public:
  LineParser(const std::string& file, int line, std::vector<WorldError>* errors)
      : file_(file), line_(line), errors_(errors) {}

  void error(const std::string& message) {
    errors_->push_back(WorldError{file_, line_, message});
    failed_ = true;
  }
  bool failed() const { return failed_; }

  // Decimal numbers only: no hex, no "inf"/"nan" words, the whole token must be used.
  bool number(std::string_view token, const char* what, double* out) {
    const std::string copy(token);
    bool plain = !copy.empty();
    for (char c : copy) {
      plain = plain &&
              ((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E');
    }
    char* end = nullptr;
    const double v = plain ? std::strtod(copy.c_str(), &end) : 0.0;
    if (!plain || end != copy.c_str() + copy.size()) {
      error(std::string("bad number for ") + what + ": '" + shown(token) + "'");
      return false;
    }
    if (!std::isfinite(v)) {
      error(std::string("non-finite number for ") + what + ": '" + shown(token) + "'");
      return false;
    }
    if (std::fabs(v) > kMaxCoordinate_m) {
      error(std::string(what) + " out of range (|v| <= 10000): '" + shown(token) + "'");
      return false;
    }
    *out = v;
    return true;
  }

  bool name(std::string_view token, std::string* out) {
    if (!valid_name(token)) {
      error("bad name '" + shown(token) + "' (use 1-64 of A-Z a-z 0-9 _ . -)");
      return false;
    }
    *out = std::string(token);
    return true;
  }

  // Six numbers min xyz, max xyz starting at tokens[first]; min < max on every axis.
  bool extent(const std::vector<std::string_view>& tokens, std::size_t first, Eigen::Vector3d* lo,
              Eigen::Vector3d* hi) {
    static const char* const kWhat[6] = {"xmin", "ymin", "zmin", "xmax", "ymax", "zmax"};
    double v[6] = {0, 0, 0, 0, 0, 0};
    bool ok = true;
    for (int i = 0; i < 6; ++i)
      ok = number(tokens[first + static_cast<std::size_t>(i)], kWhat[i], &v[i]) && ok;
    if (!ok) return false;
    static const char kAxis[3] = {'x', 'y', 'z'};
    for (int a = 0; a < 3; ++a) {
      if (!(v[a] < v[a + 3])) {
        error(std::string("degenerate extent: ") + kAxis[a] + "min must be below " + kAxis[a] +
              "max");
        ok = false;
      }
    }
    if (!ok) return false;
    *lo = Eigen::Vector3d(v[0], v[1], v[2]);
    *hi = Eigen::Vector3d(v[3], v[4], v[5]);
    return true;
  }

 private:
  const std::string& file_;
  int line_;
  std::vector<WorldError>* errors_;
  bool failed_ = false;
};

}  // namespace

std::string WorldError::text() const {
  if (line <= 0) return file + ": " + message;  // about the whole file (it cannot be read)
  return file + ":" + std::to_string(line) + ": " + message;
}

WorldParseResult parse_world(std::string_view text, const std::string& file_name) {
  WorldParseResult result;
  World& world = result.world;
  world.source = file_name;
  world.name = file_name;
  bool have_world_line = false;
  int home_line = 0;
  std::set<std::string> box_names;
  std::set<std::string> region_names;

  int line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (end == text.size() && line.empty()) break;

    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    LineParser p(file_name, line_number, &result.errors);
    if (line.find('\0') != std::string_view::npos) {
      p.error("NUL byte in line");
      continue;
    }
    const std::vector<std::string_view> t = split_tokens(line);
    if (t.empty()) continue;
    const std::string_view keyword = t[0];

    if (keyword == "world") {
      if (t.size() != 2) {
        p.error("expected: world NAME");
      } else if (have_world_line) {
        p.error("second 'world' line");
      } else {
        std::string n;
        if (p.name(t[1], &n)) world.name = n;
        have_world_line = true;
      }
    } else if (keyword == "home") {
      if (t.size() != 4) {
        p.error("expected: home X Y Z");
        continue;
      }
      if (home_line != 0) {
        p.error("second 'home' line (first on line " + std::to_string(home_line) + ")");
        continue;
      }
      double v[3];
      bool ok = p.number(t[1], "x", &v[0]);
      ok = p.number(t[2], "y", &v[1]) && ok;
      ok = p.number(t[3], "z", &v[2]) && ok;
      if (ok) {
        world.home = Eigen::Vector3d(v[0], v[1], v[2]);
        home_line = line_number;
      }
    } else if (keyword == "box") {
      if (t.size() < 8) {
        p.error("expected: box NAME XMIN YMIN ZMIN XMAX YMAX ZMAX [dynamic [p=P]]");
        continue;
      }
      WorldBox box;
      box.line = line_number;
      p.name(t[1], &box.name);
      p.extent(t, 2, &box.min, &box.max);
      std::size_t i = 8;
      if (i < t.size()) {
        if (t[i] != "dynamic") {
          p.error("unexpected '" + shown(t[i]) + "' after box extent (only 'dynamic [p=P]')");
        } else {
          box.dynamic = true;
          box.presence = 0.5;
          ++i;
          if (i < t.size()) {
            if (t[i].substr(0, 2) != "p=") {
              p.error("unexpected '" + shown(t[i]) + "' after 'dynamic' (expected p=P)");
            } else {
              double presence = 0.0;
              if (p.number(t[i].substr(2), "p", &presence)) {
                if (presence < 0.0 || presence > 1.0) {
                  p.error("presence probability p must be in [0, 1]");
                } else {
                  box.presence = presence;
                }
              }
            }
            ++i;
          }
          if (i < t.size()) p.error("unexpected '" + shown(t[i]) + "' at end of box line");
        }
      }
      if (!box.name.empty() && !box_names.insert(box.name).second) {
        p.error("duplicate box name '" + box.name + "'");
      }
      if (!p.failed()) world.boxes.push_back(box);
    } else if (keyword == "region") {
      if (t.size() != 8) {
        p.error("expected: region NAME XMIN YMIN ZMIN XMAX YMAX ZMAX");
        continue;
      }
      WorldRegion region;
      region.line = line_number;
      p.name(t[1], &region.name);
      p.extent(t, 2, &region.min, &region.max);
      if (!region.name.empty() && !region_names.insert(region.name).second) {
        p.error("duplicate region name '" + region.name + "'");
      }
      if (!p.failed()) world.regions.push_back(region);
    } else {
      p.error("unknown keyword '" + shown(keyword) + "' (expected world, home, box or region)");
    }
  }

  for (const WorldBox& b : world.boxes) {
    if (squared_distance_to_box(world.home, b.min, b.max) == 0.0) {
      result.errors.push_back(
          WorldError{file_name, home_line == 0 ? 1 : home_line,
                     "home is inside box '" + b.name + "' (line " + std::to_string(b.line) + ")"});
    }
  }

  world.reset_presence();
  result.ok = result.errors.empty();
  if (!result.ok) result.world = World{};
  return result;
}

}  // namespace revisit::sim
