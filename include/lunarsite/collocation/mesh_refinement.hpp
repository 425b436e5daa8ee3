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

/// Two passes. Jumps: every interval whose control jump exceeds `jump_tol`, while it is
/// longer than 2 `min_length` (normalised time), is split into up to `jump_parts` equal
/// parts, none shorter than min_length. Errors: intervals whose error exceeds their share of
/// `tol` (tol times the normalised length) are taken from the worst ratio down and split
/// into 2..6 parts, more where the ratio is larger. This pass stops at the first interval
/// that already has as many parts as it wants, which is one split at a jump: while switches
/// are being resolved, only intervals worse than the worst one at a switch are refined for
/// error. (Letting the pass go on cost 2-10x the solve time on the reach problem for the
/// same answer; README, Benchmarks.) With `max_length_ratio` > 0, every interval longer than
/// that many times the median interval is also split into equal parts no longer than that;
/// with `max_growth` > 0 that pass adds at most (max_growth - 1) N intervals (N those of
/// `mesh`), its length cap raised until it does (on a mesh of many short intervals at switches
/// the median is short, and the cap alone had grown 364 intervals to 2 452 in one round).
/// The result never exceeds `max_intervals`.
std::vector<double> refine_mesh(const std::vector<double>& mesh, const std::vector<double>& errors, double tol,
                                const std::vector<double>& jumps, double jump_tol, double min_length,
                                int max_intervals, int jump_parts = 4, double max_length_ratio = 0,
                                double max_growth = 0);

}  // namespace lunarsite
