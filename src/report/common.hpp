#pragma once
// Helpers shared by the report writers.
#include <cstdio>
#include <string>

namespace lunarsite::report {
constexpr double kDeg = 0.017453292519943295;
constexpr double kPi = 3.14159265358979323846;

inline std::string fmt(double v, int prec = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
inline std::string fmtg(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
/// A "nice" tick step (1, 2 or 5 times a power of ten) for about `n` ticks over `span`.
double nice_step(double span, int n);
}  // namespace lunarsite::report
