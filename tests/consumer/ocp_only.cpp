// lunarsite::ocp alone: a reach solve on a coarse uniform mesh (Ipopt and the KKT solver).
#include <iostream>

#include "lunarsite/reach.hpp"

int main() {
  lunarsite::ReachOptions o;
  o.simulate = false;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = 20;
  const lunarsite::ReachResult r = lunarsite::solve_reach(lunarsite::VehicleParams{}, o);
  std::cout << "ocp: " << lunarsite::to_string(r.status) << ", x_max " << r.x_max << " m\n";
  return lunarsite::has_solution(r.status) && r.x_max > 10e3 && r.x_max < 11.5e3 ? 0 : 1;
}
