#include "lunarsite/collocation/trajectory.hpp"

#include <algorithm>

#include "lunarsite/errors.hpp"

namespace lunarsite {

CollocatedTrajectory::CollocatedTrajectory(const DynamicsModel& model, std::vector<double> t, Eigen::MatrixXd X,
                                           Eigen::MatrixXd U, Eigen::MatrixXd Xm)
    : t_(std::move(t)), X_(std::move(X)), U_(std::move(U)), Xm_(std::move(Xm)) {
  const auto n = static_cast<Eigen::Index>(t_.size());
  if (n < 2 || X_.cols() != n || U_.cols() != n || Xm_.cols() != n - 1 || X_.rows() != model.nx() ||
      U_.rows() != model.nu() || Xm_.rows() != model.nx())
    throw InvalidParameter("trajectory", "needs at least two node times and matching state, control and midpoint columns");
  for (std::size_t k = 0; k + 1 < t_.size(); ++k)
    if (!(t_[k + 1] > t_[k])) throw InvalidParameter("trajectory", "node times must increase");
  F_.resize(X_.rows(), X_.cols());
  for (Eigen::Index k = 0; k < X_.cols(); ++k) {
    Eigen::VectorXd x = X_.col(k), u = U_.col(k), f(X_.rows());
    model.f(x.data(), u.data(), f.data());
    F_.col(k) = f;
  }
}

int CollocatedTrajectory::interval_of(double t) const {
  const auto it = std::upper_bound(t_.begin(), t_.end(), t);
  const int k = static_cast<int>(it - t_.begin()) - 1;
  return std::clamp(k, 0, intervals() - 1);
}

CollocatedTrajectory::Where CollocatedTrajectory::locate(double t) const {
  if (t_.empty()) throw InvalidParameter("trajectory", "is empty");
  t = std::clamp(t, t_.front(), t_.back());
  const int k = interval_of(t);
  const double h = t_[static_cast<std::size_t>(k) + 1] - t_[static_cast<std::size_t>(k)];
  return {k, h, h > 0 ? (t - t_[static_cast<std::size_t>(k)]) / h : 0.0};
}

Eigen::VectorXd CollocatedTrajectory::state(double t) const {
  const auto [k, h, s] = locate(t);
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
  return h00 * X_.col(k) + h10 * h * F_.col(k) + h01 * X_.col(k + 1) + h11 * h * F_.col(k + 1);
}

Eigen::VectorXd CollocatedTrajectory::control(double t) const {
  const auto [k, h, s] = locate(t);
  (void)h;
  return (1 - s) * U_.col(k) + s * U_.col(k + 1);
}

}  // namespace lunarsite
