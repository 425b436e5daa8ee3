#include "lunarsite/vertical_descent.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "lunarsite/errors.hpp"

namespace lunarsite {
namespace {

struct State {
  double h, v, m;
};

// Constant thrust T for tau seconds from s, upright, under gravity g, with exhaust speed c: the
// rocket equation, m = m_s - k tau (k = T / c),
//   v = v_s - g tau + c ln(m_s / m),
//   h = h_s + v_s tau - g tau^2 / 2 + c (tau + (m / k) ln(m / m_s)).
// tau must keep m > 0.
State burn(const State& s, double T, double tau, double g, double c) {
  const double d = -g * tau;
  if (T <= 0) return {s.h + s.v * tau + 0.5 * d * tau, s.v + d, s.m};
  const double k = T / c, m = s.m - k * tau;
  const double lr = std::log1p(-k * tau / s.m);  // ln(m / m_s)
  return {s.h + s.v * tau + 0.5 * d * tau + c * (tau + (m / k) * lr), s.v + d - c * lr, m};
}

// Bisection on a predicate that holds at lo and fails at hi: the last point found where it
// holds and the first where it fails, 1e-13 apart (relative).
template <class Pred>
std::pair<double, double> boundary(double lo, double hi, Pred holds) {
  for (int i = 0; i < 200 && hi - lo > 1e-13 * (1.0 + std::abs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (holds(mid) ? lo : hi) = mid;
  }
  return {lo, hi};
}

}  // namespace

VerticalDescent vertical_descent(const VehicleParams& p, double v_up) {
  p.validate();
  if (!std::isfinite(v_up)) throw InvalidParameter("v_up", "must be finite");
  const double g = p.g, c = p.isp * p.g0;
  const State start{p.h0, v_up, p.m0};
  VerticalDescent out;
  // The coast at td_min: it must come down to the ground, with mass to spare.
  const double coast_mass_life = p.td_min > 0 ? p.m0 * c / p.td_min : INFINITY;
  auto coast = [&](double t) { return burn(start, p.td_min, t, g, c); };
  double t_ground = 0;
  if (p.td_min <= 0) {
    t_ground = (v_up + std::sqrt(v_up * v_up + 2 * g * p.h0)) / g;
  } else {
    const double last = coast_mass_life * (1 - 1e-12);  // the coast that spends every kilogram
    double t = std::min(1.0, last);
    while (t < last && coast(t).h > 0) t = std::min(2 * t, last);
    if (coast(t).h > 0) {
      out.reason = "at its least thrust td_min the lander does not come down before its mass is spent";
      return out;
    }
    t_ground = boundary(0.0, t, [&](double x) { return coast(x).h > 0; }).second;
  }
  // The switch comes once the lander descends (after the apex of an upward start).
  const double t_descend = v_up > 0 ? boundary(0.0, t_ground, [&](double x) { return coast(x).v > 0; }).second : 0.0;
  // Full thrust from the switch until the fall stops: v is convex in the burn time (its
  // derivative T/m - g grows as the mass falls) and starts at or below 0, so {v <= 0} is an
  // interval [0, tau*]. Its end is where the fall stops; h is lowest there.
  struct Stop {
    State at;
    double tau;
    bool stopped;  // false: still falling when every kilogram is spent
  };
  auto stop_after = [&](double ts) {
    const State s = coast(ts);
    const double life = s.m * c / p.td_max * (1 - 1e-12);  // the burn that spends every kilogram
    auto down = [&](double tau) { return burn(s, p.td_max, tau, g, c).v <= 0; };
    if (down(life)) return Stop{burn(s, p.td_max, life, g, c), life, false};
    const double tau = boundary(0.0, life, down).first;
    return Stop{burn(s, p.td_max, tau, g, c), tau, true};
  };
  const Stop earliest = stop_after(t_descend);
  if (!earliest.stopped || earliest.at.h < 0) {
    out.reason = "full thrust from the start does not stop the fall before the ground";
    return out;
  }
  // The later the switch, the lower the stop: the switch that stops at the ground.
  const double ts = boundary(t_descend, t_ground, [&](double x) {
                      const Stop st = stop_after(x);
                      return st.stopped && st.at.h >= 0;
                    }).first;
  const Stop last = stop_after(ts);
  out.stops = true;
  out.switch_time = ts;
  out.touchdown_time = ts + last.tau;
  out.fuel_used = p.m0 - last.at.m;
  out.fuel_margin = last.at.m - p.m_min;
  out.lands = out.fuel_margin >= 0;
  return out;
}

}  // namespace lunarsite
