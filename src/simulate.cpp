#include "lunarsite/simulate.hpp"

#include <algorithm>
#include <cmath>

namespace lunarsite {

Simulation simulate(const DynamicsModel& model, const Eigen::VectorXd& x0, const CollocatedTrajectory& ctl,
                    const SimulationOptions& o) {
  // Dormand-Prince 5(4) tableau.
  static const double c[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
  static const double a[7][6] = {{0},
                                 {1.0 / 5},
                                 {3.0 / 40, 9.0 / 40},
                                 {44.0 / 45, -56.0 / 15, 32.0 / 9},
                                 {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
                                 {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
                                 {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
  static const double b5[7] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0};
  static const double b4[7] = {5179.0 / 57600, 0, 7571.0 / 16695, 393.0 / 640, -92097.0 / 339200, 187.0 / 2100,
                               1.0 / 40};
  const int nx = model.nx();
  Simulation sim;
  Eigen::VectorXd x = x0;
  sim.t.push_back(0.0), sim.x.push_back(x);
  const auto& tn = ctl.node_times();
  Eigen::VectorXd k[7], xs(nx), x5(nx), x4(nx);
  for (auto& v : k) v.resize(nx);
  int steps = 0;
  for (int iv = 0; iv < ctl.intervals(); ++iv) {
    const double ta = tn[static_cast<std::size_t>(iv)], tb = tn[static_cast<std::size_t>(iv) + 1];
    const Eigen::VectorXd ua = ctl.start_controls().col(iv), ub = ctl.end_controls().col(iv);
    auto rhs = [&](double t, const Eigen::VectorXd& xx, Eigen::VectorXd& out) {
      const double s = tb > ta ? (t - ta) / (tb - ta) : 0.0;
      const Eigen::VectorXd u = (1 - s) * ua + s * ub;
      model.f(xx.data(), u.data(), out.data());
    };
    double t = ta, h = std::min(tb - ta, 1.0);
    while (t < tb) {
      if (++steps > o.max_steps) return sim;
      h = std::min(h, tb - t);
      rhs(t, x, k[0]);
      for (int s = 1; s < 7; ++s) {
        xs = x;
        for (int j = 0; j < s; ++j) xs += h * a[s][j] * k[j];
        rhs(t + c[s] * h, xs, k[s]);
      }
      x5 = x, x4 = x;
      for (int s = 0; s < 7; ++s) x5 += h * b5[s] * k[s], x4 += h * b4[s] * k[s];
      double err = 0;
      for (int i = 0; i < nx; ++i) {
        const double sc = o.atol + o.rtol * std::max(std::abs(x[i]), std::abs(x5[i]));
        err = std::max(err, std::abs(x5[i] - x4[i]) / sc);
      }
      if (err <= 1.0) {
        t = (tb - t - h <= 1e-14 * std::max(1.0, tb)) ? tb : t + h;
        x = x5;
        sim.t.push_back(t), sim.x.push_back(x);
      }
      const double fac = err == 0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
      h *= fac;
    }
  }
  sim.completed = true;
  return sim;
}

}  // namespace lunarsite
