#pragma once
/// @file collocation/mesh_refinement.hpp
/// Error estimate of a collocated solution and mesh refinement (after Betts, Sec. 4.7).
///
/// On interval k the collocated state x_c(t) is a cubic and the control u(t) is linear.
/// The estimate is the integrated defect of the differential equation,
///   e_k = max_i  (1 / s_i) * integral over [t_k, t_{k+1}] of |xdot_c,i - f_i(x_c, u)| dt,
/// by 5-point Gauss-Legendre quadrature, relative to s_i = 1 + max_k |X_k,i|.
/// It is the local error committed on the interval, so it is small where the solution is
/// smooth and large across a control switch. Their sum is the global estimate that the
/// mesh tolerance bounds: refinement asks e_k <= tol * (s_{k+1} - s_k), so sum e_k <= tol.
#include <vector>

#include "lunarsite/collocation/trajectory.hpp"

namespace lunarsite {

std::vector<double> interval_errors(const DynamicsModel& model, const CollocatedTrajectory& traj);

/// Control resolution: the largest change of any control across interval k, as a fraction
/// of that control's range [u_lo, u_hi]. Near a bang-bang switch it stays near 1 until the
/// interval is short, which the dynamics error alone does not see.
std::vector<double> control_jumps(const CollocatedTrajectory& traj, const Eigen::VectorXd& u_lo,
                                  const Eigen::VectorXd& u_hi);

/// Splits every interval whose error exceeds its share of `tol` (tol times its normalised
/// length) into 2..6 equal parts, more where the error is larger, and halves every interval whose control jump exceeds `jump_tol` while
/// it is longer than `min_length` (normalised time); the result never exceeds
/// `max_intervals` (worst intervals first).
std::vector<double> refine_mesh(const std::vector<double>& mesh, const std::vector<double>& errors, double tol,
                                const std::vector<double>& jumps, double jump_tol, double min_length,
                                int max_intervals);

}  // namespace lunarsite
