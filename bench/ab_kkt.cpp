// Two builds of the structured KKT solver in one process (bench/ab-kkt.sh builds it): the solver
// of an older revision and the working tree's, compiled under the namespaces lunarsite_old and
// lunarsite_new, factorise and solve the same KKT matrix (tests/reach_kkt.hpp) in alternation,
// call by call, A-B then B-A. Prints the fastest and the median time of each, their ratios, and
// whether the two solutions are the same to the bit. On these machines runs of one build minutes
// after the other differ by more than the few per cent a change to the kernels makes; calls
// alternated within one process see the same machine.
// usage: ab_kkt [planar|3d] [INTERVALS] [REPS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#define lunarsite lunarsite_old
#include OLD_STAGE_LDLT_HPP
#undef lunarsite
#define lunarsite lunarsite_new
#include NEW_STAGE_LDLT_HPP
#undef lunarsite

#include "reach_kkt.hpp"

namespace {

template <class F>
double seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double fastest(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

template <class Solver, class Options, auto kOk>
struct Side {
  Solver solver;
  std::vector<double> factor, solve, x;
  bool ok = true;
  bool analyse(const lunarsite::test_support::Kkt& k) {
    Options o;
    o.middle = k.middle;
    return solver.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.split_stage.data(), o).empty();
  }
  void run(const lunarsite::test_support::Kkt& k, const std::vector<double>& rhs) {
    bool factored = true;
    factor.push_back(seconds([&] { factored = solver.factor(k.a.val.data()) == kOk; }));
    ok = ok && factored;
    if (!factored) return;  // solve() needs a factorisation
    x = rhs;
    solve.push_back(seconds([&] { solver.solve(x.data()); }));
  }
};

}  // namespace

int main(int argc, char** argv) {
  using namespace lunarsite;
  const bool is3d = argc > 1 && std::strcmp(argv[1], "3d") == 0;
  const int intervals = argc > 2 ? std::atoi(argv[2]) : 300, reps = argc > 3 ? std::atoi(argv[3]) : 300;
  if (intervals < 2 || reps < 1) {
    std::fprintf(stderr, "usage: ab_kkt [planar|3d] [INTERVALS >= 2] [REPS >= 1]\n");
    return 2;
  }
  const test_support::Kkt k = test_support::benchmark_kkt(is3d, intervals);
  std::vector<double> rhs(static_cast<std::size_t>(k.a.n));
  for (std::size_t i = 0; i < rhs.size(); ++i) rhs[i] = 1.0 + 0.001 * static_cast<double>(i % 97);
  Side<lunarsite_old::kkt::StageLdlt, lunarsite_old::kkt::StageLdltOptions, lunarsite_old::kkt::FactorStatus::kOk> a;
  Side<lunarsite_new::kkt::StageLdlt, lunarsite_new::kkt::StageLdltOptions, lunarsite_new::kkt::FactorStatus::kOk> b;
  if (!a.analyse(k) || !b.analyse(k)) {
    std::fprintf(stderr, "ab_kkt: a solver refused the pattern\n");
    return 1;
  }
  for (int r = 0; r < reps; ++r) {
    if (r % 2) a.run(k, rhs), b.run(k, rhs);
    else b.run(k, rhs), a.run(k, rhs);
  }
  if (!a.ok || !b.ok) {
    std::fprintf(stderr, "ab_kkt: a factorisation failed\n");
    return 1;
  }
  const bool same = std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(double)) == 0;
  std::printf("{\"model\": \"%s\", \"intervals\": %d, \"rows\": %d, \"reps\": %d, \"factor_min_ms\": [%.4f, %.4f], "
              "\"factor_median_ms\": [%.4f, %.4f], \"solve_min_ms\": [%.4f, %.4f], \"new_over_old_factor_min\": %.3f, "
              "\"new_over_old_factor_median\": %.3f, \"new_over_old_solve_min\": %.3f, \"same_bits\": %s}\n",
              is3d ? "3d" : "planar", intervals, k.a.n, reps, 1e3 * fastest(a.factor), 1e3 * fastest(b.factor),
              1e3 * median(a.factor), 1e3 * median(b.factor), 1e3 * fastest(a.solve), 1e3 * fastest(b.solve),
              fastest(b.factor) / fastest(a.factor), median(b.factor) / median(a.factor),
              fastest(b.solve) / fastest(a.solve), same ? "true" : "false");
  return 0;
}
