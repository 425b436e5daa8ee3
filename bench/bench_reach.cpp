// Reach benchmark: solve time and Ipopt iterations on uniform meshes and for the refined
// solve. Prints one JSON line per run (min wall time of --repeat solves), with the rounds of
// that fastest run: [intervals, wall seconds since the start, x(tf) km] (time to accuracy).
// usage: bench_reach [--repeat K] [--variant abs|signed] [--g G] [--ipopt NAME=VALUE]... N... [refined]
//        tuning: --verbose --initial N --mesh-tol T --jump-tol J --jump-parts P --warm-mu M --warm-push P
//                --warm-duals-below E --warm-dual-mu M --kkt auto|structured|mumps --kkt-threads 1|2
//                --kkt-split true|false
//                --form compressed|separated --smoothing W --quadratures off|warm|always
//                --concurrent K: K copies of each solve on K threads at once (wall time of all)
#include <CLI/CLI.hpp>

#include "number_checks.hpp"
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "lunarsite/reach.hpp"
#include "ipopt_option.hpp"
#include "form_option.hpp"
#include "quadrature_option.hpp"

int main(int argc, char** argv) {
  using namespace lunarsite;
  int repeat = 3;
  VehicleParams p;
  std::vector<std::string> runs;
  std::vector<std::pair<std::string, std::string>> extra;
  int initial = 0, jump_parts = 0, concurrent = 1;
  double jump_tol = 0, warm_mu = 0, mesh_tol = 0, warm_push = 0, smoothing = -1;
  bool verbose = false;
  KktSolver kkt = KktSolver::kAuto;
  int kkt_threads = IpoptOptions{}.kkt_threads;
  bool kkt_split = IpoptOptions{}.kkt_split;
  HermiteSimpsonForm form = OcpSolveOptions{}.form;  // the library default unless --form
  double warm_duals_below = -1, warm_dual_mu = 0;
  std::string variant = "abs";
  CLI::App app{"bench_reach: reach solve times on uniform meshes (N) and refined, one JSON line per run"};
  app.add_option("runs", runs, "N (a uniform mesh of N intervals, no refinement) or 'refined'; default 25 50 100 200 400 refined")
      ->check([](const std::string& r) {
        if (r == "refined") return std::string();
        char* end = nullptr;
        const long n = std::strtol(r.c_str(), &end, 10);
        return end && *end == '\0' && n >= 1 ? std::string() : "a run is a number of intervals >= 1 or 'refined', not " + r;
      });
  app.add_option("--repeat", repeat, "solves per run; the fastest is reported")->check(cli_checks::kPositive);
  app.add_option("--variant", variant, "attitude fuel model")->check(CLI::IsMember({"abs", "signed"}));
  app.add_option_function<double>("--g", [&](double g) { p.g = p.g0 = g; }, "lunar gravity (and g0), m/s^2")
      ->check(cli_checks::kPositive);
  add_ipopt_option(app, extra);
  app.add_flag("--verbose", verbose, "one line per mesh round on stderr");
  app.add_option("--initial", initial, "first mesh's intervals")->check(cli_checks::kPositive);
  app.add_option("--mesh-tol", mesh_tol, "mesh tolerance")->check(cli_checks::kPositive);
  app.add_option("--jump-tol", jump_tol, "control-jump tolerance")->check(cli_checks::kPositive);
  app.add_option("--jump-parts", jump_parts, "parts a jump interval is split into")->check(cli_checks::kPositive);
  app.add_option("--warm-mu", warm_mu, "Ipopt mu_init of a primal warm start")->check(cli_checks::kPositive);
  app.add_option("--warm-push", warm_push, "bound push of a warm start")->check(cli_checks::kPositive);
  app.add_option("--warm-duals-below", warm_duals_below, "multipliers carried once the estimate is below this")
      ->check(cli_checks::kNonNegative);
  app.add_option("--warm-dual-mu", warm_dual_mu, "Ipopt mu_init of a primal-dual warm start")->check(cli_checks::kPositive);
  app.add_option("--smoothing", smoothing, "control smoothing weight")->check(cli_checks::kNonNegative);
  app.add_option("--concurrent", concurrent, "K copies of each solve on K threads at once (wall time of all)")
      ->check(cli_checks::kPositive);
  add_kkt_option(app, kkt);
  bool kkt_early_stop = IpoptOptions{}.kkt_early_stop;
  add_kkt_early_stop_option(app, kkt_early_stop);
  app.add_option("--kkt-threads", kkt_threads, "structured KKT solver's threads (1 or 2)")->check(CLI::Range(1, 2));
  add_kkt_split_option(app, kkt_split);
  add_form_option(app, form);
  lunarsite::QuadratureElimination quadratures = OcpSolveOptions{}.quadratures;
  add_quadrature_option(app, quadratures);
  CLI11_PARSE(app, argc, argv);
  p.attitude_fuel = variant == "signed" ? AttitudeFuel::kSigned : AttitudeFuel::kAbsolute;
  if (runs.empty()) runs = {"25", "50", "100", "200", "400", "refined"};
  for (const auto& run : runs) {
    ReachOptions o;
    o.simulate = false;
    o.solve.ipopt.tol = 1e-8;
    o.solve.ipopt.extra = extra;
    o.solve.ipopt.kkt_solver = kkt;
    o.solve.ipopt.kkt_threads = kkt_threads;
    o.solve.ipopt.kkt_early_stop = kkt_early_stop;
    o.solve.ipopt.kkt_split = kkt_split;
    o.solve.form = form;
    o.solve.quadratures = quadratures;
    if (initial > 0) o.solve.mesh.initial_intervals = initial;
    if (jump_tol > 0) o.solve.mesh.jump_tolerance = jump_tol;
    if (warm_mu > 0) o.solve.ipopt.warm_mu_init = warm_mu;
    if (mesh_tol > 0) o.solve.mesh.tolerance = mesh_tol;
    if (warm_push > 0) o.solve.ipopt.warm_bound_push = warm_push;
    if (warm_duals_below >= 0) o.solve.mesh.warm_duals_below = warm_duals_below;
    if (smoothing >= 0) o.solve.mesh.control_smoothing = smoothing;
    if (warm_dual_mu > 0) o.solve.ipopt.warm_dual_mu_init = warm_dual_mu;
    if (jump_parts > 0) o.solve.mesh.jump_parts = jump_parts;
    // Per mesh iteration: intervals, wall time since the solve began, x(tf) (time to accuracy).
    struct Round {
      int intervals;
      double seconds, x_km;
    };
    std::vector<Round> rounds, best_rounds;
    std::chrono::steady_clock::time_point t0;
    o.solve.on_iteration = [&](const MeshIteration& it) {
      rounds.push_back({it.intervals, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                        -it.objective / 1e3});
      if (verbose)
        std::fprintf(stderr, "  %4d intervals: %4d iterations %.3f s, objective %.17g, estimate %.2e, KKT %s %ld/%ld (%ld stopped early) %s\n",
                     it.intervals, it.iterations, it.seconds, it.objective, it.max_error, it.linear_solver.c_str(),
                     it.structured_factorizations, it.mumps_factorizations, it.early_stops, it.kkt_note.c_str());
    };
    if (run != "refined") {
      o.solve.mesh.refine = false;
      o.solve.mesh.initial_intervals = std::atoi(run.c_str());
      o.solve.mesh.max_intervals = std::max(o.solve.mesh.max_intervals, o.solve.mesh.initial_intervals);
    }
    double best = 1e300;
    ReachResult r;
    for (int k = 0; k < repeat; ++k) {
      rounds.clear();
      t0 = std::chrono::steady_clock::now();
      if (concurrent > 1) {
        // The same solve on `concurrent` threads at once (the time is the last one's end).
        std::vector<std::thread> pool;
        std::vector<ReachResult> out(static_cast<std::size_t>(concurrent));
        ReachOptions oc = o;
        oc.solve.on_iteration = nullptr;
        for (int c = 0; c < concurrent; ++c) pool.emplace_back([&, c] { out[static_cast<std::size_t>(c)] = solve_reach(p, oc); });
        for (auto& t : pool) t.join();
        for (const ReachResult& x : out)
          if (x.x_max != out[0].x_max || x.iterations != out[0].iterations) std::fprintf(stderr, "concurrent solves differ\n");
        r = out[0];
      } else {
        r = solve_reach(p, o);
      }
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (t < best) best = t, best_rounds = rounds;
    }
    std::string hist;
    for (const Round& h : best_rounds) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s[%d, %.4f, %.7f]", hist.empty() ? "" : ", ", h.intervals, h.seconds, h.x_km);
      hist += buf;
    }
    std::printf("{\"run\": \"%s\", \"N\": %d, \"x_tf_km\": %.7f, \"iter\": %d, \"t_wall_min_s\": %.4f, \"status\": \"%s\", "
                "\"rounds\": [%s]}\n",
                run.c_str(), r.intervals, r.x_max / 1e3, r.iterations, best, to_string(r.status), hist.c_str());
    std::fflush(stdout);
  }
  return 0;
}
