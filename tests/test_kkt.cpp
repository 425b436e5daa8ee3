// The structured KKT solver against MUMPS and against known inertia, on KKT systems of the
// collocation pattern (the reach transcription's own Jacobian and Hessian at random points),
// through its C++ core and through the Pardiso ABI that Ipopt calls.
#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

#include "kkt/mumps_ldlt.hpp"
#include "kkt/stage_ldlt.hpp"
#include "kkt/thread_choice.hpp"
#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/collocation/quadrature_reduction.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/kkt/structured_kkt.h"
#include "lunarsite/nlp/kkt_layout.hpp"
#include "lunarsite/reach.hpp"
#include "kkt_cores.hpp"
#include "reach_kkt.hpp"

extern "C" void dsytf2_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, int* info,
                        std::size_t uplo_len);

namespace lunarsite {
namespace {

using test_support::Csr;
using test_support::Kkt;
using test_support::reach_kkt;
using test_support::to_csr;

Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

double relative_residual(const Eigen::MatrixXd& a, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  const double anorm = a.cwiseAbs().rowwise().sum().maxCoeff();
  return (b - a * x).lpNorm<Eigen::Infinity>() / (anorm * x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
}

// MUMPS's inertia from an independent factorisation.
int mumps_negative(const Csr& c) {
  kkt::MumpsLdlt m;
  EXPECT_EQ(m.analyse(c.n, c.ptr.data(), c.col.data()), "");
  EXPECT_EQ(m.factor(c.val.data()), kkt::FactorStatus::kOk);
  return m.negative_eigenvalues();
}

}  // namespace

TEST(KktLayout, IpoptOrderDropsFixedVariablesAndPutsEachDefectWithItsState) {
  const LanderModel model{VehicleParams{}};
  HermiteSimpson hs(model, reach_ocp_spec(model), {0.0, 0.5, 1.0}, {}, HermiteSimpsonForm::kSeparated);
  const std::vector<int> st = ipopt_kkt_stages(hs);
  std::vector<double> zl(static_cast<std::size_t>(hs.num_variables())), zu(zl.size());
  std::vector<double> gl(static_cast<std::size_t>(hs.num_constraints())), gu(gl.size());
  hs.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  int fixed = 0;
  for (std::size_t i = 0; i < zl.size(); ++i) fixed += zl[i] == zu[i];
  ASSERT_EQ(static_cast<int>(st.size()), hs.num_variables() - fixed + hs.num_constraints());
  EXPECT_EQ(st[st.size() - static_cast<std::size_t>(hs.num_constraints()) - 1], -1);  // tf, the last variable
  // Constraint rows: interval k's Simpson and Hermite rows go to stage k + 1, with the end node
  // and the midpoint state they define.
  const std::size_t c0 = st.size() - static_cast<std::size_t>(hs.num_constraints());
  const auto nx = static_cast<std::size_t>(model.nx());
  for (std::size_t r = 0; r < 2 * nx; ++r) {
    EXPECT_EQ(st[c0 + r], 1);
    EXPECT_EQ(st[c0 + 2 * nx + r], 2);
  }
  // Variables: node k's state and control in stage k, interval k's midpoint state in stage k + 1.
  std::vector<int> vs, cs;
  ASSERT_TRUE(hs.stages(vs, cs));
  for (int i = 0; i < model.nx(); ++i) {
    EXPECT_EQ(vs[static_cast<std::size_t>(hs.ix(1) + i)], 1);
    EXPECT_EQ(vs[static_cast<std::size_t>(hs.im(0) + i)], 1);
    EXPECT_EQ(vs[static_cast<std::size_t>(hs.im(1) + i)], 2);
  }
  for (int j = 0; j < model.nu(); ++j) EXPECT_EQ(vs[static_cast<std::size_t>(hs.iu(1) + j)], 1);
}

// With that layout a stage couples forward only through its node's free state and control, in
// both forms: the structured solver's Schur update solves for those rows (and the border) only.
TEST(KktLayout, EachStageCouplesForwardThroughItsNodeOnly) {
  const LanderModel model{VehicleParams{}};
  for (const auto form : {HermiteSimpsonForm::kSeparated, HermiteSimpsonForm::kCompressed}) {
    const Kkt k = reach_kkt(12, 3, 0, 1e-9, 1e4, AttitudeFuel::kAbsolute, form);
    kkt::StageLdlt s;
    ASSERT_EQ(s.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.stage.data(), {}), "");
    ASSERT_EQ(s.stages(), 13);
    for (int i = 1; i + 1 < s.stages(); ++i) EXPECT_EQ(s.forward_rows(i), model.nx() + model.nu()) << "stage " << i;
    EXPECT_EQ(s.forward_rows(s.stages() - 1), 0);
  }
}

// The split layout (docs/kkt-solver.md, "Split elimination"): the middle at node N/2; before it
// each interval with its end node, from it on with its start node, the last node with the last
// interval and its free downrange in the border. Every trailing group after the middle then has full row rank, and the backward
// chain couples back through the rows of one interval and forward through one node.
TEST(KktLayout, SplitLayoutGroupsTheIntervalsAfterTheMiddleWithTheirStartNode) {
  const LanderModel model{VehicleParams{}};
  std::vector<double> mesh;
  for (int k = 0; k <= 10; ++k) mesh.push_back(k / 10.0);
  HermiteSimpson hs(model, reach_ocp_spec(model), mesh, {}, HermiteSimpsonForm::kSeparated);
  std::vector<int> vs, cs;
  int middle = -1;
  ASSERT_TRUE(hs.split_stages(vs, cs, middle));
  EXPECT_EQ(middle, 5);
  const int nx = model.nx();
  // The downrange, free at the end and read by nothing, is a quadrature: its final value goes
  // to the border (else every trailing group would be singular).
  const std::vector<int> quad = quadrature_states(model, reach_ocp_spec(model));
  ASSERT_EQ(quad, std::vector<int>{LanderModel::kX});
  for (int k = 0; k <= 10; ++k)
    for (int i = 0; i < nx; ++i)
      EXPECT_EQ(vs[static_cast<std::size_t>(hs.ix(k) + i)], k < 10 ? k : i == LanderModel::kX ? -1 : 9) << "node " << k;
  for (int k = 0; k < 10; ++k) {
    const int stage = k < 5 ? k + 1 : k;
    for (int i = 0; i < nx; ++i) EXPECT_EQ(vs[static_cast<std::size_t>(hs.im(k) + i)], stage) << "midpoint " << k;
    for (int r = 0; r < nx; ++r) EXPECT_EQ(cs[static_cast<std::size_t>(hs.row_simpson(k) + r)], stage) << "interval " << k;
  }
  // The stages as the solver sees them (Ipopt's rows): the middle holds node 5 and intervals 4
  // and 5; with a short mesh there is no middle.
  const Kkt k = reach_kkt(10, 3, 0, 1e-9, 1e4, AttitudeFuel::kAbsolute);
  kkt::StageLdltOptions o;
  o.middle = k.middle;
  kkt::StageLdlt s;
  ASSERT_EQ(s.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.split_stage.data(), o), "");
  EXPECT_EQ(s.stages(), 10);
  EXPECT_EQ(s.middle_stage(), 5);
  for (int st = 1; st < 5; ++st) EXPECT_EQ(s.forward_rows(st), model.nx() + model.nu()) << "stage " << st;
  std::vector<int> v6, c6;
  HermiteSimpson short_hs(model, reach_ocp_spec(model), {0.0, 0.25, 0.5, 0.75, 1.0}, {}, HermiteSimpsonForm::kSeparated);
  ASSERT_TRUE(short_hs.split_stages(v6, c6, middle));
  EXPECT_EQ(middle, -1);
}

// Compressed: no midpoint states; each interval's Simpson rows and midpoint-bound rows (with
// their slacks) go with the node they end at.
TEST(KktLayout, CompressedFormPutsEachIntervalsRowsAndSlacksWithItsEndNode) {
  const LanderModel model{VehicleParams{}};
  HermiteSimpson hs(model, reach_ocp_spec(model), {0.0, 0.5, 1.0}, {}, HermiteSimpsonForm::kCompressed);
  const std::vector<int> st = ipopt_kkt_stages(hs);
  std::vector<double> zl(static_cast<std::size_t>(hs.num_variables())), zu(zl.size());
  std::vector<double> gl(static_cast<std::size_t>(hs.num_constraints())), gu(gl.size());
  hs.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  int fixed = 0, ineq = 0;
  for (std::size_t i = 0; i < zl.size(); ++i) fixed += zl[i] == zu[i];
  for (std::size_t r = 0; r < gl.size(); ++r) ineq += gl[r] != gu[r];
  const int nbm = static_cast<int>(hs.midpoint_bounded_states().size());
  ASSERT_EQ(nbm, 4);  // h, m, theta, q
  ASSERT_EQ(ineq, 2 * nbm);
  ASSERT_EQ(hs.num_variables(), 3 * (7 + model.nu()) + 1);
  const int nfree = hs.num_variables() - fixed;
  ASSERT_EQ(static_cast<int>(st.size()), nfree + ineq + hs.num_constraints());
  // Slacks: interval 0's to stage 1, interval 1's to stage 2; then the equality rows (Simpson),
  // then the inequality rows in the same order as their slacks.
  for (int q = 0; q < ineq; ++q) {
    EXPECT_EQ(st[static_cast<std::size_t>(nfree + q)], q < nbm ? 1 : 2);
    EXPECT_EQ(st[static_cast<std::size_t>(nfree + ineq + 2 * 7 + q)], q < nbm ? 1 : 2);
  }
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(st[static_cast<std::size_t>(nfree + ineq + i)], 1);
    EXPECT_EQ(st[static_cast<std::size_t>(nfree + ineq + 7 + i)], 2);
  }
}

// Positive definite W + D_x and a full-rank J: the inertia is known, (n, m, 0).
TEST(StageLdlt, KnownInertiaAndResidualOnReachKktSystems) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const auto form = seed % 2 ? HermiteSimpsonForm::kSeparated : HermiteSimpsonForm::kCompressed;
    const Kkt k = reach_kkt(12, seed, 0, 1e-9, 1e4, AttitudeFuel::kAbsolute, form);
    kkt::StageLdlt s;
    ASSERT_EQ(s.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.stage.data(), {}), "");
    EXPECT_GT(s.stages(), 12);
    ASSERT_EQ(s.factor(k.a.val.data()), kkt::FactorStatus::kOk) << s.detail();
    EXPECT_EQ(s.inertia().positive, k.primal);
    EXPECT_EQ(s.inertia().negative, k.dual);
    EXPECT_EQ(s.inertia().zero, 0);
    const Eigen::VectorXd b = random_vector(k.a.n, seed);
    Eigen::VectorXd x = b;
    s.solve(x.data());
    // Block elimination with pivoting inside the stages only: a backward error of about
    // eps cond(S_k). The Pardiso layer refines to its tolerance (next tests), Ipopt refines too.
    EXPECT_LT(relative_residual(k.a.dense(), x, b), 1e-10);
  }
}

// small_product sums each entry as Eigen's general product does, to the bit (the elimination's
// products were Eigen's until December 23; their bits steer the hard vehicles' refinement), on
// every shape it takes (small_product_sums_as_eigen), A and B plain or transposed, with zeros and
// signed zeros among the entries, and into a result with a leading dimension of its own.
TEST(StageLdlt, SmallProductSumsAsEigensProductToTheBit) {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd;
  std::uniform_int_distribution<int> size(0, 30);
  std::vector<double> pack;
  int shapes = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::Index m = 2 + size(rng) % 28, k = size(rng), n = 1 + size(rng) % 30;
    const bool at = trial % 2 == 1, bt = trial % 4 >= 2;  // operands stored transposed
    if (!kkt::small_product_sums_as_eigen(m, k, n, !at)) continue;
    Eigen::MatrixXd a(m, k), b(k, n);
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      for (Eigen::Index i = 0; i < a.rows(); ++i) a(i, j) = trial % 3 == 0 && (i + j) % 3 == 0 ? 0.0 : nd(rng);
    for (Eigen::Index j = 0; j < b.cols(); ++j)
      for (Eigen::Index i = 0; i < b.rows(); ++i) b(i, j) = trial % 5 == 0 && i % 4 == 1 ? -0.0 : nd(rng);
    const Eigen::MatrixXd as = at ? Eigen::MatrixXd(a.transpose()) : a, bs = bt ? Eigen::MatrixXd(b.transpose()) : b;
    Eigen::MatrixXd ref(m, n);
    if (at && bt) {
      ref.noalias() = as.transpose() * bs.transpose();
    } else if (at) {
      ref.noalias() = as.transpose() * bs;
    } else if (bt) {
      ref.noalias() = as * bs.transpose();
    } else {
      ref.noalias() = as * bs;
    }
    const Eigen::Index ldc = m + trial % 3;
    std::vector<double> c(static_cast<std::size_t>(ldc * n), 7.0);
    kkt::small_product(as.data(), at ? k : 1, at ? 1 : m, bs.data(), bt ? n : 1, bt ? 1 : k, m, k, n, c.data(), ldc,
                       pack);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double* cj = &c[static_cast<std::size_t>(j * ldc)];
      ASSERT_EQ(std::memcmp(cj, ref.col(j).data(), sizeof(double) * static_cast<std::size_t>(m)), 0)
          << "m " << m << " k " << k << " n " << n << " column " << j;
      for (Eigen::Index i = m; i < ldc; ++i) EXPECT_EQ(c[static_cast<std::size_t>(j * ldc + i)], 7.0);  // untouched
    }
    ++shapes;
  }
  EXPECT_GT(shapes, 1500);
}

// The solver's own Bunch-Kaufman against LAPACK's dsytf2 on random symmetric blocks: indefinite,
// with zero rows (2x2 pivots and interchanges), KKT-like [H J^T; J 0], and exactly singular.
TEST(StageLdlt, BunchKaufmanMatchesLapacksDsytf2) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  int two_by_two = 0, singular = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 40;
    Eigen::MatrixXd a(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i) a(i, j) = a(j, i) = nd(rng);
    const int kind = trial % 4;
    if (kind == 1) {  // KKT-like: a zero block
      for (int j = n / 2; j < n; ++j)
        for (int i = n / 2; i < n; ++i) a(i, j) = 0.0;
    } else if (kind == 2) {  // small diagonal: 2x2 pivots
      for (int i = 0; i < n; ++i) a(i, i) *= 1e-3;
    } else if (kind == 3 && n > 2) {  // exactly singular: a zero row and column
      a.row(n / 2).setZero(), a.col(n / 2).setZero();
    }
    Eigen::MatrixXd ours = a, ref = a;
    std::vector<int> p_ours(static_cast<std::size_t>(n)), p_ref(static_cast<std::size_t>(n));
    const int info_ours = kkt::bunch_kaufman_lower(ours.data(), n, p_ours.data());
    int info_ref = 0;
    dsytf2_("L", &n, ref.data(), &n, p_ref.data(), &info_ref, 1);
    ASSERT_EQ(info_ours, info_ref) << "trial " << trial;
    ASSERT_EQ(p_ours, p_ref) << "trial " << trial;
    const Eigen::MatrixXd lo = ours.triangularView<Eigen::Lower>(), lr = ref.triangularView<Eigen::Lower>();
    EXPECT_LE((lo - lr).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, lr.cwiseAbs().maxCoeff())) << "trial " << trial;
    for (int i = 0; i < n; ++i) two_by_two += p_ref[static_cast<std::size_t>(i)] < 0;
    singular += info_ref != 0;
  }
  EXPECT_GT(two_by_two, 50);  // the cases above exercise both pivot kinds ...
  EXPECT_GT(singular, 10);    // ... and the zero pivot
}

// Two 1x1 pivot steps in one pass over the trailing block (bunch_kaufman_lower's `fuse`) give the
// factor and the pivots of one step at a time, bit for bit: random blocks, KKT-like ones, small
// diagonals (2x2 pivots and interchanges between the fused steps), exact zeros in the columns
// (the steps' skips), a NaN, and exactly singular blocks.
TEST(StageLdlt, BunchKaufmanFusedStepsAreTheStepsToTheBit) {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd;
  std::uniform_int_distribution<int> coin(0, 3);
  int fused_pairs = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 50;
    Eigen::MatrixXd a(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i) a(i, j) = a(j, i) = nd(rng) * (1.0 + 10.0 * (i == j));
    const int kind = trial % 5;
    if (kind == 1) {  // KKT-like: a zero block
      for (int j = n / 2; j < n; ++j)
        for (int i = n / 2; i < n; ++i) a(i, j) = 0.0;
    } else if (kind == 2) {  // small diagonal: 2x2 pivots
      for (int i = 0; i < n; ++i) a(i, i) *= 1e-3;
    } else if (kind == 3) {  // sparse: exact zeros (and a signed one) skip columns in either step
      for (int j = 0; j < n; ++j)
        for (int i = j + 1; i < n; ++i)
          if (coin(rng) != 0) a(i, j) = a(j, i) = coin(rng) == 0 ? -0.0 : 0.0;
    } else if (kind == 4 && n > 3) {  // a NaN, or a zero row and column
      if (trial % 2) a(n - 1, n / 2) = a(n / 2, n - 1) = std::numeric_limits<double>::quiet_NaN();
      else a.row(n / 2).setZero(), a.col(n / 2).setZero();
    }
    Eigen::MatrixXd f = a, p = a;
    std::vector<int> pf(static_cast<std::size_t>(n)), pp(static_cast<std::size_t>(n));
    const int info_f = kkt::bunch_kaufman_lower(f.data(), n, pf.data(), true);
    const int info_p = kkt::bunch_kaufman_lower(p.data(), n, pp.data(), false);
    ASSERT_EQ(info_f, info_p) << "trial " << trial;
    ASSERT_EQ(pf, pp) << "trial " << trial;
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i)
        ASSERT_EQ(std::memcmp(&f(i, j), &p(i, j), sizeof(double)), 0) << "trial " << trial << " (" << i << ", " << j << ")";
    for (int k = 0; k + 2 < n; ++k) fused_pairs += pp[static_cast<std::size_t>(k)] > 0 && pp[static_cast<std::size_t>(k) + 1] == k + 2;
  }
  EXPECT_GT(fused_pairs, 1000);  // consecutive 1x1 pivots without an interchange: the fused case
}

TEST(StageLdlt, RefusesPatternsThatSkipAStage) {
  // Rows 0, 1, 2 in stages 0, 1, 2; an entry couples 0 and 2.
  const Csr c = to_csr(3, {{{0, 0}, 1.0}, {{0, 2}, 1.0}, {{1, 1}, 1.0}, {{2, 2}, 1.0}});
  const std::vector<int> st = {0, 1, 2};
  kkt::StageLdlt s;
  EXPECT_NE(s.analyse(3, c.ptr.data(), c.col.data(), st.data(), {}).find("not neighbours"), std::string::npos);
}

TEST(StageLdlt, SingularStagePivotIsReportedNotFactorised) {
  // [[0 1] [1 0]] with one row per stage: the first pivot is 0, the matrix is not singular.
  const Csr c = to_csr(2, {{{0, 0}, 0.0}, {{0, 1}, 1.0}, {{1, 1}, 0.0}});
  const std::vector<int> st = {0, 1};
  kkt::StageLdlt s;
  ASSERT_EQ(s.analyse(2, c.ptr.data(), c.col.data(), st.data(), {}), "");
  EXPECT_EQ(s.factor(c.val.data()), kkt::FactorStatus::kSingular);
}

// The reciprocal condition estimate of a stage pivot, against the exact 1-norm condition number
// of the equilibrated block (dense inverse): a single 2x2 stage [[1 1] [1 1 + d]], whose
// equilibrated condition number grows like 4 / d.
TEST(StageLdlt, IllConditionedStagePivotIsReportedAtTheEstimatedCondition) {
  for (double d : {1e-3, 1e-6, 1e-9}) {
    const Csr c = to_csr(2, {{{0, 0}, 1.0}, {{0, 1}, 1.0}, {{1, 1}, 1.0 + d}});
    const std::vector<int> st = {0, 0};
    Eigen::Matrix2d a;
    a << 1, 1, 1, 1 + d;
    const Eigen::Vector2d sc(1.0, 1.0 / std::sqrt(1 + d));  // the solver's equilibration
    const Eigen::Matrix2d e = sc.asDiagonal() * a * sc.asDiagonal();
    const double cond = e.cwiseAbs().colwise().sum().maxCoeff() * e.inverse().cwiseAbs().colwise().sum().maxCoeff();
    for (const double margin : {0.5, 2.0}) {  // rcond_min just above and just below 1 / cond
      kkt::StageLdlt s;
      kkt::StageLdltOptions o;
      o.rcond_min = margin / cond;
      ASSERT_EQ(s.analyse(2, c.ptr.data(), c.col.data(), st.data(), o), "");
      const kkt::FactorStatus f = s.factor(c.val.data());
      EXPECT_EQ(f, margin > 1 ? kkt::FactorStatus::kIllConditioned : kkt::FactorStatus::kOk) << "d = " << d;
    }
  }
}

// A factorisation whose inertia the caller rejects leaves its condition test to
// finish_condition_test(), which gives the verdict the factorisation would have given itself;
// solve() refuses an unchecked factorisation. The same 2x2 stage as above (condition number
// about 4 / |d| = 4e6; one negative eigenvalue for d < 0), ill-conditioned at rcond_min 1e-3,
// well-conditioned at 1e-9.
TEST(StageLdlt, TheConditionTestWaitsWhenTheInertiaIsRejected) {
  for (double d : {1e-6, -1e-6}) {
    const Csr c = to_csr(2, {{{0, 0}, 1.0}, {{0, 1}, 1.0}, {{1, 1}, 1.0 + d}});
    const std::vector<int> st = {0, 0};
    const int negative = d < 0 ? 1 : 0;
    for (const double rcond_min : {1e-3, 1e-9}) {  // ill-conditioned (cond ~ 4e6), then not
      kkt::StageLdltOptions o;
      o.rcond_min = rcond_min;
      const kkt::FactorStatus verdict = rcond_min > 1e-6 ? kkt::FactorStatus::kIllConditioned : kkt::FactorStatus::kOk;
      kkt::StageLdlt now, later;
      ASSERT_EQ(now.analyse(2, c.ptr.data(), c.col.data(), st.data(), o), "");
      ASSERT_EQ(later.analyse(2, c.ptr.data(), c.col.data(), st.data(), o), "");
      EXPECT_EQ(now.factor(c.val.data(), negative), verdict) << d;  // the inertia accepted: tested now
      EXPECT_FALSE(now.condition_deferred());
      ASSERT_EQ(later.factor(c.val.data(), 1 - negative), kkt::FactorStatus::kOk) << d;  // rejected: not yet
      EXPECT_EQ(later.inertia().negative, negative);
      EXPECT_TRUE(later.condition_deferred());
      std::vector<double> b = {1.0, 2.0};
      EXPECT_THROW(later.solve(b.data()), std::logic_error);
      EXPECT_EQ(later.finish_condition_test(), verdict) << d;
      EXPECT_FALSE(later.condition_deferred());
      EXPECT_EQ(later.detail(), now.detail());
      if (verdict != kkt::FactorStatus::kOk) continue;
      std::vector<double> x = b;
      now.solve(b.data());
      later.solve(x.data());
      EXPECT_EQ(b, x);  // the same factorisation, to the bit
    }
  }
}

namespace {
// The Pardiso ABI as Ipopt's PardisoSolverInterface drives it: 1-based upper CSR, phases 11,
// 22, 33, -1, IPARM[5] = 1 (solution over the right-hand side).
struct PardisoRun {
  int error = 0, negative = -1;
  Eigen::VectorXd x;
  lunarsite_kkt_stats stats{};
};
PardisoRun run_pardiso(const Csr& c, const Eigen::VectorXd& b) {
  PardisoRun r;
  void* pt[64];
  int iparm[64];
  double dparm[64];
  const int mtype = -2, solver = 0, one = 1, msglvl = 0;
  lunarsite_kkt_pardisoinit(pt, &mtype, &solver, iparm, dparm, &r.error);
  if (r.error) return r;
  iparm[5] = 1;
  std::vector<int> ia(c.ptr), ja(c.col);
  for (int& v : ia) ++v;
  for (int& v : ja) ++v;
  lunarsite_kkt_reset_stats();
  r.x = b;
  double ddum = 0;
  int idum = 0;
  for (int phase : {11, 22, 33}) {
    lunarsite_kkt_pardiso(pt, &one, &one, &mtype, &phase, &c.n, c.val.data(), ia.data(), ja.data(), &idum, &one, iparm,
                          &msglvl, r.x.data(), &ddum, &r.error, dparm);
    if (r.error) break;
    if (phase == 22) r.negative = iparm[22];
  }
  const int release = -1;
  lunarsite_kkt_pardiso(pt, &one, &one, &mtype, &release, &c.n, c.val.data(), ia.data(), ja.data(), &idum, &one,
                        iparm, &msglvl, &ddum, &ddum, &idum, dparm);
  lunarsite_kkt_get_stats(&r.stats);
  return r;
}
lunarsite_kkt_layout layout_for(const std::vector<int>& stage) {
  lunarsite_kkt_layout l{};
  l.n = static_cast<int>(stage.size());
  l.stage = stage.data();
  l.rcond_min = 1e-14;
  l.residual_tol = 1e-10;
  l.refine_steps = 2;
  l.expected_negative = -1;
  l.middle = -1;
  l.threads = 1;
  return l;
}
}  // namespace

// Indefinite Lagrangian Hessians and barrier diagonals over 8 decades, both attitude-fuel
// models: the inertia against the dense eigenvalues (where no eigenvalue is ambiguously near
// zero) and against MUMPS; the refined residual at 1e-12; the solution against MUMPS's to
// the system's conditioning (these systems have condition numbers of 1e10 to 1e12).
TEST(PardisoAbi, InertiaResidualAndSolutionOnRandomIndefiniteReachSystems) {
  int cases = 0, structured = 0;
  for (AttitudeFuel fuel : {AttitudeFuel::kAbsolute, AttitudeFuel::kSigned}) {
    for (unsigned seed = 10; seed < 30; ++seed) {
      const auto form = seed < 20 ? HermiteSimpsonForm::kSeparated : HermiteSimpsonForm::kCompressed;
      const Kkt k = reach_kkt(6 + static_cast<int>(seed % 4) * 5, seed, 8, seed % 2 ? 1e-8 : 0.0, 0.0, fuel, form);
      const Eigen::MatrixXd a = k.a.dense();
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a, Eigen::EigenvaluesOnly).eigenvalues();
      const double emax = ev.cwiseAbs().maxCoeff(), emin = ev.cwiseAbs().minCoeff();
      if (emin < 1e-12 * emax) continue;  // the sign of an eigenvalue this small is noise
      ++cases;
      const int negative = static_cast<int>((ev.array() < 0).count());
      // The layout the reach solves use: split toward the middle (when the mesh has one).
      lunarsite_kkt_layout l = layout_for(k.split_stage);
      l.middle = k.middle;
      l.residual_tol = 1e-12;
      l.refine_steps = 3;
      ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
      const Eigen::VectorXd b = random_vector(k.a.n, seed + 100);
      const PardisoRun s = run_pardiso(k.a, b);
      lunarsite_kkt_clear_layout();
      ASSERT_EQ(s.error, 0);
      structured += s.stats.structured_factorizations == 1 && s.stats.residual_fallbacks == 0;
      EXPECT_EQ(s.negative, negative) << "seed " << seed;
      EXPECT_EQ(mumps_negative(k.a), negative) << "seed " << seed;
      EXPECT_LE(relative_residual(a, s.x, b), 1e-12) << "seed " << seed;
      Eigen::VectorXd xm = b;
      kkt::MumpsLdlt m;
      ASSERT_EQ(m.analyse(k.a.n, k.a.ptr.data(), k.a.col.data()), "");
      ASSERT_EQ(m.factor(k.a.val.data()), kkt::FactorStatus::kOk);
      ASSERT_TRUE(m.solve(xm.data()));
      // Forward error: at most the condition number times the backward errors.
      const double bound = 100 * emax / emin * (relative_residual(a, s.x, b) + relative_residual(a, xm, b));
      EXPECT_LT((s.x - xm).lpNorm<Eigen::Infinity>() / xm.lpNorm<Eigen::Infinity>(), bound) << "seed " << seed;
    }
  }
  EXPECT_GE(cases, 20);
  EXPECT_GE(structured, cases - 4);  // the stage LDL^T itself, not its fallback, nearly always
}

// Through the ABI with the layout's early_stop: a system of the wrong inertia reports
// expected_negative + 1 negative eigenvalues from a factorisation that stopped early, and a
// solve with it (Ipopt never asks for one when it tests the inertia) completes the
// factorisation first: the solution of the system, refined to the tolerance.
TEST(PardisoAbi, AnEarlyStoppedFactorisationReportsTooManyNegativeEigenvaluesAndStillSolves) {
  int cases = 0;
  for (unsigned seed = 60; seed < 84 && cases < 4; ++seed) {
    const double delta_w = seed % 4 == 0 ? 0.0 : std::pow(10.0, -static_cast<double>(seed % 7));
    const Kkt k = reach_kkt(16 + static_cast<int>(seed % 5) * 4, seed, static_cast<double>(seed % 3) * 2, 0.0, delta_w,
                            seed % 2 ? AttitudeFuel::kAbsolute : AttitudeFuel::kSigned);
    kkt::StageLdlt whole;
    kkt::StageLdltOptions o;
    o.middle = k.middle;
    o.early_stop = false;
    ASSERT_EQ(whole.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.split_stage.data(), o), "");
    if (whole.factor(k.a.val.data(), k.dual) != kkt::FactorStatus::kOk || whole.inertia().negative == k.dual) continue;
    lunarsite_kkt_layout l = layout_for(k.split_stage);
    l.middle = k.middle;
    l.expected_negative = k.dual;
    l.early_stop = 1;
    ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
    const Eigen::VectorXd b = random_vector(k.a.n, seed);
    const PardisoRun s = run_pardiso(k.a, b);
    lunarsite_kkt_clear_layout();
    ASSERT_EQ(s.error, 0);
    if (s.stats.early_stops == 0) continue;  // proven only at the end: the whole factorisation
    ++cases;
    EXPECT_EQ(s.negative, k.dual + 1) << "seed " << seed;
    EXPECT_EQ(s.stats.mumps_factorizations, 0);
    EXPECT_LE(relative_residual(k.a.dense(), s.x, b), 1e-10) << "seed " << seed;
  }
  EXPECT_EQ(cases, 4);
}

TEST(PardisoAbi, StructuredWithALayoutMumpsWithoutOneSameAnswer) {
  const Kkt k = reach_kkt(20, 7, 8, 1e-8, 0.0, AttitudeFuel::kAbsolute);
  const Eigen::VectorXd b = random_vector(k.a.n, 3);
  const lunarsite_kkt_layout l = layout_for(k.stage);
  ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
  const PardisoRun s = run_pardiso(k.a, b);
  lunarsite_kkt_clear_layout();
  const PardisoRun m = run_pardiso(k.a, b);
  ASSERT_EQ(s.error, 0);
  ASSERT_EQ(m.error, 0);
  EXPECT_EQ(s.stats.structured_factorizations, 1);
  EXPECT_EQ(s.stats.mumps_factorizations, 0);
  EXPECT_EQ(m.stats.structured_factorizations, 0);
  EXPECT_EQ(m.stats.mumps_factorizations, 1);
  EXPECT_NE(std::string(m.stats.last_fallback).find("no stage layout"), std::string::npos);
  EXPECT_EQ(s.negative, m.negative);
  EXPECT_EQ(s.negative, mumps_negative(k.a));
  const Eigen::MatrixXd a = k.a.dense();
  EXPECT_LT(relative_residual(a, s.x, b), 1e-12);
  EXPECT_LT(relative_residual(a, m.x, b), 1e-12);
}

TEST(PardisoAbi, APatternThatDoesNotFitFallsBackToMumps) {
  const Kkt k = reach_kkt(6, 2, 0, 1e-9, 1e4, AttitudeFuel::kAbsolute);
  std::vector<int> shuffled = k.stage;  // stages reversed in pairs: neighbours become far apart
  for (int& s : shuffled)
    if (s >= 0) s = (s % 2) * 100 + s;
  const lunarsite_kkt_layout l = layout_for(shuffled);
  ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
  const Eigen::VectorXd b = random_vector(k.a.n, 4);
  const PardisoRun r = run_pardiso(k.a, b);
  lunarsite_kkt_clear_layout();
  ASSERT_EQ(r.error, 0);
  EXPECT_EQ(r.stats.mumps_factorizations, 1);
  EXPECT_NE(std::string(r.stats.last_fallback).find("structure"), std::string::npos) << r.stats.last_fallback;
  EXPECT_EQ(r.negative, k.dual);
  EXPECT_LT(relative_residual(k.a.dense(), r.x, b), 1e-12);
}

TEST(PardisoAbi, ASingularStagePivotFallsBackToMumpsWithTheRightInertia) {
  const Csr c = to_csr(2, {{{0, 0}, 0.0}, {{0, 1}, 1.0}, {{1, 1}, 0.0}});
  const std::vector<int> st = {0, 1};
  const lunarsite_kkt_layout l = layout_for(st);
  ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
  const PardisoRun r = run_pardiso(c, Eigen::Vector2d(2.0, 3.0));
  lunarsite_kkt_clear_layout();
  ASSERT_EQ(r.error, 0);
  EXPECT_EQ(r.stats.mumps_factorizations, 1);
  EXPECT_NE(std::string(r.stats.last_fallback).find("pivot"), std::string::npos);
  EXPECT_EQ(r.negative, 1);
  EXPECT_NEAR(r.x[0], 3.0, 1e-15);
  EXPECT_NEAR(r.x[1], 2.0, 1e-15);
}

// Through the ABI: with the layout's required count, an ill-conditioned stage whose inertia is
// the required one falls back to MUMPS at once; one whose inertia Ipopt rejects is reported
// structured, with its inertia, and only a solve that follows (Ipopt's Pardiso interface makes
// none after the wrong inertia, but it is allowed) falls back, with the same note.
TEST(PardisoAbi, AnIllConditionedStageFallsBackWhenItsInertiaIsAccepted) {
  const double d = 1e-6;
  const Csr c = to_csr(2, {{{0, 0}, 1.0}, {{0, 1}, 1.0}, {{1, 1}, 1.0 + d}});
  const std::vector<int> st = {0, 0};
  for (const int required : {0, 1}) {
    lunarsite_kkt_layout l = layout_for(st);
    l.rcond_min = 1e-3;
    l.expected_negative = required;
    ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
    const PardisoRun r = run_pardiso(c, Eigen::Vector2d(2.0, 3.0));
    lunarsite_kkt_clear_layout();
    ASSERT_EQ(r.error, 0) << required;
    EXPECT_EQ(r.stats.mumps_factorizations, 1) << required;
    EXPECT_EQ(r.stats.structured_factorizations, required == 0 ? 0 : 1) << required;
    EXPECT_NE(std::string(r.stats.last_fallback).find("reciprocal condition"), std::string::npos) << r.stats.last_fallback;
    EXPECT_EQ(r.negative, required == 0 ? 0 : 2) << required;  // too few is reported as one too many
    EXPECT_NEAR(r.x[0], 2.0 - 1.0 / d, 1e-9 / d);
    EXPECT_NEAR(r.x[1], 1.0 / d, 1e-9 / d);
  }
}

TEST(PardisoAbi, ASingularMatrixIsReportedAsAZeroPivot) {
  const Csr c = to_csr(2, {{{0, 0}, 1.0}, {{0, 1}, 1.0}, {{1, 1}, 1.0}});
  const std::vector<int> st = {0, 1};
  const lunarsite_kkt_layout l = layout_for(st);
  ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
  const PardisoRun r = run_pardiso(c, Eigen::Vector2d(1.0, 1.0));
  lunarsite_kkt_clear_layout();
  EXPECT_EQ(r.error, -4);  // Ipopt: SYMSOLVER_SINGULAR, it then regularises
}

TEST(PardisoAbi, InvalidLayoutsAreRefused) {
  EXPECT_EQ(lunarsite_kkt_set_layout(nullptr), -1);
  const std::vector<int> st = {0, -2};
  const lunarsite_kkt_layout l = layout_for(st);
  EXPECT_EQ(lunarsite_kkt_set_layout(&l), -1);
  EXPECT_EQ(lunarsite_kkt_abi_version(), LUNARSITE_KKT_ABI_VERSION);
}

}  // namespace lunarsite

namespace lunarsite {
namespace {

struct Solved {
  kkt::FactorStatus status;
  kkt::Inertia inertia;
  Eigen::VectorXd x;
  int stages, middle;
  std::string detail;
};

Solved factor_and_solve(const Kkt& k, const Eigen::VectorXd& b, bool split, int threads, double spin = 2e-3) {
  kkt::StageLdltOptions o;
  o.middle = split ? k.middle : -1;
  o.threads = threads;
  o.spin_seconds = spin;
  kkt::StageLdlt s;
  const std::vector<int>& st = split ? k.split_stage : k.stage;
  EXPECT_EQ(s.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), st.data(), o), "");
  Solved r{s.factor(k.a.val.data()), s.inertia(), b, s.stages(), s.middle_stage(), s.detail()};
  if (r.status == kkt::FactorStatus::kOk) s.solve(r.x.data());
  return r;
}

}  // namespace

// The split elimination (forward from the first stage and backward from the last toward the
// middle) on the reach transcription's KKT systems: indefinite Hessians, barrier diagonals over
// 8 decades, both forms and fuel models. The same inertia as from the first stage on, and the
// same backward error (measured up to 2e-11 either way before refinement).
TEST(StageLdlt, SplitEliminationHasTheInertiaAndAccuracyOfTheOneSided) {
  int split_cases = 0;
  for (AttitudeFuel fuel : {AttitudeFuel::kAbsolute, AttitudeFuel::kSigned}) {
    for (unsigned seed = 10; seed < 30; ++seed) {
      const auto form = seed < 20 ? HermiteSimpsonForm::kSeparated : HermiteSimpsonForm::kCompressed;
      const int intervals = 6 + static_cast<int>(seed % 4) * 5;
      const Kkt k = reach_kkt(intervals, seed, 8, seed % 2 ? 1e-8 : 0.0, 0.0, fuel, form);
      const Eigen::MatrixXd a = k.a.dense();
      const Eigen::VectorXd b = random_vector(k.a.n, seed + 100);
      const Solved one = factor_and_solve(k, b, false, 1), split = factor_and_solve(k, b, true, 1);
      ASSERT_EQ(one.status, kkt::FactorStatus::kOk) << one.detail;
      ASSERT_EQ(split.status, kkt::FactorStatus::kOk) << "seed " << seed << ": " << split.detail;
      EXPECT_EQ(one.middle, one.stages - 1);
      if (intervals >= 8) {
        // A middle strictly inside (else nothing was split).
        EXPECT_GT(split.middle, 0) << "seed " << seed;
        EXPECT_LT(split.middle, split.stages - 1) << "seed " << seed;
        ++split_cases;
      }
      EXPECT_EQ(split.inertia.positive, one.inertia.positive) << "seed " << seed;
      EXPECT_EQ(split.inertia.negative, one.inertia.negative) << "seed " << seed;
      EXPECT_EQ(split.inertia.negative, mumps_negative(k.a)) << "seed " << seed;
      EXPECT_LT(relative_residual(a, split.x, b), 1e-9) << "seed " << seed;
      EXPECT_LT(relative_residual(a, one.x, b), 1e-9) << "seed " << seed;
    }
  }
  EXPECT_GE(split_cases, 30);
}

// The backward chain on a worker thread: the same factor and solution to the bit as on one
// thread, factorisation after factorisation on the same object (the worker reused), also
// when the worker sleeps between tasks (no spinning).
TEST(StageLdlt, SplitOnTwoThreadsIsTheSameToTheBitAsOnOne) {
  for (unsigned seed = 40; seed < 46; ++seed) {
    const auto form = seed % 2 ? HermiteSimpsonForm::kSeparated : HermiteSimpsonForm::kCompressed;
    const Kkt k = reach_kkt(30, seed, 6, 1e-9, 0.0, seed < 43 ? AttitudeFuel::kAbsolute : AttitudeFuel::kSigned, form);
    const Eigen::VectorXd b = random_vector(k.a.n, seed);
    const Solved ref = factor_and_solve(k, b, true, 1);
    ASSERT_EQ(ref.status, kkt::FactorStatus::kOk);
    for (double spin : {2e-3, 0.0}) {
      kkt::StageLdltOptions o;
      o.middle = k.middle, o.threads = 2, o.spin_seconds = spin;
      kkt::StageLdlt s;
      ASSERT_EQ(s.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.split_stage.data(), o), "");
      for (int rep = 0; rep < 3; ++rep) {
        ASSERT_EQ(s.factor(k.a.val.data()), kkt::FactorStatus::kOk);
        EXPECT_EQ(s.inertia().negative, ref.inertia.negative);
        EXPECT_EQ(s.inertia().positive, ref.inertia.positive);
        for (int r = 0; r < 2; ++r) {
          Eigen::VectorXd x = b;
          s.solve(x.data());
          EXPECT_EQ(std::memcmp(x.data(), ref.x.data(), sizeof(double) * static_cast<std::size_t>(x.size())), 0)
              << "seed " << seed << ", spin " << spin;
        }
      }
    }
  }
}

// The Pardiso ABI with the thread count asked of the caller before every factorisation and
// solve (lunarsite_kkt_layout::threads_now, as a footprint gives a solve the second core once it
// runs alone): factorisations and solves on one thread and on two, mixed in every order, give
// the bits of one thread, and the stats count the factorisations that ran on two.
TEST(PardisoAbi, ThreadsChosenCallByCallOnTwoThreadsAreTheSameToTheBit) {
  const test_support::PinKktCores cores(2);  // one live solve: two threads whenever asked
  const Kkt k = reach_kkt(24, 7, 6, 1e-9, 0.0, AttitudeFuel::kAbsolute, HermiteSimpsonForm::kCompressed);
  ASSERT_GE(k.middle, 0);
  std::vector<int> ia(k.a.ptr), ja(k.a.col);
  for (int& v : ia) ++v;
  for (int& v : ja) ++v;
  // Phase 11, then 4 x (phase 22 and two solves of phase 33); returns every solution.
  auto run = [&](int (*ask)(void*), void* context, lunarsite_kkt_stats& stats) {
    lunarsite_kkt_layout l = layout_for(k.split_stage);
    l.middle = k.middle;
    l.threads_now = ask, l.threads_context = context;
    EXPECT_EQ(lunarsite_kkt_set_layout(&l), 0);
    void* pt[64];
    int iparm[64], error = 0, idum = 0;
    double dparm[64], ddum = 0;
    const int mtype = -2, solver = 0, one = 1, msglvl = 0, analyse = 11, factor = 22, solve = 33, release = -1;
    lunarsite_kkt_pardisoinit(pt, &mtype, &solver, iparm, dparm, &error);
    iparm[5] = 1;
    lunarsite_kkt_reset_stats();
    std::vector<Eigen::VectorXd> xs;
    lunarsite_kkt_pardiso(pt, &one, &one, &mtype, &analyse, &k.a.n, k.a.val.data(), ia.data(), ja.data(), &idum,
                          &one, iparm, &msglvl, &ddum, &ddum, &error, dparm);
    EXPECT_EQ(error, 0);
    for (int rep = 0; rep < 4 && error == 0; ++rep) {
      lunarsite_kkt_pardiso(pt, &one, &one, &mtype, &factor, &k.a.n, k.a.val.data(), ia.data(), ja.data(), &idum,
                            &one, iparm, &msglvl, &ddum, &ddum, &error, dparm);
      for (unsigned r = 0; r < 2 && error == 0; ++r) {
        Eigen::VectorXd x = random_vector(k.a.n, 60 + r);
        lunarsite_kkt_pardiso(pt, &one, &one, &mtype, &solve, &k.a.n, k.a.val.data(), ia.data(), ja.data(), &idum,
                              &one, iparm, &msglvl, x.data(), &ddum, &error, dparm);
        xs.push_back(x);
      }
    }
    EXPECT_EQ(error, 0);
    lunarsite_kkt_pardiso(pt, &one, &one, &mtype, &release, &k.a.n, k.a.val.data(), ia.data(), ja.data(), &idum,
                          &one, iparm, &msglvl, &ddum, &ddum, &idum, dparm);
    lunarsite_kkt_get_stats(&stats);
    lunarsite_kkt_clear_layout();
    return xs;
  };
  lunarsite_kkt_stats ref_stats{}, stats{};
  const std::vector<Eigen::VectorXd> ref = run(nullptr, nullptr, ref_stats);
  ASSERT_EQ(ref.size(), 8u);
  EXPECT_EQ(ref_stats.split_factorizations, 4);
  EXPECT_EQ(ref_stats.threaded_factorizations, 0);
  for (int pattern : {0b0101, 0b1010, 0b1111, 0b0110}) {  // bit c: call c on two threads (cyclic)
    struct Ask {
      int pattern, calls = 0;
    } ask{pattern};
    const auto fn = [](void* c) {
      Ask& a = *static_cast<Ask*>(c);
      return (a.pattern >> (a.calls++ % 4)) & 1 ? 2 : 1;
    };
    const std::vector<Eigen::VectorXd> xs = run(fn, &ask, stats);
    ASSERT_EQ(xs.size(), ref.size());
    for (std::size_t q = 0; q < xs.size(); ++q)
      EXPECT_EQ(std::memcmp(xs[q].data(), ref[q].data(), sizeof(double) * static_cast<std::size_t>(xs[q].size())), 0)
          << "pattern " << pattern << ", solve " << q;
    EXPECT_EQ(ask.calls, 4 + 8);  // each factorisation and each solve asked once
    // Calls 0, 3, 6, 9 are the factorisations: on two threads where the pattern's bits 0, 3, 2, 1 are.
    int expected = 0;
    for (int c : {0, 3, 6, 9}) expected += (pattern >> (c % 4)) & 1;
    EXPECT_EQ(stats.threaded_factorizations, expected) << "pattern " << pattern;
  }
}

// Solves side by side share the process's cores: one asked for two threads runs a call on two
// only while 2 x the live solves <= the cores (lunarsite_kkt_set_cores), since the second chains
// spin between tasks. Two solves alive on two cores take one thread each; on four, two each; once
// one is released the other takes two; on one core, one. Every solution is the same to the bit.
TEST(PardisoAbi, TheSecondThreadOnlyWhileEveryLiveSolveCanHaveOne) {
  const Kkt k = reach_kkt(24, 7, 6, 1e-9, 0.0, AttitudeFuel::kAbsolute, HermiteSimpsonForm::kCompressed);
  ASSERT_GE(k.middle, 0);
  std::vector<int> ia(k.a.ptr), ja(k.a.col);
  for (int& v : ia) ++v;
  for (int& v : ja) ++v;
  lunarsite_kkt_layout l = layout_for(k.split_stage);
  l.middle = k.middle;
  l.threads = 2;
  ASSERT_EQ(lunarsite_kkt_set_layout(&l), 0);
  struct Handle {
    void* pt[64];
    int iparm[64];
    double dparm[64];
  };
  const int mtype = -2, solver = 0, one = 1, msglvl = 0;
  int idum = 0;
  double ddum = 0;
  auto call = [&](Handle& h, int phase, double* b) {
    int error = 0;
    lunarsite_kkt_pardiso(h.pt, &one, &one, &mtype, &phase, &k.a.n, k.a.val.data(), ia.data(), ja.data(), &idum, &one,
                          h.iparm, &msglvl, b ? b : &ddum, &ddum, &error, h.dparm);
    return error;
  };
  auto open = [&](Handle& h) {
    int error = 0;
    lunarsite_kkt_pardisoinit(h.pt, &mtype, &solver, h.iparm, h.dparm, &error);
    h.iparm[5] = 1;
    return error == 0 ? call(h, 11, nullptr) : error;
  };
  const Eigen::VectorXd b = random_vector(k.a.n, 17);
  std::vector<Eigen::VectorXd> xs;
  // Factorises and solves on h; returns how many factorisations ran on two threads.
  auto threaded = [&](Handle& h) {
    lunarsite_kkt_reset_stats();
    EXPECT_EQ(call(h, 22, nullptr), 0);
    Eigen::VectorXd x = b;
    EXPECT_EQ(call(h, 33, x.data()), 0);
    xs.push_back(x);
    lunarsite_kkt_stats s{};
    lunarsite_kkt_get_stats(&s);
    EXPECT_EQ(s.split_factorizations, 1);
    return s.threaded_factorizations;
  };
  const int before = lunarsite_kkt_live_solvers();
  Handle a{}, c{};
  ASSERT_EQ(open(a), 0);
  ASSERT_EQ(open(c), 0);
  EXPECT_EQ(lunarsite_kkt_live_solvers(), before + 2);
  {
    const test_support::PinKktCores cores(2 * (before + 2) - 1);
    EXPECT_EQ(threaded(a), 0);  // two live solves (and any before) on too few cores: one thread
  }
  {
    const test_support::PinKktCores cores(2 * (before + 2));
    EXPECT_EQ(lunarsite_kkt_cores(), 2 * (before + 2));
    EXPECT_EQ(threaded(a), 1);  // a core for each one's second chain
  }
  EXPECT_EQ(call(c, -1, nullptr), 0);  // released
  EXPECT_EQ(lunarsite_kkt_live_solvers(), before + 1);
  {
    const test_support::PinKktCores cores(2 * (before + 1));
    EXPECT_EQ(threaded(a), 1);  // alone again: two threads
  }
  {
    const test_support::PinKktCores cores(1);
    EXPECT_EQ(threaded(a), 0);
  }
  EXPECT_EQ(call(a, -1, nullptr), 0);
  EXPECT_EQ(lunarsite_kkt_live_solvers(), before);
  lunarsite_kkt_clear_layout();
  ASSERT_EQ(xs.size(), 4u);
  for (std::size_t q = 1; q < xs.size(); ++q)
    EXPECT_EQ(std::memcmp(xs[q].data(), xs[0].data(), sizeof(double) * static_cast<std::size_t>(b.size())), 0) << q;
  EXPECT_GE(lunarsite_kkt_cores(), 1);  // back to the process's own
}

// A deferred condition test on a split elimination (the backward chain's share on the worker
// thread with two): the same solution to the bit as a factorisation that tested at once.
TEST(StageLdlt, ADeferredConditionTestOnOneThreadAndTwoGivesTheSameSolution) {
  const Kkt k = reach_kkt(20, 5, 8, 1e-8, 0.0, AttitudeFuel::kAbsolute);
  const Eigen::VectorXd b = random_vector(k.a.n, 9);
  const Solved now = factor_and_solve(k, b, true, 1);
  ASSERT_EQ(now.status, kkt::FactorStatus::kOk) << now.detail;
  ASSERT_LT(now.middle + 1, now.stages);  // split
  for (int threads : {1, 2}) {
    kkt::StageLdltOptions o;
    o.middle = k.middle;
    o.threads = threads;
    kkt::StageLdlt s;
    ASSERT_EQ(s.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.split_stage.data(), o), "");
    ASSERT_EQ(s.factor(k.a.val.data(), now.inertia.negative + 1), kkt::FactorStatus::kOk);
    EXPECT_TRUE(s.condition_deferred());
    EXPECT_EQ(s.inertia().negative, now.inertia.negative);
    EXPECT_EQ(s.finish_condition_test(), kkt::FactorStatus::kOk) << s.detail();
    Eigen::VectorXd x = b;
    s.solve(x.data());
    EXPECT_EQ(std::memcmp(x.data(), now.x.data(), sizeof(double) * static_cast<std::size_t>(x.size())), 0) << threads;
  }
}

// Stopping a factorisation the caller will reject (StageLdltOptions::early_stop,
// docs/kkt-solver.md): on the reach transcription's KKT systems with Hessians of every sign
// (random multipliers, barrier diagonals over 0-4 decades, delta_w 0 or 1e-6 to 1, delta_c 0
// or 1e-9), both forms, one-sided and split, on one thread and two. A factorisation stops only
// when the whole one has a wrong inertia, then reports required + 1 negative eigenvalues and
// cannot solve; one that does not stop is the whole factorisation to the bit. And it does stop:
// on most of the systems the whole factorisation rejects, before its end.
TEST(StageLdlt, AFactorisationStopsEarlyOnlyOnAProvenWrongInertiaOnOneThreadAndOnTwoThreads) {
  int wrong = 0, stopped = 0, right = 0;
  for (unsigned seed = 60; seed < 84; ++seed) {
    const auto form = seed % 3 == 0 ? HermiteSimpsonForm::kCompressed : HermiteSimpsonForm::kSeparated;
    const double delta_w = seed % 4 == 0 ? 0.0 : std::pow(10.0, -static_cast<double>(seed % 7));
    const double delta_c = seed % 5 == 0 ? 1e-9 : 0.0;  // then no row has a zero diagonal: no stop
    const Kkt k = reach_kkt(16 + static_cast<int>(seed % 5) * 4, seed, static_cast<double>(seed % 3) * 2, delta_c, delta_w,
                            seed % 2 ? AttitudeFuel::kAbsolute : AttitudeFuel::kSigned, form);
    const Eigen::VectorXd b = random_vector(k.a.n, seed);
    for (const bool split : {false, true}) {
      for (const int threads : {1, 2}) {
        if (!split && threads == 2) continue;
        kkt::StageLdltOptions o;
        o.middle = split ? k.middle : -1;
        o.threads = threads;
        const std::vector<int>& st = split ? k.split_stage : k.stage;
        kkt::StageLdlt whole, early;
        o.early_stop = false;
        ASSERT_EQ(whole.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), st.data(), o), "");
        o.early_stop = true;
        ASSERT_EQ(early.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), st.data(), o), "");
        const kkt::FactorStatus fw = whole.factor(k.a.val.data(), k.dual);
        const kkt::FactorStatus fe = early.factor(k.a.val.data(), k.dual);
        ASSERT_EQ(fw, kkt::FactorStatus::kOk) << "seed " << seed << ": " << whole.detail();
        ASSERT_EQ(fe, kkt::FactorStatus::kOk) << "seed " << seed << ": " << early.detail();
        EXPECT_FALSE(whole.stopped());
        const bool rejected = whole.inertia().negative != k.dual || whole.inertia().zero != 0;
        if (early.stopped()) {
          EXPECT_TRUE(rejected) << "seed " << seed << " split " << split << ": stopped on an inertia the caller accepts";
          EXPECT_EQ(early.inertia().negative, k.dual + 1);
          EXPECT_EQ(early.inertia().positive, k.a.n - k.dual - 1);
          EXPECT_FALSE(early.condition_deferred());
          std::vector<double> x(b.data(), b.data() + b.size());
          EXPECT_THROW(early.solve(x.data()), std::logic_error);
          ++stopped;
        } else {
          EXPECT_EQ(early.inertia().negative, whole.inertia().negative) << "seed " << seed;
          EXPECT_EQ(early.inertia().positive, whole.inertia().positive) << "seed " << seed;
          ASSERT_EQ(early.finish_condition_test(), whole.finish_condition_test()) << "seed " << seed;
          if (whole.detail().empty()) {
            Eigen::VectorXd xw = b, xe = b;
            whole.solve(xw.data());
            early.solve(xe.data());
            EXPECT_EQ(xw, xe) << "seed " << seed;  // the whole factorisation, to the bit
          }
        }
        (rejected ? wrong : right) += 1;
      }
    }
  }
  EXPECT_GE(right, 10);  // both kinds of system are among them
  EXPECT_GE(wrong, 20);
  EXPECT_GE(stopped, wrong / 2) << stopped << " of " << wrong << " rejected factorisations stopped early";
}

// A singular pivot in the backward chain is reported, naming its stage, on one thread and two.
TEST(StageLdlt, ASingularPivotInTheBackwardChainIsReported) {
  Kkt k = reach_kkt(20, 3, 0, 1e-9, 1e4, AttitudeFuel::kAbsolute);
  kkt::StageLdltOptions o;
  o.middle = k.middle;
  kkt::StageLdlt probe;
  ASSERT_EQ(probe.analyse(k.a.n, k.a.ptr.data(), k.a.col.data(), k.split_stage.data(), o), "");
  // Zero every entry of the rows and columns of the last stage: its pivot block is then zero.
  const int last = *std::max_element(k.split_stage.begin(), k.split_stage.end());
  for (int i = 0; i < k.a.n; ++i)
    for (int p = k.a.ptr[static_cast<std::size_t>(i)]; p < k.a.ptr[static_cast<std::size_t>(i) + 1]; ++p)
      if (k.split_stage[static_cast<std::size_t>(i)] == last || k.split_stage[static_cast<std::size_t>(k.a.col[static_cast<std::size_t>(p)])] == last)
        k.a.val[static_cast<std::size_t>(p)] = 0.0;
  for (int threads : {1, 2}) {
    const Solved r = factor_and_solve(k, random_vector(k.a.n, 1), true, threads);
    EXPECT_EQ(r.status, kkt::FactorStatus::kSingular) << threads;
    EXPECT_NE(r.detail.find("stage " + std::to_string(r.stages - 1)), std::string::npos) << r.detail;
  }
}

}  // namespace lunarsite

// ThreadChoice on synthetic times (src/kkt/thread_choice.hpp): probes of four factorisations (two on
// two threads, two on one) at a process's first factorisation and once per period after it; two
// threads only where they took at most 95 % of one thread's time; a period twice as long after each
// choice of one thread (to 1024), back to 64 after a choice of two; the memory shared by solvers.
TEST(ThreadChoice, ProbesDecideAndThePeriodFollowsTheChoice) {
  using lunarsite::kkt::ThreadChoice;
  using lunarsite::kkt::ThreadChoiceMemory;
  ThreadChoiceMemory memory;
  // t1, t2: one factorisation's time on one and two threads. Returns the threads each of n
  // factorisations ran on.
  auto run = [&](ThreadChoice& c, int n, double t1, double t2) {
    std::vector<int> used;
    for (int k = 0; k < n; ++k) {
      const int t = c.next();
      used.push_back(t);
      c.record(t, t >= 2 ? t2 : t1);
    }
    return used;
  };
  ThreadChoice a(memory, 1000);
  EXPECT_EQ(run(a, 6, 1.0, 0.7), (std::vector<int>{2, 2, 1, 1, 2, 2}));  // the first probe, then two
  EXPECT_EQ(memory.period.load(), 64);
  std::vector<int> u = run(a, 62, 1.0, 0.7);  // 64 after the probe: the next one starts
  EXPECT_EQ(std::count(u.begin(), u.end(), 1), 0);
  EXPECT_EQ(run(a, 4, 1.0, 3.0), (std::vector<int>{2, 2, 1, 1}));  // others took the cores
  EXPECT_EQ(memory.choice.load(), 1);
  EXPECT_EQ(memory.period.load(), 128);
  ThreadChoice b(memory, 1999);  // a new solver goes on from what the process measured
  u = run(b, 128, 1.0, 3.0);
  EXPECT_EQ(std::count(u.begin(), u.end(), 2), 0);
  EXPECT_EQ(run(b, 4, 1.0, 3.0), (std::vector<int>{2, 2, 1, 1}));
  EXPECT_EQ(memory.period.load(), 256);
  for (int period : {512, 1024, 1024}) {
    u = run(b, memory.period.load() + 4, 1.0, 3.0);
    EXPECT_EQ(std::count(u.begin(), u.end(), 2), 2);  // only the probe's
    EXPECT_EQ(memory.period.load(), period);
  }
  // The others left: the next probe gives two threads back, and the period its shortest.
  u = run(b, 1024 + 4, 1.0, 0.7);
  EXPECT_EQ(memory.choice.load(), 2);
  EXPECT_EQ(memory.period.load(), 64);
  // One thread chosen on a matrix less than half the size of a new solver's: probed again at once.
  run(b, 4 + memory.period.load(), 1.0, 3.0);
  EXPECT_EQ(memory.choice.load(), 1);
  EXPECT_EQ(memory.n.load(), 1999);
  ThreadChoice same(memory, 3997);
  EXPECT_EQ(same.next(), 1);
  ThreadChoice larger(memory, 3998);
  EXPECT_EQ(run(larger, 5, 1.0, 0.7), (std::vector<int>{2, 2, 1, 1, 2}));
  EXPECT_EQ(memory.n.load(), 3998);
  // At the margin: 95 % of one thread's time is two threads' to keep; more is not. The faster of
  // each pair decides.
  ThreadChoiceMemory m2;
  ThreadChoice c(m2, 1000);
  for (double t : {1.3, 0.95}) c.record(c.next(), t);
  for (double t : {1.0, 1.2}) c.record(c.next(), t);
  EXPECT_EQ(m2.choice.load(), 2);
  u = run(c, 64, 1.0, 0.7);
  for (double t : {0.9501, 0.96}) c.record(c.next(), t);
  for (double t : {1.0, 1.0}) c.record(c.next(), t);
  EXPECT_EQ(m2.choice.load(), 1);
}
