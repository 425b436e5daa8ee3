#pragma once
/// @file collocation/ocp.hpp
/// An optimal-control problem with free final time, as the transcription sees it:
///   min  w_tf tf + w^T x(tf)
///   s.t. xdot = f(x, u),  x(0) fixed where x0 is finite,  x(tf) fixed where xf is finite,
///        x_lo <= x(t) <= x_hi,  u_lo <= u(t) <= u_hi,  tf_lo <= tf <= tf_hi.
/// Scales: the NLP works with x / x_scale, u / u_scale and tf / t_scale.
#include <Eigen/Dense>
#include <memory>
#include <utility>
#include <vector>

#include "lunarsite/dynamics.hpp"

namespace lunarsite {

/// Nonlinear path constraints on the state, lo <= c(x) <= hi, held at every node and midpoint
/// of the transcription (e.g. the 3-D lander's tilt cone). Physical units; exact first and
/// second derivatives, like a DynamicsModel.
class StateConstraint {
 public:
  virtual ~StateConstraint() = default;
  virtual int size() const = 0;
  virtual Eigen::VectorXd lower() const = 0;
  virtual Eigen::VectorXd upper() const = 0;
  virtual void eval(const double* x, double* c) const = 0;
  /// J (size x nx); entries outside jacobian_pattern() must be zero.
  virtual void jacobian(const double* x, Eigen::Ref<Eigen::MatrixXd> J) const = 0;
  /// H (nx x nx, symmetric) = sum_i w_i d2 c_i / dx2.
  virtual void hessian(const double* x, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const = 0;
  virtual std::vector<std::pair<int, int>> jacobian_pattern() const = 0;
  /// (j, l), j >= l.
  virtual std::vector<std::pair<int, int>> hessian_pattern() const = 0;
};

struct OcpSpec {
  Eigen::VectorXd x_lo, x_hi, u_lo, u_hi;
  Eigen::VectorXd x0;  ///< initial state; NaN entries are free
  Eigen::VectorXd xf;  ///< final state; NaN entries are free
  double tf_lo = 1e-3, tf_hi = 1e4;
  /// Shortest interval next to a phase break (free switch time), as a fraction of t_scale.
  /// It must stay well above Ipopt's bound relaxation (1e-8).
  double break_gap = 1e-5;
  double tf_weight = 0.0;
  Eigen::VectorXd final_weight;  ///< w, size nx
  Eigen::VectorXd x_scale, u_scale;
  double t_scale = 1.0;
  /// Optional path constraints on the state (separated form only); may be null.
  std::shared_ptr<const StateConstraint> path;
  /// Throws InvalidParameter if sizes disagree with the model or bounds cross.
  void validate(const DynamicsModel& model) const;
};

}  // namespace lunarsite
