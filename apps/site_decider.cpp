// site_decider: parse -> lunarsite::plan -> write. Arguments, terminal output and exit codes
// only (cli_args.hpp lists the codes); the work is in the library.
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "cli_args.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/report.hpp"
#include "output_files.hpp"
#include "summary.hpp"

namespace {
using namespace site_decider;
std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
  g_signal = sig;
  std::signal(sig, SIG_DFL);  // a second one ends the process at once
}

int exit_code(lunarsite::PlanStatus s) {
  switch (s) {
    case lunarsite::PlanStatus::kChosen: return kOk;
    case lunarsite::PlanStatus::kChosenUnconverged: return kReach;
    case lunarsite::PlanStatus::kNoSite: return kNoSite;
    case lunarsite::PlanStatus::kReachFailed: return kReach;
    case lunarsite::PlanStatus::kRadiusBeyondReach: return kRadiusBeyondReach;
    case lunarsite::PlanStatus::kCancelled: return g_signal == SIGTERM ? kSigterm : kSigint;
  }
  return kInternal;
}

lunarsite::Mission mission_of(const Args& a) {
  lunarsite::Mission m;
  if (a.map == "-") {
    m.scenario = lunarsite::parse_scenario(std::string(std::istreambuf_iterator<char>(std::cin), {}), "<stdin>");
  } else {
    m.scenario = lunarsite::load_scenario(a.map);
  }
  auto& o = m.options;
  o.radius_km = a.radius, o.clearance_km = a.clearance, o.candidates = a.candidates.value_or(0);
  o.solve_reach = !a.csv.empty() || !a.tsvg.empty();
  if (a.mesh_tolerance) o.reach.solve.mesh.tolerance = *a.mesh_tolerance;
  if (a.time_limit) o.reach.solve.time_limit = *a.time_limit, o.reach.solve.ipopt.max_cpu_time = *a.time_limit;
  o.planner.threads = a.threads, o.planner.export_graph = a.show_graph;
  o.cancel = [] { return g_signal != 0; };
  const bool tty = isatty(STDERR_FILENO) && !a.quiet;
  if (a.verbose || tty)
    o.progress = [verbose = a.verbose](const std::string& stage, const std::string& detail) {
      if (verbose) std::cerr << "site_decider: " << stage << ": " << detail << "\n";
      else std::cerr << "\r\033[K" << stage << ": " << detail.substr(0, 100) << std::flush;
    };
  return m;
}

int run(int argc, char** argv) {
  Args a;
  if (const auto code = parse_args(argc, argv, a)) return *code;
  std::vector<Output> outs;
  for (const auto& [flag, path] : {std::pair{"--json", a.json}, {"--svg", a.svg}, {"--geojson", a.geojson},
                                   {"--trajectory-csv", a.csv}, {"--trajectory-svg", a.tsvg}})
    if (!path.empty()) outs.push_back(Output{flag, path, Output::kFile, "", false, ""});
  std::string err;
  if (const int code = prepare_outputs(outs, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return code == 1 ? kUsage : kOutput;
  }
  lunarsite::Mission m;
  try {
    m = mission_of(a);
  } catch (const lunarsite::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kBadScenario;
  }
  if (m.scenario.lander_velocity != std::array<double, 3>{0.0, 0.0, 0.0} && (m.options.radius_km || m.options.solve_reach)) {
    std::cerr << "site_decider: " << (m.options.radius_km ? "--radius" : "--trajectory-csv and --trajectory-svg")
              << (m.options.radius_km ? ": a radius describes a lander at rest; a moving lander's footprint is solved\n"
                                      : ": not available for a moving lander yet (its divert trajectory is 3-D; "
                                        "docs/moving-lander.md)\n");
    return kUsage;
  }
  std::signal(SIGINT, on_signal), std::signal(SIGTERM, on_signal), std::signal(SIGPIPE, SIG_IGN);
  lunarsite::PlanResult r;
  try {
    r = lunarsite::plan(m);
  } catch (const lunarsite::LimitExceeded& e) {
    std::cerr << "site_decider: " << e.what() << "\n";
    return kBudget;
  }
  if (m.options.progress && !a.verbose) std::cerr << "\r\033[K" << std::flush;
  if (g_signal != 0 || r.status == lunarsite::PlanStatus::kCancelled) {
    std::cerr << "site_decider: interrupted (" << (g_signal == SIGTERM ? "SIGTERM" : "SIGINT") << "): nothing written\n";
    return g_signal == SIGTERM ? kSigterm : kSigint;
  }
  // Every outcome renders the map and the JSON; the trajectory needs a solved reach.
  const bool has_traj = r.reach && !r.reach->trajectory.empty();
  std::vector<Output> ready;
  bool to_stdout = false;
  for (Output& o : outs) {
    if (o.flag == std::string("--json")) o.text = lunarsite::to_json(m, r);
    else if (o.flag == std::string("--svg")) o.text = lunarsite::map_svg(m, r, {a.show_graph});
    else if (o.flag == std::string("--geojson")) o.text = lunarsite::to_geojson(m, r);
    else if (!has_traj) {
      std::cerr << "site_decider: " << o.flag << " not written: the reach has no trajectory\n";
      continue;
    } else {
      o.text = o.flag == std::string("--trajectory-csv") ? lunarsite::trajectory_csv(*r.reach)
                                                         : lunarsite::trajectory_svg(*r.reach, m.scenario.vehicle);
    }
    to_stdout = to_stdout || o.is_stdout;
    ready.push_back(o);
  }
  if (!write_outputs(ready, err)) {
    std::cerr << "site_decider: " << err << "\n";
    return kOutput;
  }
  if (!a.quiet) print_summary(to_stdout ? std::cerr : std::cout, m, r);
  for (const auto& w : r.warnings) std::cerr << "site_decider: warning: " << w << "\n";
  if (r.status != lunarsite::PlanStatus::kChosen)
    std::cerr << "site_decider: " << lunarsite::to_string(r.status) << ": " << r.reason << "\n";
  return exit_code(r.status);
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
