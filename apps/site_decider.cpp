// site_decider: parse -> lunarsite::plan -> write. Arguments, terminal output and exit codes
// only (cli_args.hpp lists the codes); the work is in the library.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cli_args.hpp"
#include "lunarsite/dispersion.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/report.hpp"
#ifdef LUNARSITE_HAVE_TERRAIN
#include "lunarsite/terrain.hpp"
#endif
#include "output_files.hpp"
#include "summary.hpp"

namespace {
using namespace site_decider;
std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
  g_signal = sig;
  std::signal(sig, SIG_DFL);  // a second one ends the process at once
}

// A reach that failed because no soft landing exists (a verdict, confirmed by the least-fuel
// landing: docs/vertical-descent.md) is told apart from one whose solver or budget gave out: a
// script's next step differs (another contingency, against a retry with more budget).
bool cannot_land(const lunarsite::PlanResult& r) {
  return (r.reach && r.reach->status == lunarsite::ReachStatus::kCannotLand) ||
         (r.footprint && r.footprint->status == lunarsite::FootprintStatus::kCannotLand);
}

int exit_code(const lunarsite::PlanResult& r) {
  switch (r.status) {
    case lunarsite::PlanStatus::kChosen: return kOk;
    case lunarsite::PlanStatus::kChosenUnconverged: return kReach;
    case lunarsite::PlanStatus::kNoSite: return kNoSite;
    case lunarsite::PlanStatus::kReachFailed: return cannot_land(r) ? kCannotLand : kReach;
    case lunarsite::PlanStatus::kRadiusBeyondReach: return kRadiusBeyondReach;
    case lunarsite::PlanStatus::kCancelled: return g_signal == SIGTERM ? kSigterm : kSigint;
  }
  return kInternal;
}

#ifdef LUNARSITE_HAVE_TERRAIN
std::vector<std::string> terrain_summary(const lunarsite::terrain::TerrainReport& t) {
  std::vector<std::string> lines;
  char b[8192];  // the DEM's path and CRS name are the long parts
  for (const auto& c : t.catalogs) {
    std::snprintf(b, sizeof b, "terrain: catalog %s: %zu rows, %zu craters kept (%zu below the minimum diameter, %zu too far), %.2f s",
                  c.file.c_str(), c.rows, c.kept, c.below_min_diameter, c.beyond_distance, c.seconds);
    lines.emplace_back(b);
  }
  if (const auto& d = t.dem) {
    // The rare parts only when they apply: scaled heights, and cells too isolated to fit a plane.
    char scaled[64] = "", unfit[64] = "";
    if (d->height_scale_m != 1.0) std::snprintf(scaled, sizeof scaled, ", heights in steps of %.6g m", d->height_scale_m);
    if (d->unfit_cells) std::snprintf(unfit, sizeof unfit, ", %zu with too few neighbours to fit", d->unfit_cells);
    std::snprintf(b, sizeof b,
                  "terrain: DEM %s (%dx%d, %.3g m/px%s, %d-cell window, CRS %s%s%s): %zu of %zu cells hazardous (%zu steep, %zu rough, %zu "
                  "without data%s) -> %zu polygons, %zu vertices, within %.3g m, %zu safe islands filled, %.2f s",
                  d->file.c_str(), d->width, d->height, d->pixel_m, scaled, d->window, d->crs.c_str(),
                  d->crs_id.empty() ? "" : " = ", d->crs_id.c_str(), d->hazard_cells, d->cells, d->steep_cells,
                  d->rough_cells, d->nodata_cells, unfit, d->polygons, d->vertices, d->tolerance_m, d->holes_filled,
                  d->seconds);
    lines.emplace_back(b);
  }
  return lines;
}
#endif

// The scenario, with its terrain read into obstacles where the terrain component is built.
lunarsite::Mission mission_of(const Args& a, std::vector<std::string>& summary_lines, std::vector<std::string>& origins,
                              std::vector<Input>& inputs) {
  lunarsite::Mission m;
  lunarsite::ScenarioReadOptions read;
#ifdef LUNARSITE_HAVE_TERRAIN
  read = lunarsite::terrain::read_options();
#endif
  if (a.map == "-") {
    m.scenario = lunarsite::parse_scenario(std::string(std::istreambuf_iterator<char>(std::cin), {}), "<stdin>", read);
  } else {
    m.scenario = lunarsite::load_scenario(a.map, read);
    inputs.push_back(Input{"the scenario (--map)", a.map});
  }
  for (const auto& c : m.scenario.terrain.craters) inputs.push_back(Input{"a crater catalog of the scenario (" + c.at.key + ")", c.file});
  if (m.scenario.terrain.dem) inputs.push_back(Input{"the scenario's DEM (" + m.scenario.terrain.dem->at.key + ")", m.scenario.terrain.dem->file});
#ifdef LUNARSITE_HAVE_TERRAIN
  const lunarsite::terrain::TerrainReport t = lunarsite::terrain::load_terrain(m.scenario, [] { return g_signal != 0; });
  summary_lines = terrain_summary(t);
  origins = t.origins;
#else
  (void)summary_lines, (void)origins;
#endif
  auto& o = m.options;
  lunarsite::FrontEndOptions f;
  f.radius_km = a.radius, f.clearance_km = a.clearance, f.candidates = a.candidates.value_or(0);
  f.solve_reach = !a.csv.empty() || !a.tsvg.empty();
  f.mesh_tolerance = a.mesh_tolerance, f.time_limit = a.time_limit, f.threads = a.threads;
  lunarsite::apply_front_end(f, o);
  o.planner.export_graph = a.show_graph;
  o.cancel = [] { return g_signal != 0; };
  const bool tty = isatty(STDERR_FILENO) && !a.quiet;
  if (a.verbose || tty)
    o.progress = [verbose = a.verbose](const std::string& stage, const std::string& detail) {
      if (verbose) std::cerr << "site_decider: " << stage << ": " << detail << "\n";
      else std::cerr << "\r\033[K" << stage << ": " << detail.substr(0, 100) << std::flush;
    };
  return m;
}

// Ctrl-C or SIGTERM ends the run from here on with its exit code and nothing written: during the
// terrain's reading (polled by its DEM classification) and the plan (polled by every solve).
void catch_signals() { std::signal(SIGINT, on_signal), std::signal(SIGTERM, on_signal), std::signal(SIGPIPE, SIG_IGN); }

int interrupted(const char* when) {
  std::cerr << "site_decider: interrupted (" << (g_signal == SIGTERM ? "SIGTERM" : "SIGINT") << ")" << when
            << ": nothing written\n";
  return g_signal == SIGTERM ? kSigterm : kSigint;
}

// The mission (mission_of) with the signals caught first; a scenario error is printed. Returns 0,
// or the exit code.
int read_mission(const Args& a, lunarsite::Mission& m, std::vector<std::string>& summary_lines,
                 std::vector<std::string>& origins, std::vector<Input>& inputs) {
  catch_signals();
  try {
    m = mission_of(a, summary_lines, origins, inputs);
  } catch (const lunarsite::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kBadScenario;
  } catch (const lunarsite::Cancelled&) {
    return interrupted(" while reading the terrain");
  }
  return 0;
}

// "A-B" (inclusive) or "A" into [first, last]; false when malformed.
bool parse_cases(const std::string& s, long& first, long& last) {
  const auto dash = s.find('-');
  auto whole = [](const std::string& t, long& v) {
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 10) return false;
    v = std::stol(t);
    return true;
  };
  if (dash == std::string::npos) return whole(s, first) && (last = first, true);
  return whole(s.substr(0, dash), first) && whole(s.substr(dash + 1), last) && first <= last;
}

// A dispersion campaign: each case planned (on --threads threads), its JSON line kept, all written at the end.
int run_campaign(const Args& a) {
  for (const auto& [flag, path] : {std::pair{"--json", a.json}, {"--svg", a.svg}, {"--geojson", a.geojson},
                                   {"--gpkg", a.gpkg}, {"--trajectory-csv", a.csv}, {"--trajectory-svg", a.tsvg}})
    if (!path.empty()) {
      std::cerr << "site_decider: " << flag << ": a campaign writes one JSON line per case (--jsonl), not per-plan files\n";
      return kUsage;
    }
  if (a.radius) {
    std::cerr << "site_decider: --radius: a campaign solves each case's reach for its dispersed vehicle\n";
    return kUsage;
  }
  std::vector<Output> outs{Output{"--jsonl", a.jsonl, Output::kFile, "", false, ""}};
  std::string err;
  if (const int code = prepare_outputs(outs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return code == 1 ? kUsage : kOutput;
  }
  lunarsite::Mission m;
  lunarsite::DispersionSpec spec;
  std::vector<std::string> terrain_lines, origins;
  std::vector<Input> inputs;
  if (const int code = read_mission(a, m, terrain_lines, origins, inputs)) return code;
  try {
    spec = lunarsite::load_dispersions(a.dispersions);
  } catch (const lunarsite::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kBadScenario;
  }
  inputs.push_back(Input{"the dispersion spec (--dispersions)", a.dispersions});
  if (check_outputs_spare_inputs(outs, inputs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return kUsage;
  }
  try {
    lunarsite::check_campaign(m, spec);
  } catch (const lunarsite::InvalidParameter& e) {
    std::cerr << "site_decider: " << m.scenario.source << ": " << e.what() << "\n";
    return kBadScenario;
  }
  long first = 0, last = spec.cases - 1;
  if (!a.cases.empty() && (!parse_cases(a.cases, first, last) || last >= spec.cases)) {
    std::cerr << "site_decider: --cases " << a.cases << ": must be A-B or A, within the spec's 0-" << spec.cases - 1
              << "\n";
    return kUsage;
  }
  const auto progress = m.options.progress;
  m.options.progress = nullptr;
  // The cases run on --threads threads at once, each case on one (the structured KKT solver's
  // solves run concurrently); their lines are kept in case order, so the file is the same for
  // any number of threads.
  const long n_cases = last - first + 1;
  const unsigned workers = static_cast<unsigned>(std::min<long>(std::max(1u, a.threads), n_cases));
  if (workers > 1) lunarsite::set_threads(1, m.options);  // each case on one thread, its KKT solver's too
  std::vector<lunarsite::CaseResult> results(static_cast<std::size_t>(n_cases));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n_cases));  // what a case threw
  std::atomic<long> next{first}, done{0};
  std::atomic<bool> stop{false};
  std::mutex progress_mutex;
  auto work = [&] {
    for (long k; !stop && g_signal == 0 && (k = next++) <= last;) {
      const auto slot = static_cast<std::size_t>(k - first);
      try {
        results[slot] = lunarsite::run_case(m, spec, k);
      } catch (...) {
        errors[slot] = std::current_exception();
        stop = true;
      }
      const long d = ++done;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress("campaign", std::to_string(d) + " of " + std::to_string(n_cases) + " cases done (last: case " +
                                 std::to_string(k) + ")");
      }
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::vector<std::thread> pool;
    for (unsigned w = 1; w < workers; ++w) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }
  if (g_signal != 0) {
    if (progress && !a.verbose) std::cerr << "\r\033[K" << std::flush;
    std::cerr << "site_decider: interrupted (" << (g_signal == SIGTERM ? "SIGTERM" : "SIGINT") << ") after "
              << done.load() << " of " << n_cases << " cases: nothing written\n";
    return g_signal == SIGTERM ? kSigterm : kSigint;
  }
  // The first case that threw, as one case after the other would have stopped there: over a
  // limit is exit kBudget; anything else goes on to main's handlers as before.
  for (long k = first; k <= last; ++k) {
    if (const std::exception_ptr& e = errors[static_cast<std::size_t>(k - first)]) {
      try {
        std::rethrow_exception(e);
      } catch (const lunarsite::LimitExceeded& x) {
        std::cerr << "site_decider: case " << k << ": " << x.what() << "\n";
        return kBudget;
      }
    }
  }
  std::map<std::string, long> counts;
  std::map<std::string, std::map<std::string, long>> causes;  // of each status, where the cases say
  for (const lunarsite::CaseResult& c : results) {
    ++counts[c.status];
    if (!c.cause.empty()) ++causes[c.status][c.cause];
    outs[0].text += c.line;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (progress && !a.verbose) std::cerr << "\r\033[K" << std::flush;
  if (!write_outputs(outs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return kOutput;
  }
  if (!a.quiet) {
    std::ostream& out = outs[0].is_stdout ? std::cerr : std::cout;
    for (const auto& l : terrain_lines) out << l << "\n";
    const long n = last - first + 1;
    out << "campaign: " << m.scenario.source << " x " << spec.source << ": cases " << first << "-" << last << " of "
        << spec.cases << " (master seed " << spec.seed << ")\n";
    out << "outcomes:";
    for (const auto& [status, count] : counts) {
      out << " " << status << " " << count;
      const auto it = causes.find(status);
      if (it == causes.end()) continue;
      std::string sep = " (";
      for (const auto& [cause, k] : it->second) out << sep << cause << " " << k, sep = ", ";
      out << ")";
    }
    char b[128];
    std::snprintf(b, sizeof b, "\ntime: %.2f s, %.3f cases/s\n", secs, n / std::max(secs, 1e-9));
    out << b;
  }
  return kOk;
}

int run(int argc, char** argv) {
  Args a;
  if (const auto code = parse_args(argc, argv, a)) return *code;
  if (!a.dispersions.empty()) return run_campaign(a);
  std::vector<Output> outs;
#ifndef LUNARSITE_HAVE_TERRAIN
  if (!a.gpkg.empty()) {
    std::cerr << "site_decider: --gpkg: this build of lunarsite has no terrain component (GDAL and PROJ were not "
                 "found when it was built)\n";
    return kUsage;
  }
#endif
  for (const auto& [flag, path] : {std::pair{"--json", a.json}, {"--svg", a.svg}, {"--geojson", a.geojson},
                                   {"--gpkg", a.gpkg}, {"--trajectory-csv", a.csv}, {"--trajectory-svg", a.tsvg}})
    if (!path.empty()) outs.push_back(Output{flag, path, Output::kFile, "", false, ""});
  std::string err;
  if (const int code = prepare_outputs(outs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return code == 1 ? kUsage : kOutput;
  }
  lunarsite::Mission m;
  std::vector<std::string> terrain_lines, origins;
  std::vector<Input> inputs;
  if (const int code = read_mission(a, m, terrain_lines, origins, inputs)) return code;
  if (check_outputs_spare_inputs(outs, inputs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return kUsage;
  }
  if (!a.gpkg.empty() && !m.scenario.projection) {
    std::cerr << "site_decider: --gpkg: the scenario has no 'frame': a GeoPackage is written in lunar coordinates "
                 "(docs/terrain.md)\n";
    return kUsage;
  }
  const bool moving = m.scenario.lander_velocity != std::array<double, 3>{0.0, 0.0, 0.0};
  if (moving && m.options.radius_km) {
    std::cerr << "site_decider: --radius: a radius describes a lander at rest; a moving lander's footprint is solved\n";
    return kUsage;
  }
  if (moving) m.options.solve_reach = false;  // its trajectory is the divert, solved with the site
  lunarsite::PlanResult r;
  try {
    r = lunarsite::plan(m);
  } catch (const lunarsite::LimitExceeded& e) {
    std::cerr << "site_decider: " << e.what() << "\n";
    return kBudget;
  }
  if (m.options.progress && !a.verbose) std::cerr << "\r\033[K" << std::flush;
  if (g_signal != 0 || r.status == lunarsite::PlanStatus::kCancelled) return interrupted("");
  // Every outcome renders the map and the JSON; the trajectory needs a solved reach, or a moving
  // lander's solved divert.
  const bool has_divert = r.divert && !r.divert->reach.trajectory.empty();
  const bool has_traj = (r.reach && !r.reach->trajectory.empty()) || has_divert;
  std::vector<Output> ready;
  bool to_stdout = false;
  for (Output& o : outs) {
    if (o.flag == std::string("--json")) o.text = lunarsite::to_json(m, r, {!a.reproducible});
    else if (o.flag == std::string("--svg")) o.text = lunarsite::map_svg(m, r, {a.show_graph});
    else if (o.flag == std::string("--geojson")) o.text = lunarsite::to_geojson(m, r);
#ifdef LUNARSITE_HAVE_TERRAIN
    else if (o.flag == std::string("--gpkg")) o.text = lunarsite::terrain::to_geopackage(m, r, origins);
#endif
    else if (!has_traj) {
      std::cerr << "site_decider: " << o.flag << " not written: "
                << (r.footprint ? "the plan has no divert trajectory" : "the reach has no trajectory") << " ("
                << lunarsite::to_string(r.status) << ")\n";
      continue;
    } else {
      const bool csv = o.flag == std::string("--trajectory-csv");
      o.text = has_divert ? (csv ? lunarsite::divert_csv(*r.divert) : lunarsite::divert_svg(*r.divert, m.scenario.vehicle))
                          : (csv ? lunarsite::trajectory_csv(*r.reach) : lunarsite::trajectory_svg(*r.reach, m.scenario.vehicle));
    }
    to_stdout = to_stdout || o.is_stdout;
    ready.push_back(o);
  }
  if (!write_outputs(ready, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return kOutput;
  }
  if (!a.quiet) {
    std::ostream& out = to_stdout ? std::cerr : std::cout;
    for (const auto& l : terrain_lines) out << l << "\n";
    print_summary(out, m, r);
  }
  for (const auto& w : r.warnings) std::cerr << "site_decider: warning: " << w << "\n";
  if (r.status != lunarsite::PlanStatus::kChosen)
    std::cerr << "site_decider: " << lunarsite::to_string(r.status) << ": " << r.reason << "\n";
  return exit_code(r);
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
