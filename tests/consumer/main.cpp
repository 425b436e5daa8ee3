// An outside project linked against an installed lunarsite: the version, and a reach solve
// whose KKT systems go through the installed structured solver (liblunarsite_kkt and its
// Pardiso module, found with no environment variable).
#include <cstring>
#include <iostream>

#include "lunarsite/lunarsite.hpp"
#include "lunarsite/reach.hpp"

int main() {
  std::cout << "lunarsite " << lunarsite::version() << "\n";
  if (std::strcmp(lunarsite::version(), lunarsite::kVersion) != 0) return 1;
  lunarsite::ReachOptions o;
  o.simulate = false;
  o.mesh.refine = false;
  o.mesh.initial_intervals = 30;
  o.ipopt.kkt_solver = lunarsite::KktSolver::kStructured;
  const lunarsite::ReachResult r = lunarsite::solve_reach(lunarsite::VehicleParams{}, o);
  if (!lunarsite::has_solution(r.status) || r.history.empty()) {
    std::cerr << "reach failed: " << r.reason << "\n";
    return 1;
  }
  const lunarsite::MeshIteration& it = r.history.front();
  std::cout << "x_max " << r.x_max << " m, KKT " << it.linear_solver << " (" << it.structured_factorizations
            << " structured, " << it.mumps_factorizations << " MUMPS) " << it.kkt_note << "\n";
  return it.linear_solver == "structured" && it.structured_factorizations > 0 ? 0 : 1;
}
