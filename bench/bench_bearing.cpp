// bench_bearing: lunarsite's 3-D reach along one bearing (solve_bearing_reach, converged mesh),
// for bench/run-crossrange.sh to set against the CasADi reference (bench/casadi_3d_ref.py).
//   bench_bearing [--velocity E N U] [--bearing DEG]    -> one JSON line
#include <cstdio>
#include <cstdlib>
#include <string>

#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/units.hpp"

int main(int argc, char** argv) {
  Eigen::Vector3d v(30, 0, 0);
  double bearing_deg = 90;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--velocity" && i + 3 < argc) v = {std::atof(argv[i + 1]), std::atof(argv[i + 2]), std::atof(argv[i + 3])}, i += 3;
    else if (a == "--bearing" && i + 1 < argc) bearing_deg = std::atof(argv[++i]);
    else return std::fprintf(stderr, "usage: bench_bearing [--velocity E N U] [--bearing DEG]\n"), 2;
  }
  const lunarsite::VehicleParams p;
  const lunarsite::ReachResult r = lunarsite::solve_bearing_reach(p, bearing_deg * lunarsite::units::kDeg, v);
  std::printf("{\"r_km\": %.10g, \"tf_s\": %.10g, \"status\": \"%s\", \"intervals\": %d, \"iterations\": %d, "
              "\"seconds\": %.4g, \"error_estimate\": %.3g}\n",
              r.x_max / 1000, r.tf, lunarsite::to_string(r.status), r.intervals, r.iterations, r.total_seconds,
              r.error_estimate);
  return 0;
}
