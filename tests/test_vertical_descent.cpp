// The vertical descent (vertical_descent.hpp): its closed form against the planar model's own
// forward simulation of the same controls, against the impulsive limit derived by hand, and its
// edge cases; and the reach's use of it to check Ipopt's infeasibility verdicts.
#include <gtest/gtest.h>

#include <cmath>

#include "lunarsite/dynamics.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/simulate.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/vertical_descent.hpp"
#include "reach_common.hpp"

using namespace lunarsite;

namespace {
// The descent's controls as a planar trajectory: td_min until the switch, td_max after it, no
// attitude thrust; simulated by the planar model from an upright start (simulate.hpp, adaptive
// Dormand-Prince, independent of the closed form).
Simulation simulate_descent(const VehicleParams& p, double v_up, const VerticalDescent& vd) {
  const LanderModel model(p);
  const int nu = model.nu();
  const std::vector<double> t{0.0, vd.switch_time, vd.touchdown_time};
  Eigen::MatrixXd Ua = Eigen::MatrixXd::Zero(nu, 2), Ub = Ua;
  Ua(0, 0) = Ub(0, 0) = p.td_min;
  Ua(0, 1) = Ub(0, 1) = p.td_max;
  const Eigen::MatrixXd X = Eigen::MatrixXd::Zero(7, 3), Xm = Eigen::MatrixXd::Zero(7, 2);  // unused by simulate
  const CollocatedTrajectory controls(model, t, X, Ua, Ub, Xm);
  Eigen::VectorXd x0(7);
  x0 << 0.0, p.h0, 0.0, v_up, p.m0, units::kPi / 2, 0.0;
  return simulate(model, x0, controls);
}
}  // namespace

TEST(VerticalDescent, StopsAtTheGroundInTheModelsOwnSimulation) {
  struct Case {
    const char* name;
    VehicleParams p;
    double v_up;
  };
  std::vector<Case> cases;
  cases.push_back({"default", VehicleParams{}, 0.0});
  cases.push_back({"descending 25 m/s", VehicleParams{}, -25.0});
  cases.push_back({"climbing 8 m/s", VehicleParams{}, 8.0});
  VehicleParams least;
  least.td_min = 150.0;  // a coast at 150 N, not a free fall
  cases.push_back({"td_min 150 N", least, -5.0});
  VehicleParams weak;
  weak.td_max = 700.0, weak.isp = 300.0, weak.h0 = 8000.0;  // thrust to weight 1.08 at the start
  cases.push_back({"weak engine", weak, 0.0});
  for (const Case& c : cases) {
    const VerticalDescent vd = vertical_descent(c.p, c.v_up);
    ASSERT_TRUE(vd.stops) << c.name << ": " << vd.reason;
    EXPECT_GT(vd.touchdown_time, vd.switch_time) << c.name;
    ASSERT_GT(vd.switch_time, 1.0) << c.name;  // room for the shifted switches below
    const Simulation sim = simulate_descent(c.p, c.v_up, vd);
    ASSERT_TRUE(sim.completed) << c.name;
    const Eigen::VectorXd xf = sim.final_state();
    EXPECT_NEAR(xf[LanderModel::kH], 0.0, 1e-3) << c.name;
    EXPECT_NEAR(xf[LanderModel::kVh], 0.0, 1e-4) << c.name;
    EXPECT_NEAR(xf[LanderModel::kM], c.p.m0 - vd.fuel_used, 1e-6) << c.name;
    EXPECT_NEAR(vd.fuel_margin, c.p.m0 - vd.fuel_used - c.p.m_min, 1e-12) << c.name;
    EXPECT_EQ(vd.lands, vd.fuel_margin >= 0) << c.name;
    EXPECT_NEAR(xf[LanderModel::kVx], 0.0, 1e-9) << c.name;  // upright throughout
    EXPECT_EQ(xf[LanderModel::kTheta], units::kPi / 2) << c.name;
    // The switch is the latest that stops above the ground: one second earlier the fall stops
    // in the air, one second later it does not stop before the ground.
    for (double shift : {-1.0, 1.0}) {
      VerticalDescent moved = vd;
      moved.switch_time += shift;
      const Simulation s2 = simulate_descent(c.p, c.v_up, moved);
      const Eigen::VectorXd x2 = s2.final_state();
      if (shift < 0) EXPECT_GT(x2[LanderModel::kVh], 0.0) << c.name << ": stopped in the air, climbing by touchdown";
      else EXPECT_LT(x2[LanderModel::kH], 0.0) << c.name << ": below the ground by touchdown";
    }
  }
}

// With an engine so strong that the burn is instantaneous, the descent is a free fall to the
// ground and an impulse there: delta-v = sqrt(v0^2 + 2 g h0), fuel m0 (1 - exp(-dv / c)).
TEST(VerticalDescent, StrongEngineTendsToTheImpulsiveLanding) {
  VehicleParams p;
  p.td_max = 1e8;
  for (double v_up : {0.0, -30.0, 10.0}) {
    const VerticalDescent vd = vertical_descent(p, v_up);
    ASSERT_TRUE(vd.stops) << vd.reason;
    const double dv = std::sqrt(v_up * v_up + 2 * p.g * p.h0), c = p.isp * p.g0;
    EXPECT_NEAR(vd.fuel_used, p.m0 * (1 - std::exp(-dv / c)), 1e-2) << "v_up " << v_up;
    EXPECT_NEAR(vd.touchdown_time, (v_up + std::sqrt(v_up * v_up + 2 * p.g * p.h0)) / p.g, 1e-2) << "v_up " << v_up;
  }
}

TEST(VerticalDescent, EnginesThatCannotStopOrCannotDescendAreSaidSo) {
  VehicleParams weak;
  weak.td_max = 0.5 * weak.m_min * weak.g;  // below the weight even at the dry mass
  const VerticalDescent a = vertical_descent(weak, 0.0);
  EXPECT_FALSE(a.stops);
  EXPECT_FALSE(a.lands);
  EXPECT_NE(a.reason.find("does not stop"), std::string::npos) << a.reason;
  VehicleParams aloft;
  aloft.td_min = 1.2 * aloft.m0 * aloft.g;  // the least thrust already lifts it
  aloft.td_max = 2 * aloft.td_min;
  const VerticalDescent b = vertical_descent(aloft, 0.0);
  EXPECT_FALSE(b.stops);
  EXPECT_NE(b.reason.find("does not come down"), std::string::npos) << b.reason;
  EXPECT_THROW(vertical_descent(VehicleParams{}, NAN), InvalidParameter);
  VehicleParams bad;
  bad.m_min = bad.m0 + 1;
  EXPECT_THROW(vertical_descent(bad, 0.0), InvalidParameter);
}

// The reach's check of Ipopt's infeasibility verdict: a landable vehicle's kCannotLand becomes a
// solver failure that says a vertical descent lands; an unlandable one keeps kCannotLand with the
// shortfall; a start with horizontal velocity is left alone.
TEST(VerticalDescent, ChecksIpoptsInfeasibilityVerdict) {
  const VehicleParams p;
  const LanderModel model(p);
  const OcpSpec spec = reach_ocp_spec(model);
  ReachResult r;
  r.status = ReachStatus::kCannotLand;
  r.reason = "cannot land softly: Ipopt finds the soft-landing conditions infeasible";
  detail::check_infeasible_verdict(p, spec, PlanarStart{}, r);
  EXPECT_EQ(r.status, ReachStatus::kSolverFailure);
  EXPECT_NE(r.reason.find("a vertical descent lands"), std::string::npos) << r.reason;

  VehicleParams short_fuel = p;
  const VerticalDescent vd = vertical_descent(p, 0.0);
  short_fuel.m_min = p.m0 - vd.fuel_used + 0.5;  // half a kilogram short
  ReachResult s;
  s.status = ReachStatus::kCannotLand;
  s.reason = "cannot land softly";
  detail::check_infeasible_verdict(short_fuel, reach_ocp_spec(LanderModel(short_fuel)), PlanarStart{}, s);
  EXPECT_EQ(s.status, ReachStatus::kCannotLand);
  EXPECT_NE(s.reason.find("no vertical descent lands either"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("0.5"), std::string::npos) << s.reason;

  PlanarStart moving;
  moving.vx = 10.0;
  ReachResult m;
  m.status = ReachStatus::kCannotLand;
  m.reason = "cannot land softly";
  detail::check_infeasible_verdict(p, reach_ocp_spec(model, moving), moving, m);
  EXPECT_EQ(m.status, ReachStatus::kCannotLand);
  EXPECT_EQ(m.reason, "cannot land softly");
}
