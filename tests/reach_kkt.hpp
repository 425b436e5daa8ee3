#pragma once
// KKT systems of the collocation pattern, for the KKT solver's tests (test_kkt.cpp) and its
// benchmark (bench/bench_kkt.cpp): Ipopt's augmented matrix of a transcription, built from the
// transcription's own Jacobian and Hessian at a random point.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/collocation/quadrature_reduction.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/nlp/kkt_layout.hpp"
#include "lunarsite/nlp/nlp_problem.hpp"
#include "lunarsite/reach.hpp"

namespace lunarsite::test_support {

// One triangle (upper: col >= row) of a symmetric matrix in 0-based CSR.
struct Csr {
  int n = 0;
  std::vector<int> ptr, col;
  std::vector<double> val;
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int p = ptr[static_cast<std::size_t>(i)]; p < ptr[static_cast<std::size_t>(i) + 1]; ++p) {
        const int j = col[static_cast<std::size_t>(p)];
        a(i, j) += val[static_cast<std::size_t>(p)];
        if (i != j) a(j, i) += val[static_cast<std::size_t>(p)];
      }
    return a;
  }
};

inline Csr to_csr(int n, const std::map<std::pair<int, int>, double>& entries) {
  Csr c;
  c.n = n;
  c.ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const auto& [rc, v] : entries) ++c.ptr[static_cast<std::size_t>(rc.first) + 1];
  for (int i = 0; i < n; ++i) c.ptr[static_cast<std::size_t>(i) + 1] += c.ptr[static_cast<std::size_t>(i)];
  for (const auto& [rc, v] : entries) c.col.push_back(rc.second), c.val.push_back(v);  // map order = CSR order
  return c;
}

struct Kkt {
  Csr a;
  std::vector<int> stage;        // for the elimination from the first stage
  std::vector<int> split_stage;  // for the split elimination toward `middle`
  int middle = -1;
  int primal = 0, dual = 0;
};

// Ipopt's KKT matrix of a transcription (any NlpProblem with stages) at a random point near its
// initial point:
//   [ W + D_x   0      J_c^T   J_d^T ]   x  free variables
//   [ 0         D_s    0       -I    ]   s  one slack per inequality row
//   [ J_c       0     -d_c I   0     ]   c  equality rows
//   [ J_d      -I      0      -d_c I ]   d  inequality rows
// with W the Lagrangian Hessian at random multipliers and D_x, D_s barrier-like diagonals
// spanning `decades` decades (0: none). Rows ordered as Ipopt orders them; the stages from
// ipopt_kkt_stages. The separated Hermite-Simpson form has no inequality rows; the compressed
// one has its midpoint-bound rows.
inline Kkt collocation_kkt(const NlpProblem& hs, unsigned seed, double decades, double delta_c, double delta_w) {
  const int n = hs.num_variables(), m = hs.num_constraints();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> zl(static_cast<std::size_t>(n)), zu(static_cast<std::size_t>(n)), gl(static_cast<std::size_t>(m)),
      gu(static_cast<std::size_t>(m)), z(static_cast<std::size_t>(n)), lam(static_cast<std::size_t>(m));
  hs.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  hs.initial_point(z.data());
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (zl[k] != zu[k]) z[k] += 0.05 * u(rng);
  }
  for (double& l : lam) l = u(rng);
  std::vector<int> free_index(static_cast<std::size_t>(n), -1);
  int nf = 0;
  for (int i = 0; i < n; ++i)
    if (zl[static_cast<std::size_t>(i)] != zu[static_cast<std::size_t>(i)]) free_index[static_cast<std::size_t>(i)] = nf++;
  std::map<std::pair<int, int>, double> e;
  auto add = [&](int r, int c, double v) {
    if (r > c) std::swap(r, c);
    e[{r, c}] += v;
  };
  std::vector<double> hv(hs.hessian_rows().size()), jv(hs.jacobian_rows().size());
  hs.hessian_values(z.data(), 1.0, lam.data(), hv.data());
  for (std::size_t q = 0; q < hv.size(); ++q) {
    const int r = free_index[static_cast<std::size_t>(hs.hessian_rows()[q])];
    const int c = free_index[static_cast<std::size_t>(hs.hessian_cols()[q])];
    if (r >= 0 && c >= 0) add(r, c, hv[q]);
  }
  // Rows of the KKT matrix: each equality row after the slacks, each inequality row after them.
  std::vector<int> ineq;
  for (int r = 0; r < m; ++r)
    if (gl[static_cast<std::size_t>(r)] != gu[static_cast<std::size_t>(r)]) ineq.push_back(r);
  const int ns = static_cast<int>(ineq.size());
  std::vector<int> row_of(static_cast<std::size_t>(m)), slack_of(static_cast<std::size_t>(m), -1);
  {
    int c = nf + ns, d = nf + ns + (m - ns), q = 0;
    for (int r = 0; r < m; ++r) {
      if (gl[static_cast<std::size_t>(r)] != gu[static_cast<std::size_t>(r)])
        row_of[static_cast<std::size_t>(r)] = d++, slack_of[static_cast<std::size_t>(r)] = nf + q++;
      else
        row_of[static_cast<std::size_t>(r)] = c++;
    }
  }
  std::uniform_real_distribution<double> expo(0, decades);
  auto barrier = [&] { return delta_w + (decades > 0 ? std::pow(10.0, expo(rng) - decades / 2) : 0.0); };
  for (int i = 0; i < nf; ++i) add(i, i, barrier());
  hs.jacobian_values(z.data(), jv.data());
  for (std::size_t q = 0; q < jv.size(); ++q) {
    const int c = free_index[static_cast<std::size_t>(hs.jacobian_cols()[q])];
    if (c >= 0) add(c, row_of[static_cast<std::size_t>(hs.jacobian_rows()[q])], jv[q]);
  }
  for (int r = 0; r < m; ++r) {
    add(row_of[static_cast<std::size_t>(r)], row_of[static_cast<std::size_t>(r)], -delta_c);
    const int sl = slack_of[static_cast<std::size_t>(r)];
    if (sl >= 0) add(sl, sl, barrier()), add(sl, row_of[static_cast<std::size_t>(r)], -1.0);
  }
  Kkt out;
  out.a = to_csr(nf + ns + m, e);
  out.stage = ipopt_kkt_stages(hs);
  out.split_stage = ipopt_kkt_stages(hs, &out.middle);
  out.primal = nf + ns, out.dual = m;
  return out;
}

// The planar reach transcription's KKT matrix on a uniform mesh of `intervals`.
inline Kkt reach_kkt(int intervals, unsigned seed, double decades, double delta_c, double delta_w, AttitudeFuel fuel,
                     HermiteSimpsonForm form = HermiteSimpsonForm::kSeparated) {
  VehicleParams p;
  p.attitude_fuel = fuel;
  const LanderModel model(p);
  const OcpSpec spec = reach_ocp_spec(model);
  std::vector<double> mesh(static_cast<std::size_t>(intervals) + 1);
  for (int k = 0; k <= intervals; ++k) mesh[static_cast<std::size_t>(k)] = double(k) / intervals;
  const HermiteSimpson hs(model, spec, mesh, {}, form);
  return collocation_kkt(hs, seed, decades, delta_c, delta_w);
}

// The benchmarks' matrix (bench/bench_kkt.cpp, bench/ab_kkt.cpp): the default vehicle's planar reach
// (compressed form unless `separated`), or the 3-D lander along 112.5 degrees from a 30 m/s
// velocity (separated: its path constraint needs it), on a uniform mesh of `intervals`, as the
// warm rounds see it (quadratures reduced) unless `full`.
inline Kkt benchmark_kkt(bool lander_3d, int intervals, bool separated = false, bool full = false) {
  const VehicleParams p;
  const LanderModel planar(p);
  const Lander3dModel lander3d(p);
  const DynamicsModel& model = lander_3d ? static_cast<const DynamicsModel&>(lander3d) : planar;
  const OcpSpec spec = lander_3d ? bearing_ocp_spec(lander3d, 1.9634954084936207, Eigen::Vector3d(30, 0, 0))
                                 : reach_ocp_spec(planar);
  std::vector<double> mesh(static_cast<std::size_t>(intervals) + 1);
  for (int k = 0; k <= intervals; ++k) mesh[static_cast<std::size_t>(k)] = double(k) / intervals;
  const HermiteSimpson hs(model, spec, mesh, {},
                          separated || lander_3d ? HermiteSimpsonForm::kSeparated : HermiteSimpsonForm::kCompressed);
  if (full) return collocation_kkt(hs, 7, 8, 0.0, 0.0);
  const QuadratureReduction reduced(hs, quadrature_states(model, spec));
  return collocation_kkt(reduced, 7, 8, 0.0, 0.0);
}

}  // namespace lunarsite::test_support
