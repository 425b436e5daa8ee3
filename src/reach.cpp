#include "lunarsite/reach.hpp"
#include "lunarsite/vertical_descent.hpp"
#include "lunarsite/units.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/simulate.hpp"
#include "reach_common.hpp"

namespace lunarsite {
namespace {
constexpr double kHalfPi = 1.5707963267948966;
using Clock = std::chrono::steady_clock;

}  // namespace

double soft_landing_delta_v(const VehicleParams& p, double v_horizontal, double v_up) {
  return std::sqrt(v_up * v_up + 2 * p.g * p.h0 + v_horizontal * v_horizontal);
}

OcpSpec reach_ocp_spec(const LanderModel& model, const PlanarStart& start) {
  const VehicleParams& p = model.params();
  const int nu = model.nu();
  const double inf = INFINITY;
  OcpSpec s;
  s.x_lo = Eigen::VectorXd(7), s.x_hi = Eigen::VectorXd(7);
  s.x_lo << -inf, 0.0, -inf, -inf, p.m_min, p.theta_min, -p.q_max;
  s.x_hi << inf, inf, inf, inf, p.m0, p.theta_max, p.q_max;
  s.u_lo = Eigen::VectorXd::Zero(nu);
  s.u_hi = Eigen::VectorXd::Constant(nu, p.tatt_max);
  s.u_lo[0] = p.td_min, s.u_hi[0] = p.td_max;
  if (nu == 2) s.u_lo[1] = -p.tatt_max;
  s.x0 = Eigen::VectorXd(7);
  s.x0 << 0.0, p.h0, start.vx, start.vh, p.m0, start.theta, start.q;
  s.xf = Eigen::VectorXd::Constant(7, NAN);
  s.xf[LanderModel::kH] = 0, s.xf[LanderModel::kVx] = 0, s.xf[LanderModel::kVh] = 0;
  s.xf[LanderModel::kTheta] = kHalfPi, s.xf[LanderModel::kQ] = 0;
  // Free-fall time is a lower bound on tf; a generous upper bound from the fuel.
  s.tf_lo = 0.5 * std::sqrt(2 * p.h0 / p.g);
  s.tf_hi = 100.0 * (std::sqrt(2 * p.h0 / p.g) + (p.m0 - p.m_min) * p.isp * p.g0 / std::max(p.td_max, 1.0) + 1.0);
  s.final_weight = Eigen::VectorXd::Zero(7);
  s.final_weight[LanderModel::kX] = -1.0;  // maximise x(tf) (errata: by symmetry)
  // Scales: every scaled variable O(1).
  s.x_scale = Eigen::VectorXd(7);
  const double v_ref = std::sqrt(2 * p.g * p.h0);
  s.x_scale << p.h0 / 2, p.h0 / 2, v_ref / 2.5, v_ref / 2.5, p.m0 / 4, 1.0, p.q_max;
  s.u_scale = Eigen::VectorXd::Constant(nu, p.tatt_max);
  s.u_scale[0] = p.td_max;
  s.t_scale = std::sqrt(2 * p.h0 / p.g);
  return s;
}

namespace {
// Built-in initial guess: straight descent from h0 to 0 with a sine-shaped downrange
// velocity, mass burnt linearly to the middle of the budget, upright attitude.
// An initial downrange velocity v0 decays as v0 (1 - s)^2 over the flight, adding v0 tf (1 - (1 - s)^3) / 3
// to the downrange distance.
std::vector<double> builtin_guess(const HermiteSimpson& hs, const OcpSpec& s, const VehicleParams& p) {
  const double tf = 1.3 * std::sqrt(2 * p.h0 / p.g) * 1.2;
  const double xg = 0.5 * p.h0, v0 = s.x0[LanderModel::kVx];
  std::vector<double> z(static_cast<std::size_t>(hs.num_variables()), 0.0);
  auto fill = [&](int off, double sn) {
    const double r = 1 - sn;
    const double x[7] = {xg * sn + v0 * tf * (1 - r * r * r) / 3, p.h0 * (1 - sn),
                         1.5 * xg / tf * std::sin(units::kPi * sn) + v0 * r * r, -p.h0 / tf,
                         p.m0 - 0.5 * (p.m0 - p.m_min) * sn, kHalfPi, 0.0};
    for (int i = 0; i < 7; ++i) z[static_cast<std::size_t>(off + i)] = x[i] / s.x_scale[i];
  };
  detail::for_each_state_point(hs, fill);
  for (int k = 0; k <= hs.intervals(); ++k) {
    z[static_cast<std::size_t>(hs.iu(k))] = 0.6 * p.td_max / s.u_scale[0];
    for (int j = 1; j < static_cast<int>(s.u_scale.size()); ++j)
      z[static_cast<std::size_t>(hs.iu(k) + j)] = (s.u_scale.size() == 3 ? 0.02 * p.tatt_max : 0.0) / s.u_scale[j];
  }
  z.back() = tf / s.t_scale;
  return z;
}

ReachStatus map_status(NlpStatus s) {
  switch (s) {
    case NlpStatus::kSolved:
    case NlpStatus::kSolvedAcceptable: return ReachStatus::kConverged;
    case NlpStatus::kInfeasible: return ReachStatus::kCannotLand;
    case NlpStatus::kIterationLimit: return ReachStatus::kIterationLimit;
    case NlpStatus::kTimeLimit: return ReachStatus::kTimeLimit;
    case NlpStatus::kCancelled: return ReachStatus::kCancelled;
    case NlpStatus::kFailed: return ReachStatus::kSolverFailure;
  }
  return ReachStatus::kSolverFailure;
}

SimulationCheck check_by_simulation(const LanderModel& model, const OcpSpec& spec, const CollocatedTrajectory& tr,
                                    double x_max) {
  const VehicleParams& p = model.params();
  const Simulation sim = simulate(model, spec.x0, tr);
  SimulationCheck c;
  const Eigen::VectorXd xf = sim.final_state();
  c.h_final = xf[LanderModel::kH], c.vx_final = xf[LanderModel::kVx], c.vh_final = xf[LanderModel::kVh];
  c.x_final = xf[LanderModel::kX], c.x_miss = std::abs(c.x_final - x_max);
  c.theta_final = xf[LanderModel::kTheta], c.q_final = xf[LanderModel::kQ], c.m_final = xf[LanderModel::kM];
  c.steps = static_cast<int>(sim.t.size()) - 1;
  c.min_altitude = p.h0;
  for (std::size_t i = 0; i + 1 < sim.x.size(); ++i) {
    const Eigen::VectorXd& x = sim.x[i];
    c.min_altitude = std::min(c.min_altitude, x[LanderModel::kH]);
    c.max_theta_violation = std::max({c.max_theta_violation, p.theta_min - x[LanderModel::kTheta],
                                      x[LanderModel::kTheta] - p.theta_max});
    c.max_q_violation = std::max(c.max_q_violation, std::abs(x[LanderModel::kQ]) - p.q_max);
    c.max_mass_violation = std::max(c.max_mass_violation, p.m_min - x[LanderModel::kM]);
  }
  return c;
}
}  // namespace

const char* to_string(ReachStatus s) {
  switch (s) {
    case ReachStatus::kConverged: return "converged";
    case ReachStatus::kMeshBudgetExhausted: return "mesh_budget_exhausted";
    case ReachStatus::kCannotLand: return "cannot_land";
    case ReachStatus::kIterationLimit: return "iteration_limit";
    case ReachStatus::kTimeLimit: return "time_limit";
    case ReachStatus::kCancelled: return "cancelled";
    case ReachStatus::kSolverFailure: return "solver_failure";
  }
  return "unknown";
}

namespace detail {

bool fuel_too_short(const VehicleParams& p, double v_horizontal, double v_up, ReachResult& r) {
  const double dv_have = p.isp * p.g0 * std::log(p.m0 / p.m_min);
  const double dv_need = soft_landing_delta_v(p, v_horizontal, v_up);
  if (dv_have >= dv_need) return false;
  r.status = ReachStatus::kCannotLand;
  char b[160];  // std::to_string (%f) printed 150 digits for an absurd h0
  std::snprintf(b, sizeof b, "cannot land softly: fuel exhausted before touchdown (needs at least %.7g m/s of delta-v, "
                "the fuel gives %.7g m/s)", dv_need, dv_have);
  r.reason = b;
  return true;
}

// Ipopt's verdict that the soft landing is infeasible is local: it converged to a point of
// least constraint violation. From an upright start with no horizontal velocity the vertical
// descent (vertical_descent.hpp) is a trajectory of this problem, so when it lands the verdict
// is wrong, and the result says so as a solver failure. Otherwise the reason says how far the
// vertical descent falls short.
void check_infeasible_verdict(const VehicleParams& p, const OcpSpec& spec, const PlanarStart& start, ReachResult& r) {
  const bool upright = start.vx == 0 && start.q == 0 && start.theta == kHalfPi && p.theta_min <= kHalfPi &&
                       kHalfPi <= p.theta_max;
  if (!upright) return;
  const VerticalDescent vd = vertical_descent(p, start.vh);
  if (vd.lands) {
    // Not a cannot-land, whatever Ipopt says: the verdict is the solver's.
    r.status = ReachStatus::kSolverFailure;
    r.reason = "Ipopt reported the soft landing infeasible, but a vertical descent lands (full thrust from t = " +
               std::to_string(vd.switch_time) + " s, touchdown at " + std::to_string(vd.touchdown_time) + " s, " +
               std::to_string(vd.fuel_margin) + " kg of fuel to spare)";
    if (vd.touchdown_time < spec.tf_lo || vd.touchdown_time > spec.tf_hi)
      r.reason += ", outside the solve's final-time bounds [" + std::to_string(spec.tf_lo) + ", " +
                  std::to_string(spec.tf_hi) + "] s";
    else
      r.reason += ": the verdict is Ipopt's, not the vehicle's";
  } else if (vd.stops) {
    r.reason += "; no vertical descent lands either (the fuel-optimal one needs " + std::to_string(-vd.fuel_margin) +
                " kg more fuel)";
  } else {
    r.reason += "; no vertical descent lands either (" + vd.reason + ")";
  }
}

void for_each_state_point(const HermiteSimpson& hs, const std::function<void(int, double)>& f) {
  const auto& mesh = hs.mesh();
  for (int k = 0; k <= hs.intervals(); ++k) {
    f(hs.ix(k), mesh[static_cast<std::size_t>(k)]);
    if (k < hs.intervals() && hs.separated())
      f(hs.im(k), 0.5 * (mesh[static_cast<std::size_t>(k)] + mesh[static_cast<std::size_t>(k) + 1]));
  }
}

std::function<std::vector<double>(const HermiteSimpson&)> guess_from(const DynamicsModel& model, const OcpSpec& spec,
                                                                     const CollocatedTrajectory& tr) {
  return [&model, &spec, tr](const HermiteSimpson& hs) {
    HermiteSimpson from(model, spec, hs.mesh(), hs.breaks(), hs.form());
    from.set_initial_guess(tr);
    std::vector<double> z(static_cast<std::size_t>(from.num_variables()));
    from.initial_point(z.data());
    return z;
  };
}

namespace {
// The least-fuel check's first mesh tolerance and switch settling (second_opinion_on_infeasible).
constexpr double kLeastFuelCheckTolerance = 1e-3;
constexpr double kLeastFuelCheckSettle = 1e-4;

// How the reason of a budget stop (kTimeLimit or kCancelled) begins: spelled here only.
const char* budget_stop_reason(ReachStatus st) {
  return st == ReachStatus::kTimeLimit ? "wall-clock time budget exhausted" : "cancelled by the caller";
}

std::string kg(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f kg", v);
  return buf;
}
}  // namespace

void second_opinion_on_infeasible(const DynamicsModel& model, const OcpSpec& spec, int x_index, int m_index,
                                  double m0, double m_min,
                                  const std::function<std::vector<double>(const HermiteSimpson&)>& guess,
                                  const OcpSolveOptions& so, double seconds_spent, ReachResult& r) {
  const auto t0 = Clock::now();
  auto left = [&] { return so.time_limit - seconds_spent - std::chrono::duration<double>(Clock::now() - t0).count(); };
  // Ipopt's verdict is a local one. When the time budget or the caller stops its check, or the solve
  // from the landing the check found, whether the lander can land is not known: the outcome is that
  // stop (kTimeLimit, kCancelled), with the verdict and how far the check got in the reason.
  auto stop_as = [&r](ReachStatus st, const std::string& detail) {
    r.status = st;
    r.reason = std::string(budget_stop_reason(st)) + ": " + detail;
  };
  auto budget_stop = [](const OcpSolveResult& s) -> std::optional<ReachStatus> {
    const ReachStatus st = map_status(s.last_status);
    if (s.outcome == OcpSolveResult::Outcome::kSolverStopped && budget_stopped(st)) return st;
    return std::nullopt;
  };
  if (!(left() > 0)) {
    stop_as(ReachStatus::kTimeLimit, r.reason + "; not checked by a least-fuel landing: the time budget is spent");
    return;
  }
  // The same problem with the fuel limit lifted and the most mass at touchdown as its objective.
  // It is solved first to a mesh tolerance of 1e-3, its switches settled to 1e-4 (the reach's own
  // when tighter): the verdict needs the sign of m(tf) - m_min, not its last digits. When the
  // margin is within three times the last refinement's change of m(tf), refinement goes on to the
  // reach's tolerance and settling.
  OcpSpec lf = spec;
  lf.x_lo[m_index] = 0.01 * m0;
  lf.tf_weight = 0.0;
  lf.final_weight.setZero();
  lf.final_weight[m_index] = -1.0;
  OcpSolveOptions lso = so;
  lso.time_limit = left();
  lso.on_iteration = nullptr;  // its rounds are not the reach's
  lso.mesh.tolerance = std::max(so.mesh.tolerance, kLeastFuelCheckTolerance);
  lso.mesh.switch_settle = std::max(so.mesh.switch_settle, kLeastFuelCheckSettle);
  OcpSolveResult sr = solve_ocp(model, lf, guess, lso);
  r.iterations += sr.iterations, r.solve_seconds += sr.solve_seconds;
  auto m_final = [&](const OcpSolveResult& s) { return s.trajectory.node_states()(m_index, s.trajectory.intervals()); };
  const auto& h = sr.history;
  const bool coarser = lso.mesh.tolerance > so.mesh.tolerance || lso.mesh.switch_settle > so.mesh.switch_settle;
  if (sr.has_solution() && sr.outcome != OcpSolveResult::Outcome::kSolverStopped && coarser &&
      (h.size() < 2 || !(std::abs(m_final(sr) - m_min) > 3 * std::abs(h[h.size() - 1].objective - h[h.size() - 2].objective))) &&
      left() > 0) {
    OcpSolveOptions fine = lso;
    fine.mesh.tolerance = so.mesh.tolerance;
    fine.mesh.switch_settle = so.mesh.switch_settle;
    fine.time_limit = left();
    OcpSolveResult s2 = solve_ocp(model, lf, sr.trajectory, sr.duals, fine);
    r.iterations += s2.iterations, r.solve_seconds += s2.solve_seconds;
    if (s2.has_solution() && s2.outcome != OcpSolveResult::Outcome::kSolverStopped) sr = std::move(s2);
  }
  if (!sr.has_solution() || sr.outcome == OcpSolveResult::Outcome::kSolverStopped) {
    const std::string detail =
        r.reason + "; not confirmed: a least-fuel landing with the fuel limit lifted, solved as a check, ended with " +
        (sr.solver_message.empty() ? std::string("no solution") : sr.solver_message);
    if (const auto st = budget_stop(sr)) stop_as(*st, detail);
    else r.reason = detail;
    return;
  }
  const double margin = m_final(sr) - m_min;
  if (margin < 0) {
    char est[64];
    std::snprintf(est, sizeof est, " (its mesh error estimate %.1e)", sr.error_estimate);
    r.reason += "; confirmed: the least-fuel soft landing on the same line (the fuel limit lifted) needs " + kg(-margin) +
                " more fuel than the lander has" + est;
    return;
  }
  // A landing exists within the fuel: the verdict was the solver's. Solve again from it: first on
  // the first mesh (interpolated there), and when that fails on the landing's own mesh, where it is
  // a feasible start. A landing with little fuel to spare can be infeasible on the coarse first
  // mesh: a lander at 150 m/s, whose landings lie within 0.8 km on its velocity's line, spared
  // 1.3 kg across its footprint's centre, and the first-mesh start ended infeasible.
  auto solved = [](const OcpSolveResult& s) {
    return s.has_solution() && s.outcome != OcpSolveResult::Outcome::kSolverStopped;
  };
  OcpSolveOptions rso = so;
  rso.time_limit = std::max(1e-3, left());
  OcpSolveResult s2 = solve_ocp(model, spec, guess_from(model, spec, sr.trajectory), rso);
  auto message = [](const OcpSolveResult& s) {
    return s.solver_message.empty() ? std::string("no solution") : s.solver_message;
  };
  std::string how = "this solve started from it", first_end;
  if (!solved(s2) && !budget_stop(s2) && left() > 0) {
    first_end = message(s2);
    how += " on its own mesh, after a start on the first mesh ended with " + first_end;
    r.iterations += s2.iterations, r.solve_seconds += s2.solve_seconds;
    rso.time_limit = std::max(1e-3, left());
    s2 = solve_ocp(model, spec, sr.trajectory, {}, rso);
  }
  const std::string found = "Ipopt first reported the soft landing infeasible, but the least-fuel landing on the same line (the fuel "
                            "limit lifted) leaves " + kg(margin) + " of fuel to spare";
  if (solved(s2)) {
    ReachResult r2;
    fill_reach_result(r2, s2, so, x_index, m_index, m0);
    r2.iterations += r.iterations, r2.solve_seconds += r.solve_seconds;
    r2.reason += " (" + found + "; " + how + ")";
    r = std::move(r2);
    return;
  }
  r.iterations += s2.iterations, r.solve_seconds += s2.solve_seconds;
  const std::string detail =
      found + ": a soft landing exists, and " +
      (first_end.empty() ? "a solve for the farthest one started from it ended with " + message(s2)
                         : "solves for the farthest one started from it ended with " + first_end +
                               " (on the first mesh) and " + message(s2) + " (on its own mesh)");
  if (const auto st = budget_stop(s2)) {
    stop_as(*st, detail);
  } else {
    r.status = ReachStatus::kSolverFailure;
    r.reason = detail;
  }
}

void fill_reach_result(ReachResult& r, const OcpSolveResult& sr, const OcpSolveOptions& so, int x_index, int m_index,
                       double m0) {
  r.iterations = sr.iterations;
  r.solve_seconds = sr.solve_seconds;
  r.solver_message = sr.solver_message;
  r.history = sr.history;
  r.error_estimate = sr.error_estimate;
  switch (sr.outcome) {
    case OcpSolveResult::Outcome::kConverged:
      r.status = ReachStatus::kConverged;
      r.reason = "converged: mesh error estimate " + g3(sr.error_estimate) + " <= " + g3(so.mesh.tolerance) +
                 " and control switches resolved";
      break;
    case OcpSolveResult::Outcome::kMeshBudget:
      r.status = ReachStatus::kMeshBudgetExhausted;
      r.reason = "mesh budget exhausted: " + sr.stop_reason + "; best error estimate " + g3(sr.error_estimate) +
                 " (tolerance " + g3(so.mesh.tolerance) + ")";
      break;
    case OcpSolveResult::Outcome::kSolverStopped:
      r.status = map_status(sr.last_status);
      switch (r.status) {
        case ReachStatus::kCannotLand:
          r.reason = "cannot land softly: Ipopt finds the soft-landing conditions infeasible with this fuel and thrust";
          break;
        case ReachStatus::kIterationLimit: r.reason = "Ipopt iteration budget exhausted"; break;
        case ReachStatus::kTimeLimit:
        case ReachStatus::kCancelled: r.reason = budget_stop_reason(r.status); break;
        default: r.reason = "Ipopt failed: " + sr.solver_message; break;
      }
      break;
  }
  if (sr.has_solution() && r.status != ReachStatus::kCancelled) {
    r.trajectory = sr.trajectory;
    r.duals = sr.duals;
    r.initial_sensitivity = -sr.initial_sensitivity;  // the objective is -x(tf)
    if (sr.upper_bound_sensitivity.size() > m_index && r.initial_sensitivity.size() > m_index)
      r.m0_sensitivity = r.initial_sensitivity[m_index] - sr.upper_bound_sensitivity[m_index];
    r.intervals = sr.trajectory.intervals();
    r.tf = sr.trajectory.final_time();
    const auto& X = r.trajectory.node_states();
    r.x_max = X(x_index, r.intervals);
    r.fuel_used = m0 - X(m_index, r.intervals);
  }
}

}  // namespace detail

namespace {
ReachResult solve_reach_impl(const VehicleParams& p, const PlanarStart& start, const ReachOptions& o,
                             const ReachResult* previous) {
  p.validate();
  if (!std::isfinite(start.vx) || !std::isfinite(start.vh) || !(start.theta >= p.theta_min && start.theta <= p.theta_max) ||
      !(std::abs(start.q) <= p.q_max))
    throw InvalidParameter("start", "velocity must be finite, theta within [theta_min, theta_max] and |q| <= q_max");
  if (previous && previous->trajectory.empty())
    throw InvalidParameter("previous", "carries no trajectory to start from");
  const OcpSolveOptions& so = o.solve;
  validate(so);  // before the fuel check below, so bad options are refused whatever the vehicle
  const auto t_start = Clock::now();
  ReachResult r;
  if (detail::fuel_too_short(p, start.vx, start.vh, r)) {
    r.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    return r;
  }

  const LanderModel model(p);
  const OcpSpec spec = reach_ocp_spec(model, start);
  const OcpSolveResult sr =
      previous ? solve_ocp(model, spec, previous->trajectory, previous->duals, so)
               : solve_ocp(model, spec, [&](const HermiteSimpson& hs) { return builtin_guess(hs, spec, p); }, so);
  detail::fill_reach_result(r, sr, so, LanderModel::kX, LanderModel::kM, p.m0);
  if (r.status == ReachStatus::kCannotLand) {
    if (start.vx == 0 && start.q == 0 && start.theta == kHalfPi) {  // the vertical descent is a check
      detail::check_infeasible_verdict(p, spec, start, r);
    } else {
      detail::second_opinion_on_infeasible(
          model, spec, LanderModel::kX, LanderModel::kM, p.m0, p.m_min,
          [&](const HermiteSimpson& hs) { return builtin_guess(hs, spec, p); }, so,
          std::chrono::duration<double>(Clock::now() - t_start).count(), r);
    }
  }
  if (!r.trajectory.empty() && o.simulate) r.simulation = check_by_simulation(model, spec, r.trajectory, r.x_max);
  r.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  return r;
}

}  // namespace

ReachResult solve_reach(const VehicleParams& vehicle, const ReachOptions& options) {
  return solve_reach_impl(vehicle, {}, options, nullptr);
}

ReachResult solve_reach(const VehicleParams& vehicle, const PlanarStart& start, const ReachOptions& options) {
  return solve_reach_impl(vehicle, start, options, nullptr);
}

ReachResult solve_reach(const VehicleParams& vehicle, const ReachOptions& options, const ReachResult& previous) {
  return solve_reach_impl(vehicle, {}, options, &previous);
}

}  // namespace lunarsite
