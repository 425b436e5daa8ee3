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

// The dense kernels below are compiled twice, for x86-64's baseline SSE2 and for AVX2, and
// the loader picks one for the machine (GCC/Clang function multiversioning). AVX2 without FMA:
// the same operations in the same order, so the same results to the bit on either path.
// Not in sanitizer builds: the loader runs the clones' resolver before the sanitizer's runtime
// is up, and under ThreadSanitizer the instrumented resolver crashes the program at start.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define LUNARSITE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define LUNARSITE_SANITIZED 1
#endif
#endif
#if defined(__x86_64__) && defined(__GNUC__) && !defined(LUNARSITE_NO_MULTIVERSION) && !defined(LUNARSITE_SANITIZED)
#define LUNARSITE_KERNEL __attribute__((target_clones("avx2", "default")))
#else
#define LUNARSITE_KERNEL
#endif

constexpr int kUnblockedRows = 64;  // blocks below this size: bunch_kaufman_lower (dsytf2's algorithm)
constexpr double kHagerMargin = 1e4;  // see StageLdlt::check_condition

// The three parts of LAPACK's dsytrs("L") for F = L D L^T as dsytrf("L") leaves it in `f` and
// `ipiv` (1-based; ipiv(k) > 0: a 1x1 pivot after swapping rows k and ipiv(k); ipiv(k) =
// ipiv(k+1) < 0: a 2x2 pivot on k, k+1 after swapping rows k+1 and -ipiv(k)), one right-hand
// side at a time in plain loops over the factor's contiguous columns: on these 10-60 row blocks
// the reference BLAS's one-column dger/dgemv calls, and then Eigen's block expressions, cost
// more in call overhead than in arithmetic. dsytrs divides by D inside its first loop; an entry
// is final once its step is past, so D can be applied after the loop. Here it is applied as its
// inverse, formed once per factorisation (diag_inverse): products instead of dsytrs's divisions,
// equal to them to rounding.
// tests/test_kkt.cpp checks the solves (residuals, against MUMPS and dense inverses) and the
// ill-conditioned fallback.
//
// b <- L^-1 b (the interchanges and the unit lower multipliers, not D), from the first pivot
// down. A step whose pivot entries are zero changes nothing and is skipped: a unit vector at
// one of the last rows costs only the steps from where it is.
LUNARSITE_KERNEL void ldl_lower(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, double* b) {
  const Eigen::Index n = f.rows();
  const double* a = f.data();
  for (Eigen::Index k = 0; k < n;) {
    const int p = ipiv[static_cast<std::size_t>(k)];
    if (p > 0) {
      if (k != p - 1) std::swap(b[k], b[p - 1]);
      const double bk = b[k];
      if (bk != 0.0) {
        const double* l = a + k * n;
        for (Eigen::Index i = k + 1; i < n; ++i) b[i] -= l[i] * bk;
      }
      k += 1;
    } else {
      if (k + 1 != -p - 1) std::swap(b[k + 1], b[-p - 1]);
      const double b0 = b[k], b1 = b[k + 1];
      if (b0 != 0.0 || b1 != 0.0) {
        const double *l0 = a + k * n, *l1 = a + (k + 1) * n;
        for (Eigen::Index i = k + 2; i < n; ++i) b[i] -= l0[i] * b0 + l1[i] * b1;
      }
      k += 2;
    }
  }
}

// The inverse of D, three entries per pivot row k: a 1x1 pivot's 1/d at 3k; a 2x2 pivot's
// inverse (i00, i10, i11) at 3k (dsytrs's formula with the divisions done once).
void diag_inverse(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, std::vector<double>& dinv) {
  const Eigen::Index n = f.rows();
  dinv.assign(3 * static_cast<std::size_t>(std::max<Eigen::Index>(n, 1)), 0.0);
  for (Eigen::Index k = 0; k < n;) {
    double* d = dinv.data() + 3 * k;
    if (ipiv[static_cast<std::size_t>(k)] > 0) {
      d[0] = 1.0 / f(k, k);
      k += 1;
    } else {
      const double akm1k = f(k + 1, k), akm1 = f(k, k) / akm1k, ak = f(k + 1, k + 1) / akm1k;
      const double t = 1.0 / (akm1k * (akm1 * ak - 1.0));
      d[0] = ak * t, d[1] = -t, d[2] = akm1 * t;
      k += 2;
    }
  }
}

// b <- D^-1 b.
LUNARSITE_KERNEL void ldl_diag(const std::vector<int>& ipiv, const std::vector<double>& dinv, double* b, Eigen::Index n) {
  for (Eigen::Index k = 0; k < n;) {
    const double* d = dinv.data() + 3 * k;
    if (ipiv[static_cast<std::size_t>(k)] > 0) {
      b[k] *= d[0];
      k += 1;
    } else {
      const double b0 = b[k], b1 = b[k + 1];
      b[k] = d[0] * b0 + d[1] * b1;
      b[k + 1] = d[1] * b0 + d[2] * b1;
      k += 2;
    }
  }
}

// b <- L^-T b (with the interchanges undone), from the last pivot up.
LUNARSITE_KERNEL void ldl_upper(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, double* b) {
  const Eigen::Index n = f.rows();
  const double* a = f.data();
  for (Eigen::Index k = n - 1; k >= 0;) {
    const int p = ipiv[static_cast<std::size_t>(k)];
    const double* l = a + k * n;
    double s = 0;
    for (Eigen::Index i = k + 1; i < n; ++i) s += l[i] * b[i];
    if (p > 0) {
      b[k] -= s;
      if (k != p - 1) std::swap(b[k], b[p - 1]);
      k -= 1;
    } else {
      const double* lm = a + (k - 1) * n;
      double sm = 0;
      for (Eigen::Index i = k + 1; i < n; ++i) sm += lm[i] * b[i];
      b[k] -= s;
      b[k - 1] -= sm;
      if (k != -p - 1) std::swap(b[k], b[-p - 1]);
      k -= 2;
    }
  }
}

// b <- F^-1 b.
void ldlt_solve_vector(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, const std::vector<double>& dinv,
                       double* b) {
  ldl_lower(f, ipiv, b);
  ldl_diag(ipiv, dinv, b, f.rows());
  ldl_upper(f, ipiv, b);
}

// An estimate of ||F^-1||_1 (a lower bound, usually exact) from the factorisation: Hager's
// method as refined by Higham (ACM TOMS 14, 1988), the estimator behind LAPACK's dsycon, here
// with our own solve (dsycon's solves through the reference BLAS cost a tenth of the solver's
// time), and Higham's alternating vector below. F is symmetric, so F^-T = F^-1.
double hager_norm1_estimate(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, const std::vector<double>& dinv) {
  const Eigen::Index n = f.rows();
  auto solve = [&](Eigen::VectorXd& v) { ldlt_solve_vector(f, ipiv, dinv, v.data()); };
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
double alternating_norm1_bound(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, const std::vector<double>& dinv) {
  const Eigen::Index n = f.rows();
  Eigen::VectorXd alt(n);
  for (Eigen::Index i = 0; i < n; ++i)
    alt[i] = (i % 2 ? -1.0 : 1.0) * (1.0 + (n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0));
  ldlt_solve_vector(f, ipiv, dinv, alt.data());
  return 2.0 * alt.lpNorm<1>() / (3.0 * static_cast<double>(n));
}

// b <- S^-1 b for S = P^-1 F P^-1, F the factorised equilibrated block: S^-1 = P F^-1 P.
void sytrs(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, const std::vector<double>& dinv,
           const Eigen::VectorXd& scale, double* b) {
  const Eigen::Index n = f.rows();
  for (Eigen::Index i = 0; i < n; ++i) b[i] *= scale[i];
  ldlt_solve_vector(f, ipiv, dinv, b);
  for (Eigen::Index i = 0; i < n; ++i) b[i] *= scale[i];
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
  // Within a stage, the rows that do not couple forward come first and those that do (Q_k) last:
  // the unit columns of Q_k then start near the end of the elimination, and the forward
  // substitution that turns them into L^-1 P Q_k skips the steps before them (ldl_lower).
  stage_.assign(static_cast<std::size_t>(S), Stage{});
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      const int s = sl[static_cast<std::size_t>(i)];
      if (s < 0 || (pass == 1) != (fwd[static_cast<std::size_t>(i)] != 0)) continue;
      Stage& st = stage_[static_cast<std::size_t>(s)];
      local[static_cast<std::size_t>(i)] = static_cast<int>(st.rows.size());
      st.rows.push_back(i);
    }
  }
  for (int i = 0; i < n; ++i) {
    if (sl[static_cast<std::size_t>(i)] < 0) {
      local[static_cast<std::size_t>(i)] = static_cast<int>(border_.size());
      border_.push_back(i);
    }
  }
  // Each stage's forward rows and back-coupled rows, in local order, and each such row's place
  // among them (the columns and the rows of Ct).
  std::vector<int> fpos(static_cast<std::size_t>(n), -1), bpos(static_cast<std::size_t>(n), -1);
  for (Stage& st : stage_) {
    for (std::size_t q = 0; q < st.rows.size(); ++q) {
      const auto i = static_cast<std::size_t>(st.rows[q]);
      if (fwd[i]) fpos[i] = static_cast<int>(st.fwd.size()), st.fwd.push_back(static_cast<int>(q));
      if (back[i]) bpos[i] = static_cast<int>(st.back.size()), st.back.push_back(static_cast<int>(q));
    }
  }
  const int nb = static_cast<int>(border_.size());
  if (nb > options.max_border_rows) return "border of " + std::to_string(nb) + " rows is too large";
  for (int s = 0; s < S; ++s) {
    Stage& st = stage_[static_cast<std::size_t>(s)];
    const int ns = static_cast<int>(st.rows.size());
    if (ns > options.max_stage_rows) return "stage of " + std::to_string(ns) + " rows is too large";
    const int next_back = s + 1 < S ? static_cast<int>(stage_[static_cast<std::size_t>(s) + 1].back.size()) : 0;
    const int nf = static_cast<int>(st.fwd.size());
    st.D.setZero(ns, ns);
    st.C.setZero(next_back, nf);
    st.E.setZero(nb, ns);
    st.W.setZero(ns, nf + nb);
    st.V.setZero(ns, nf + nb);
    st.M.setZero(nf + nb, nf + nb);
    st.T.setZero(next_back, nf);
    st.U.setZero(next_back, next_back + nb);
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
        a = {&stage_[static_cast<std::size_t>(sj)].C, bpos[static_cast<std::size_t>(i)], fpos[static_cast<std::size_t>(j)]};
      } else {
        a = {&stage_[static_cast<std::size_t>(si)].C, bpos[static_cast<std::size_t>(j)], fpos[static_cast<std::size_t>(i)]};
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
LUNARSITE_KERNEL int bunch_kaufman_lower(double* a, int n, int* ipiv) {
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

FactorStatus StageLdlt::factor_block(Eigen::MatrixXd& a, std::vector<int>& ipiv, std::vector<double>& dinv,
                                     Eigen::VectorXd& scale, const char* what, int index) {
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
  diag_inverse(a, ipiv, dinv);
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

FactorStatus StageLdlt::check_condition(const Eigen::MatrixXd& f, const std::vector<int>& ipiv,
                                        const std::vector<double>& dinv, double inv_norm_lower, const char* what,
                                        int index) {
  const auto n = f.rows();
  if (n == 0) return FactorStatus::kOk;
  // A lower bound on ||F^-1||_1 that costs one solve: the columns of F^-1 the caller already has
  // and Higham's alternating test vector. Hager's iteration (4-5 more solves) runs only when
  // that bound leaves the block within kHagerMargin of rcond_min; for a larger margin the bound
  // would have to be that far below the norm, where Hager-Higham is itself a lower bound that
  // is rarely a factor of 10 low.
  double inv_norm = std::max(inv_norm_lower, alternating_norm1_bound(f, ipiv, dinv));
  auto rcond_of = [&](double v) { return anorm_ > 0 && v > 0 ? 1.0 / (anorm_ * v) : 0.0; };
  if (!(rcond_of(inv_norm) >= kHagerMargin * options_.rcond_min))
    inv_norm = std::max(inv_norm, hager_norm1_estimate(f, ipiv, dinv));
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
    const FactorStatus f = factor_block(st.D, st.ipiv, st.dinv, st.scale, "stage", s);
    if (f != FactorStatus::kOk) return f;
    const int nf = static_cast<int>(st.fwd.size());
    const Eigen::Index nw = nf + nb;
    // With S_k = P^-1 F P^-1 and F = L D L^T: W = L^-1 P [Q_k  G_k^T], V = D^-1 W, and
    // M = W^T V = [Q_k  G_k^T]^T S_k^-1 [Q_k  G_k^T]. No back substitution: the update needs
    // only M, and solve() applies L^-T once per stage to a combination of V's columns.
    st.W.setZero();
    for (int q = 0; q < nf; ++q) {
      const int j = st.fwd[static_cast<std::size_t>(q)];
      st.W(j, q) = st.scale[j];
    }
    st.W.rightCols(nb) = st.scale.asDiagonal() * st.E.transpose();
    gnorm_.resize(nb);
    for (int c = 0; c < nb; ++c) gnorm_[c] = st.W.col(nf + c).lpNorm<1>();
    for (Eigen::Index c = 0; c < nw; ++c) ldl_lower(st.D, st.ipiv, st.W.col(c).data());
    st.V = st.W;
    for (Eigen::Index c = 0; c < nw; ++c) ldl_diag(st.ipiv, st.dinv, st.V.col(c).data(), st.D.rows());
    st.M.noalias() = st.W.transpose() * st.V;
    // A lower bound on ||F^-1||_1 from what is at hand: the entries of F^-1 among the forward
    // rows, (F^-1)_ij = M_ij / (p_i p_j), and F^-1 P g for each border row g (one L^-T each).
    double lower = 0;
    for (int q = 0; q < nf; ++q) {
      const int j = st.fwd[static_cast<std::size_t>(q)];
      double sum = 0;
      for (int r = 0; r < nf; ++r) sum += std::abs(st.M(r, q)) / st.scale[st.fwd[static_cast<std::size_t>(r)]];
      lower = std::max(lower, sum / st.scale[j]);
    }
    for (int c = 0; c < nb; ++c) {
      if (!(gnorm_[c] > 0)) continue;
      work_v_ = st.V.col(nf + c);
      ldl_upper(st.D, st.ipiv, work_v_.data());
      lower = std::max(lower, work_v_.lpNorm<1>() / gnorm_[c]);
    }
    const FactorStatus c = check_condition(st.D, st.ipiv, st.dinv, lower, "stage", s);
    if (c != FactorStatus::kOk) return c;
    if (s + 1 < S) {
      // The update Ct M_11 Ct^T into the next stage's back-coupled rows, and the border's
      // G S^-1 C^T = M_21 Ct^T into its border block.
      Stage& nx = stage_[static_cast<std::size_t>(s) + 1];
      const Eigen::Index nc = st.C.rows();
      st.T.noalias() = st.C * st.M.topLeftCorner(nf, nf);
      st.U.leftCols(nc).noalias() = st.T * st.C.transpose();
      st.U.rightCols(nb).noalias() = st.C * st.M.topRightCorner(nf, nb);
      for (Eigen::Index b = 0; b < nc; ++b) {
        const int jb = nx.back[static_cast<std::size_t>(b)];
        for (Eigen::Index a = 0; a < nc; ++a) nx.D(nx.back[static_cast<std::size_t>(a)], jb) -= st.U(a, b);
        for (int r = 0; r < nb; ++r) nx.E(r, jb) -= st.U(b, nc + r);
      }
    }
    F_.noalias() -= st.M.bottomRightCorner(nb, nb);
  }
  const FactorStatus f = factor_block(F_, ipivF_, dinvF_, scaleF_, "border", 0);
  return f != FactorStatus::kOk ? f : check_condition(F_, ipivF_, dinvF_, 0.0, "border", 0);
}

void StageLdlt::solve(double* b) const {
  const int S = stages();
  const int nb = border_rows();
  // Forward: y_k = D^-1 L^-1 P b'_k with b'_k = b_k - C_{k-1} z_{k-1}, where Q^T z_{k-1} and
  // G_{k-1} z_{k-1} are W_{k-1}^T y_{k-1}. Backward: x_k = S_k^-1 (b'_k - C_k^T x_{k+1} - G_k^T x_b)
  // = P L^-T (y_k - V_k [Ct_k^T x_{k+1}; x_b]).
  std::vector<Eigen::VectorXd>& y = solve_y_;
  y.resize(static_cast<std::size_t>(S));
  Eigen::VectorXd &rb = solve_rb_, &cz = solve_cz_, &wz = solve_wz_, &c = solve_c_, &xb = solve_xb_;
  rb.resize(nb);
  for (int i = 0; i < nb; ++i) rb[i] = b[border_[static_cast<std::size_t>(i)]];
  for (int s = 0; s < S; ++s) {
    const Stage& st = stage_[static_cast<std::size_t>(s)];
    Eigen::VectorXd& ys = y[static_cast<std::size_t>(s)];
    const auto ns = static_cast<Eigen::Index>(st.rows.size());
    ys.resize(ns);
    for (Eigen::Index i = 0; i < ns; ++i) ys[i] = b[st.rows[static_cast<std::size_t>(i)]];
    if (s > 0)
      for (std::size_t a = 0; a < st.back.size(); ++a) ys[st.back[a]] -= cz[static_cast<Eigen::Index>(a)];
    ys.array() *= st.scale.array();
    ldl_lower(st.D, st.ipiv, ys.data());
    ldl_diag(st.ipiv, st.dinv, ys.data(), st.D.rows());
    const int nf = static_cast<int>(st.fwd.size());
    wz.noalias() = st.W.transpose() * ys;
    rb -= wz.tail(nb);
    if (s + 1 < S) cz.noalias() = st.C * wz.head(nf);
  }
  sytrs(F_, ipivF_, dinvF_, scaleF_, rb.data());
  for (int s = S - 1; s >= 0; --s) {
    const Stage& st = stage_[static_cast<std::size_t>(s)];
    Eigen::VectorXd& ys = y[static_cast<std::size_t>(s)];
    const int nf = static_cast<int>(st.fwd.size());
    c.resize(nf + nb);
    if (s + 1 < S) {
      const Stage& nx = stage_[static_cast<std::size_t>(s) + 1];
      const Eigen::VectorXd& xn = y[static_cast<std::size_t>(s) + 1];  // holds x_{k+1} by now
      xb.resize(static_cast<Eigen::Index>(nx.back.size()));
      for (std::size_t a = 0; a < nx.back.size(); ++a) xb[static_cast<Eigen::Index>(a)] = xn[nx.back[a]];
      c.head(nf).noalias() = st.C.transpose() * xb;
    } else {
      c.head(nf).setZero();
    }
    c.tail(nb) = rb;
    ys.noalias() -= st.V * c;
    ldl_upper(st.D, st.ipiv, ys.data());
    ys.array() *= st.scale.array();
    for (std::size_t i = 0; i < st.rows.size(); ++i) b[st.rows[i]] = ys[static_cast<Eigen::Index>(i)];
  }
  for (int i = 0; i < nb; ++i) b[border_[static_cast<std::size_t>(i)]] = rb[i];
}

}  // namespace lunarsite::kkt
