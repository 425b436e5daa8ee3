// The structured KKT solver against MUMPS (its fallback, Debian's libdmumps called directly, with
// Ipopt 3.11's settings) on the same KKT matrix in the same process: Ipopt's augmented system of a
// transcription on a uniform mesh at a random point (tests/reach_kkt.hpp, the matrices the KKT
// tests check), factorised and solved `--reps` times by each. Prints one JSON line: the fastest
// and the median time per factorisation and per solve, and MUMPS's over the structured solver's.
// Per-call minima over many repetitions are what stays put best on a noisy machine, but two runs
// of this binary minutes apart still differ by more than a small change does: compare two builds
// of the solver in one process, their calls alternated (docs/reach-performance.md, "21 December,
// third session").
// usage: bench_kkt [--model planar|3d] [--intervals N] [--reps K] [--full] [--separated] [--no-split]
#include <CLI/CLI.hpp>

#include "number_checks.hpp"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "kkt/mumps_ldlt.hpp"
#include "kkt/stage_ldlt.hpp"
#include "reach_kkt.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Times {
  std::vector<double> factor, solve;
  double min_factor() const { return *std::min_element(factor.begin(), factor.end()); }
  double min_solve() const { return *std::min_element(solve.begin(), solve.end()); }
  static double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

template <class F>
double seconds(F&& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lunarsite;
  CLI::App app{"bench_kkt: the structured KKT solver against MUMPS on one collocation KKT matrix"};
  std::string model_name = "planar";
  int intervals = 300, reps = 100;
  bool full = false, separated = false, no_split = false;
  app.add_option("--model", model_name, "planar (the default vehicle's reach) or 3d (a bearing at 30 m/s)")
      ->check(CLI::IsMember({"planar", "3d"}));
  app.add_option("--intervals", intervals, "uniform mesh intervals")->check(cli_checks::kPositive);
  app.add_option("--reps", reps, "factorisations and solves timed per solver")->check(cli_checks::kPositive);
  app.add_flag("--full", full, "keep the quadrature states (the cold rounds' system)");
  app.add_flag("--separated", separated, "the separated Hermite-Simpson form (always for 3d: its path constraint needs it)");
  app.add_flag("--no-split", no_split, "structured solver: one-sided elimination");
  CLI11_PARSE(app, argc, argv);

  const bool is3d = model_name == "3d";
  const test_support::Kkt k = test_support::benchmark_kkt(is3d, intervals, separated, full);
  const int n = k.a.n;
  std::vector<double> rhs(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) rhs[static_cast<std::size_t>(i)] = 1.0 + 0.001 * (i % 97);

  kkt::StageLdlt structured;
  kkt::StageLdltOptions so;
  if (!no_split) so.middle = k.middle;
  const std::string why = structured.analyse(n, k.a.ptr.data(), k.a.col.data(),
                                             no_split ? k.stage.data() : k.split_stage.data(), so);
  if (!why.empty()) {
    std::fprintf(stderr, "bench_kkt: the structured solver refused the pattern: %s\n", why.c_str());
    return 1;
  }
  kkt::MumpsLdlt mumps;
  if (const std::string e = mumps.analyse(n, k.a.ptr.data(), k.a.col.data()); !e.empty()) {
    std::fprintf(stderr, "bench_kkt: MUMPS analysis failed: %s\n", e.c_str());
    return 1;
  }
  Times ts, tm;
  std::vector<double> x;
  kkt::FactorStatus fs = kkt::FactorStatus::kOk, fm = kkt::FactorStatus::kOk;
  bool solved = true;
  for (int r = 0; r < reps; ++r) {
    ts.factor.push_back(seconds([&] { fs = structured.factor(k.a.val.data()); }));
    x = rhs;
    if (fs == kkt::FactorStatus::kOk) ts.solve.push_back(seconds([&] { structured.solve(x.data()); }));
    tm.factor.push_back(seconds([&] { fm = mumps.factor(k.a.val.data()); }));
    x = rhs;
    if (fm == kkt::FactorStatus::kOk) tm.solve.push_back(seconds([&] { solved = mumps.solve(x.data()) && solved; }));
  }
  if (fs != kkt::FactorStatus::kOk || fm != kkt::FactorStatus::kOk || !solved) {
    std::fprintf(stderr, "bench_kkt: a factorisation failed (structured: %s; MUMPS: %s)\n", structured.detail().c_str(),
                 mumps.detail().c_str());
    return 1;
  }
  const kkt::Inertia& in = structured.inertia();
  std::printf(
      "{\"model\": \"%s\", \"intervals\": %d, \"rows\": %d, \"stages\": %d, \"reduced\": %s, \"negative\": %d, "
      "\"mumps_negative\": %d, \"factor_min_ms\": %.4f, \"factor_median_ms\": %.4f, \"solve_min_ms\": %.4f, "
      "\"solve_median_ms\": %.4f, \"mumps_factor_min_ms\": %.4f, \"mumps_solve_min_ms\": %.4f, "
      "\"factor_ratio\": %.2f, \"solve_ratio\": %.2f}\n",
      model_name.c_str(), intervals, n, structured.stages(), full ? "false" : "true", in.negative,
      mumps.negative_eigenvalues(), 1e3 * ts.min_factor(), 1e3 * Times::median(ts.factor), 1e3 * ts.min_solve(),
      1e3 * Times::median(ts.solve), 1e3 * tm.min_factor(), 1e3 * tm.min_solve(), tm.min_factor() / ts.min_factor(),
      tm.min_solve() / ts.min_solve());
  return 0;
}
