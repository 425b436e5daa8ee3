// Reach benchmark: solve time and Ipopt iterations on uniform meshes and for the refined
// solve. Prints one JSON line per run (min wall time of --repeat solves).
// usage: bench_reach [--repeat K] [--variant abs|signed] [--g G] N... [refined]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "lunarsite/reach.hpp"

int main(int argc, char** argv) {
  using namespace lunarsite;
  int repeat = 3;
  VehicleParams p;
  std::vector<std::string> runs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (a == "--variant" && i + 1 < argc) p.attitude_fuel = std::string(argv[++i]) == "signed" ? AttitudeFuel::kSigned : AttitudeFuel::kAbsolute;
    else if (a == "--g" && i + 1 < argc) p.g = p.g0 = std::atof(argv[++i]);
    else runs.push_back(a);
  }
  if (runs.empty()) runs = {"25", "50", "100", "200", "400", "refined"};
  for (const auto& run : runs) {
    ReachOptions o;
    o.simulate = false;
    o.ipopt.tol = 1e-8;
    if (run != "refined") {
      o.mesh.refine = false;
      o.mesh.initial_intervals = std::atoi(run.c_str());
      o.mesh.max_intervals = std::max(o.mesh.max_intervals, o.mesh.initial_intervals);
    }
    double best = 1e300;
    ReachResult r;
    for (int k = 0; k < repeat; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      r = solve_reach(p, o);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("{\"run\": \"%s\", \"N\": %d, \"x_tf_km\": %.7f, \"iter\": %d, \"t_wall_min_s\": %.4f, \"status\": \"%s\"}\n",
                run.c_str(), r.intervals, r.x_max / 1e3, r.iterations, best, to_string(r.status));
    std::fflush(stdout);
  }
  return 0;
}
