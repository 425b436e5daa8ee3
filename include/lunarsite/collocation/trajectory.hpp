#pragma once
/// @file collocation/trajectory.hpp
/// A collocated trajectory, evaluable at any time through the collocation polynomials:
/// on each mesh interval the state is the cubic Hermite interpolant of the node states
/// and the derivatives at the interval's ends (it passes through the collocated midpoint),
/// and the control is linear between the interval's start and end controls.
///
/// Controls may jump at a node (at a phase break of a multi-phase transcription): each
/// interval has its own start and end control. Elsewhere the end control of one interval
/// equals the start control of the next. Evaluated exactly at a node, control(t) is the
/// right limit (the start control of the interval beginning there) and control_before(t)
/// the left limit.
#include <Eigen/Dense>
#include <utility>
#include <vector>

#include "lunarsite/dynamics.hpp"

namespace lunarsite {

/// Lookup on a mesh of node times t (increasing, at least two): the interval that holds
/// `inside` (clamped to [t.front(), t.back()]; at a node, the interval starting there) and the
/// normalised position of `at` in that interval, clamped to [0, 1].
std::pair<int, double> locate_on_mesh(const std::vector<double>& t, double at, double inside);

class CollocatedTrajectory {
 public:
  CollocatedTrajectory() = default;
  /// Continuous controls. t: node times (increasing, t[0] = 0); X, U: node states/controls
  /// (one column per node); Xm: midpoint states (one column per interval).
  /// Throws InvalidParameter on mismatched sizes or times that do not increase.
  CollocatedTrajectory(const DynamicsModel& model, std::vector<double> t, Eigen::MatrixXd X, Eigen::MatrixXd U,
                       Eigen::MatrixXd Xm);
  /// Controls that may jump at nodes: U_start, U_end (one column per interval) are each
  /// interval's control at its start and at its end.
  CollocatedTrajectory(const DynamicsModel& model, std::vector<double> t, Eigen::MatrixXd X,
                       Eigen::MatrixXd U_start, Eigen::MatrixXd U_end, Eigen::MatrixXd Xm);

  bool empty() const { return t_.empty(); }
  double final_time() const { return t_.empty() ? 0.0 : t_.back(); }
  int intervals() const { return static_cast<int>(t_.size()) - 1; }
  const std::vector<double>& node_times() const { return t_; }
  const Eigen::MatrixXd& node_states() const { return X_; }
  const Eigen::MatrixXd& midpoint_states() const { return Xm_; }
  /// Control of interval k at its start / its end (one column per interval).
  const Eigen::MatrixXd& start_controls() const { return Us_; }
  const Eigen::MatrixXd& end_controls() const { return Ue_; }
  /// State derivative f(X_k, U_start_k) / f(X_{k+1}, U_end_k) (one column per interval).
  const Eigen::MatrixXd& start_derivatives() const { return Fs_; }
  const Eigen::MatrixXd& end_derivatives() const { return Fe_; }
  /// True where the control jumps at node k (0 < k < intervals()).
  bool control_jumps_at(int k) const;

  /// State and control at time t (clamped to [0, tf]). Throw InvalidParameter when empty.
  Eigen::VectorXd state(double t) const;
  Eigen::VectorXd control(double t) const;
  Eigen::VectorXd control_before(double t) const;
  /// The control of the interval that contains `inside`, at time t clamped to that interval:
  /// picks the side of a jump by a point known to be on it.
  Eigen::VectorXd control_within(double t, double inside) const;
  /// The interpolant on interval k at normalised position s in [0, 1]: state, and its time
  /// derivative when xdot is given. The one place the cubic Hermite basis is written out.
  void interpolate(int k, double s, Eigen::VectorXd& x, Eigen::VectorXd* xdot = nullptr) const;
  /// Index of the interval containing t (the one starting at t when t is a node).
  int interval_of(double t) const;

 private:
  void finish(const DynamicsModel& model);
  std::vector<double> t_;
  Eigen::MatrixXd X_, Us_, Ue_, Xm_, Fs_, Fe_;
};

}  // namespace lunarsite
