#pragma once
/// @file plan.hpp
/// The whole job in one call (docs/library.md): solve the reach (or take the given radius),
/// place candidates on the reachable contour, search the rover paths and choose the site.
/// Every front end (the CLI, the Python module, batch runs) calls plan() and renders its
/// PlanResult with the functions of report.hpp.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/contour.hpp"
#include "lunarsite/footprint.hpp"
#include "lunarsite/decision.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/scenario.hpp"

namespace lunarsite {

struct MissionOptions {
  /// A radius that replaces the scenario's (km, > 0); it is "given" like the scenario's.
  std::optional<double> radius_km;
  int candidates = 0;                   ///< > 0 replaces the scenario's count
  std::optional<double> clearance_km;   ///< replaces the scenario's rover clearance
  /// Solve the reach even when a radius is given (needed for the trajectory). When the reach
  /// is solved, its radius is the one used; a given radius larger than the solved reach
  /// (by more than 1e-9 relative) is refused: PlanStatus::kRadiusBeyondReach.
  bool solve_reach = false;
  ReachOptions reach;
  /// A moving lander's footprint (its reach options are `reach`'s, its tolerance the scenario's).
  FootprintOptions footprint;
  /// A moving lander with a chosen site: solve the 3-D divert trajectory to it (one more bearing
  /// solve, warm-started from the footprint's nearest), PlanResult::divert. Its time limit is
  /// what is left of reach.solve.time_limit, counted from plan()'s start: the limit bounds the
  /// whole plan. A divert that runs out, or ends unconverged, is a warning; the site stands.
  bool divert = true;
  PlannerOptions planner;  ///< its clearance is taken from the scenario (or clearance_km)
  /// Polled by the reach solve (every Ipopt iteration; it replaces reach.solve.ipopt.cancel)
  /// and the planner (it replaces planner.cancel); true ends the plan
  /// with PlanStatus::kCancelled. It may be called from worker threads.
  std::function<bool()> cancel;
  /// Stage messages for a progress display ("reach", "graph", ...), and each mesh round.
  std::function<void(const std::string& stage, const std::string& detail)> progress;
};

/// What the front ends offer (the CLI's flags, Python's plan() keywords), mapped onto a
/// mission's options in one place (apply_front_end) so that the two cannot drift apart.
struct FrontEndOptions {
  std::optional<double> radius_km, clearance_km;  ///< as MissionOptions'
  int candidates = 0;                              ///< as MissionOptions' (0: the scenario's)
  bool solve_reach = false;                        ///< as MissionOptions'
  std::optional<double> mesh_tolerance;            ///< the reach's mesh tolerance
  /// s: the reach's wall-clock budget and Ipopt's CPU budget; a moving lander's footprint and its
  /// divert share it (plan() gives the divert what is left)
  std::optional<double> time_limit;
  /// The visibility graph's and the footprint's threads, and (at 2 or more) a second thread for the
  /// structured KKT solver of a solve that runs alone; 0: the machine's hardware threads.
  unsigned threads = 0;
};
/// Sets those options of `o`; leaves the rest (callbacks, exports) alone. Throws InvalidParameter
/// (field mesh_tolerance, time_limit or candidates) for a mesh tolerance or time limit that is not
/// a finite number > 0, or candidates outside 0..kMaxCandidates, whether or not a reach is solved.
void apply_front_end(const FrontEndOptions& f, MissionOptions& o);
/// The threads one plan may use (0: the machine's hardware threads): the visibility graph's,
/// the footprint's, and at 2 or more the structured KKT solver's second chain. Plans that run
/// side by side (a campaign's cases) take set_threads(1, ...) each. The KKT solver's second
/// chain spins between tasks, so it also keeps to the process's cores by itself: a solve runs
/// it only while every live solve could have one (lunarsite_kkt_set_cores, docs/kkt-solver.md).
void set_threads(unsigned threads, MissionOptions& o);

/// A mission: the scenario data (map, lander, target, vehicle) and how to plan it.
struct Mission {
  Scenario scenario;
  MissionOptions options;
};

enum class PlanStatus {
  kChosen,             ///< a site; the reach converged or was given
  kChosenUnconverged,  ///< a site, but the reach ended mesh_budget_exhausted: not converged
  kNoSite,             ///< no feasible or reachable candidate (decision.outcome says which)
  kReachFailed,        ///< the reach solve has no solution (cannot land, solver failure, limits)
  kRadiusBeyondReach,  ///< the given radius exceeds the solved reach
  kCancelled,          ///< options.cancel asked to stop
};
inline const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kChosen: return "chosen";
    case PlanStatus::kChosenUnconverged: return "chosen_unconverged";
    case PlanStatus::kNoSite: return "no_site";
    case PlanStatus::kReachFailed: return "reach_failed";
    case PlanStatus::kRadiusBeyondReach: return "radius_beyond_reach";
    case PlanStatus::kCancelled: return "cancelled";
  }
  return "unknown";
}

enum class RadiusSource { kNone, kScenario, kOverride, kSolved, kFootprint };
inline const char* to_string(RadiusSource s) {
  switch (s) {
    case RadiusSource::kNone: return "none";
    case RadiusSource::kScenario: return "scenario";
    case RadiusSource::kOverride: return "override";
    case RadiusSource::kSolved: return "solved";
    case RadiusSource::kFootprint: return "footprint";
  }
  return "unknown";
}

struct PlanResult {
  PlanStatus status = PlanStatus::kCancelled;
  std::string reason;                 ///< human-readable explanation of the status
  std::vector<std::string> warnings;  ///< things a user must see even when a site is chosen
  std::optional<double> given_radius_km;   ///< the scenario's or the override's
  std::optional<double> solved_radius_km;  ///< x_max of a solved reach
  /// A moving lander (the scenario's lander.velocity is not zero): its footprint is the contour
  /// and no radius is used (radius_km 0, source kFootprint).
  std::optional<Footprint> footprint;
  /// A moving lander's trajectory to the chosen site (MissionOptions::divert).
  std::optional<Divert> divert;
  double radius_km = 0.0;                  ///< the one used for the candidates (0: none)
  RadiusSource radius_source = RadiusSource::kNone;
  std::optional<Contour> contour;          ///< the reachable boundary used
  double clearance_km = 0.0;               ///< the rover clearance used (scenario or override)
  std::optional<ReachResult> reach;        ///< when the reach was solved
  std::optional<SiteDecision> decision;    ///< when candidates were placed
  double total_seconds = 0.0;
  /// The chosen candidate (status kChosen or kChosenUnconverged), else nullptr.
  const Candidate* chosen() const {
    if ((status != PlanStatus::kChosen && status != PlanStatus::kChosenUnconverged) || !decision || !decision->best)
      return nullptr;
    const auto i = static_cast<std::size_t>(*decision->best);
    return i < decision->candidates.size() ? &decision->candidates[i] : nullptr;
  }
};

/// Plans the mission. Throws InvalidParameter / InvalidObstacle for invalid data (the
/// parser's checks make that rare for a loaded scenario), before any solve and named as the
/// mission's fields ("candidates", "target", "clearance", "radius"; "options.candidates",
/// "options.clearance_km", "options.radius_km"), and LimitExceeded for the size guard;
/// every other outcome is a PlanResult.
PlanResult plan(const Mission& mission);

}  // namespace lunarsite
