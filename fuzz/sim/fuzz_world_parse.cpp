// fuzz_world_parse: arbitrary bytes as a world file. Either errors, each "fuzz.world:LINE: ..."
// with a line that exists, and no world; or no errors and a world that keeps every rule of the
// format (names, finite bounded numbers, min < max, presence in [0, 1], home outside the boxes)
// and that prints back to a text which parses to exactly the same world.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <string_view>

#include "ports/linux/sim/world_parser.hpp"

namespace {

using revisit::sim::parse_world;
using revisit::sim::World;

[[noreturn]] void fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "fuzz_world_parse: %s %s\n", what, detail.c_str());
  std::abort();
}

bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  for (char c : n) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool valid_number(double v) { return std::isfinite(v) && std::fabs(v) <= 10000.0; }

void check_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& name) {
  for (int i = 0; i < 3; ++i) {
    if (!valid_number(lo[i]) || !valid_number(hi[i])) fail("number out of range in", name);
    if (!(lo[i] < hi[i])) fail("min >= max in", name);
  }
}

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string print(const World& w) {
  std::string t = "world " + w.name + "\nhome " + num(w.home.x()) + " " + num(w.home.y()) + " " +
                  num(w.home.z()) + "\n";
  auto corners = [](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return num(lo.x()) + " " + num(lo.y()) + " " + num(lo.z()) + " " + num(hi.x()) + " " +
           num(hi.y()) + " " + num(hi.z());
  };
  for (const auto& b : w.boxes) {
    t += "box " + b.name + " " + corners(b.min, b.max);
    if (b.dynamic) t += " dynamic p=" + num(b.presence);
    t += "\n";
  }
  for (const auto& r : w.regions) t += "region " + r.name + " " + corners(r.min, r.max) + "\n";
  return t;
}

bool same(const World& a, const World& b) {
  if (a.name != b.name || a.home != b.home || a.boxes.size() != b.boxes.size() ||
      a.regions.size() != b.regions.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    const auto &x = a.boxes[i], &y = b.boxes[i];
    if (x.name != y.name || x.min != y.min || x.max != y.max || x.dynamic != y.dynamic ||
        x.presence != y.presence) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.regions.size(); ++i) {
    const auto &x = a.regions[i], &y = b.regions[i];
    if (x.name != y.name || x.min != y.min || x.max != y.max) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  int lines = 1;
  for (char c : text) lines += c == '\n';
  const auto r = parse_world(text, "fuzz.world");
  if (!r.ok) {
    if (r.errors.empty()) fail("no world and no error");
    for (const auto& e : r.errors) {
      if (e.file != "fuzz.world" || e.line < 0 || e.line > lines || e.message.empty()) {
        fail("bad error location:", e.text());
      }
      const std::string prefix = "fuzz.world:" + std::to_string(e.line) + ": ";
      if (e.text().compare(0, prefix.size(), prefix) != 0) fail("bad error text:", e.text());
    }
    return 0;
  }
  if (!r.errors.empty()) fail("a world with errors");
  const World& w = r.world;
  std::set<std::string> box_names, region_names;
  for (const auto& b : w.boxes) {
    if (!valid_name(b.name) || !box_names.insert(b.name).second) fail("box name", b.name);
    check_box(b.min, b.max, b.name);
    if (!(b.presence >= 0.0 && b.presence <= 1.0)) fail("presence of", b.name);
    if (!b.dynamic && b.presence != 1.0) fail("static box not always present:", b.name);
    // The home position lies outside every box (strictly inside is the error; on a face is a
    // matter of the parser's convention, so only the interior is checked).
    bool inside = true;
    for (int i = 0; i < 3; ++i) inside &= w.home[i] > b.min[i] && w.home[i] < b.max[i];
    if (inside) fail("home inside box", b.name);
  }
  for (const auto& g : w.regions) {
    if (!valid_name(g.name) || !region_names.insert(g.name).second) fail("region name", g.name);
    check_box(g.min, g.max, g.name);
  }
  for (int i = 0; i < 3; ++i) {
    if (!valid_number(w.home[i])) fail("home out of range");
  }
  if (w.present.size() != w.boxes.size()) fail("presence flags per box");
  const std::string again = print(w);
  const auto r2 = parse_world(again, "fuzz.world");
  if (!r2.ok) fail("the printed world does not parse:", r2.errors.front().text() + "\n" + again);
  if (!same(w, r2.world)) fail("the printed world parses differently:", again);
  return 0;
}
