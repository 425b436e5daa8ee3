#include "lunarsite/collocation/mesh_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "lunarsite/errors.hpp"

namespace lunarsite {

std::vector<double> interval_errors(const DynamicsModel& model, const CollocatedTrajectory& tr) {
  if (tr.empty()) return {};
  static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  const int nx = model.nx();
  const auto& X = tr.node_states();
  const auto& t = tr.node_times();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(nx);
  for (Eigen::Index k = 0; k < X.cols(); ++k)
    for (int i = 0; i < nx; ++i) scale[i] = std::max(scale[i], 1.0 + std::abs(X(i, k)));
  std::vector<double> err(static_cast<std::size_t>(tr.intervals()));
  Eigen::VectorXd x(nx), xd(nx), f(nx);
  for (int k = 0; k < tr.intervals(); ++k) {
    const double h = t[static_cast<std::size_t>(k) + 1] - t[static_cast<std::size_t>(k)];
    const Eigen::VectorXd ua = tr.start_controls().col(k), ub = tr.end_controls().col(k);
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(nx);
    for (int q = 0; q < 5; ++q) {
      const double s = 0.5 * (gx[q] + 1.0);
      tr.interpolate(k, s, x, &xd);
      const Eigen::VectorXd u = (1 - s) * ua + s * ub;
      model.f(x.data(), u.data(), f.data());
      acc += 0.5 * h * gw[q] * (xd - f).cwiseAbs();
    }
    err[static_cast<std::size_t>(k)] = acc.cwiseQuotient(scale).maxCoeff();
  }
  return err;
}

std::vector<double> control_jumps(const CollocatedTrajectory& tr, const Eigen::VectorXd& u_lo,
                                  const Eigen::VectorXd& u_hi) {
  const auto& Ua = tr.start_controls();
  const auto& Ub = tr.end_controls();
  std::vector<double> j(static_cast<std::size_t>(tr.intervals()), 0.0);
  for (int k = 0; k < tr.intervals(); ++k)
    for (Eigen::Index c = 0; c < Ua.rows(); ++c) {
      const double range = u_hi[c] - u_lo[c];
      if (range > 0) j[static_cast<std::size_t>(k)] = std::max(j[static_cast<std::size_t>(k)], std::abs(Ub(c, k) - Ua(c, k)) / range);
    }
  return j;
}

std::vector<double> refine_mesh(const std::vector<double>& mesh, const std::vector<double>& errors, double tol,
                                const std::vector<double>& jumps, double jump_tol, double min_length,
                                int max_intervals, int jump_parts, double max_length_ratio, double max_growth) {
  const std::size_t N = errors.size();
  if (mesh.size() != N + 1 || jumps.size() != N)
    throw InvalidParameter("mesh", "needs one error and one jump per interval");
  if (jump_parts < 2) throw InvalidParameter("jump_parts", "must be >= 2");
  if (max_length_ratio != 0 && !(max_length_ratio > 1)) throw InvalidParameter("max_length_ratio", "must be 0 or > 1");
  if (max_growth != 0 && !(max_growth > 1)) throw InvalidParameter("max_growth", "must be 0 or > 1");
  std::vector<int> parts(N, 1);
  int total = static_cast<int>(N);
  for (std::size_t k = 0; k < N && total < max_intervals; ++k)
    if (jumps[k] > jump_tol && mesh[k + 1] - mesh[k] > 2 * min_length) {
      const int p = std::clamp(static_cast<int>((mesh[k + 1] - mesh[k]) / min_length), 2, jump_parts);
      parts[k] = std::min(p, 1 + max_intervals - total), total += parts[k] - 1;
    }
  std::vector<std::size_t> order(N);
  std::iota(order.begin(), order.end(), 0);
  auto ratio = [&](std::size_t k) { return errors[k] / (tol * (mesh[k + 1] - mesh[k])); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ratio(a) > ratio(b); });
  for (std::size_t k : order) {
    if (!(ratio(k) > 1.0)) break;
    const int want = std::clamp(static_cast<int>(std::ceil(std::sqrt(std::sqrt(ratio(k))))), 2, 6);
    const int extra = std::min(want - parts[k], max_intervals - total);
    if (extra <= 0) break;  // budget spent, or reached an interval already split at a jump
    parts[k] += extra;
    total += extra;
  }
  if (max_length_ratio > 0) {  // even out the coarse part of the mesh
    std::vector<double> len(N);
    for (std::size_t k = 0; k < N; ++k) len[k] = mesh[k + 1] - mesh[k];
    std::nth_element(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(N / 2), len.end());
    double cap = max_length_ratio * len[N / 2];
    // The intervals this pass adds with every interval at most c long.
    auto added = [&](double c) {
      long extra = 0;
      for (std::size_t k = 0; k < N; ++k)
        extra += std::max(0L, static_cast<long>(std::ceil((mesh[k + 1] - mesh[k]) / c)) - parts[k]);
      return extra;
    };
    const double budget = max_growth > 0 ? (max_growth - 1) * static_cast<double>(N) : 0.0;
    if (max_growth > 0 && static_cast<double>(added(cap)) > budget) {
      // The shortest cap within the budget (added() falls as the cap grows; at 1, the whole
      // horizon, it adds nothing): bisection to the rounding.
      double lo = cap, hi = 1.0;
      for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        (static_cast<double>(added(mid)) > budget ? lo : hi) = mid;
      }
      cap = hi;
    }
    for (std::size_t k = 0; k < N && total < max_intervals; ++k) {
      const int need = std::min(static_cast<int>(std::ceil((mesh[k + 1] - mesh[k]) / cap)), parts[k] + max_intervals - total);
      if (need > parts[k]) total += need - parts[k], parts[k] = need;
    }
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
