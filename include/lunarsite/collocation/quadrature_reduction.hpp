#pragma once
/// @file collocation/quadrature_reduction.hpp
/// A Hermite-Simpson NLP with its quadrature states eliminated (docs/transcription.md,
/// "Quadrature states").
///
/// A state q is a quadrature state when nothing depends on it: no right-hand side f_j and no
/// path constraint reads it, it has no bounds, its initial value is given and its final value
/// is either free (it may carry an objective weight) or given. The lander's downrange x (and
/// the 3-D lander's cross-track y') is one: xdot = vx, and x enters only the objective.
/// Then its collocated values follow from the other variables. The Simpson defects give
///   Q_k = Q_0 + sum_{j<k} q_j,   q_j = h_j/6 (Fa_j + 4 Fm_j + Fb_j)_q,
/// and the Hermite defect gives its midpoint; neither feeds back. So this problem has the
/// full one's variables and rows without the quadrature state's node and midpoint values and
/// its two defects per interval. Its objective weight w_q becomes w_q (Q_0 + sum_j q_j), a
/// term in every stage, and a given final value becomes one border row,
/// Q_0 + sum_j q_j = Q_N (its objective term w_q Q_N is then a constant, as in the full problem). Both problems have the same solutions (expand() maps one to the other
/// exactly), but this one has 4 rows fewer per interval and quadrature state in the separated
/// form: the structured KKT solver's stage blocks shrink from 31 to 27 rows on the planar
/// lander and from 51 to 43 on the 3-D lander.
///
/// Derivatives come from the full problem's: q_j's Jacobian is minus the Simpson row's (without
/// its +-1 on the state itself), and the Hessian of the Lagrangian is the full one's with each
/// eliminated Simpson row weighted by -(sigma w_q + lambda_end), the value the full problem's
/// Simpson multipliers of a quadrature state take at a solution (they are constant in time and
/// its Hermite multipliers are zero).
///
/// An instance evaluates through its full problem at a scratch point, so it is not safe for
/// concurrent calls, like the NLP it wraps; it must not outlive the full problem.
#include <vector>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/nlp/nlp_problem.hpp"

namespace lunarsite {

/// The quadrature states of `model` under `spec` (see above), in increasing order: no entry of
/// the model's Jacobian or Hessian pattern and none of the path constraint's has the state as a
/// column, both its bounds are infinite, x0 gives it, and xf either gives it or leaves it free.
std::vector<int> quadrature_states(const DynamicsModel& model, const OcpSpec& spec);

class QuadratureReduction final : public NlpProblem {
 public:
  /// `states`: quadrature states of the full problem's model and spec, increasing (usually
  /// quadrature_states()). Throws InvalidParameter when one is not, or when the full problem's
  /// patterns contradict it.
  QuadratureReduction(const HermiteSimpson& full, std::vector<int> states);

  const HermiteSimpson& full() const { return full_; }
  const std::vector<int>& states() const { return states_; }
  /// The full problem's variable for each of this problem's (increasing).
  const std::vector<int>& kept_variables() const { return kept_var_; }
  /// A full point's restriction to this problem's variables.
  std::vector<double> reduce(const std::vector<double>& z_full) const;
  /// A solution of this problem as one of the full problem: the quadrature states' node and
  /// midpoint values from their defects (a given final value exactly, the end row's residual
  /// then in the last Simpson defect), their Simpson multipliers -(w_q + lambda_end) and
  /// their Hermite and bound multipliers zero. Empty for an empty solution. Throws
  /// InvalidParameter when the sizes do not fit.
  NlpSolution expand(const NlpSolution& reduced) const;

  // NlpProblem
  int num_variables() const override { return static_cast<int>(kept_var_.size()); }
  int num_constraints() const override { return static_cast<int>(kept_row_.size() + end_.size()); }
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
  bool has_initial_multipliers() const override { return full_.has_initial_multipliers(); }
  void initial_multipliers(double* z_l, double* z_u, double* lambda) const override;
  /// The full problem's stages; the final-value rows are border rows.
  bool stages(std::vector<int>& var_stage, std::vector<int>& con_stage) const override;
  bool split_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle) const override;

 private:
  bool reduce_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle, bool split) const;
  struct Quadrature {
    int state;
    std::vector<int> simpson_rows;  // full rows, one per interval
    std::vector<int> hermite_rows;  // separated form; empty otherwise
    double q0 = 0.0;                // scaled initial value
    double weight = 0.0;            // its objective gradient (scaled, as the full objective's); 0 with an end row
    int end_row = -1;               // this problem's row Q_0 + sum q_j, when the final value is given
    double qf = 0.0;                // scaled final value then
    double constant = 0.0;          // and the objective's term, w_q Q_N: a constant
  };
  // The full point for z: kept variables from z, the quadrature states 0; and the full
  // constraints (and Jacobian values) there, kept until z changes.
  void at(const double* z, bool jacobian) const;
  // sum_j q_j of quadrature i, from the full constraints at the current point.
  double increment(const Quadrature& q) const;

  const HermiteSimpson& full_;
  std::vector<int> states_;
  std::vector<Quadrature> quad_;
  std::vector<int> kept_var_, kept_row_;  // this problem's -> full
  std::vector<int> end_;                  // quadratures with an end row, in row order
  std::vector<int> jr_, jc_, hr_, hc_;
  std::vector<int> jkept_;  // per entry of jr_ in a kept row: its full entry
  struct Term {
    int entry;  // full Jacobian entry of a Simpson row of the quadrature, on a kept column
    int col;    // that column in this problem
    int slot;   // this problem's entry of the end row for that column, or -1
  };
  std::vector<std::vector<Term>> qjac_;  // per quadrature
  std::vector<int> hkept_;               // per entry of hr_: its full entry
  // Scratch of the full problem's size: point, objective gradient, constraints, Jacobian values,
  // multipliers, Hessian values.
  mutable std::vector<double> zf_, df_, gf_, jf_, lf_, hf_;
  mutable std::vector<double> last_z_;
  mutable bool have_g_ = false, have_j_ = false;
};

}  // namespace lunarsite
