#pragma once
/// @file units.hpp
/// The library's constants and unit conversions, defined once. Maps are in km, the
/// vehicle and its trajectory in SI units (m, s, kg, N) and radians; files and reports
/// show angles in degrees.
#include <cmath>

namespace lunarsite::units {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kTwoPi = 2.0 * kPi;
/// One degree in radians.
inline constexpr double kDeg = kPi / 180.0;
inline constexpr double kMetresPerKm = 1000.0;

inline constexpr double deg_to_rad(double deg) { return deg * kDeg; }
inline constexpr double rad_to_deg(double rad) { return rad / kDeg; }
/// A bearing from any angle in radians, in degrees in [0, 360): how reports and files give
/// bearings (counter-clockwise from +x, east).
inline double bearing_deg(double rad) {
  double d = std::fmod(rad_to_deg(rad), 360.0);
  if (d < 0) d += 360.0;
  return d >= 360.0 ? 0.0 : d;  // -1e-18 + 360 rounds to 360
}
inline constexpr double m_to_km(double m) { return m / kMetresPerKm; }
inline constexpr double km_to_m(double km) { return km * kMetresPerKm; }

}  // namespace lunarsite::units
