#include "ports/linux/explore/experiments_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "ports/linux/explore/report.hpp"

namespace revisit::explore_port {
namespace {

std::string pct(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f%%", 100.0 * v);
  return b;
}
std::string fixed(double v, int digits = 2) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace

const std::vector<ExperimentSetup>& experiment_setups() {
  static const std::vector<ExperimentSetup> setups = {
      {"none", "no objects", "no objects", "no objects", false, false, "off"},
      {"static-off", "static objects, gain off", "static objects, gain off", "static, off", true,
       true, "off"},
      {"dynamic-off", "dynamic objects, gain off", "dynamic objects, gain off", "dynamic, off",
       true, false, "off"},
      {"dynamic-on", "dynamic objects, gain on", "dynamic objects, gain on (thesis)", "dynamic, on",
       true, false, "on"},
      {"dynamic-gated", "dynamic objects, gated gain", "dynamic objects, gated gain (Revisit)",
       "dynamic, gated", true, false, "gated"},
      {"dynamic-revisit", "dynamic objects, thesis gain with revisits (Revisit)",
       "dynamic objects, revisits (Revisit)", "dynamic, revisits", true, false, "revisit"},
  };
  return setups;
}

const ExperimentSetup* find_experiment_setup(const std::string& name) {
  for (const ExperimentSetup& s : experiment_setups()) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

RunNumbers numbers_of(const MissionResult& r) {
  RunNumbers n;
  n.collisions = r.collisions;
  n.return_home = r.return_home_rate;
  std::vector<double> lat(r.latencies.begin(), r.latencies.end());
  const Summary l = summarise(lat);
  n.latency_count = l.count;
  if (l.count) n.latency_median = l.median;
  const Summary p = summarise(r.replan_ms);
  n.replan_median = p.median;
  n.replan_p99 = p.p99;
  n.replan_max = p.max;
  n.staleness = r.staleness_mean;
  n.brier_fo = r.brier_fo;
  n.brier_of = r.brier_of;
  n.regions = r.regions;
  n.region_voxel_rates = r.region_voxel_rates;
  n.dynamic_region = r.dynamic_region;
  const SessionMeans means = session_means(r.records);
  n.session_s = means.duration_s;
  n.session_m = means.distance_m;
  return n;
}

std::vector<TargetCheck> check_targets(const std::vector<std::string>& envs,
                                       const std::map<std::string, RunNumbers>& results) {
  std::vector<TargetCheck> checks;
  std::string group;  // of the targets added next
  auto target = [&](const std::string& what, const std::string& measured, bool met) {
    checks.push_back({what, measured, met, group});
  };
  if (!results.empty()) {
    unsigned collisions = 0;
    double worst_home = 1.0;
    for (const auto& [id, n] : results) {
      collisions += n.collisions;
      worst_home = std::min(worst_home, n.return_home);
    }
    target("0 collisions, 100% return home in every run",
           std::to_string(collisions) + " collisions, worst return home " + pct(worst_home),
           collisions == 0 && worst_home == 1.0);
  }
  if (results.count("empty-room-none")) {
    const RunNumbers& n = results.at("empty-room-none");
    double mean = 0;
    for (const auto& [g, r] : n.regions) mean += r;
    mean /= static_cast<double>(std::max<std::size_t>(1, n.regions.size()));
    bool met = mean > 0;
    std::string m;
    for (const auto& [g, r] : n.regions) {
      met = met && std::fabs(r - mean) <= 0.25 * mean;
      m += g + " " + fixed(r) + " ";
    }
    target("empty room, no objects: every region within ±25% of the mean",
           m + "(mean " + fixed(mean) + ")", met);
  }
  if (results.count("four-rooms-none")) {
    const RunNumbers& n = results.at("four-rooms-none");
    bool met = true;
    std::string m;
    for (const auto& [g, r] : n.regions) {
      if (g == "centre") continue;
      met = met && r >= 0.20 && r <= 0.30;
      m += g + " " + fixed(r) + " ";
    }
    target("four rooms, no objects: each room visited in 20–30% of sessions", m, met);
  }
  for (const std::string& env : envs) {
    for (const char* gain : {"on", "gated", "revisit"}) {
      const std::string on_id = env + "-dynamic-" + gain;
      if (!results.count(env + "-dynamic-off") || !results.count(on_id)) continue;
      const RunNumbers& off = results.at(env + "-dynamic-off");
      const RunNumbers& on = results.at(on_id);
      const std::string g = off.dynamic_region;
      if (g.empty()) continue;
      const std::string mode = gain;
      const std::string what = env + ", " +
                               (mode == "on"      ? "thesis gain"
                                : mode == "gated" ? "gated gain"
                                                  : "revisits");
      group = what;
      const double r_off = off.regions.count(g) ? off.regions.at(g) : 0.0;
      const double r_on = on.regions.count(g) ? on.regions.at(g) : 0.0;
      target(what + ": dynamic region (" + g + ") visitation ≥ 1.5× with the gain on",
             fixed(r_on) + " on vs " + fixed(r_off) + " off (" +
                 (r_off > 0 ? fixed(r_on / r_off) + "×" : std::string("off = 0")) + ")",
             r_off > 0 ? r_on >= 1.5 * r_off : r_on > 0);
      bool others = true;
      std::string m;
      for (const auto& [name, rate] : off.regions) {
        if (name == g) continue;
        const double r2 = on.regions.count(name) ? on.regions.at(name) : 0.0;
        others = others && r2 >= 0.5 * rate;
        m += name + " " + fixed(r2) + "/" + fixed(rate) + " ";
      }
      target(what + ": no other region below 50% of its gain-off rate (on/off)", m, others);
      const bool have = off.latency_count && on.latency_count;
      target(what + ": median detection latency on ≤ 0.6× off",
             have
                 ? fixed(on.latency_median, 2) + " vs " + fixed(off.latency_median, 2) + " sessions"
                 : std::string("no changes measured"),
             have && on.latency_median <= 0.6 * off.latency_median);
    }
  }
  return checks;
}

void write_campaign_report(const std::string& dir, const CampaignReport& c,
                           const std::map<std::string, RunNumbers>& results) {
  std::ofstream f(dir + "/report.md");
  f << "# Exploration experiments (thesis §4.2)\n\n";
  f << "Reproduce: `" << c.reproduce
    << "`. Each run's own report, metrics.json and per-session CSV are in its folder.\n\n";
  std::vector<const ExperimentSetup*> setups;
  for (const ExperimentSetup& s : experiment_setups()) {
    if (std::find(c.setups.begin(), c.setups.end(), s.name) != c.setups.end()) setups.push_back(&s);
  }
  for (const std::string& env : c.envs) {
    f << "## " << env << "\n\n|";
    for (const ExperimentSetup* s : setups) f << " " << s->picture << " |";
    f << "\n|";
    for (std::size_t i = 0; i < setups.size(); ++i) f << "---|";
    f << "\n|";
    std::vector<std::string> ids;
    for (const ExperimentSetup* s : setups) ids.push_back(env + "-" + s->name);
    for (const std::string& id : ids) f << " ![" << id << "](" << id << "/visitation.png) |";
    f << "\n\n| metric |";
    for (const ExperimentSetup* s : setups) f << " " << s->column << " |";
    f << "\n|---|";
    for (std::size_t i = 0; i < setups.size(); ++i) f << "---|";
    f << "\n";
    auto row = [&](const std::string& name, auto value) {
      f << "| " << name << " |";
      for (const std::string& id : ids) {
        f << " " << (results.count(id) ? value(results.at(id)) : std::string("not run")) << " |";
      }
      f << "\n";
    };
    row("collisions", [](const RunNumbers& n) { return std::to_string(n.collisions); });
    row("return home", [](const RunNumbers& n) { return pct(n.return_home); });
    std::vector<std::string> region_names;
    std::string dyn_region;
    for (const std::string& id : ids) {
      if (!results.count(id)) continue;
      if (region_names.empty()) {
        for (const auto& [name, rate] : results.at(id).regions) region_names.push_back(name);
      }
      if (!results.at(id).dynamic_region.empty()) dyn_region = results.at(id).dynamic_region;
    }
    for (const std::string& g : region_names) {
      row("region " + g + (g == dyn_region ? " (dynamic objects)" : ""),
          [&](const RunNumbers& n) { return fixed(n.regions.count(g) ? n.regions.at(g) : NAN); });
    }
    for (const std::string& g : region_names) {
      row("mean voxel visitation " + g, [&](const RunNumbers& n) {
        return fixed(n.region_voxel_rates.count(g) ? n.region_voxel_rates.at(g) : NAN);
      });
    }
    row("detection latency, median sessions, fractional (changes)", [](const RunNumbers& n) {
      return n.latency_count
                 ? fixed(n.latency_median, 1) + " (" + std::to_string(n.latency_count) + ")"
                 : std::string("-");
    });
    row("staleness mean", [](const RunNumbers& n) { return fixed(n.staleness, 4); });
    row("Brier p_fo / p_of",
        [](const RunNumbers& n) { return fixed(n.brier_fo, 3) + " / " + fixed(n.brier_of, 3); });
    row("session s / m flown, mean",
        [](const RunNumbers& n) { return fixed(n.session_s, 1) + " / " + fixed(n.session_m, 1); });
    row("replan ms median / p99 / max", [](const RunNumbers& n) {
      return fixed(n.replan_median) + " / " + fixed(n.replan_p99) + " / " + fixed(n.replan_max);
    });
    f << "\n";
  }
  f << "## Targets (issue 6)\n\n| target | measured | met |\n|---|---|---|\n";
  for (const TargetCheck& t : check_targets(c.envs, results)) {
    f << "| " << t.what << " | " << t.measured << " | " << (t.met ? "yes" : "**no**") << " |\n";
  }
  f << "\nThe replan-time target (≤ 20 ms median at the thesis configuration) is measured by "
       "`revisit-bench-explore`; the replan times above include growing the tree on the live "
       "map of each run.\n";
}

void write_seed_summary(const std::string& dir, const std::string& reproduce,
                        const std::vector<std::uint64_t>& seeds,
                        const std::vector<std::vector<TargetCheck>>& checks) {
  std::vector<std::string> whats;
  for (const auto& per_seed : checks) {
    for (const TargetCheck& t : per_seed) {
      if (std::find(whats.begin(), whats.end(), t.what) == whats.end()) whats.push_back(t.what);
    }
  }
  std::ofstream f(dir + "/report.md");
  f << "# Exploration experiments over " << seeds.size() << " seeds\n\n";
  f << "Reproduce: `" << reproduce << "`. Each seed's campaign, with its heat maps and metrics, is "
    << "in its folder:";
  for (std::uint64_t seed : seeds) {
    f << " [seed " << seed << "](seed-" << seed << "/report.md)";
  }
  f << ".\n\n## Targets (issue 6) per seed\n\n| target |";
  for (std::uint64_t seed : seeds) f << " seed " << seed << " |";
  f << " met in |\n|---|";
  for (std::size_t i = 0; i < seeds.size(); ++i) f << "---|";
  f << "---|\n";
  for (const std::string& what : whats) {
    f << "| " << what << " |";
    std::size_t met = 0, measured = 0;
    for (const auto& per_seed : checks) {
      const auto t = std::find_if(per_seed.begin(), per_seed.end(),
                                  [&](const TargetCheck& c) { return c.what == what; });
      if (t == per_seed.end()) {
        f << " not run |";
        continue;
      }
      ++measured;
      met += t->met ? 1u : 0u;
      f << " " << (t->met ? "yes" : "**no**") << ": " << t->measured << " |";
    }
    f << " " << met << " of " << measured << " |\n";
  }
  std::vector<std::string> groups;
  for (const auto& per_seed : checks) {
    for (const TargetCheck& t : per_seed) {
      if (!t.group.empty() && std::find(groups.begin(), groups.end(), t.group) == groups.end()) {
        groups.push_back(t.group);
      }
    }
  }
  if (groups.empty()) return;
  f << "\n## All three comparisons with the gain off met\n\n| environment, gain | seeds | met in "
       "|\n|---|---|---|\n";
  std::size_t all_met = 0, all_measured = 0;
  for (const std::string& g : groups) {
    std::string which;
    std::size_t met = 0, measured = 0;
    for (std::size_t i = 0; i < checks.size(); ++i) {
      bool any = false, every = true;
      for (const TargetCheck& t : checks[i]) {
        if (t.group != g) continue;
        any = true;
        every = every && t.met;
      }
      if (!any) continue;
      ++measured;
      if (every) {
        ++met;
        which += std::string(which.empty() ? "" : ", ") + std::to_string(seeds[i]);
      }
    }
    all_met += met;
    all_measured += measured;
    f << "| " << g << " | " << (which.empty() ? "none" : which) << " | " << met << " of "
      << measured << " |\n";
  }
  f << "| every environment and gain | | " << all_met << " of " << all_measured << " |\n";
}

}  // namespace revisit::explore_port
