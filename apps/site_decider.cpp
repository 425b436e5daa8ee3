// site_decider: argument parsing, terminal output and exit codes only; the work is in
// the library. Exit codes: 0 ok, 1 usage, 2 invalid scenario, 3 no feasible or reachable
// site, 4 trajectory solve failed, 5 an output cannot be written, 6 planner size guard,
// 70 internal error.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/lunarsite.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/report.hpp"
#include "lunarsite/scenario.hpp"

namespace {
enum Exit { kOk = 0, kUsage = 1, kBadScenario = 2, kNoSite = 3, kTrajectory = 4, kOutput = 5, kBudget = 6, kInternal = 70 };

struct Output {
  std::string path, text;
};

// Writes every output to a temporary file beside it, then renames them all: either every
// file is written or none is.
bool write_all(const std::vector<Output>& outs, std::string& error) {
  std::vector<std::string> temps;
  for (const auto& o : outs) {
    const std::string tmp = o.path + ".site_decider.tmp";
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (f) f << o.text;
    if (f) f.close();
    if (!f) {
      error = "cannot write '" + o.path + "'";
      std::remove(tmp.c_str());
      for (const auto& t : temps) std::remove(t.c_str());
      return false;
    }
    temps.push_back(tmp);
  }
  for (std::size_t i = 0; i < outs.size(); ++i)
    if (std::rename(temps[i].c_str(), outs[i].path.c_str()) != 0) {
      error = "cannot write '" + outs[i].path + "'";
      for (std::size_t j = i; j < temps.size(); ++j) std::remove(temps[j].c_str());
      return false;
    }
  return true;
}

std::string km(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4f km", v);
  return b;
}

int run(int argc, char** argv) {
  CLI::App app{"site_decider: choose a new lunar landing site when the original one is out of reach"};
  app.set_version_flag("--version", std::string("site_decider ") + lunarsite::version());
  std::string map, json_out, svg_out, csv_out, tsvg_out, geo_out;
  std::optional<double> radius, clearance, mesh_tol, time_limit;
  std::optional<int> candidates;
  unsigned threads = 1;
  bool show_graph = false, quiet = false, verbose = false;
  app.add_option("--map", map, "scenario file (YAML)")->required();
  app.add_option("--json", json_out, "write the JSON report to FILE, or '-' for stdout");
  app.add_option("--svg", svg_out, "write the map figure (SVG) to FILE");
  app.add_flag("--show-graph", show_graph, "draw the visibility graph's edges in the map figure");
  app.add_option("--trajectory-csv", csv_out, "write the trajectory samples (CSV) to FILE");
  app.add_option("--trajectory-svg", tsvg_out, "write the trajectory panels (SVG) to FILE");
  app.add_option("--geojson", geo_out, "write obstacles, candidates and path as GeoJSON (local km frame) to FILE");
  app.add_option("--radius", radius, "reachable radius in km (overrides the scenario; skips the reach solve)")
      ->check(CLI::PositiveNumber);
  app.add_option("--candidates", candidates, "number of candidates on the contour")->check(CLI::Range(1, 100000));
  app.add_option("--clearance", clearance, "rover clearance in km")->check(CLI::NonNegativeNumber);
  app.add_option("--mesh-tolerance", mesh_tol, "mesh-refinement tolerance of the reach solve")->check(CLI::PositiveNumber);
  app.add_option("--time-limit", time_limit, "time budget of the reach solve, s")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "threads for the visibility-graph build (0: all cores); same answer for any")
      ->check(CLI::Range(0, 256));
  auto* q = app.add_flag("--quiet", quiet, "print nothing on success");
  app.add_flag("--verbose", verbose, "report progress on stderr")->excludes(q);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }

  lunarsite::Scenario sc;
  try {
    sc = lunarsite::load_scenario(map);
  } catch (const lunarsite::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kBadScenario;
  }
  if (candidates) sc.candidates = *candidates;
  if (clearance) sc.clearance = *clearance;
  std::ostream& info = (json_out == "-") ? std::cerr : std::cout;
  auto say = [&](const std::string& s) {
    if (!quiet) info << s << "\n";
  };
  auto progress = [&](const std::string& s) {
    if (verbose) std::cerr << "site_decider: " << s << "\n";
  };

  // Reach: solved when no radius is given, or when a trajectory output is asked for.
  double R = 0;
  std::string source;
  std::optional<lunarsite::ReachResult> reach;
  const bool want_traj = !csv_out.empty() || !tsvg_out.empty();
  if (!radius && !sc.radius) source = "solved";
  if (source == "solved" || want_traj) {
    lunarsite::ReachOptions ro;
    if (mesh_tol) ro.mesh.tolerance = *mesh_tol;
    if (time_limit) ro.time_limit = *time_limit, ro.ipopt.max_cpu_time = *time_limit;
    progress("solving the maximum-downrange trajectory (Hermite-Simpson + Ipopt, mesh refinement)");
    if (verbose)
      ro.on_iteration = [&](const lunarsite::MeshIteration& h) {
        progress("  mesh " + std::to_string(h.intervals) + " intervals: " + std::to_string(h.iterations) +
                 " Ipopt iterations, x(tf) = " + std::to_string(-h.objective) + " m, error estimate " +
                 std::to_string(h.max_error) + " (" + h.solver_message + ")");
      };
    try {
      reach = lunarsite::solve_reach(sc.vehicle, ro);
    } catch (const lunarsite::InvalidParameter& e) {
      std::cerr << sc.source << ": " << e.what() << "\n";
      return kBadScenario;
    }
    if (!lunarsite::has_solution(reach->status)) {
      std::cerr << "site_decider: trajectory solve failed (" << lunarsite::to_string(reach->status)
                << "): " << reach->reason << "\n";
      return kTrajectory;
    }
  }
  if (radius) R = *radius, source = "override";
  else if (sc.radius) R = *sc.radius, source = "scenario";
  else R = reach->x_max / 1000.0;

  lunarsite::SiteQuery query;
  query.lander = sc.lander, query.target = sc.target, query.radius = R, query.candidates = sc.candidates;
  query.obstacles = sc.obstacles;
  query.options.clearance = sc.clearance;
  query.options.export_graph = show_graph;
  query.options.threads = threads;
  lunarsite::SiteDecision d;
  progress("building the tangent visibility graph and searching");
  try {
    d = lunarsite::decide_site(query);
  } catch (const lunarsite::LimitExceeded& e) {
    std::cerr << "site_decider: " << e.what() << "\n";
    return kBudget;
  } catch (const lunarsite::InvalidParameter& e) {
    std::cerr << sc.source << ": " << e.what() << "\n";
    return kBadScenario;
  }
  progress("graph: " + std::to_string(d.stats.graph_nodes) + " nodes, " + std::to_string(d.stats.graph_edges) +
           " edges, build " + std::to_string(d.stats.build_seconds) + " s, search " +
           std::to_string(d.stats.search_seconds) + " s");
  if (d.outcome != lunarsite::SiteOutcome::kChosen) {
    std::cerr << "site_decider: no landing site (" << lunarsite::to_string(d.outcome) << "): " << d.reason << "\n";
    return kNoSite;
  }

  const lunarsite::DecisionReport rep{&sc, R, source, &d, reach ? &*reach : nullptr};
  std::vector<Output> outs;
  std::string json_stdout;
  if (!json_out.empty()) {
    if (json_out == "-") json_stdout = lunarsite::to_json(rep);
    else outs.push_back({json_out, lunarsite::to_json(rep)});
  }
  if (!svg_out.empty()) outs.push_back({svg_out, lunarsite::map_svg(rep, show_graph)});
  if (!geo_out.empty()) outs.push_back({geo_out, lunarsite::to_geojson(rep)});
  if (!csv_out.empty()) outs.push_back({csv_out, lunarsite::trajectory_csv(*reach)});
  if (!tsvg_out.empty()) outs.push_back({tsvg_out, lunarsite::trajectory_svg(*reach)});
  std::string err;
  if (!write_all(outs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return kOutput;
  }

  int feasible = 0;
  for (const auto& c : d.candidates) feasible += c.status == lunarsite::CandidateStatus::kReachable;
  const auto& best = d.candidates[static_cast<std::size_t>(*d.best)];
  say("site_decider " + std::string(lunarsite::version()) + " — " + sc.source);
  if (source == "solved") {
    char b[200];
    std::snprintf(b, sizeof b, "reachable radius: %.4f km (solved: %s, tf %.2f s, fuel %.2f kg, %d intervals, %d Ipopt iterations)",
                  R, lunarsite::to_string(reach->status), reach->tf, reach->fuel_used, reach->intervals, reach->iterations);
    say(b);
  } else {
    say("reachable radius: " + km(R) + " (from the " + (source == "override" ? std::string("--radius option") : "scenario") + ")");
  }
  say("candidates: " + std::to_string(feasible) + " feasible / " + std::to_string(d.candidates.size()) + " total");
  char b[256];
  std::snprintf(b, sizeof b, "chosen site: candidate %d at (%.4f, %.4f) km, bearing %.2f deg; rover path %.4f km (%zu pieces)",
                best.index, best.position.x, best.position.y, best.bearing_deg, d.best_path.length, d.best_path.pieces.size());
  say(b);
  if (d.refined) {
    std::snprintf(b, sizeof b, "refined site:  (%.4f, %.4f) km, bearing %.4f deg; rover path %.4f km",
                  d.refined->position.x, d.refined->position.y, d.refined->bearing_deg, d.refined->path_length);
    say(b);
  }
  std::snprintf(b, sizeof b, "timings: reach %.3f s, graph %.3f s (%zu nodes, %zu edges), search %.3f s, refine %.3f s",
                reach ? reach->total_seconds : 0.0, d.stats.build_seconds, d.stats.graph_nodes, d.stats.graph_edges,
                d.stats.search_seconds, d.stats.refine_seconds);
  say(b);
  if (!json_stdout.empty()) std::cout << json_stdout;
  return kOk;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "site_decider: internal error: " << e.what() << "\n";
    return kInternal;
  }
}
