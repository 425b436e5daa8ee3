// Derivatives of the lander model and of the Hermite-Simpson NLP against finite
// differences at random points; defects recomputed independently.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <ostream>
#include <random>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/collocation/quadrature_reduction.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/collocation/mesh_refinement.hpp"
#include "lunarsite/collocation/time_warp.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/errors.hpp"
#include "collocation/assembly_sinks.hpp"

using namespace lunarsite;
namespace {
OcpSpec lander_spec(const LanderModel& m) {
  const auto& p = m.params();
  const int nu = m.nu();
  OcpSpec s;
  const double inf = INFINITY;
  s.x_lo = Eigen::VectorXd(7), s.x_hi = Eigen::VectorXd(7);
  s.x_lo << -inf, 0, -inf, -inf, p.m_min, p.theta_min, -p.q_max;
  s.x_hi << inf, inf, inf, inf, p.m0, p.theta_max, p.q_max;
  s.u_lo = Eigen::VectorXd::Zero(nu), s.u_hi = Eigen::VectorXd::Constant(nu, p.tatt_max);
  s.u_hi[0] = p.td_max;
  if (nu == 2) s.u_lo[1] = -p.tatt_max;
  s.x0 = Eigen::VectorXd(7), s.xf = Eigen::VectorXd::Constant(7, NAN);
  s.x0 << 0, p.h0, 0, 0, p.m0, lunarsite::units::kPi / 2, 0;
  s.xf << NAN, 0, 0, 0, NAN, lunarsite::units::kPi / 2, 0;
  s.tf_lo = 1, s.tf_hi = 2000;
  s.final_weight = Eigen::VectorXd::Zero(7);
  s.final_weight[0] = -1;
  s.x_scale = Eigen::VectorXd(7);
  s.x_scale << 1e4, 1e4, 1e2, 1e2, 1e2, 1, 0.1;
  s.u_scale = Eigen::VectorXd::Constant(nu, p.tatt_max);
  s.u_scale[0] = p.td_max;
  s.t_scale = 100;
  return s;
}

std::vector<double> random_point(const HermiteSimpson& hs, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> z(static_cast<std::size_t>(hs.num_variables()));
  for (double& v : z) v = U(rng);
  for (int k = 0; k <= hs.intervals(); ++k) {  // keep mass positive (scaled 1e2 kg)
    z[static_cast<std::size_t>(hs.ix(k) + 4)] = 2.5 + U(rng);
    if (k < hs.intervals() && hs.separated()) z[static_cast<std::size_t>(hs.im(k) + 4)] = 2.5 + U(rng);
  }
  const double tf = 2.0 + U(rng);
  z[static_cast<std::size_t>(hs.itf())] = tf;
  // Break times near their mesh points, inside their neighbouring intervals.
  const auto& mesh = hs.mesh();
  for (std::size_t b = 0; b < hs.breaks().size(); ++b) {
    const auto k = static_cast<std::size_t>(std::find(mesh.begin(), mesh.end(), hs.breaks()[b]) - mesh.begin());
    const double lo = 0.5 * (mesh[k - 1] + mesh[k]), hi = 0.5 * (mesh[k] + mesh[k + 1]);
    z[static_cast<std::size_t>(hs.ibreak(static_cast<int>(b)))] = tf * (lo + (hi - lo) * 0.5 * (1 + U(rng)));
  }
  return z;
}

// The model's Jacobian and weighted Hessian at (x, u) = z against central differences, and zero
// outside the patterns it declares.
void expect_model_derivatives(const DynamicsModel& m, const Eigen::VectorXd& z, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  const int nx = m.nx(), nz = nx + m.nu();
  Eigen::MatrixXd J(nx, nz), H(nz, nz);
  m.jacobian(z.data(), z.data() + nx, J);
  Eigen::VectorXd w(nx);
  for (int i = 0; i < nx; ++i) w[i] = U(rng);
  m.hessian(z.data(), z.data() + nx, w.data(), H);
  std::map<std::pair<int, int>, bool> jp, hp;
  for (auto e : m.jacobian_pattern()) jp[e] = true;
  for (auto e : m.hessian_pattern()) hp[e] = true, hp[{e.second, e.first}] = true;
  for (int j = 0; j < nz; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(z[j]));
    Eigen::VectorXd zp = z, zm = z;
    zp[j] += h, zm[j] -= h;
    Eigen::VectorXd fp(nx), fm(nx);
    m.f(zp.data(), zp.data() + nx, fp.data());
    m.f(zm.data(), zm.data() + nx, fm.data());
    const Eigen::VectorXd fd = (fp - fm) / (2 * h);
    Eigen::MatrixXd Jp(nx, nz), Jm(nx, nz);
    m.jacobian(zp.data(), zp.data() + nx, Jp);
    m.jacobian(zm.data(), zm.data() + nx, Jm);
    const Eigen::VectorXd hd = ((Jp - Jm).transpose() * w) / (2 * h);
    for (int i = 0; i < nx; ++i) {
      EXPECT_NEAR(J(i, j), fd[i], 1e-6 * std::abs(fd[i]) + 1e-11) << "J(" << i << "," << j << ")";
      if (!jp.count({i, j})) {
        EXPECT_EQ(J(i, j), 0.0) << "outside pattern";
      }
    }
    for (int i = 0; i < nz; ++i) {
      EXPECT_NEAR(H(i, j), hd[i], 1e-6 * std::abs(hd[i]) + 1e-11) << "H(" << i << "," << j << ")";
      if (!hp.count({i, j})) {
        EXPECT_EQ(H(i, j), 0.0) << "outside pattern";
      }
    }
  }
}

class ModelDerivatives : public ::testing::TestWithParam<AttitudeFuel> {};
}  // namespace

TEST_P(ModelDerivatives, JacobianAndHessianMatchFiniteDifferences) {
  VehicleParams p;
  p.attitude_fuel = GetParam();
  const LanderModel m(p);
  const int nx = m.nx(), nu = m.nu(), nz = nx + nu;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int rep = 0; rep < 20; ++rep) {
    Eigen::VectorXd z(nz);
    z << 1e3 * U(rng), 1e4 * (1 + U(rng)), 50 * U(rng), 50 * U(rng), 250 + 100 * U(rng), 1.5 + 0.3 * U(rng),
        0.1 * U(rng), 500 + 400 * U(rng), 25 + 20 * U(rng), Eigen::VectorXd::Constant(nu - 2, 10 + 5 * U(rng));
    expect_model_derivatives(m, z, rng);
  }
}
INSTANTIATE_TEST_SUITE_P(BothFuelModels, ModelDerivatives,
                         ::testing::Values(AttitudeFuel::kAbsolute, AttitudeFuel::kSigned));

// The 3-D lander (docs/lander-3d.md): exact first and second derivatives against central
// differences, on the patterns it declares, for both fuel models; and its reduction to the
// planar model when beta = 0 and there is no cross-track motion.
TEST_P(ModelDerivatives, Lander3dJacobianAndHessianMatchFiniteDifferences) {
  VehicleParams p;
  p.attitude_fuel = GetParam();
  const Lander3dModel m(p);
  const int nx = m.nx(), nu = m.nu(), nz = nx + nu;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int rep = 0; rep < 20; ++rep) {
    Eigen::VectorXd z(nz);
    z << 1e3 * U(rng), 1e3 * U(rng), 1e4 * (1 + U(rng)), 50 * U(rng), 20 * U(rng), 50 * U(rng), 250 + 100 * U(rng),
        0.4 * U(rng), 0.4 * U(rng), 0.1 * U(rng), 0.1 * U(rng), 500 + 400 * U(rng),
        Eigen::VectorXd::NullaryExpr(nu - 1, [&] { return 25 + 20 * U(rng); });
    expect_model_derivatives(m, z, rng);
    // beta = 0, vy' = 0: the planar model with theta = 90 deg - alpha (q = -q_alpha, T_att = -T_alpha).
    const LanderModel planar(p);
    Eigen::VectorXd x3 = z.head(nx), u3 = z.tail(nu);
    x3[Lander3dModel::kBeta] = x3[Lander3dModel::kQb] = x3[Lander3dModel::kVy] = 0;
    if (GetParam() == AttitudeFuel::kSigned) u3[2] = 0;
    else u3[3] = u3[4] = 0;
    Eigen::VectorXd x2(7), u2(planar.nu());
    x2 << x3[0], x3[2], x3[3], x3[5], x3[6], units::kPi / 2 - x3[7], -x3[9];
    if (GetParam() == AttitudeFuel::kSigned) u2 << u3[0], -u3[1];  // A = T_att = -T_alpha
    else u2 << u3[0], u3[2], u3[1];  // T+ of the planar pitch is T- of alpha
    Eigen::VectorXd f3(nx), f2(7);
    m.f(x3.data(), u3.data(), f3.data());
    planar.f(x2.data(), u2.data(), f2.data());
    const double s = 1 + f2.cwiseAbs().maxCoeff();
    EXPECT_NEAR(f3[Lander3dModel::kX], f2[LanderModel::kX], 1e-12 * s);
    EXPECT_NEAR(f3[Lander3dModel::kH], f2[LanderModel::kH], 1e-12 * s);
    EXPECT_NEAR(f3[Lander3dModel::kVx], f2[LanderModel::kVx], 1e-12 * s);
    EXPECT_NEAR(f3[Lander3dModel::kVh], f2[LanderModel::kVh], 1e-12 * s);
    EXPECT_NEAR(f3[Lander3dModel::kM], f2[LanderModel::kM], 1e-12 * s);
    EXPECT_NEAR(f3[Lander3dModel::kAlpha], -f2[LanderModel::kTheta], 1e-12 * s);
    EXPECT_NEAR(f3[Lander3dModel::kQa], -f2[LanderModel::kQ], 1e-12 * s);
    EXPECT_EQ(f3[Lander3dModel::kY], 0.0);
    EXPECT_EQ(f3[Lander3dModel::kVy], 0.0);
    EXPECT_EQ(f3[Lander3dModel::kBeta], 0.0);
    EXPECT_EQ(f3[Lander3dModel::kQb], 0.0);
  }
}

// A synthetic pair of path constraints on the planar lander, nonlinear in four states:
// c0 = sin(theta) h / 1e4, c1 = m Vx / 1e4.
class TestPath final : public StateConstraint {
 public:
  int size() const override { return 2; }
  Eigen::VectorXd lower() const override { return Eigen::Vector2d(-1.0, -INFINITY); }
  Eigen::VectorXd upper() const override { return Eigen::Vector2d(INFINITY, 5.0); }
  void eval(const double* x, double* c) const override {
    c[0] = std::sin(x[5]) * x[1] / 1e4;
    c[1] = x[4] * x[2] / 1e4;
  }
  void jacobian(const double* x, Eigen::Ref<Eigen::MatrixXd> J) const override {
    J.setZero();
    J(0, 5) = std::cos(x[5]) * x[1] / 1e4, J(0, 1) = std::sin(x[5]) / 1e4;
    J(1, 4) = x[2] / 1e4, J(1, 2) = x[4] / 1e4;
  }
  void hessian(const double* x, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const override {
    H.setZero();
    H(5, 5) = -w[0] * std::sin(x[5]) * x[1] / 1e4;
    H(5, 1) = H(1, 5) = w[0] * std::cos(x[5]) / 1e4;
    H(4, 2) = H(2, 4) = w[1] / 1e4;
  }
  std::vector<std::pair<int, int>> jacobian_pattern() const override { return {{0, 5}, {0, 1}, {1, 4}, {1, 2}}; }
  std::vector<std::pair<int, int>> hessian_pattern() const override { return {{5, 5}, {5, 1}, {4, 2}}; }
};

struct NlpCase {
  AttitudeFuel fuel;
  std::vector<double> breaks;  // phase breaks (free switch times)
  HermiteSimpsonForm form;
  bool path = false;        // with TestPath
  double smoothing = 0.0;   // control_smoothing weight
};
void PrintTo(const NlpCase& c, std::ostream* os) {
  *os << (c.fuel == AttitudeFuel::kSigned ? "signed" : "absolute") << " fuel, " << c.breaks.size() << " breaks, "
      << (c.form == HermiteSimpsonForm::kSeparated ? "separated" : "compressed");
}
class NlpDerivatives : public ::testing::TestWithParam<NlpCase> {};

namespace {
// The NLP's constraint Jacobian, the Hessian of its Lagrangian (sigma f + lambda . g) and its
// objective gradient against central differences at z, with random multipliers.
void expect_nlp_derivatives(const NlpProblem& hs, const std::vector<double>& z, std::mt19937_64& rng) {
  const int n = hs.num_variables(), mc = hs.num_constraints();
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> lam(static_cast<std::size_t>(mc));
  for (double& v : lam) v = U(rng);
  // Dense Jacobian from the sparse one.
  std::vector<double> jv(hs.jacobian_rows().size());
  hs.jacobian_values(z.data(), jv.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(mc, n);
  for (std::size_t e = 0; e < jv.size(); ++e) J(hs.jacobian_rows()[e], hs.jacobian_cols()[e]) += jv[e];
  std::vector<double> hv(hs.hessian_rows().size());
  const double sigma = 0.7;  // the objective's factor in the Lagrangian
  hs.hessian_values(z.data(), sigma, lam.data(), hv.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t e = 0; e < hv.size(); ++e) {
    const int r = hs.hessian_rows()[e], c = hs.hessian_cols()[e];
    ASSERT_GE(r, c) << "Hessian entries must be in the lower triangle";
    H(r, c) += hv[e];
    if (r != c) H(c, r) += hv[e];
  }
  const Eigen::Map<const Eigen::VectorXd> L(lam.data(), mc);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6;
    std::vector<double> zp = z, zm = z;
    zp[static_cast<std::size_t>(j)] += h, zm[static_cast<std::size_t>(j)] -= h;
    Eigen::VectorXd gp(mc), gm(mc);
    hs.constraints(zp.data(), gp.data());
    hs.constraints(zm.data(), gm.data());
    const Eigen::VectorXd fd = (gp - gm) / (2 * h);
    ASSERT_LT((J.col(j) - fd).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + fd.lpNorm<Eigen::Infinity>())) << "column " << j;
    // Hessian column: d/dz_j of sigma grad f + J^T lambda.
    std::vector<double> jp(jv.size()), jm(jv.size());
    hs.jacobian_values(zp.data(), jp.data());
    hs.jacobian_values(zm.data(), jm.data());
    Eigen::VectorXd gradp(n), gradm(n);
    hs.objective_gradient(zp.data(), gradp.data());
    hs.objective_gradient(zm.data(), gradm.data());
    gradp *= sigma, gradm *= sigma;
    for (std::size_t e = 0; e < jv.size(); ++e) {
      gradp[hs.jacobian_cols()[e]] += jp[e] * L[hs.jacobian_rows()[e]];
      gradm[hs.jacobian_cols()[e]] += jm[e] * L[hs.jacobian_rows()[e]];
    }
    const Eigen::VectorXd hd = (gradp - gradm) / (2 * h);
    ASSERT_LT((H.col(j) - hd).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + hd.lpNorm<Eigen::Infinity>())) << "column " << j;
  }
  // Objective gradient.
  std::vector<double> g(static_cast<std::size_t>(n));
  hs.objective_gradient(z.data(), g.data());
  for (int j = 0; j < n; ++j) {
    std::vector<double> zp = z, zm = z;
    zp[static_cast<std::size_t>(j)] += 1e-6, zm[static_cast<std::size_t>(j)] -= 1e-6;
    EXPECT_NEAR(g[static_cast<std::size_t>(j)], (hs.objective(zp.data()) - hs.objective(zm.data())) / 2e-6, 1e-8);
  }
}
}  // namespace

TEST_P(NlpDerivatives, JacobianAndHessianOfLagrangianMatchFiniteDifferences) {
  VehicleParams p;
  p.attitude_fuel = GetParam().fuel;
  const LanderModel m(p);
  OcpSpec spec = lander_spec(m);
  if (GetParam().path) spec.path = std::make_shared<TestPath>();
  const HermiteSimpson hs(m, spec, {0.0, 0.1, 0.35, 0.4, 0.8, 1.0}, GetParam().breaks, GetParam().form,
                          GetParam().smoothing);  // non-uniform mesh
  ASSERT_EQ(hs.phases(), static_cast<int>(GetParam().breaks.size()) + 1);
  std::mt19937_64 rng(2);
  for (int rep = 0; rep < 5; ++rep) expect_nlp_derivatives(hs, random_point(hs, rng), rng);
}

// The same with the quadrature state x eliminated (collocation/quadrature_reduction.hpp), with
// x(tf) free and weighted (the reach objective) and, second, x(tf) given: a border row.
TEST_P(NlpDerivatives, WithoutTheQuadratureStateTheyMatchFiniteDifferencesToo) {
  VehicleParams p;
  p.attitude_fuel = GetParam().fuel;
  const LanderModel m(p);
  for (const bool given_end : {false, true}) {
    OcpSpec spec = lander_spec(m);
    if (GetParam().path) spec.path = std::make_shared<TestPath>();
    if (given_end) spec.xf[LanderModel::kX] = 5000.0, spec.final_weight[LanderModel::kX] = 0.0, spec.tf_weight = 1.0;
    ASSERT_EQ(quadrature_states(m, spec), std::vector<int>{LanderModel::kX});
    const HermiteSimpson hs(m, spec, {0.0, 0.1, 0.35, 0.4, 0.8, 1.0}, GetParam().breaks, GetParam().form,
                            GetParam().smoothing);
    const QuadratureReduction red(hs, {LanderModel::kX});
    const int per = hs.separated() ? 2 : 1;  // node and midpoint values, defects
    EXPECT_EQ(red.num_variables(), hs.num_variables() - (hs.intervals() + 1) - (per - 1) * hs.intervals());
    EXPECT_EQ(red.num_constraints(), hs.num_constraints() - per * hs.intervals() + (given_end ? 1 : 0));
    std::mt19937_64 rng(3);
    for (int rep = 0; rep < 3; ++rep) expect_nlp_derivatives(red, red.reduce(random_point(hs, rng)), rng);
  }
}
INSTANTIATE_TEST_SUITE_P(FuelModelsAndPhases, NlpDerivatives,
                         ::testing::Values(NlpCase{AttitudeFuel::kAbsolute, {}, HermiteSimpsonForm::kSeparated},
                                           NlpCase{AttitudeFuel::kSigned, {}, HermiteSimpsonForm::kSeparated},
                                           NlpCase{AttitudeFuel::kAbsolute, {0.35, 0.8}, HermiteSimpsonForm::kSeparated},
                                           NlpCase{AttitudeFuel::kSigned, {0.1}, HermiteSimpsonForm::kSeparated},
                                           NlpCase{AttitudeFuel::kAbsolute, {}, HermiteSimpsonForm::kCompressed},
                                           NlpCase{AttitudeFuel::kSigned, {}, HermiteSimpsonForm::kCompressed},
                                           NlpCase{AttitudeFuel::kAbsolute, {0.35, 0.8}, HermiteSimpsonForm::kCompressed},
                                           NlpCase{AttitudeFuel::kSigned, {0.1}, HermiteSimpsonForm::kCompressed},
                                           NlpCase{AttitudeFuel::kAbsolute, {}, HermiteSimpsonForm::kSeparated, true},
                                           NlpCase{AttitudeFuel::kSigned, {0.35, 0.8}, HermiteSimpsonForm::kSeparated, true},
                                           NlpCase{AttitudeFuel::kAbsolute, {}, HermiteSimpsonForm::kCompressed, true},
                                           NlpCase{AttitudeFuel::kSigned, {0.35, 0.8}, HermiteSimpsonForm::kCompressed, true},
                                           NlpCase{AttitudeFuel::kSigned, {0.1}, HermiteSimpsonForm::kCompressed, true, 0.3},
                                           NlpCase{AttitudeFuel::kAbsolute, {0.35}, HermiteSimpsonForm::kSeparated, false, 0.3},
                                           NlpCase{AttitudeFuel::kSigned, {0.1}, HermiteSimpsonForm::kCompressed, false, 0.3}),
                         [](const ::testing::TestParamInfo<NlpCase>& i) {
                           return std::string(i.param.fuel == AttitudeFuel::kSigned ? "Signed" : "Absolute") +
                                  std::to_string(i.param.breaks.size()) + "Breaks" +
                                  (i.param.form == HermiteSimpsonForm::kSeparated ? "Separated" : "Compressed") +
                                  (i.param.path ? "Path" : "") + (i.param.smoothing > 0 ? "Smoothing" : "");
                         });

// The control-smoothing term, recomputed from the documented layout: the objective is the plain
// one plus w sum_k sum_j (Ub_k,j - Ua_k,j)^2 in scaled controls, Ua_k = U_k and Ub_k = U_{k+1},
// or the extra control V_b of the interval that ends at a break (its Ua/Ub indices read from
// the trajectory, not from ia()/ib()).
TEST(ControlSmoothing, AddsTheSquaredControlChangeAcrossEachInterval) {
  const LanderModel m(VehicleParams{});
  const OcpSpec spec = lander_spec(m);
  const std::vector<double> mesh{0.0, 0.2, 0.5, 0.7, 1.0};
  for (const auto form : {HermiteSimpsonForm::kSeparated, HermiteSimpsonForm::kCompressed}) {
    const HermiteSimpson plain(m, spec, mesh, {0.5}, form), smooth(m, spec, mesh, {0.5}, form, 0.25);
    std::mt19937_64 rng(5);
    const std::vector<double> z = random_point(plain, rng);
    const CollocatedTrajectory tr = plain.trajectory(z);
    double P = 0;
    for (int k = 0; k < tr.intervals(); ++k)
      for (int j = 0; j < m.nu(); ++j) {
        const double d = (tr.end_controls()(j, k) - tr.start_controls()(j, k)) / spec.u_scale[j];
        P += d * d;
      }
    EXPECT_GT(P, 0.0);
    EXPECT_NEAR(smooth.objective(z.data()), plain.objective(z.data()) + 0.25 * P, 1e-12 * (1 + P));
    EXPECT_THROW(HermiteSimpson(m, spec, mesh, {}, form, -1e-9), InvalidParameter);
  }
}

namespace {
// Independent: the physical states, controls and time steps are read from z by hand from the
// documented layout (not through HermiteSimpson::trajectory), then the defects are formed in
// physical units and divided by the scales.
void check_defects(const std::vector<double>& mesh, const std::vector<double>& breaks, HermiteSimpsonForm form) {
  const LanderModel m(VehicleParams{});
  const OcpSpec spec = lander_spec(m);
  const HermiteSimpson hs(m, spec, mesh, breaks, form);
  const bool separated = form == HermiteSimpsonForm::kSeparated;
  std::mt19937_64 rng(5);
  const std::vector<double> z = random_point(hs, rng);
  std::vector<double> g(static_cast<std::size_t>(hs.num_constraints()));
  hs.constraints(z.data(), g.data());
  // Layout: per node [X (7), U (3), Xm (7, separated form only)], then the final node's X and
  // U, the break controls, the break times and tf. Rows: per interval Simpson (7), then Hermite
  // (7, separated) or the midpoint's bounded states (compressed: h, m, theta, q), then the gap rows.
  const std::vector<int> bounded{1, 4, 5, 6};
  const int N = static_cast<int>(mesh.size()) - 1, P = static_cast<int>(breaks.size()) + 1, nu = 3;
  const int B = separated ? 17 : 10, R = separated ? 14 : 7 + static_cast<int>(bounded.size());
  ASSERT_EQ(hs.num_variables(), N * B + 7 + nu + (P - 1) * nu + (P - 1) + 1);
  auto vec = [&](int at, int n, const Eigen::VectorXd& sc) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = z[static_cast<std::size_t>(at + i)] * sc[i];
    return v;
  };
  const int nb = P - 1, itf = N * B + 7 + nu + nb * nu + nb;
  auto node_time = [&](int k) {  // s_k tf, or the break's own time
    for (int q = 0; q < nb; ++q)
      if (mesh[static_cast<std::size_t>(k)] == breaks[static_cast<std::size_t>(q)])
        return z[static_cast<std::size_t>(N * B + 7 + nu + nb * nu + q)] * spec.t_scale;
    return mesh[static_cast<std::size_t>(k)] * z[static_cast<std::size_t>(itf)] * spec.t_scale;
  };
  int p = 0, gap_row = R * N;
  double t = 0;
  for (int k = 0; k < N; ++k) {
    const double h = node_time(k + 1) - node_time(k);
    const bool from_break = p > 0 && mesh[static_cast<std::size_t>(k)] == breaks[static_cast<std::size_t>(p) - 1];
    const bool at_break = p < P - 1 && mesh[static_cast<std::size_t>(k) + 1] == breaks[static_cast<std::size_t>(p)];
    const Eigen::VectorXd xk = vec(k * B, 7, spec.x_scale), xk1 = vec((k + 1) * B, 7, spec.x_scale);
    const Eigen::VectorXd ua = vec(k * B + 7, nu, spec.u_scale);
    const Eigen::VectorXd ub = at_break ? vec(N * B + 7 + nu + p * nu, nu, spec.u_scale) : vec((k + 1) * B + 7, nu, spec.u_scale);
    const Eigen::VectorXd um = 0.5 * (ua + ub);
    Eigen::VectorXd fa(7), fb(7), fm(7);
    m.f(xk.data(), ua.data(), fa.data());
    m.f(xk1.data(), ub.data(), fb.data());
    // Compressed: the midpoint the Hermite defect defines, in physical units.
    const Eigen::VectorXd xm = separated ? vec(k * B + 7 + nu, 7, spec.x_scale)
                                         : Eigen::VectorXd(0.5 * (xk + xk1) + h / 8 * (fa - fb));
    m.f(xm.data(), um.data(), fm.data());
    const Eigen::VectorXd S = xk1 - xk - h / 6 * (fa + 4 * fm + fb);
    const Eigen::VectorXd H = xm - 0.5 * (xk + xk1) - h / 8 * (fa - fb);
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(g[static_cast<std::size_t>(R * k + i)], S[i] / spec.x_scale[i], 1e-9);
      if (separated) {
        EXPECT_NEAR(g[static_cast<std::size_t>(R * k + 7 + i)], H[i] / spec.x_scale[i], 1e-9);
      }
    }
    for (std::size_t j = 0; j < bounded.size() && !separated; ++j) {
      const int i = bounded[j];
      EXPECT_NEAR(g[static_cast<std::size_t>(R * k + 7) + j], xm[i] / spec.x_scale[i], 1e-12);
    }
    // The trajectory reports the same times, end controls and midpoint.
    const CollocatedTrajectory tr = hs.trajectory(z);
    EXPECT_NEAR(tr.node_times()[static_cast<std::size_t>(k)], t, 1e-9);
    EXPECT_LT(((tr.midpoint_states().col(k) - xm).array() / spec.x_scale.array()).abs().maxCoeff(), 1e-12);
    EXPECT_LT((tr.start_controls().col(k) - ua).norm() + (tr.end_controls().col(k) - ub).norm(), 1e-12);
    if (at_break || from_break) {  // the row keeping the interval open
      EXPECT_NEAR(g[static_cast<std::size_t>(gap_row)], h / spec.t_scale, 1e-12);
      ++gap_row;
    }
    t += h;
    if (at_break) ++p;
  }
  EXPECT_EQ(gap_row, hs.num_constraints());
}
}  // namespace

TEST(Defects, RecomputedIndependentlyFromThePhysicalTrajectory) {
  for (auto form : {HermiteSimpsonForm::kSeparated, HermiteSimpsonForm::kCompressed})
    check_defects({0.0, 0.2, 0.5, 1.0}, {}, form);
}

TEST(Defects, RecomputedIndependentlyWithPhaseBreaks) {
  for (auto form : {HermiteSimpsonForm::kSeparated, HermiteSimpsonForm::kCompressed}) {
    check_defects({0.0, 0.2, 0.5, 0.6, 0.9, 1.0}, {0.2, 0.6}, form);
    check_defects({0.0, 0.25, 0.5, 0.75, 1.0}, {0.25, 0.5, 0.75}, form);  // one interval per phase
  }
}

// Path-constraint rows: c at every node whose constrained states are not all fixed (x0 fixes
// every state at node 0; xf fixes h, Vx and theta but not m at node N) and at every midpoint,
// with the constraint's bounds. In the compressed form the midpoint is recomputed here from the
// Hermite interpolant of the physical trajectory: (xa + xb)/2 + h/8 (f(xa, ua) - f(xb, ub)).
TEST(Transcription, PathConstraintRowsHoldAtNodesAndMidpoints) {
  const LanderModel m(VehicleParams{});
  OcpSpec spec = lander_spec(m);
  spec.path = std::make_shared<TestPath>();
  const std::vector<double> mesh{0.0, 0.3, 1.0};
  const HermiteSimpson hs(m, spec, mesh);
  EXPECT_EQ(hs.row_path_node(0), -1);
  ASSERT_GE(hs.row_path_node(1), 0);
  ASSERT_GE(hs.row_path_node(2), 0);
  EXPECT_EQ(hs.num_constraints(), 2 * 14 + 2 * 2 + 2 * 2);
  std::mt19937_64 rng(9);
  const std::vector<double> z = random_point(hs, rng);
  std::vector<double> g(static_cast<std::size_t>(hs.num_constraints()));
  hs.constraints(z.data(), g.data());
  std::vector<double> zl(static_cast<std::size_t>(hs.num_variables())), zu(zl.size()), gl(g.size()), gu(g.size());
  hs.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  auto check = [&](int row, int at) {
    const double h = z[static_cast<std::size_t>(at + 1)] * spec.x_scale[1], vx = z[static_cast<std::size_t>(at + 2)] * spec.x_scale[2];
    const double mass = z[static_cast<std::size_t>(at + 4)] * spec.x_scale[4], th = z[static_cast<std::size_t>(at + 5)] * spec.x_scale[5];
    EXPECT_NEAR(g[static_cast<std::size_t>(row)], std::sin(th) * h / 1e4, 1e-12);
    EXPECT_NEAR(g[static_cast<std::size_t>(row) + 1], mass * vx / 1e4, 1e-12);
    EXPECT_EQ(gl[static_cast<std::size_t>(row)], -1.0);
    EXPECT_EQ(gu[static_cast<std::size_t>(row) + 1], 5.0);
  };
  check(hs.row_path_node(1), hs.ix(1));
  check(hs.row_path_node(2), hs.ix(2));
  check(hs.row_path_mid(0), hs.im(0));
  check(hs.row_path_mid(1), hs.im(1));

  const HermiteSimpson cs(m, spec, mesh, {}, HermiteSimpsonForm::kCompressed);
  const int nbm = static_cast<int>(cs.midpoint_bounded_states().size());
  EXPECT_EQ(cs.num_constraints(), 2 * (7 + nbm + 2) + 2 * 2);
  const std::vector<double> zc = random_point(cs, rng);
  std::vector<double> gc(static_cast<std::size_t>(cs.num_constraints()));
  cs.constraints(zc.data(), gc.data());
  std::vector<double> zlc(static_cast<std::size_t>(cs.num_variables())), zuc(zlc.size()), glc(gc.size()), guc(gc.size());
  cs.bounds(zlc.data(), zuc.data(), glc.data(), guc.data());
  const double tf = zc[static_cast<std::size_t>(cs.itf())] * spec.t_scale;
  auto physical = [&](int at, int count, const Eigen::VectorXd& scale) {
    Eigen::VectorXd v(count);
    for (int i = 0; i < count; ++i) v[i] = zc[static_cast<std::size_t>(at + i)] * scale[i];
    return v;
  };
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXd xa = physical(cs.ix(k), 7, spec.x_scale), xb = physical(cs.ix(k + 1), 7, spec.x_scale);
    const Eigen::VectorXd ua = physical(cs.ia(k), 3, spec.u_scale), ub = physical(cs.ib(k), 3, spec.u_scale);
    Eigen::VectorXd fa(7), fb(7);
    m.f(xa.data(), ua.data(), fa.data());
    m.f(xb.data(), ub.data(), fb.data());
    const double h = (mesh[static_cast<std::size_t>(k) + 1] - mesh[static_cast<std::size_t>(k)]) * tf;
    const Eigen::VectorXd xm = 0.5 * (xa + xb) + h / 8 * (fa - fb);
    const auto r = static_cast<std::size_t>(cs.row_path_mid(k));
    EXPECT_GE(cs.row_path_mid(k), cs.row_midpoint_bounds(k) + nbm);
    EXPECT_NEAR(gc[r], std::sin(xm[5]) * xm[1] / 1e4, 1e-12);
    EXPECT_NEAR(gc[r + 1], xm[4] * xm[2] / 1e4, 1e-12);
    EXPECT_EQ(glc[r], -1.0);
    EXPECT_EQ(guc[r + 1], 5.0);
  }
}

TEST(Transcription, BreaksThatAreNotMeshPointsAreRefused) {
  const LanderModel m(VehicleParams{});
  const OcpSpec spec = lander_spec(m);
  EXPECT_THROW(HermiteSimpson(m, spec, {0.0, 0.5, 1.0}, {0.3}), InvalidParameter);
  EXPECT_THROW(HermiteSimpson(m, spec, {0.0, 0.5, 1.0}, {1.0}), InvalidParameter);
  EXPECT_THROW(HermiteSimpson(m, spec, {0.0, 0.25, 0.5, 1.0}, {0.5, 0.25}), InvalidParameter);
}

TEST(Trajectory, MalformedOrEmptyTrajectoriesAreTypedErrors) {
  const LanderModel m(VehicleParams{});
  EXPECT_THROW(CollocatedTrajectory(m, {0.0}, Eigen::MatrixXd(7, 1), Eigen::MatrixXd(3, 1), Eigen::MatrixXd(7, 0)),
               InvalidParameter);
  EXPECT_THROW(CollocatedTrajectory(m, {0.0, 0.0}, Eigen::MatrixXd::Ones(7, 2), Eigen::MatrixXd::Ones(3, 2),
                                    Eigen::MatrixXd::Ones(7, 1)),
               InvalidParameter);
  const CollocatedTrajectory empty;
  EXPECT_THROW(empty.state(1.0), InvalidParameter);
  EXPECT_THROW(empty.control(1.0), InvalidParameter);
}

// A control that jumps at a node: left and right limits, the side picked by a point inside,
// a continuous state, and an interpolant whose derivative matches finite differences.
TEST(Trajectory, ControlJumpAtANodeHasBothLimitsAndAContinuousState) {
  const LanderModel m(VehicleParams{});
  const std::vector<double> t{0.0, 1.0, 3.0};
  Eigen::MatrixXd X(7, 3), Xm(7, 2), Ua(3, 2), Ub(3, 2);
  for (int k = 0; k < 3; ++k) X.col(k) << 10.0 * k, 2e4 - 5.0 * k, 1.0 + k, -2.0 * k, 400.0 - k, 1.5 + 0.01 * k, 0.001 * k;
  Xm.col(0) = 0.5 * (X.col(0) + X.col(1)), Xm.col(1) = 0.5 * (X.col(1) + X.col(2));
  Ua.col(0) << 1000, 0, 0;
  Ub.col(0) << 800, 10, 0;  // end of interval 0
  Ua.col(1) << 0, 0, 20;    // start of interval 1: jumps at t = 1
  Ub.col(1) << 0, 0, 40;
  const CollocatedTrajectory tr(m, t, X, Ua, Ub, Xm);
  EXPECT_TRUE(tr.control_jumps_at(1));
  EXPECT_FALSE(tr.control_jumps_at(0));
  EXPECT_LT((tr.control_before(1.0) - Ub.col(0)).norm(), 1e-12);
  EXPECT_LT((tr.control(1.0) - Ua.col(1)).norm(), 1e-12);
  EXPECT_LT((tr.control_within(1.0, 0.5) - Ub.col(0)).norm(), 1e-12);
  EXPECT_LT((tr.control_within(1.0, 2.0) - Ua.col(1)).norm(), 1e-12);
  EXPECT_LT((tr.control(2.0) - 0.5 * (Ua.col(1) + Ub.col(1))).norm(), 1e-12);
  EXPECT_LT((tr.state(1.0 - 1e-12) - tr.state(1.0 + 1e-12)).norm(), 1e-6);
  // The end derivatives use each interval's own control.
  Eigen::VectorXd f(7);
  Eigen::VectorXd x1 = X.col(1), u = Ub.col(0);
  m.f(x1.data(), u.data(), f.data());
  EXPECT_LT((tr.end_derivatives().col(0) - f).norm(), 1e-12);
  u = Ua.col(1);
  m.f(x1.data(), u.data(), f.data());
  EXPECT_LT((tr.start_derivatives().col(1) - f).norm(), 1e-12);
  for (int k = 0; k < 2; ++k)
    for (double s : {0.1, 0.5, 0.9}) {
      Eigen::VectorXd x, xd, xp, xm;
      tr.interpolate(k, s, x, &xd);
      const double h = t[static_cast<std::size_t>(k) + 1] - t[static_cast<std::size_t>(k)], ds = 1e-6;
      tr.interpolate(k, s + ds, xp), tr.interpolate(k, s - ds, xm);
      EXPECT_LT((xd - (xp - xm) / (2 * ds * h)).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + xd.lpNorm<Eigen::Infinity>()));
      EXPECT_LT((tr.state(t[static_cast<std::size_t>(k)] + s * h) - x).norm(), 1e-9);
    }
}

// A bang-bang main engine on a mesh of 10 s intervals over 100 s: off to 10 s, on to 40 s, off
// to 80 s, on to the end, each switch a jump at a node.
static CollocatedTrajectory burn_coast_burn(const DynamicsModel& m, double tf = 100.0) {
  const int N = 10;
  std::vector<double> t;
  for (int k = 0; k <= N; ++k) t.push_back(tf * k / N);
  Eigen::MatrixXd X(7, N + 1), Xm(7, N), Ua = Eigen::MatrixXd::Zero(3, N), Ub = Eigen::MatrixXd::Zero(3, N);
  for (int k = 0; k <= N; ++k) X.col(k) << 10.0 * k, 2e4 - 50.0 * k, 1.0, -5.0, 1.5, 0.0, 400.0 - 2.0 * k;
  for (int k = 0; k < N; ++k) {
    Xm.col(k) = 0.5 * (X.col(k) + X.col(k + 1));
    const double th = (k >= 1 && k < 4) || k >= 8 ? 1000.0 : 0.0;
    Ua(0, k) = Ub(0, k) = th;
  }
  return CollocatedTrajectory(m, t, X, Ua, Ub, Xm);
}

// The shape of the profile, to the sampling step; a control that never coasts after burning
// has none; bad arguments are typed errors.
TEST(TimeWarp, BurnShapeFindsTheFirstBurnAndTheLongestCoast) {
  const LanderModel m(VehicleParams{});
  const CollocatedTrajectory tr = burn_coast_burn(m);
  const std::optional<BurnShape> s = burn_shape(tr, 0, 0.0, 1000.0, 1000);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->on, 0.1, 2e-3);
  EXPECT_NEAR(s->off, 0.4, 2e-3);
  EXPECT_NEAR(s->coast_end, 0.8, 2e-3);
  EXPECT_FALSE(burn_shape(tr, 1, 0.0, 1000.0).has_value());  // control 1 never burns
  EXPECT_THROW(burn_shape(tr, 3, 0.0, 1.0), InvalidParameter);
  EXPECT_THROW(burn_shape(tr, 0, 1.0, 1.0), InvalidParameter);
  EXPECT_THROW(burn_shape(CollocatedTrajectory{}, 0, 0.0, 1.0), InvalidParameter);
}

// Time moved piecewise linearly: every node where the map sends it, values kept, the
// multipliers' times with them, the shape moved onto the new knots; malformed knots refused.
TEST(TimeWarp, WarpMovesNodesOntoTheKnotsAndKeepsTheValues) {
  const LanderModel m(VehicleParams{});
  const CollocatedTrajectory tr = burn_coast_burn(m);
  CollocationDuals d;
  d.t = tr.node_times();
  d.simpson = Eigen::MatrixXd::Constant(7, 10, 2.0);
  const std::vector<double> from{0.0, 0.1, 0.4, 0.8, 1.0}, to{0.0, 0.2, 0.45, 0.7, 1.0};
  const WarpedStart w = warp_time(m, tr, d, from, to, 120.0);
  ASSERT_EQ(w.trajectory.intervals(), 10);
  EXPECT_DOUBLE_EQ(w.trajectory.final_time(), 120.0);
  // [0, .1] -> [0, .2], [.1, .4] -> [.2, .45], [.4, .8] -> [.45, .7], [.8, 1] -> [.7, 1], times 120 s.
  const std::vector<double> expect{0, 24, 34, 44, 54, 61.5, 69, 76.5, 84, 102, 120};
  for (std::size_t k = 0; k < expect.size(); ++k) {
    EXPECT_NEAR(w.trajectory.node_times()[k], expect[k], 1e-9) << k;
    EXPECT_NEAR(w.duals.t[k], expect[k], 1e-9) << k;
  }
  EXPECT_EQ(w.trajectory.node_states(), tr.node_states());
  EXPECT_EQ(w.trajectory.start_controls(), tr.start_controls());
  EXPECT_EQ(w.duals.simpson, d.simpson);
  const std::optional<BurnShape> s = burn_shape(w.trajectory, 0, 0.0, 1000.0, 1000);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->on, 0.2, 2e-3);
  EXPECT_NEAR(s->off, 0.45, 2e-3);
  EXPECT_NEAR(s->coast_end, 0.7, 2e-3);
  EXPECT_THROW(warp_time(m, tr, d, {0.0, 0.5, 0.5, 1.0}, {0.0, 0.2, 0.4, 1.0}, 100.0), InvalidParameter);
  EXPECT_THROW(warp_time(m, tr, d, {0.0, 1.0}, {0.0, 0.5, 1.0}, 100.0), InvalidParameter);
  EXPECT_THROW(warp_time(m, tr, d, {0.0, 0.9}, {0.0, 1.0}, 100.0), InvalidParameter);
  EXPECT_THROW(warp_time(m, tr, d, from, to, 0.0), InvalidParameter);
  CollocationDuals bad = d;
  bad.t.pop_back();
  EXPECT_THROW(warp_time(m, tr, bad, from, to, 100.0), InvalidParameter);
}

// Evening out (the remedy for a stalling estimate): intervals longer than the ratio times the
// median are cut into equal parts no longer than that; within the budget; on top of the error pass.
TEST(MeshRefinement, EvensOutIntervalsLongerThanARatioOfTheMedian) {
  const std::vector<double> mesh{0.0, 0.1, 0.2, 0.3, 1.0};  // median length 0.1
  const std::vector<double> none(4, 0.0);
  EXPECT_EQ(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 100, 4, 0.0), mesh);
  EXPECT_EQ(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 100, 4, 8.0), mesh);  // 0.7 < 0.8
  auto near = [](const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::abs(a[i] - b[i]) > 1e-15) return false;
    return true;
  };
  // 0.7 / 0.4 -> 2 parts; 0.7 / 0.2 -> 4 parts.
  EXPECT_TRUE(near(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 100, 4, 4.0), {0.0, 0.1, 0.2, 0.3, 0.65, 1.0}));
  const auto four = refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 100, 4, 2.0);
  ASSERT_EQ(four.size(), 8u);
  EXPECT_DOUBLE_EQ(four[4], 0.475);
  EXPECT_EQ(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 5, 4, 2.0).size(), 6u);  // budget: 5 intervals
  // With an error split of the first interval too.
  EXPECT_TRUE(near(refine_mesh(mesh, {16 * 0.1e-6, 0.0, 0.0, 0.0}, 1e-6, none, 0.05, 1e-3, 100, 4, 4.0),
                   {0.0, 0.05, 0.1, 0.2, 0.3, 0.65, 1.0}));
  EXPECT_THROW(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 100, 4, 0.5), InvalidParameter);
}

// Evening out a mesh whose median is short (many intervals at switches, one long coast): the
// ratio alone cuts the coast into many parts; max_growth bounds the round's growth, the coast
// cut into as many equal parts as the bound allows.
TEST(MeshRefinement, EveningOutGrowsTheMeshAtMostByMaxGrowth) {
  std::vector<double> mesh;
  for (int k = 0; k <= 9; ++k) mesh.push_back(0.01 * k);
  mesh.push_back(1.0);  // 9 intervals of 0.01 and one of 0.91: median 0.01
  const std::vector<double> none(10, 0.0);
  // Unbounded: a cap of 0.04 cuts the coast into ceil(0.91 / 0.04) = 23 parts.
  EXPECT_EQ(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0).size(), 10u + 23u);
  EXPECT_EQ(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0, 0.0).size(), 10u + 23u);
  for (const auto& [growth, parts] : {std::pair{2.0, 11}, std::pair{1.5, 6}, std::pair{1.1, 2}}) {
    const auto out = refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0, growth);
    ASSERT_EQ(out.size(), 10u + static_cast<std::size_t>(parts)) << growth;  // 9 + parts intervals
    for (std::size_t k = 0; k < 10; ++k) EXPECT_EQ(out[k], mesh[k]) << growth;
    for (std::size_t k = 9; k + 1 < out.size(); ++k) EXPECT_NEAR(out[k + 1] - out[k], 0.91 / parts, 1e-15) << growth;
  }
  // A bound the ratio does not reach changes nothing.
  EXPECT_EQ(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0, 4.0),
            refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0));
  EXPECT_THROW(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0, 1.0), InvalidParameter);
  EXPECT_THROW(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 1000, 4, 4.0, -2.0), InvalidParameter);
}

// refine_mesh against hand-worked meshes.
TEST(MeshRefinement, SplitsByErrorRatioAndControlJumpWithinTheBudget) {
  const std::vector<double> mesh{0.0, 0.25, 0.5, 1.0};
  const std::vector<double> none(3, 0.0);
  EXPECT_EQ(refine_mesh(mesh, {1e-9, 1e-9, 1e-9}, 1e-6, none, 0.05, 1e-3, 100), mesh);
  // Error ratio e_k / (tol * length): 16 -> ceil(16^(1/4)) = 2 parts; 1e4 -> 10, clamped to 6.
  EXPECT_EQ(refine_mesh(mesh, {16 * 0.25e-6, 0.0, 0.0}, 1e-6, none, 0.05, 1e-3, 100),
            (std::vector<double>{0.0, 0.125, 0.25, 0.5, 1.0}));
  const auto six = refine_mesh(mesh, {0.0, 0.0, 1e4 * 0.5e-6}, 1e-6, none, 0.05, 1e-3, 100);
  ASSERT_EQ(six.size(), 9u);
  EXPECT_DOUBLE_EQ(six[3], 0.5 + 0.5 / 6);
  // A control jump: into jump_parts pieces, never shorter than min_length.
  EXPECT_EQ(refine_mesh(mesh, {0.0, 0.0, 0.0}, 1e-6, {0.0, 0.9, 0.0}, 0.05, 1e-3, 100, 5).size(), 4u + 4u);
  EXPECT_EQ(refine_mesh(mesh, {0.0, 0.0, 0.0}, 1e-6, {0.0, 0.9, 0.0}, 0.05, 0.1, 100, 5),
            (std::vector<double>{0.0, 0.25, 0.375, 0.5, 1.0}));  // 0.25 / 0.1 -> 2 parts
  EXPECT_EQ(refine_mesh(mesh, {0.0, 0.0, 0.0}, 1e-6, {0.0, 0.9, 0.0}, 0.05, 0.2, 100), mesh);  // short enough
  // Budget: worst error first, never more than max_intervals.
  const auto capped = refine_mesh(mesh, {16 * 0.25e-6, 1e4 * 0.25e-6, 0.0}, 1e-6, none, 0.05, 1e-3, 5);
  EXPECT_EQ(capped.size(), 6u);
  EXPECT_EQ(capped[1], 0.25);  // the first interval's smaller ratio got nothing
  EXPECT_THROW(refine_mesh(mesh, {0.0, 0.0}, 1e-6, none, 0.05, 1e-3, 100), InvalidParameter);
  EXPECT_THROW(refine_mesh(mesh, none, 1e-6, none, 0.05, 1e-3, 100, 1), InvalidParameter);
}

// The error pass stops at the first interval (in error order) already split enough at a
// jump: while switches are being resolved, only intervals worse than it are refined.
TEST(MeshRefinement, ErrorPassStopsAtAnIntervalSplitForItsJump) {
  const std::vector<double> mesh{0.0, 0.5, 1.0};
  // Interval 0: a jump (4 parts) and the largest error ratio, 50 (wants 3 parts, has 4);
  // interval 1: ratio 16 (wants 2), after it in error order: left for the next round.
  EXPECT_EQ(refine_mesh(mesh, {50 * 0.5e-6, 16 * 0.5e-6}, 1e-6, {0.9, 0.0}, 0.05, 1e-3, 100, 4),
            (std::vector<double>{0.0, 0.125, 0.25, 0.375, 0.5, 1.0}));
  // With interval 1 the worse one, it is refined first.
  EXPECT_EQ(refine_mesh(mesh, {10 * 0.5e-6, 16 * 0.5e-6}, 1e-6, {0.9, 0.0}, 0.05, 1e-3, 100, 4),
            (std::vector<double>{0.0, 0.125, 0.25, 0.375, 0.5, 0.75, 1.0}));
}

namespace {
// sigma grad f + J^T lambda of an NLP at z.
Eigen::VectorXd lagrangian_gradient(const NlpProblem& p, const std::vector<double>& z, const std::vector<double>& lambda) {
  Eigen::VectorXd g(p.num_variables());
  p.objective_gradient(z.data(), g.data());
  std::vector<double> jv(p.jacobian_rows().size());
  p.jacobian_values(z.data(), jv.data());
  for (std::size_t e = 0; e < jv.size(); ++e)
    g[p.jacobian_cols()[e]] += jv[e] * lambda[static_cast<std::size_t>(p.jacobian_rows()[e])];
  return g;
}

// expand() against the full problem, from first principles: the full problem's constraints at
// the expanded point are the reduced ones, with every eliminated Simpson and Hermite defect
// zero, the objectives agree, and the expanded multipliers make the full Lagrangian's gradient
// the reduced one on the kept variables and zero on the eliminated ones (but x(tf) when it is
// given, a fixed variable that Ipopt removes).
void expect_expansion_exact(const HermiteSimpson& hs, const std::vector<int>& states, std::vector<double> zfull,
                            std::mt19937_64& rng) {
  const QuadratureReduction red(hs, states);
  std::uniform_real_distribution<double> U(-1, 1);
  NlpSolution s;
  s.z = red.reduce(zfull);
  s.z_l.assign(s.z.size(), 0.0), s.z_u.assign(s.z.size(), 0.0);
  s.lambda.resize(static_cast<std::size_t>(red.num_constraints()));
  for (double& v : s.lambda) v = U(rng);
  const NlpSolution f = red.expand(s);
  ASSERT_EQ(f.z.size(), static_cast<std::size_t>(hs.num_variables()));
  std::vector<double> g(static_cast<std::size_t>(hs.num_constraints())), gr(static_cast<std::size_t>(red.num_constraints()));
  hs.constraints(f.z.data(), g.data());
  red.constraints(s.z.data(), gr.data());
  std::vector<char> eliminated_row(g.size(), 0), eliminated_var(f.z.size(), 0);
  const int N = hs.intervals();
  for (int q : states)
    for (int k = 0; k <= N; ++k) {
      eliminated_var[static_cast<std::size_t>(hs.ix(k) + q)] = 1;
      if (k == N) break;
      eliminated_row[static_cast<std::size_t>(hs.row_simpson(k) + q)] = 1;
      if (hs.separated())
        eliminated_row[static_cast<std::size_t>(hs.row_hermite(k) + q)] = 1, eliminated_var[static_cast<std::size_t>(hs.im(k) + q)] = 1;
    }
  // A given final value stays exact (its bound), and the end row's residual sits in the last
  // Simpson defect: the end row (its last rows, in state order) minus the bound.
  std::vector<double> zl(f.z.size()), zu(f.z.size()), gl(g.size()), gu(g.size());
  hs.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  std::vector<double> last_defect(g.size(), 0.0);
  std::size_t r = gr.size();
  for (auto q = states.rbegin(); q != states.rend(); ++q) {
    const auto iN = static_cast<std::size_t>(hs.ix(N) + *q);
    if (zl[iN] != zu[iN]) continue;
    --r;
    EXPECT_EQ(f.z[iN], zu[iN]);
    last_defect[static_cast<std::size_t>(hs.row_simpson(N - 1) + *q)] = zu[iN] - gr[r];
  }
  const std::size_t kept = r;
  r = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (eliminated_row[i]) {
      EXPECT_NEAR(g[i], last_defect[i], 1e-12 * (1 + std::abs(last_defect[i]))) << "eliminated row " << i;
    } else {
      EXPECT_EQ(g[i], gr[r]) << "row " << i;
      ++r;
    }
  }
  EXPECT_EQ(r, kept);
  EXPECT_NEAR(hs.objective(f.z.data()), red.objective(s.z.data()), 1e-12 * (1 + std::abs(red.objective(s.z.data()))));
  const Eigen::VectorXd Lf = lagrangian_gradient(hs, f.z, f.lambda), Lr = lagrangian_gradient(red, s.z, s.lambda);
  std::size_t v = 0;
  for (std::size_t i = 0; i < f.z.size(); ++i) {
    if (!eliminated_var[i]) {
      EXPECT_NEAR(Lf[static_cast<Eigen::Index>(i)], Lr[static_cast<Eigen::Index>(v)], 1e-10 * (1 + std::abs(Lr[static_cast<Eigen::Index>(v)])))
          << "variable " << i;
      ++v;
    } else if (zl[i] != zu[i]) {
      EXPECT_NEAR(Lf[static_cast<Eigen::Index>(i)], 0.0, 1e-10) << "eliminated variable " << i;
    }
  }
}
}  // namespace

TEST(QuadratureReduction, QuadratureStatesAreThoseNothingReads) {
  VehicleParams p;
  const LanderModel m(p);
  OcpSpec spec = lander_spec(m);
  EXPECT_EQ(quadrature_states(m, spec), std::vector<int>{LanderModel::kX});
  spec.x_hi[LanderModel::kX] = 1e6;  // bounded: its node values are variables again
  EXPECT_TRUE(quadrature_states(m, spec).empty());
  spec = lander_spec(m);
  spec.x0[LanderModel::kX] = NAN;  // free start
  EXPECT_TRUE(quadrature_states(m, spec).empty());
  spec = lander_spec(m);
  spec.path = std::make_shared<TestPath>();  // reads h, vx, m and theta, not x
  EXPECT_EQ(quadrature_states(m, spec), std::vector<int>{LanderModel::kX});
  const Lander3dModel m3(p);
  EXPECT_EQ(quadrature_states(m3, bearing_ocp_spec(m3, 1.0, Eigen::Vector3d(30, 0, 0))),
            (std::vector<int>{Lander3dModel::kX, Lander3dModel::kY}));
  // Not a quadrature state, or out of order: refused.
  const HermiteSimpson hs(m, lander_spec(m), {0.0, 0.5, 1.0});
  EXPECT_THROW(QuadratureReduction(hs, {LanderModel::kH}), InvalidParameter);
  EXPECT_THROW(QuadratureReduction(hs, {LanderModel::kVx}), InvalidParameter);
  EXPECT_THROW(QuadratureReduction(hs, {}), InvalidParameter);
  EXPECT_THROW(QuadratureReduction(hs, {7}), InvalidParameter);
}

TEST(QuadratureReduction, ExpansionIsExactOnThePlanarAndThe3dLander) {
  std::mt19937_64 rng(5);
  for (AttitudeFuel fuel : {AttitudeFuel::kAbsolute, AttitudeFuel::kSigned}) {
    VehicleParams p;
    p.attitude_fuel = fuel;
    const LanderModel m(p);
    for (HermiteSimpsonForm form : {HermiteSimpsonForm::kSeparated, HermiteSimpsonForm::kCompressed})
      for (const bool given_end : {false, true}) {
        OcpSpec spec = lander_spec(m);
        if (given_end) spec.xf[LanderModel::kX] = 5000.0;
        const HermiteSimpson hs(m, spec, {0.0, 0.1, 0.35, 0.4, 0.8, 1.0}, {0.35}, form);
        expect_expansion_exact(hs, {LanderModel::kX}, random_point(hs, rng), rng);
      }
    // The 3-D lander along a crossrange bearing: x' free and weighted, y'(tf) = 0 given.
    const Lander3dModel m3(p);
    const OcpSpec s3 = bearing_ocp_spec(m3, units::kPi / 2, Eigen::Vector3d(30, 0, 0));
    const HermiteSimpson hs3(m3, s3, {0.0, 0.2, 0.5, 0.9, 1.0});
    std::uniform_real_distribution<double> U(-1, 1);
    std::vector<double> z(static_cast<std::size_t>(hs3.num_variables()));
    for (double& v : z) v = U(rng);
    for (int k = 0; k <= hs3.intervals(); ++k) {
      z[static_cast<std::size_t>(hs3.ix(k) + Lander3dModel::kM)] = 2.5 + U(rng);
      if (k < hs3.intervals()) z[static_cast<std::size_t>(hs3.im(k) + Lander3dModel::kM)] = 2.5 + U(rng);
    }
    z[static_cast<std::size_t>(hs3.itf())] = 2.0 + U(rng);
    expect_expansion_exact(hs3, {Lander3dModel::kX, Lander3dModel::kY}, z, rng);
  }
}

// The pattern pass's deduplication against a std::map on random contributions: the unique
// entries in (row, column) order, and each contribution's slot.
TEST(Assembly, DedupeMatchesAMapOfTheEntries) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::uniform_int_distribution<int> row(0, 1 + trial * 5), col(0, 1 + trial * 3);
    std::vector<std::pair<int, int>> rc(static_cast<std::size_t>(50 + trial * 40));
    for (auto& e : rc) e = {row(rng), col(rng)};
    std::vector<int> rows, cols, slot;
    dedupe(rc, rows, cols, slot);
    std::map<std::pair<int, int>, int> ref;
    for (const auto& e : rc) ref.emplace(e, 0);
    int k = 0;
    for (auto& [e, s] : ref) s = k++;
    ASSERT_EQ(rows.size(), ref.size());
    ASSERT_EQ(cols.size(), ref.size());
    k = 0;
    for (const auto& [e, s] : ref) {
      EXPECT_EQ(rows[static_cast<std::size_t>(k)], e.first);
      EXPECT_EQ(cols[static_cast<std::size_t>(k)], e.second);
      ++k;
    }
    ASSERT_EQ(slot.size(), rc.size());
    for (std::size_t i = 0; i < rc.size(); ++i) EXPECT_EQ(slot[i], ref.at(rc[i]));
  }
  std::vector<int> rows, cols, slot;
  EXPECT_THROW(dedupe({{-1, 0}}, rows, cols, slot), std::invalid_argument);
  dedupe({}, rows, cols, slot);
  EXPECT_TRUE(rows.empty() && cols.empty() && slot.empty());
}
