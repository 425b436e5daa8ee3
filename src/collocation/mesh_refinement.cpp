#include "lunarsite/collocation/mesh_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lunarsite {

std::vector<double> interval_errors(const DynamicsModel& model, const CollocatedTrajectory& tr) {
  static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  const int nx = model.nx();
  const auto& X = tr.node_states();
  const auto& F = tr.node_derivatives();
  const auto& t = tr.node_times();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(nx);
  for (Eigen::Index k = 0; k < X.cols(); ++k)
    for (int i = 0; i < nx; ++i) scale[i] = std::max(scale[i], 1.0 + std::abs(X(i, k)));
  std::vector<double> err(static_cast<std::size_t>(tr.intervals()));
  Eigen::VectorXd x(nx), xd(nx), f(nx);
  for (int k = 0; k < tr.intervals(); ++k) {
    const double t0 = t[static_cast<std::size_t>(k)], h = t[static_cast<std::size_t>(k) + 1] - t0;
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(nx);
    for (int q = 0; q < 5; ++q) {
      const double s = 0.5 * (gx[q] + 1.0);
      const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
      const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
      const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1, d01 = -d00, d11 = 3 * s * s - 2 * s;
      x = h00 * X.col(k) + h10 * h * F.col(k) + h01 * X.col(k + 1) + h11 * h * F.col(k + 1);
      xd = (d00 * X.col(k) + d01 * X.col(k + 1)) / h + d10 * F.col(k) + d11 * F.col(k + 1);
      const Eigen::VectorXd u = tr.control(t0 + s * h);
      model.f(x.data(), u.data(), f.data());
      acc += 0.5 * h * gw[q] * (xd - f).cwiseAbs();
    }
    err[static_cast<std::size_t>(k)] = acc.cwiseQuotient(scale).maxCoeff();
  }
  return err;
}

std::vector<double> refine_mesh(const std::vector<double>& mesh, const std::vector<double>& errors, double tol,
                                int max_intervals) {
  const std::size_t N = errors.size();
  std::vector<int> parts(N, 1);
  int total = static_cast<int>(N);
  std::vector<std::size_t> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return errors[a] > errors[b]; });
  for (std::size_t k : order) {
    if (!(errors[k] > tol)) break;
    const int want = std::clamp(static_cast<int>(std::ceil(std::cbrt(errors[k] / tol))), 2, 6);
    const int extra = std::min(want - 1, max_intervals - total);
    if (extra <= 0) break;
    parts[k] += extra;
    total += extra;
  }
  std::vector<double> out{0.0};
  for (std::size_t k = 0; k < N; ++k) {
    for (int p = 1; p < parts[k]; ++p)
      out.push_back(mesh[k] + (mesh[k + 1] - mesh[k]) * p / static_cast<double>(parts[k]));
    out.push_back(mesh[k + 1]);
  }
  out.back() = 1.0;
  return out;
}

}  // namespace lunarsite
