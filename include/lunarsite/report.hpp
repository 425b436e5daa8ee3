#pragma once
/// @file report.hpp
/// Renderings of a decision for people and tools: JSON (schema in docs/output.schema.json),
/// the map figure (SVG, the paper's Fig. 4), the trajectory panels (SVG and CSV, the
/// paper's Fig. 3) and GeoJSON. Each returns the document as a string; writing files is
/// the caller's business.
#include <string>

#include "lunarsite/decision.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/scenario.hpp"

namespace lunarsite {

struct DecisionReport {
  const Scenario* scenario = nullptr;
  double radius = 0.0;            ///< km, used for the candidates
  std::string radius_source;      ///< "scenario", "override" or "solved"
  const SiteDecision* decision = nullptr;
  const ReachResult* reach = nullptr;  ///< when the trajectory was solved
};

std::string to_json(const DecisionReport& r);
std::string map_svg(const DecisionReport& r, bool show_graph);
std::string to_geojson(const DecisionReport& r);
/// Columns t, x, h, Vx, Vh, m, theta, q, T_D, T_att (SI, angles in degrees), sampled on
/// the collocation polynomials at every node and midpoint.
std::string trajectory_csv(const ReachResult& reach);
std::string trajectory_svg(const ReachResult& reach);

}  // namespace lunarsite
