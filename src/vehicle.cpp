#include "lunarsite/vehicle.hpp"

#include <cmath>
#include <string>

#include "lunarsite/errors.hpp"

namespace lunarsite {
namespace {
void need(bool ok, const char* field, const std::string& why) {
  if (!ok) throw InvalidParameter(field, why);
}
}  // namespace

void VehicleParams::validate() const {
  for (const VehicleField& f : kVehicleFields) need(std::isfinite(this->*f.member), f.field, "must be a finite number");
  need(m0 > 0, "m0", "must be > 0");
  need(m_min > 0, "m_min", "must be > 0");
  need(m_min < m0, "m_min", "must be < m0 (no fuel otherwise)");
  // The reach's scales, time bounds and first guess follow h0 (reach.cpp); below 1 m they fail
  // (docs/scenario-format.md): 1e-2 m did not converge, 1e-6 m hit the iteration limit, and 1e-12 m
  // "converged" on a reach of 3e-26 m where this lander hops 14 km from 1 m up.
  need(h0 >= 1.0, "h0", "must be at least 1 m (a hovering lander; below 1 m the reach solve is not dependable)");
  need(td_min >= 0, "td_min", "must be >= 0");
  need(td_max > 0, "td_max", "maximum thrust must be > 0");
  need(td_max > td_min, "td_max", "must exceed td_min");
  need(tatt_max > 0, "tatt_max", "must be > 0");
  need(izz > 0, "izz", "must be > 0");
  need(arm > 0, "arm", "must be > 0");
  const double half_pi = units::kPi / 2;
  need(theta_min < half_pi, "theta_min", "must be below 90 deg: the lander starts and lands upright");
  need(theta_max > half_pi, "theta_max", "must be above 90 deg: the lander starts and lands upright");
  need(theta_min > 0, "theta_min", "must be > 0 deg");
  need(theta_max < 2 * half_pi, "theta_max", "must be < 180 deg");
  need(q_max > 0, "q_max", "must be > 0");
  need(g > 0, "g", "must be > 0");
  need(isp > 0, "isp", "must be > 0");
  need(g0 > 0, "g0", "must be > 0");
}

VehicleParams VehicleParams::paper_reproduction() {
  VehicleParams p;
  p.attitude_fuel = AttitudeFuel::kSigned;
  p.g = 1.625;
  p.g0 = 1.625;
  return p;
}

}  // namespace lunarsite
