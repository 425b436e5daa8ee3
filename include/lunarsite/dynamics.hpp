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

}  // namespace lunarsite
