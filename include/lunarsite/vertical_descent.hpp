#pragma once
/// @file vertical_descent.hpp
/// The planar lander's vertical descent (docs/vertical-descent.md): upright, no attitude thrust,
/// the main engine at its least thrust td_min until a switch time and at td_max from then to
/// touchdown, the switch chosen so that the descent stops exactly at the ground. That is the
/// fuel-optimal soft landing of the one-dimensional problem (Meditch 1964), in closed form: each
/// phase is the rocket equation under constant gravity.
///
/// It is a trajectory of the planar reach problem whenever the start is upright and still
/// horizontally (theta0 = 90 deg, q0 = 0, no horizontal velocity) and 90 deg lies within
/// [theta_min, theta_max]: then, when it lands with m >= m_min, a soft landing exists. The reach
/// uses that to check Ipopt's verdict that the landing is infeasible (reach.hpp). The converse
/// does not hold exactly: a trajectory that burns attitude fuel early is lighter later, so a
/// vertical descent that falls short says only that no vertical descent lands.
#include <string>

#include "lunarsite/vehicle.hpp"

namespace lunarsite {

struct VerticalDescent {
  /// Full thrust from the best moment stops the fall at the ground: the switch time, touchdown
  /// time and fuel below are that descent's (computed with no fuel limit, so that a descent the
  /// fuel cannot pay for still says by how much). False when even full thrust from the start,
  /// with all the mass the vehicle has, does not stop the fall before the ground, or when the
  /// least thrust does not let the lander descend.
  bool stops = false;
  /// It stops and its mass at touchdown is at least m_min: a soft landing.
  bool lands = false;
  double switch_time = 0.0;     ///< s from the start, when full thrust starts
  double touchdown_time = 0.0;  ///< s from the start
  double fuel_used = 0.0;       ///< kg, m0 minus the mass at touchdown
  double fuel_margin = 0.0;     ///< kg, the mass at touchdown minus m_min (negative: short by that much)
  std::string reason;           ///< why it does not stop, when it does not
};

/// The vertical descent of `vehicle` from its h0 and m0 with vertical velocity `v_up` (m/s, up
/// positive). Throws InvalidParameter for an invalid vehicle or a non-finite v_up.
VerticalDescent vertical_descent(const VehicleParams& vehicle, double v_up);

}  // namespace lunarsite
