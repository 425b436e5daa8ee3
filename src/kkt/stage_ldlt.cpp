#include "kkt/stage_ldlt.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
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

// Early stop: the shift of an update's M_11 before its negative eigenvalues are counted, relative
// to the largest |W_i| |V_j| of its products (which bounds their rounding and, with
// Bunch-Kaufman's growth on so small a block, that of its factorisation: docs/kkt-solver.md).
constexpr double kEarlyStopShift = 1e-9;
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

// Adds the inertia of a Bunch-Kaufman factor's block diagonal (column-major n x n, dsytf2's
// ipiv): 1x1 pivots where ipiv > 0, 2x2 where two consecutive entries are equal and negative.
void add_pivot_inertia(const double* a, int n, const int* ipiv, Inertia& in) {
  const auto at = [a, n](int i, int j) { return a[static_cast<std::ptrdiff_t>(j) * n + i]; };
  for (int i = 0; i < n; ++i) {
    if (ipiv[i] > 0) {
      const double d = at(i, i);
      (d > 0 ? in.positive : d < 0 ? in.negative : in.zero) += 1;
    } else {
      const double p = at(i, i), q = at(i + 1, i), r = at(i + 1, i + 1);
      const double det = p * r - q * q;
      if (det < 0) {
        ++in.positive, ++in.negative;
      } else if (det > 0) {
        (p + r > 0 ? in.positive : in.negative) += 2;
      } else {
        ++in.zero;
        (p + r > 0 ? in.positive : in.negative) += 1;
      }
      ++i;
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

// V <- D^-1 W for the m columns of W and V (leading dimension n): ldl_diag on each column, by
// pivot rows across the columns (the same operations on each entry).
LUNARSITE_KERNEL void ldl_diag_cols(const std::vector<int>& ipiv, const std::vector<double>& dinv, const double* w,
                                    double* v, Eigen::Index n, Eigen::Index m) {
  for (Eigen::Index k = 0; k < n;) {
    const double* d = dinv.data() + 3 * k;
    if (ipiv[static_cast<std::size_t>(k)] > 0) {
      const double d0 = d[0];
      for (Eigen::Index c = 0; c < m; ++c) v[c * n + k] = w[c * n + k] * d0;
      k += 1;
    } else {
      const double d0 = d[0], d1 = d[1], d2 = d[2];
      for (Eigen::Index c = 0; c < m; ++c) {
        const double b0 = w[c * n + k], b1 = w[c * n + k + 1];
        v[c * n + k] = d0 * b0 + d1 * b1;
        v[c * n + k + 1] = d1 * b0 + d2 * b1;
      }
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

typedef double v4d __attribute__((vector_size(32)));

}  // namespace

// See the header. Every entry is summed over p in the order in which Eigen 3.4's general product
// sums it on x86-64's SSE2 (the order that this library's solves had until these products were
// its own, so that no solve's path moved): for C = A B with m rows, n columns and depth k, that
// product (gebp_kernel, register blocks of 4 x 4 and 2 x 4) sums every entry from p = 0 up, except
// in the two rows it takes as one packet after the last full block of 4 (rows m4, m4 + 1 with
// m4 = m - m % 4, when m % 4 >= 2) and only in the columns it takes 4 at a time (j < n - n % 4):
// there the even and the odd p below k8 = k - k % 8 are summed apart, added, and p = k8 ... k - 1
// added in order. A product with one column (Eigen: a matrix-vector product, summed in order)
// is a special case of this when A is stored by columns; a product with one row, or with
// k + m + n < 20 (Eigen's product by coefficients), or with one column and A stored by rows (a
// matrix-vector product by dot products) is left to the caller (small_product_sums_as_eigen).
// The result is the sum plus 0 (Eigen adds the sum to a zeroed result), which makes a zero +0.
// A is copied once into `pack` (its columns padded with zeros to a multiple of 4 rows); the
// blocks of 8 or 4 rows by 4 columns of C are summed in registers: 4-wide vectors of GCC's
// vector extension, which the SSE2 clone runs as two halves (the same operations, so the same
// bits either way, without FMA).
LUNARSITE_KERNEL void small_product(const double* a, Eigen::Index ai, Eigen::Index ap, const double* b, Eigen::Index bp,
                                    Eigen::Index bj, Eigen::Index m, Eigen::Index k, Eigen::Index n, double* c,
                                    Eigen::Index ldc, std::vector<double>& pack) {
  if (m <= 0 || n <= 0) return;
  const Eigen::Index mp = (m + 3) / 4 * 4, m4 = m - m % 4, n4 = n - n % 4, k8 = k - k % 8;
  const auto need = static_cast<std::size_t>(mp * std::max<Eigen::Index>(k, 1)) + 4;
  if (pack.size() < need) pack.resize(need);  // grows only
  double* base = pack.data();
  while (reinterpret_cast<std::uintptr_t>(base) % 32 != 0) ++base;  // the vectors' alignment
  for (Eigen::Index p = 0; p < k; ++p) {
    double* col = base + p * mp;
    if (ai == 1) {
      std::copy(a + p * ap, a + p * ap + m, col);
    } else {
      for (Eigen::Index i = 0; i < m; ++i) col[i] = a[i * ai + p * ap];
    }
    for (Eigen::Index i = m; i < mp; ++i) col[i] = 0.0;
  }
  const v4d zero = {0, 0, 0, 0};
  auto store = [&](const v4d& sum, Eigen::Index i, Eigen::Index j) {
    const v4d v = sum + zero;
    double* cj = c + j * ldc + i;
    if (i + 4 <= m) {
      std::memcpy(cj, &v, sizeof v);
    } else {
      for (Eigen::Index r = 0; i + r < m; ++r) cj[r] = v[r];
    }
  };
  auto col = [&](Eigen::Index p, Eigen::Index i) { return reinterpret_cast<const v4d*>(base + p * mp + i); };
  Eigen::Index j = 0;
  for (; j < n4; j += 4) {
    const double* b0 = b + j * bj;
    Eigen::Index i = 0;
    for (; i + 8 <= m4; i += 8) {
      v4d c00 = zero, c01 = zero, c02 = zero, c03 = zero, c10 = zero, c11 = zero, c12 = zero, c13 = zero;
      for (Eigen::Index p = 0; p < k; ++p) {
        const v4d a0 = *col(p, i), a1 = *col(p, i + 4);
        const double* bpj = b0 + p * bp;
        const double x0 = bpj[0], x1 = bpj[bj], x2 = bpj[2 * bj], x3 = bpj[3 * bj];
        c00 += a0 * x0, c01 += a0 * x1, c02 += a0 * x2, c03 += a0 * x3;
        c10 += a1 * x0, c11 += a1 * x1, c12 += a1 * x2, c13 += a1 * x3;
      }
      store(c00, i, j), store(c01, i, j + 1), store(c02, i, j + 2), store(c03, i, j + 3);
      store(c10, i + 4, j), store(c11, i + 4, j + 1), store(c12, i + 4, j + 2), store(c13, i + 4, j + 3);
    }
    // In order: the blocks of 4, and a single row after them (as Eigen sums it).
    for (const Eigen::Index in_order = m - m4 == 1 ? mp : m4; i < in_order; i += 4) {
      v4d c0 = zero, c1 = zero, c2 = zero, c3 = zero;
      for (Eigen::Index p = 0; p < k; ++p) {
        const v4d a0 = *col(p, i);
        const double* bpj = b0 + p * bp;
        c0 += a0 * bpj[0], c1 += a0 * bpj[bj], c2 += a0 * bpj[2 * bj], c3 += a0 * bpj[3 * bj];
      }
      store(c0, i, j), store(c1, i, j + 1), store(c2, i, j + 2), store(c3, i, j + 3);
    }
    if (i < m) {
      // Two or three rows after it: the first two as Eigen's 2 x 4 packet sums them (the even and
      // the odd p below k8 apart, then added, then p = k8 ... k - 1 in order; e, o), the third in
      // order (r).
      v4d e0 = zero, e1 = zero, e2 = zero, e3 = zero, o0 = zero, o1 = zero, o2 = zero, o3 = zero;
      Eigen::Index p = 0;
      for (; p < k8; p += 2) {
        const v4d a0 = *col(p, i), a1 = *col(p + 1, i);
        const double* bpj = b0 + p * bp;
        const double* bqj = bpj + bp;
        e0 += a0 * bpj[0], e1 += a0 * bpj[bj], e2 += a0 * bpj[2 * bj], e3 += a0 * bpj[3 * bj];
        o0 += a1 * bqj[0], o1 += a1 * bqj[bj], o2 += a1 * bqj[2 * bj], o3 += a1 * bqj[3 * bj];
      }
      e0 += o0, e1 += o1, e2 += o2, e3 += o3;
      for (; p < k; ++p) {
        const v4d a0 = *col(p, i);
        const double* bpj = b0 + p * bp;
        e0 += a0 * bpj[0], e1 += a0 * bpj[bj], e2 += a0 * bpj[2 * bj], e3 += a0 * bpj[3 * bj];
      }
      if (i + 3 == m) {
        double r0 = 0, r1 = 0, r2 = 0, r3 = 0;
        for (Eigen::Index q = 0; q < k; ++q) {
          const double x = base[q * mp + i + 2];
          const double* bpj = b0 + q * bp;
          r0 += x * bpj[0], r1 += x * bpj[bj], r2 += x * bpj[2 * bj], r3 += x * bpj[3 * bj];
        }
        e0[2] = r0, e1[2] = r1, e2[2] = r2, e3[2] = r3;
      }
      store(e0, i, j), store(e1, i, j + 1), store(e2, i, j + 2), store(e3, i, j + 3);
    }
  }
  for (; j < n; ++j) {
    const double* b0 = b + j * bj;
    for (Eigen::Index i = 0; i < mp; i += 4) {
      v4d c0 = zero;
      for (Eigen::Index p = 0; p < k; ++p) c0 += *col(p, i) * b0[p * bp];
      store(c0, i, j);
    }
  }
}

namespace {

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
  stage_.clear(), border_.clear();
  for (int q = 0; q < 3; ++q) dst_[q].clear(), src_[q].clear();
  mid_ = 0;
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
  std::vector<int> sl(static_cast<std::size_t>(n), -1);  // slot of each row, -1 border
  for (int i = 0; i < n; ++i)
    if (stage[i] >= 0) sl[static_cast<std::size_t>(i)] = slot[stage[i]];

  // Check the pattern (by the caller's stage ids) and find, by slot, the rows that couple back
  // to the previous stage and forward to the next.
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
    }
  }
  auto couplings = [&] {
    std::fill(back.begin(), back.end(), 0), std::fill(fwd.begin(), fwd.end(), 0);
    for (int i = 0; i < n; ++i) {
      for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
        const int j = col[p];
        const int si = sl[static_cast<std::size_t>(i)], sj = sl[static_cast<std::size_t>(j)];
        if (si < 0 || sj < 0 || si == sj) continue;
        back[static_cast<std::size_t>(si > sj ? i : j)] = 1;
        fwd[static_cast<std::size_t>(si > sj ? j : i)] = 1;
      }
    }
  };
  couplings();
  int S = static_cast<int>(slot.size());
  // A split elimination (see the header) toward the caller's middle stage, when it is neither
  // the first nor the last. When some row of it couples both back and forward, it is merged
  // with the next stage: the forward chain then updates the rows of the first that couple back,
  // the backward chain those of the second that couple forward, which are disjoint.
  mid_ = S - 1;
  if (options.middle >= 0 && slot.count(options.middle)) {
    const int mid = slot[options.middle];
    bool both = false;
    for (int i = 0; i < n; ++i)
      if (sl[static_cast<std::size_t>(i)] == mid && back[static_cast<std::size_t>(i)] && fwd[static_cast<std::size_t>(i)]) both = true;
    if (mid > 0 && mid + 1 + (both ? 1 : 0) < S) {
      if (both) {
        for (int& v : sl)
          if (v > mid) --v;
        --S;
        couplings();
      }
      mid_ = mid;
    }
  }
  stage_.assign(static_cast<std::size_t>(S), Stage{});
  for (int s = 0; s < S; ++s) stage_[static_cast<std::size_t>(s)].dir = s < mid_ ? 1 : s > mid_ ? -1 : 0;
  // Within a stage, the rows that do not couple the way the stage is eliminated come first and
  // those that do (Q_k) last: the unit columns of Q_k then start near the end of the
  // elimination, and the forward substitution that turns them into L^-1 P Q_k skips the steps
  // before them (ldl_lower). Forward and middle stages: the rows that couple forward last;
  // backward stages: those that couple back.
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      const int s = sl[static_cast<std::size_t>(i)];
      if (s < 0) continue;
      Stage& st = stage_[static_cast<std::size_t>(s)];
      const char out = st.dir < 0 ? back[static_cast<std::size_t>(i)] : fwd[static_cast<std::size_t>(i)];
      if ((pass == 1) != (out != 0)) continue;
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
    st.out = st.dir > 0 ? st.fwd : st.dir < 0 ? st.back : std::vector<int>{};
    const int no = static_cast<int>(st.out.size());
    // Rows of the stage this one couples out to: the next one's back rows, the previous one's
    // forward rows.
    const int nt = st.dir > 0 ? next_back : st.dir < 0 ? static_cast<int>(stage_[static_cast<std::size_t>(s) - 1].fwd.size()) : 0;
    st.D.setZero(ns, ns);
    st.C.setZero(next_back, nf);
    st.Cr.setZero(st.dir < 0 ? nt : 0, st.dir < 0 ? no : 0);
    st.E.setZero(nb, ns);
    st.W.setZero(ns, no + nb);
    st.V.setZero(ns, no + nb);
    st.M.setZero(no + nb, no + nb);
    st.T.setZero(nt, no);
    st.U.setZero(nt, nt + nb);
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
  // Which part assembles an entry (assemble()): the part of the stage whose matrix it is in.
  auto part_of_stage = [&](int s) { return s < mid_ ? 0 : s > mid_ ? 1 : 2; };
  std::vector<int> part(static_cast<std::size_t>(nnz), 2);
  for (int i = 0; i < n; ++i) {
    for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
      const int j = col[p];
      const int si = sl[static_cast<std::size_t>(i)], sj = sl[static_cast<std::size_t>(j)];
      const int li = local[static_cast<std::size_t>(i)], lj = local[static_cast<std::size_t>(j)];
      auto& a = first[static_cast<std::size_t>(p)];
      auto& b = second[static_cast<std::size_t>(p)];
      int& pt = part[static_cast<std::size_t>(p)];
      if (si < 0 && sj < 0) {
        a = {&F_, li, lj};
        if (li != lj) b = {&F_, lj, li};
      } else if (si < 0) {
        a = {&stage_[static_cast<std::size_t>(sj)].E, li, lj};
        pt = part_of_stage(sj);
      } else if (sj < 0) {
        a = {&stage_[static_cast<std::size_t>(si)].E, lj, li};
        pt = part_of_stage(si);
      } else if (si == sj) {
        Eigen::MatrixXd* D = &stage_[static_cast<std::size_t>(si)].D;
        a = {D, li, lj};
        if (li != lj) b = {D, lj, li};
        pt = part_of_stage(si);
      } else if (si == sj + 1) {
        a = {&stage_[static_cast<std::size_t>(sj)].C, bpos[static_cast<std::size_t>(i)], fpos[static_cast<std::size_t>(j)]};
        pt = part_of_stage(sj);
      } else {
        a = {&stage_[static_cast<std::size_t>(si)].C, bpos[static_cast<std::size_t>(j)], fpos[static_cast<std::size_t>(i)]};
        pt = part_of_stage(si);
      }
    }
  }
  // Early stop: a set of stage rows no two of which share a pattern entry, chosen from the last
  // row down (Ipopt orders its constraint rows last), and each one's diagonal entry. Those whose
  // diagonal is zero in a factorisation have a zero block among them (docs/kkt-solver.md).
  {
    std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
    std::vector<int> diag(static_cast<std::size_t>(n), -1), ndiag(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
        const int j = col[p];
        if (j == i) {
          diag[static_cast<std::size_t>(i)] = p, ++ndiag[static_cast<std::size_t>(i)];
        } else {
          adj[static_cast<std::size_t>(i)].push_back(j), adj[static_cast<std::size_t>(j)].push_back(i);
        }
      }
    }
    std::vector<char> in_set(static_cast<std::size_t>(n), 0);
    for (int i = n - 1; i >= 0; --i) {
      const auto u = static_cast<std::size_t>(i);
      if (sl[u] < 0 || ndiag[u] > 1) continue;  // border rows; a diagonal given twice (summed)
      bool free = true;
      for (int j : adj[u]) free = free && !in_set[static_cast<std::size_t>(j)];
      if (!free) continue;
      in_set[u] = 1;
      stage_[static_cast<std::size_t>(sl[u])].zdiag.push_back(diag[u]);
    }
  }
  // The matrices keep their storage from here on (factor() never resizes them), so each entry's
  // place is an address.
  for (std::size_t p = 0; p < first.size(); ++p) {
    const Target& a = first[p];
    const Target& b = second[p];
    const auto q = static_cast<std::size_t>(part[p]);
    dst_[q].push_back(&(*a.m)(a.r, a.c));
    dst_[q].push_back(b.m ? &(*b.m)(b.r, b.c) : nullptr);
    src_[q].push_back(static_cast<int>(p));
  }
  return {};
}

// The algorithm, the pivot choices and the storage of LAPACK's dsytf2("L") (so `ipiv` and the
// factor mean what they mean for dsytrs), in loops the compiler vectorises rather than
// reference-BLAS calls per column, which cost more than their arithmetic on these 10-60 row
// blocks. With `fuse`, a 1x1 pivot followed by a 1x1 pivot without an interchange updates the
// trailing block in one pass for both: the next column is updated first, which is all its pivot
// test reads; every entry then takes the two steps' operations in their order, so the factor
// is the same to the bit (tested against fuse = false), with one load and store of the trailing
// block instead of two.
LUNARSITE_KERNEL int bunch_kaufman_lower(double* a, int n, int* ipiv, bool fuse) {
  const double alpha = (1.0 + std::sqrt(17.0)) / 8.0;
  const std::ptrdiff_t ld = n;
  auto at = [&](int i, int j) -> double& { return a[i + j * ld]; };
  // dsytf2's idamax below the diagonal of column k: the largest |entry| and its first row (a NaN
  // first entry stays the maximum, a later NaN is never one). The largest in four running maxima
  // (the compiler's vector max, since a NaN is never taken), then its first row. 0 and k when
  // k is the last column.
  auto column_max = [&](int k, int& imax) {
    imax = k;
    if (k + 1 >= n) return 0.0;
    const double* ck = &at(0, k);
    const double first = std::abs(ck[k + 1]);
    imax = k + 1;
    if (std::isnan(first)) return first;
    double m0 = first, m1 = first, m2 = first, m3 = first;
    int i = k + 2;
    for (; i + 4 <= n; i += 4) {
      const double v0 = std::abs(ck[i]), v1 = std::abs(ck[i + 1]), v2 = std::abs(ck[i + 2]), v3 = std::abs(ck[i + 3]);
      m0 = v0 > m0 ? v0 : m0, m1 = v1 > m1 ? v1 : m1, m2 = v2 > m2 ? v2 : m2, m3 = v3 > m3 ? v3 : m3;
    }
    for (; i < n; ++i) m0 = std::abs(ck[i]) > m0 ? std::abs(ck[i]) : m0;
    const double colmax = std::max(std::max(m0, m1), std::max(m2, m3));
    while (std::abs(ck[imax]) != colmax) ++imax;
    return colmax;
  };
  // Column j from row j down, the 1x1 step on column k with multiplier t = -d11 x_j.
  auto update_1x1 = [&](int k, int j, double d11) {
    const double xj = at(j, k);
    if (xj == 0.0) return;
    const double t = -d11 * xj;
    double* cj = &at(0, j);
    const double* ck = &at(0, k);
    for (int i = j; i < n; ++i) cj[i] += ck[i] * t;
  };
  int info = 0;
  for (int k = 0; k < n;) {
    int kstep = 1, kp = k, imax = k;
    const double absakk = std::abs(at(k, k));
    const double colmax = column_max(k, imax);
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
      if (kstep == 1) {  // A22 -= d11 x x^T (lower), x = A(k+1:n, k)
        const double d11 = 1.0 / at(k, k);
        int j = k + 1;
        if (fuse && k + 2 < n) {
          update_1x1(k, k + 1, d11);  // the next column first: its pivot test reads only it
          int imax1 = 0;
          const double absakk1 = std::abs(at(k + 1, k + 1)), colmax1 = column_max(k + 1, imax1);
          const bool plain = !(std::max(absakk1, colmax1) == 0.0 || std::isnan(absakk1)) && absakk1 >= alpha * colmax1;
          if (plain) {  // step k + 1 is a 1x1 pivot on k + 1 itself: both steps in one pass
            const double d11b = 1.0 / at(k + 1, k + 1);
            const double *c0 = &at(0, k), *c1 = &at(0, k + 1);
            for (int jj = k + 2; jj < n; ++jj) {
              const double x0 = c0[jj], x1 = c1[jj];
              if (x0 != 0.0 && x1 != 0.0) {
                const double t0 = -d11 * x0, t1 = -d11b * x1;
                double* cj = &at(0, jj);
                for (int i = jj; i < n; ++i) cj[i] = (cj[i] + c0[i] * t0) + c1[i] * t1;
              } else {  // one step or none (each skips a zero multiplier)
                update_1x1(k, jj, d11), update_1x1(k + 1, jj, d11b);
              }
            }
            for (int i = k + 1; i < n; ++i) at(i, k) *= d11;
            for (int i = k + 2; i < n; ++i) at(i, k + 1) *= d11b;
            ipiv[k] = kp + 1, ipiv[k + 1] = k + 2;
            k += 2;
            continue;
          }
          j = k + 2;  // column k + 1 has its update; step k + 1 then as usual
        }
        for (; j < n; ++j) update_1x1(k, j, d11);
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
                                     Eigen::VectorXd& scale, const char* what, int index, Chain& ch) {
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
    ch.work.resize(static_cast<std::size_t>(std::max(lwork, 2 * n)));
    dsytrf_("L", &n, a.data(), &lda, ipiv.data(), ch.work.data(), &lwork, &info, 1);
  }
  if (info > 0) {
    ch.detail = std::string(what) + " " + std::to_string(index) + ": exactly singular pivot";
    return FactorStatus::kSingular;
  }
  ch.anorm = anorm;
  diag_inverse(a, ipiv, dinv);
  Inertia& in = ch.inertia;
  add_pivot_inertia(a.data(), n, ipiv.data(), in);
  if (in.zero > 0) {
    ch.detail = std::string(what) + " " + std::to_string(index) + ": zero eigenvalue";
    return FactorStatus::kSingular;
  }
  return FactorStatus::kOk;
}

FactorStatus StageLdlt::check_condition(const Eigen::MatrixXd& f, const std::vector<int>& ipiv,
                                        const std::vector<double>& dinv, double anorm, double inv_norm_lower,
                                        const char* what, int index, Chain& ch) {
  const auto n = f.rows();
  if (n == 0) return FactorStatus::kOk;
  // A lower bound on ||F^-1||_1 that costs one solve: the columns of F^-1 the caller already has
  // and Higham's alternating test vector. Hager's iteration (4-5 more solves) runs only when
  // that bound leaves the block within kHagerMargin of rcond_min; for a larger margin the bound
  // would have to be that far below the norm, where Hager-Higham is itself a lower bound that
  // is rarely a factor of 10 low.
  double inv_norm = std::max(inv_norm_lower, alternating_norm1_bound(f, ipiv, dinv));
  auto rcond_of = [&](double v) { return anorm > 0 && v > 0 ? 1.0 / (anorm * v) : 0.0; };
  if (!(rcond_of(inv_norm) >= kHagerMargin * options_.rcond_min))
    inv_norm = std::max(inv_norm, hager_norm1_estimate(f, ipiv, dinv));
  const double rcond = rcond_of(inv_norm);
  if (!(rcond >= options_.rcond_min)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.3g", rcond);
    ch.detail = std::string(what) + " " + std::to_string(index) + ": reciprocal condition " + buf;
    return FactorStatus::kIllConditioned;
  }
  return FactorStatus::kOk;
}

// The worker thread of a split elimination: it runs the backward chain's share of each
// factorisation and solve while the calling thread runs the forward chain's. Handing a task over
// costs a cache line, not a wake-up: the worker spins for StageLdltOptions::spin_seconds after
// each task (Ipopt calls the solver every few hundred microseconds within a solve) and only then
// sleeps on a condition variable (waking a sleeping core costs 0.2-0.5 ms on these machines,
// as much as a factorisation).
class StageLdlt::Worker {
 public:
  Worker(StageLdlt* owner, double spin_seconds) : owner_(owner), spin_(spin_seconds), thread_([this] { loop(); }) {}
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  ~Worker() {
    {
      std::lock_guard<std::mutex> g(m_);
      stop_.store(true);
    }
    cv_.notify_one();
    thread_.join();
  }
  void post(Task t, const double* in, double* inout) {
    task_ = t, in_ = in, inout_ = inout, error_ = nullptr;
    posted_.store(posted_.load(std::memory_order_relaxed) + 1, std::memory_order_seq_cst);
    if (sleeping_.load(std::memory_order_seq_cst)) {
      std::lock_guard<std::mutex> g(m_);
      cv_.notify_one();
    }
  }
  void wait() {
    const unsigned n = posted_.load(std::memory_order_relaxed);
    while (done_.load(std::memory_order_acquire) != n) pause();
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
  }
  void loop() {
    unsigned seen = 0;
    for (;;) {
      auto since = std::chrono::steady_clock::now();
      for (unsigned k = 1; posted_.load(std::memory_order_acquire) == seen && !stop_.load(); ++k) {
        pause();
        if (k % 256 != 0) continue;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count() < spin_) continue;
        std::unique_lock<std::mutex> l(m_);
        sleeping_.store(true, std::memory_order_seq_cst);
        cv_.wait(l, [&] { return posted_.load(std::memory_order_seq_cst) != seen || stop_.load(); });
        sleeping_.store(false, std::memory_order_seq_cst);
        since = std::chrono::steady_clock::now();
      }
      if (stop_.load()) return;
      seen = posted_.load(std::memory_order_acquire);
      try {
        owner_->run_backward(task_, in_, inout_);
      } catch (...) {
        error_ = std::current_exception();
      }
      done_.store(seen, std::memory_order_release);
    }
  }

  StageLdlt* owner_;
  double spin_;
  Task task_ = Task::kFactor;
  const double* in_ = nullptr;
  double* inout_ = nullptr;
  std::exception_ptr error_;
  std::atomic<unsigned> posted_{0}, done_{0};
  std::atomic<bool> sleeping_{false}, stop_{false};
  std::mutex m_;
  std::condition_variable cv_;
  std::thread thread_;  // last: it starts once the rest is constructed
};

StageLdlt::StageLdlt() = default;
StageLdlt::~StageLdlt() = default;

void StageLdlt::run_backward(Task t, const double* in, double* inout) {
  switch (t) {
    case Task::kFactor: factor_backward_chain(in); break;
    case Task::kSolveDown: solve_backward_chain_down(in); break;
    case Task::kSolveUp: solve_backward_chain_up(inout); break;
    case Task::kCheck: check_backward_chain(); break;
  }
}

void StageLdlt::start_backward(Task t, const double* in, double* inout) const {
  if (options_.threads < 2) {
    const_cast<StageLdlt*>(this)->run_backward(t, in, inout);  // the chains' state is the object's scratch
    return;
  }
  if (!worker_) worker_ = std::make_unique<Worker>(const_cast<StageLdlt*>(this), options_.spin_seconds);
  worker_->post(t, in, inout);
}

void StageLdlt::finish_backward() const {
  if (options_.threads >= 2 && worker_) worker_->wait();
}

void StageLdlt::assemble(int part, const double* values) {
  const int S = stages();
  for (int s = 0; s < S; ++s) {
    if ((s < mid_ ? 0 : s > mid_ ? 1 : 2) != part) continue;
    Stage& st = stage_[static_cast<std::size_t>(s)];
    st.D.setZero(), st.C.setZero(), st.E.setZero();
  }
  if (part == 2) F_.setZero();
  const std::vector<double*>& dst = dst_[part];
  const std::vector<int>& src = src_[part];
  for (std::size_t q = 0; q < src.size(); ++q) {
    const double v = values[src[q]];
    *dst[2 * q] += v;
    if (double* d = dst[2 * q + 1]) *d += v;
  }
}

FactorStatus StageLdlt::eliminate(int s, Chain& ch, Eigen::MatrixXd& border) {
  Stage& st = stage_[static_cast<std::size_t>(s)];
  const FactorStatus f = factor_block(st.D, st.ipiv, st.dinv, st.scale, "stage", s, ch);
  if (f != FactorStatus::kOk) return f;
  const int nb = border_rows();
  const int no = static_cast<int>(st.out.size());
  const Eigen::Index nw = no + nb;
  // With S_k = P^-1 F P^-1 and F = L D L^T: W = L^-1 P [Q_k  G_k^T], V = D^-1 W, and
  // M = W^T V = [Q_k  G_k^T]^T S_k^-1 [Q_k  G_k^T]. No back substitution: the update needs
  // only M, and solve() applies L^-T once per stage to a combination of V's columns.
  st.W.leftCols(no).setZero();  // the border columns are written whole below
  for (int q = 0; q < no; ++q) {
    const int j = st.out[static_cast<std::size_t>(q)];
    st.W(j, q) = st.scale[j];
  }
  st.W.rightCols(nb) = st.scale.asDiagonal() * st.E.transpose();
  st.anorm = ch.anorm;
  st.gnorm.resize(nb);
  for (int c = 0; c < nb; ++c) st.gnorm[c] = st.W.col(no + c).lpNorm<1>();
  for (Eigen::Index c = 0; c < nw; ++c) ldl_lower(st.D, st.ipiv, st.W.col(c).data());
  ldl_diag_cols(st.ipiv, st.dinv, st.W.data(), st.V.data(), st.D.rows(), nw);
  // M = W^T V (small_product where it sums as Eigen's product, which it replaced; Eigen's
  // where it does not: see small_product_sums_as_eigen).
  if (small_product_sums_as_eigen(nw, st.W.rows(), nw, false)) {
    small_product(st.W.data(), st.W.rows(), 1, st.V.data(), 1, st.V.rows(), nw, st.W.rows(), nw, st.M.data(), nw,
                  ch.pack);
  } else {
    st.M.noalias() = st.W.transpose() * st.V;
  }
  if (st.dir != 0) {
    // The update Ct M_11 Ct^T into the rows of the stage this one couples out to, and the
    // border's G S^-1 C^T = M_21 Ct^T into its border block.
    Stage& tg = stage_[static_cast<std::size_t>(s + st.dir)];
    const std::vector<int>& in = st.dir > 0 ? tg.back : tg.fwd;
    if (st.dir < 0) st.Cr = stage_[static_cast<std::size_t>(s) - 1].C.transpose();
    const Eigen::MatrixXd& ct = st.dir > 0 ? st.C : st.Cr;
    const Eigen::Index nc = ct.rows();
    const Eigen::Index ldm = st.M.rows(), ldu = st.U.rows();
    if (small_product_sums_as_eigen(nc, no, no, true)) {  // T = Ct M11
      small_product(ct.data(), 1, nc, st.M.data(), 1, ldm, nc, no, no, st.T.data(), nc, ch.pack);
    } else {
      st.T.noalias() = ct * st.M.topLeftCorner(no, no);
    }
    if (small_product_sums_as_eigen(nc, no, nc, true)) {  // T Ct^T
      small_product(st.T.data(), 1, nc, ct.data(), nc, 1, nc, no, nc, st.U.data(), ldu, ch.pack);
    } else {
      st.U.leftCols(nc).noalias() = st.T * ct.transpose();
    }
    if (small_product_sums_as_eigen(nc, no, nb, true)) {  // Ct M12
      small_product(ct.data(), 1, nc, st.M.data() + no * ldm, 1, ldm, nc, no, nb, st.U.data() + nc * ldu, ldu, ch.pack);
    } else {
      st.U.rightCols(nb).noalias() = ct * st.M.topRightCorner(no, nb);
    }
    for (Eigen::Index b = 0; b < nc; ++b) {
      const int jb = in[static_cast<std::size_t>(b)];
      for (Eigen::Index a = 0; a < nc; ++a) tg.D(in[static_cast<std::size_t>(a)], jb) -= st.U(a, b);
      for (int r = 0; r < nb; ++r) tg.E(r, jb) -= st.U(b, nc + r);
    }
  }
  border.noalias() -= st.M.bottomRightCorner(nb, nb);
  return FactorStatus::kOk;
}

FactorStatus StageLdlt::check_stage(int s, Chain& ch) {
  const Stage& st = stage_[static_cast<std::size_t>(s)];
  const int nb = border_rows();
  const int no = static_cast<int>(st.out.size());
  // A lower bound on ||F^-1||_1 from what is at hand: the entries of F^-1 among the rows
  // coupling out, (F^-1)_ij = M_ij / (p_i p_j), and F^-1 P g for each border row g (one L^-T each).
  double lower = 0;
  for (int q = 0; q < no; ++q) {
    const int j = st.out[static_cast<std::size_t>(q)];
    double sum = 0;
    for (int r = 0; r < no; ++r) sum += std::abs(st.M(r, q)) / st.scale[st.out[static_cast<std::size_t>(r)]];
    lower = std::max(lower, sum / st.scale[j]);
  }
  for (int c = 0; c < nb; ++c) {
    if (!(st.gnorm[c] > 0)) continue;
    ch.work_v = st.V.col(no + c);
    ldl_upper(st.D, st.ipiv, ch.work_v.data());
    lower = std::max(lower, ch.work_v.lpNorm<1>() / st.gnorm[c]);
  }
  return check_condition(st.D, st.ipiv, st.dinv, st.anorm, lower, "stage", s, ch);
}

void StageLdlt::factor_backward_chain(const double* values) {
  Chain& ch = chain_[1];
  assemble(1, values);
  ch.F.setZero(border_rows(), border_rows());
  for (int s = stages() - 1; s > mid_; --s) {
    if (early_ && early_stop_.load(std::memory_order_relaxed)) return;
    ch.status = eliminate(s, ch, ch.F);
    if (ch.status != FactorStatus::kOk) return;
    if (early_ && wrong_inertia_proven(1, s)) return;
  }
}

int StageLdlt::hidden_negative(int s, Chain& ch) const {
  const Stage& st = stage_[static_cast<std::size_t>(s)];
  const int no = static_cast<int>(st.out.size());
  if (no == 0) return 0;
  // The update is Ct M_11 Ct^T with M_11 = W_o^T D^-1 W_o = Q^T S^-1 Q: it has at most as many
  // negative eigenvalues as M_11, and M_11 at most as many as M_11 - tau I has, counted by its
  // Bunch-Kaufman pivots (Sylvester). tau covers the rounding of M_11's products and of that
  // factorisation (docs/kkt-solver.md).
  double w = 0, v = 0;
  for (int q = 0; q < no; ++q) w = std::max(w, st.W.col(q).norm()), v = std::max(v, st.V.col(q).norm());
  const double tau = kEarlyStopShift * w * v;
  if (!(tau > 0) || !std::isfinite(tau)) return no;
  ch.early_m = st.M.topLeftCorner(no, no);
  ch.early_m.diagonal().array() -= tau;
  ch.early_ipiv.resize(static_cast<std::size_t>(no));
  if (bunch_kaufman_lower(ch.early_m.data(), no, ch.early_ipiv.data()) != 0) return no;
  // The factorisation's backward error, from its growth (Bunch-Kaufman's multipliers are below
  // 2.6 in magnitude; Higham, Accuracy and Stability, 11.1.1): it must stay well inside tau.
  const double mmax = (st.M.topLeftCorner(no, no).cwiseAbs().maxCoeff() + tau);
  double dmax = 0;
  for (int k = 0; k < no; ++k) {
    dmax = std::max(dmax, std::abs(ch.early_m(k, k)));
    if (k + 1 < no && ch.early_ipiv[static_cast<std::size_t>(k)] < 0) dmax = std::max(dmax, std::abs(ch.early_m(k + 1, k)));
  }
  const double unit = std::numeric_limits<double>::epsilon();
  if (!(4.0 * no * no * unit * (mmax + 7.0 * no * dmax) < 0.5 * tau)) return no;
  Inertia shifted;  // a zero eigenvalue of M_11 - tau I is none of M_11's negative ones; counted all the same
  add_pivot_inertia(ch.early_m.data(), no, ch.early_ipiv.data(), shifted);
  const int negative = shifted.negative + shifted.zero;
  return negative;
}

bool StageLdlt::wrong_inertia_proven(int c, int s) {
  Chain& ch = chain_[c];
  ch.zeros_done += stage_[static_cast<std::size_t>(s)].zeros;
  // The stages not yet eliminated hold zero-block rows Z: their Schur complement's Z x Z block
  // is zero but where this chain's last update reached, and it has at least |Z| minus that
  // update's negative eigenvalues negative or zero ones (docs/kkt-solver.md). With the
  // negative pivots already counted, the whole matrix then has more than the required number.
  // The eigenvalues are computed only when the rest of the bound leaves room for them.
  const int other = early_share_[1 - c].load(std::memory_order_relaxed);
  const int counted = ch.zeros_done - ch.inertia.negative;
  int share = counted + static_cast<int>(stage_[static_cast<std::size_t>(s)].out.size());  // the most it can hide
  if (early_base_ + counted + other < 0) share = counted + hidden_negative(s, ch);
  early_share_[c].store(share, std::memory_order_relaxed);
  if (early_base_ + share + other >= 0) return false;
  early_stop_.store(true, std::memory_order_relaxed);
  return true;
}

void StageLdlt::check_backward_chain() {
  Chain& ch = chain_[1];
  ch.status = FactorStatus::kOk;
  for (int s = stages() - 1; s > mid_ && ch.status == FactorStatus::kOk; --s) ch.status = check_stage(s, ch);
}

FactorStatus StageLdlt::finish_condition_test() {
  if (!deferred_) return FactorStatus::kOk;
  deferred_ = false;
  // In the order of the elimination: the forward chain, the backward chain (each stopping at its
  // first failure), the middle stage, the border.
  const bool split = mid_ + 1 < stages();
  if (split) start_backward(Task::kCheck, nullptr, nullptr);
  Chain& ch = chain_[0];
  ch.status = FactorStatus::kOk;
  for (int s = 0; s < mid_ && ch.status == FactorStatus::kOk; ++s) ch.status = check_stage(s, ch);
  if (split) finish_backward();
  for (const Chain& c : chain_)
    if (c.status != FactorStatus::kOk) return detail_ = c.detail, c.status;
  ch.status = check_stage(mid_, ch);
  if (ch.status == FactorStatus::kOk)
    ch.status = check_condition(F_, ipivF_, dinvF_, anormF_, 0.0, "border", 0, ch);
  if (ch.status != FactorStatus::kOk) return detail_ = ch.detail, ch.status;
  return FactorStatus::kOk;
}

FactorStatus StageLdlt::factor(const double* values, int required_negative) {
  deferred_ = false;
  stopped_ = false;
  inertia_ = {};
  detail_.clear();
  for (Chain& ch : chain_) ch.inertia = {}, ch.status = FactorStatus::kOk, ch.detail.clear(), ch.zeros_done = 0;
  const bool split = mid_ + 1 < stages();
  // Early stop: the zero-block rows of this factorisation (those of analyse's set whose diagonal
  // is zero), and the bound's constant part.
  early_ = options_.early_stop && required_negative >= 0;
  if (early_) {
    int zeros = 0;
    for (Stage& st : stage_) {
      st.zeros = 0;
      for (int p : st.zdiag) st.zeros += p < 0 || values[p] == 0.0 ? 1 : 0;
      zeros += st.zeros;
    }
    early_base_ = required_negative - zeros;
    early_share_[0].store(0, std::memory_order_relaxed), early_share_[1].store(0, std::memory_order_relaxed);
    early_stop_.store(early_base_ < 0, std::memory_order_relaxed);
  }
  // The middle stage and the border first: both chains update them. On one thread the forward
  // chain runs first (the same results in either order: the chains share nothing they write).
  assemble(2, values);
  const bool threaded = split && options_.threads >= 2;
  if (threaded) start_backward(Task::kFactor, values, nullptr);
  Chain& ch = chain_[0];
  assemble(0, values);
  for (int s = 0; s < mid_ && ch.status == FactorStatus::kOk; ++s) {
    if (early_ && early_stop_.load(std::memory_order_relaxed)) break;
    ch.status = eliminate(s, ch, F_);
    if (early_ && ch.status == FactorStatus::kOk && wrong_inertia_proven(0, s)) break;
  }
  if (threaded) {
    finish_backward();
  } else if (split && !(early_ && early_stop_.load(std::memory_order_relaxed)) && ch.status == FactorStatus::kOk) {
    run_backward(Task::kFactor, values, nullptr);
  }
  for (const Chain& c : chain_)
    if (c.status != FactorStatus::kOk) return detail_ = c.detail, c.status;
  if (early_ && early_stop_.load(std::memory_order_relaxed)) {
    // Proven: at least required_negative + 1 eigenvalues are negative or zero. The count
    // reported is that bound, the same on one thread or two.
    stopped_ = true;
    inertia_.negative = required_negative + 1;
    inertia_.positive = n_ - inertia_.negative;
    return FactorStatus::kOk;
  }
  ch.status = eliminate(mid_, ch, F_);
  if (ch.status == FactorStatus::kOk) {
    if (split) F_ += chain_[1].F;
    ch.status = factor_block(F_, ipivF_, dinvF_, scaleF_, "border", 0, ch);
    anormF_ = ch.anorm;
  }
  if (ch.status != FactorStatus::kOk) return detail_ = ch.detail, ch.status;
  for (const Chain& c : chain_) {
    inertia_.positive += c.inertia.positive;
    inertia_.negative += c.inertia.negative;
    inertia_.zero += c.inertia.zero;
  }
  deferred_ = true;
  // An inertia the caller will reject needs no condition test (docs/kkt-solver.md).
  if (required_negative >= 0 && inertia_.negative != required_negative) return FactorStatus::kOk;
  return finish_condition_test();
}

void StageLdlt::solve_down(int s, const double* b, const Eigen::VectorXd* cz_prev, const Eigen::VectorXd* cz_next,
                           Eigen::VectorXd& rb, Eigen::VectorXd* cz_out, Chain& ch) const {
  const Stage& st = stage_[static_cast<std::size_t>(s)];
  Eigen::VectorXd& ys = solve_y_[static_cast<std::size_t>(s)];
  const auto ns = static_cast<Eigen::Index>(st.rows.size());
  const int nb = border_rows();
  ys.resize(ns);
  for (Eigen::Index i = 0; i < ns; ++i) ys[i] = b[st.rows[static_cast<std::size_t>(i)]];
  if (cz_prev)
    for (std::size_t a = 0; a < st.back.size(); ++a) ys[st.back[a]] -= (*cz_prev)[static_cast<Eigen::Index>(a)];
  if (cz_next)
    for (std::size_t a = 0; a < st.fwd.size(); ++a) ys[st.fwd[a]] -= (*cz_next)[static_cast<Eigen::Index>(a)];
  ys.array() *= st.scale.array();
  ldl_lower(st.D, st.ipiv, ys.data());
  ldl_diag(st.ipiv, st.dinv, ys.data(), st.D.rows());
  const int no = static_cast<int>(st.out.size());
  ch.wz.noalias() = st.W.transpose() * ys;
  rb -= ch.wz.tail(nb);
  if (cz_out) cz_out->noalias() = (st.dir > 0 ? st.C : st.Cr) * ch.wz.head(no);
}

void StageLdlt::solve_up(int s, const Eigen::VectorXd& xb_border, double* b, Chain& ch) const {
  const Stage& st = stage_[static_cast<std::size_t>(s)];
  Eigen::VectorXd& ys = solve_y_[static_cast<std::size_t>(s)];
  const int nb = border_rows();
  const int no = static_cast<int>(st.out.size());
  ch.c.resize(no + nb);
  if (st.dir != 0) {
    const Stage& tg = stage_[static_cast<std::size_t>(s + st.dir)];
    const std::vector<int>& in = st.dir > 0 ? tg.back : tg.fwd;
    const Eigen::VectorXd& xn = solve_y_[static_cast<std::size_t>(s + st.dir)];  // holds its x by now
    ch.xb.resize(static_cast<Eigen::Index>(in.size()));
    for (std::size_t a = 0; a < in.size(); ++a) ch.xb[static_cast<Eigen::Index>(a)] = xn[in[a]];
    ch.c.head(no).noalias() = (st.dir > 0 ? st.C : st.Cr).transpose() * ch.xb;
  }
  ch.c.tail(nb) = xb_border;
  ys.noalias() -= st.V * ch.c;
  ldl_upper(st.D, st.ipiv, ys.data());
  ys.array() *= st.scale.array();
  for (std::size_t i = 0; i < st.rows.size(); ++i) b[st.rows[i]] = ys[static_cast<Eigen::Index>(i)];
}

void StageLdlt::solve_backward_chain_down(const double* b) const {
  Chain& ch = chain_[1];
  ch.rb.setZero(border_rows());
  const int S = stages();
  for (int s = S - 1; s > mid_; --s) solve_down(s, b, nullptr, s + 1 < S ? &ch.cz : nullptr, ch.rb, &ch.cz, ch);
}

void StageLdlt::solve_backward_chain_up(double* b) const {
  for (int s = mid_ + 1; s < stages(); ++s) solve_up(s, chain_[0].rb, b, chain_[1]);
}

void StageLdlt::solve(double* b) const {
  if (stopped_) throw std::logic_error("StageLdlt::solve: the factorisation stopped early (wrong inertia)");
  if (deferred_) throw std::logic_error("StageLdlt::solve: the factorisation's condition test has not run");
  // Forward: y_k = D^-1 L^-1 P b'_k with b'_k = b_k - C_{k-1} z_{k-1}, where Q^T z_{k-1} and
  // G_{k-1} z_{k-1} are W_{k-1}^T y_{k-1}. Backward: x_k = S_k^-1 (b'_k - C_k^T x_{k+1} - G_k^T x_b)
  // = P L^-T (y_k - V_k [Ct_k^T x_{k+1}; x_b]). A split elimination runs the same from both
  // ends toward the middle stage and back.
  const int S = stages();
  const int nb = border_rows();
  const bool split = mid_ + 1 < S;
  solve_y_.resize(static_cast<std::size_t>(S));
  Chain& ch = chain_[0];
  ch.rb.resize(nb);
  for (int i = 0; i < nb; ++i) ch.rb[i] = b[border_[static_cast<std::size_t>(i)]];
  if (split) start_backward(Task::kSolveDown, b, nullptr);
  for (int s = 0; s < mid_; ++s) solve_down(s, b, s > 0 ? &ch.cz : nullptr, nullptr, ch.rb, &ch.cz, ch);
  if (split) finish_backward();
  solve_down(mid_, b, mid_ > 0 ? &ch.cz : nullptr, split ? &chain_[1].cz : nullptr, ch.rb, nullptr, ch);
  if (split) ch.rb += chain_[1].rb;
  sytrs(F_, ipivF_, dinvF_, scaleF_, ch.rb.data());
  solve_up(mid_, ch.rb, b, ch);
  if (split) start_backward(Task::kSolveUp, nullptr, b);
  for (int s = mid_ - 1; s >= 0; --s) solve_up(s, ch.rb, b, ch);
  if (split) finish_backward();
  for (int i = 0; i < nb; ++i) b[border_[static_cast<std::size_t>(i)]] = ch.rb[i];
}

}  // namespace lunarsite::kkt
