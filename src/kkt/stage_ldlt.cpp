#include "kkt/stage_ldlt.hpp"

#include <algorithm>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

extern "C" {
// LAPACK (Fortran ABI; gfortran passes the length of a character argument last).
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work, const int* lwork,
             int* info, std::size_t uplo_len);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv,
             double* b, const int* ldb, int* info, std::size_t uplo_len);
void dsycon_(const char* uplo, const int* n, const double* a, const int* lda, const int* ipiv, const double* anorm,
             double* rcond, double* work, int* iwork, int* info, std::size_t uplo_len);
}

namespace lunarsite::kkt {
namespace {

// b <- S^-1 b for S = P^-1 F P^-1, F the factorised equilibrated block: S^-1 = P F^-1 P.
void sytrs(const Eigen::MatrixXd& f, const std::vector<int>& ipiv, const Eigen::VectorXd& scale, double* b, int nrhs,
           int ldb) {
  const int n = static_cast<int>(f.rows());
  if (n == 0 || nrhs == 0) return;
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> B(b, n, nrhs, Eigen::OuterStride<>(ldb));
  B = scale.asDiagonal() * B;
  int info = 0;
  const int lda = std::max(1, n);
  dsytrs_("L", &n, &nrhs, f.data(), &lda, ipiv.data(), b, &ldb, &info, 1);
  B = scale.asDiagonal() * B;
}

}  // namespace

std::string StageLdlt::analyse(int n, const int* row_ptr, const int* col, const int* stage,
                               const StageLdltOptions& options) {
  options_ = options;
  n_ = n;
  stage_.clear(), border_.clear(), first_.clear(), second_.clear();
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
  std::vector<char> back(static_cast<std::size_t>(n), 0);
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
  const int nb = static_cast<int>(border_.size());
  if (nb > options.max_border_rows) return "border of " + std::to_string(nb) + " rows is too large";
  for (int s = 0; s < S; ++s) {
    Stage& st = stage_[static_cast<std::size_t>(s)];
    const int ns = static_cast<int>(st.rows.size());
    if (ns > options.max_stage_rows) return "stage of " + std::to_string(ns) + " rows is too large";
    const int next_back = s + 1 < S ? stage_[static_cast<std::size_t>(s) + 1].back : 0;
    st.D.setZero(ns, ns);
    st.C.setZero(next_back, ns);
    st.E.setZero(nb, ns);
    st.X.setZero(ns, next_back + nb);
    st.ipiv.assign(static_cast<std::size_t>(std::max(ns, 1)), 0);
  }
  F_.setZero(nb, nb);
  ipivF_.assign(static_cast<std::size_t>(std::max(nb, 1)), 0);

  // Where each pattern entry goes.
  first_.assign(static_cast<std::size_t>(nnz), Target{nullptr, 0, 0});
  second_.assign(static_cast<std::size_t>(nnz), Target{nullptr, 0, 0});
  for (int i = 0; i < n; ++i) {
    for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
      const int j = col[p];
      const int si = sl[static_cast<std::size_t>(i)], sj = sl[static_cast<std::size_t>(j)];
      const int li = local[static_cast<std::size_t>(i)], lj = local[static_cast<std::size_t>(j)];
      auto& a = first_[static_cast<std::size_t>(p)];
      auto& b = second_[static_cast<std::size_t>(p)];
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
        a = {&stage_[static_cast<std::size_t>(sj)].C, li, lj};
      } else {
        a = {&stage_[static_cast<std::size_t>(si)].C, lj, li};
      }
    }
  }
  return {};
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
  a = scale.asDiagonal() * a * scale.asDiagonal();
  // 1-norm of the (equilibrated) block before it is overwritten (symmetric: max column sum).
  const double anorm = a.cwiseAbs().colwise().sum().maxCoeff();
  int info = 0, lwork = -1;
  double wq = 0;
  dsytrf_("L", &n, a.data(), &lda, ipiv.data(), &wq, &lwork, &info, 1);
  lwork = std::max(1, static_cast<int>(wq));
  std::vector<double> work(static_cast<std::size_t>(std::max(lwork, 2 * n)));
  dsytrf_("L", &n, a.data(), &lda, ipiv.data(), work.data(), &lwork, &info, 1);
  if (info > 0) {
    detail_ = std::string(what) + " " + std::to_string(index) + ": exactly singular pivot";
    return FactorStatus::kSingular;
  }
  double rcond = 0;
  std::vector<int> iwork(static_cast<std::size_t>(n));
  dsycon_("L", &n, a.data(), &lda, ipiv.data(), &anorm, &rcond, work.data(), iwork.data(), &info, 1);
  if (!(rcond >= options_.rcond_min)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.3g", rcond);
    detail_ = std::string(what) + " " + std::to_string(index) + ": reciprocal condition " + buf;
    return FactorStatus::kIllConditioned;
  }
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

FactorStatus StageLdlt::factor(const double* values) {
  inertia_ = {};
  detail_.clear();
  for (Stage& st : stage_) st.D.setZero(), st.C.setZero(), st.E.setZero();
  F_.setZero();
  for (std::size_t p = 0; p < first_.size(); ++p) {
    const Target& a = first_[p];
    (*a.m)(a.r, a.c) += values[p];
    const Target& b = second_[p];
    if (b.m) (*b.m)(b.r, b.c) += values[p];
  }
  const int S = stages();
  const int nb = border_rows();
  for (int s = 0; s < S; ++s) {
    Stage& st = stage_[static_cast<std::size_t>(s)];
    const FactorStatus f = factor_block(st.D, st.ipiv, st.scale, "stage", s);
    if (f != FactorStatus::kOk) return f;
    const int ns = static_cast<int>(st.rows.size());
    const int nc = static_cast<int>(st.C.rows());
    // X = S_k^-1 [C_k^T  G_k^T]
    st.X.leftCols(nc) = st.C.transpose();
    st.X.rightCols(nb) = st.E.transpose();
    sytrs(st.D, st.ipiv, st.scale, st.X.data(), nc + nb, std::max(1, ns));
    if (s + 1 < S) {
      Stage& nx = stage_[static_cast<std::size_t>(s) + 1];
      nx.D.topLeftCorner(nc, nc).noalias() -= st.C * st.X.leftCols(nc);
      nx.E.leftCols(nc).noalias() -= st.E * st.X.leftCols(nc);
    }
    F_.noalias() -= st.E * st.X.rightCols(nb);
  }
  return factor_block(F_, ipivF_, scaleF_, "border", 0);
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
      ws.head(pv.C.rows()).noalias() -= pv.C * w[static_cast<std::size_t>(s) - 1];
    }
    sytrs(st.D, st.ipiv, st.scale, ws.data(), 1, std::max<int>(1, static_cast<int>(ws.size())));
    rb.noalias() -= st.E * ws;
  }
  sytrs(F_, ipivF_, scaleF_, rb.data(), 1, std::max(1, nb));
  for (int s = S - 1; s >= 0; --s) {
    const Stage& st = stage_[static_cast<std::size_t>(s)];
    Eigen::VectorXd& ws = w[static_cast<std::size_t>(s)];
    const Eigen::Index nc = st.C.rows();
    ws.noalias() -= st.X.rightCols(nb) * rb;
    if (s + 1 < S) ws.noalias() -= st.X.leftCols(nc) * w[static_cast<std::size_t>(s) + 1].head(nc);
    for (std::size_t i = 0; i < st.rows.size(); ++i) b[st.rows[i]] = ws[static_cast<Eigen::Index>(i)];
  }
  for (int i = 0; i < nb; ++i) b[border_[static_cast<std::size_t>(i)]] = rb[i];
}

}  // namespace lunarsite::kkt
