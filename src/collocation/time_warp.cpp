#include "lunarsite/collocation/time_warp.hpp"

#include <cmath>
#include <cstddef>

#include "lunarsite/errors.hpp"

namespace lunarsite {

std::optional<BurnShape> burn_shape(const CollocatedTrajectory& traj, int control, double lo, double hi, int samples) {
  if (traj.empty()) throw InvalidParameter("traj", "carries no trajectory");
  if (control < 0 || control >= traj.start_controls().rows()) throw InvalidParameter("control", "no such control");
  if (!(hi > lo)) throw InvalidParameter("hi", "must exceed lo");
  if (samples < 2) throw InvalidParameter("samples", "must be >= 2");
  const double mid = 0.5 * (lo + hi);
  std::vector<char> on(static_cast<std::size_t>(samples) + 1);
  for (int j = 0; j <= samples; ++j)
    on[static_cast<std::size_t>(j)] = traj.control(traj.final_time() * j / samples)[control] >= mid;
  // The longest run of samples off that starts after a sample on.
  int best_a = -1, best_b = -1;
  bool burned = false;
  for (int j = 0; j <= samples;) {
    if (on[static_cast<std::size_t>(j)]) {
      burned = true, ++j;
      continue;
    }
    int k = j;
    while (k <= samples && !on[static_cast<std::size_t>(k)]) ++k;
    if (burned && k - j > best_b - best_a) best_a = j, best_b = k;
    j = k;
  }
  if (best_a < 0) return std::nullopt;
  int first = 0;
  while (!on[static_cast<std::size_t>(first)]) ++first;
  const double n = samples;
  return BurnShape{first / n, best_a / n, best_b > samples ? 1.0 : best_b / n};
}

WarpedStart warp_time(const DynamicsModel& model, const CollocatedTrajectory& traj, const CollocationDuals& duals,
                      const std::vector<double>& from, const std::vector<double>& to, double tf) {
  if (traj.empty()) throw InvalidParameter("traj", "carries no trajectory");
  if (!(tf > 0) || !std::isfinite(tf)) throw InvalidParameter("tf", "must be positive and finite");
  if (from.size() != to.size() || from.size() < 2) throw InvalidParameter("to", "needs as many knots as from, at least 2");
  for (const std::vector<double>* k : {&from, &to}) {
    if (k->front() != 0.0 || k->back() != 1.0) throw InvalidParameter("knots", "must run from 0 to 1");
    for (std::size_t i = 1; i < k->size(); ++i)
      if (!((*k)[i] > (*k)[i - 1])) throw InvalidParameter("knots", "must increase");
  }
  const double tf0 = traj.final_time();
  auto warp = [&](double t) {
    const double tau = t / tf0;
    std::size_t i = 1;
    while (i + 1 < from.size() && tau > from[i]) ++i;
    const double w = to[i - 1] + (to[i] - to[i - 1]) * (tau - from[i - 1]) / (from[i] - from[i - 1]);
    return w * tf;
  };
  std::vector<double> t;
  for (double x : traj.node_times()) t.push_back(warp(x));
  t.front() = 0.0, t.back() = tf;
  WarpedStart out;
  out.trajectory = CollocatedTrajectory(model, t, traj.node_states(), traj.start_controls(), traj.end_controls(),
                                        traj.midpoint_states());
  out.duals = duals;
  if (!duals.empty()) {
    if (duals.t.size() != t.size()) throw InvalidParameter("duals", "do not fit the trajectory's mesh");
    out.duals.t = t;
  }
  return out;
}

}  // namespace lunarsite
