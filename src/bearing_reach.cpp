#include "lunarsite/bearing_reach.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <tuple>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/simulate.hpp"
#include "lunarsite/units.hpp"
#include "reach_common.hpp"

namespace lunarsite {

using M3 = Lander3dModel;

double TiltCone::half_angle(const VehicleParams& p) {
  return std::max(units::kPi / 2 - p.theta_min, p.theta_max - units::kPi / 2);
}

std::pair<double, double> TiltCone::alpha_limits(const VehicleParams& p) {
  return {units::kPi / 2 - p.theta_max, units::kPi / 2 - p.theta_min};
}

void TiltCone::eval(const double* x, double* c) const { c[0] = std::cos(x[M3::kAlpha]) * std::cos(x[M3::kBeta]); }

void TiltCone::jacobian(const double* x, Eigen::Ref<Eigen::MatrixXd> J) const {
  J.setZero();
  const double a = x[M3::kAlpha], b = x[M3::kBeta];
  J(0, M3::kAlpha) = -std::sin(a) * std::cos(b);
  J(0, M3::kBeta) = -std::cos(a) * std::sin(b);
}

void TiltCone::hessian(const double* x, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const {
  H.setZero();
  const double a = x[M3::kAlpha], b = x[M3::kBeta];
  H(M3::kAlpha, M3::kAlpha) = H(M3::kBeta, M3::kBeta) = -w[0] * std::cos(a) * std::cos(b);
  H(M3::kAlpha, M3::kBeta) = H(M3::kBeta, M3::kAlpha) = w[0] * std::sin(a) * std::sin(b);
}

std::vector<std::pair<int, int>> TiltCone::jacobian_pattern() const { return {{0, M3::kAlpha}, {0, M3::kBeta}}; }

std::vector<std::pair<int, int>> TiltCone::hessian_pattern() const {
  return {{M3::kAlpha, M3::kAlpha}, {M3::kBeta, M3::kAlpha}, {M3::kBeta, M3::kBeta}};
}

OcpSpec bearing_ocp_spec(const Lander3dModel& model, double bearing, const Eigen::Vector3d& velocity,
                         const Eigen::Vector2d& origin) {
  const VehicleParams& p = model.params();
  const int nu = model.nu();
  const double inf = INFINITY, c = TiltCone::half_angle(p);
  OcpSpec s;
  s.x_lo = Eigen::VectorXd::Constant(11, -inf), s.x_hi = Eigen::VectorXd::Constant(11, inf);
  s.x_lo[M3::kH] = 0.0;
  s.x_lo[M3::kM] = p.m_min, s.x_hi[M3::kM] = p.m0;
  // The planar pitch limits on alpha; beta's box is implied by the cone and helps the solver.
  std::tie(s.x_lo[M3::kAlpha], s.x_hi[M3::kAlpha]) = TiltCone::alpha_limits(p);
  s.x_lo[M3::kBeta] = -c, s.x_hi[M3::kBeta] = c;
  for (int i : {M3::kQa, M3::kQb}) s.x_lo[i] = -p.q_max, s.x_hi[i] = p.q_max;
  s.u_lo = Eigen::VectorXd::Zero(nu);
  s.u_hi = Eigen::VectorXd::Constant(nu, p.tatt_max);
  s.u_lo[0] = p.td_min, s.u_hi[0] = p.td_max;
  if (nu == 3) s.u_lo[1] = s.u_lo[2] = -p.tatt_max;
  const double ce = std::cos(bearing), se = std::sin(bearing);
  s.x0 = Eigen::VectorXd::Zero(11);
  s.x0[M3::kH] = p.h0, s.x0[M3::kM] = p.m0;
  s.x0[M3::kVx] = ce * velocity[0] + se * velocity[1];
  s.x0[M3::kVy] = -se * velocity[0] + ce * velocity[1];
  s.x0[M3::kVh] = velocity[2];
  s.x0[M3::kX] = -(ce * origin[0] + se * origin[1]);  // the ground point from the ray's origin
  s.x0[M3::kY] = -(-se * origin[0] + ce * origin[1]);
  s.xf = Eigen::VectorXd::Zero(11);
  s.xf[M3::kX] = NAN, s.xf[M3::kM] = NAN;
  const double v = velocity.norm();
  s.tf_lo = 0.5 * std::sqrt(2 * p.h0 / p.g);
  s.tf_hi = 100.0 * (std::sqrt(2 * p.h0 / p.g) + (p.m0 - p.m_min) * p.isp * p.g0 / std::max(p.td_max, 1.0) + 1.0);
  s.final_weight = Eigen::VectorXd::Zero(11);
  s.final_weight[M3::kX] = -1.0;
  const double v_ref = std::max(std::sqrt(2 * p.g * p.h0), v);
  s.x_scale = Eigen::VectorXd(11);
  s.x_scale << p.h0 / 2, p.h0 / 2, p.h0 / 2, v_ref / 2.5, v_ref / 2.5, v_ref / 2.5, p.m0 / 4, 1.0, 1.0, p.q_max, p.q_max;
  s.u_scale = Eigen::VectorXd::Constant(nu, p.tatt_max);
  s.u_scale[0] = p.td_max;
  s.t_scale = std::sqrt(2 * p.h0 / p.g);
  s.path = std::make_shared<TiltCone>(c);
  return s;
}

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kOnAxisSpeed = 1e-9;  // m/s: a cross-track velocity this small is none (ReachOptions::planar_on_axis)
constexpr double kOnAxisOffset = 1e-6;  // m: nor a cross-track start offset (a ray's origin on the track)

// The built-in guess's cross-track motion at s = t / tf: y' from its start to the ray, linearly,
// plus vy0 tf s (1 - s)^2 (so that y'(0) and vy'(0) are the start's), and its rate.
void cross_track_guess(const OcpSpec& s, double tf, double sn, double& y, double& vy) {
  const double r = 1 - sn, vy0 = s.x0[M3::kVy];
  y = s.x0[M3::kY] * r + vy0 * tf * sn * r * r;
  vy = vy0 * r * (1 - 3 * sn) - s.x0[M3::kY] / tf;
}

// The planar built-in guess's shape (reach.cpp) on the bearing's ray: descent from h0, an
// initial along-track velocity decaying as (1 - s)^2, the cross-track one too (so y' returns
// to 0 as (1 - s)^2 s), upright, the main engine at 0.6 of its maximum.
std::vector<double> bearing_guess(const HermiteSimpson& hs, const OcpSpec& s, const VehicleParams& p) {
  const double tf = 1.3 * std::sqrt(2 * p.h0 / p.g) * 1.2;
  const double xg = 0.5 * p.h0, vx0 = s.x0[M3::kVx];
  std::vector<double> z(static_cast<std::size_t>(hs.num_variables()), 0.0);
  auto fill = [&](int off, double sn) {
    const double r = 1 - sn;
    double x[11] = {};
    // From the start position (the ground point, from the ray's origin): x' shifted, y' brought
    // to the ray (both zero about the ground point).
    x[M3::kX] = s.x0[M3::kX] + xg * sn + vx0 * tf * (1 - r * r * r) / 3;
    cross_track_guess(s, tf, sn, x[M3::kY], x[M3::kVy]);
    x[M3::kH] = p.h0 * (1 - sn);
    x[M3::kVx] = 1.5 * xg / tf * std::sin(units::kPi * sn) + vx0 * r * r;
    x[M3::kVh] = -p.h0 / tf;
    x[M3::kM] = p.m0 - 0.5 * (p.m0 - p.m_min) * sn;
    for (int i = 0; i < 11; ++i) z[static_cast<std::size_t>(off + i)] = x[i] / s.x_scale[i];
  };
  detail::for_each_state_point(hs, fill);
  const int nu = static_cast<int>(s.u_scale.size());
  for (int k = 0; k <= hs.intervals(); ++k) {
    z[static_cast<std::size_t>(hs.iu(k))] = 0.6 * p.td_max / s.u_scale[0];
    for (int j = 1; j < nu; ++j)
      z[static_cast<std::size_t>(hs.iu(k) + j)] = (nu == 5 ? 0.02 * p.tatt_max : 0.0) / s.u_scale[j];
  }
  z.back() = tf / s.t_scale;
  return z;
}

// The planar lander's trajectory as the 3-D one along its bearing (docs/lander-3d.md): beta = 0,
// no cross-track motion, alpha = 90 deg - theta, q_alpha = -q, T_alpha = -T_att (absolute fuel:
// Ta+ = T-, Ta- = T+; no beta thrust).
// `x_shift` is added to x' (a ray from another origin than the ground point, on the lander's
// track: the planar problem is the same from any x).
CollocatedTrajectory lift_planar(const Lander3dModel& m3, const CollocatedTrajectory& tr, double x_shift) {
  using M2 = LanderModel;
  auto states = [x_shift](const Eigen::MatrixXd& X) {
    Eigen::MatrixXd Y = Eigen::MatrixXd::Zero(11, X.cols());
    for (const auto& [to, from] : {std::pair{M3::kX, M2::kX}, {M3::kH, M2::kH}, {M3::kVx, M2::kVx}, {M3::kVh, M2::kVh},
                                   {M3::kM, M2::kM}})
      Y.row(to) = X.row(from);
    if (x_shift != 0) Y.row(M3::kX).array() += x_shift;
    Y.row(M3::kAlpha) = (units::kPi / 2 - X.row(M2::kTheta).array()).matrix();
    Y.row(M3::kQa) = -X.row(M2::kQ);
    return Y;
  };
  auto controls = [&](const Eigen::MatrixXd& U) {
    Eigen::MatrixXd V = Eigen::MatrixXd::Zero(m3.nu(), U.cols());
    V.row(0) = U.row(0);
    if (m3.nu() == 3) {
      V.row(1) = -U.row(1);
    } else {
      V.row(1) = U.row(2), V.row(2) = U.row(1);
    }
    return V;
  };
  return CollocatedTrajectory(m3, tr.node_times(), states(tr.node_states()), controls(tr.start_controls()),
                              controls(tr.end_controls()), states(tr.midpoint_states()));
}

SimulationCheck check_3d(const Lander3dModel& model, const OcpSpec& spec, const CollocatedTrajectory& tr, double x_max) {
  const VehicleParams& p = model.params();
  const Simulation sim = simulate(model, spec.x0, tr);
  SimulationCheck c;
  const Eigen::VectorXd xf = sim.final_state();
  auto elevation = [](const Eigen::VectorXd& x) {
    return std::asin(std::clamp(std::cos(x[M3::kAlpha]) * std::cos(x[M3::kBeta]), -1.0, 1.0));
  };
  c.h_final = xf[M3::kH], c.vx_final = xf[M3::kVx], c.vh_final = xf[M3::kVh];
  c.y_final = xf[M3::kY], c.vy_final = xf[M3::kVy];
  c.x_final = xf[M3::kX], c.x_miss = std::abs(c.x_final - x_max);
  c.theta_final = elevation(xf);
  c.q_final = std::max(std::abs(xf[M3::kQa]), std::abs(xf[M3::kQb]));
  c.m_final = xf[M3::kM];
  c.steps = static_cast<int>(sim.t.size()) - 1;
  c.min_altitude = p.h0;
  const double theta_min = units::kPi / 2 - TiltCone::half_angle(p);
  const auto [alpha_lo, alpha_hi] = TiltCone::alpha_limits(p);
  for (std::size_t i = 0; i + 1 < sim.x.size(); ++i) {
    const Eigen::VectorXd& x = sim.x[i];
    c.min_altitude = std::min(c.min_altitude, x[M3::kH]);
    // the cone, and the pitch limits in the bearing's plane
    c.max_theta_violation = std::max({c.max_theta_violation, theta_min - elevation(x), alpha_lo - x[M3::kAlpha],
                                      x[M3::kAlpha] - alpha_hi});
    c.max_q_violation = std::max({c.max_q_violation, std::abs(x[M3::kQa]) - p.q_max, std::abs(x[M3::kQb]) - p.q_max});
    c.max_mass_violation = std::max(c.max_mass_violation, p.m_min - x[M3::kM]);
  }
  return c;
}
// The planar result `r` (its trajectory from the along-track start of `spec`, from x = 0) as the
// 3-D one, moved to spec's start x'.
void lift(const Lander3dModel& model, const OcpSpec& spec, const ReachOptions& o, ReachResult& r) {
  r.duals = {};  // the planar multipliers do not fit the 3-D transcription
  const double shift = spec.x0[M3::kX];
  r.trajectory = lift_planar(model, r.trajectory, shift);
  r.x_max += shift;
  if (r.initial_sensitivity.size() == LanderModel::kQ + 1) {  // the planar model's states
    // The planar derivatives through the lift (alpha = 90 deg - theta, q_alpha = -q). The
    // cross-track ones are zero: r is even in (y', vy', beta, q_beta) by the mirror symmetry.
    using M2 = LanderModel;
    const Eigen::VectorXd s2 = r.initial_sensitivity;
    Eigen::VectorXd s3 = Eigen::VectorXd::Zero(model.nx());
    for (const auto& [to, from] : {std::pair{M3::kX, M2::kX}, {M3::kH, M2::kH}, {M3::kVx, M2::kVx}, {M3::kVh, M2::kVh},
                                   {M3::kM, M2::kM}})
      s3[to] = s2[from];
    s3[M3::kAlpha] = -s2[M2::kTheta];
    s3[M3::kQa] = -s2[M2::kQ];
    for (int i = 0; i < model.nx(); ++i)
      if (!std::isfinite(spec.x0[i])) s3[i] = NAN;
    r.initial_sensitivity = s3;
  }
  r.simulation.reset();
  if (o.simulate) r.simulation = check_3d(model, spec, r.trajectory, r.x_max);
}
// The planar problem from the bearing's along-track and vertical start velocity.
PlanarStart along_track_start(const OcpSpec& spec) {
  PlanarStart start;
  start.vx = spec.x0[M3::kVx], start.vh = spec.x0[M3::kVh];
  return start;
}
// The planar start on the axis (planar_start_on_axis), from the bearing's problem.
std::optional<PlanarStart> on_axis(const OcpSpec& spec) {
  if (std::abs(spec.x0[M3::kVy]) > kOnAxisSpeed || std::abs(spec.x0[M3::kY]) > kOnAxisOffset) return std::nullopt;
  return along_track_start(spec);
}
}  // namespace

std::optional<PlanarStart> planar_start_on_axis(const VehicleParams& p, double bearing, const Eigen::Vector3d& velocity,
                                                const Eigen::Vector2d& origin) {
  p.validate();
  if (!std::isfinite(bearing)) throw InvalidParameter("bearing", "must be finite");
  if (!velocity.allFinite()) throw InvalidParameter("velocity", "must be finite");
  if (!origin.allFinite()) throw InvalidParameter("origin", "must be finite");
  return on_axis(bearing_ocp_spec(Lander3dModel(p), bearing, velocity, origin));
}

double bearing_derivative(const ReachResult& r, double bearing, const Eigen::Vector3d& velocity,
                          const Eigen::Vector2d& origin) {
  if (r.initial_sensitivity.size() != M3::kQb + 1) return NAN;  // not the 3-D model's states
  const double ce = std::cos(bearing), se = std::sin(bearing);
  const double vx = ce * velocity[0] + se * velocity[1], vy = -se * velocity[0] + ce * velocity[1];
  const Eigen::VectorXd& S = r.initial_sensitivity;
  double d = S[M3::kVx] * vy - S[M3::kVy] * vx;
  if (origin[0] != 0 || origin[1] != 0) {
    const double x0 = -(ce * origin[0] + se * origin[1]), y0 = -(-se * origin[0] + ce * origin[1]);
    d += S[M3::kX] * y0 - S[M3::kY] * x0;
  }
  return d;
}

ReachResult lift_planar_reach(const VehicleParams& p, double bearing, const Eigen::Vector3d& velocity,
                              const ReachResult& planar, const ReachOptions& o, const Eigen::Vector2d& origin) {
  p.validate();
  if (!std::isfinite(bearing)) throw InvalidParameter("bearing", "must be finite");
  if (!velocity.allFinite()) throw InvalidParameter("velocity", "must be finite");
  if (!origin.allFinite()) throw InvalidParameter("origin", "must be finite");
  if (planar.trajectory.empty() || planar.trajectory.node_states().rows() != LanderModel(p).nx())
    throw InvalidParameter("planar", "carries no planar trajectory to lift");
  const Lander3dModel model(p);
  const OcpSpec spec = bearing_ocp_spec(model, bearing, velocity, origin);
  if (std::abs(spec.x0[M3::kVy]) > kOnAxisSpeed)
    throw InvalidParameter("velocity", "has a cross-track part at the bearing: the 3-D problem is not the planar one");
  if (std::abs(spec.x0[M3::kY]) > kOnAxisOffset)
    throw InvalidParameter("origin", "is off the bearing's track through the ground point: the 3-D problem is not the planar one");
  const Eigen::VectorXd x0 = planar.trajectory.node_states().col(0);
  if (std::abs(x0[LanderModel::kVx] - spec.x0[M3::kVx]) > kOnAxisSpeed ||
      std::abs(x0[LanderModel::kVh] - spec.x0[M3::kVh]) > kOnAxisSpeed)
    throw InvalidParameter("planar", "starts from another velocity than the lander's along the bearing");
  ReachResult r = planar;
  lift(model, spec, o, r);
  return r;
}

ReachResult solve_bearing_reach(const VehicleParams& p, double bearing, const Eigen::Vector3d& velocity,
                                const ReachOptions& o, const ReachResult* previous, bool reuse_mesh,
                                const Eigen::Vector2d& origin) {
  p.validate();
  if (!std::isfinite(bearing)) throw InvalidParameter("bearing", "must be finite");
  if (!velocity.allFinite()) throw InvalidParameter("velocity", "must be finite");
  if (!origin.allFinite()) throw InvalidParameter("origin", "must be finite");
  if (previous && previous->trajectory.empty())
    throw InvalidParameter("previous", "carries no trajectory to start from");
  validate(o.solve);
  if (!(o.planar_guess_below >= 0)) throw InvalidParameter("planar_guess_below", "must be >= 0");
  const auto t_start = Clock::now();
  ReachResult r;
  if (detail::fuel_too_short(p, velocity.head<2>().norm(), velocity[2], r)) {
    r.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    return r;
  }
  const Lander3dModel model(p);
  const OcpSpec spec = bearing_ocp_spec(model, bearing, velocity, origin);
  const std::optional<PlanarStart> start = o.planar_on_axis ? on_axis(spec) : std::nullopt;
  if (start) {
    // No cross-track velocity: the 3-D problem is the planar one from the along-track velocity.
    ReachOptions po = o;
    po.simulate = false;
    r = solve_reach(p, *start, po);
    if (!r.trajectory.empty()) lift(model, spec, o, r);
    r.duals = {};  // the planar multipliers do not fit the 3-D transcription
    r.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    return r;
  }
  auto builtin = [&](const HermiteSimpson& hs) { return bearing_guess(hs, spec, p); };
  // The previous solution on the first mesh, or near rest the planar one lifted, or the built-in guess.
  std::function<std::vector<double>(const HermiteSimpson&)> first_point =
      previous ? detail::guess_from(model, spec, previous->trajectory) : builtin;
  OcpSolveOptions so = o.solve;
  int guess_iterations = 0;
  double guess_seconds = 0.0;
  CollocatedTrajectory lifted;
  if (!previous && o.planar_guess_below > 0 &&
      velocity.head<2>().norm() <= o.planar_guess_below * std::sqrt(2 * p.g * p.h0)) {
    ReachOptions po = o;
    po.simulate = false;
    const ReachResult planar = solve_reach(p, along_track_start(spec), po);
    guess_iterations = planar.iterations, guess_seconds = planar.solve_seconds;
    if (detail::budget_stopped(planar.status)) {
      r.status = planar.status;
      r.reason = "stopped in the planar solve for the first guess: " + planar.reason;
      r.solver_message = planar.solver_message;
      r.iterations = guess_iterations, r.solve_seconds = guess_seconds;
      r.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
      return r;
    }
    if (!planar.trajectory.empty()) {  // else (no planar solution) the built-in guess
      lifted = lift_planar(model, planar.trajectory, spec.x0[M3::kX]);
      first_point = [&model, &spec, &lifted](const HermiteSimpson& hs) {
        std::vector<double> z = detail::guess_from(model, spec, lifted)(hs);
        const double tf = lifted.final_time();
        detail::for_each_state_point(hs, [&](int off, double sn) {
          double y, vy;
          cross_track_guess(spec, tf, sn, y, vy);
          z[static_cast<std::size_t>(off + M3::kY)] = y / spec.x_scale[M3::kY];
          z[static_cast<std::size_t>(off + M3::kVy)] = vy / spec.x_scale[M3::kVy];
        });
        return z;
      };
    }
    so.time_limit = std::max(1e-3, o.solve.time_limit - std::chrono::duration<double>(Clock::now() - t_start).count());
  }
  const OcpSolveResult sr = previous && reuse_mesh ? solve_ocp(model, spec, previous->trajectory, previous->duals, so)
                                                   : solve_ocp(model, spec, first_point, so);
  detail::fill_reach_result(r, sr, so, M3::kX, M3::kM, p.m0);
  r.iterations += guess_iterations, r.solve_seconds += guess_seconds;
  if (r.status == ReachStatus::kCannotLand)
    detail::second_opinion_on_infeasible(model, spec, M3::kX, M3::kM, p.m0, p.m_min, builtin, o.solve,
                                         std::chrono::duration<double>(Clock::now() - t_start).count(), r);
  if (!r.trajectory.empty() && o.simulate) r.simulation = check_3d(model, spec, r.trajectory, r.x_max);
  r.total_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  return r;
}

}  // namespace lunarsite
