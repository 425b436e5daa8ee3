#pragma once
/// @file nlp/ipopt_solver.hpp
/// Solving an NlpProblem with Ipopt (MUMPS). Every option is passed in.
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lunarsite/nlp/nlp_problem.hpp"

namespace lunarsite {

/// Which linear solver factorises Ipopt's KKT systems.
enum class KktSolver {
  kAuto,        ///< the structured solver when the problem has stages, else MUMPS (silently)
  kStructured,  ///< the structured solver; MUMPS with a note in the result when it cannot be used
  kMumps,       ///< Ipopt's own MUMPS
};

struct IpoptOptions {
  double tol = 1e-8;               ///< Ipopt "tol"
  double acceptable_tol = 1e-6;    ///< Ipopt "acceptable_tol"
  int max_iter = 3000;             ///< iteration budget
  /// Wall-clock budget of the run, s, from the call (a steady clock, checked every iteration):
  /// past it the run stops with NlpStatus::kTimeLimit. Infinity (the default): none; the reach's
  /// OcpSolveOptions::time_limit then bounds each of its runs. Not Ipopt's max_cpu_time, which
  /// counts the CPU time of the whole process, every thread's: concurrent solves (a campaign, a
  /// footprint's bearings) and the KKT solver's second thread would spend each other's budgets.
  double max_wall_time = INFINITY;
  int print_level = 0;             ///< 0 = silent
  /// The structured solver (docs/kkt-solver.md) is liblunarsite_kkt, which lunarsite links;
  /// Ipopt loads it through its Pardiso slot. It falls back to MUMPS inside itself, per
  /// factorisation, when a stage pivot is singular or ill-conditioned.
  KktSolver kkt_solver = KktSolver::kAuto;
  /// The solver library to load; empty: the liblunarsite_kkt this program is linked with.
  std::string kkt_library;
  double kkt_rcond_min = 1e-14;     ///< stage pivots less well conditioned fall back to MUMPS
  double kkt_residual_tol = 1e-12;  ///< normwise backward error above which a solve is refined, then falls back
  int kkt_refine_steps = 3;         ///< iterative refinement steps before that fallback
  /// The structured solver eliminates from both ends toward a middle stage (docs/kkt-solver.md,
  /// "Split elimination"); false: from the first stage to the last.
  bool kkt_split = true;
  /// 1, or 2: the split elimination's second chain on a thread of its own (the same results).
  int kkt_threads = 1;
  /// The structured solver stops a factorisation Ipopt will reject once its first stages prove
  /// the inertia wrong (docs/kkt-solver.md, "Stopping a factorisation the caller will reject"):
  /// the same iterations and answers; false: every factorisation to its end (for comparisons).
  bool kkt_early_stop = true;
  /// When set, asked on the solving thread before every factorisation and solve of the
  /// structured KKT solver, in place of kkt_threads: 2 gives that call the second chain's
  /// thread, anything else one. The results are the same bits either way (docs/kkt-solver.md),
  /// so a caller running several solves can hand a solve the second core once it runs alone
  /// (solve_footprint does). It must be cheap, must not throw, and must outlive the solve.
  std::function<int()> kkt_threads_now;
  /// Ipopt "min_refinement_steps" on its full primal-dual system. -1: 0 when the structured
  /// solver factorises (each of its solves is already refined to kkt_residual_tol; Ipopt still
  /// refines whenever its own residual test, residual_ratio_max, fails: same iterations and
  /// answers on the reach, 7-10 % less time), Ipopt's default 1 with MUMPS.
  int min_refinement_steps = -1;
  /// MUMPS fill-reducing ordering (Ipopt "mumps_pivot_order": 0 AMD, 2 AMF, 3 SCOTCH,
  /// 4 PORD, 5 METIS, 6 QAMD, 7 automatic). SCOTCH factorises the reach NLP about 30 % faster,
  /// but two identical solves in one process then differ in the last digits (also with
  /// SCOTCH's random generator reset in between); the default keeps runs identical.
  int mumps_pivot_order = 7;
  std::string mu_strategy = "monotone";  // Ipopt's default; "adaptive" needed 3x the iterations here
  /// Warm start (set by mesh refinement): smaller initial barrier and bound push.
  bool warm_start = false;
  /// Ipopt "mu_init" of a primal warm start (monotone strategy). 1e-4 pushed the controls
  /// further off their active bounds and cost more iterations on every reach setting measured.
  double warm_mu_init = 1e-3;
  double warm_bound_push = 1e-9;   ///< Ipopt "bound_push" and "bound_frac" of a warm start
  /// When the problem also supplies multipliers (primal-dual warm start): Ipopt "mu_init",
  /// and the floor of the starting bound multipliers ("warm_start_mult_bound_push").
  double warm_dual_mu_init = 1e-8;
  double warm_mult_push = 1e-9;
  /// Polled after every Ipopt iteration; true stops the solve (NlpStatus::kCancelled).
  std::function<bool()> cancel;
  /// Extra options, (name, value) strings, each set as the type Ipopt registered it with (integer,
  /// real or string) after its value is checked against the option's range or values: an unknown
  /// name or a value it refuses ends the solve kFailed, the message naming the option and why
  /// (Ipopt itself is never handed a value it would complain about on stdout).
  std::vector<std::pair<std::string, std::string>> extra;
};

enum class NlpStatus {
  kSolved,
  kSolvedAcceptable,
  kInfeasible,
  kIterationLimit,
  kTimeLimit,
  kCancelled,  ///< IpoptOptions::cancel asked to stop
  kFailed,
};

struct NlpResult {
  NlpStatus status = NlpStatus::kFailed;
  std::string solver_message;  ///< Ipopt's ApplicationReturnStatus name
  int iterations = 0;
  double objective = 0.0;
  double seconds = 0.0;
  /// The linear solver that factorised the KKT systems: "structured" or "mumps".
  std::string linear_solver = "mumps";
  /// Why the structured solver was not used, or how often it fell back; empty otherwise.
  std::string note;
  long structured_factorizations = 0;  ///< KKT factorisations by the stage LDL^T
  long split_factorizations = 0;       ///< of those, split toward a middle stage
  long threaded_factorizations = 0;    ///< of those, on two threads (kkt_threads, kkt_threads_now)
  long mumps_factorizations = 0;       ///< by MUMPS (inside the structured solver, or Ipopt's own)
  long early_stops = 0;  ///< structured factorisations stopped early with a proven wrong inertia (kkt_early_stop)
  NlpSolution solution;  ///< Ipopt's final point (also of a failed solve, when Ipopt gives one)
};

/// Solves `problem` with Ipopt; the final point is in the result's `solution`.
/// Never throws for solver trouble: it is reported in the result. Safe to call from several
/// threads. Solves on the structured KKT solver run concurrently, apart from Ipopt's
/// algorithm build at their start; solves on Ipopt's own MUMPS run one at a time (Debian's
/// sequential MUMPS is not thread-safe), as do the structured solver's MUMPS fallbacks.
NlpResult solve_with_ipopt(NlpProblem& problem, const IpoptOptions& options);

}  // namespace lunarsite
