#pragma once
// Block LDL^T of a symmetric indefinite matrix whose rows are grouped into stages that only
// couple to neighbouring stages, plus a small dense border (e.g. the free final time).
// docs/kkt-solver.md states the algorithm; this header the interface.
//
// With the rows ordered stage 0, ..., stage S-1, border, the matrix is
//   [ D_0  C_0^T                    E_0^T ]
//   [ C_0  D_1   C_1^T              E_1^T ]
//   [      C_1   D_2   ...          ...   ]
//   [                  C_{S-2} D_{S-1} E_{S-1}^T ]
//   [ E_0  E_1   ...           E_{S-1} F  ]
// and block Gaussian elimination stage by stage gives the Schur complements
//   S_0 = D_0,  S_{k+1} = D_{k+1} - C_k S_k^-1 C_k^T,
//   G_0 = E_0,  G_{k+1} = E_{k+1} - G_k S_k^-1 C_k^T,
//   F_S = F - sum_k G_k S_k^-1 G_k^T.
// Each S_k and F_S is equilibrated symmetrically (P S P with P = diag(1/sqrt(max_j |s_ij|)),
// which leaves the inertia alone) and factorised densely by Bunch-Kaufman (LAPACK dsytrf). The inertia of the
// matrix is the sum of the inertias of the S_k and of F_S (Haynsworth), so it is exact without
// any pivoting across stages. Only the rows of stage k+1 that couple back to stage k enter
// C_k, and only the rows of stage k that couple forward (the columns of C_k with an entry in
// the pattern) enter the update: with C_k = Ct_k Q_k^T (Q_k selecting those rows),
//   C_k S_k^-1 C_k^T = Ct_k (Q_k^T S_k^-1 Q_k) Ct_k^T,
// and with S_k = P^-1 L D L^T P^-1, Q_k^T S_k^-1 Q_k = W^T D^-1 W for W = L^-1 P Q_k: a forward
// substitution of |forward| + border columns and no back substitution. The forward rows are
// ordered last within their stage, so that substitution starts near the end of the block.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace lunarsite::kkt {

struct StageLdltOptions {
  /// A stage pivot whose reciprocal condition number (1-norm, Hager-Higham estimate as in dsycon) is
  /// below this is ill-conditioned: factor() then reports kIllConditioned.
  double rcond_min = 1e-14;
  int max_stage_rows = 1024;  ///< larger stages: not structured (dense cost)
  int max_border_rows = 64;   ///< larger borders: not structured
};

enum class FactorStatus { kOk, kSingular, kIllConditioned };

/// Bunch-Kaufman LDL^T of the lower triangle of a column-major n x n block, in place, with the
/// pivoting, storage and `ipiv` of LAPACK's dsytf2("L") (tested against it). Returns 0, or the
/// 1-based index of the first exactly zero pivot.
int bunch_kaufman_lower(double* a, int n, int* ipiv);

struct Inertia {
  int positive = 0, negative = 0, zero = 0;
};

class StageLdlt {
 public:
  StageLdlt() = default;
  // The factorisation holds addresses into its own matrices: not copyable.
  StageLdlt(const StageLdlt&) = delete;
  StageLdlt& operator=(const StageLdlt&) = delete;
  /// Pattern of one triangle of the matrix (each unordered pair at most once; duplicates are
  /// summed), 0-based CSR. `stage[i]` is row i's stage (>= 0) or -1 for the border.
  /// Returns an empty string when the pattern fits the stages, else why it does not (then the
  /// object must not be factorised).
  std::string analyse(int n, const int* row_ptr, const int* col, const int* stage, const StageLdltOptions& options);
  /// Numeric factorisation of the values, in the order of the pattern's entries.
  FactorStatus factor(const double* values);
  /// After kOk: the matrix's inertia.
  const Inertia& inertia() const { return inertia_; }
  /// After kSingular / kIllConditioned: which pivot block, in words.
  const std::string& detail() const { return detail_; }
  /// Solves A x = b in place (original row order). Valid after factor() returned kOk. Uses the
  /// object's scratch space: not to be called concurrently on one object.
  void solve(double* b) const;
  int stages() const { return static_cast<int>(stage_.size()); }
  int border_rows() const { return static_cast<int>(border_.size()); }
  /// Rows of stage `s` (0-based slot) that couple to the next stage.
  int forward_rows(int s) const { return static_cast<int>(stage_[static_cast<std::size_t>(s)].fwd.size()); }

 private:
  struct Stage {
    std::vector<int> rows;  // global rows in local order: those that couple forward last
    std::vector<int> back;  // local rows that couple to the previous stage (the rows of its Ct)
    std::vector<int> fwd;   // local rows that couple to the next stage (Q_k; the columns of Ct_k)
    Eigen::MatrixXd D;      // the stage's block, then its Schur complement, then its factor
    Eigen::MatrixXd C;      // Ct_k: (next stage's back rows) x (this stage's forward rows)
    Eigen::MatrixXd E;      // border x this stage: E_k, then G_k
    Eigen::MatrixXd W, V;   // L^-1 P [Q_k  G_k^T] and D^-1 times it (S_k = P^-1 L D L^T P^-1)
    Eigen::MatrixXd M;      // [Q_k  G_k^T]^T S_k^-1 [Q_k  G_k^T] = W^T V
    Eigen::MatrixXd T, U;   // scratch: Ct_k M_11, then [Ct_k M_11 Ct_k^T  Ct_k M_12]
    std::vector<int> ipiv;
    std::vector<double> dinv;  // D^-1, three entries per pivot row (diag_inverse in the .cpp)
    Eigen::VectorXd scale;  // symmetric equilibration of the pivot block: S = P^-1 (P S P) P^-1
  };
  // Equilibrates and factorises a pivot block, adds its inertia; sets anorm_ to its 1-norm.
  FactorStatus factor_block(Eigen::MatrixXd& a, std::vector<int>& ipiv, std::vector<double>& dinv,
                            Eigen::VectorXd& scale, const char* what, int index);
  // The reciprocal condition test of the block just factorised (anorm_), given a lower bound
  // on the 1-norm of its inverse.
  FactorStatus check_condition(const Eigen::MatrixXd& f, const std::vector<int>& ipiv,
                               const std::vector<double>& dinv, double inv_norm_lower, const char* what, int index);

  int n_ = 0;
  StageLdltOptions options_;
  std::vector<Stage> stage_;
  std::vector<int> border_;
  Eigen::MatrixXd F_;
  std::vector<int> ipivF_;
  std::vector<double> dinvF_;
  Eigen::VectorXd scaleF_;
  std::vector<double*> dst_;            // per pattern entry p: dst_[2p], and dst_[2p+1] or null
  Inertia inertia_;
  std::string detail_;
  std::vector<double> work_;  // dsytrf's workspace for large blocks
  double anorm_ = 0;          // 1-norm of the last equilibrated pivot block
  Eigen::VectorXd work_v_, gnorm_;  // scratch of factor()
  // Scratch of solve(), kept to spare the allocations: one object, one solve at a time.
  mutable std::vector<Eigen::VectorXd> solve_y_;
  mutable Eigen::VectorXd solve_rb_, solve_cz_, solve_wz_, solve_c_, solve_xb_;
};

}  // namespace lunarsite::kkt
