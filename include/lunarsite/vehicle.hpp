#pragma once
/// @file vehicle.hpp
/// Lander and problem parameters of the maximum-downrange problem (paper Section 2,
/// eq. 1-7, values of Section 4.1, eq. 29-33), SI units, angles in radians.
/// Defaults are the paper's lander with the errata's choices: Isp = 200 s, g = 1.62 m/s^2,
/// mass-flow gravity g0 = g, attitude-thruster fuel counted as |T_att|.
namespace lunarsite {

/// How the attitude thrusters burn fuel in mdot = -(T_D + A) / (Isp g0).
enum class AttitudeFuel {
  kAbsolute,  ///< A = |T_att| (physical; T_att = T+ - T-, A = T+ + T-, T+/- in [0, T_att_max])
  kSigned,    ///< A = T_att, the paper's literal eq. (1), for reproduction only
};

struct VehicleParams {
  double m0 = 400.0;         ///< initial mass, kg
  double m_min = 100.0;      ///< dry mass (fuel limit, eq. 7), kg
  double h0 = 20e3;          ///< initial altitude, m
  double td_min = 0.0;       ///< main thrust lower bound, N
  double td_max = 1000.0;    ///< main thrust upper bound, N
  double tatt_max = 50.0;    ///< attitude thrust bound: T_att in [-tatt_max, tatt_max], N
  double izz = 150.0;        ///< pitch moment of inertia, kg m^2
  double arm = 1.0;          ///< attitude thruster moment arm L_T, m
  double theta_min = 70.0 * 0.017453292519943295;   ///< rad
  double theta_max = 110.0 * 0.017453292519943295;  ///< rad
  double q_max = 10.0 * 0.017453292519943295;       ///< |q| bound, rad/s
  double g = 1.62;           ///< lunar gravity, m/s^2
  double isp = 200.0;        ///< specific impulse, s
  double g0 = 1.62;          ///< gravity in the mass-flow denominator, m/s^2 (paper: = g)
  AttitudeFuel attitude_fuel = AttitudeFuel::kAbsolute;

  /// Throws InvalidParameter naming the first offending field.
  void validate() const;

  /// The paper's reported setting (11.01 km): signed attitude fuel and g = g0 = 1.625.
  static VehicleParams paper_reproduction();
};

}  // namespace lunarsite
