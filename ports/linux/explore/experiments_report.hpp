#pragma once
// The report of `revisit experiments`: the setups of the thesis's exploration experiments, the
// numbers of each run the report compares, issue 6's targets, one campaign's report.md, and with
// several seeds the targets per seed.
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "ports/linux/explore/mission.hpp"

namespace revisit::explore_port {

// A setup of each environment, by the name `--setups` takes (its run's folder is ENV-NAME).
struct ExperimentSetup {
  const char* name;
  const char* label;    // the run's title
  const char* picture;  // heading over its heat map in the report
  const char* column;   // heading of its metrics column
  bool dynamic_world;   // the ENV-dynamic world (else ENV)
  bool static_objects;  // its dynamic boxes held in place
  const char* gain;     // --dynamic-gain: off, on (thesis), gated or revisit
};
// In the report's order.
const std::vector<ExperimentSetup>& experiment_setups();
const ExperimentSetup* find_experiment_setup(const std::string& name);

// The numbers of a run that the report compares.
struct RunNumbers {
  unsigned collisions = 0;
  double return_home = 0, latency_median = NAN, replan_median = 0, replan_p99 = 0, replan_max = 0,
         staleness = 0, brier_fo = 0, brier_of = 0;
  double session_s = 0, session_m = 0;  // mean duration and flown distance of a session
  std::size_t latency_count = 0;
  std::map<std::string, double> regions;
  std::map<std::string, double> region_voxel_rates;
  std::string dynamic_region;
};
RunNumbers numbers_of(const MissionResult& r);

// One of issue 6's targets as measured.
struct TargetCheck {
  std::string what;
  std::string measured;
  bool met = false;
  std::string group;  // "ENV, GAIN" for the gain-on/off comparisons (three targets), else ""
};
// The targets the runs in `results` (by run id, ENV-SETUP) allow to check; a target whose runs
// are missing is left out.
std::vector<TargetCheck> check_targets(const std::vector<std::string>& envs,
                                       const std::map<std::string, RunNumbers>& results);

// What a campaign (every chosen setup of every environment at one seed) ran.
struct CampaignReport {
  std::vector<std::string> envs;
  std::vector<std::string> setups;  // names, as --setups gave them
  std::string reproduce;            // the command that reruns it
};
// DIR/report.md: per environment the heat maps side by side and a metrics table, then the
// targets. Runs not (yet) in `results` show as "not run".
void write_campaign_report(const std::string& dir, const CampaignReport& c,
                           const std::map<std::string, RunNumbers>& results);
// DIR/report.md for several seeds (campaigns in DIR/seed-N/): each target per seed, in how many
// seeds it was met, and for each environment and gain the seeds in which all three of its
// comparisons with the gain off were met.
void write_seed_summary(const std::string& dir, const std::string& reproduce,
                        const std::vector<std::uint64_t>& seeds,
                        const std::vector<std::vector<TargetCheck>>& checks);

}  // namespace revisit::explore_port
