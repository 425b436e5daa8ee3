// Convergence off the paper's vehicle (issue 11, deliverable 5): the reach solved with default
// options on a grid of 32 vehicles that vary m0, m_min, h0, td_max, tatt_max and Isp, both
// attitude-fuel models and g = 1.62 / 1.625, including the m_min = 150 kg, h0 = 15 km stall.
// One JSON line per vehicle, then a summary: how many converged with the forward-simulation
// check passed, how many cannot land (by the delta-v bound), the median and the worst time as
// ratios of the nominal vehicle's time, taken beside each vehicle's own solves (see main).
// usage: bench_grid [--repeat K] [--time-limit S] [--kkt auto|structured|mumps] [--kkt-threads 1|2]
//                   [--form separated|compressed] (--help: all options)
//                   [--switch-settle F] [--warm-duals-below E] [--warm-mu M] [--ipopt NAME=VALUE]...
//                   [--even-out-after K] [--even-out-length L] [--initial N] [--jump-tol J] [--jump-parts P]
//                   [--smoothing W] [--smoothing-trigger K]
//                   [--only NAME] [--verbose]   (one vehicle; each mesh round on stderr)
#include <algorithm>
#include <chrono>
#include <CLI/CLI.hpp>

#include "number_checks.hpp"
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ipopt_option.hpp"
#include "form_option.hpp"
#include "quadrature_option.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/vertical_descent.hpp"

namespace {
using namespace lunarsite;

struct Point {
  const char* name;
  double m0, m_min, h0, td_max, tatt_max, isp, g;
  bool signed_fuel;
  double v_up = 0.0;  // vertical velocity at the start, m/s (up positive)
};

// The nominal vehicle first; then one factor at a time, then combinations.
const Point kGrid[] = {
    {"nominal", 400, 100, 20e3, 1000, 50, 200, 1.62, false},
    {"paper_setting", 400, 100, 20e3, 1000, 50, 200, 1.625, true},
    {"m0_350", 350, 100, 20e3, 1000, 50, 200, 1.62, false},
    {"m0_450", 450, 100, 20e3, 1000, 50, 200, 1.62, false},
    {"m0_500", 500, 100, 20e3, 1000, 50, 200, 1.62, false},
    {"mmin_120", 400, 120, 20e3, 1000, 50, 200, 1.62, false},
    {"mmin_150", 400, 150, 20e3, 1000, 50, 200, 1.62, false},
    {"mmin_200", 400, 200, 20e3, 1000, 50, 200, 1.62, false},
    {"stall_mmin150_h15k", 400, 150, 15e3, 1000, 50, 200, 1.62, false},
    {"h0_10k", 400, 100, 10e3, 1000, 50, 200, 1.62, false},
    {"h0_15k", 400, 100, 15e3, 1000, 50, 200, 1.62, false},
    {"h0_25k", 400, 100, 25e3, 1000, 50, 200, 1.62, false},
    {"h0_30k", 400, 100, 30e3, 1000, 50, 200, 1.62, false},
    {"tdmax_800", 400, 100, 20e3, 800, 50, 200, 1.62, false},
    {"tdmax_1200", 400, 100, 20e3, 1200, 50, 200, 1.62, false},
    {"tdmax_1500", 400, 100, 20e3, 1500, 50, 200, 1.62, false},
    {"tatt_30", 400, 100, 20e3, 1000, 30, 200, 1.62, false},
    {"tatt_80", 400, 100, 20e3, 1000, 80, 200, 1.62, false},
    {"isp_180", 400, 100, 20e3, 1000, 50, 180, 1.62, false},
    {"isp_250", 400, 100, 20e3, 1000, 50, 250, 1.62, false},
    {"isp_300", 400, 100, 20e3, 1000, 50, 300, 1.62, false},
    {"signed_g162", 400, 100, 20e3, 1000, 50, 200, 1.62, true},
    {"abs_g1625", 400, 100, 20e3, 1000, 50, 200, 1.625, false},
    {"heavy_strong", 500, 150, 20e3, 1500, 80, 250, 1.62, false},
    {"light_weak", 350, 120, 15e3, 800, 30, 200, 1.62, false},
    {"high_efficient", 400, 100, 30e3, 1200, 50, 300, 1.625, true},
    {"low_short_fuel", 400, 200, 10e3, 1000, 50, 200, 1.62, false},
    {"stall_signed", 400, 150, 15e3, 1000, 50, 200, 1.625, true},
    {"stall_isp250", 400, 150, 15e3, 1000, 50, 250, 1.62, false},
    {"mmin150_tdmax1200", 400, 150, 20e3, 1200, 50, 200, 1.62, false},
    {"m0_450_h25k_signed", 450, 100, 25e3, 1000, 50, 200, 1.625, true},
    {"tatt30_isp180_h25k", 400, 100, 25e3, 1000, 30, 180, 1.62, false},
};

VehicleParams vehicle(const Point& p) {
  VehicleParams v;
  v.m0 = p.m0, v.m_min = p.m_min, v.h0 = p.h0, v.td_max = p.td_max, v.tatt_max = p.tatt_max, v.isp = p.isp;
  v.g = v.g0 = p.g;
  v.attitude_fuel = p.signed_fuel ? AttitudeFuel::kSigned : AttitudeFuel::kAbsolute;
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  ReachOptions o;
  std::string only, custom;
  int repeat = 3;
  bool verbose = false;
  CLI::App app{"bench_grid: the reach solve over the vehicle grid; time over the nominal vehicle's"};
  app.add_option("--only", only, "one grid point by name");
  app.add_option("--vehicle", custom,
                 "one vehicle of your own instead of the grid: m0,m_min,h0,td_max,tatt_max,isp,g,abs|signed[,v_up]");
  app.add_option("--repeat", repeat, "solves per vehicle, timed by the fastest (the nominal at least 3)")
      ->check(cli_checks::kPositive);
  app.add_option("--switch-settle", o.solve.mesh.switch_settle, "MeshOptions::switch_settle")->check(cli_checks::kPositive);
  app.add_option("--warm-duals-below", o.solve.mesh.warm_duals_below, "MeshOptions::warm_duals_below")
      ->check(cli_checks::kNonNegative);
  app.add_option("--hard-warm-duals-below", o.solve.mesh.hard_warm_duals_below,
                 "MeshOptions::hard_warm_duals_below (after a hard first solve; default: every re-solve)");
  app.add_option("--first-warm-duals-cap", o.solve.mesh.first_warm_duals_cap,
                 "MeshOptions::first_warm_duals_cap (a multiple of the first solve's iterations; 0: no cap)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--warm-mu", o.solve.ipopt.warm_mu_init, "IpoptOptions::warm_mu_init")->check(cli_checks::kPositive);
  app.add_option("--warm-dual-mu", o.solve.ipopt.warm_dual_mu_init, "IpoptOptions::warm_dual_mu_init")
      ->check(cli_checks::kPositive);
  app.add_option("--even-out-after", o.solve.mesh.even_out_after, "MeshOptions::even_out_after")->check(cli_checks::kNonNegative);
  app.add_option("--even-out-above", o.solve.mesh.even_out_above, "MeshOptions::even_out_above");
  app.add_option("--even-out-length", o.solve.mesh.even_out_length, "MeshOptions::even_out_length")->check(cli_checks::kPositive);
  app.add_option("--initial", o.solve.mesh.initial_intervals, "first mesh's intervals")->check(cli_checks::kPositive);
  app.add_option("--smoothing", o.solve.mesh.control_smoothing, "control smoothing weight")->check(cli_checks::kNonNegative);
  app.add_option("--smoothing-trigger", o.solve.mesh.smoothing_trigger, "MeshOptions::smoothing_trigger")
      ->check(cli_checks::kNonNegative);
  app.add_option("--smoothing-after-rise", o.solve.mesh.smoothing_after_rise,
                 "MeshOptions::smoothing_after_rise (true/false)")
      ->check(true_or_false());
  app.add_option("--smoothing-rise-above", o.solve.mesh.smoothing_rise_above, "MeshOptions::smoothing_rise_above");
  app.add_option("--jump-tol", o.solve.mesh.jump_tolerance, "control-jump tolerance")->check(cli_checks::kPositive);
  app.add_option("--jump-parts", o.solve.mesh.jump_parts, "parts a jump interval is split into")->check(cli_checks::kPositive);
  add_ipopt_option(app, o.solve.ipopt.extra);
  app.add_flag("--verbose", verbose, "one line per mesh round on stderr");
  add_quadrature_option(app, o.solve.quadratures);
  app.add_option_function<double>("--time-limit", [&](double t) { o.solve.time_limit = o.solve.ipopt.max_wall_time = t; },
                                  "each vehicle's time limit, s")->check(cli_checks::kPositive);
  app.add_option("--kkt-threads", o.solve.ipopt.kkt_threads, "structured KKT solver's threads (1 or 2)")
      ->check(CLI::Range(1, 2));
  add_kkt_split_option(app, o.solve.ipopt.kkt_split);
  add_kkt_option(app, o.solve.ipopt.kkt_solver);
  add_kkt_early_stop_option(app, o.solve.ipopt.kkt_early_stop);
  add_form_option(app, o.solve.form);
  CLI11_PARSE(app, argc, argv);
  if (verbose)
    o.solve.on_iteration = [](const MeshIteration& it) {
      std::fprintf(stderr,
                   "  %4d intervals: %4d iterations %.3f s, objective %.6f, estimate %.2e, smoothing %g, %s, KKT %ld/%ld "
                   "(%ld stopped early)\n",
                   it.intervals, it.iterations, it.seconds, it.objective, it.max_error, it.control_smoothing,
                   it.warm_duals ? "duals" : "primal", it.structured_factorizations, it.mumps_factorizations,
                   it.early_stops);
    };
  // Each vehicle's time is taken over the nominal vehicle's solved beside it: before each of the
  // vehicle's solves, one solve of the nominal vehicle, and the ratio is the fastest of the
  // vehicle's over the fastest of those. This machine's speed moves by up to a factor of two
  // within minutes, and the grid takes several: a nominal time taken once at the start made
  // the ratios of the vehicles solved in a slow minute look worse than they are, and those of a
  // fast minute better. Every time is the fastest of `repeat` solves (the nominal vehicle's own
  // line: of max(3, repeat)); the iterations do not depend on it.
  std::vector<Point> grid(std::begin(kGrid), std::end(kGrid));
  if (!custom.empty()) {
    Point c{"vehicle", 0, 0, 0, 0, 0, 0, 0, false};
    char fuel[16] = "";
    const int n = std::sscanf(custom.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%15[a-z],%lf", &c.m0, &c.m_min, &c.h0,
                              &c.td_max, &c.tatt_max, &c.isp, &c.g, fuel, &c.v_up);
    if (n < 8 || (std::string(fuel) != "abs" && std::string(fuel) != "signed")) {
      std::fprintf(stderr, "bench_grid: --vehicle needs m0,m_min,h0,td_max,tatt_max,isp,g,abs|signed[,v_up]\n");
      return 1;
    }
    c.signed_fuel = std::string(fuel) == "signed";
    grid.push_back(c);
    only = c.name;
  }
  const VehicleParams nominal_vehicle = vehicle(kGrid[0]);
  ReachOptions reference = o;  // the nominal solves beside a vehicle: not reported by --verbose
  reference.solve.on_iteration = nullptr;
  auto timed = [](const VehicleParams& v, const ReachOptions& options, ReachResult& r, double v_up = 0.0) {
    const auto t0 = std::chrono::steady_clock::now();
    PlanarStart start;
    start.vh = v_up;
    r = solve_reach(v, start, options);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<double> ratios;
  std::string worst_name;
  double nominal_min = INFINITY, worst_ratio = 0;
  int converged = 0, cannot_land = 0, failed = 0;
  for (const Point& p : grid) {
    if (!only.empty() && only != p.name) continue;
    const bool is_nominal = &p == &grid[0];
    const VehicleParams v = vehicle(p);
    ReachResult r, rn;
    double s = INFINITY, sn = INFINITY;
    for (int k = 0; k < (is_nominal ? std::max(3, repeat) : repeat); ++k) {
      if (!is_nominal) sn = std::min(sn, timed(nominal_vehicle, reference, rn));
      s = std::min(s, timed(v, o, r, p.v_up));
    }
    if (is_nominal) sn = s;
    nominal_min = std::min(nominal_min, sn);
    const double ratio = s / sn;
    const bool sim_ok = r.simulation && std::abs(r.simulation->h_final) < 1.0 && r.simulation->x_miss < 10.0;
    const bool ok = r.status == ReachStatus::kConverged && sim_ok;
    if (r.status == ReachStatus::kCannotLand) {
      ++cannot_land;
    } else {
      (ok ? converged : failed) += 1;
      ratios.push_back(ratio);
      if (ratio > worst_ratio) worst_ratio = ratio, worst_name = p.name;
    }
    // Independent evidence of "can land": the vertical descent's fuel margin (vertical_descent.hpp;
    // positive: a soft landing exists), null when even full thrust does not stop the fall.
    const VerticalDescent vd = vertical_descent(v, p.v_up);
    char margin[32];
    if (vd.stops) std::snprintf(margin, sizeof margin, "%.3f", vd.fuel_margin);
    else std::snprintf(margin, sizeof margin, "null");
    std::printf("{\"vehicle\":\"%s\",\"status\":\"%s\",\"sim_ok\":%s,\"x_max_km\":%.6f,\"seconds\":%.3f,"
                "\"nominal_s\":%.3f,\"ratio\":%.2f,\"iterations\":%d,\"intervals\":%d,\"error\":%.3g,"
                "\"vertical_margin_kg\":%s,\"reason\":\"%s\"}\n",
                p.name, to_string(r.status), sim_ok ? "true" : "false", r.x_max / 1000, s, sn, ratio, r.iterations,
                r.intervals, r.error_estimate, margin,
                r.status == ReachStatus::kConverged ? "" : r.reason.substr(0, 120).c_str());
    std::fflush(stdout);
  }
  if (!only.empty()) return failed == 0 ? 0 : 1;
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios.empty() ? 0 : ratios[ratios.size() / 2];
  std::printf("{\"summary\":true,\"vehicles\":%zu,\"converged\":%d,\"cannot_land\":%d,\"not_converged\":%d,"
              "\"nominal_s\":%.3f,\"median_ratio\":%.2f,\"worst_ratio\":%.2f,\"worst_vehicle\":\"%s\"}\n",
              sizeof kGrid / sizeof kGrid[0], converged, cannot_land, failed, nominal_min, median, worst_ratio,
              worst_name.c_str());
  return failed == 0 ? 0 : 1;
}
