#pragma once
// LDL^T of a sparse symmetric indefinite matrix by Debian's sequential MUMPS (libdmumps_seq),
// called directly: the structured solver's fallback. Settings follow Ipopt 3.11's own MUMPS
// interface (pivot threshold 1e-6, automatic ordering and scaling, no iterative refinement),
// so that a fallback factorisation behaves as Ipopt's MUMPS path would.
// Not thread-safe across instances (sequential MUMPS keeps global state): callers serialise.
#include <memory>
#include <string>
#include <vector>

#include "kkt/stage_ldlt.hpp"

namespace lunarsite::kkt {

class LUNARSITE_KKT_INTERNAL MumpsLdlt {
 public:
  MumpsLdlt();
  ~MumpsLdlt();
  MumpsLdlt(const MumpsLdlt&) = delete;
  MumpsLdlt& operator=(const MumpsLdlt&) = delete;
  /// Pattern of one triangle, 0-based CSR; symbolic analysis. Empty string on success.
  std::string analyse(int n, const int* row_ptr, const int* col);
  /// Numeric factorisation; kSingular when MUMPS finds the matrix numerically singular.
  FactorStatus factor(const double* values);
  /// Number of negative pivots (INFOG(12)) of the last successful factor().
  int negative_eigenvalues() const { return negative_; }
  const std::string& detail() const { return detail_; }
  /// Solves in place; false on a MUMPS error.
  bool solve(double* b);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int negative_ = 0;
  std::string detail_;
};

}  // namespace lunarsite::kkt
