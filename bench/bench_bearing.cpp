// bench_bearing: lunarsite's 3-D reach along one bearing (solve_bearing_reach, converged mesh),
// for bench/run-crossrange.sh to set against the CasADi reference (bench/casadi_3d_ref.py).
//   bench_bearing [--velocity E N U] [--bearing DEG] [--csv FILE [--samples M]] [--mesh FILE]  -> one JSON line
//   --from DEG [--reuse-mesh]: first solves DEG, then the bearing warm-started from it (as the
//   footprint does; --reuse-mesh: on its mesh with its multipliers), and prints both.
//   --smoothing W, --smoothing-trigger K: MeshOptions' control smoothing; --verbose: one line per mesh round.
//   --from-refinements K: with --from, max_refinements of that first solve (0: its first mesh only), as a 3-D solve.
//   --sweep STEP: from --bearing to 180 deg in steps, each from the one before; --planar: the planar
//   reach from the velocity's along-track part. --max-refinements K, --mesh-tol T: MeshOptions';
//   --sweep-refinements K: with --sweep, max_refinements for every bearing after the first (0: each
//   on its predecessor's mesh alone). --m0, --m-min, --h0: another vehicle (a campaign's case:
//   docs/vertical-descent.md, "Moving starts"). --kkt-split B: IpoptOptions::kkt_split. The JSON line ends
//   with the result's reason.
//   --warp-from A --warp-other B: solves A and B, then --bearing from A or B moved in time as the
//   footprint's warped checks start (FootprintOptions::warp_below). --map SCENARIO: its vehicle
//   and velocity.
//   --help lists the options.
// --csv writes the solution in the bearing's frame at the mesh's nodes and midpoints (or, with
// --samples M, at M + 1 equal steps of time): t, the 11 states, the 5 controls;
// casadi_3d_ref.py --guess starts from it. --mesh
// writes the converged mesh, one node time per line as a fraction of tf (casadi_3d_ref.py --mesh).
#include <CLI/CLI.hpp>

#include "number_checks.hpp"
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "form_option.hpp"
#include "ipopt_option.hpp"
#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/errors.hpp"
#include "footprint_common.hpp"
#include "lunarsite/scenario.hpp"
#include "scenario_option.hpp"
#include "lunarsite/units.hpp"

int main(int argc, char** argv) {
  Eigen::Vector3d v(30, 0, 0);
  double bearing_deg = 90;
  std::string csv, mesh;
  int samples = 0;
  double from_deg = NAN;
  bool verbose = false;
  bool reuse_mesh = false;
  double sweep_deg = 0;
  double warp_deg = NAN, warp_other_deg = NAN;
  bool planar = false;
  lunarsite::ReachOptions o;
  std::vector<double> vel;
  CLI::App app{"bench_bearing: lunarsite's 3-D reach along one bearing; one JSON line per solve"};
  app.add_option("--velocity", vel, "the lander's velocity east, north, up, m/s (default 30 0 0)")->expected(3);
  app.add_option("--bearing", bearing_deg, "bearing, degrees counter-clockwise from east (default 90)");
  app.add_option("--csv", csv, "write the solution in the bearing's frame");
  app.add_option("--samples", samples, "with --csv: M + 1 equal steps of time instead of the nodes")->check(cli_checks::kPositive);
  app.add_option("--mesh", mesh, "write the converged mesh (node times over tf)");
  app.add_option("--from", from_deg, "first solve this bearing, then the bearing warm-started from it");
  app.add_flag("--reuse-mesh", reuse_mesh, "with --from or --sweep: on its mesh with its multipliers");
  app.add_option("--warp-from", warp_deg,
                 "with --warp-other: solve these two bearings, then --bearing between them started as the "
                 "footprint's warped checks are (detail::warped_start; prints all three)");
  app.add_option("--warp-other", warp_other_deg, "the other neighbour of --warp-from");
  app.add_option("--sweep", sweep_deg, "from --bearing to 180 in these steps, each from the one before")
      ->check(cli_checks::kPositive);
  app.add_flag("--planar", planar, "the planar reach from the velocity's along-track part instead");
  app.add_option("--smoothing", o.solve.mesh.control_smoothing, "control smoothing weight")->check(cli_checks::kNonNegative);
  app.add_option("--smoothing-after-rise", o.solve.mesh.smoothing_after_rise,
                 "MeshOptions::smoothing_after_rise (true/false)")
      ->check(true_or_false());
  app.add_option("--smoothing-trigger", o.solve.mesh.smoothing_trigger, "MeshOptions::smoothing_trigger")
      ->check(cli_checks::kNonNegative);
  app.add_option("--warm-mu", o.solve.ipopt.warm_mu_init, "IpoptOptions::warm_mu_init")->check(cli_checks::kPositive);
  app.add_option("--warm-dual-mu", o.solve.ipopt.warm_dual_mu_init, "IpoptOptions::warm_dual_mu_init")
      ->check(cli_checks::kPositive);
  app.add_option("--warm-duals-below", o.solve.mesh.warm_duals_below, "MeshOptions::warm_duals_below")
      ->check(cli_checks::kNonNegative);
  app.add_option("--hard-warm-duals-below", o.solve.mesh.hard_warm_duals_below,
                 "MeshOptions::hard_warm_duals_below (after a hard first solve; default: every re-solve)");
  app.add_option("--first-warm-duals-cap", o.solve.mesh.first_warm_duals_cap,
                 "MeshOptions::first_warm_duals_cap (a multiple of the first solve's iterations; 0: no cap)")
      ->check(cli_checks::kNonNegative);
  app.add_option("--max-refinements", o.solve.mesh.max_refinements, "MeshOptions::max_refinements")
      ->check(cli_checks::kNonNegative);
  int from_refinements = -1;
  app.add_option("--from-refinements", from_refinements,
                 "with --from: max_refinements of the --from solve (0: its first mesh only), as a 3-D solve")
      ->check(cli_checks::kNonNegative);
  int sweep_refinements = -1;
  app.add_option("--sweep-refinements", sweep_refinements, "with --sweep: max_refinements after the first bearing")
      ->check(cli_checks::kNonNegative);
  app.add_option("--mesh-tol", o.solve.mesh.tolerance, "MeshOptions::tolerance")->check(cli_checks::kPositive);
  app.add_option("--initial", o.solve.mesh.initial_intervals, "MeshOptions::initial_intervals (the first mesh)")
      ->check(cli_checks::kPositive);
  app.add_flag("--verbose", verbose, "one line per mesh round");
  bool no_axis = false;
  app.add_flag("--no-planar-on-axis", no_axis, "the 3-D solve also with no cross-track velocity (ReachOptions::planar_on_axis off)");
  app.add_option("--planar-guess-below", o.planar_guess_below,
                 "ReachOptions::planar_guess_below (a fraction of sqrt(2 g h0); 0: the built-in guess)")
      ->check(cli_checks::kNonNegative);
  lunarsite::VehicleParams p;
  CLI::Option* m0 = app.add_option("--m0", p.m0, "the vehicle's start mass, kg (default 400)")->check(cli_checks::kPositive);
  CLI::Option* m_min = app.add_option("--m-min", p.m_min, "its dry mass, kg (default 100)")->check(cli_checks::kPositive);
  CLI::Option* h0 = app.add_option("--h0", p.h0, "its start altitude, m (default 20000)")->check(cli_checks::kPositive);
  add_ipopt_option(app, o.solve.ipopt.extra);
  add_form_option(app, o.solve.form);
  add_kkt_option(app, o.solve.ipopt.kkt_solver);
  add_kkt_early_stop_option(app, o.solve.ipopt.kkt_early_stop);
  add_kkt_split_option(app, o.solve.ipopt.kkt_split);
  std::string map;
  // The scenario's vehicle replaces the whole of p: the vehicle flags would be overwritten, so they
  // are refused beside it (--velocity still overrides the scenario's).
  app.add_option("--map", map, "a scenario: its vehicle and lander.velocity instead of the defaults")
      ->check(CLI::ExistingFile)
      ->excludes(m0)
      ->excludes(m_min)
      ->excludes(h0);
  CLI11_PARSE(app, argc, argv);
  if (!map.empty()) {
    const std::optional<lunarsite::Scenario> sc = load_bench_scenario("bench_bearing", map);
    if (!sc) return 2;
    p = sc->vehicle;
    v = {sc->lander_velocity[0], sc->lander_velocity[1], sc->lander_velocity[2]};
  }
  if (!vel.empty()) v = {vel[0], vel[1], vel[2]};
  if (no_axis) o.planar_on_axis = false;
  try {
    p.validate();
  } catch (const lunarsite::InvalidParameter& e) {
    std::fprintf(stderr, "bench_bearing: %s\n", e.what());
    return 2;
  }
  auto rounds = [&](const lunarsite::ReachResult& r) {
    if (verbose)
      for (const lunarsite::MeshIteration& h : r.history)
        std::printf("  %5d intervals %4d iterations %4d factorizations %.3f s, estimate %.2e, objective %.6f, smoothing %g\n",
                    h.intervals, h.iterations, static_cast<int>(h.structured_factorizations + h.mumps_factorizations), h.seconds,
                    h.max_error, h.objective, h.control_smoothing);
  };
  // dr_dbearing_km: d r / d bearing from the multipliers (bearing_derivative), km/rad; null for --planar.
  auto print = [&](const lunarsite::ReachResult& r, double b_deg) {
    const double d = planar ? NAN : lunarsite::bearing_derivative(r, b_deg * lunarsite::units::kDeg, v);
    std::printf("{\"r_km\": %.10g, \"dr_dbearing_km\": %s, \"tf_s\": %.10g, \"status\": \"%s\", \"intervals\": %d, "
                "\"iterations\": %d, \"seconds\": %.4g, \"error_estimate\": %.3g, \"rounds\": %zu, "
                "\"sim_x_km\": %s, \"sim_h_m\": %s, \"reason\": \"%s\"}\n",
                r.x_max / 1000, std::isfinite(d) ? std::to_string(d / 1000).c_str() : "null", r.tf,
                lunarsite::to_string(r.status), r.intervals, r.iterations, r.total_seconds, r.error_estimate,
                r.history.size(), r.simulation ? std::to_string(r.simulation->x_final / 1000).c_str() : "null",
                r.simulation ? std::to_string(r.simulation->h_final).c_str() : "null", r.reason.c_str());
  };
  if (planar) {
    // The planar reach from the velocity's component along the bearing (exact when the
    // velocity lies along it or against it).
    lunarsite::PlanarStart st;
    const double b = bearing_deg * lunarsite::units::kDeg;
    st.vx = std::cos(b) * v[0] + std::sin(b) * v[1], st.vh = v[2];
    const lunarsite::ReachResult r = lunarsite::solve_reach(p, st, o);
    print(r, bearing_deg);
    rounds(r);
    return 0;
  }
  if (!std::isnan(warp_deg)) {
    // The check between two solved bearings as the footprint starts it when it warps
    // (FootprintOptions::warp_below): the two neighbours solved cold, then --bearing from
    // detail::warped_start.
    if (std::isnan(warp_other_deg)) return std::fprintf(stderr, "bench_bearing: --warp-from needs --warp-other\n"), 2;
    lunarsite::ReachOptions of = o;
    of.planar_on_axis = false;
    const lunarsite::ReachResult a = lunarsite::solve_bearing_reach(p, warp_deg * lunarsite::units::kDeg, v, of);
    print(a, warp_deg);
    const lunarsite::ReachResult b = lunarsite::solve_bearing_reach(p, warp_other_deg * lunarsite::units::kDeg, v, of);
    print(b, warp_other_deg);
    const double share = (bearing_deg - warp_deg) / (warp_other_deg - warp_deg);
    const std::optional<lunarsite::ReachResult> w = lunarsite::detail::warped_start(p, a, b, share);
    if (!w) return std::fprintf(stderr, "bench_bearing: no warped start (no multipliers, or the two burn unlike)\n"), 1;
    const lunarsite::ReachResult r = lunarsite::solve_bearing_reach(p, bearing_deg * lunarsite::units::kDeg, v,
                                                                    lunarsite::detail::warped_check_options(of, *w), &*w, true);
    print(r, bearing_deg);
    rounds(r);
    return 0;
  }
  if (sweep_deg > 0) {
    // From --bearing to 180 deg in steps, each solve warm-started from the one before.
    lunarsite::ReachResult prev;
    double total = 0;
    for (double b = bearing_deg; b <= 180 + 1e-9; b += sweep_deg) {
      lunarsite::ReachOptions ob = o;
      if (!prev.trajectory.empty() && sweep_refinements >= 0) ob.solve.mesh.max_refinements = sweep_refinements;
      prev = lunarsite::solve_bearing_reach(p, b * lunarsite::units::kDeg, v, ob, prev.trajectory.empty() ? nullptr : &prev,
                                            reuse_mesh);
      total += prev.total_seconds;
      std::printf("%6.1f ", b);
      print(prev, b);
      rounds(prev);
      std::fflush(stdout);
    }
    std::printf("total %.3f s\n", total);
    return 0;
  }
  lunarsite::ReachResult from;
  if (!std::isnan(from_deg)) {
    lunarsite::ReachOptions of = o;
    if (from_refinements >= 0) of.solve.mesh.max_refinements = from_refinements, of.planar_on_axis = false;
    from = lunarsite::solve_bearing_reach(p, from_deg * lunarsite::units::kDeg, v, of);
    print(from, from_deg);
  }
  const lunarsite::ReachResult r = lunarsite::solve_bearing_reach(p, bearing_deg * lunarsite::units::kDeg, v, o,
                                                                  std::isnan(from_deg) ? nullptr : &from, reuse_mesh);
  if (!csv.empty()) {
    std::FILE* f = std::fopen(csv.c_str(), "w");
    if (!f) return std::fprintf(stderr, "bench_bearing: cannot write %s\n", csv.c_str()), 1;
    const auto& tr = r.trajectory;
    std::vector<double> ts;
    const std::vector<double>& tn = tr.node_times();
    if (samples > 0) {
      for (int j = 0; j <= samples; ++j) ts.push_back(tr.final_time() * j / samples);
    } else {
      for (std::size_t j = 0; j < 2 * tn.size() - 1; ++j)  // the nodes and the midpoints
        ts.push_back(j % 2 ? 0.5 * (tn[j / 2] + tn[j / 2 + 1]) : tn[j / 2]);
    }
    for (const double t : ts) {
      const Eigen::VectorXd x = tr.state(t), u = tr.control(t);
      std::fprintf(f, "%.17g", t);
      for (Eigen::Index i = 0; i < x.size(); ++i) std::fprintf(f, ",%.17g", x[i]);
      for (Eigen::Index i = 0; i < u.size(); ++i) std::fprintf(f, ",%.17g", u[i]);
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }
  if (!mesh.empty()) {
    std::FILE* f = std::fopen(mesh.c_str(), "w");
    if (!f) return std::fprintf(stderr, "bench_bearing: cannot write %s\n", mesh.c_str()), 1;
    for (double t : r.trajectory.node_times()) std::fprintf(f, "%.17g\n", t / r.trajectory.final_time());
    std::fclose(f);
  }
  print(r, bearing_deg);
  rounds(r);
  return 0;
}
