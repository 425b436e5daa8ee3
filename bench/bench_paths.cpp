// Path-planner scaling: build and query time and graph size for growing mixed maps,
// with the fitted growth exponent. Prints a table; times are the minimum of repeats.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "map_gen.hpp"

int main(int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  std::vector<int> sizes{10, 30, 100, 300, 1000, 3000};
  if (argc > 1) {
    sizes.clear();
    for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  }
  std::printf("%8s %10s %10s %10s %10s %10s %12s %10s\n", "obstacles", "nodes", "edges", "build_s", "search_s", "total_s",
              "total_2thr_s", "best_km");
  std::vector<double> lx, ly;
  for (int n : sizes) {
    const auto q = bench::random_query(n, 1000u + static_cast<unsigned>(n), false);
    double best = 1e300;
    lunarsite::SiteDecision d;
    const int reps = n <= 300 ? 3 : 1;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = Clock::now();
      d = lunarsite::decide_site(q);
      best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    auto q2 = q;
    q2.options.threads = 2;
    double best2 = 1e300;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = Clock::now();
      const auto d2 = lunarsite::decide_site(q2);
      best2 = std::min(best2, std::chrono::duration<double>(Clock::now() - t0).count());
      if (d2.stats.graph_edges != d.stats.graph_edges) std::printf("warning: threads changed the graph\n");
    }
    const double km = d.best ? d.candidates[static_cast<std::size_t>(*d.best)].path_length : NAN;
    std::printf("%8d %10zu %10zu %10.4f %10.4f %10.4f %12.4f %10.3f\n", n, d.stats.graph_nodes, d.stats.graph_edges,
                d.stats.build_seconds, d.stats.search_seconds, best, best2, km);
    lx.push_back(std::log(n)), ly.push_back(std::log(best));
  }
  if (lx.size() >= 2) {
    const std::size_t k = lx.size();
    const double e = (ly[k - 1] - ly[k - 3 < k ? k - 3 : 0]) / (lx[k - 1] - lx[k - 3 < k ? k - 3 : 0]);
    std::printf("growth exponent (last three sizes): %.2f\n", e);
  }
  return 0;
}
