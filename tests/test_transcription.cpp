// Derivatives of the lander model and of the Hermite-Simpson NLP against finite
// differences at random points; defects recomputed independently.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/errors.hpp"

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
  s.x0 << 0, p.h0, 0, 0, p.m0, M_PI / 2, 0;
  s.xf << NAN, 0, 0, 0, NAN, M_PI / 2, 0;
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
    if (k < hs.intervals()) z[static_cast<std::size_t>(hs.im(k) + 4)] = 2.5 + U(rng);
  }
  z.back() = 2.0 + U(rng);
  return z;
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
    Eigen::MatrixXd J(nx, nz);
    m.jacobian(z.data(), z.data() + nx, J);
    Eigen::VectorXd w(nx);
    for (int i = 0; i < nx; ++i) w[i] = U(rng);
    Eigen::MatrixXd H(nz, nz);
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
}
INSTANTIATE_TEST_SUITE_P(BothFuelModels, ModelDerivatives,
                         ::testing::Values(AttitudeFuel::kAbsolute, AttitudeFuel::kSigned));

class NlpDerivatives : public ::testing::TestWithParam<AttitudeFuel> {};

TEST_P(NlpDerivatives, JacobianAndHessianOfLagrangianMatchFiniteDifferences) {
  VehicleParams p;
  p.attitude_fuel = GetParam();
  const LanderModel m(p);
  const OcpSpec spec = lander_spec(m);
  const HermiteSimpson hs(m, spec, {0.0, 0.1, 0.35, 0.4, 0.8, 1.0});  // non-uniform mesh
  const int n = hs.num_variables(), mc = hs.num_constraints();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int rep = 0; rep < 5; ++rep) {
    std::vector<double> z = random_point(hs, rng), lam(static_cast<std::size_t>(mc));
    for (double& v : lam) v = U(rng);
    // Dense Jacobian from the sparse one.
    std::vector<double> jv(hs.jacobian_rows().size());
    hs.jacobian_values(z.data(), jv.data());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(mc, n);
    for (std::size_t e = 0; e < jv.size(); ++e) J(hs.jacobian_rows()[e], hs.jacobian_cols()[e]) += jv[e];
    std::vector<double> hv(hs.hessian_rows().size());
    hs.hessian_values(z.data(), 1.0, lam.data(), hv.data());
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
      // Hessian column: d/dz_j of J^T lambda.
      std::vector<double> jp(jv.size()), jm(jv.size());
      hs.jacobian_values(zp.data(), jp.data());
      hs.jacobian_values(zm.data(), jm.data());
      Eigen::VectorXd gradp = Eigen::VectorXd::Zero(n), gradm = Eigen::VectorXd::Zero(n);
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
}
INSTANTIATE_TEST_SUITE_P(BothFuelModels, NlpDerivatives,
                         ::testing::Values(AttitudeFuel::kAbsolute, AttitudeFuel::kSigned));

TEST(Defects, RecomputedIndependentlyFromThePhysicalTrajectory) {
  const LanderModel m(VehicleParams{});
  const OcpSpec spec = lander_spec(m);
  const HermiteSimpson hs(m, spec, {0.0, 0.2, 0.5, 1.0});
  std::mt19937_64 rng(5);
  const std::vector<double> z = random_point(hs, rng);
  std::vector<double> g(static_cast<std::size_t>(hs.num_constraints()));
  hs.constraints(z.data(), g.data());
  // Independent: physical states, physical controls, physical time step, then divide by scale.
  const CollocatedTrajectory tr = hs.trajectory(z);
  const auto& t = tr.node_times();
  for (int k = 0; k < hs.intervals(); ++k) {
    const double h = t[static_cast<std::size_t>(k) + 1] - t[static_cast<std::size_t>(k)];
    Eigen::VectorXd xk = tr.node_states().col(k), xk1 = tr.node_states().col(k + 1), xm = tr.midpoint_states().col(k);
    Eigen::VectorXd uk = tr.node_controls().col(k), uk1 = tr.node_controls().col(k + 1);
    Eigen::VectorXd um = 0.5 * (uk + uk1);
    Eigen::VectorXd fk(7), fk1(7), fm(7);
    m.f(xk.data(), uk.data(), fk.data());
    m.f(xk1.data(), uk1.data(), fk1.data());
    m.f(xm.data(), um.data(), fm.data());
    const Eigen::VectorXd S = xk1 - xk - h / 6 * (fk + 4 * fm + fk1);
    const Eigen::VectorXd H = xm - 0.5 * (xk + xk1) - h / 8 * (fk - fk1);
    for (int i = 0; i < 7; ++i) {
      EXPECT_NEAR(g[static_cast<std::size_t>(14 * k + i)], S[i] / spec.x_scale[i], 1e-9);
      EXPECT_NEAR(g[static_cast<std::size_t>(14 * k + 7 + i)], H[i] / spec.x_scale[i], 1e-9);
    }
  }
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
