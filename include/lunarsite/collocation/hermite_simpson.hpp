#pragma once
/// @file collocation/hermite_simpson.hpp
/// Hermite-Simpson direct collocation with free final time (Hargraves & Paris 1987;
/// Betts, "Practical Methods for Optimal Control", 2nd ed., Sec. 4.6), separated form
/// with midpoint controls tied to the nodes.
///
/// Mesh 0 = s_0 < s_1 < ... < s_N = 1 in normalised time s = t / tf; interval k has
/// h_k = (s_{k+1} - s_k) tf. Variables: node states X_k and controls U_k (k = 0..N),
/// midpoint states Xm_k (k = 0..N-1) and tf. The midpoint control is
/// Um_k = (U_k + U_{k+1}) / 2: controls are piecewise linear, which removes the
/// node/midpoint control null space of the fully separated form (see the errata).
/// Per interval, with F_k = f(X_k, U_k) and Fm_k = f(Xm_k, Um_k):
///   Simpson:  X_{k+1} - X_k - h_k/6 (F_k + 4 Fm_k + F_{k+1}) = 0
///   Hermite:  Xm_k - (X_k + X_{k+1})/2 - h_k/8 (F_k - F_{k+1}) = 0
/// State bounds hold at nodes and midpoints, control bounds at nodes (and so at
/// midpoints). Everything is scaled: x/x_scale, u/u_scale, tf/t_scale; the defects are
/// divided by x_scale. Jacobian and Hessian of the Lagrangian are exact and sparse.
#include <Eigen/Dense>
#include <vector>

#include "lunarsite/collocation/ocp.hpp"
#include "lunarsite/collocation/trajectory.hpp"
#include "lunarsite/nlp/nlp_problem.hpp"

namespace lunarsite {

class HermiteSimpson final : public NlpProblem {
 public:
  /// `mesh`: strictly increasing normalised times from 0 to 1 (at least one interval).
  HermiteSimpson(const DynamicsModel& model, const OcpSpec& spec, std::vector<double> mesh);

  int intervals() const { return N_; }
  const std::vector<double>& mesh() const { return mesh_; }
  // Variable layout (indices into the scaled vector z).
  int ix(int k) const { return k * B_; }
  int iu(int k) const { return k * B_ + nx_; }
  int im(int k) const { return k * B_ + nx_ + nu_; }
  int itf() const { return n_ - 1; }

  /// Initial point from a trajectory (any mesh): node and midpoint states from its
  /// polynomials, controls linear, tf its final time.
  void set_initial_guess(const CollocatedTrajectory& guess);
  void set_initial_point(std::vector<double> z) { z0_ = std::move(z); }
  /// Physical trajectory from a scaled point.
  CollocatedTrajectory trajectory(const std::vector<double>& z) const;
  const std::vector<double>& solution() const { return z_sol_; }
  const std::vector<double>& multipliers() const { return lambda_sol_; }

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
  void set_solution(const double* z, const double* lambda) override;

 private:
  void eval_point(const double* xs, const double* us, double* F, Eigen::MatrixXd* J) const;
  void hess_point(const double* xs, const double* us, const double* w, Eigen::MatrixXd& H) const;
  template <class Sink>
  void jacobian_impl(const double* z, Sink& sink) const;
  template <class Sink>
  void hessian_impl(const double* z, const double* lambda, Sink& sink) const;

  const DynamicsModel& model_;
  OcpSpec spec_;
  std::vector<double> mesh_;
  int nx_, nu_, N_, B_, n_, m_;
  double obj_scale_ = 1.0;
  std::vector<std::pair<int, int>> jx_, ju_, dx_, hp_;  // patterns
  std::vector<int> jcols_;                             // columns of the model Jacobian pattern
  std::vector<int> jr_, jc_, hr_, hc_;
  std::vector<int> jslot_, hslot_;  // contribution -> unique entry
  std::vector<double> z0_, z_sol_, lambda_sol_;
};

}  // namespace lunarsite
