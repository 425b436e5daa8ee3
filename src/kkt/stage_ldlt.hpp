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
//
// Split (twisted) elimination, StageLdltOptions::middle: the stages before a middle stage m are
// eliminated forward as above, the stages after it backward (S-1 first, each into the rows of
// the one before it that couple forward, the mirror image of the forward recursion), and m
// last, with both updates. The two chains share nothing but m's disjoint rows and the border's
// sums, which are combined in a fixed order: the result is the same to the bit on one thread or
// two (StageLdltOptions::threads = 2 runs the backward chain on a worker thread).
#include <Eigen/Dense>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

// liblunarsite_kkt is built with hidden visibility (structured_kkt.h). These classes are exported
// as well, for the project's own tests and benchmarks; they are not installed.
#define LUNARSITE_KKT_INTERNAL __attribute__((visibility("default")))

namespace lunarsite::kkt {

struct StageLdltOptions {
  /// A stage pivot whose reciprocal condition number (1-norm, Hager-Higham estimate as in dsycon) is
  /// below this is ill-conditioned: factor() then reports kIllConditioned.
  double rcond_min = 1e-14;
  int max_stage_rows = 1024;  ///< larger stages: not structured (dense cost)
  int max_border_rows = 64;   ///< larger borders: not structured
  /// The caller's stage id of the middle stage of a split elimination (see above), or -1: stage
  /// 0 to S-1. The stages after it must be grouped for a backward elimination: each of their
  /// trailing groups a truncated problem of full row rank (docs/kkt-solver.md).
  int middle = -1;
  /// 1, or 2: the backward chain of a split elimination (factorisation and solves) on a worker
  /// thread of this object, which spins for `spin_seconds` after each task before it sleeps.
  int threads = 1;
  double spin_seconds = 2e-3;
  /// With factor()'s `required_negative`: stop a factorisation as soon as the stages eliminated
  /// prove its inertia wrong (docs/kkt-solver.md, "Stopping a factorisation the caller will
  /// reject"). Ipopt sees the same verdict it would have seen at the end.
  bool early_stop = true;
};

enum class FactorStatus { kOk, kSingular, kIllConditioned };

/// Bunch-Kaufman LDL^T of the lower triangle of a column-major n x n block, in place, with the
/// pivoting, storage and `ipiv` of LAPACK's dsytf2("L") (tested against it). Returns 0, or the
/// 1-based index of the first exactly zero pivot. `fuse`: two consecutive 1x1 pivot steps without
/// an interchange in one pass over the trailing block; the same factor to the bit either way
/// (false: one step at a time, the reference the test compares it with).
LUNARSITE_KKT_INTERNAL int bunch_kaufman_lower(double* a, int n, int* ipiv, bool fuse = true);

/// C = A B for the small products of a stage's elimination: A(i, p) = a[i * ai + p * ap],
/// B(p, j) = b[p * bp + j * bj] (so either may be a transpose), C m x n column-major with leading
/// dimension ldc; `pack` is scratch. Each entry summed as Eigen 3.4's general product sums it on
/// SSE2, to the bit, where small_product_sums_as_eigen says so (tested against it; the .cpp has
/// the order).
LUNARSITE_KKT_INTERNAL void small_product(const double* a, Eigen::Index ai, Eigen::Index ap, const double* b,
                                          Eigen::Index bp, Eigen::Index bj, Eigen::Index m, Eigen::Index k,
                                          Eigen::Index n, double* c, Eigen::Index ldc, std::vector<double>& pack);

/// Whether small_product sums C = A B (m x k times k x n) as Eigen's product does: m > 1,
/// k + m + n >= 20, and not one column from an A stored by rows (`a_by_columns` false).
inline bool small_product_sums_as_eigen(Eigen::Index m, Eigen::Index k, Eigen::Index n, bool a_by_columns) {
  return m > 1 && k + m + n >= 20 && (n > 1 || a_by_columns);
}

struct Inertia {
  int positive = 0, negative = 0, zero = 0;
};

class LUNARSITE_KKT_INTERNAL StageLdlt {
 public:
  StageLdlt();
  ~StageLdlt();
  // The factorisation holds addresses into its own matrices: not copyable.
  StageLdlt(const StageLdlt&) = delete;
  StageLdlt& operator=(const StageLdlt&) = delete;
  /// Pattern of one triangle of the matrix (each unordered pair at most once; duplicates are
  /// summed), 0-based CSR. `stage[i]` is row i's stage (>= 0) or -1 for the border.
  /// Returns an empty string when the pattern fits the stages, else why it does not (then the
  /// object must not be factorised).
  std::string analyse(int n, const int* row_ptr, const int* col, const int* stage, const StageLdltOptions& options);
  /// Numeric factorisation of the values, in the order of the pattern's entries. With
  /// `required_negative` >= 0, the number of negative eigenvalues the caller accepts (Ipopt's
  /// inertia test), a factorisation with another number skips the pivot blocks' condition tests:
  /// it returns kOk with its inertia, and condition_deferred() is true until
  /// finish_condition_test() has run them (solve() needs that). Otherwise the tests run here.
  /// With StageLdltOptions::early_stop, a factorisation whose eliminated stages already prove
  /// more than `required_negative` negative (or zero) eigenvalues stops there: kOk, stopped()
  /// true, and inertia() reports required_negative + 1 negative eigenvalues (a lower bound);
  /// such a factorisation cannot solve.
  FactorStatus factor(const double* values, int required_negative = -1);
  /// After kOk: whether the factorisation stopped early with a proven wrong inertia.
  bool stopped() const { return stopped_; }
  /// After factor() returned kOk: whether its condition tests are still to run.
  bool condition_deferred() const { return deferred_; }
  /// Runs the deferred condition tests (kOk at once when none are): kOk, or kIllConditioned
  /// with detail(), the same verdict factor() would have given without `required_negative`.
  FactorStatus finish_condition_test();
  /// After kOk: the matrix's inertia.
  const Inertia& inertia() const { return inertia_; }
  /// After kSingular / kIllConditioned: which pivot block, in words.
  const std::string& detail() const { return detail_; }
  /// Solves A x = b in place (original row order). Valid after factor() returned kOk and the
  /// condition tests have run (std::logic_error otherwise). Uses the object's scratch space: not
  /// to be called concurrently on one object.
  void solve(double* b) const;
  int stages() const { return static_cast<int>(stage_.size()); }
  int border_rows() const { return static_cast<int>(border_.size()); }
  /// Rows of stage `s` (0-based slot) that couple to the next stage.
  int forward_rows(int s) const { return static_cast<int>(stage_[static_cast<std::size_t>(s)].fwd.size()); }
  /// The stage eliminated last: S-1 unless split.
  int middle_stage() const { return mid_; }
  /// Changes StageLdltOptions::threads (1, or 2) for the factorisations and solves that follow;
  /// between calls only. The results are the same bits either way, so a caller may give a
  /// solve the second core whenever one comes free.
  void set_threads(int threads) { options_.threads = threads >= 2 ? 2 : 1; }
  int threads() const { return options_.threads; }

 private:
  struct Stage {
    std::vector<int> rows;  // global rows in local order: those that couple out last
    std::vector<int> back;  // local rows that couple to the previous stage
    std::vector<int> fwd;   // local rows that couple to the next stage
    // The elimination's direction: +1 forward (into the next stage's back rows), -1 backward
    // (into the previous stage's forward rows), 0 the middle stage (into the border only).
    int dir = 0;
    std::vector<int> out;   // local rows that couple the way the stage is eliminated (Q_k)
    Eigen::MatrixXd D;      // the stage's block, then its Schur complement, then its factor
    Eigen::MatrixXd C;      // (next stage's back rows) x (this stage's forward rows)
    Eigen::MatrixXd Cr;     // dir < 0: the previous stage's C, transposed (its fwd x our back)
    Eigen::MatrixXd E;      // border x this stage: E_k, then G_k
    Eigen::MatrixXd W, V;   // L^-1 P [Q_k  G_k^T] and D^-1 times it (S_k = P^-1 L D L^T P^-1)
    Eigen::MatrixXd M;      // [Q_k  G_k^T]^T S_k^-1 [Q_k  G_k^T] = W^T V
    Eigen::MatrixXd T, U;   // scratch: Ct_k M_11, then [Ct_k M_11 Ct_k^T  Ct_k M_12]
    std::vector<int> ipiv;
    std::vector<double> dinv;  // D^-1, three entries per pivot row (diag_inverse in the .cpp)
    Eigen::VectorXd scale;  // symmetric equilibration of the pivot block: S = P^-1 (P S P) P^-1
    // For the condition test: the 1-norm of the equilibrated pivot block, and of each column of
    // P G_k^T (before the forward substitution).
    double anorm = 0;
    Eigen::VectorXd gnorm;
    // Early stop: the diagonal entries (places in the values, -1 if not in the pattern) of the
    // stage's rows in the zero-block set (analyse), and how many of them are zero now.
    std::vector<int> zdiag;
    int zeros = 0;
  };
  // What one chain of the elimination keeps: its results and its scratch.
  struct Chain {
    Inertia inertia;
    FactorStatus status = FactorStatus::kOk;
    std::string detail;
    double anorm = 0;           // 1-norm of the last equilibrated pivot block
    std::vector<double> work;   // dsytrf's workspace for large blocks
    Eigen::VectorXd work_v;
    std::vector<double> pack;  // small_product's copy of its left operand
    Eigen::MatrixXd F;          // the backward chain's share of the border's update
    int zeros_done = 0;         // early stop: zero-block rows in the stages eliminated so far
    Eigen::MatrixXd early_m;    // early stop: hidden_negative's copy of M_11 (shifted)
    std::vector<int> early_ipiv;
    // Scratch of solve(): the border's right-hand side (or the chain's share of it), the
    // coupling passed on, and the stage products.
    Eigen::VectorXd rb, cz, wz, c, xb;
  };
  class Worker;
  // Equilibrates and factorises a pivot block, adds its inertia; sets ch.anorm to its 1-norm.
  FactorStatus factor_block(Eigen::MatrixXd& a, std::vector<int>& ipiv, std::vector<double>& dinv,
                            Eigen::VectorXd& scale, const char* what, int index, Chain& ch);
  // The reciprocal condition test of a factorised block whose equilibrated 1-norm is `anorm`,
  // given a lower bound on the 1-norm of its inverse.
  FactorStatus check_condition(const Eigen::MatrixXd& f, const std::vector<int>& ipiv,
                               const std::vector<double>& dinv, double anorm, double inv_norm_lower, const char* what,
                               int index, Chain& ch);
  // The condition test of stage s's pivot block, from a lower bound on the norm of its inverse
  // that the elimination's own products give.
  FactorStatus check_stage(int s, Chain& ch);
  void check_backward_chain();
  // Eliminates stage s in its direction: its factor, its update of the stage it couples out to
  // and of `border` (F_ or the backward chain's share).
  FactorStatus eliminate(int s, Chain& ch, Eigen::MatrixXd& border);
  // Early stop: after chain c eliminated stage s, publishes the chain's share of the bound and
  // returns whether the stages both chains have eliminated prove the inertia wrong.
  bool wrong_inertia_proven(int c, int s);
  // At most how many negative eigenvalues the update stage s passes on can hide from the bound.
  int hidden_negative(int s, Chain& ch) const;
  // Zeroes the matrices of part p (0 forward chain, 1 backward chain, 2 middle stage and
  // border) and adds in the values that belong to it.
  void assemble(int part, const double* values);
  void factor_backward_chain(const double* values);
  // One stage of the solve's forward pass: y_s from b and the couplings passed in, the border
  // right-hand side `rb` reduced, the coupling to pass on into `cz_out` (null for the middle
  // stage, which passes none on).
  void solve_down(int s, const double* b, const Eigen::VectorXd* cz_prev, const Eigen::VectorXd* cz_next,
                  Eigen::VectorXd& rb, Eigen::VectorXd* cz_out, Chain& ch) const;
  // One stage of the back substitution, given x of the stage it couples out to and x_b.
  void solve_up(int s, const Eigen::VectorXd& xb_border, double* b, Chain& ch) const;
  void solve_backward_chain_down(const double* b) const;
  void solve_backward_chain_up(double* b) const;
  // The backward chain's share of a factorisation or solve; start_backward runs it on the worker
  // (threads = 2) or here, finish_backward returns once it is done.
  enum class Task { kFactor, kSolveDown, kSolveUp, kCheck };
  void run_backward(Task t, const double* in, double* inout);
  void start_backward(Task t, const double* in, double* inout) const;
  void finish_backward() const;

  int n_ = 0;
  StageLdltOptions options_;
  std::vector<Stage> stage_;
  std::vector<int> border_;
  int mid_ = 0;  // the middle stage; the forward chain is 0..mid_-1, the backward mid_+1..S-1
  Eigen::MatrixXd F_;
  std::vector<int> ipivF_;
  std::vector<double> dinvF_;
  Eigen::VectorXd scaleF_;
  double anormF_ = 0;
  bool deferred_ = false;  // factor() left the condition tests to finish_condition_test()
  bool stopped_ = false;   // factor() stopped early with a proven wrong inertia
  // Early stop (docs/kkt-solver.md): whether this factorisation may stop, the required count
  // minus the zero-block rows, each chain's share of the bound (published for the other
  // chain's thread), and the verdict.
  bool early_ = false;
  int early_base_ = 0;
  std::atomic<int> early_share_[2] = {{0}, {0}};
  std::atomic<bool> early_stop_{false};
  // Per part (see assemble): the pattern entries' addresses, dst[2p] and dst[2p+1] or null,
  // with the entries' places in the values.
  std::vector<double*> dst_[3];
  std::vector<int> src_[3];
  Inertia inertia_;
  std::string detail_;
  mutable Chain chain_[2];  // forward (and middle and border), backward
  // solve(): y_k per stage, then x_k.
  mutable std::vector<Eigen::VectorXd> solve_y_;
  mutable std::unique_ptr<Worker> worker_;
};

}  // namespace lunarsite::kkt
