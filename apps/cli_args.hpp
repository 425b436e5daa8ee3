#pragma once
// site_decider's command line: the flags, their checks and their help text.
#include <optional>
#include <string>

namespace site_decider {

/// Exit codes (also in --help and the README).
enum Exit {
  kOk = 0,
  kUsage = 1,            // bad flags or option values
  kBadScenario = 2,      // the scenario file is invalid or cannot be read
  kNoSite = 3,           // no feasible or reachable candidate
  kReach = 4,            // the reach solve failed or did not converge (limits, solver failure)
  kOutput = 5,           // an output cannot be written
  kBudget = 6,           // the planner's size guard
  kRadiusBeyondReach = 7,  // the given radius exceeds the solved reach
  kCannotLand = 8,       // no soft landing exists (the reach's or the footprint's cannot_land)
  kInternal = 70,
  kSigint = 130,
  kSigterm = 143,
};

struct Args {
  std::string map;  // "-": stdin
  std::string json, svg, csv, tsvg, geojson, gpkg;
  std::string dispersions, cases, jsonl;  // a dispersion campaign (docs/campaigns.md)
  std::optional<double> radius, clearance, mesh_tolerance, time_limit;
  std::optional<int> candidates;
  unsigned threads = 0;  // set to the hardware concurrency by parse_args
  bool show_graph = false, quiet = false, verbose = false, reproducible = false;
};

/// Parses argv. Returns an exit code when the program should end now (help, version, a
/// usage error: the message is printed), or nullopt to go on.
std::optional<int> parse_args(int argc, char** argv, Args& args);

}  // namespace site_decider
