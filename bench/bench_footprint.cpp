// bench_footprint: issue 14's performance figure in one run. The moving lander's whole
// footprint (solve_footprint, interpolation tolerance 1e-4 by default) against one converged
// planar solve of the same vehicle at rest (the circle the footprint replaces), timed in the
// same process: the ratio is the footprint's cost in planar solves (target: at most 10). With
// --moving-planar, also against the planar solve from the lander's own start along its velocity.
//   bench_footprint [--velocity E N U] [--tolerance T] [--threads K] [--kkt-threads 1|2] [--repeat R]
//                   [--quadratures off|warm|always] [--smoothing W] [--warm-duals-below E] [--handoff B]
//                   [--interpolation hermite|spline] [--initial-bearings N] [--bearing-mesh-tol T]
//                   [--planar-guess-below F] [--bearing-switch-settle S] [--kkt-split B]
//                   [--bearing-kkt-split true|false] [--bearing-ipopt NAME=VALUE ...] [--solves]
//                   [--moving-planar] [--base auto|ellipse|circle] [--map SCENARIO]
// The planar solve is timed by the fastest of R solves before the footprint and R after it (R
// default 3); the footprint is solved once (it takes tens of seconds). Prints one JSON line (after
// --solves' lines).
// --help lists the options.
#include <CLI/CLI.hpp>

#include "number_checks.hpp"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "lunarsite/footprint.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/scenario.hpp"
#include "scenario_option.hpp"
#include "form_option.hpp"
#include "ipopt_option.hpp"
#include "quadrature_option.hpp"

int main(int argc, char** argv) {
  std::vector<double> vel{-24.0, 18.0, 0.0};  // data/moving_lander.yaml: 30 m/s toward the north-west
  lunarsite::FootprintOptions fo;
  fo.tolerance = 1e-4;
  fo.threads = std::max(1u, std::thread::hardware_concurrency());
  int repeat = 3;
  // As the front ends run them: a solve alone with the KKT solver's second chain on a second
  // core, the footprint's concurrent solves on one each (docs/kkt-solver.md).
  int kkt_threads = fo.threads >= 2 ? 2 : 1;
  CLI::App app{"bench_footprint: the moving lander's footprint against one planar solve at rest, same run"};
  app.add_option("--velocity", vel, "the lander's velocity east, north, up, m/s (default -24 18 0)")->expected(3);
  app.add_option("--tolerance", fo.tolerance, "the footprint's interpolation tolerance, relative to r")
      ->check(cli_checks::kPositive);
  app.add_option("--threads", fo.threads, "threads for the bearing solves (default: the hardware's)")
      ->check(cli_checks::kPositive);
  app.add_option("--kkt-threads", kkt_threads, "the KKT solver's threads of a solve that runs alone (1 or 2)")
      ->check(CLI::Range(1, 2));
  app.add_option("--repeat", repeat, "planar solves; the fastest is the reference")->check(cli_checks::kPositive);
  add_quadrature_option(app, fo.reach.solve.quadratures);  // for both
  add_form_option(app, fo.reach.solve.form);             // for both
  add_kkt_early_stop_option(app, fo.reach.solve.ipopt.kkt_early_stop);  // for both
  add_kkt_split_option(app, fo.reach.solve.ipopt.kkt_split);            // for both
  app.add_option("--smoothing-after-rise", fo.reach.solve.mesh.smoothing_after_rise,
                 "MeshOptions::smoothing_after_rise (true/false)")
      ->check(true_or_false());
  app.add_option("--smoothing", fo.reach.solve.mesh.control_smoothing,
                 "MeshOptions::control_smoothing (the planar solve at rest never triggers it)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--warm-duals-below", fo.reach.solve.mesh.warm_duals_below, "MeshOptions::warm_duals_below (both)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--hard-warm-duals-below", fo.reach.solve.mesh.hard_warm_duals_below,
                 "MeshOptions::hard_warm_duals_below (after a hard first solve; default: every re-solve)");
  app.add_option("--first-warm-duals-cap", fo.reach.solve.mesh.first_warm_duals_cap,
                 "MeshOptions::first_warm_duals_cap (a multiple of the first solve's iterations; 0: no cap)")
      ->check(cli_checks::kNonNegative);
  bool handoff = true;
  app.add_option("--handoff", handoff,
                 "a solve left alone at the end of a batch takes the KKT's second thread (true/false; false also "
                 "keeps a batch of one solve on one thread)")
      ->check(true_or_false());
  std::string interpolation = "hermite";
  app.add_option("--interpolation", interpolation, "FootprintOptions::interpolation: hermite (r and dr/dphi) or spline (r)")
      ->check(CLI::IsMember({"hermite", "spline"}));
  app.add_option("--initial-bearings", fo.initial_bearings, "FootprintOptions::initial_bearings (>= 3)")
      ->check(CLI::Range(3, 33));
  double bearing_mesh_tol = 0;
  app.add_option("--bearing-mesh-tol", bearing_mesh_tol,
                 "MeshOptions::tolerance of the footprint's bearing solves only (default: the planar solve's)")
      ->check(cli_checks::kPositive);
  app.add_option("--planar-guess-below", fo.reach.planar_guess_below,
                 "ReachOptions::planar_guess_below (a fraction of sqrt(2 g h0); 0: the built-in guess)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--warp-below", fo.warp_below,
                 "FootprintOptions::warp_below (checks halving an interval whose check missed by at most this start "
                 "from a neighbour moved in time; 0: never)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--bearing-switch-settle", fo.bearing_switch_settle,
                 "FootprintOptions::bearing_switch_settle (a fraction of the tolerance; 0: the reach's own, 1e-6 of r)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--bearing-switch-resolution", fo.bearing_switch_resolution,
                 "FootprintOptions::bearing_switch_resolution (the bearings' min_interval as a multiple of the tolerance; 0: the reach's own, 5e-5)")
      ->check(cli_checks::kNonNegative);
  bool bearing_kkt_split = true;
  const CLI::Option* bearing_kkt_split_given = app.add_option(
      "--bearing-kkt-split", bearing_kkt_split,
      "IpoptOptions::kkt_split of the footprint's solves only (true/false; default: the planar solve's)")
      ->check(true_or_false());
  std::vector<std::pair<std::string, std::string>> bearing_ipopt;
  add_ipopt_option(app, bearing_ipopt, "--bearing-ipopt",
                   "an Ipopt option NAME=VALUE of the footprint's solves only (repeatable)");
  bool per_solve = false;
  app.add_flag("--solves", per_solve, "also one JSON line per bearing solve, in solving order, before the summary");
  bool moving_planar = false;
  app.add_flag("--moving-planar", moving_planar,
               "also time the planar solve from the lander's own start along its velocity (the footprint's solve "
               "ahead) as a second reference, the same way, and print the footprint's ratio to it");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "one line per mesh round of the bearing solves on stderr (in finishing order)");
  lunarsite::VehicleParams p;
  app.add_option("--h0", p.h0, "the vehicle's start altitude, m (default 20000; the planar reference's too)")
      ->check(cli_checks::kPositive);
  std::string base = "auto";
  app.add_option("--base", base, "FootprintOptions::base: auto (chosen by the first checks), ellipse, ellipse_ratio or circle")
      ->check(CLI::IsMember({"auto", "ellipse", "ellipse_ratio", "circle"}));
  std::string map;
  app.add_option("--map", map,
                 "a scenario: its vehicle and lander.velocity (and footprint_tolerance unless --tolerance) instead "
                 "of the defaults; the planar reference is that vehicle at rest")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  if (!map.empty()) {
    const std::optional<lunarsite::Scenario> sc = load_bench_scenario("bench_footprint", map);
    if (!sc) return 2;
    const double h0 = p.h0;
    p = sc->vehicle;
    if (app.count("--h0") > 0) p.h0 = h0;
    if (app.count("--velocity") == 0) vel = {sc->lander_velocity[0], sc->lander_velocity[1], sc->lander_velocity[2]};
    if (app.count("--tolerance") == 0) fo.tolerance = sc->footprint_tolerance;
  }
  if (base != "auto")
    fo.base = base == "circle"          ? lunarsite::FootprintBase::kCircle
              : base == "ellipse_ratio" ? lunarsite::FootprintBase::kEllipseRatio
                                        : lunarsite::FootprintBase::kEllipse;
  fo.reach.solve.ipopt.kkt_threads = kkt_threads;
  fo.interpolation = interpolation == "spline" ? lunarsite::FootprintInterpolation::kSpline
                                               : lunarsite::FootprintInterpolation::kHermite;

  // The planar reference is solved R times before the footprint and R times after it, and is the
  // fastest of those: the footprint takes tens of seconds, over which this machine's speed moves
  // (by up to a factor of two within minutes; in one run 0.49 s before, 0.30 s after).
  int planar_iterations = 0;
  const char* planar_status = "";
  const lunarsite::ReachOptions planar_options = fo.reach;
  // With --moving-planar, the planar solve from the lander's own start (its horizontal speed along
  // its velocity, its vertical velocity) too, timed the same way.
  lunarsite::PlanarStart moving_start;
  moving_start.vx = std::hypot(vel[0], vel[1]), moving_start.vh = vel[2];
  int moving_iterations = 0;
  double moving_best = INFINITY;
  auto planar_round = [&] {
    double best = INFINITY;
    for (int k = 0; k < repeat; ++k) {
      const lunarsite::ReachResult r = lunarsite::solve_reach(p, planar_options);
      best = std::min(best, r.total_seconds);
      planar_iterations = r.iterations, planar_status = lunarsite::to_string(r.status);
      if (!moving_planar) continue;
      const lunarsite::ReachResult m = lunarsite::solve_reach(p, moving_start, planar_options);
      moving_best = std::min(moving_best, m.total_seconds), moving_iterations = m.iterations;
    }
    return best;
  };
  const double planar_before_s = planar_round();
  if (!handoff) fo.reach.solve.ipopt.kkt_threads_now = [] { return 1; };  // after the planar solves
  if (bearing_mesh_tol > 0) fo.reach.solve.mesh.tolerance = bearing_mesh_tol;
  if (verbose)
    fo.reach.solve.on_iteration = [](const lunarsite::MeshIteration& it) {
      std::fprintf(stderr, "  %5d intervals %4d iterations %6.3f s, objective %.6f, estimate %.2e%s\n", it.intervals,
                   it.iterations, it.seconds, it.objective, it.max_error, it.warm_duals ? ", warm duals" : "");
    };
  if (bearing_kkt_split_given->count() > 0) fo.reach.solve.ipopt.kkt_split = bearing_kkt_split;
  for (const auto& kv : bearing_ipopt) fo.reach.solve.ipopt.extra.push_back(kv);
  const lunarsite::Footprint f = lunarsite::solve_footprint(p, {0, 0}, Eigen::Vector3d(vel[0], vel[1], vel[2]), fo);
  const double planar_after_s = planar_round();
  const double planar_s = std::min(planar_before_s, planar_after_s);
  for (const lunarsite::BearingSolve& b : f.solves) {
    if (!per_solve) break;
    char check[32] = "null";  // the initial bearings have no check (NaN)
    if (std::isfinite(b.check_error)) std::snprintf(check, sizeof check, "%.3g", b.check_error);
    char slope[32] = "null";  // a solve without a slope (NaN: no solution)
    if (std::isfinite(b.slope_m_per_rad)) std::snprintf(slope, sizeof slope, "%.6f", b.slope_m_per_rad / 1e3);
    std::printf("{\"offset_deg\": %.6f, \"r_km\": %.7f, \"status\": \"%s\", \"iterations\": %d, \"seconds\": %.3f, "
                "\"check_error\": %s, \"slope_km_per_rad\": %s}\n",
                b.offset * 180 / 3.14159265358979323846, b.r_m / 1e3, lunarsite::to_string(b.status), b.iterations,
                b.seconds, check, slope);
  }
  char moving[160] = "";  // --moving-planar: the second reference, in the same line
  if (moving_planar)
    std::snprintf(moving, sizeof moving,
                  "\"planar_moving_s\": %.4f, \"planar_moving_iterations\": %d, \"footprint_over_planar_moving\": %.1f, ",
                  moving_best, moving_iterations, f.seconds / moving_best);
  std::printf("{\"velocity_m_s\": [%g, %g, %g], \"tolerance\": %g, \"threads\": %u, \"kkt_threads\": %d, \"planar_s\": %.4f, "
              "\"planar_before_s\": %.4f, \"planar_after_s\": %.4f, \"planar_iterations\": %d, \"planar_status\": \"%s\", \"footprint_s\": %.3f, \"footprint_status\": \"%s\", "
              "\"solves\": %zu, \"iterations\": %d, \"max_interpolation_error\": %.3g, \"max_interpolation_error_m\": %.3g, \"ahead_km\": %.6f, "
              "\"across_km\": %.6f, \"behind_km\": %.6f, \"interpolation\": \"%s\", \"base\": \"%s\", \"footprint_over_planar\": %.1f, "
              "%s\"target\": 10}\n",
              vel[0], vel[1], vel[2], fo.tolerance, fo.threads, kkt_threads, planar_s, planar_before_s, planar_after_s,
              planar_iterations, planar_status, f.seconds,
              lunarsite::to_string(f.status), f.solves.size(), f.iterations, f.max_interpolation_error, f.max_interpolation_error_m, f.ahead_km,
              f.across_km, f.behind_km, interpolation.c_str(), lunarsite::to_string(f.base), f.seconds / planar_s, moving);
  return f.status == lunarsite::FootprintStatus::kSolved ? 0 : 1;
}
