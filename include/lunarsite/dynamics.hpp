#pragma once
/// @file dynamics.hpp
/// Dynamics models xdot = f(x, u) with analytic first and second derivatives.
/// The transcription sees only this interface, so another vehicle model can be
/// dropped in without touching it.
#include <Eigen/Dense>
#include <utility>
#include <vector>

#include "lunarsite/vehicle.hpp"

namespace lunarsite {

class DynamicsModel {
 public:
  virtual ~DynamicsModel() = default;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  /// out = f(x, u); x has nx entries, u has nu.
  virtual void f(const double* x, const double* u, double* out) const = 0;
  /// J (nx by nx+nu) = [df/dx, df/du]; only entries of jacobian_pattern() need be set,
  /// the others must be zero.
  virtual void jacobian(const double* x, const double* u, Eigen::Ref<Eigen::MatrixXd> J) const = 0;
  /// H (nx+nu square, symmetric) = sum_i w_i * d2 f_i / d(x,u)^2.
  virtual void hessian(const double* x, const double* u, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const = 0;
  /// Structural nonzeros (row, column) of the Jacobian.
  virtual std::vector<std::pair<int, int>> jacobian_pattern() const = 0;
  /// Structural nonzeros (j, l), j >= l, of the weighted Hessian, for any weights.
  virtual std::vector<std::pair<int, int>> hessian_pattern() const = 0;
};

/// The paper's planar lander, eq. (1) with the errata:
///   xdot = Vx, hdot = Vh, Vxdot = T_D cos(theta)/m, Vhdot = T_D sin(theta)/m - g,
///   mdot = -(T_D + A)/(Isp g0), thetadot = q, qdot = T_att L_T / Izz.
/// State x = [x, h, Vx, Vh, m, theta, q]. Controls: absolute fuel u = [T_D, T+, T-] with
/// T_att = T+ - T- and A = T+ + T-; signed fuel u = [T_D, T_att] with A = T_att.
class LanderModel final : public DynamicsModel {
 public:
  enum State { kX = 0, kH, kVx, kVh, kM, kTheta, kQ };
  explicit LanderModel(const VehicleParams& p);
  int nx() const override { return 7; }
  int nu() const override { return signed_ ? 2 : 3; }
  void f(const double* x, const double* u, double* out) const override;
  void jacobian(const double* x, const double* u, Eigen::Ref<Eigen::MatrixXd> J) const override;
  void hessian(const double* x, const double* u, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const override;
  std::vector<std::pair<int, int>> jacobian_pattern() const override;
  std::vector<std::pair<int, int>> hessian_pattern() const override;
  /// Signed attitude thrust from a control vector.
  double attitude_thrust(const double* u) const { return signed_ ? u[1] : u[1] - u[2]; }
  const VehicleParams& params() const { return p_; }

 private:
  VehicleParams p_;
  bool signed_;
  double c_;  // Isp * g0
};

/// The 3-D lander of docs/lander-3d.md for one bearing phi: x' along phi, y' 90 deg to its left,
/// h up. State x = [x', y', h, vx', vy', vh, m, alpha, beta, q_alpha, q_beta]; the thrust axis is
/// b = (sin alpha cos beta, sin beta, cos alpha cos beta), so
///   v' = (T_D / m) b - g e_h,  mdot = -(T_D + A)/(Isp g0),
///   alpha' = q_alpha, beta' = q_beta, q_alpha' = T_alpha L_T / Izz, q_beta' = T_beta L_T / Izz.
/// The two attitude channels are decoupled small-rotation axes: gyroscopic coupling between
/// them is neglected. Controls: absolute fuel u = [T_D, Ta+, Ta-, Tb+, Tb-] with
/// T_alpha = Ta+ - Ta-, T_beta = Tb+ - Tb- and A = Ta+ + Ta- + Tb+ + Tb-; signed fuel
/// u = [T_D, T_alpha, T_beta] with A = -(T_alpha + T_beta), the paper's signed variant with
/// the sign that alpha = 90 deg - theta gives it. With beta = 0 and no cross-track motion it is
/// LanderModel with alpha = 90 deg - theta, q_alpha = -q and T_alpha = -T_att (tested).
class Lander3dModel final : public DynamicsModel {
 public:
  enum State { kX = 0, kY, kH, kVx, kVy, kVh, kM, kAlpha, kBeta, kQa, kQb };
  explicit Lander3dModel(const VehicleParams& p);
  int nx() const override { return 11; }
  int nu() const override { return signed_ ? 3 : 5; }
  void f(const double* x, const double* u, double* out) const override;
  void jacobian(const double* x, const double* u, Eigen::Ref<Eigen::MatrixXd> J) const override;
  void hessian(const double* x, const double* u, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const override;
  std::vector<std::pair<int, int>> jacobian_pattern() const override;
  std::vector<std::pair<int, int>> hessian_pattern() const override;
  /// Signed attitude thrusts (alpha, beta channels) from a control vector.
  double alpha_thrust(const double* u) const { return signed_ ? u[1] : u[1] - u[2]; }
  double beta_thrust(const double* u) const { return signed_ ? u[2] : u[3] - u[4]; }
  const VehicleParams& params() const { return p_; }

 private:
  VehicleParams p_;
  bool signed_;
  double c_;  // Isp * g0
};

}  // namespace lunarsite
