#pragma once
// Internal pieces shared by the planar reach (reach.cpp) and the 3-D reach at a bearing
// (bearing_reach.cpp): the ReachResult of a finished solve_ocp, and the built-in guess's
// common shape.
#include <string>

#include "lunarsite/collocation/ocp_solver.hpp"
#include "lunarsite/reach.hpp"

namespace lunarsite::detail {

/// Status, reason, iteration counts, history and (when there is one) the trajectory, its
/// multipliers, x_max and the fuel used (from the states at indices x_index and m_index, and the
/// initial mass m0) of `sr`, a solve with options `so`.
void fill_reach_result(ReachResult& r, const OcpSolveResult& sr, const OcpSolveOptions& so, int x_index, int m_index,
                       double m0);

/// When the fuel cannot give the delta-v a soft landing needs (soft_landing_delta_v), sets
/// r to kCannotLand with both figures in the reason and returns true.
bool fuel_too_short(const VehicleParams& p, double v_horizontal, double v_up, ReachResult& r);

/// For a kCannotLand from Ipopt (its infeasibility verdict, which is local): from an upright start
/// with no horizontal velocity, when the vertical descent (vertical_descent.hpp) lands, sets r to
/// kSolverFailure saying so; otherwise appends to the reason how far the vertical descent falls
/// short. Does nothing for other starts.
void check_infeasible_verdict(const VehicleParams& p, const OcpSpec& spec, const PlanarStart& start, ReachResult& r);

}  // namespace lunarsite::detail
