#include "lunarsite/collocation/ocp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "lunarsite/collocation/mesh_refinement.hpp"
#include "lunarsite/collocation/quadrature_reduction.hpp"
#include "lunarsite/errors.hpp"

namespace lunarsite {

void validate(const OcpSolveOptions& o) {
  if (o.mesh.initial_intervals < 1) throw InvalidParameter("mesh.initial_intervals", "must be >= 1");
  if (o.mesh.max_refinements < 0) throw InvalidParameter("mesh.max_refinements", "must be >= 0 (0: the first mesh only)");
  if (o.mesh.stall_rounds < 1) throw InvalidParameter("mesh.stall_rounds", "must be >= 1");
  if (!(o.mesh.jump_tolerance > 0)) throw InvalidParameter("mesh.jump_tolerance", "must be > 0");
  if (!(o.mesh.tolerance > 0)) throw InvalidParameter("mesh.tolerance", "must be > 0");
  if (!(o.mesh.min_interval > 0 && o.mesh.min_interval < 1)) throw InvalidParameter("mesh.min_interval", "must be in (0, 1)");
  if (!(o.mesh.warm_duals_below >= 0)) throw InvalidParameter("mesh.warm_duals_below", "must be >= 0");
  if (!(o.mesh.hard_warm_duals_below >= 0))
    throw InvalidParameter("mesh.hard_warm_duals_below", "must be >= 0 (infinity: every re-solve)");
  if (o.mesh.hard_warm_duals_trigger < 0) throw InvalidParameter("mesh.hard_warm_duals_trigger", "must be >= 0");
  if (!(o.mesh.first_warm_duals_cap >= 0 && std::isfinite(o.mesh.first_warm_duals_cap)))
    throw InvalidParameter("mesh.first_warm_duals_cap", "must be a finite number >= 0 (0: no cap)");
  if (!(o.mesh.control_smoothing >= 0 && std::isfinite(o.mesh.control_smoothing)))
    throw InvalidParameter("mesh.control_smoothing", "must be >= 0");
  if (o.mesh.smoothing_trigger < 0) throw InvalidParameter("mesh.smoothing_trigger", "must be >= 0");
  if (!(o.mesh.smoothing_rise_above >= 1.0))
    throw InvalidParameter("mesh.smoothing_rise_above", "must be >= 1 (a multiple of the tolerance)");
  if (o.mesh.jump_parts < 2) throw InvalidParameter("mesh.jump_parts", "must be >= 2");
  if (o.mesh.even_out_after < 0) throw InvalidParameter("mesh.even_out_after", "must be >= 0 (0: off)");
  if (!(o.mesh.even_out_length > 1)) throw InvalidParameter("mesh.even_out_length", "must be > 1");
  if (!(o.mesh.even_out_above >= 0)) throw InvalidParameter("mesh.even_out_above", "must be >= 0");
  if (o.mesh.even_out_growth != 0 && !(o.mesh.even_out_growth > 1))
    throw InvalidParameter("mesh.even_out_growth", "must be 0 (no bound) or > 1");
  if (o.mesh.max_intervals < o.mesh.initial_intervals)
    throw InvalidParameter("mesh.max_intervals", "must be >= mesh.initial_intervals");
  if (!(o.time_limit > 0)) throw InvalidParameter("time_limit", "must be > 0");
}

namespace {
// The refinement loop from `mesh`; `first` sets up the first solve's starting point, with
// multipliers when `first_has_duals`.
OcpSolveResult refine_loop(const DynamicsModel& model, const OcpSpec& spec, std::vector<double> mesh,
                           const std::function<void(HermiteSimpson&, IpoptOptions&)>& first, bool first_has_duals,
                           const OcpSolveOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  OcpSolveResult r;
  CollocationDuals duals;  // of the last solve
  // The solve with the lowest estimate so far, what a run that stops short returns.
  struct Best {
    CollocatedTrajectory trajectory;
    CollocationDuals duals;
    Eigen::VectorXd sensitivity, bound_sensitivity;
    double error = std::numeric_limits<double>::infinity();
  } best;
  auto return_best = [&] {
    r.trajectory = best.trajectory, r.duals = best.duals, r.error_estimate = best.error;
    r.initial_sensitivity = best.sensitivity, r.upper_bound_sensitivity = best.bound_sensitivity;
  };
  int stalled = 0;
  bool smoothing_latched = false;  // MeshOptions::smoothing_after_rise has fired
  bool prev_met = false;  // the previous round met the error estimate
  double prev_obj = 0.0;
  const std::vector<int> quadratures =
      o.quadratures != QuadratureElimination::kOff ? quadrature_states(model, spec) : std::vector<int>{};
  for (int round = 0;; ++round) {
    if (round > 0 && o.ipopt.cancel && o.ipopt.cancel()) {
      r.outcome = OcpSolveResult::Outcome::kSolverStopped;
      r.last_status = NlpStatus::kCancelled;
      r.solver_message = "User_Requested_Stop";
      return r;
    }
    // Control smoothing, and multipliers from the first re-solve on, once the first solve has
    // shown a hard problem (MeshOptions: each has its trigger); smoothing also once a re-solve's
    // estimate rose to more than smoothing_rise_above times the tolerance (smoothing_after_rise).
    // (-1 before the first solve; both triggers are >= 0.)
    const int first_iterations = round > 0 && !r.history.empty() ? r.history.front().iterations : -1;
    if (o.mesh.smoothing_after_rise && r.history.size() >= 2 &&
        r.error_estimate > o.mesh.smoothing_rise_above * o.mesh.tolerance &&
        r.error_estimate > r.history[r.history.size() - 2].max_error)
      smoothing_latched = true;  // and stays on: the problem of the later rounds is the smoothed one
    const bool smooth = o.mesh.smoothing_trigger == 0 || first_iterations > o.mesh.smoothing_trigger || smoothing_latched;
    const bool hard = first_iterations > o.mesh.hard_warm_duals_trigger;
    const double w = smooth ? o.mesh.control_smoothing : 0.0;
    HermiteSimpson hs(model, spec, mesh, {}, o.form, w);
    IpoptOptions io = o.ipopt;
    io.max_wall_time = std::max(1e-3, std::min(io.max_wall_time, o.time_limit - elapsed()));
    // A warm round starts from multipliers: the given ones first; later the previous solve's once it
    // is close (its estimate below warm_duals_below): far from convergence the mesh changes too
    // much for them to help, except on a hard problem (hard_warm_duals_below).
    const double duals_below = hard ? o.mesh.hard_warm_duals_below : o.mesh.warm_duals_below;
    bool warm_round = round == 0 ? first_has_duals : r.error_estimate < duals_below;
    if (round == 0) {
      first(hs, io);
    } else {
      hs.set_initial_guess(r.trajectory, warm_round ? &duals : nullptr);
      io.warm_start = true;
    }
    NlpResult nr;  // on the reduced NLP as OcpSolveOptions::quadratures says
    auto solve_round = [&](bool with_duals, const IpoptOptions& opts) {
      const bool reduce = !quadratures.empty() && (o.quadratures == QuadratureElimination::kAlways ||
                                                   (o.quadratures == QuadratureElimination::kWarmRounds && with_duals));
      if (!reduce) return solve_with_ipopt(hs, opts);
      QuadratureReduction reduced(hs, quadratures);
      NlpResult out = solve_with_ipopt(reduced, opts);
      out.solution = reduced.expand(out.solution);
      return out;
    };
    // The first re-solve from the first mesh's multipliers is capped (MeshOptions::
    // first_warm_duals_cap); past the cap it is the solve from states and controls alone.
    const int cap = static_cast<int>(std::ceil(o.mesh.first_warm_duals_cap * std::max(first_iterations, 0)));
    NlpResult abandoned;
    if (round == 1 && warm_round && cap > 0 && cap < io.max_iter) {
      IpoptOptions capped = io;
      capped.max_iter = cap;
      nr = solve_round(true, capped);
      if (nr.status == NlpStatus::kIterationLimit) {
        abandoned = std::move(nr);
        hs.set_initial_guess(r.trajectory, nullptr);
        io.max_wall_time = std::max(1e-3, std::min(o.ipopt.max_wall_time, o.time_limit - elapsed()));
        warm_round = false;
        nr = solve_round(false, io);
      }
    } else {
      nr = solve_round(warm_round, io);
    }
    r.iterations += abandoned.iterations + nr.iterations;
    r.solve_seconds += abandoned.seconds + nr.seconds;
    r.last_status = nr.status;
    r.solver_message = nr.solver_message;
    MeshIteration it;
    it.intervals = hs.intervals(), it.iterations = abandoned.iterations + nr.iterations;
    it.seconds = abandoned.seconds + nr.seconds;
    it.abandoned_iterations = abandoned.iterations;
    it.solver_message = nr.solver_message;
    it.linear_solver = nr.linear_solver, it.kkt_note = nr.note;
    it.structured_factorizations = abandoned.structured_factorizations + nr.structured_factorizations;
    it.mumps_factorizations = abandoned.mumps_factorizations + nr.mumps_factorizations;
    it.split_factorizations = abandoned.split_factorizations + nr.split_factorizations;
    it.threaded_factorizations = abandoned.threaded_factorizations + nr.threaded_factorizations;
    it.early_stops = abandoned.early_stops + nr.early_stops;
    it.control_smoothing = w;
    it.warm_duals = warm_round;
    const bool ok = (nr.status == NlpStatus::kSolved || nr.status == NlpStatus::kSolvedAcceptable) &&
                    !nr.solution.empty();
    if (!ok) {
      r.history.push_back(it);
      if (o.on_iteration) o.on_iteration(it);
      if (best.trajectory.empty() || nr.status == NlpStatus::kCancelled) {
        r.outcome = OcpSolveResult::Outcome::kSolverStopped;
      } else {
        r.outcome = OcpSolveResult::Outcome::kMeshBudget;
        r.stop_reason = "a re-solve failed (" + nr.solver_message + ")";
        return_best();
      }
      return r;
    }
    r.trajectory = hs.trajectory(nr.solution.z);
    r.duals = duals = hs.duals(nr.solution);
    r.initial_sensitivity = hs.initial_state_sensitivity(nr.solution);
    r.upper_bound_sensitivity = hs.upper_bound_sensitivity(nr.solution);
    const std::vector<double> err = interval_errors(model, r.trajectory);
    const std::vector<double> jumps = control_jumps(r.trajectory, spec.u_lo, spec.u_hi);
    double emax = 0;  // global estimate: the sum of the local ones
    for (double e : err) emax += e;
    bool jumps_resolved = true;
    for (std::size_t k = 0; k < jumps.size(); ++k)
      if (jumps[k] > o.mesh.jump_tolerance && mesh[k + 1] - mesh[k] > 2 * o.mesh.min_interval) jumps_resolved = false;
    const Eigen::VectorXd xN = r.trajectory.node_states().col(r.trajectory.intervals());
    it.objective = spec.tf_weight * r.trajectory.final_time() + spec.final_weight.dot(xN);
    it.max_error = emax;
    r.history.push_back(it);
    if (o.on_iteration) o.on_iteration(it);
    r.error_estimate = emax;
    const bool met = emax <= o.mesh.tolerance;
    const bool settled = met && prev_met && o.mesh.switch_settle > 0 &&
                         std::abs(it.objective - prev_obj) <= o.mesh.switch_settle * std::abs(it.objective);
    if (met && (jumps_resolved || !o.mesh.refine || settled)) {
      r.outcome = OcpSolveResult::Outcome::kConverged;
      r.stop_reason = jumps_resolved || !o.mesh.refine ? "" : "control switches settled";
      return r;
    }
    prev_met = met, prev_obj = it.objective;
    // Keep the solution with the lowest estimate; count rounds that fail to halve it while it
    // is above the tolerance (below it, refinement only sharpens control switches: that ends).
    stalled = (emax > o.mesh.tolerance && !(emax < 0.5 * best.error)) ? stalled + 1 : 0;
    if (emax < best.error) best = {r.trajectory, duals, r.initial_sensitivity, r.upper_bound_sensitivity, emax};
    std::string stop;
    if (!o.mesh.refine) stop = "refinement is off";
    else if (round >= o.mesh.max_refinements) stop = "max_refinements reached";
    else if (hs.intervals() >= o.mesh.max_intervals) stop = "max_intervals reached";
    else if (elapsed() >= o.time_limit) stop = "time_limit reached";
    else if (stalled >= o.mesh.stall_rounds) stop = "refinement stalled";
    if (!stop.empty()) {
      r.outcome = OcpSolveResult::Outcome::kMeshBudget;
      // Below the tolerance only the switches kept it open; without this the reason read as a
      // contradiction ("best error estimate 3e-07 (tolerance 1e-06)").
      if (met) stop += " with the estimate within the tolerance but the control switches not resolved";
      r.stop_reason = stop;
      return_best();
      return r;
    }
    const bool even_out = o.mesh.even_out_after > 0 && stalled >= o.mesh.even_out_after &&
                          emax > o.mesh.even_out_above * o.mesh.tolerance;
    mesh = refine_mesh(mesh, err, o.mesh.tolerance, jumps, o.mesh.jump_tolerance, o.mesh.min_interval,
                       o.mesh.max_intervals, o.mesh.jump_parts, even_out ? o.mesh.even_out_length : 0.0,
                       o.mesh.even_out_growth);
  }
}
}  // namespace

OcpSolveResult solve_ocp(const DynamicsModel& model, const OcpSpec& spec,
                         const std::function<std::vector<double>(const HermiteSimpson&)>& initial_point,
                         const OcpSolveOptions& o) {
  validate(o);
  std::vector<double> mesh(static_cast<std::size_t>(o.mesh.initial_intervals) + 1);
  for (std::size_t k = 0; k < mesh.size(); ++k) mesh[k] = static_cast<double>(k) / o.mesh.initial_intervals;
  mesh.back() = 1.0;
  return refine_loop(
      model, spec, mesh, [&](HermiteSimpson& hs, IpoptOptions&) { hs.set_initial_point(initial_point(hs)); }, false, o);
}

OcpSolveResult solve_ocp(const DynamicsModel& model, const OcpSpec& spec, const CollocatedTrajectory& start,
                         const CollocationDuals& duals, const OcpSolveOptions& o) {
  validate(o);
  if (start.empty()) throw InvalidParameter("start", "carries no trajectory");
  std::vector<double> mesh;
  for (double t : start.node_times()) mesh.push_back(t / start.final_time());
  mesh.back() = 1.0;
  return refine_loop(
      model, spec, mesh,
      [&](HermiteSimpson& hs, IpoptOptions& io) {
        hs.set_initial_guess(start, duals.empty() ? nullptr : &duals);
        io.warm_start = true;
      },
      !duals.empty(), o);
}

}  // namespace lunarsite
