#pragma once
// Helpers shared by the report writers.
#include <cstdio>
#include <string>

#include "lunarsite/plan.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite::report {
using units::kDeg;
using units::kPi;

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
/// fmtg that always reads back as a real number: "30" becomes "30.0". A GeoJSON reader
/// (OGR, QGIS) types a field from its values, so a measure that happens to be whole would
/// otherwise make the field Integer in one run and Real in the next.
inline std::string fmtreal(double v) {
  std::string s = fmtg(v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";  // not 1.5, 1e+20, inf, nan
  return s;
}
/// A "nice" tick step (1, 2 or 5 times a power of ten) for about `n` ticks over `span`.
double nice_step(double span, int n);

/// A plan result checked for rendering: the decision (null when the plan ended before the
/// candidates) and the chosen candidate (null without one). Throws InvalidParameter when
/// the result is not a finished plan.
struct View {
  const Scenario& scenario;
  const PlanResult& result;
  const SiteDecision* decision = nullptr;
  const Candidate* chosen = nullptr;
};
View checked(const Mission& mission, const PlanResult& result);
/// Throws InvalidParameter("reach.trajectory") for a result without a trajectory.
void require_trajectory(const ReachResult& reach);
/// Escapes &, <, >, " for XML text and attributes.
std::string xml_escape(const std::string& s);
/// Escapes a string for a JSON string literal (quotes and backslashes).
std::string json_escape(const std::string& s);
}  // namespace lunarsite::report
