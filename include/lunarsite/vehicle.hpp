#pragma once
/// @file vehicle.hpp
/// Lander and problem parameters of the maximum-downrange problem (paper Section 2,
/// eq. 1-7, values of Section 4.1, eq. 29-33), SI units, angles in radians.
/// Defaults are the paper's lander with the errata's choices: Isp = 200 s, g = 1.62 m/s^2,
/// mass-flow gravity g0 = g, attitude-thruster fuel counted as |T_att|.
#include <array>

#include "lunarsite/units.hpp"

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
  double theta_min = 70.0 * units::kDeg;   ///< rad
  double theta_max = 110.0 * units::kDeg;  ///< rad
  double q_max = 10.0 * units::kDeg;       ///< |q| bound, rad/s
  double g = 1.62;           ///< lunar gravity, m/s^2
  double isp = 200.0;        ///< specific impulse, s
  double g0 = 1.62;          ///< gravity in the mass-flow denominator, m/s^2 (paper: = g)
  AttitudeFuel attitude_fuel = AttitudeFuel::kAbsolute;

  /// Throws InvalidParameter naming the first offending field.
  void validate() const;

  /// The paper's reported setting (11.01 km): signed attitude fuel and g = g0 = 1.625.
  static VehicleParams paper_reproduction();
};

/// One numeric field of VehicleParams as the scenario file, the JSON report and the docs
/// show it: the one list that the parser, the validation, the report and the docs' check use.
struct VehicleField {
  const char* key;                 ///< scenario key, e.g. "theta_min_deg"
  const char* field;               ///< VehicleParams member, as InvalidParameter::field() names it
  double VehicleParams::*member;
  double to_si;                    ///< file unit to the member's unit (SI, radians)
  const char* unit;                ///< the file's unit
  const char* meaning;
};
inline constexpr std::array<VehicleField, 14> kVehicleFields{{
    {"m0", "m0", &VehicleParams::m0, 1.0, "kg", "initial mass"},
    {"m_min", "m_min", &VehicleParams::m_min, 1.0, "kg", "dry mass: the fuel limit m >= m_min"},
    {"h0", "h0", &VehicleParams::h0, 1.0, "m", "initial altitude"},
    {"td_min", "td_min", &VehicleParams::td_min, 1.0, "N", "main thrust lower bound"},
    {"td_max", "td_max", &VehicleParams::td_max, 1.0, "N", "main thrust upper bound"},
    {"tatt_max", "tatt_max", &VehicleParams::tatt_max, 1.0, "N", "attitude thrust bound, T_att in [-tatt_max, tatt_max]"},
    {"izz", "izz", &VehicleParams::izz, 1.0, "kg m^2", "pitch moment of inertia"},
    {"arm", "arm", &VehicleParams::arm, 1.0, "m", "attitude thruster moment arm"},
    {"theta_min_deg", "theta_min", &VehicleParams::theta_min, units::kDeg, "deg", "pitch lower bound (below 90)"},
    {"theta_max_deg", "theta_max", &VehicleParams::theta_max, units::kDeg, "deg", "pitch upper bound (above 90)"},
    {"q_max_deg_s", "q_max", &VehicleParams::q_max, units::kDeg, "deg/s", "pitch-rate bound |q| <= q_max"},
    {"g", "g", &VehicleParams::g, 1.0, "m/s^2", "lunar gravity"},
    {"isp", "isp", &VehicleParams::isp, 1.0, "s", "specific impulse"},
    {"g0", "g0", &VehicleParams::g0, 1.0, "m/s^2", "gravity in the mass flow; defaults to g"},
}};

}  // namespace lunarsite
