#include "kkt/stage_ldlt.hpp"

#include <algorithm>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <utility>

extern "C" {
// LAPACK (Fortran ABI; gfortran passes the length of a character argument last).
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work, const int* lwork,
             int* info, std::size_t uplo_len);
}

namespace lunarsite::kkt {
namespace {

constexpr int kUnblockedRows = 64;  // blocks below this size: bunch_kaufman_lower (dsytf2's algorithm)
constexpr double kHagerMargin = 1e4;  // see StageLdlt::check_condition

// b <- F^-1 b for F = L D L^T as dsytrf("L") leaves it in `f` and `ipiv` (1-based; ipiv(k) > 0:
// a 1x1 pivot after swapping rows k and ipiv(k); ipiv(k) = ipiv(k+1) < 0: a 2x2 pivot on k, k+1
// after swapping rows k+1 and -ipiv(k)). The same arithmetic as LAPACK's dsytrs, one right-hand
// side at a time in plain loops over the factor's contiguous columns: on these 10-60 row blocks
// the reference BLAS's one-column dger/dgemv calls, and then Eigen's block expressions, cost
// more in call overhead than in arithmetic. tests/test_kkt.cpp checks the solves (residuals,
// against MUMPS and dense inverses) and the ill-conditioned fallback.
void ldlt_solve_vector(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, double* b) {
  const Eigen::Index n = f.rows();
  const double* a = f.data();
  auto col = [&](Eigen::Index k) { return a + k * n; };
  auto swap = [&](Eigen::Index i, Eigen::Index j) {
    if (i != j) std::swap(b[i], b[j]);
  };
  // L D y = b, from the first pivot down.
  for (Eigen::Index k = 0; k < n;) {
    const int p = ipiv[static_cast<std::size_t>(k)];
    if (p > 0) {
      swap(k, p - 1);
      const double* l = col(k);
      const double bk = b[k];
      for (Eigen::Index i = k + 1; i < n; ++i) b[i] -= l[i] * bk;
      b[k] = bk / l[k];
      k += 1;
    } else {
      swap(k + 1, -p - 1);
      const double *l0 = col(k), *l1 = col(k + 1);
      const double b0 = b[k], b1 = b[k + 1];
      for (Eigen::Index i = k + 2; i < n; ++i) b[i] -= l0[i] * b0 + l1[i] * b1;
      const double akm1k = l0[k + 1], akm1 = l0[k] / akm1k, ak = l1[k + 1] / akm1k;
      const double denom = akm1 * ak - 1.0;
      const double bkm1 = b0 / akm1k, bk = b1 / akm1k;
      b[k] = (ak * bkm1 - bk) / denom;
      b[k + 1] = (akm1 * bk - bkm1) / denom;
      k += 2;
    }
  }
  // L^T x = y, from the last pivot up.
  for (Eigen::Index k = n - 1; k >= 0;) {
    const int p = ipiv[static_cast<std::size_t>(k)];
    const double* l = col(k);
    double s = 0;
    for (Eigen::Index i = k + 1; i < n; ++i) s += l[i] * b[i];
    if (p > 0) {
      b[k] -= s;
      swap(k, p - 1);
      k -= 1;
    } else {
      const double* lm = col(k - 1);
      double sm = 0;
      for (Eigen::Index i = k + 1; i < n; ++i) sm += lm[i] * b[i];
      b[k] -= s;
      b[k - 1] -= sm;
      swap(k, -p - 1);
      k -= 2;
    }
  }
}

using BlockMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
void ldlt_solve_lower(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, BlockMap& B) {
  const Eigen::Index n = f.rows();
  auto swap_rows = [&](Eigen::Index i, Eigen::Index j) {
    if (i != j) B.row(i).swap(B.row(j));
  };
  // L D y = b, from the first pivot down.
  for (Eigen::Index k = 0; k < n;) {
    const int p = ipiv[static_cast<std::size_t>(k)];
    if (p > 0) {
      swap_rows(k, p - 1);
      const Eigen::Index m = n - k - 1;
      if (m > 0) B.bottomRows(m).noalias() -= f.col(k).tail(m) * B.row(k);
      B.row(k) /= f(k, k);
      k += 1;
    } else {
      swap_rows(k + 1, -p - 1);
      const Eigen::Index m = n - k - 2;
      if (m > 0) {
        B.bottomRows(m).noalias() -= f.col(k).tail(m) * B.row(k);
        B.bottomRows(m).noalias() -= f.col(k + 1).tail(m) * B.row(k + 1);
      }
      const double akm1k = f(k + 1, k), akm1 = f(k, k) / akm1k, ak = f(k + 1, k + 1) / akm1k;
      const double denom = akm1 * ak - 1.0;
      for (Eigen::Index j = 0; j < B.cols(); ++j) {
        const double bkm1 = B(k, j) / akm1k, bk = B(k + 1, j) / akm1k;
        B(k, j) = (ak * bkm1 - bk) / denom;
        B(k + 1, j) = (akm1 * bk - bkm1) / denom;
      }
      k += 2;
    }
  }
  // L^T x = y, from the last pivot up.
  for (Eigen::Index k = n - 1; k >= 0;) {
    const int p = ipiv[static_cast<std::size_t>(k)];
    const Eigen::Index m = n - k - 1;
    if (p > 0) {
      if (m > 0) B.row(k).noalias() -= f.col(k).tail(m).transpose() * B.bottomRows(m);
      swap_rows(k, p - 1);
      k -= 1;
    } else {
      if (m > 0) {
        B.row(k).noalias() -= f.col(k).tail(m).transpose() * B.bottomRows(m);
        B.row(k - 1).noalias() -= f.col(k - 1).tail(m).transpose() * B.bottomRows(m);
      }
      swap_rows(k, -p - 1);
      k -= 2;
    }
  }
}

// An estimate of ||F^-1||_1 (a lower bound, usually exact) from the factorisation: Hager's
// method as refined by Higham (ACM TOMS 14, 1988), the estimator behind LAPACK's dsycon, here
// with our own solve (dsycon's solves through the reference BLAS cost a tenth of the solver's
// time), and Higham's alternating vector below. F is symmetric, so F^-T = F^-1.
double hager_norm1_estimate(const Eigen::MatrixXd& f, const std::vector<int>& ipiv) {
  const Eigen::Index n = f.rows();
  auto solve = [&](Eigen::VectorXd& v) { ldlt_solve_vector(f, ipiv, v.data()); };
  Eigen::VectorXd x = Eigen::VectorXd::Constant(n, 1.0 / static_cast<double>(n));
  double est = 0.0;
  Eigen::Index last = -1;
  for (int it = 0; it < 5; ++it) {
    solve(x);  // x <- F^-1 x
    const double norm = x.lpNorm<1>();
    if (it > 0 && norm <= est) break;
    est = norm;
    Eigen::VectorXd z = x.unaryExpr([](double v) { return v >= 0 ? 1.0 : -1.0; });
    solve(z);
    Eigen::Index j = 0;
    z.cwiseAbs().maxCoeff(&j);
    if (j == last) break;
    last = j;
    x.setZero();
    x[j] = 1.0;
  }
  return est;
}

// Higham's extra test vector, which catches the cases Hager's iteration misses: a lower bound on
// ||F^-1||_1 from one solve.
double alternating_norm1_bound(const Eigen::MatrixXd& f, const std::vector<int>& ipiv) {
  const Eigen::Index n = f.rows();
  Eigen::VectorXd alt(n);
  for (Eigen::Index i = 0; i < n; ++i)
    alt[i] = (i % 2 ? -1.0 : 1.0) * (1.0 + (n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0));
  ldlt_solve_vector(f, ipiv, alt.data());
  return 2.0 * alt.lpNorm<1>() / (3.0 * static_cast<double>(n));
}

// b <- S^-1 b for S = P^-1 F P^-1, F the factorised equilibrated block: S^-1 = P F^-1 P.
void sytrs(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, const Eigen::VectorXd& scale, double* b, int nrhs,
           int ldb) {
  const int n = static_cast<int>(f.rows());
  if (n == 0 || nrhs == 0) return;
  if (nrhs > 1) {  // Eigen's block updates beat the loops once there are several columns
    BlockMap B(b, n, nrhs, Eigen::OuterStride<>(ldb));
    B = scale.asDiagonal() * B;
    ldlt_solve_lower(f, ipiv, B);
    B = scale.asDiagonal() * B;
    return;
  }
  for (int i = 0; i < n; ++i) b[i] *= scale[i];
  ldlt_solve_vector(f, ipiv, b);
  for (int i = 0; i < n; ++i) b[i] *= scale[i];
}

}  // namespace

std::string StageLdlt::analyse(int n, const int* row_ptr, const int* col, const int* stage,
                               const StageLdltOptions& options) {
  options_ = options;
  n_ = n;
  stage_.clear(), border_.clear(), dst_.clear();
  if (n <= 0) return "empty matrix";
  // Stage ids in use, in increasing order, mapped to consecutive slots.
  std::map<int, int> slot;
  for (int i = 0; i < n; ++i) {
    if (stage[i] < -1) return "stage index below -1 at row " + std::to_string(i);
    if (stage[i] >= 0) slot.emplace(stage[i], 0);
  }
  if (slot.empty()) return "no stages";
  {
    int s = 0;
    for (auto& [id, v] : slot) v = s++;
  }
  const int S = static_cast<int>(slot.size());
  std::vector<int> sl(static_cast<std::size_t>(n), -1);  // slot of each row, -1 border
  for (int i = 0; i < n; ++i)
    if (stage[i] >= 0) sl[static_cast<std::size_t>(i)] = slot[stage[i]];

  // Check the pattern and find the rows that couple back to the previous stage.
  std::vector<char> back(static_cast<std::size_t>(n), 0), fwd(static_cast<std::size_t>(n), 0);
  const int nnz = row_ptr[n];
  for (int i = 0; i < n; ++i) {
    for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
      const int j = col[p];
      if (j < 0 || j >= n) return "column index out of range";
      const int si = stage[i], sj = stage[j];
      if (si < 0 || sj < 0 || si == sj) continue;
      if (std::abs(si - sj) != 1) {
        return "rows " + std::to_string(i) + " (stage " + std::to_string(si) + ") and " + std::to_string(j) +
               " (stage " + std::to_string(sj) + ") couple stages that are not neighbours";
      }
      back[static_cast<std::size_t>(si > sj ? i : j)] = 1;
      fwd[static_cast<std::size_t>(si > sj ? j : i)] = 1;
    }
  }
  stage_.assign(static_cast<std::size_t>(S), Stage{});
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  for (int pass = 0; pass < 2; ++pass) {  // back-coupled rows first, then the rest
    for (int i = 0; i < n; ++i) {
      const int s = sl[static_cast<std::size_t>(i)];
      if (s < 0 || (pass == 0) != (back[static_cast<std::size_t>(i)] != 0)) continue;
      Stage& st = stage_[static_cast<std::size_t>(s)];
      local[static_cast<std::size_t>(i)] = static_cast<int>(st.rows.size());
      st.rows.push_back(i);
      if (pass == 0) ++st.back;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (sl[static_cast<std::size_t>(i)] < 0) {
      local[static_cast<std::size_t>(i)] = static_cast<int>(border_.size());
      border_.push_back(i);
    }
  }
  // Each stage's forward rows, in local order, and each such row's place among them.
  std::vector<int> fpos(static_cast<std::size_t>(n), -1);
  for (Stage& st : stage_) {
    for (std::size_t q = 0; q < st.rows.size(); ++q) {
      const auto i = static_cast<std::size_t>(st.rows[q]);
      if (!fwd[i]) continue;
      fpos[i] = static_cast<int>(st.fwd.size());
      st.fwd.push_back(static_cast<int>(q));
    }
  }
  const int nb = static_cast<int>(border_.size());
  if (nb > options.max_border_rows) return "border of " + std::to_string(nb) + " rows is too large";
  for (int s = 0; s < S; ++s) {
    Stage& st = stage_[static_cast<std::size_t>(s)];
    const int ns = static_cast<int>(st.rows.size());
    if (ns > options.max_stage_rows) return "stage of " + std::to_string(ns) + " rows is too large";
    const int next_back = s + 1 < S ? stage_[static_cast<std::size_t>(s) + 1].back : 0;
    const int nf = static_cast<int>(st.fwd.size());
    st.D.setZero(ns, ns);
    st.C.setZero(next_back, nf);
    st.E.setZero(nb, ns);
    st.X.setZero(ns, nf + nb);
    st.M.setZero(nf, nf + nb);
    st.T.setZero(next_back, nf);
    st.ipiv.assign(static_cast<std::size_t>(std::max(ns, 1)), 0);
  }
  F_.setZero(nb, nb);
  ipivF_.assign(static_cast<std::size_t>(std::max(nb, 1)), 0);

  // Where each pattern entry goes.
  struct Target {
    Eigen::MatrixXd* m;
    int r, c;
  };
  std::vector<Target> first(static_cast<std::size_t>(nnz), Target{nullptr, 0, 0}), second(first);  // second: mirror
  for (int i = 0; i < n; ++i) {
    for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
      const int j = col[p];
      const int si = sl[static_cast<std::size_t>(i)], sj = sl[static_cast<std::size_t>(j)];
      const int li = local[static_cast<std::size_t>(i)], lj = local[static_cast<std::size_t>(j)];
      auto& a = first[static_cast<std::size_t>(p)];
      auto& b = second[static_cast<std::size_t>(p)];
      if (si < 0 && sj < 0) {
        a = {&F_, li, lj};
        if (li != lj) b = {&F_, lj, li};
      } else if (si < 0) {
        a = {&stage_[static_cast<std::size_t>(sj)].E, li, lj};
      } else if (sj < 0) {
        a = {&stage_[static_cast<std::size_t>(si)].E, lj, li};
      } else if (si == sj) {
        Eigen::MatrixXd* D = &stage_[static_cast<std::size_t>(si)].D;
        a = {D, li, lj};
        if (li != lj) b = {D, lj, li};
      } else if (si == sj + 1) {
        a = {&stage_[static_cast<std::size_t>(sj)].C, li, fpos[static_cast<std::size_t>(j)]};
      } else {
        a = {&stage_[static_cast<std::size_t>(si)].C, lj, fpos[static_cast<std::size_t>(i)]};
      }
    }
  }
  // The matrices keep their storage from here on (factor() never resizes them), so each entry's
  // place is an address.
  dst_.assign(2 * static_cast<std::size_t>(nnz), nullptr);
  for (std::size_t p = 0; p < first.size(); ++p) {
    const Target& a = first[p];
    const Target& b = second[p];
    dst_[2 * p] = &(*a.m)(a.r, a.c);
    if (b.m) dst_[2 * p + 1] = &(*b.m)(b.r, b.c);
  }
  return {};
}

// The algorithm, the pivot choices and the storage of LAPACK's dsytf2("L") (so `ipiv` and the
// factor mean what they mean for dsytrs), in loops the compiler vectorises rather than
// reference-BLAS calls per column, which cost more than their arithmetic on these 10-60 row
// blocks.
int bunch_kaufman_lower(double* a, int n, int* ipiv) {
  const double alpha = (1.0 + std::sqrt(17.0)) / 8.0;
  const std::ptrdiff_t ld = n;
  auto at = [&](int i, int j) -> double& { return a[i + j * ld]; };
  int info = 0;
  for (int k = 0; k < n;) {
    int kstep = 1, kp = k;
    const double absakk = std::abs(at(k, k));
    int imax = k;
    double colmax = 0;
    for (int i = k + 1; i < n; ++i)
      if (i == k + 1 || std::abs(at(i, k)) > colmax) colmax = std::abs(at(i, k)), imax = i;
    if (std::max(absakk, colmax) == 0.0 || std::isnan(absakk)) {
      if (info == 0) info = k + 1;
    } else {
      if (!(absakk >= alpha * colmax)) {
        double rowmax = 0;  // largest off-diagonal entry in row (and column) imax
        for (int j = k; j < imax; ++j) rowmax = std::max(rowmax, std::abs(at(imax, j)));
        for (int i = imax + 1; i < n; ++i) rowmax = std::max(rowmax, std::abs(at(i, imax)));
        if (absakk >= alpha * colmax * (colmax / rowmax)) {
          kp = k;
        } else if (std::abs(at(imax, imax)) >= alpha * rowmax) {
          kp = imax;
        } else {
          kp = imax, kstep = 2;
        }
      }
      const int kk = k + kstep - 1;
      if (kp != kk) {  // interchange rows and columns kk and kp of the trailing block
        for (int i = kp + 1; i < n; ++i) std::swap(at(i, kk), at(i, kp));
        for (int j = kk + 1; j < kp; ++j) std::swap(at(j, kk), at(kp, j));
        std::swap(at(kk, kk), at(kp, kp));
        if (kstep == 2) std::swap(at(k + 1, k), at(kp, k));
      }
      if (kstep == 1) {
        const double d11 = 1.0 / at(k, k);
        for (int j = k + 1; j < n; ++j) {  // A22 -= d11 x x^T (lower), x = A(k+1:n, k)
          const double xj = at(j, k);
          if (xj == 0.0) continue;
          const double t = -d11 * xj;
          double* cj = &at(0, j);
          const double* ck = &at(0, k);
          for (int i = j; i < n; ++i) cj[i] += ck[i] * t;
        }
        for (int i = k + 1; i < n; ++i) at(i, k) *= d11;
      } else if (k + 2 < n) {
        double d21 = at(k + 1, k);
        const double d11 = at(k + 1, k + 1) / d21, d22 = at(k, k) / d21;
        const double t = 1.0 / (d11 * d22 - 1.0);
        d21 = t / d21;
        const double *c0 = &at(0, k), *c1 = &at(0, k + 1);
        for (int j = k + 2; j < n; ++j) {
          const double wk = d21 * (d11 * c0[j] - c1[j]);
          const double wkp1 = d21 * (d22 * c1[j] - c0[j]);
          double* cj = &at(0, j);
          for (int i = j; i < n; ++i) cj[i] = cj[i] - c0[i] * wk - c1[i] * wkp1;  // dsytf2's order
          at(j, k) = wk, at(j, k + 1) = wkp1;
        }
      }
    }
    if (kstep == 1) {
      ipiv[k] = kp + 1;
    } else {
      ipiv[k] = ipiv[k + 1] = -(kp + 1);
    }
    k += kstep;
  }
  return info;
}

FactorStatus StageLdlt::factor_block(Eigen::MatrixXd& a, std::vector<int>& ipiv, Eigen::VectorXd& scale,
                                     const char* what, int index) {
  const int n = static_cast<int>(a.rows());
  scale.setOnes(n);
  if (n == 0) return FactorStatus::kOk;
  const int lda = n;
  for (int i = 0; i < n; ++i) {
    const double m = a.col(i).cwiseAbs().maxCoeff();
    if (m > 0 && std::isfinite(m)) scale[i] = 1.0 / std::sqrt(m);
  }
  // P S P in place, and its 1-norm before it is overwritten (symmetric: max column sum).
  double anorm = 0;
  for (int j = 0; j < n; ++j) {
    double* c = a.data() + static_cast<std::ptrdiff_t>(j) * n;
    const double sj = scale[j];
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      c[i] *= scale[i] * sj;
      sum += std::abs(c[i]);
    }
    anorm = std::max(anorm, sum);
  }
  int info = 0;
  if (n < kUnblockedRows) {
    // What dsytrf does itself below its block size (ilaenv's 64 for DSYTRF): dsytf2.
    info = bunch_kaufman_lower(a.data(), n, ipiv.data());
  } else {
    int lwork = -1;
    double wq = 0;
    dsytrf_("L", &n, a.data(), &lda, ipiv.data(), &wq, &lwork, &info, 1);
    lwork = std::max(1, static_cast<int>(wq));
    work_.resize(static_cast<std::size_t>(std::max(lwork, 2 * n)));
    dsytrf_("L", &n, a.data(), &lda, ipiv.data(), work_.data(), &lwork, &info, 1);
  }
  if (info > 0) {
    detail_ = std::string(what) + " " + std::to_string(index) + ": exactly singular pivot";
    return FactorStatus::kSingular;
  }
  anorm_ = anorm;
  // Inertia of the block diagonal factor: 1x1 pivots where ipiv > 0, 2x2 where two
  // consecutive entries are equal and negative (lower storage).
  for (int i = 0; i < n; ++i) {
    if (ipiv[static_cast<std::size_t>(i)] > 0) {
      const double d = a(i, i);
      (d > 0 ? inertia_.positive : d < 0 ? inertia_.negative : inertia_.zero) += 1;
    } else {
      const double p = a(i, i), q = a(i + 1, i), r = a(i + 1, i + 1);
      const double det = p * r - q * q;
      if (det < 0) {
        ++inertia_.positive, ++inertia_.negative;
      } else if (det > 0) {
        (p + r > 0 ? inertia_.positive : inertia_.negative) += 2;
      } else {
        ++inertia_.zero;
        (p + r > 0 ? inertia_.positive : inertia_.negative) += 1;
      }
      ++i;
    }
  }
  if (inertia_.zero > 0) {
    detail_ = std::string(what) + " " + std::to_string(index) + ": zero eigenvalue";
    return FactorStatus::kSingular;
  }
  return FactorStatus::kOk;
}

FactorStatus StageLdlt::check_condition(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, double inv_norm_lower,
                                        const char* what, int index) {
  const auto n = f.rows();
  if (n == 0) return FactorStatus::kOk;
  // A lower bound on ||F^-1||_1 that costs one solve: the columns of F^-1 the caller already has
  // and Higham's alternating test vector. Hager's iteration (4-5 more solves) runs only when
  // that bound leaves the block within kHagerMargin of rcond_min; for a larger margin the bound
  // would have to be that far below the norm, where Hager-Higham is itself a lower bound that
  // is rarely a factor of 10 low.
  double inv_norm = std::max(inv_norm_lower, alternating_norm1_bound(f, ipiv));
  auto rcond_of = [&](double v) { return anorm_ > 0 && v > 0 ? 1.0 / (anorm_ * v) : 0.0; };
  if (!(rcond_of(inv_norm) >= kHagerMargin * options_.rcond_min))
    inv_norm = std::max(inv_norm, hager_norm1_estimate(f, ipiv));
  const double rcond = rcond_of(inv_norm);
  if (!(rcond >= options_.rcond_min)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.3g", rcond);
    detail_ = std::string(what) + " " + std::to_string(index) + ": reciprocal condition " + buf;
    return FactorStatus::kIllConditioned;
  }
  return FactorStatus::kOk;
}

FactorStatus StageLdlt::factor(const double* values) {
  inertia_ = {};
  detail_.clear();
  for (Stage& st : stage_) st.D.setZero(), st.C.setZero(), st.E.setZero();
  F_.setZero();
  const std::size_t nnz = dst_.size() / 2;
  for (std::size_t p = 0; p < nnz; ++p) {
    *dst_[2 * p] += values[p];
    if (double* d = dst_[2 * p + 1]) *d += values[p];
  }
  const int S = stages();
  const int nb = border_rows();
  for (int s = 0; s < S; ++s) {
    Stage& st = stage_[static_cast<std::size_t>(s)];
    const FactorStatus f = factor_block(st.D, st.ipiv, st.scale, "stage", s);
    if (f != FactorStatus::kOk) return f;
    const int ns = static_cast<int>(st.rows.size());
    const int nc = static_cast<int>(st.C.rows());
    const int nf = static_cast<int>(st.fwd.size());
    // X = S_k^-1 [Q_k  G_k^T]
    st.X.leftCols(nf).setZero();
    for (int q = 0; q < nf; ++q) st.X(st.fwd[static_cast<std::size_t>(q)], q) = 1.0;
    st.X.rightCols(nb) = st.E.transpose();
    sytrs(st.D, st.ipiv, st.scale, st.X.data(), nf + nb, std::max(1, ns));
    // Columns fwd_q of F^-1 (F = P S P the equilibrated block): X(i, q) / (p_i p_fwd_q).
    double lower = 0;
    for (int q = 0; q < nf; ++q) {
      const int j = st.fwd[static_cast<std::size_t>(q)];
      lower = std::max(lower, st.X.col(q).cwiseQuotient(st.scale).lpNorm<1>() / st.scale[j]);
    }
    const FactorStatus c = check_condition(st.D, st.ipiv, lower, "stage", s);
    if (c != FactorStatus::kOk) return c;
    if (s + 1 < S) {
      // M = Q_k^T X = [Q^T S^-1 Q  Q^T S^-1 G^T]; the update is Ct M_1 Ct^T, and the border's
      // G S^-1 C^T = (Q^T S^-1 G^T)^T Ct^T.
      for (int q = 0; q < nf; ++q) st.M.row(q) = st.X.row(st.fwd[static_cast<std::size_t>(q)]);
      Stage& nx = stage_[static_cast<std::size_t>(s) + 1];
      st.T.noalias() = st.C * st.M.leftCols(nf);
      nx.D.topLeftCorner(nc, nc).noalias() -= st.T * st.C.transpose();
      nx.E.leftCols(nc).noalias() -= st.M.rightCols(nb).transpose() * st.C.transpose();
    }
    F_.noalias() -= st.E * st.X.rightCols(nb);
  }
  const FactorStatus f = factor_block(F_, ipivF_, scaleF_, "border", 0);
  return f != FactorStatus::kOk ? f : check_condition(F_, ipivF_, 0.0, "border", 0);
}

void StageLdlt::solve(double* b) const {
  const int S = stages();
  const int nb = border_rows();
  std::vector<Eigen::VectorXd> w(static_cast<std::size_t>(S));
  Eigen::VectorXd rb(nb);
  for (int i = 0; i < nb; ++i) rb[i] = b[border_[static_cast<std::size_t>(i)]];
  for (int s = 0; s < S; ++s) {
    const Stage& st = stage_[static_cast<std::size_t>(s)];
    Eigen::VectorXd& ws = w[static_cast<std::size_t>(s)];
    ws.resize(static_cast<Eigen::Index>(st.rows.size()));
    for (std::size_t i = 0; i < st.rows.size(); ++i) ws[static_cast<Eigen::Index>(i)] = b[st.rows[i]];
    if (s > 0) {
      const Stage& pv = stage_[static_cast<std::size_t>(s) - 1];
      const Eigen::VectorXd& wp = w[static_cast<std::size_t>(s) - 1];
      for (std::size_t q = 0; q < pv.fwd.size(); ++q)
        ws.head(pv.C.rows()) -= pv.C.col(static_cast<Eigen::Index>(q)) * wp[pv.fwd[q]];
    }
    sytrs(st.D, st.ipiv, st.scale, ws.data(), 1, std::max<int>(1, static_cast<int>(ws.size())));
    rb.noalias() -= st.E * ws;
  }
  sytrs(F_, ipivF_, scaleF_, rb.data(), 1, std::max(1, nb));
  for (int s = S - 1; s >= 0; --s) {
    const Stage& st = stage_[static_cast<std::size_t>(s)];
    Eigen::VectorXd& ws = w[static_cast<std::size_t>(s)];
    const Eigen::Index nc = st.C.rows(), nf = st.C.cols();
    ws.noalias() -= st.X.rightCols(nb) * rb;
    if (s + 1 < S) {
      const Eigen::VectorXd y = st.C.transpose() * w[static_cast<std::size_t>(s) + 1].head(nc);
      ws.noalias() -= st.X.leftCols(nf) * y;
    }
    for (std::size_t i = 0; i < st.rows.size(); ++i) b[st.rows[i]] = ws[static_cast<Eigen::Index>(i)];
  }
  for (int i = 0; i < nb; ++i) b[border_[static_cast<std::size_t>(i)]] = rb[i];
}

}  // namespace lunarsite::kkt
