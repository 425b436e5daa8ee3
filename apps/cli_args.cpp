#include "cli_args.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include "number_checks.hpp"

#include "lunarsite/decision.hpp"
#include "lunarsite/lunarsite.hpp"
#include "lunarsite/reach.hpp"

namespace site_decider {
namespace {
using cli_checks::number;
using cli_checks::whole;

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
// A file name: an empty one (an unset shell variable, `--json "$OUT"`) is refused, not taken as
// "no output".
const CLI::Validator kFileName(
    [](std::string& s) -> std::string { return s.empty() ? "an empty file name; expected FILE or '-'" : ""; }, "FILE");

const char* kFooter =
    "Indices are 0-based: candidate k sits at bearing 360 k / K degrees, counter-clockwise from +x.\n"
    "Exit codes: 0 a site was chosen; 1 usage error; 2 invalid scenario; 3 no feasible or reachable\n"
    "site; 4 the reach solve failed or did not converge (a site on an unconverged reach is still\n"
    "written); 5 an output cannot be written; 6 planner size guard; 7 the given radius exceeds the\n"
    "solved reach; 8 the lander cannot land softly (the reach's or the footprint's verdict); 70\n"
    "internal error; 130/143 interrupted by SIGINT/SIGTERM (nothing is written).\n"
    "Every output accepts '-' (stdout) for one of them; the summary then goes to stderr.";
}  // namespace

std::optional<int> parse_args(int argc, char** argv, Args& a) {
  const lunarsite::ReachOptions reach_defaults;
  a.threads = std::max(1u, std::thread::hardware_concurrency());
  CLI::App app{"site_decider: choose a new lunar landing site when the original one is out of reach"};
  app.footer(kFooter);
  app.set_version_flag("-V,--version", std::string("site_decider ") + lunarsite::version());
  app.add_option("--map", a.map, "scenario file (YAML, docs/scenario-format.md); '-' reads stdin")->required()->check(kFileName);
  auto* svg = app.add_option("--svg", a.svg, "write the map figure (SVG) to FILE")->check(kFileName);
  app.add_option("--json", a.json, "write the JSON report (docs/output.schema.json) to FILE")->check(kFileName);
  app.add_flag("--show-graph", a.show_graph, "draw the visibility graph's edges in the map figure")->needs(svg);
  app.add_option("--trajectory-csv", a.csv, "write the trajectory samples (CSV; solves the reach) to FILE")->check(kFileName);
  app.add_option("--trajectory-svg", a.tsvg, "write the trajectory panels (SVG; solves the reach) to FILE")->check(kFileName);
  app.add_option("--geojson", a.geojson, "write obstacles, contour, candidates and path as GeoJSON (the map's km frame)")->check(kFileName);
  app.add_option("--gpkg", a.gpkg, "write the same layers as a GeoPackage in the scenario's lunar frame "
                                   "(needs 'frame' and the terrain component; docs/terrain.md)")->check(kFileName);
  app.add_option("--radius", a.radius, "reachable radius in km; replaces the scenario's and skips the reach solve "
                                       "unless a trajectory output is asked for")
      ->check(number("a number of km > 0", 0, true));
  app.add_option("--candidates", a.candidates, "number of candidates on the contour")
      ->check(whole("a whole number in 1.." + std::to_string(lunarsite::kMaxCandidates), 1, lunarsite::kMaxCandidates));
  app.add_option("--clearance", a.clearance, "rover clearance in km")->check(number("a number of km >= 0", 0, false));
  app.add_option("--mesh-tolerance", a.mesh_tolerance,
                 "mesh-refinement tolerance of the reach solve (default " + g(reach_defaults.solve.mesh.tolerance) + ")")
      ->check(number("a number > 0", 0, true));
  app.add_option("--time-limit", a.time_limit,
                 "wall-clock budget of the reach solve, or of a moving lander's footprint and divert together, s (default " + g(reach_defaults.solve.time_limit) + ")")
      ->check(number("a number of seconds > 0", 0, true));
  app.add_option("--threads", a.threads, "threads for the visibility-graph build, the footprint's bearing solves and the KKT solver; with --dispersions, the cases run at once. The answer is the same for any number")
      ->check(whole("a whole number in 1..256", 1, 256))
      ->capture_default_str();
  app.add_flag("--reproducible", a.reproducible,
               "write the JSON without timings (null), so that the same run gives the same bytes");
  auto* disp = app.add_option("--dispersions", a.dispersions,
                              "run a dispersion campaign over the map (docs/campaigns.md): one JSON line per case")->check(kFileName);
  app.add_option("--cases", a.cases, "the campaign's cases to run, A-B (inclusive) or A; default all the spec's")
      ->needs(disp);
  auto* jsonl = app.add_option("--jsonl", a.jsonl, "write the campaign's JSON lines to FILE")->needs(disp)->check(kFileName);
  disp->needs(jsonl);
  auto* q = app.add_flag("-q,--quiet", a.quiet, "print nothing but errors and warnings");
  app.add_flag("-v,--verbose", a.verbose, "report every stage and mesh round on stderr")->excludes(q);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  return std::nullopt;
}

}  // namespace site_decider
