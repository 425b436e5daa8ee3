// The moving lander's reach along a bearing (bearing_reach.hpp, docs/lander-3d.md), checked
// against the planar reach, which is independent code on another model: at rest, and with the
// velocity along the bearing or against it; mirror symmetry about the velocity; the forward
// simulation of the 3-D controls; the tilt cone's derivatives.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>

#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/footprint.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/vertical_descent.hpp"
#include "footprint_common.hpp"
#include "lunarsite/collocation/time_warp.hpp"
#include "reach_common.hpp"
#include "kkt_cores.hpp"

using namespace lunarsite;

namespace {
// Budgets that no test machine reaches (sanitizer builds are several times slower): the
// figures below must not depend on the machine's speed.
ReachOptions generous() {
  ReachOptions o;
  o.solve.time_limit = 1e4;
  o.solve.ipopt.max_wall_time = 1e4;
  return o;
}

void expect_lands(const ReachResult& r) {
  ASSERT_TRUE(r.simulation.has_value());
  EXPECT_LT(std::abs(r.simulation->h_final), 1.0);
  EXPECT_LT(std::abs(r.simulation->vx_final), 0.1);
  EXPECT_LT(std::abs(r.simulation->vy_final), 0.1);
  EXPECT_LT(std::abs(r.simulation->vh_final), 0.1);
  EXPECT_LT(std::abs(r.simulation->y_final), 1.0);
  EXPECT_LT(r.simulation->x_miss, 1.0);
  EXPECT_LT(r.simulation->max_theta_violation, 1e-3);
  EXPECT_LT(r.simulation->max_mass_violation, 1e-3);
}
// The forward simulation of a 3-D trajectory's controls lands within 1 m (height, along the ray and
// across it) and 0.1 m/s (speed).
void expect_lands_within_1m_01ms(const ReachResult& r) {
  ASSERT_TRUE(r.simulation.has_value());
  const SimulationCheck& sim = *r.simulation;
  EXPECT_LT(std::abs(sim.h_final), 1.0);
  EXPECT_LT(sim.x_miss, 1.0);
  EXPECT_LT(std::abs(sim.y_final), 1.0);
  EXPECT_LT(std::sqrt(sim.vx_final * sim.vx_final + sim.vy_final * sim.vy_final + sim.vh_final * sim.vh_final), 0.1);
}
}  // namespace

TEST(TiltCone, DerivativesMatchFiniteDifferences) {
  const TiltCone cone(20 * units::kDeg);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> U(-0.5, 0.5);
  for (int rep = 0; rep < 10; ++rep) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(11);
    x[Lander3dModel::kAlpha] = U(rng), x[Lander3dModel::kBeta] = U(rng);
    Eigen::MatrixXd J(1, 11), H(11, 11);
    cone.jacobian(x.data(), J);
    const double w = 1.7;
    cone.hessian(x.data(), &w, H);
    for (int j = 0; j < 11; ++j) {
      Eigen::VectorXd xp = x, xm = x;
      xp[j] += 1e-6, xm[j] -= 1e-6;
      double cp, cm;
      cone.eval(xp.data(), &cp), cone.eval(xm.data(), &cm);
      EXPECT_NEAR(J(0, j), (cp - cm) / 2e-6, 1e-8);
      Eigen::MatrixXd Jp(1, 11), Jm(1, 11);
      cone.jacobian(xp.data(), Jp), cone.jacobian(xm.data(), Jm);
      for (int i = 0; i < 11; ++i) EXPECT_NEAR(H(i, j), w * (Jp(0, i) - Jm(0, i)) / 2e-6, 1e-7);
    }
  }
}

// At rest the problem does not depend on the bearing, and its optimum is planar (beta = 0):
// the paper's circle, to 1e-5 of the planar reach.
TEST(BearingReach, AtRestEveryBearingIsThePlanarReach) {
  VehicleParams p;
  const Lander3dModel model(p);
  const OcpSpec s0 = bearing_ocp_spec(model, 0.0, Eigen::Vector3d::Zero());
  for (int k = 1; k < 8; ++k) {
    const OcpSpec s = bearing_ocp_spec(model, k * 45 * units::kDeg, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.x0, s0.x0) << "bearing " << k * 45;
    EXPECT_EQ(s.xf.array().isNaN().count(), 2);
  }
  const ReachResult planar = solve_reach(p, generous());
  ASSERT_EQ(planar.status, ReachStatus::kConverged) << planar.reason;
  ReachOptions o3 = generous();
  o3.planar_on_axis = false;  // the 3-D solve itself, its first mesh from the planar solve lifted
  const ReachResult r = solve_bearing_reach(p, 135 * units::kDeg, Eigen::Vector3d::Zero(), o3);
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  EXPECT_NEAR(r.x_max, planar.x_max, 1e-5 * planar.x_max);
  EXPECT_LT(r.trajectory.node_states().row(Lander3dModel::kBeta).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(r.trajectory.node_states().row(Lander3dModel::kY).cwiseAbs().maxCoeff(), 1e-6);
  expect_lands(r);
  // The lifted start's planar solve is counted in the result's iterations.
  int rounds = 0;
  for (const MeshIteration& h : r.history) rounds += h.iterations;
  EXPECT_EQ(r.iterations, rounds + planar.iterations);
  // From the built-in guess instead (ReachOptions::planar_guess_below = 0), an independent start:
  // its first solve is hard (the idle cross-track channel), the refinement smooths the controls,
  // and the smoothing term leaves a bias of about 1.3e-5 (docs/moving-lander.md, "A slow lander").
  o3.planar_guess_below = 0;
  const ReachResult own = solve_bearing_reach(p, 135 * units::kDeg, Eigen::Vector3d::Zero(), o3);
  ASSERT_EQ(own.status, ReachStatus::kConverged) << own.reason;
  EXPECT_NEAR(own.x_max, planar.x_max, 2e-5 * planar.x_max);
  EXPECT_LT(own.trajectory.node_states().row(Lander3dModel::kBeta).cwiseAbs().maxCoeff(), 1e-9);
  rounds = 0;
  for (const MeshIteration& h : own.history) rounds += h.iterations;
  EXPECT_EQ(own.iterations, rounds);
  expect_lands(own);
  // By default that bearing is solved as the planar problem and lifted to the 3-D states and
  // controls: the planar answer, and the 3-D forward simulation of the lifted controls lands.
  const ReachResult lifted = solve_bearing_reach(p, 135 * units::kDeg, Eigen::Vector3d::Zero(), generous());
  ASSERT_EQ(lifted.status, ReachStatus::kConverged) << lifted.reason;
  EXPECT_EQ(lifted.x_max, planar.x_max);
  EXPECT_EQ(lifted.iterations, planar.iterations);
  EXPECT_EQ(lifted.trajectory.node_states().rows(), 11);
  EXPECT_EQ(lifted.trajectory.intervals(), planar.trajectory.intervals());
  EXPECT_EQ(lifted.trajectory.node_states().row(Lander3dModel::kBeta).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(lifted.duals.empty());
  expect_lands(lifted);
}

// Near rest the bearing's first mesh starts from the planar solve lifted (ReachOptions::
// planar_guess_below): a time limit or a cancellation during that planar solve ends the bearing's
// solve with that status and no solution, as one during the 3-D solve would.
TEST(BearingReach, AStopInTheLiftedStartsPlanarSolveIsTheBearings) {
  VehicleParams p;
  const Eigen::Vector3d slow(0.001, 0, 0);
  ReachOptions o;
  o.solve.time_limit = 1e-3;
  const ReachResult timed = solve_bearing_reach(p, units::kPi / 2, slow, o);
  EXPECT_EQ(timed.status, ReachStatus::kTimeLimit) << timed.reason;
  EXPECT_NE(timed.reason.find("planar solve for the first guess"), std::string::npos) << timed.reason;
  EXPECT_TRUE(timed.trajectory.empty());
  o = ReachOptions{};
  int calls = 0;
  o.solve.ipopt.cancel = [&calls] { return ++calls > 3; };
  const ReachResult cancelled = solve_bearing_reach(p, units::kPi / 2, slow, o);
  EXPECT_EQ(cancelled.status, ReachStatus::kCancelled) << cancelled.reason;
  EXPECT_TRUE(cancelled.trajectory.empty());
  // A horizontal speed over the threshold (0.01 of sqrt(2 g h0), 2.5 m/s here): the built-in
  // guess, no planar solve; also for a fast lander's bearing near its axis, whose cross-track
  // speed is small (30 m/s at 3 degrees: 1.6 m/s).
  o = ReachOptions{};
  o.planar_guess_below = 0.001;  // 0.25 m/s
  o.solve.mesh.max_refinements = 0;
  o.simulate = false;
  const ReachResult builtin = solve_bearing_reach(p, units::kPi / 2, Eigen::Vector3d(1, 0, 0), o);
  ASSERT_FALSE(builtin.history.empty());
  EXPECT_EQ(builtin.iterations, builtin.history.front().iterations);
  o.planar_guess_below = 0.01;
  const ReachResult fast = solve_bearing_reach(p, 3 * units::kDeg, Eigen::Vector3d(30, 0, 0), o);
  ASSERT_FALSE(fast.history.empty());
  EXPECT_EQ(fast.iterations, fast.history.front().iterations);
  const ReachResult lifted = solve_bearing_reach(p, units::kPi / 2, Eigen::Vector3d(1, 0, 0), o);
  ASSERT_FALSE(lifted.history.empty());
  EXPECT_GT(lifted.iterations, lifted.history.front().iterations);
}

// Moving along the bearing (or against it), the 3-D optimum is the planar one from Vx(0) = +v
// (or -v). 30 m/s east, 20 km up: about 17.6 km ahead and 3.9 km behind (issue 14, CasADi).
TEST(BearingReach, VelocityAlongTheBearingIsThePlanarReachFromThatVelocity) {
  VehicleParams p;
  const double v = 30.0, phi = 0.7;
  const Eigen::Vector3d along(v * std::cos(phi), v * std::sin(phi), 0.0);
  for (double sign : {1.0, -1.0}) {
    PlanarStart start;
    start.vx = sign * v;
    const ReachResult planar = solve_reach(p, start, generous());
    ReachOptions o3 = generous();
    o3.planar_on_axis = false;  // the 3-D solve itself
    const ReachResult r = solve_bearing_reach(p, phi, sign * along, o3);
    ASSERT_EQ(planar.status, ReachStatus::kConverged) << planar.reason;
    ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
    EXPECT_NEAR(r.x_max, planar.x_max, 1e-5 * planar.x_max) << "sign " << sign;
    EXPECT_NEAR(r.x_max, sign > 0 ? 17.6e3 : 3.9e3, 0.05e3);
    expect_lands(r);
    // By default: the planar solve from the along-track velocity, lifted; its 3-D simulation lands.
    const ReachResult lifted = solve_bearing_reach(p, phi, sign * along, generous());
    ASSERT_EQ(lifted.status, ReachStatus::kConverged) << lifted.reason;
    EXPECT_NEAR(lifted.x_max, planar.x_max, 1e-9 * planar.x_max) << "sign " << sign;
    expect_lands(lifted);
  }
}

// Pitch limits asymmetric about the vertical (65 and 100 deg: the thrust may tilt 25 deg forward
// and 10 deg back in the planar model) hold in the bearing's plane, so that along the velocity
// the 3-D reach is still the planar one. The cone was the tighter 10 deg all round: the 3-D
// solves were cut short of the planar ones on the axis (a random vehicle's footprint 15 % inside
// its planar ahead and behind, interpolation error 0.17, 25 solves and tolerance_not_met).
TEST(BearingReach, AsymmetricPitchLimitsAreThePlanarOnesAlongTheVelocity) {
  VehicleParams p;
  p.theta_min = 65 * units::kDeg, p.theta_max = 100 * units::kDeg;
  const auto [alpha_lo, alpha_hi] = TiltCone::alpha_limits(p);
  EXPECT_NEAR(alpha_lo, -10 * units::kDeg, 1e-15);
  EXPECT_NEAR(alpha_hi, 25 * units::kDeg, 1e-15);
  EXPECT_NEAR(TiltCone::half_angle(p), 25 * units::kDeg, 1e-15);
  const Lander3dModel model(p);
  const OcpSpec spec = bearing_ocp_spec(model, 0.3, Eigen::Vector3d(5, 1, 0));
  EXPECT_EQ(spec.x_lo[Lander3dModel::kAlpha], alpha_lo);
  EXPECT_EQ(spec.x_hi[Lander3dModel::kAlpha], alpha_hi);
  EXPECT_EQ(spec.x_lo[Lander3dModel::kBeta], -alpha_hi);
  EXPECT_EQ(spec.x_hi[Lander3dModel::kBeta], alpha_hi);
  const double v = 30.0, phi = 2.0;
  const Eigen::Vector3d along(v * std::cos(phi), v * std::sin(phi), 0.0);
  double widest = 0;
  for (double sign : {1.0, -1.0}) {
    PlanarStart start;
    start.vx = sign * v;
    const ReachResult planar = solve_reach(p, start, generous());
    ReachOptions o3 = generous();
    o3.planar_on_axis = false;  // the 3-D solve itself, from the planar solve lifted (feasible only
    o3.planar_guess_below = 1e9;  // with alpha's planar limits): it stays at the planar optimum
    const ReachResult r = solve_bearing_reach(p, phi, sign * along, o3);
    ASSERT_EQ(planar.status, ReachStatus::kConverged) << planar.reason;
    ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
    EXPECT_NEAR(r.x_max, planar.x_max, 1e-5 * planar.x_max) << "sign " << sign;
    const auto alpha = r.trajectory.node_states().row(Lander3dModel::kAlpha);
    EXPECT_GE(alpha.minCoeff(), alpha_lo - 1e-9) << "sign " << sign;
    EXPECT_LE(alpha.maxCoeff(), alpha_hi + 1e-9) << "sign " << sign;
    widest = std::max(widest, alpha.maxCoeff());
    expect_lands(r);
    ASSERT_TRUE(r.simulation);
    EXPECT_LT(r.simulation->max_theta_violation, 1e-3) << "sign " << sign;  // the cone and alpha's limits
  }
  EXPECT_GT(widest, 15 * units::kDeg);  // it uses the forward tilt beyond the backward limit
  // (From the built-in guess the solve behind takes the hard path to another local optimum,
  // 2.8e-4 lower, 6.228565 against 6.230332 km; ahead it agrees to 1.5e-6.)
}

// Mirror symmetry about the velocity's bearing, and a cross-track divert that lands on its ray.
TEST(BearingReach, MirrorSymmetricAboutTheVelocity) {
  VehicleParams p;
  const double psi = 0.3, delta = 70 * units::kDeg;
  const Eigen::Vector3d v(30 * std::cos(psi), 30 * std::sin(psi), 0.0);
  const ReachResult a = solve_bearing_reach(p, psi + delta, v, generous());
  const ReachResult b = solve_bearing_reach(p, psi - delta, v, generous());
  ASSERT_EQ(a.status, ReachStatus::kConverged) << a.reason;
  ASSERT_EQ(b.status, ReachStatus::kConverged) << b.reason;
  EXPECT_NEAR(a.x_max, b.x_max, 1e-6 * a.x_max);
  EXPECT_GT(a.trajectory.node_states().row(Lander3dModel::kBeta).cwiseAbs().maxCoeff(), 0.01);  // it steers
  expect_lands(a);
  expect_lands(b);
}

TEST(BearingReach, InvalidInputIsATypedError) {
  VehicleParams p;
  EXPECT_THROW(solve_bearing_reach(p, NAN, Eigen::Vector3d::Zero()), InvalidParameter);
  EXPECT_THROW(solve_bearing_reach(p, 0.0, Eigen::Vector3d(INFINITY, 0, 0)), InvalidParameter);
  PlanarStart bad;
  bad.theta = 0.1;
  EXPECT_THROW(solve_reach(p, bad, ReachOptions{}), InvalidParameter);
  for (double below : {-0.01, static_cast<double>(NAN)}) {
    ReachOptions o;
    o.planar_guess_below = below;
    EXPECT_THROW(solve_bearing_reach(p, 1.0, Eigen::Vector3d(1, 0, 0), o), InvalidParameter) << below;
  }
  // Too fast to stop with this fuel: a typed outcome, not a solve.
  const ReachResult r = solve_bearing_reach(p, 0.0, Eigen::Vector3d(3000, 0, 0), generous());
  EXPECT_EQ(r.status, ReachStatus::kCannotLand);
  EXPECT_NE(r.reason.find("delta-v"), std::string::npos);
}

// Which bearings solve_bearing_reach solves as the planar problem (ReachOptions::planar_on_axis):
// those along the velocity or against it, with the ray's origin on that line.
TEST(BearingReach, ThePlanarStartOnTheVelocitysAxis) {
  VehicleParams p;
  const Eigen::Vector3d v(-24, 18, -3);  // 30 m/s toward 143.13 deg
  const double psi = std::atan2(18.0, -24.0);
  const auto ahead = planar_start_on_axis(p, psi, v);
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->vx, 30.0, 1e-12);
  EXPECT_EQ(ahead->vh, -3.0);
  const auto behind = planar_start_on_axis(p, psi + units::kPi, v, Eigen::Vector2d(-2400, 1800));  // 3 km ahead
  ASSERT_TRUE(behind);
  EXPECT_NEAR(behind->vx, -30.0, 1e-12);
  EXPECT_FALSE(planar_start_on_axis(p, psi + 1e-3, v));  // 3 cm/s across
  EXPECT_FALSE(planar_start_on_axis(p, psi, v, Eigen::Vector2d(0, 1)));  // the origin 0.8 m off the line
  EXPECT_TRUE(planar_start_on_axis(p, 0.3, Eigen::Vector3d(0, 0, -5)));  // no horizontal velocity: every bearing
  EXPECT_THROW(planar_start_on_axis(p, psi, v, Eigen::Vector2d(NAN, 0)), InvalidParameter);
  ReachResult planar;  // a planar result without a trajectory has nothing to lift
  EXPECT_THROW(lift_planar_reach(p, psi, v, planar), InvalidParameter);  // no trajectory
}

// Ipopt's "infeasible" is a local verdict (docs/vertical-descent.md, "Moving starts"). For a moving
// lander it is checked by the least-fuel soft landing of the same problem with the fuel limit lifted.
namespace {
// The "needs X kg more fuel" figure of a confirmed verdict; NaN without one.
double confirmed_shortfall_kg(const std::string& reason) {
  const std::size_t at = reason.find("confirmed: the least-fuel soft landing on the same line (the fuel limit lifted) needs ");
  double kg = NAN;
  if (at == std::string::npos) return kg;
  if (std::sscanf(reason.c_str() + reason.find("needs ", at), "needs %lf kg more fuel", &kg) != 1) return NAN;
  return kg;
}
}  // namespace

// At 50 m/s the default lander cannot land across its velocity (docs/moving-lander.md): the
// least-fuel landing on the bearing's line needs 4.80 kg more fuel than it has (CasADi's
// independent transcription, bench/casadi_3d_ref.py --along 0 --cross -50 --objective fuel: 4.78 kg
// on 100 uniform intervals, 4.81 kg on 200). The figure means what it says: with that much more
// fuel and 1 kg the same bearing lands. (Near that boundary r grows as the square root of the fuel
// to spare: 1.60, 2.28 and 3.28 km with 0.5, 1 and 2 kg more.)
TEST(BearingReach, AnInfeasibleVerdictIsConfirmedByTheLeastFuelLanding) {
  VehicleParams p;
  const Eigen::Vector3d v(50, 0, 0);
  const double across = units::kPi / 2;
  const ReachResult r = solve_bearing_reach(p, across, v, generous());
  ASSERT_EQ(r.status, ReachStatus::kCannotLand) << r.reason;
  const double short_kg = confirmed_shortfall_kg(r.reason);
  ASSERT_TRUE(std::isfinite(short_kg)) << r.reason;
  EXPECT_GT(short_kg, 4.7);
  EXPECT_LT(short_kg, 4.9);
  p.m_min -= short_kg + 1.0;
  const ReachResult more = solve_bearing_reach(p, across, v, generous());
  ASSERT_EQ(more.status, ReachStatus::kConverged) << more.reason;
  expect_lands(more);
  EXPECT_GT(more.x_max, 0.0);
}

// A wrong verdict (made up here for a bearing that lands) is not reported: the least-fuel landing
// has fuel to spare, and the farthest landing is solved again from it.
TEST(BearingReach, AWrongInfeasibleVerdictGivesWayToASolveFromTheLeastFuelLanding) {
  const VehicleParams p;
  const Eigen::Vector3d v(30, 0, 0);
  const double bearing = units::kPi / 2;
  const ReachOptions o = generous();
  const ReachResult direct = solve_bearing_reach(p, bearing, v, o);
  ASSERT_EQ(direct.status, ReachStatus::kConverged) << direct.reason;
  const Lander3dModel model(p);
  const OcpSpec spec = bearing_ocp_spec(model, bearing, v);
  ReachResult r;
  r.status = ReachStatus::kCannotLand;
  r.reason = "cannot land softly (a verdict made up by the test)";
  r.iterations = 7;
  detail::second_opinion_on_infeasible(model, spec, Lander3dModel::kX, Lander3dModel::kM, p.m0, p.m_min,
                                       detail::guess_from(model, spec, direct.trajectory), o.solve, 0.0, r);
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  EXPECT_NE(r.reason.find("Ipopt first reported the soft landing infeasible, but the least-fuel landing"),
            std::string::npos) << r.reason;
  EXPECT_GT(r.iterations, 7 + 10);  // the made-up solve's, the least-fuel solve's and the re-solve's
  // The same farthest landing, to within the spread of the bearing's nearby local optima (8e-5 of r
  // here, docs/moving-lander.md).
  EXPECT_NEAR(r.x_max, direct.x_max, 2e-4 * direct.x_max);
  // With no time left for the check, whether it can land is not known: the time limit is the
  // outcome, and the reason keeps the verdict and says it was not checked.
  ReachResult late;
  late.status = ReachStatus::kCannotLand;
  late.reason = "cannot land softly";
  detail::second_opinion_on_infeasible(model, spec, Lander3dModel::kX, Lander3dModel::kM, p.m0, p.m_min,
                                       detail::guess_from(model, spec, direct.trajectory), o.solve,
                                       o.solve.time_limit, late);
  EXPECT_EQ(late.status, ReachStatus::kTimeLimit) << late.reason;
  EXPECT_EQ(late.reason.rfind("wall-clock time budget exhausted: cannot land softly", 0), 0u) << late.reason;
  EXPECT_NE(late.reason.find("not checked by a least-fuel landing: the time budget is spent"), std::string::npos);
  // A cancel during the check (at its first iteration), and one during the solve from the landing
  // it found (after that solve's first mesh round, which the check's rounds do not report): the
  // outcome is the cancel, not the verdict or a solver failure.
  for (const bool in_resolve : {false, true}) {
    OcpSolveOptions so = o.solve;
    bool resolve_started = false;
    so.on_iteration = [&](const MeshIteration&) { resolve_started = true; };
    so.ipopt.cancel = [&] { return !in_resolve || resolve_started; };
    ReachResult c;
    c.status = ReachStatus::kCannotLand;
    c.reason = "cannot land softly (a verdict made up by the test)";
    detail::second_opinion_on_infeasible(model, spec, Lander3dModel::kX, Lander3dModel::kM, p.m0, p.m_min,
                                         detail::guess_from(model, spec, direct.trajectory), so, 0.0, c);
    EXPECT_EQ(c.status, ReachStatus::kCancelled) << in_resolve << ": " << c.reason;
    EXPECT_EQ(c.reason.rfind("cancelled by the caller: ", 0), 0u) << c.reason;
    EXPECT_EQ(resolve_started, in_resolve) << c.reason;
    EXPECT_NE(c.reason.find(in_resolve ? "a soft landing exists" : "not confirmed: a least-fuel landing"),
              std::string::npos) << c.reason;
  }
}

// A landing with little fuel to spare can be infeasible on the coarse first mesh, where the solve
// from the least-fuel landing starts: then it starts again on that landing's own mesh. A lander at
// 150 m/s lands only 26.35-27.13 km ahead on its velocity's line; across the middle of that
// stretch (26.74 km) Ipopt first finds no landing, the least-fuel landing spares about 1.3 kg, and
// the solve from it on the first mesh ends infeasible (it ended the footprint `failed` until 23
// December). So it does from 26.8 to 27.12 km. The test takes 27.05 km, where the least-fuel
// landing spares 0.26 kg and the whole solve takes 23 s (1773 iterations): at the middle it took
// 56 s, 38 of them on Ipopt's first verdict (1377 iterations), and 6.5 minutes under ASan.
TEST(BearingReach, ALandingWithLittleFuelToSpareIsSolvedOnItsOwnMesh) {
  const VehicleParams p;
  const Eigen::Vector3d v(150, 0, 0);
  const Eigen::Vector2d centre(27050.0, 0.0);
  const ReachResult r = solve_bearing_reach(p, units::kPi / 2, v, generous(), nullptr, false, centre);
  ASSERT_TRUE(has_solution(r.status)) << r.reason;
  EXPECT_NE(r.reason.find("on its own mesh, after a start on the first mesh ended with"), std::string::npos)
      << r.reason;
  EXPECT_NE(r.reason.find("leaves 0.2"), std::string::npos) << r.reason;  // kg of fuel to spare
  expect_lands(r);
  EXPECT_GT(r.x_max, 1000.0);  // 1461 m
  EXPECT_LT(r.x_max, 2000.0);
}

// The planar reach from a moving start has the same check. Nearly at rest (0.5 m/s downrange) the
// least-fuel landing is nearly the vertical descent (vertical_descent.hpp, a closed form): the fuel
// it lacks agrees with the vertical descent's to within a kilogram.
TEST(Reach, AnInfeasibleVerdictFromAMovingStartIsConfirmedByTheLeastFuelLanding) {
  VehicleParams p;
  p.m_min = 180;  // passes the impulsive delta-v bound; gravity losses do not
  const VerticalDescent vd = vertical_descent(p, 0.0);
  ASSERT_TRUE(vd.stops);
  ASSERT_LT(vd.fuel_margin, -1.0);
  PlanarStart start;
  start.vx = 0.5;
  const ReachResult r = solve_reach(p, start, generous());
  ASSERT_EQ(r.status, ReachStatus::kCannotLand) << r.reason;
  const double short_kg = confirmed_shortfall_kg(r.reason);
  ASSERT_TRUE(std::isfinite(short_kg)) << r.reason;
  EXPECT_NEAR(short_kg, -vd.fuel_margin, 1.0);
}

// The footprint (footprint.hpp): at rest, the planar circle from one solve.
// Descending at 2 m/s with no horizontal velocity: the footprint is the circle of the planar
// reach from that vertical velocity, and the divert to a site on it is that solve lifted onto
// the site's bearing: to the bit what solving the bearing gives, and its 3-D forward simulation
// lands at the site.
// The status and reason say what it is: a circle because nothing moves horizontally, for a lander
// that is not at rest ("at_rest" with a speed of 0 read as a lander at rest).
TEST(Footprint, NoHorizontalVelocityIsThePlanarCircle) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  const Eigen::Vector3d v(0, 0, -2);
  const Footprint f = solve_footprint(p, {2.0, -1.0}, v, o);
  ASSERT_EQ(f.status, FootprintStatus::kCircle) << f.reason;
  EXPECT_STREQ(to_string(f.status), "circle");
  EXPECT_EQ(f.speed, 0.0);
  EXPECT_EQ(f.vertical_velocity, -2.0);
  EXPECT_EQ(describe_motion(f), "no horizontal velocity, 2.0 m/s down");
  EXPECT_EQ(f.reason.rfind("no horizontal velocity, 2.0 m/s down: the footprint is the planar reach's circle; converged", 0),
            0u)
      << f.reason;
  ASSERT_TRUE(f.contour && f.contour->is_circle());
  ASSERT_TRUE(f.planar.has_value());
  EXPECT_DOUBLE_EQ(f.contour->radius_at(1.0), f.planar->x_max / 1000);
  EXPECT_TRUE(f.solves.empty());
  EXPECT_NEAR(f.planar->trajectory.node_states()(LanderModel::kVh, 0), -2.0, 1e-12);

  const double phi = 2.2;
  const Vec2 site = f.contour->point_at(phi);
  const Divert dv = solve_divert(p, {2.0, -1.0}, v, f, phi, site, o.reach);
  ASSERT_TRUE(dv.from_footprint);
  ASSERT_TRUE(has_solution(dv.reach.status)) << dv.reach.reason;
  EXPECT_EQ(dv.reach.x_max, f.planar->x_max);
  EXPECT_LT(dv.miss_km, 1e-9);
  EXPECT_EQ(dv.ground_track_km.front(), (Vec2{2.0, -1.0}));
  expect_lands_within_1m_01ms(dv.reach);
  const ReachResult direct = solve_bearing_reach(p, phi, v, o.reach);
  EXPECT_EQ(direct.x_max, dv.reach.x_max);
  EXPECT_EQ(direct.trajectory.node_states(), dv.reach.trajectory.node_states());
  EXPECT_EQ(direct.trajectory.start_controls(), dv.reach.trajectory.start_controls());

  // Not for a planar solve from another start, nor for a velocity with a cross-track part.
  EXPECT_THROW(lift_planar_reach(p, phi, Eigen::Vector3d(0, 0, -1), *f.planar, o.reach), InvalidParameter);
  EXPECT_THROW(lift_planar_reach(p, phi, Eigen::Vector3d(1, 0, -2), *f.planar, o.reach), InvalidParameter);
  EXPECT_THROW(lift_planar_reach(p, phi, v, ReachResult{}, o.reach), InvalidParameter);
}

// Moving at 30 m/s: a coarse footprint (checks against a loose tolerance) passes through every
// solved bearing with its slope (the Hermite contour, by default), is mirror-symmetric about the
// velocity, and reports its extremes and checks.
// describe_motion, which the summary, the map's caption and a circle's reason share: no motion reads
// as at rest unless there is none, no speed prints as 0.0, bearings are in [0, 360).
TEST(Footprint, DescribeMotionNamesWhatMoves) {
  Footprint f;
  EXPECT_EQ(describe_motion(f), "at rest");
  f.vertical_velocity = 50;
  EXPECT_EQ(describe_motion(f), "no horizontal velocity, 50.0 m/s up");
  f.vertical_velocity = -0.04;
  EXPECT_EQ(describe_motion(f), "no horizontal velocity, 0.04 m/s down");
  f.planar = ReachResult{};  // a circle's: the horizontal speed was at most rest_speed
  f.speed = 1e-10;
  EXPECT_EQ(describe_motion(f), "no horizontal velocity, 0.04 m/s down");
  f.planar.reset();
  EXPECT_EQ(describe_motion(f), "1e-10 m/s toward 0.0 deg, 0.04 m/s down");
  f.speed = 30;
  f.velocity_bearing = -units::kPi / 2;
  f.vertical_velocity = 0;
  EXPECT_EQ(describe_motion(f), "30.0 m/s toward 270.0 deg");
  f.velocity_bearing = -1e-9;  // just below east: 360.0 would be printed
  f.vertical_velocity = -5;
  EXPECT_EQ(describe_motion(f), "30.0 m/s toward 0.0 deg, 5.0 m/s down");
  // The map's tooltip from the scenario's velocity: the same words (it said "0.0 m/s up").
  EXPECT_EQ(describe_velocity(-24, 18, 0), "30.0 m/s toward 143.1 deg");
  EXPECT_EQ(describe_velocity(0, -3, 2.5), "3.0 m/s toward 270.0 deg, 2.5 m/s up");
  EXPECT_EQ(describe_velocity(0, 0, -50), "no horizontal velocity, 50.0 m/s down");
  EXPECT_EQ(describe_velocity(0, 0, 0), "at rest");
}

TEST(Footprint, MovingLanderContourThroughSolvedBearingsMirroredAboutTheVelocity) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.initial_bearings = 3, o.tolerance = 0.05, o.max_bearings = 7;
  o.reach.solve.mesh.tolerance = 1e-4;  // r to about 1e-4: enough for these checks, 3 times faster
  const double psi = 0.4;
  const Footprint f = solve_footprint(p, {0, 0}, Eigen::Vector3d(30 * std::cos(psi), 30 * std::sin(psi), 0), o);
  ASSERT_EQ(f.status, FootprintStatus::kSolved) << f.reason;
  ASSERT_TRUE(f.contour.has_value());
  EXPECT_NEAR(f.velocity_bearing, psi, 1e-12);
  ASSERT_GE(f.solves.size(), 5u);
  double worst_check = 0;
  for (const BearingSolve& s : f.solves) {
    EXPECT_EQ(s.status, ReachStatus::kConverged);
    EXPECT_NEAR(f.contour->radius_at(psi + s.offset), s.r_m / 1000, 1e-9);
    EXPECT_NEAR(f.contour->radius_at(psi - s.offset), s.r_m / 1000, 1e-9);
    // The slope: zero ahead and behind, and the contour's own on both sides of the velocity.
    ASSERT_TRUE(std::isfinite(s.slope_m_per_rad));
    if (s.offset == 0.0 || std::abs(s.offset - units::kPi) < 1e-12) {
      EXPECT_EQ(s.slope_m_per_rad, 0.0);
    }
    const double h = 1e-6;
    for (double side : {1.0, -1.0}) {
      const double at = psi + side * s.offset;
      const double slope = (f.contour->radius_at(at + h) - f.contour->radius_at(at - h)) / (2 * h);
      EXPECT_NEAR(slope, side * s.slope_m_per_rad / 1000, 1e-6) << s.offset;
    }
    if (!std::isnan(s.check_error)) worst_check = std::max(worst_check, s.check_error);
  }
  EXPECT_LE(f.max_interpolation_error, o.tolerance);
  EXPECT_LE(f.max_interpolation_error, worst_check);
  // In metres: one of the final checks' miss, err r, and no final check's relative error above
  // the one reported.
  EXPECT_GT(f.max_interpolation_error_m, 0.0);
  bool found = false;
  for (const BearingSolve& s : f.solves)
    if (!std::isnan(s.check_error) && s.check_error * s.r_m == f.max_interpolation_error_m)
      found = s.check_error <= f.max_interpolation_error;
  EXPECT_TRUE(found) << f.max_interpolation_error_m;
  EXPECT_NE(f.reason.find(" m (tolerance"), std::string::npos) << f.reason;
  EXPECT_NEAR(f.ahead_km, 17.56, 0.05);
  EXPECT_NEAR(f.behind_km, 3.88, 0.05);
  EXPECT_GT(f.across_km, f.behind_km);
  EXPECT_LT(f.across_km, f.ahead_km);
  for (double d : {0.3, 1.1, 2.0, 2.9}) EXPECT_NEAR(f.contour->radius_at(psi + d), f.contour->radius_at(psi - d), 1e-12);
  EXPECT_EQ(f.base, FootprintBase::kEllipseRatio);  // the ellipse as a factor predicts its first checks better

  // The divert to a site on the footprint between solved bearings, warm-started from the
  // nearest: it lands on the footprint (within its interpolation tolerance), on the ray, softly,
  // and the forward simulation of its controls lands within 1 m and 0.1 m/s.
  const double phi = psi + 0.7;
  const Vec2 site = f.contour->point_at(phi);
  const Divert dv = solve_divert(p, {0, 0}, Eigen::Vector3d(30 * std::cos(psi), 30 * std::sin(psi), 0), f, phi, site,
                                 o.reach);
  ASSERT_TRUE(has_solution(dv.reach.status)) << dv.reach.reason;
  EXPECT_LT(dv.miss_km, o.tolerance * norm(site));
  EXPECT_NEAR(distance(dv.landing_km, {0, 0}), dv.reach.x_max / 1000, 1e-9);
  EXPECT_NEAR(std::atan2(dv.landing_km.y, dv.landing_km.x), phi, 1e-9);
  ASSERT_EQ(dv.t.size(), dv.ground_track_km.size());
  EXPECT_EQ(dv.ground_track_km.front(), (Vec2{0, 0}));
  expect_lands_within_1m_01ms(dv.reach);
}

// The same bearings with either interpolation: both contours pass through every solved r, and
// the Hermite one has each solve's slope there. (Which one checks closer depends on r's accuracy:
// with this coarse mesh the spline's checks were, with the default mesh the Hermite's at 15, 30
// and 40 m/s from 20 km; docs/moving-lander.md.)
// A teardrop footprint (a random vehicle 18 km up at 9.2 m/s: 4.08 km ahead, 2.13 across, 0.18
// behind) is no offset ellipse: about the ellipse through those three the first checks miss by
// 0.13 and 1.9 of r, about a circle (r itself) by 0.006 and 0.03. The footprint keeps the base
// that predicted its first checks better: to 0.05 in 5 solves (15 about the ellipse; to 1e-3, 11
// against 33, docs/moving-lander.md, "The base").
TEST(Footprint, TheBaseThatPredictsTheFirstChecksBetterIsKept) {
  VehicleParams p;
  p.m0 = 1086.701, p.m_min = 526.804, p.h0 = 18431.3, p.td_min = 0, p.td_max = 5603.18, p.tatt_max = 89.944;
  p.izz = 209.649, p.arm = 1.04, p.theta_min = 83.84 * units::kDeg, p.theta_max = 127.14 * units::kDeg;
  p.q_max = 11.21 * units::kDeg, p.isp = 312.73, p.g0 = p.g;
  const Eigen::Vector3d v(-7.257, 5.683, 1.359);
  FootprintOptions o;
  o.reach = generous();
  o.reach.solve.mesh.tolerance = 1e-4;
  o.tolerance = 0.05;
  o.threads = 2;
  const Footprint f = solve_footprint(p, {0, 0}, v, o);
  ASSERT_EQ(f.status, FootprintStatus::kSolved) << f.reason;
  EXPECT_EQ(f.base, FootprintBase::kCircle);
  ASSERT_GE(f.solves.size(), 5u);
  EXPECT_LE(f.solves.size(), 7u);
  EXPECT_NEAR(f.behind_km / f.ahead_km, 0.045, 0.01);
  // The first checks against both bases, from the three first solves: the circle's errors are the
  // ones recorded, and the smaller.
  std::map<double, double> r, slope;
  for (int k = 0; k < 3; ++k) r[f.solves[k].offset] = f.solves[k].r_m, slope[f.solves[k].offset] = f.solves[k].slope_m_per_rad;
  const auto ellipse = detail::footprint_contour({0, 0}, f.velocity_bearing, r, slope, FootprintInterpolation::kHermite,
                                                 nullptr, FootprintBase::kEllipse);
  const auto circle = detail::footprint_contour({0, 0}, f.velocity_bearing, r, slope, FootprintInterpolation::kHermite,
                                                nullptr, FootprintBase::kCircle);
  ASSERT_TRUE(ellipse && circle);
  double worst_ellipse = 0, worst_circle = 0;
  for (int k = 3; k < 5; ++k) {
    const BearingSolve& s = f.solves[k];
    const double at = f.velocity_bearing + s.offset, rk = s.r_m / 1000;
    const double e = std::abs(ellipse->radius_at(at) - rk) / rk, c = std::abs(circle->radius_at(at) - rk) / rk;
    EXPECT_NEAR(s.check_error, c, 1e-12) << s.offset;
    worst_ellipse = std::max(worst_ellipse, e), worst_circle = std::max(worst_circle, c);
  }
  EXPECT_GT(worst_ellipse, 0.1);
  EXPECT_LT(worst_circle, o.tolerance);
  for (const BearingSolve& s : f.solves) EXPECT_NEAR(f.contour->radius_at(f.velocity_bearing + s.offset), s.r_m / 1000, 1e-9);
  // Forced, the ellipse keeps its own first checks' errors from the same first solves, and the
  // first checks' 5 solves do not do about it (it takes 15).
  o.base = FootprintBase::kEllipse;
  o.max_bearings = 5;
  const Footprint e = solve_footprint(p, {0, 0}, v, o);
  EXPECT_EQ(e.base, FootprintBase::kEllipse);
  ASSERT_EQ(e.solves.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(e.solves[k].r_m, f.solves[k].r_m) << k;
  EXPECT_NEAR(std::max(e.solves[3].check_error, e.solves[4].check_error), worst_ellipse, 1e-12);
  EXPECT_EQ(e.status, FootprintStatus::kToleranceNotMet) << e.reason;
}

// A bearing that cannot land while another of the same batch lands means the footprint misses
// that ray (kGroundPointOutside), whatever the batch's order. A random vehicle 1.6 km up, 27 m/s
// toward 100.6 deg and 17 m/s down, its pitch limits 66.9-101.2 deg (it brakes at 11 deg facing
// its velocity, 23 deg facing away): it cannot land facing ahead, but facing behind it lands
// 0.88 km ahead of its ground point. The batch's first solve (ahead) made it kCannotLand.
// A check from a neighbour moved in time (FootprintOptions::warp_below): the default vehicle at
// 30 m/s, the check at 112.5 deg between 90 and 135 deg. Started on 90 deg's refined mesh with its
// multipliers as they are, the solve keeps 90 deg's first burn (6 s) and ends 3.5e-4 short; moved
// onto the burn the two neighbours interpolate to (13 s), it reaches the footprint's own start
// (135 deg's trajectory on the first mesh) to within the bearings' spread, in a fraction of its
// iterations, and lands (docs/moving-lander.md, "Checks from a warped neighbour").
TEST(Footprint, ACheckFromANeighbourMovedOntoTheInterpolatedBurnReachesTheFirstMeshStart) {
  VehicleParams p;
  const Eigen::Vector3d v(30, 0, 0);
  const ReachOptions o = generous();
  const ReachResult a = solve_bearing_reach(p, 90 * units::kDeg, v, o);
  const ReachResult b = solve_bearing_reach(p, 135 * units::kDeg, v, o);
  ASSERT_EQ(a.status, ReachStatus::kConverged);
  ASSERT_EQ(b.status, ReachStatus::kConverged);
  const std::optional<ReachResult> w = detail::warped_start(p, a, b, 0.5);
  ASSERT_TRUE(w.has_value());
  // The source is 90 deg (the smaller mesh), its burn moved to the two's middle, in seconds.
  EXPECT_EQ(w->trajectory.intervals(), std::min(a.trajectory.intervals(), b.trajectory.intervals()));
  const auto sa = burn_shape(a.trajectory, 0, p.td_min, p.td_max), sb = burn_shape(b.trajectory, 0, p.td_min, p.td_max),
             sw = burn_shape(w->trajectory, 0, p.td_min, p.td_max);
  ASSERT_TRUE(sa && sb && sw);
  const double tf = 0.5 * (a.trajectory.final_time() + b.trajectory.final_time());
  EXPECT_NEAR(w->trajectory.final_time(), tf, 1e-9);
  EXPECT_NEAR(sw->on * tf, 0.5 * (sa->on * a.trajectory.final_time() + sb->on * b.trajectory.final_time()), 0.05);
  EXPECT_NEAR(sw->off * tf, 0.5 * (sa->off * a.trajectory.final_time() + sb->off * b.trajectory.final_time()), 0.05);
  EXPECT_GT(sw->on * tf - sa->on * a.trajectory.final_time(), 5.0);  // moved by seconds
  const double at = 112.5 * units::kDeg;
  const ReachResult warped = solve_bearing_reach(p, at, v, o, &*w, true);
  const ReachResult unwarped = solve_bearing_reach(p, at, v, o, &a, true);
  const ReachResult first_mesh = solve_bearing_reach(p, at, v, o, &b, false);
  ASSERT_EQ(warped.status, ReachStatus::kConverged) << warped.reason;
  ASSERT_EQ(first_mesh.status, ReachStatus::kConverged) << first_mesh.reason;
  expect_lands(warped);
  EXPECT_NEAR(warped.x_max / first_mesh.x_max, 1.0, 5e-5);
  EXPECT_LT(unwarped.x_max / first_mesh.x_max, 1.0 - 2e-4);
  EXPECT_LT(warped.iterations, first_mesh.iterations / 2);
  // No multipliers, or nothing that burns: no warped start.
  ReachResult primal = a;
  primal.duals = {};
  ReachResult other = b;
  other.duals = {};
  EXPECT_FALSE(detail::warped_start(p, primal, other, 0.5).has_value());
  FootprintOptions bad;
  bad.warp_below = -1e-3;
  EXPECT_THROW(solve_footprint(p, {0, 0}, v, bad), InvalidParameter);
  bad.warp_below = NAN;
  EXPECT_THROW(solve_footprint(p, {0, 0}, v, bad), InvalidParameter);
  bad.warp_below = 1e-3;
  bad.warp_knots = -0.1;
  EXPECT_THROW(solve_footprint(p, {0, 0}, v, bad), InvalidParameter);
  bad.warp_knots = INFINITY;
  EXPECT_THROW(solve_footprint(p, {0, 0}, v, bad), InvalidParameter);
}

// In the footprint: the default vehicle at 30 m/s to 3e-4. Its first checks (45 and 135 deg)
// miss by 4e-4 and 6e-4, within warp_below: the four checks that halve their intervals start
// warped, the first checks and the initial bearings do not, and the footprint is solved.
TEST(Footprint, ChecksHalvingAnIntervalWhoseCheckMissedByLittleStartWarped) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.tolerance = 3e-4;
  o.threads = 2;
  const Footprint f = solve_footprint(p, {0, 0}, Eigen::Vector3d(30, 0, 0), o);
  ASSERT_EQ(f.status, FootprintStatus::kSolved) << f.reason;
  ASSERT_EQ(f.solves.size(), 9u);
  int warped = 0;
  for (const BearingSolve& s : f.solves) {
    const double deg = s.offset / units::kDeg;
    const bool second_level = std::abs(std::remainder(deg - 22.5, 45.0)) < 1e-9;
    EXPECT_EQ(s.warped, second_level) << deg;
    EXPECT_EQ(s.status, ReachStatus::kConverged) << deg;
    warped += s.warped;
  }
  EXPECT_EQ(warped, 4);
}

TEST(Footprint, ALandingInTheSameBatchMakesANoLandingRayGroundPointOutside) {
  VehicleParams p;
  p.m0 = 988.988, p.m_min = 817.363, p.h0 = 1587.1, p.td_min = 0, p.td_max = 7509.604, p.tatt_max = 57.036;
  p.izz = 137.044, p.arm = 1.222, p.theta_min = 66.86 * units::kDeg, p.theta_max = 101.19 * units::kDeg;
  p.q_max = 28.04 * units::kDeg, p.isp = 312.29, p.g0 = p.g;
  FootprintOptions o;
  o.reach = generous();
  o.reach.solve.mesh.tolerance = 1e-4;
  o.threads = 2;
  const Footprint f = solve_footprint(p, {0, 0}, Eigen::Vector3d(-4.978, 26.613, -17.047), o);
  EXPECT_EQ(f.status, FootprintStatus::kGroundPointOutside) << f.reason;
  ASSERT_EQ(f.solves.size(), 3u);
  EXPECT_EQ(f.solves[0].status, ReachStatus::kCannotLand);
  EXPECT_TRUE(has_solution(f.solves[2].status));
  EXPECT_NEAR(f.solves[2].r_m, -878, 5);
  EXPECT_NE(f.reason.find("no soft landing on the ray at bearing 100.59 deg"), std::string::npos) << f.reason;
  EXPECT_NE(f.reason.find("while bearing 280.59 deg lands (-0.8"), std::string::npos) << f.reason;
  EXPECT_FALSE(f.contour.has_value());
}

// The spline footprint is solved on two threads: the bearings are solved in batches whose solves
// depend only on earlier batches, so on two threads every solve is the one on one thread, bit for
// bit. A solve left running alone at the end of a batch takes the KKT solver's second thread from
// then on (the behind bearing outlasts the others), which changes no bit either.
TEST(Footprint, HermiteAndSplineContoursThroughTheSameBearings) {
  VehicleParams p;
  p.h0 = 5000;  // a short descent: a faster footprint
  FootprintOptions o;
  o.reach = generous();
  o.reach.solve.mesh.tolerance = 1e-3;  // a coarse r: the contours are what is compared
  o.initial_bearings = 3, o.tolerance = 1.0, o.max_bearings = 5;  // the first two checks, then stop
  std::atomic<int> rounds{0};
  std::atomic<long> threaded{0};  // KKT factorisations on two threads
  o.reach.solve.on_iteration = [&](const MeshIteration& m) {
    ++rounds;
    threaded += m.threaded_factorizations;
  };
  const Eigen::Vector3d v(15, 0, 0);
  const Footprint h = solve_footprint(p, {0, 0}, v, o);
  const int rounds_one = rounds.exchange(0);
  EXPECT_EQ(threaded.load(), 0);
  o.interpolation = FootprintInterpolation::kSpline;
  o.threads = 2;
  o.reach.solve.ipopt.kkt_threads = 2;
  const Footprint s = [&] {
    const test_support::PinKktCores cores(2);  // the lone solve's second chain, on any machine
    return solve_footprint(p, {0, 0}, v, o);
  }();
  EXPECT_GT(threaded.load(), 0);
  EXPECT_EQ(rounds.load(), rounds_one);
  ASSERT_EQ(h.status, FootprintStatus::kSolved) << h.reason;
  ASSERT_EQ(s.status, FootprintStatus::kSolved) << s.reason;
  EXPECT_EQ(h.interpolation, FootprintInterpolation::kHermite);
  EXPECT_EQ(s.interpolation, FootprintInterpolation::kSpline);
  ASSERT_EQ(h.solves.size(), 5u);
  ASSERT_EQ(s.solves.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    // The same solves: the checks come after them, and the threads change no bit.
    EXPECT_EQ(h.solves[k].offset, s.solves[k].offset) << k;
    EXPECT_EQ(h.solves[k].r_m, s.solves[k].r_m) << k;
    EXPECT_EQ(h.solves[k].slope_m_per_rad, s.solves[k].slope_m_per_rad) << k;
    EXPECT_EQ(h.solves[k].iterations, s.solves[k].iterations) << k;
    const double d = h.solves[k].offset, eps = 1e-6;
    EXPECT_NEAR(h.contour->radius_at(d), h.solves[k].r_m / 1000, 1e-9);
    EXPECT_NEAR(s.contour->radius_at(d), s.solves[k].r_m / 1000, 1e-9);
    const double slope = (h.contour->radius_at(d + eps) - h.contour->radius_at(d - eps)) / (2 * eps);
    EXPECT_NEAR(slope, h.solves[k].slope_m_per_rad / 1000, 1e-6) << k;
  }
  for (std::size_t k = 3; k < 5; ++k) {  // the checks, against different contours
    EXPECT_TRUE(std::isfinite(h.solves[k].check_error));
    EXPECT_NE(h.solves[k].check_error, s.solves[k].check_error) << k;
  }
}

// A footprint far thinner along its velocity than across its centre: a lander at 150 m/s lands
// only 0.39 km ahead of and behind the middle of its landings on its velocity's line, and 2.58 km
// across it (the solves above and below, 23 December). The Hermite curve about the ellipse through
// those three bearings dips below r = 0 between them: no contour, so the footprint checks its
// intervals against r = 0 and splits them all, instead of ending in an exception ("internal
// error" at the CLI, until then). Five bearings of the same footprint do give one.
TEST(Footprint, NoContourThroughBearingsWhoseCurveReachesZero) {
  const double psi = 0.3;
  std::map<double, double> r{{0.0, 390.368}, {units::kPi / 2, 2579.65}, {units::kPi, 390.368}};
  std::map<double, double> slope{{0.0, 0.0}, {units::kPi / 2, -5785.74}, {units::kPi, 0.0}};
  EXPECT_THROW(Contour::hermite({0, 0}, {psi, psi + units::kPi / 2, psi + units::kPi, psi + 3 * units::kPi / 2},
                                {0.390368, 2.57965, 0.390368, 2.57965}, {0.0, -5.78574, 0.0, 5.78574},
                                Ellipse{psi, 0.0, 0.390368, 2.57965}),
               InvalidParameter);
  EXPECT_FALSE(detail::footprint_contour({0, 0}, psi, r, slope, FootprintInterpolation::kHermite).has_value());
  r[units::kPi / 4] = 537.118, slope[units::kPi / 4] = 508.882;
  r[3 * units::kPi / 4] = 540.514, slope[3 * units::kPi / 4] = -500.051;
  FootprintInterpolation used = FootprintInterpolation::kSpline;
  const std::optional<Contour> c =
      detail::footprint_contour({1, 2}, psi, r, slope, FootprintInterpolation::kHermite, &used);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(used, FootprintInterpolation::kHermite);
  for (const auto& [d, rm] : r) {
    EXPECT_NEAR(c->radius_at(psi + d), rm / 1000, 1e-12) << d;
    EXPECT_NEAR(c->radius_at(psi - d), rm / 1000, 1e-12) << d;  // mirrored about the velocity
  }
  EXPECT_GT(c->min_radius(), 0.0);
}

// Too fast to turn back (80 m/s): the farthest landing behind is behind the ground point. A
// coarse mesh tolerance is enough to see the sign.
TEST(Footprint, AFastLanderLeavesItsGroundPointOutside) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.initial_bearings = 3;
  o.reach.solve.mesh.tolerance = 1e-3;
  o.recentre = false;  // the outcome itself (recentring: below)
  const Footprint f = solve_footprint(p, {0, 0}, Eigen::Vector3d(80, 0, 0), o);
  EXPECT_EQ(f.status, FootprintStatus::kGroundPointOutside);
  EXPECT_FALSE(f.contour.has_value());
  EXPECT_FALSE(f.recentred);
  EXPECT_NE(f.reason.find("outside the footprint"), std::string::npos);
  EXPECT_THROW(solve_footprint(p, {0, 0}, Eigen::Vector3d(NAN, 0, 0)), InvalidParameter);
  o.initial_bearings = 2;
  EXPECT_THROW(solve_footprint(p, {0, 0}, Eigen::Vector3d(1, 0, 0), o), InvalidParameter);
  o.initial_bearings = 3;
  for (double settle : {-0.1, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    o.bearing_switch_settle = settle;
    EXPECT_THROW(solve_footprint(p, {0, 0}, Eigen::Vector3d(1, 0, 0), o), InvalidParameter) << settle;
  }
  o.bearing_switch_settle = 0.1;
  for (double resolution : {-1.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    o.bearing_switch_resolution = resolution;
    EXPECT_THROW(solve_footprint(p, {0, 0}, Eigen::Vector3d(1, 0, 0), o), InvalidParameter) << resolution;
  }
}

// The bearing solves resolve control switches to the footprint's tolerance
// (FootprintOptions::bearing_switch_resolution: MeshOptions::min_interval 2 tolerance, no finer than
// the reach's, no coarser than half the first mesh's interval), not to the reach's 5e-5 of the
// horizon. At 30 m/s and a tolerance of 1e-3 every solve (the planar ones ahead and behind, the 3-D
// one across) takes fewer Ipopt iterations, converged and landing, with r within a tenth of the
// tolerance of the finely resolved one (a switch resolved more coarsely is a less optimal control on
// as exact a trajectory: r a little lower). Their meshes are smaller by the switch clusters.
TEST(Footprint, TheBearingsResolveSwitchesToTheTolerance) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.tolerance = 1e-3;
  o.max_bearings = 3;  // ahead, across and behind, no checks (kToleranceNotMet): the test's time
  o.threads = 2;
  EXPECT_EQ(detail::bearing_options(o).solve.mesh.min_interval, 2e-3);
  FootprintOptions loose = o;
  loose.tolerance = 0.5;  // capped at half the first mesh's interval
  EXPECT_EQ(detail::bearing_options(loose).solve.mesh.min_interval, 0.5 / o.reach.solve.mesh.initial_intervals);
  FootprintOptions coarse_reach = o;
  coarse_reach.reach.solve.mesh.min_interval = 0.01;  // the reach's own where coarser
  EXPECT_EQ(detail::bearing_options(coarse_reach).solve.mesh.min_interval, 0.01);
  const Eigen::Vector3d v(30, 0, 0);
  const Footprint resolved = solve_footprint(p, {0, 0}, v, o);
  o.bearing_switch_resolution = 0;  // the reach's own min_interval
  EXPECT_EQ(detail::bearing_options(o).solve.mesh.min_interval, o.reach.solve.mesh.min_interval);
  const Footprint fine = solve_footprint(p, {0, 0}, v, o);
  ASSERT_EQ(resolved.solves.size(), 3u);
  ASSERT_EQ(fine.solves.size(), 3u);
  int intervals = 0, fine_intervals = 0;
  for (double offset : {0.0, units::kPi / 2, units::kPi}) {
    const ReachResult& a = resolved.results.at(offset);
    const ReachResult& b = fine.results.at(offset);
    ASSERT_EQ(a.status, ReachStatus::kConverged) << offset << ": " << a.reason;
    ASSERT_EQ(b.status, ReachStatus::kConverged) << offset << ": " << b.reason;
    expect_lands(a);
    EXPECT_LT(a.iterations, b.iterations) << offset;
    intervals += a.trajectory.intervals(), fine_intervals += b.trajectory.intervals();
    EXPECT_NEAR(a.x_max, b.x_max, 0.1 * o.tolerance * b.x_max) << offset;  // measured: 2e-5 to 5e-5 of r lower
  }
  // Measured: 952 intervals against 1 550 (ahead 284 against 599, behind 342 against 629: the
  // planar solves' switch clusters; across 326 against 322), 597 Ipopt iterations against 753.
  EXPECT_LT(intervals, 0.75 * fine_intervals);
}

// The bearing solves stop sharpening switches at a fraction of the footprint's tolerance
// (FootprintOptions::bearing_switch_settle), not at the reach's 1e-6 of r: a slow lander's bearing
// across its velocity (3 m/s, the default tolerance: settled at 1e-5 of r), whose refinement
// otherwise creeps on, ends in fewer iterations, still converged, at an r within that fraction of
// the tolerance. The planar solves ahead and behind are on the same path either way.
TEST(Footprint, TheBearingsSettleAtAFractionOfTheTolerance) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.max_bearings = 3;  // ahead, across and behind, no checks (kToleranceNotMet): the test's time
  o.threads = 2;
  const Eigen::Vector3d v(3, 0, 0);
  const Footprint settled = solve_footprint(p, {0, 0}, v, o);
  o.bearing_switch_settle = 0;  // the reach's own rule
  const Footprint strict = solve_footprint(p, {0, 0}, v, o);
  ASSERT_EQ(settled.solves.size(), 3u);
  ASSERT_EQ(strict.solves.size(), 3u);
  const ReachResult& a = settled.results.at(units::kPi / 2);
  const ReachResult& b = strict.results.at(units::kPi / 2);
  EXPECT_EQ(a.status, ReachStatus::kConverged) << a.reason;
  EXPECT_EQ(b.status, ReachStatus::kConverged) << b.reason;
  EXPECT_LE(a.history.size(), b.history.size());
  EXPECT_LT(a.iterations, b.iterations);
  EXPECT_NEAR(a.x_max, b.x_max, 0.1 * o.tolerance * b.x_max);
  EXPECT_EQ(settled.solves.front().iterations, strict.solves.front().iterations);
  EXPECT_EQ(settled.solves.back().iterations, strict.solves.back().iterations);
}

// The same lander with recentring (the default): the footprint about the middle of its landings on
// the velocity's line, which is then inside it. Its extents ahead and behind that point are equal
// (it is the middle), every solve lands beyond it, and the divert to a site across the velocity,
// solved from the ground point along the ray from the centre, lands at the site.
TEST(Footprint, AboutAnotherCentreWhenTheGroundPointIsOutside) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.reach.solve.mesh.tolerance = 1e-3;
  o.max_bearings = 3;  // the first three about the centre, no checks (kToleranceNotMet): the test's time
  const Vec2 ground{2.0, -1.0};
  const Eigen::Vector3d v(80, 0, 0);
  const Footprint f = solve_footprint(p, ground, v, o);
  ASSERT_TRUE(has_contour(f.status)) << to_string(f.status) << ": " << f.reason;
  EXPECT_TRUE(f.recentred);
  EXPECT_NE(f.reason.find("the ground point lies outside the footprint"), std::string::npos) << f.reason;
  EXPECT_NEAR(f.center_km.y, ground.y, 1e-12);  // on the velocity's line, ahead
  EXPECT_GT(f.center_km.x, ground.x + 1.0);
  EXPECT_EQ(f.center_offset_m.y, 0.0);  // the exact origin of the sweep, in metres from the ground point
  EXPECT_NEAR(f.center_offset_m.x, (f.center_km.x - ground.x) * 1000, 1e-9);
  ASSERT_TRUE(f.contour);
  EXPECT_EQ(f.contour->center().x, f.center_km.x);
  EXPECT_NEAR(f.ahead_km, f.behind_km, 1e-9 * f.ahead_km);
  for (const BearingSolve& s : f.solves) EXPECT_GT(s.r_m, 0.0) << s.offset;
  // Ahead and behind about the centre are the first sweep's planar solves on the axis, lifted
  // (no solve); the same bits as solving them about the centre.
  ASSERT_EQ(f.solves.size(), 3u);
  for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
    EXPECT_TRUE(f.solves[k].reused) << k;
    EXPECT_EQ(f.solves[k].iterations, 0) << k;
  }
  EXPECT_FALSE(f.solves[1].reused);
  EXPECT_GT(f.solves[1].iterations, 0);
  // Counted: the first sweep's three solves (its behind one too, though the sweep ended at the
  // bearing across) and the one across about the centre; the first sweep's iterations on top of it.
  EXPECT_EQ(f.bearing_solves, 4);
  EXPECT_NE(f.reason.find("after 3 bearing solves"), std::string::npos) << f.reason;
  EXPECT_GT(f.iterations, f.solves[1].iterations + f.results.at(0.0).iterations + f.results.at(units::kPi).iterations);
  const Eigen::Vector2d origin(f.center_offset_m.x, f.center_offset_m.y);
  const ReachResult ahead = solve_bearing_reach(p, 0.0, v, detail::bearing_options(o), nullptr, false, origin);
  EXPECT_EQ(f.solves[0].r_m, ahead.x_max);
  EXPECT_EQ(f.results.at(0.0).trajectory.node_states(), ahead.trajectory.node_states());
  const double bearing = units::kPi / 2;  // across, about the centre
  const double r_km = f.contour->radius_at(bearing);
  const Vec2 site{f.center_km.x, f.center_km.y + r_km};
  const Divert d = solve_divert(p, ground, v, f, bearing, site, o.reach);
  ASSERT_EQ(d.reach.status, ReachStatus::kConverged) << d.reach.reason;
  expect_lands(d.reach);
  EXPECT_LT(d.miss_km, 1e-3 * r_km);  // a solved bearing: the contour passes through its r
  EXPECT_LT(distance(d.ground_track_km.front(), ground), 1e-9);  // it starts above the ground point
  // A footprint whose centre in metres and on the map disagree is refused, before any solve.
  Footprint moved = f;
  moved.center_km.x += 0.01;  // 10 m
  EXPECT_THROW(solve_divert(p, ground, v, moved, bearing, site, o.reach), InvalidParameter);
  moved = f;
  moved.recentred = false;  // a centre off the ground point, but not said to be
  EXPECT_THROW(solve_divert(p, ground, v, moved, bearing, site, o.reach), InvalidParameter);
}

// A check that misses the tolerance where the solved bearings are already min_spacing apart is
// not split again: the footprint ends kToleranceNotMet, names the bearing, and keeps its contour.
// (An unreachable tolerance and a spacing just above the first checks' make that happen at once.)
// The footprint on two threads: HermiteAndSplineContoursThroughTheSameBearings.
TEST(Footprint, AMissAtTheMinimumSpacingEndsTheSweepThere) {
  VehicleParams p;
  FootprintOptions o;
  o.reach = generous();
  o.reach.solve.mesh.tolerance = 1e-3;
  o.initial_bearings = 3, o.tolerance = 1e-12, o.min_spacing = 0.8;  // the first checks' halves: pi / 4 < 0.8
  std::atomic<int> rounds{0};
  std::atomic<long> threaded{0};  // KKT factorisations on two threads
  o.reach.solve.on_iteration = [&](const MeshIteration& h) {
    ++rounds;
    threaded += h.threaded_factorizations;
  };
  const Footprint f = solve_footprint(p, {0, 0}, Eigen::Vector3d(30, 0, 0), o);
  const int rounds_one = rounds.exchange(0);
  EXPECT_EQ(threaded.load(), 0);
  EXPECT_GT(rounds_one, 5);
  ASSERT_EQ(f.status, FootprintStatus::kToleranceNotMet) << f.reason;
  EXPECT_EQ(f.solves.size(), 5u);  // 3 bearings and the 2 checks, no more
  EXPECT_NE(f.reason.find("the check at bearing(s) 45.00, 135.00 deg misses"), std::string::npos) << f.reason;
  EXPECT_NE(f.reason.find("not smooth"), std::string::npos) << f.reason;
  EXPECT_GT(f.max_interpolation_error, o.tolerance);
  ASSERT_TRUE(f.contour.has_value());
  for (const BearingSolve& s : f.solves) EXPECT_NEAR(f.contour->radius_at(s.offset), s.r_m / 1000, 1e-9);

  o.min_spacing = 0;
  EXPECT_THROW(solve_footprint(p, {0, 0}, Eigen::Vector3d(30, 0, 0), o), InvalidParameter);
}

// The reach options' time limit bounds the whole footprint, not each bearing, and ends it with
// its own status. Every solve of the batch it ended in is listed, with no r, slope or check.
TEST(Footprint, TheTimeLimitIsTheWholeFootprints) {
  VehicleParams p;
  FootprintOptions o;
  o.reach.solve.time_limit = 0.5;
  for (unsigned threads : {1u, 2u}) {
    o.threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const Footprint f = solve_footprint(p, {0, 0}, Eigen::Vector3d(30, 0, 0), o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(f.status, FootprintStatus::kTimeLimit) << f.reason;
    EXPECT_STREQ(to_string(f.status), "time_limit");
    EXPECT_NE(f.reason.find("time"), std::string::npos) << f.reason;
    EXPECT_FALSE(f.contour.has_value());
    EXPECT_LT(s, 30.0);  // a bound with room for sanitizer builds; unbounded it takes minutes
    // The first batch (ahead, across, behind) ran to the end of the time, every one of them.
    ASSERT_EQ(f.solves.size(), 3u) << threads;
    EXPECT_EQ(f.bearing_solves, 3);
    int iterations = 0, timed_out = 0;
    for (const BearingSolve& b : f.solves) {
      iterations += b.iterations;
      if (b.status == ReachStatus::kTimeLimit) {
        ++timed_out;
        EXPECT_TRUE(std::isnan(b.slope_m_per_rad));
        EXPECT_TRUE(std::isnan(b.check_error));
      }
    }
    EXPECT_GE(timed_out, 1);
    EXPECT_EQ(iterations, f.iterations);
  }
}

