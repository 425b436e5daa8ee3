// An outside project linked against an installed lunarsite: the version, a reach solve
// whose KKT systems go through the installed structured solver (liblunarsite_kkt and its
// Pardiso module, found with no environment variable), and plan() on a scenario parsed from
// text, rendered as JSON: Ipopt, CGAL, yaml-cpp and nlohmann/json are all exercised through
// the exported link dependencies. The umbrella header alone declares all of it.
#include <cstring>
#include <iostream>

#include "lunarsite/lunarsite.hpp"

int main() {
  std::cout << "lunarsite " << lunarsite::version() << "\n";
  if (std::strcmp(lunarsite::version(), lunarsite::kVersion) != 0) return 1;
  lunarsite::ReachOptions o;
  o.simulate = false;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = 30;
  o.solve.ipopt.kkt_solver = lunarsite::KktSolver::kStructured;
  const lunarsite::ReachResult r = lunarsite::solve_reach(lunarsite::VehicleParams{}, o);
  if (!lunarsite::has_solution(r.status) || r.history.empty()) {
    std::cerr << "reach failed: " << r.reason << "\n";
    return 1;
  }
  const lunarsite::MeshIteration& it = r.history.front();
  std::cout << "x_max " << r.x_max << " m, KKT " << it.linear_solver << " (" << it.structured_factorizations
            << " structured, " << it.mumps_factorizations << " MUMPS) " << it.kkt_note << "\n";
  if (it.linear_solver != "structured" || it.structured_factorizations == 0) return 1;

  lunarsite::Mission m;
  m.scenario = lunarsite::parse_scenario(
      "lander: {position: [0, 0]}\ntarget: [-30, 0]\nreachable: {radius: 5, candidates: 36}\n"
      "obstacles:\n  - circle: {center: [-15, 0], radius: 3}\n",
      "consumer.yaml");
  const lunarsite::PlanResult p = lunarsite::plan(m);
  const lunarsite::Candidate* c = p.chosen();
  // The straight 25 km route from candidate 18 is blocked: the path bends round the crater.
  if (!c || !(p.decision->best_path.length > 25.0 && p.decision->best_path.length < 26.0)) {
    std::cerr << "plan: " << lunarsite::to_string(p.status) << " " << p.reason << "\n";
    return 1;
  }
  const std::string json = lunarsite::to_json(m, p);
  std::cout << "plan: candidate " << c->index << ", path " << p.decision->best_path.length << " km, JSON "
            << json.size() << " bytes\n";
  return json.find("\"status\": \"chosen\"") != std::string::npos ? 0 : 1;
}
