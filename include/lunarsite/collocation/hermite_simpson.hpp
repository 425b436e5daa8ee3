#pragma once
/// @file collocation/hermite_simpson.hpp
/// Hermite-Simpson direct collocation with free final time (Hargraves & Paris 1987;
/// Betts, "Practical Methods for Optimal Control", 2nd ed., Sec. 4.6), separated form
/// with midpoint controls tied to the interval's end controls, and optional phase breaks
/// at free switch times.
///
/// Mesh 0 = s_0 < s_1 < ... < s_N = 1 in normalised time. Node k sits at t_k = s_k tf,
/// except at a break: breaks are mesh points strictly inside (0, 1) whose times t_b are
/// free variables, and the control may jump there while the state stays continuous. A
/// break moves between its neighbouring nodes only (each interval next to a break keeps at
/// least spec.break_gap t_scale), so the mesh cannot drift away from the solution; mesh
/// refinement re-centres it. Interval k lasts h_k = t_{k+1} - t_k, linear in tf and the t_b.
///
/// Variables: node states X_k, the start control U_k of every interval (U_N: the last
/// interval's end control), midpoint states Xm_k, one extra control V_b per break (the end
/// control of the interval that ends at it), the break times and tf. Interval k runs from
/// control Ua_k = U_k to Ub_k (U_{k+1}, or V_b at a break); its midpoint control is
/// Um_k = (Ua_k + Ub_k) / 2, so controls are linear on every interval, which removes the
/// node/midpoint control null space of the fully separated form (see the errata).
/// Per interval, with Fa_k = f(X_k, Ua_k), Fb_k = f(X_{k+1}, Ub_k), Fm_k = f(Xm_k, Um_k):
///   Simpson:  X_{k+1} - X_k - h_k/6 (Fa_k + 4 Fm_k + Fb_k) = 0
///   Hermite:  Xm_k - (X_k + X_{k+1})/2 - h_k/8 (Fa_k - Fb_k) = 0
/// then one linear row h_k >= break_gap t_scale per interval next to a break. State bounds
/// hold at nodes and midpoints, control bounds at interval ends (and so at midpoints).
/// Everything is scaled: x/x_scale, u/u_scale, times/t_scale; the defects are divided by
/// x_scale. Jacobian and Hessian of the Lagrangian are exact and sparse.
///
/// Two forms (Betts, Sec. 4.6). Separated: the midpoint states Xm_k are variables and the
/// Hermite defect is a constraint row, as above. Compressed: the Hermite defect
/// is solved for the midpoint, Xm_k = (X_k + X_{k+1})/2 + h_k/8 (Fa_k - Fb_k), and substituted
/// into the Simpson defect. The state bounds at the midpoint become rows
/// x_lo_i <= Xm_k,i <= x_hi_i, one per state with a finite bound, after the Simpson defect of
/// their interval, and the midpoint path constraints (OcpSpec::path) rows c(Xm_k) after them.
/// The two forms have the same solutions. The compressed one removes 2 nx
/// variables and nx rows per interval and adds a row and its slack per bounded state. Its
/// derivatives go through the chain rule of Xm_k (docs/transcription.md).
#include <Eigen/Dense>
#include <map>
#include <random>
#include <vector>

#include "lunarsite/collocation/ocp.hpp"
#include "lunarsite/collocation/trajectory.hpp"
#include "lunarsite/nlp/nlp_problem.hpp"

namespace lunarsite {

/// The multipliers of a solved transcription as functions of time, so that a re-solve on
/// another mesh, or with other scales, can start from them (a primal-dual warm start). They
/// are those of the unscaled problem (objective, defects and variables in physical units).
/// At a solution the Simpson
/// multipliers approximate the (scaled) costate and do not depend on the mesh; the Hermite
/// multipliers and the bound multipliers scale with the quadrature weight of their variable
/// (s), so they are stored per second of that weight: Simpson weight (h_{k-1} + h_k)/6 for a
/// node state, 4 h_k/6 for a midpoint state, h_k/2 per interval end for a control. Bound
/// multipliers are stored net, z_u - z_l. The final node's state-bound multipliers are point
/// values (e.g. m(tf) = m_min), not densities.
struct CollocationDuals {
  std::vector<double> t;                  ///< node times, s
  Eigen::MatrixXd simpson;                ///< nx x N
  Eigen::MatrixXd hermite;                ///< nx x N, per second
  Eigen::MatrixXd x_start, x_mid, x_end;  ///< nx x N, per second of weight
  Eigen::MatrixXd u_start, u_end;         ///< nu x N, per second of weight
  Eigen::VectorXd x_final;                ///< nx, point values
  /// Path-constraint multipliers (OcpSpec::path), per second of the Simpson weight of their
  /// node (nc x N+1; zero at a node without rows) and of their midpoint (nc x N); empty
  /// without path constraints.
  Eigen::MatrixXd path_node, path_mid;
  bool empty() const { return t.empty(); }
};

/// Which Hermite-Simpson form the NLP uses (see above). Separated is the default: with the
/// structured KKT solver it is as fast or faster (docs/reach-performance.md).
enum class HermiteSimpsonForm { kCompressed, kSeparated };

class HermiteSimpson final : public NlpProblem {
 public:
  /// `mesh`: strictly increasing normalised times from 0 to 1 (at least one interval).
  /// `breaks`: phase breaks, each a point of `mesh` strictly inside (0, 1), increasing.
  /// `control_smoothing` (>= 0): weight w of a term added to the NLP's (scaled) objective,
  ///   w * sum_k sum_j (Ub_k,j - Ua_k,j)^2 / u_scale_j^2,
  /// the squared change of each scaled control across each interval (MeshOptions::control_smoothing
  /// says what it is for). 0, the default, is the plain transcription. The physical objective
  /// that solve_ocp reports leaves it out.
  HermiteSimpson(const DynamicsModel& model, const OcpSpec& spec, std::vector<double> mesh,
                 std::vector<double> breaks = {}, HermiteSimpsonForm form = HermiteSimpsonForm::kSeparated,
                 double control_smoothing = 0.0);

  HermiteSimpsonForm form() const { return form_; }
  double control_smoothing() const { return smoothing_; }
  bool separated() const { return form_ == HermiteSimpsonForm::kSeparated; }

  int intervals() const { return N_; }
  int phases() const { return static_cast<int>(breaks_.size()) + 1; }
  const std::vector<double>& mesh() const { return mesh_; }
  const std::vector<double>& breaks() const { return breaks_; }
  // Variable layout (indices into the scaled vector z).
  int ix(int k) const { return k * B_; }
  int iu(int k) const { return k * B_ + nx_; }
  /// Midpoint state of interval k; -1 in the compressed form, which has none.
  int im(int k) const { return separated() ? k * B_ + nx_ + nu_ : -1; }
  /// First constraint row of interval k's Simpson defect (nx rows), of its Hermite defect
  /// (separated form, nx rows) and of its midpoint-bound rows (compressed form, one per
  /// entry of midpoint_bounded_states(), then the midpoint path rows).
  int row_simpson(int k) const { return k * R_; }
  int row_hermite(int k) const { return k * R_ + nx_; }
  int row_midpoint_bounds(int k) const { return k * R_ + nx_; }
  /// Path-constraint rows (OcpSpec::path): node k's first row, or -1 where all the states they
  /// depend on are fixed (e.g. at a given initial state); midpoint k's first row (separated form:
  /// a block after the nodes' rows; compressed: after interval k's midpoint-bound rows).
  int row_path_node(int k) const { return path_node_row_.empty() ? -1 : path_node_row_[static_cast<std::size_t>(k)]; }
  int row_path_mid(int k) const {
    return separated() ? path_mid_row0_ + k * nc_ : k * R_ + nx_ + static_cast<int>(mid_bounded_.size());
  }
  const std::vector<int>& midpoint_bounded_states() const { return mid_bounded_; }
  /// Start / end control of interval k.
  int ia(int k) const { return iu(k); }
  int ib(int k) const { return ib_[static_cast<std::size_t>(k)]; }
  /// End control V_b of the interval that ends at break b.
  int ivb(int b) const { return N_ * B_ + nx_ + nu_ + b * nu_; }
  /// Time of break b; the final time.
  int ibreak(int b) const { return n_ - 1 - static_cast<int>(breaks_.size()) + b; }
  int itf() const { return n_ - 1; }
  /// Length of interval k at a scaled point, s.
  double interval_length(const double* z, int k) const;

  /// Initial point from a trajectory (any mesh): node and midpoint states from its
  /// polynomials, interval end controls from its controls (on the interval's side of any
  /// jump), tf its final time and the break times from this mesh.
  /// With `duals` (from a solve of the same problem on any mesh), the multipliers are
  /// mapped too, for a primal-dual warm start; duals whose sizes do not fit this model, or
  /// whose times do not increase, throw InvalidParameter (the primal point is then set, the
  /// multipliers not).
  void set_initial_guess(const CollocatedTrajectory& guess, const CollocationDuals* duals = nullptr);
  /// A primal starting point (scaled); clears any starting multipliers.
  void set_initial_point(std::vector<double> z) {
    z0_ = std::move(z);
    zl0_.clear(), zu0_.clear(), lambda0_.clear();
  }
  /// Physical trajectory from a scaled point.
  CollocatedTrajectory trajectory(const std::vector<double>& z) const;
  /// The multipliers of a solution of this NLP (NlpResult::solution) as densities in time;
  /// empty for an empty solution. Throws InvalidParameter when its sizes do not fit.
  CollocationDuals duals(const NlpSolution& solution) const;
  /// The sensitivity of the optimum to the given initial state (docs/transcription.md,
  /// "Sensitivity to the initial state"): entry i is d J / d x0_i, J the physical objective
  /// w_tf tf + w^T x(tf), for each state that OcpSpec::x0 gives, and NaN for a free one. At a
  /// solution of this NLP it is the gradient of the Lagrangian with respect to the fixed node-0
  /// state, (grad f + Jac^T lambda) there, which the envelope theorem makes the derivative of
  /// the NLP's optimal value when x0_i changes and the solution follows (the active set
  /// unchanged). It includes the control-smoothing term, times the objective's scale. Empty for
  /// an empty solution. Throws InvalidParameter when its sizes do not fit.
  Eigen::VectorXd initial_state_sensitivity(const NlpSolution& solution) const;
  /// The same for each state's upper bound OcpSpec::x_hi, moved at every node and midpoint
  /// where it applies (not where x0 or xf fixes the state): entry i is d J / d x_hi_i, minus the
  /// sum of the bound's multipliers (Ipopt's z_U, and in the compressed form the midpoint-bound
  /// rows' multipliers on their upper side), scaled back; zero where the bound is nowhere
  /// active, NaN for an infinite bound. With it a parameter that sets both a start state and a
  /// bound (the lander's m0: m(0) = m0 and m <= m0) has its derivative. Empty for an empty
  /// solution. Throws InvalidParameter when its sizes do not fit.
  Eigen::VectorXd upper_bound_sensitivity(const NlpSolution& solution) const;

  // NlpProblem
  int num_variables() const override { return n_; }
  int num_constraints() const override { return m_; }
  void bounds(double* z_l, double* z_u, double* g_l, double* g_u) const override;
  void initial_point(double* z) const override;
  double objective(const double* z) const override;
  void objective_gradient(const double* z, double* grad) const override;
  void constraints(const double* z, double* g) const override;
  const std::vector<int>& jacobian_rows() const override { return jr_; }
  const std::vector<int>& jacobian_cols() const override { return jc_; }
  void jacobian_values(const double* z, double* values) const override;
  const std::vector<int>& hessian_rows() const override { return hr_; }
  const std::vector<int>& hessian_cols() const override { return hc_; }
  void hessian_values(const double* z, double sigma, const double* lambda, double* values) const override;
  bool has_initial_multipliers() const override { return !lambda0_.empty(); }
  void initial_multipliers(double* z_l, double* z_u, double* lambda) const override;
  /// Stage k: node k's state and start control and, for k > 0, everything else of interval
  /// k-1: its midpoint state (separated form), its end control V_b when it ends at a break, its
  /// Hermite (separated form) and Simpson defects (each defect with the state it defines), its
  /// midpoint path rows and, in the compressed form, its midpoint-bound rows. A stage then
  /// couples to the next only through its node's state and control. Border: the break times, tf
  /// and the rows h_k >= break_gap.
  bool stages(std::vector<int>& var_stage, std::vector<int>& con_stage) const override;
  /// The middle is node N/2's stage (N >= 8): intervals before it go with their end node, as
  /// in stages(), those from it on with their start node; the middle stage holds node N/2 and
  /// both intervals beside it.
  bool split_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle) const override;

 private:
  void build_patterns();  // the Jacobian's and Hessian's sparsity, once
  // Throws InvalidParameter unless a solution's z, z_l, z_u and lambda fit this NLP.
  void check_sizes(const NlpSolution& solution) const;
  void map_duals(const CollocationDuals& duals);
  void eval_point(const double* xs, const double* us, double* F, Eigen::MatrixXd* J) const;
  void hess_point(const double* xs, const double* us, const double* w, Eigen::MatrixXd& H) const;
  template <class Sink>
  void jacobian_impl(const double* z, Sink& sink) const;
  template <class Sink>
  void hessian_impl(const double* z, const double* lambda, Sink& sink) const;
  // Compressed form (hermite_simpson_compressed.cpp). Interval k's local variables, in order:
  // X_k, Ua_k, X_{k+1}, Ub_k, then the variables of h_k (hlin_[k]).
  struct Local;
  struct LocalPattern {
    std::vector<std::pair<int, int>> jac;   // (defect row, local variable)
    std::vector<std::pair<int, int>> hess;  // (p, q), local p >= q
  };
  std::vector<int> local_variables(int k) const;
  // Interval k's rows (Simpson defect, midpoint bounds, midpoint path rows), their Jacobian (R_ x nL) and, with
  // `lambda` (R_), the Hessian of lambda . rows (nL x nL) over the interval's local variables. With `random`, the model's values and
  // derivatives are replaced by draws from it (nonzero on the model's patterns): the result's
  // nonzeros are then the structural ones.
  void compressed_local(const double* z, int k, const double* lambda, Local& out, std::mt19937_64* random) const;
  // Scaled Xm_k from its interval's end states, scaled length and scaled end derivatives; or at z.
  Eigen::VectorXd compressed_midpoint(const double* xa, const double* xb, double h, const double* Fa,
                                      const double* Fb) const;
  Eigen::VectorXd compressed_midpoint(const double* z, int k) const;
  void build_local_patterns();
  template <class Sink>
  void compressed_jacobian(const double* z, Sink& sink) const;
  template <class Sink>
  void compressed_hessian(const double* z, const double* lambda, Sink& sink) const;

  const DynamicsModel& model_;
  OcpSpec spec_;
  std::vector<double> mesh_;
  struct Term {
    int var;
    double coef;
  };
  std::vector<double> breaks_;
  // The stages with the intervals before node `split` grouped with their end node, the others
  // with their start node.
  void stage_layout(std::vector<int>& var_stage, std::vector<int>& con_stage, int split) const;
  HermiteSimpsonForm form_;
  double smoothing_ = 0.0;
  // The smoothing term's Hessian entries (sigma times), after the constraints' in one sink.
  template <class Sink>
  void smoothing_hessian(double sigma, Sink& sink) const;
  int nx_, nu_, N_, B_, R_, n_, m_;  // B_: variables per node block, R_: defect rows per interval
  std::map<int, LocalPattern> local_patterns_;
  std::vector<int> mid_bounded_;  // compressed form: states with a finite bound
  int nc_ = 0;                    // path constraints per point
  std::vector<int> path_node_row_;
  int path_mid_row0_ = 0, gap_row0_ = 0;
  std::vector<std::pair<int, int>> pjac_, phess_;  // path-constraint patterns
  // The path rows at row `row` of the point whose (scaled) state starts at z[xi]: their Jacobian
  // and Hessian entries; and those of every node's rows.
  template <class Sink>
  void path_jacobian_at(const double* z, int row, int xi, Sink& sink) const;
  template <class Sink>
  void path_hessian_at(const double* z, const double* lambda, int row, int xi, Sink& sink) const;
  template <class Sink>
  void node_path_jacobian(const double* z, Sink& sink) const;
  template <class Sink>
  void node_path_hessian(const double* z, const double* lambda, Sink& sink) const;
  void path_point(const double* xs, double* c, Eigen::MatrixXd* J) const;      // scaled
  void path_hessian(const double* xs, const double* w, Eigen::MatrixXd& H) const;  // compressed form: by the number of h_k's variables
  std::vector<int> ib_;                  // per interval: index of its end control
  std::vector<std::vector<Term>> hlin_;  // per interval: h_k / t_scale = sum coef * z[var]
  std::vector<int> gap_rows_;            // intervals with a row h_k >= break_gap t_scale
  double obj_scale_ = 1.0;
  std::vector<std::pair<int, int>> jx_, ju_, dx_, hp_;  // patterns
  std::vector<int> jcols_;                             // columns of the model Jacobian pattern
  std::vector<int> jr_, jc_, hr_, hc_;
  std::vector<int> jslot_, hslot_;  // contribution -> unique entry
  // The scaling of the model's Jacobian and Hessian entries (eval_point, hess_point), formed
  // once: t_scale S_j / Sx_i and t_scale S_a S_b, with S the state and control scales.
  Eigen::MatrixXd jscale_, hscale_;
  std::vector<double> z0_;
  std::vector<double> zl0_, zu0_, lambda0_;  // starting multipliers (primal-dual warm start)
};

}  // namespace lunarsite
