#pragma once
/// @file collocation/trajectory.hpp
/// A collocated trajectory, evaluable at any time through the collocation polynomials:
/// on each mesh interval the state is the cubic Hermite interpolant of the node states
/// and derivatives (which passes through the collocated midpoint), the control is linear.
#include <Eigen/Dense>
#include <vector>

#include "lunarsite/dynamics.hpp"

namespace lunarsite {

class CollocatedTrajectory {
 public:
  CollocatedTrajectory() = default;
  /// t: node times (increasing, t[0] = 0); X, U: node states/controls (one column per node);
  /// Xm: midpoint states (one column per interval). Throws InvalidParameter on mismatched sizes.
  CollocatedTrajectory(const DynamicsModel& model, std::vector<double> t, Eigen::MatrixXd X, Eigen::MatrixXd U,
                       Eigen::MatrixXd Xm);

  bool empty() const { return t_.empty(); }
  double final_time() const { return t_.empty() ? 0.0 : t_.back(); }
  const std::vector<double>& node_times() const { return t_; }
  const Eigen::MatrixXd& node_states() const { return X_; }
  const Eigen::MatrixXd& node_controls() const { return U_; }
  const Eigen::MatrixXd& midpoint_states() const { return Xm_; }
  const Eigen::MatrixXd& node_derivatives() const { return F_; }
  int intervals() const { return static_cast<int>(t_.size()) - 1; }

  /// State and control at time t (clamped to [0, tf]). Throw InvalidParameter when empty.
  Eigen::VectorXd state(double t) const;
  Eigen::VectorXd control(double t) const;
  /// Index of the interval containing t.
  int interval_of(double t) const;

 private:
  struct Where {
    int k;     // interval
    double h;  // its length, s
    double s;  // normalised position in it, [0, 1]
  };
  Where locate(double t) const;
  std::vector<double> t_;
  Eigen::MatrixXd X_, U_, Xm_, F_;
};

}  // namespace lunarsite
