#pragma once
// Internal pieces shared by the planar reach (reach.cpp) and the 3-D reach at a bearing
// (bearing_reach.cpp): the ReachResult of a finished solve_ocp, and the built-in guess's
// common shape; and the reasons' number format, which the footprint (footprint.cpp) uses too.
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "lunarsite/collocation/ocp_solver.hpp"
#include "lunarsite/reach.hpp"

namespace lunarsite::detail {

/// An error estimate, tolerance or relative error in a reason: 3 significant digits.
/// (std::to_string's %f printed an estimate of 1e-7 against a tolerance of 1e-6 as
/// "0.000001 <= 0.000001", and a best estimate above it as 0.000000.)
inline std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

/// Status, reason, iteration counts, history and (when there is one) the trajectory, its
/// multipliers, x_max and the fuel used (from the states at indices x_index and m_index, and the
/// initial mass m0) of `sr`, a solve with options `so`.
void fill_reach_result(ReachResult& r, const OcpSolveResult& sr, const OcpSolveOptions& so, int x_index, int m_index,
                       double m0);

/// A stop by the wall-clock time budget or the caller's cancel (kTimeLimit, kCancelled): whether
/// the lander can land is then not known.
inline bool budget_stopped(ReachStatus st) { return st == ReachStatus::kTimeLimit || st == ReachStatus::kCancelled; }

/// When the fuel cannot give the delta-v a soft landing needs (soft_landing_delta_v), sets
/// r to kCannotLand with both figures in the reason and returns true.
bool fuel_too_short(const VehicleParams& p, double v_horizontal, double v_up, ReachResult& r);

/// For a kCannotLand from Ipopt (its infeasibility verdict, which is local): from an upright start
/// with no horizontal velocity, when the vertical descent (vertical_descent.hpp) lands, sets r to
/// kSolverFailure saying so; otherwise appends to the reason how far the vertical descent falls
/// short. Does nothing for other starts.
void check_infeasible_verdict(const VehicleParams& p, const OcpSpec& spec, const PlanarStart& start, ReachResult& r);

/// Calls f(offset, s) for the state block of every node of `hs` and, in the separated form, of every
/// interval's midpoint: `offset` its first variable, `s` its time over tf (the built-in guesses' shapes).
void for_each_state_point(const HermiteSimpson& hs, const std::function<void(int, double)>& f);

/// The scaled first point on a mesh for `spec` from the states and controls of `tr`
/// (interpolated onto it): a solve_ocp initial point. Holds references to `model` and `spec`.
std::function<std::vector<double>(const HermiteSimpson&)> guess_from(const DynamicsModel& model, const OcpSpec& spec,
                                                                     const CollocatedTrajectory& tr);

/// A second opinion on Ipopt's infeasibility verdict (`r` a kCannotLand from Ipopt, of the
/// maximum-downrange problem `spec` started from `guess`), for the starts where no closed form
/// applies (a moving lander; docs/vertical-descent.md, "Moving starts"): the least-fuel soft
/// landing of the same problem, with the same end conditions, limits and line, the fuel limit
/// lifted (m >= m0 / 100) and the objective the mass left at touchdown.
/// - When it converges with m(tf) < m_min, the verdict stands and the reason says how much more
///   fuel that landing needs.
/// - When it converges with m(tf) >= m_min, a soft landing exists: the maximum-downrange problem is
///   solved again from it. If that solve has a solution, it replaces `r` (its reason says how it was
///   found); otherwise `r` becomes kSolverFailure saying that a landing exists.
/// - Otherwise (that solve failed) the reason says the verdict is not confirmed.
/// When no time is left of options.time_limit after `seconds_spent`, or the time budget or
/// options.ipopt.cancel stops the check or the solve from its landing, it is not known whether
/// the lander can land: `r` becomes kTimeLimit or kCancelled, the verdict and how far the check
/// got in its reason.
/// The iterations and solve time of every solve are added to r's.
void second_opinion_on_infeasible(const DynamicsModel& model, const OcpSpec& spec, int x_index, int m_index,
                                  double m0, double m_min,
                                  const std::function<std::vector<double>(const HermiteSimpson&)>& guess,
                                  const OcpSolveOptions& options, double seconds_spent, ReachResult& r);

}  // namespace lunarsite::detail
