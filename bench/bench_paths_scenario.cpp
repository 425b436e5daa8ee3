// Path benchmark on a scenario file: build + query time (min of --repeat) and every
// candidate's path length, as one JSON object, for comparison with a peer.
// usage: bench_paths_scenario SCENARIO.yaml [--repeat K]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "lunarsite/decision.hpp"
#include "lunarsite/scenario.hpp"
#include "scenario_option.hpp"

int main(int argc, char** argv) {
  using namespace lunarsite;
  if (argc < 2) return 2;
  int repeat = 3;
  for (int i = 2; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--repeat") repeat = std::atoi(argv[i + 1]);
  const std::optional<Scenario> loaded = load_bench_scenario("bench_paths_scenario", argv[1]);
  if (!loaded) return 2;
  const Scenario& sc = *loaded;
  SiteQuery q;
  q.contour = Contour::circle(sc.lander, sc.radius.value_or(10.0)), q.target = sc.target, q.candidates = sc.candidates;
  q.obstacles = sc.obstacles;
  q.options.refine_site = false;
  double best = 1e300;
  SiteDecision d;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    d = decide_site(q);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("{\"total_s\": %.6f, \"graph_nodes\": %zu, \"graph_edges\": %zu, \"lengths\": [", best, d.stats.graph_nodes,
              d.stats.graph_edges);
  for (std::size_t i = 0; i < d.candidates.size(); ++i) {
    const double L = d.candidates[i].path_length;
    if (std::isfinite(L)) std::printf("%s%.15g", i ? ", " : "", L);
    else std::printf("%snull", i ? ", " : "");
  }
  std::printf("]}\n");
  return 0;
}
