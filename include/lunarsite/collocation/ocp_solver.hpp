#pragma once
/// @file collocation/ocp_solver.hpp
/// Solve an optimal-control problem: Hermite-Simpson on a uniform mesh, then repeated
/// mesh refinement (collocation/mesh_refinement.hpp), each re-solve warm-started from
/// the previous solution interpolated onto the new mesh.
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/nlp/ipopt_solver.hpp"

namespace lunarsite {

struct MeshOptions {
  int initial_intervals = 40;    ///< uniform starting mesh
  double tolerance = 1e-6;       ///< relative error estimate to reach (mesh_refinement.hpp)
  double jump_tolerance = 0.05;  ///< refine intervals where a control changes by more than this fraction of its range
  double min_interval = 5e-5;    ///< ... until they are this short (normalised time)
  int jump_parts = 4;            ///< ... splitting each into at most this many parts per round
  int max_refinements = 20;      ///< mesh budget: re-solves after the first
  int stall_rounds = 8;          ///< stop when this many re-solves in a row fail to halve the best estimate
  /// Once `even_out_after` re-solves in a row have failed to halve the best estimate, each
  /// refinement also splits every interval longer than `even_out_length` times the median one.
  /// A stalling estimate is the optimiser moving control activity into the coarse part of the
  /// mesh, where the collocation error lets it gain (docs/reach-performance.md); a mesh without
  /// a coarse part leaves it nowhere to go. 0 turns this off.
  int even_out_after = 2;
  double even_out_length = 4.0;
  /// ... but only while the estimate is above this many times the tolerance: a re-solve that
  /// just misses it is left to the error-driven splits (evening out then doubled the mesh of
  /// `stall_signed` at 1.3 times the tolerance, docs/reach-performance.md).
  double even_out_above = 1.5;
  /// ... and an evening-out round at most multiplies the intervals by this (the length cap is
  /// raised until it does; 0: no bound). A mesh refined at control switches has a short median
  /// interval, and four times it had split 364 intervals into 2 452 in one round: the 3-D bearing
  /// solve of a lander moving at 1 mm/s took 44 s instead of 6 s (docs/reach-performance.md,
  /// "22 December"). On the benchmark grid it changes two vehicles' paths by a few iterations,
  /// to the same x_max within 1e-7.
  double even_out_growth = 2.0;
  /// Once the error estimate is met, refinement goes on only to sharpen control switches.
  /// It ends, converged, when two such rounds in a row both meet the estimate and change the
  /// objective by at most this fraction of it: the switches then no longer move the answer.
  /// 0 keeps refining until every switch is resolved to min_interval.
  double switch_settle = 1e-6;
  int max_intervals = 3000;      ///< mesh budget: intervals
  bool refine = true;            ///< false: solve on the uniform mesh only
  /// A re-solve starts from the previous multipliers too (primal-dual warm start, Ipopt
  /// mu_init = ipopt.warm_dual_mu_init) once the previous error estimate is below this;
  /// before, from its states and controls only (mu_init = ipopt.warm_mu_init, whose barrier
  /// first throws much of the guess away). 0: never. Early on the mesh changes too much for
  /// the multipliers to help: from the first round (estimate 2.7e-2 on the default vehicle)
  /// they led to other optima. 1e-2 (was 1e-3) keeps every grid vehicle's answer and takes the
  /// solves behind a moving lander, whose second round ends near 1.1e-3-1.8e-3, from 555 to
  /// 408 iterations (docs/reach-performance.md, "20 December, fourth session").
  double warm_duals_below = 1e-2;
  /// ... and below this instead once the first solve has taken more than
  /// `hard_warm_duals_trigger` Ipopt iterations (a hard problem; by default the same 80 as
  /// `smoothing_trigger` below, but set apart from it, so that smoothing every solve does not
  /// change this rule). By default every re-solve of a hard problem starts from the
  /// multipliers, the first re-solve included: its primal-only warm start had thrown the first
  /// solve's guess away, and the rounds after it crawled at mu 1e-8 with regularised Hessians
  /// (docs/reach-performance.md, "21 December"). Measured: the footprint's bearing behind a
  /// 30 m/s lander at 157.5 deg in 306 Ipopt iterations instead of 507, the grid's hardest
  /// vehicle in 860 instead of 1 048, every grid answer the same or higher. The default vehicle
  /// and the paper's setting (41 and 45 first iterations) keep their paths; on them the
  /// multipliers from the first re-solve cost 2.4 and 1.8 times the iterations and a lower
  /// optimum.
  double hard_warm_duals_below = std::numeric_limits<double>::infinity();
  int hard_warm_duals_trigger = 80;
  /// The first re-solve, when it starts from the first solve's multipliers (by either rule
  /// above), may take at most this many times the first solve's Ipopt iterations. Past them it
  /// is abandoned and solved again from the states and controls alone, as without multipliers
  /// (the same solve, to the bit; MeshIteration::abandoned_iterations counts the iterations
  /// spent). The first mesh's multipliers can be far off: low over the ground the first solve's
  /// objective moves 3-9 % in the re-solve, and from its multipliers the re-solves of a lander
  /// 500 m up at 30 m/s took 287-686 iterations where the first took 43-88. Measured
  /// (docs/reach-performance.md, "25 December, second session"): that lander's footprint to 1e-3 in 5 662 Ipopt
  /// iterations instead of 8 470 (28 s instead of 43 s), 2 km up 4 729 instead of 6 326, the
  /// same extremes; the grid, 24 random vehicles and the footprints from 20 km (1 mm/s to
  /// 30 m/s) never reach the cap, and keep their paths. 0: no cap.
  double first_warm_duals_cap = 3.0;
  /// Control smoothing: re-solves add w = `control_smoothing` times the summed squared change
  /// of each scaled control across each interval to the scaled objective (HermiteSimpson's
  /// constructor) once the first solve has taken more than `smoothing_trigger` Ipopt
  /// iterations (0: every solve, the first included; control_smoothing = 0: never). On vehicles
  /// whose optimum has singular arcs (intermediate thrust over long stretches, as for m_min =
  /// 150 kg from 15 km) the plain transcription lets the controls ring from node to node and
  /// refinement chases the ringing, hundreds of iterations a round; those vehicles already need
  /// 2-7 times the default vehicle's iterations on the first, coarse mesh (41 there). With the
  /// term their solves took 4-14x less time on the benchmark grid. It changes the problem
  /// slightly: their answers moved by up to 1e-4 relative (within the spread of their local
  /// optima), and on every solve it applies to the result says so (MeshIteration). Vehicles
  /// whose first solve stays under the trigger, the default and the paper's setting among
  /// them, are solved exactly as without it (docs/reach-performance.md, "Control smoothing"),
  /// unless their estimate rises far above the tolerance (smoothing_after_rise below).
  double control_smoothing = 1e-5;
  int smoothing_trigger = 80;
  /// Also smooth every re-solve after one whose error estimate rose above the previous round's
  /// to more than `smoothing_rise_above` times the tolerance: refinement chasing controls that
  /// ring on a singular arc which the first solve did not show (it can stay under
  /// `smoothing_trigger`). Near the tolerance the estimate moves up and down while refinement
  /// sharpens switches, which is why the rise must be well above it (the grid's heavy_strong
  /// rose from 1.6 to 4.4 times it; smoothing from there grew its mesh from 678 to 909
  /// intervals). Measured on a wide dispersion campaign (docs/reach-performance.md, "21 December,
  /// fifth session"): its slowest vehicle went from 1 802 Ipopt iterations (a round of 1 091 at
  /// mu = 1e-9, the objective creeping by 1e-4) to 837, to the same x_max within 1e-6; 7 of its
  /// 121 vehicles changed path; none of the benchmark grid's did.
  bool smoothing_after_rise = true;
  double smoothing_rise_above = 10.0;
};

struct MeshIteration {
  int intervals = 0;
  int iterations = 0;      ///< Ipopt iterations of this solve
  double seconds = 0.0;
  double objective = 0.0;  ///< physical objective w_tf tf + w^T x(tf)
  double max_error = 0.0;  ///< error estimate of this solve
  std::string solver_message;
  std::string linear_solver;           ///< "structured" or "mumps" (NlpResult::linear_solver)
  std::string kkt_note;                ///< NlpResult::note: why not structured, or its fallbacks
  long structured_factorizations = 0;  ///< KKT factorisations by the stage LDL^T
  long split_factorizations = 0;       ///< of those, split toward a middle stage
  long threaded_factorizations = 0;    ///< of those, on two threads (IpoptOptions::kkt_threads or kkt_threads_now)
  long mumps_factorizations = 0;       ///< by the structured solver's MUMPS fallback
  long early_stops = 0;                ///< structured factorisations stopped early (NlpResult::early_stops)
  double control_smoothing = 0.0;      ///< the smoothing weight of this solve (MeshOptions)
  /// This solve started from multipliers (a primal-dual warm start: MeshOptions::warm_duals_below,
  /// hard_warm_duals_below, or the duals given to solve_ocp), not from states and controls alone.
  bool warm_duals = false;
  /// Ipopt iterations (and factorisations, in the counts above) of a first re-solve from
  /// multipliers abandoned at MeshOptions::first_warm_duals_cap; `iterations` and `seconds`
  /// include them, and warm_duals is then false (the solve that counts started without).
  int abandoned_iterations = 0;
};

enum class QuadratureElimination {
  kOff,         ///< every solve on the full transcription
  kWarmRounds,  ///< the solves that start from multipliers: a first solve given duals, and the re-solves
                ///< that start from the previous multipliers (MeshOptions::warm_duals_below,
                ///< hard_warm_duals_below)
  kAlways,      ///< every solve
};

struct OcpSolveOptions {
  IpoptOptions ipopt;
  MeshOptions mesh;
  /// Transcription form of every solve (collocation/hermite_simpson.hpp).
  HermiteSimpsonForm form = HermiteSimpsonForm::kSeparated;
  /// Which solves run without the model's quadrature states (collocation/quadrature_reduction.hpp):
  /// the same NLP solutions with smaller KKT stages. Ipopt's path to them changes from a cold or
  /// primal-only start, hardly from a primal-dual one. So the default reduces the warm rounds:
  /// measured (docs/reach-performance.md, "20 December"), 12 % fewer instructions on the default
  /// vehicle with the same iterations and meshes, the grid's answers unchanged, and 13 % less time
  /// per footprint bearing. kAlways also reduces the first rounds (14 %), but a hard grid vehicle
  /// then took another path, 1.6 times longer.
  QuadratureElimination quadratures = QuadratureElimination::kWarmRounds;
  double time_limit = 300.0;  ///< wall-clock budget for all solves, s
  /// Called after every mesh iteration (progress reporting); may be empty.
  std::function<void(const MeshIteration&)> on_iteration;
};

struct OcpSolveResult {
  enum class Outcome {
    kConverged,      ///< error estimate and control resolution within tolerance
    kMeshBudget,     ///< a solution, but the mesh budget ran out first
    kSolverStopped,  ///< the first solve, or a re-solve without an earlier solution, failed
  };
  Outcome outcome = Outcome::kSolverStopped;
  NlpStatus last_status = NlpStatus::kFailed;  ///< of the last Ipopt run
  std::string solver_message;
  std::string stop_reason;  ///< why refinement stopped short (kMeshBudget)
  int iterations = 0;
  double solve_seconds = 0.0;
  double error_estimate = 0.0;
  std::vector<MeshIteration> history;
  CollocatedTrajectory trajectory;  ///< converged: the last solve's; kMeshBudget: the one with the lowest estimate
  CollocationDuals duals;           ///< the multipliers of `trajectory`, for a later warm start
  /// d J / d x0 at `trajectory`'s solve (HermiteSimpson::initial_state_sensitivity): the
  /// objective's derivative with respect to each given initial state, NaN for free ones.
  Eigen::VectorXd initial_sensitivity;
  /// d J / d x_hi at the same solve (HermiteSimpson::upper_bound_sensitivity).
  Eigen::VectorXd upper_bound_sensitivity;
  bool has_solution() const { return !trajectory.empty(); }
};

/// Throws InvalidParameter naming the first invalid mesh or budget option.
void validate(const OcpSolveOptions& options);

/// `initial_point` gives the scaled starting point for the first (uniform) mesh.
OcpSolveResult solve_ocp(const DynamicsModel& model, const OcpSpec& spec,
                         const std::function<std::vector<double>(const HermiteSimpson&)>& initial_point,
                         const OcpSolveOptions& options);

/// Re-solve warm-started from an earlier solution (of this problem, or of one with slightly
/// different data): the first solve is on `start`'s mesh, from its states and controls and,
/// when `duals` is not empty, its multipliers; refinement goes on from there.
/// mesh.initial_intervals is not used. Throws InvalidParameter when `start` is empty or the
/// duals do not fit the model.
OcpSolveResult solve_ocp(const DynamicsModel& model, const OcpSpec& spec, const CollocatedTrajectory& start,
                         const CollocationDuals& duals, const OcpSolveOptions& options);

}  // namespace lunarsite
