#include "lunarsite/plan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "lunarsite/errors.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite {
namespace {
using Clock = std::chrono::steady_clock;

std::string km(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.6g km", v);
  return b;
}

bool moving(const Scenario& sc) { return sc.lander_velocity != std::array<double, 3>{0.0, 0.0, 0.0}; }

// The mission's reach options with its cancellation and, for a progress display, each mesh round.
ReachOptions reach_options(const MissionOptions& o) {
  ReachOptions ro = o.reach;
  if (o.cancel) ro.solve.ipopt.cancel = o.cancel;
  if (o.progress)
    ro.solve.on_iteration = [&o, user = o.reach.solve.on_iteration](const MeshIteration& h) {
      char b[260];
      int n = std::snprintf(b, sizeof b, "mesh %d intervals: %d Ipopt iterations%s, x(tf) = %.3f m, error estimate %.3g",
                            h.intervals, h.iterations,
                            h.abandoned_iterations > 0
                                ? (" (" + std::to_string(h.abandoned_iterations) + " from multipliers, abandoned)").c_str()
                                : "",
                            -h.objective, h.max_error);
      // The KKT solver's threads, where it had a second chain for some factorisations: a run
      // beside others keeps it only while it pays (docs/kkt-solver.md, "Other processes").
      if ((o.reach.solve.ipopt.kkt_threads >= 2 || h.threaded_factorizations > 0) && h.split_factorizations > 0 && n > 0 &&
          n < static_cast<int>(sizeof b))
        std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), "; KKT on two threads in %ld of %ld factorisations",
                      h.threaded_factorizations, h.split_factorizations);
      o.progress("reach", b);
      if (user) user(h);
    };
  return ro;
}

// A footprint whose contour is not converged everywhere: its budget ran out, or a bearing's
// solve (or, at rest, the planar one) ended on the mesh budget.
bool unconverged(const Footprint& f) {
  return f.status == FootprintStatus::kToleranceNotMet ||
         (f.planar && f.planar->status != ReachStatus::kConverged) ||
         std::any_of(f.solves.begin(), f.solves.end(), [](const BearingSolve& s) { return s.status != ReachStatus::kConverged; });
}

// What plan() needs of a scenario built or edited in code, beyond what the planner and the
// solves check of their own inputs: a lander on the map, its terrain read, its frame's
// projection.
void check_scenario(const Scenario& sc) {
  if (!std::isfinite(sc.lander.x) || !std::isfinite(sc.lander.y)) throw InvalidParameter("lander", "must be finite");
  if (!sc.terrain.empty())
    throw InvalidParameter("terrain", "names crater catalogs or a DEM that have not been read: their obstacles are "
                                      "missing (lunarsite::terrain::load_terrain, or terrain::load_scenario, reads them)");
  if (sc.frame.has_value() != (sc.projection != nullptr))
    throw InvalidParameter("projection", sc.frame ? "is missing for the scenario's frame (terrain::make_map_projection)"
                                                  : "is set without the scenario's frame");
  if (sc.frame) {
    const MapFrame p = sc.projection->frame();
    if (p.lat_deg != sc.frame->lat_deg || std::remainder(p.lon_deg - sc.frame->lon_deg, 360.0) != 0.0)
      throw InvalidParameter("projection", "is centred elsewhere than the scenario's frame");
  }
}

// Step 1 for a moving lander: its footprint is the contour. Returns false when the plan ends here.
bool settle_footprint(const Mission& m, PlanResult& r) {
  const MissionOptions& o = m.options;
  if (o.radius_km)
    throw InvalidParameter("options.radius_km",
                           "a radius describes a lander at rest; a moving lander's footprint is solved");
  FootprintOptions fo = o.footprint;
  fo.reach = reach_options(o);
  fo.tolerance = m.scenario.footprint_tolerance;
  if (o.progress) o.progress("reach", "solving the moving lander's footprint (3-D reach along bearings)");
  const auto& v = m.scenario.lander_velocity;
  r.footprint = solve_footprint(m.scenario.vehicle, m.scenario.lander, Eigen::Vector3d(v[0], v[1], v[2]), fo);
  const Footprint& f = *r.footprint;
  r.radius_source = RadiusSource::kFootprint;
  if (f.status == FootprintStatus::kCancelled) {
    r.status = PlanStatus::kCancelled, r.reason = "cancelled during the footprint solve";
    return false;
  }
  if (!has_contour(f.status)) {
    r.status = PlanStatus::kReachFailed;
    r.reason = std::string("the footprint ended ") + to_string(f.status) + ": " + f.reason;
    return false;
  }
  r.contour = f.contour;
  if (f.recentred) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "the ground point lies outside the footprint: its bearings and the candidates are about the point "
                  "(%.3f, %.3f) km, %.3f km from the ground point along the velocity",
                  f.center_km.x, f.center_km.y, distance(f.center_km, m.scenario.lander));
    r.warnings.push_back(b);
  }
  if (f.status == FootprintStatus::kToleranceNotMet)
    r.warnings.push_back("the footprint did not meet its interpolation tolerance (" + f.reason + ")");
  int bearings = 0;
  for (const BearingSolve& s : f.solves) bearings += s.status != ReachStatus::kConverged;
  if (bearings > 0)
    r.warnings.push_back(std::to_string(bearings) + " of the footprint's " + std::to_string(f.solves.size()) +
                         " bearing solves did not converge (mesh budget): their r are best estimates");
  if (f.planar && f.planar->status != ReachStatus::kConverged)
    r.warnings.push_back("the reach did not converge (" + f.planar->reason + "): the footprint's radius is the best estimate found");
  return true;
}

// Step 1: the reach, solved or given. Returns false when the plan ends here.
bool settle_radius(const Mission& m, PlanResult& r) {
  const MissionOptions& o = m.options;
  if (o.radius_km) r.given_radius_km = o.radius_km, r.radius_source = RadiusSource::kOverride;
  else if (m.scenario.radius) r.given_radius_km = m.scenario.radius, r.radius_source = RadiusSource::kScenario;
  if (r.given_radius_km && !o.solve_reach) {
    r.radius_km = *r.given_radius_km;
    return true;
  }
  if (o.progress) o.progress("reach", "solving the maximum-downrange trajectory (Hermite-Simpson collocation, Ipopt)");
  r.reach = solve_reach(m.scenario.vehicle, reach_options(o));
  const ReachResult& t = *r.reach;
  if (t.status == ReachStatus::kCancelled) {
    r.status = PlanStatus::kCancelled, r.reason = "cancelled during the reach solve";
    return false;
  }
  if (!has_solution(t.status)) {
    r.status = PlanStatus::kReachFailed;
    r.reason = std::string("the reach solve ended ") + to_string(t.status) + ": " + t.reason;
    return false;
  }
  if (!(t.x_max > 0.0)) {  // no circle to put candidates on (an unconverged best estimate, or a degenerate vehicle)
    char b[160];
    std::snprintf(b, sizeof b, "the reach solve ended %s with its farthest landing at x(tf) = %.6g m: not ahead of "
                  "the lander's ground point, so there is no reachable circle", to_string(t.status), t.x_max);
    r.status = PlanStatus::kReachFailed, r.reason = b;
    return false;
  }
  r.solved_radius_km = units::m_to_km(t.x_max);
  if (r.given_radius_km && *r.given_radius_km > *r.solved_radius_km * (1.0 + 1e-9)) {
    r.status = PlanStatus::kRadiusBeyondReach;
    r.reason = std::string("the ") + (r.radius_source == RadiusSource::kOverride ? "radius option" : "scenario's radius") +
               " " + km(*r.given_radius_km) + " exceeds the solved reach " + km(*r.solved_radius_km) +
               ": sites there cannot be reached";
    return false;
  }
  r.radius_km = *r.solved_radius_km;
  r.radius_source = RadiusSource::kSolved;
  if (t.status == ReachStatus::kMeshBudgetExhausted)
    r.warnings.push_back("the reach did not converge (" + t.reason + "): the radius " + km(r.radius_km) +
                         " is the best estimate found, not a converged one");
  return true;
}

// Obstacles the geometry cannot resolve: a path crosses them unseen.
std::string unresolved_warning(const SiteDecision& d, double clearance_km) {
  const auto& u = d.unresolved_obstacles;
  std::string list;
  for (std::size_t i = 0; i < u.size() && i < 10; ++i) list += (i ? ", #" : "#") + std::to_string(u[i]);
  if (u.size() > 10) list += " and " + std::to_string(u.size() - 10) + " more";
  char b[240];
  std::snprintf(b, sizeof b, " no thicker than the geometry's tolerance on this map (%.3g km, 1e-9 of its extent)%s",
                d.stats.tolerance_km, clearance_km > 0 ? ", even grown by the rover clearance" : "");
  return std::string(u.size() == 1 ? "obstacle " : "obstacles ") + list + (u.size() == 1 ? " is" : " are") + b +
         ": " + (u.size() == 1 ? "it blocks" : "they block") + " no path and contain" + (u.size() == 1 ? "s" : "") +
         " no point (docs/scenario-format.md)";
}

// The decision's query, its contour aside.
SiteQuery site_query(const Mission& m, double clearance_km) {
  const MissionOptions& o = m.options;
  SiteQuery q;
  q.target = m.scenario.target;
  q.candidates = o.candidates > 0 ? o.candidates : m.scenario.candidates;
  q.obstacles = m.scenario.obstacles;
  q.options = o.planner;
  q.options.clearance = clearance_km;
  if (o.cancel) q.options.cancel = o.cancel;
  return q;
}

// What the decision and the radius would refuse, refused before the reach solve (a moving
// lander's footprint takes tens of seconds), named as the mission's fields.
void check_decision_inputs(const Mission& m, double clearance_km) {
  const MissionOptions& o = m.options;
  if (!(std::isfinite(clearance_km) && clearance_km >= 0.0))
    throw InvalidParameter(o.clearance_km ? "options.clearance_km" : "clearance", "must be a finite number >= 0");
  const int k = o.candidates > 0 ? o.candidates : m.scenario.candidates;
  if (k < 1 || k > kMaxCandidates)
    throw InvalidParameter(o.candidates > 0 ? "options.candidates" : "candidates",
                           "must be between 1 and " + std::to_string(kMaxCandidates));
  const std::optional<double> radius = o.radius_km ? o.radius_km : m.scenario.radius;
  if (radius && !(std::isfinite(*radius) && *radius > 0.0))
    throw InvalidParameter(o.radius_km ? "options.radius_km" : "radius", "must be a finite number > 0");
  validate_site_inputs(site_query(m, clearance_km));  // the target and the obstacles
}

// Step 2: candidates, paths and the decision on the contour.
void decide(const Mission& m, PlanResult& r) {
  const Scenario& sc = m.scenario;
  const MissionOptions& o = m.options;
  if (!r.contour) r.contour = Contour::circle(sc.lander, r.radius_km);
  SiteQuery q = site_query(m, r.clearance_km);
  q.contour = *r.contour;
  if (o.progress) o.progress("graph", "building the tangent visibility graph and searching");
  try {
    r.decision = decide_site(q);
  } catch (const Cancelled&) {
    r.status = PlanStatus::kCancelled, r.reason = "cancelled while planning the rover paths";
    return;
  }
  const SiteDecision& d = *r.decision;
  if (!d.unresolved_obstacles.empty()) r.warnings.push_back(unresolved_warning(d, r.clearance_km));
  // The paper's premise is a target out of reach. A target inside the reachable region and on no
  // obstacle could be landed on itself: the decision still follows the paper (a site on the
  // contour), and a warning says so. Within the footprint's interpolation tolerance of its edge the
  // contour cannot tell: no warning there.
  if (!d.target_obstacle) {
    const Vec2 c = r.contour->center(), t = sc.target - c;
    const double reach = r.contour->radius_at(std::atan2(t.y, t.x));
    const double margin = r.footprint && !r.contour->is_circle() ? sc.footprint_tolerance : 1e-9;
    if (norm(t) < reach * (1.0 - margin)) {
      char b[320];
      std::snprintf(b, sizeof b,
                    "the target lies inside the reachable %s (%.3f km from its centre, which reaches %.3f km that way): "
                    "the lander can land at the target itself; the chosen site is the paper's answer on the %s",
                    r.contour->is_circle() ? "circle" : "footprint", norm(t), reach,
                    r.contour->is_circle() ? "circle" : "footprint");
      r.warnings.push_back(b);
    }
  }
  if (d.outcome != SiteOutcome::kChosen) {
    r.status = PlanStatus::kNoSite;
    r.reason = std::string("no landing site (") + to_string(d.outcome) + "): " + d.reason;
    return;
  }
  const bool not_converged = (r.reach && r.reach->status != ReachStatus::kConverged) ||
                             (r.footprint && unconverged(*r.footprint));
  r.status = not_converged ? PlanStatus::kChosenUnconverged : PlanStatus::kChosen;
  r.reason = not_converged ? "a site on the unconverged reach: " + d.reason : d.reason;
}
// Step 4 for a moving lander with a site: the divert trajectory to it, along its bearing. The
// time limit is the plan's, counted from `t0`: the divert gets what the footprint left of it
// (until 25 December 2026 it had the whole limit again, and a run could take twice it).
void settle_divert(const Mission& m, PlanResult& r, Clock::time_point t0) {
  const Candidate* c = r.chosen();
  if (!c) return;
  if (m.options.progress) m.options.progress("divert", "the 3-D trajectory to the chosen site");
  const auto& v = m.scenario.lander_velocity;
  ReachOptions ro = reach_options(m.options);
  const double limit = ro.solve.time_limit, spent = std::chrono::duration<double>(Clock::now() - t0).count();
  ro.solve.time_limit = std::max(1e-3, limit - spent);  // a lifted planar solve needs none
  Divert d = solve_divert(m.scenario.vehicle, m.scenario.lander, Eigen::Vector3d(v[0], v[1], v[2]), *r.footprint,
                          c->bearing_deg * units::kDeg, c->position, ro);
  if (d.reach.status == ReachStatus::kCancelled) {
    r.status = PlanStatus::kCancelled, r.reason = "cancelled during the divert trajectory's solve";
  } else if (d.reach.status == ReachStatus::kTimeLimit) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "the time limit of %g s ran out during the divert trajectory's solve (%.2f s of it had gone to the "
                  "footprint and the decision)",
                  limit, spent);
    r.warnings.push_back(std::string(b) + ": the site stands on the footprint, without its trajectory");
  } else if (!has_solution(d.reach.status)) {
    r.warnings.push_back("the divert trajectory to the chosen site did not solve (" + std::string(to_string(d.reach.status)) +
                         ": " + d.reach.reason + "): the site stands on the footprint, without its trajectory");
  } else if (d.reach.status != ReachStatus::kConverged) {  // a best estimate: say so (nothing did)
    char b[120];
    std::snprintf(b, sizeof b, ": it is the best estimate found, and lands %.1f m from the chosen site", d.miss_km * 1000);
    r.warnings.push_back("the divert trajectory did not converge (" + std::string(to_string(d.reach.status)) + ": " +
                         d.reach.reason + ")" + b);
  } else if (d.miss_km > 2 * m.scenario.footprint_tolerance * distance(m.scenario.lander, c->position)) {
    // The site is on the interpolated footprint, within its tolerance of the direct solve.
    r.warnings.push_back("the divert trajectory lands " + std::to_string(d.miss_km * 1000) +
                         " m from the chosen site: more than twice the footprint's interpolation tolerance");
  }
  r.divert = std::move(d);
}
}  // namespace

void apply_front_end(const FrontEndOptions& f, MissionOptions& o) {
  // Checked here, not only by the solve that uses them: with a given radius no reach is solved,
  // and a time limit of -1 went unnoticed.
  if (f.mesh_tolerance && !(std::isfinite(*f.mesh_tolerance) && *f.mesh_tolerance > 0))
    throw InvalidParameter("mesh_tolerance", "must be a finite number > 0");
  if (f.time_limit && !(std::isfinite(*f.time_limit) && *f.time_limit > 0))
    throw InvalidParameter("time_limit", "must be a finite number of seconds > 0");
  if (f.candidates < 0 || f.candidates > kMaxCandidates)
    throw InvalidParameter("candidates", "must be 0 (the scenario's) or between 1 and " + std::to_string(kMaxCandidates));
  o.radius_km = f.radius_km, o.clearance_km = f.clearance_km, o.candidates = f.candidates;
  o.solve_reach = f.solve_reach;
  if (f.mesh_tolerance) o.reach.solve.mesh.tolerance = *f.mesh_tolerance;
  if (f.time_limit) o.reach.solve.time_limit = *f.time_limit;  // each Ipopt run gets what is left of it
  set_threads(f.threads, o);
}

void set_threads(unsigned threads, MissionOptions& o) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  o.planner.threads = threads;
  o.footprint.threads = threads;
  // A solve that runs alone puts the KKT solver's second chain on a second core (the same
  // results, docs/kkt-solver.md); the footprint's concurrent solves take one each.
  o.reach.solve.ipopt.kkt_threads = threads >= 2 ? 2 : 1;
}

PlanResult plan(const Mission& m) {
  const auto t0 = Clock::now();
  check_scenario(m.scenario);
  PlanResult r;
  if (m.options.cancel && m.options.cancel()) {
    r.status = PlanStatus::kCancelled, r.reason = "cancelled before the plan started";
    return r;
  }
  r.clearance_km = m.options.clearance_km ? *m.options.clearance_km : m.scenario.clearance;
  check_decision_inputs(m, r.clearance_km);
  if (moving(m.scenario) ? settle_footprint(m, r) : settle_radius(m, r)) decide(m, r);
  if (r.footprint && m.options.divert) settle_divert(m, r, t0);
  r.total_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace lunarsite
