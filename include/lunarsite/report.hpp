#pragma once
/// @file report.hpp
/// Renderings of a plan for people and tools: JSON (schema in docs/output.schema.json),
/// the map figure (SVG, the paper's Fig. 4), the trajectory panels (SVG and CSV, the
/// paper's Fig. 3) and GeoJSON. Each returns the document as a string; writing files is
/// the caller's business.
///
/// Every outcome renders, not only a chosen site: a plan that found no site, or whose
/// reach failed, gives the map and the JSON with the status and its reason. A result that
/// is not a finished plan (a default PlanResult, a cancelled one, a chosen index outside
/// the candidates, a trajectory output without a solved reach) throws InvalidParameter
/// naming the field ("result", "result.decision.best", "reach.trajectory").
#include <string>

#include "lunarsite/plan.hpp"

namespace lunarsite {

struct MapFigureOptions {
  bool show_graph = false;  ///< draw the visibility graph's edges (needs PlannerOptions::export_graph)
};

struct JsonOptions {
  /// Write the timings (every *_seconds field). Without them (null) the same plan gives the same
  /// bytes on any run: site_decider --reproducible, lunarsite.PlanResult.to_json(timings=False).
  bool timings = true;
};
std::string to_json(const Mission& mission, const PlanResult& result, const JsonOptions& options = {});
std::string map_svg(const Mission& mission, const PlanResult& result, const MapFigureOptions& options = {});
/// RFC 7946 GeoJSON in the map's local frame (km): see docs/output.md for loading it in GIS.
std::string to_geojson(const Mission& mission, const PlanResult& result);
/// Columns t, x, h, Vx, Vh, m, theta, q, T_D, T_att (SI, angles in degrees), sampled on
/// the collocation polynomials at every node and midpoint.
std::string trajectory_csv(const ReachResult& reach);
/// A moving lander's divert trajectory (PlanResult::divert) at every node and midpoint: t, the
/// ground track on the map (km), the 11 states of the 3-D model in the bearing's frame (along,
/// cross, h, their velocities, m, alpha, beta and their rates; SI, degrees), and the main and
/// net attitude thrusts.
std::string divert_csv(const Divert& divert);
/// Its panels: along-track and altitude, the cross-track channel, velocities, mass, the attitude
/// angles against the tilt cone, their rates, the main and attitude thrusts, limits dashed.
std::string divert_svg(const Divert& divert, const VehicleParams& vehicle);
/// The trajectory panels, with the vehicle's limits dashed (θ, |q|, thrust, m_min).
std::string trajectory_svg(const ReachResult& reach, const VehicleParams& vehicle);

}  // namespace lunarsite
