#pragma once
/// @file nlp/nlp_problem.hpp
/// A smooth nonlinear program  min f(z)  s.t.  g_l <= g(z) <= g_u,  z_l <= z <= z_u,
/// with exact sparse first and second derivatives. Sparsity patterns are fixed at
/// construction. The solver adapter (Ipopt) only delegates to this interface.
#include <vector>

namespace lunarsite {

/// A solver's final point: primal z, bound multipliers z_l, z_u (size n, >= 0) and
/// constraint multipliers lambda (size m). Empty when the solver returned none. The problem
/// never holds it: results flow out of the solver call, and the problem's owner builds
/// trajectories and duals from them (HermiteSimpson::trajectory, HermiteSimpson::duals).
struct NlpSolution {
  std::vector<double> z, z_l, z_u, lambda;
  bool empty() const { return z.empty(); }
};

class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void bounds(double* z_l, double* z_u, double* g_l, double* g_u) const = 0;
  virtual void initial_point(double* z) const = 0;
  virtual double objective(const double* z) const = 0;
  virtual void objective_gradient(const double* z, double* grad) const = 0;
  virtual void constraints(const double* z, double* g) const = 0;
  /// Jacobian of g: fixed (row, column) pattern, then values in the same order.
  virtual const std::vector<int>& jacobian_rows() const = 0;
  virtual const std::vector<int>& jacobian_cols() const = 0;
  virtual void jacobian_values(const double* z, double* values) const = 0;
  /// Lower triangle (row >= column) of the Hessian of  sigma f(z) + lambda^T g(z).
  virtual const std::vector<int>& hessian_rows() const = 0;
  virtual const std::vector<int>& hessian_cols() const = 0;
  virtual void hessian_values(const double* z, double sigma, const double* lambda, double* values) const = 0;
  /// Starting multipliers for a primal-dual warm start: bound multipliers z_l, z_u (size n,
  /// >= 0) and constraint multipliers lambda (size m). Called only when
  /// has_initial_multipliers() is true.
  virtual bool has_initial_multipliers() const { return false; }
  virtual void initial_multipliers(double* z_l, double* z_u, double* lambda) const {
    (void)z_l, (void)z_u, (void)lambda;
  }
  /// Stages for a structured KKT factorisation (docs/kkt-solver.md): the stage of each
  /// variable (size n) and constraint (size m), >= 0, or -1 for the border (variables and
  /// rows that couple to every stage, such as a free final time). Variables and constraints
  /// of stage k may couple only to stages k - 1, k, k + 1 and the border, through the
  /// Jacobian and the Hessian. Return false when the problem has no such structure.
  virtual bool stages(std::vector<int>& var_stage, std::vector<int>& con_stage) const {
    (void)var_stage, (void)con_stage;
    return false;
  }
  /// Stages for a split elimination, from both ends toward `middle` (a stage id), or -1 and the
  /// stages above when the problem has none: the stages before the middle grouped as above
  /// (every leading group of stages of full row rank), those after it so that every trailing
  /// group is (docs/kkt-solver.md, "Split elimination").
  virtual bool split_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle) const {
    middle = -1;
    return stages(var_stage, con_stage);
  }
};

}  // namespace lunarsite
