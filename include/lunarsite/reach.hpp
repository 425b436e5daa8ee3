#pragma once
/// @file reach.hpp
/// Maximum downrange of the lander (paper Section 2, eq. 1-7; errata): maximise x(tf)
/// subject to the dynamics, soft-landing end conditions h = Vx = Vh = 0, theta = 90 deg,
/// q = 0 (eq. 4), h >= 0, attitude and rate limits (eq. 5), thrust limits (eq. 6) and
/// the fuel limit m >= m_min (eq. 7), with free final time. Hermite-Simpson collocation
/// (collocation/hermite_simpson.hpp), Ipopt, mesh refinement until the error estimate is
/// below tolerance, and a forward simulation of the returned controls.
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/collocation/ocp_solver.hpp"
#include "lunarsite/collocation/trajectory.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/nlp/ipopt_solver.hpp"
#include "lunarsite/vehicle.hpp"

namespace lunarsite {

struct ReachOptions {
  /// Ipopt, the mesh, the wall-clock budget (solve.time_limit: when it stops the mesh
  /// refinement early the answer depends on the machine's speed, and the status
  /// kMeshBudgetExhausted or kTimeLimit says so), the progress callback (objective -x(tf))
  /// and the cancellation callback (solve.ipopt.cancel).
  OcpSolveOptions solve;
  bool simulate = true;  ///< forward-simulate the controls and report the miss
  /// solve_bearing_reach: along a bearing with no cross-track velocity (the horizontal velocity
  /// along the bearing or against it, or none; below 1e-9 m/s) the 3-D problem is the planar
  /// one (beta = 0, no cross-track motion; docs/moving-lander.md, tested to 1e-5): solve that,
  /// 2-3 times faster, and lift its trajectory to the 3-D states and controls, which the 3-D
  /// forward simulation then checks. The result carries no multipliers, and a `previous`
  /// passed to solve_bearing_reach is not used.
  bool planar_on_axis = true;
  /// solve_bearing_reach without `previous`, off the axis: when the lander's horizontal speed is
  /// at most this fraction of sqrt(2 g h0) (the speed of a fall from h0; 0.01 is 2.5 m/s for the
  /// default vehicle), the first mesh starts from the planar solve from the along-track velocity,
  /// lifted to the 3-D states and controls, with the built-in guess's cross-track motion added;
  /// else (and at 0) from the built-in guess. Near rest the built-in guess's first solve takes
  /// 80-85 Ipopt iterations (the idle cross-track channel), which sends the refinement down the
  /// hard path (smoothing, multipliers from the first re-solve): the 3-D problem at rest then
  /// took 426 iterations on 2 635 intervals instead of 196 on 296 from the lifted start
  /// (docs/moving-lander.md, "A slow lander"). A fast lander's bearings near its axis gain
  /// nothing from it (30 m/s at 3 and 177 degrees: the same paths). The planar solve's
  /// iterations and time are counted in the result's.
  double planar_guess_below = 0.01;
};

enum class ReachStatus {
  kConverged,           ///< error estimate below tolerance
  kMeshBudgetExhausted, ///< a valid solution, but the mesh budget ran out before the tolerance
  kCannotLand,          ///< no soft landing exists: the fuel cannot give the delta-v, or Ipopt finds the landing
                        ///< infeasible and no vertical descent lands either (docs/vertical-descent.md)
  kIterationLimit,      ///< Ipopt's iteration budget ran out
  kTimeLimit,           ///< the time budget ran out
  kCancelled,           ///< options.ipopt.cancel asked to stop
  kSolverFailure,       ///< Ipopt failed for another reason (solver_message says which), or it found the
                        ///< landing infeasible while a vertical descent lands (the reason says so)
};
const char* to_string(ReachStatus s);
/// True when the result carries a usable x_max.
inline bool has_solution(ReachStatus s) {
  return s == ReachStatus::kConverged || s == ReachStatus::kMeshBudgetExhausted;
}

struct SimulationCheck {
  double h_final = 0.0;          ///< m (target 0)
  double vx_final = 0.0;         ///< m/s
  double vh_final = 0.0;         ///< m/s
  double x_final = 0.0;          ///< m
  double x_miss = 0.0;           ///< |x_final - x_max|, m
  double y_final = 0.0;          ///< cross-track position, m (3-D model; 0 for the planar one)
  double vy_final = 0.0;         ///< cross-track velocity, m/s (3-D model)
  double theta_final = 0.0;      ///< rad
  double q_final = 0.0;          ///< rad/s
  double m_final = 0.0;          ///< kg
  double min_altitude = 0.0;     ///< lowest h before the final node, m
  double max_theta_violation = 0.0;  ///< rad beyond [theta_min, theta_max]
  double max_q_violation = 0.0;      ///< rad/s beyond the rate limit
  double max_mass_violation = 0.0;   ///< kg below m_min
  int steps = 0;
};

struct ReachResult {
  ReachStatus status = ReachStatus::kSolverFailure;
  std::string reason;           ///< human-readable explanation
  std::string solver_message;   ///< Ipopt's last return status
  double x_max = 0.0;           ///< maximum downrange, m
  double tf = 0.0;              ///< s
  double fuel_used = 0.0;       ///< kg
  int iterations = 0;           ///< Ipopt iterations, all solves
  int intervals = 0;            ///< final mesh size
  double error_estimate = 0.0;  ///< final max interval error
  double solve_seconds = 0.0;   ///< Ipopt time, all solves
  double total_seconds = 0.0;
  std::vector<MeshIteration> history;  ///< objective there is -x(tf), m
  CollocatedTrajectory trajectory;
  CollocationDuals duals;  ///< multipliers of `trajectory`, for a re-plan (solve_reach with `previous`)
  /// d x_max / d x0_i, m per unit of the model's initial state i (SI: m/s for a velocity), at
  /// `trajectory`'s solve, for every state the problem gives at the start; NaN for free ones;
  /// empty without a trajectory. From the multipliers (the envelope theorem,
  /// docs/transcription.md, "Sensitivity to the initial state"): how far the reach moves when
  /// the start changes a little, with no other solve.
  Eigen::VectorXd initial_sensitivity;
  /// d x_max / d m0, m/kg, for the vehicle's m0 with m_min fixed: the start mass and the mass cap
  /// m <= m0 move together, so this is initial_sensitivity's mass entry plus the cap's
  /// multipliers (HermiteSimpson::upper_bound_sensitivity). The two differ where the cap is
  /// active: with signed attitude fuel the optimiser gains mass, and the paper's setting reads
  /// 0.5 m/kg at m(0) alone against 64 m/kg for m0. NaN without a trajectory.
  double m0_sensitivity = NAN;
  std::optional<SimulationCheck> simulation;
};

/// The planar lander's state when the divert starts, beyond the vehicle's h0 and m0. The
/// paper's assumption 4 is rest: the defaults.
struct PlanarStart {
  double vx = 0.0;                      ///< downrange velocity, m/s
  double vh = 0.0;                      ///< vertical velocity, m/s (up positive)
  double theta = 1.5707963267948966;    ///< pitch, rad (upright: 90 deg)
  double q = 0.0;                       ///< pitch rate, rad/s
};

/// The delta-v a soft landing needs at least from altitude h0 with initial horizontal speed
/// v_horizontal and vertical velocity v_up (up positive): sqrt(v_up^2 + 2 g h0 + v_horizontal^2).
/// Thrust never pushes down, so touchdown comes no earlier than in free fall; the vertical
/// impulse is then at least sqrt(v_up^2 + 2 g h0), and the horizontal one |v_horizontal|.
double soft_landing_delta_v(const VehicleParams& vehicle, double v_horizontal, double v_up);

/// The maximum-downrange problem as an optimal-control problem: bounds, end conditions,
/// objective -x(tf) and the scales the transcription uses.
OcpSpec reach_ocp_spec(const LanderModel& model, const PlanarStart& start = {});

/// Solves the maximum-downrange problem. Throws InvalidParameter for invalid parameters
/// or options; every solver outcome is reported in the result.
ReachResult solve_reach(const VehicleParams& vehicle, const ReachOptions& options = {});
/// The same from a moving start (the planar model: motion in the plane of the bearing only).
/// Throws InvalidParameter for a start state outside the vehicle's attitude or rate limits.
ReachResult solve_reach(const VehicleParams& vehicle, const PlanarStart& start, const ReachOptions& options);

/// Re-plan: the same problem for a vehicle whose data changed a little (e.g. mass after some
/// hover), started from an earlier result's trajectory, mesh and multipliers instead of the
/// built-in guess. It refines from there as solve_reach does. A large change may end on
/// another local optimum than a cold solve would. Throws InvalidParameter as solve_reach
/// does, and when `previous` has no trajectory or its multipliers do not fit.
ReachResult solve_reach(const VehicleParams& vehicle, const ReachOptions& options, const ReachResult& previous);

}  // namespace lunarsite
