// The reach's sensitivity to its initial state (HermiteSimpson::initial_state_sensitivity,
// ReachResult::initial_sensitivity) and the footprint's derivative along the bearing
// (bearing_derivative), each against central finite differences of converged solves on one
// fixed mesh, where the envelope theorem makes them exact up to Ipopt's tolerance; and the
// hand-derived d x_max / d x0 = 1 (the downrange is x0 plus the integral of vx).
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/units.hpp"

using namespace lunarsite;

namespace {
// One fixed uniform mesh, tight tolerances: the optimal value of one NLP as its data move.
ReachOptions fixed_mesh(int intervals) {
  ReachOptions o;
  o.solve.time_limit = 1e4;
  o.solve.ipopt.max_wall_time = 1e4;
  o.solve.ipopt.tol = 1e-11;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = intervals;
  o.solve.mesh.tolerance = 1.0;  // "converged" on the one mesh
  o.simulate = false;
  return o;
}

double planar_x_max(const VehicleParams& p, const PlanarStart& s, const ReachOptions& o) {
  const ReachResult r = solve_reach(p, s, o);
  EXPECT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  return r.x_max;
}
}  // namespace

TEST(Sensitivity, PlanarReachAgainstFiniteDifferencesOfItsStart) {
  const VehicleParams p;
  const ReachOptions o = fixed_mesh(40);
  PlanarStart s0;
  s0.vx = 10.0, s0.vh = -5.0, s0.theta = 1.5, s0.q = 0.01;
  const ReachResult r = solve_reach(p, s0, o);
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  const Eigen::VectorXd& S = r.initial_sensitivity;
  ASSERT_EQ(S.size(), 7);
  EXPECT_NEAR(S[LanderModel::kX], 1.0, 1e-9);  // x(tf) = x0 + integral of vx
  struct Case {
    int state;
    double PlanarStart::*field;
    double step;
  };
  for (const Case& c : {Case{LanderModel::kVx, &PlanarStart::vx, 1e-3}, Case{LanderModel::kVh, &PlanarStart::vh, 1e-3},
                        Case{LanderModel::kTheta, &PlanarStart::theta, 1e-5}, Case{LanderModel::kQ, &PlanarStart::q, 1e-5}}) {
    PlanarStart a = s0, b = s0;
    a.*c.field += c.step, b.*c.field -= c.step;
    const double fd = (planar_x_max(p, a, o) - planar_x_max(p, b, o)) / (2 * c.step);
    EXPECT_NEAR(S[c.state], fd, 1e-6 * std::abs(fd) + 1e-6) << "state " << c.state << ": fd " << fd;
  }
  // h0 and m0 are the vehicle's: they also move the scales and tf's bounds, which leave the
  // optimum of the discrete problem on a normalised mesh where it is (none of those is active).
  for (const auto& [state, field, step] : {std::tuple{LanderModel::kH, &VehicleParams::h0, 0.1},
                                           std::tuple{LanderModel::kM, &VehicleParams::m0, 1e-3}}) {
    VehicleParams a = p, b = p;
    a.*field += step, b.*field -= step;
    const double fd = (planar_x_max(a, s0, o) - planar_x_max(b, s0, o)) / (2 * step);
    EXPECT_NEAR(S[state], fd, 1e-6 * std::abs(fd) + 1e-6) << "state " << state << ": fd " << fd;
  }
  EXPECT_TRUE(S.allFinite());
}

TEST(Sensitivity, BearingDerivativeAgainstFiniteDifferencesAcrossTheVelocity) {
  const VehicleParams p;
  ReachOptions o = fixed_mesh(60);
  o.planar_on_axis = false;
  const Eigen::Vector3d v(30.0, 0.0, 0.0);
  for (double deg : {50.0, 100.0, 150.0}) {
    const double phi = deg * units::kDeg, eps = 1e-4;
    const ReachResult r = solve_bearing_reach(p, phi, v, o);
    ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
    const double d = bearing_derivative(r, phi, v);
    const ReachResult a = solve_bearing_reach(p, phi + eps, v, o, &r);
    const ReachResult b = solve_bearing_reach(p, phi - eps, v, o, &r);
    ASSERT_EQ(a.status, ReachStatus::kConverged) << a.reason;
    ASSERT_EQ(b.status, ReachStatus::kConverged) << b.reason;
    const double fd = (a.x_max - b.x_max) / (2 * eps);
    EXPECT_NEAR(d, fd, 1e-6 * std::abs(fd)) << deg << " deg: r " << r.x_max << " m";
    EXPECT_NEAR(r.initial_sensitivity[Lander3dModel::kX], 1.0, 1e-9);
  }
}

// About another origin than the ground point (a recentred footprint, footprint.hpp), the start
// position rotates with the bearing too: its terms S_x y0' - S_y x0' (y0' and S_y nonzero off the
// velocity's line) against the same central differences.
TEST(Sensitivity, BearingDerivativeAboutAnotherOrigin) {
  const VehicleParams p;
  ReachOptions o = fixed_mesh(60);
  o.planar_on_axis = false;
  const Eigen::Vector3d v(30.0, 0.0, 0.0);
  const Eigen::Vector2d origin(3000.0, 1500.0);
  for (double deg : {50.0, 120.0}) {
    const double phi = deg * units::kDeg, eps = 1e-4;
    const ReachResult r = solve_bearing_reach(p, phi, v, o, nullptr, true, origin);
    ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
    const double d = bearing_derivative(r, phi, v, origin);
    const ReachResult a = solve_bearing_reach(p, phi + eps, v, o, &r, true, origin);
    const ReachResult b = solve_bearing_reach(p, phi - eps, v, o, &r, true, origin);
    ASSERT_EQ(a.status, ReachStatus::kConverged) << a.reason;
    ASSERT_EQ(b.status, ReachStatus::kConverged) << b.reason;
    const double fd = (a.x_max - b.x_max) / (2 * eps);
    EXPECT_NEAR(d, fd, 1e-6 * std::abs(fd)) << deg << " deg: r " << r.x_max << " m";
    // Without the position terms the derivative would be off by more than the tolerance.
    EXPECT_GT(std::abs(bearing_derivative(r, phi, v) - fd), 1e-3 * std::abs(fd)) << deg << " deg";
    EXPECT_NEAR(r.initial_sensitivity[Lander3dModel::kX], 1.0, 1e-9);
  }
}

// At rest, the paper's start: the reach per kilogram of start mass (m_min fixed: per kg of fuel)
// and per metre of altitude, against central differences on the same fixed mesh (62.8 m/kg and
// -0.35 m/m on 60 intervals).
TEST(Sensitivity, PlanarReachAtRestPerKilogramAndMetre) {
  const VehicleParams p;
  const ReachOptions o = fixed_mesh(60);
  const ReachResult r = solve_reach(p, o);
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  for (const auto& [state, field, step] : {std::tuple{LanderModel::kH, &VehicleParams::h0, 1.0},
                                           std::tuple{LanderModel::kM, &VehicleParams::m0, 0.01}}) {
    VehicleParams a = p, b = p;
    a.*field += step, b.*field -= step;
    const double fd = (planar_x_max(a, PlanarStart{}, o) - planar_x_max(b, PlanarStart{}, o)) / (2 * step);
    EXPECT_NEAR(r.initial_sensitivity[state], fd, 1e-6 * std::abs(fd)) << "state " << state;  // measured 1e-9, 8e-9
  }
  // The mass cap m <= m0 is nowhere active here: the parameter's derivative is the start's (to the
  // barrier's leftover, 3e-7 m/kg).
  EXPECT_NEAR(r.m0_sensitivity, r.initial_sensitivity[LanderModel::kM], 1e-6 * std::abs(r.m0_sensitivity));
}

// The paper's setting (signed attitude fuel): the optimiser gains mass with negative attitude
// thrust and runs into the cap m <= m0, so m0's derivative is mostly the cap's multipliers, not the
// start mass's (64 m/kg against 0.5 on the refined mesh). Against central differences in m0.
TEST(Sensitivity, TheMassCapMovesWithM0) {
  const VehicleParams p = VehicleParams::paper_reproduction();
  const ReachOptions o = fixed_mesh(60);
  const ReachResult r = solve_reach(p, o);
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  VehicleParams a = p, b = p;
  a.m0 += 0.01, b.m0 -= 0.01;
  const double fd = (planar_x_max(a, PlanarStart{}, o) - planar_x_max(b, PlanarStart{}, o)) / 0.02;
  EXPECT_NEAR(r.m0_sensitivity, fd, 1e-6 * std::abs(fd)) << "start mass alone: " << r.initial_sensitivity[LanderModel::kM];
  EXPECT_GT(std::abs(r.m0_sensitivity - r.initial_sensitivity[LanderModel::kM]), 0.1 * std::abs(fd));
}
