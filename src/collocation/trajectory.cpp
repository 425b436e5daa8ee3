#include "lunarsite/collocation/trajectory.hpp"

#include <algorithm>

#include "lunarsite/errors.hpp"

namespace lunarsite {

CollocatedTrajectory::CollocatedTrajectory(const DynamicsModel& model, std::vector<double> t, Eigen::MatrixXd X,
                                           Eigen::MatrixXd U, Eigen::MatrixXd Xm)
    : t_(std::move(t)), X_(std::move(X)), Xm_(std::move(Xm)) {
  const auto n = static_cast<Eigen::Index>(t_.size());
  if (n < 2 || U.cols() != n)
    throw InvalidParameter("trajectory", "needs at least two node times and one control column per node");
  Us_ = U.leftCols(n - 1), Ue_ = U.rightCols(n - 1);
  finish(model);
}

CollocatedTrajectory::CollocatedTrajectory(const DynamicsModel& model, std::vector<double> t, Eigen::MatrixXd X,
                                           Eigen::MatrixXd U_start, Eigen::MatrixXd U_end, Eigen::MatrixXd Xm)
    : t_(std::move(t)), X_(std::move(X)), Us_(std::move(U_start)), Ue_(std::move(U_end)), Xm_(std::move(Xm)) {
  finish(model);
}

void CollocatedTrajectory::finish(const DynamicsModel& model) {
  const auto n = static_cast<Eigen::Index>(t_.size());
  if (n < 2 || X_.cols() != n || Us_.cols() != n - 1 || Ue_.cols() != n - 1 || Xm_.cols() != n - 1 ||
      X_.rows() != model.nx() || Us_.rows() != model.nu() || Ue_.rows() != model.nu() || Xm_.rows() != model.nx())
    throw InvalidParameter("trajectory", "needs at least two node times and matching state, control and midpoint columns");
  for (std::size_t k = 0; k + 1 < t_.size(); ++k)
    if (!(t_[k + 1] > t_[k])) throw InvalidParameter("trajectory", "node times must increase");
  Fs_.resize(X_.rows(), n - 1), Fe_.resize(X_.rows(), n - 1);
  Eigen::VectorXd x(X_.rows()), u(Us_.rows()), f(X_.rows());
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    x = X_.col(k), u = Us_.col(k);
    model.f(x.data(), u.data(), f.data());
    Fs_.col(k) = f;
    x = X_.col(k + 1), u = Ue_.col(k);
    model.f(x.data(), u.data(), f.data());
    Fe_.col(k) = f;
  }
}

bool CollocatedTrajectory::control_jumps_at(int k) const {
  return k > 0 && k < intervals() && Ue_.col(k - 1) != Us_.col(k);
}

std::pair<int, double> locate_on_mesh(const std::vector<double>& t, double at, double inside) {
  const int N = static_cast<int>(t.size()) - 1;
  const auto it = std::upper_bound(t.begin(), t.end(), std::clamp(inside, t.front(), t.back()));
  const int k = std::clamp(static_cast<int>(it - t.begin()) - 1, 0, N - 1);
  const auto kk = static_cast<std::size_t>(k);
  return {k, std::clamp((at - t[kk]) / (t[kk + 1] - t[kk]), 0.0, 1.0)};
}

int CollocatedTrajectory::interval_of(double t) const { return locate_on_mesh(t_, t, t).first; }

void CollocatedTrajectory::interpolate(int k, double s, Eigen::VectorXd& x, Eigen::VectorXd* xdot) const {
  const double h = t_[static_cast<std::size_t>(k) + 1] - t_[static_cast<std::size_t>(k)];
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  x = h00 * X_.col(k) + h10 * h * Fs_.col(k) + h01 * X_.col(k + 1) + h11 * h * Fe_.col(k);
  if (xdot) {
    const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1, d11 = 3 * s * s - 2 * s;
    *xdot = d00 / h * (X_.col(k) - X_.col(k + 1)) + d10 * Fs_.col(k) + d11 * Fe_.col(k);
  }
}

namespace {
double position(const std::vector<double>& t, int k, double at) {
  const double h = t[static_cast<std::size_t>(k) + 1] - t[static_cast<std::size_t>(k)];
  return std::clamp((at - t[static_cast<std::size_t>(k)]) / h, 0.0, 1.0);
}
}  // namespace

Eigen::VectorXd CollocatedTrajectory::state(double t) const {
  if (t_.empty()) throw InvalidParameter("trajectory", "is empty");
  const auto [k, s] = locate_on_mesh(t_, t, t);
  Eigen::VectorXd x;
  interpolate(k, s, x);
  return x;
}

Eigen::VectorXd CollocatedTrajectory::control(double t) const {
  if (t_.empty()) throw InvalidParameter("trajectory", "is empty");
  const auto [k, s] = locate_on_mesh(t_, t, t);
  return (1 - s) * Us_.col(k) + s * Ue_.col(k);
}

Eigen::VectorXd CollocatedTrajectory::control_before(double t) const {
  if (t_.empty()) throw InvalidParameter("trajectory", "is empty");
  t = std::clamp(t, t_.front(), t_.back());
  // The interval ending at t when t is a node.
  const auto it = std::lower_bound(t_.begin(), t_.end(), t);
  const int k = std::clamp(static_cast<int>(it - t_.begin()) - 1, 0, intervals() - 1);
  const double s = position(t_, k, t);
  return (1 - s) * Us_.col(k) + s * Ue_.col(k);
}

Eigen::VectorXd CollocatedTrajectory::control_within(double t, double inside) const {
  if (t_.empty()) throw InvalidParameter("trajectory", "is empty");
  const auto [k, s] = locate_on_mesh(t_, t, inside);
  return (1 - s) * Us_.col(k) + s * Ue_.col(k);
}

}  // namespace lunarsite
