#pragma once
/// @file lunarsite.hpp
/// Umbrella header of the lunarsite library (target lunarsite::lunarsite, docs/library.md):
/// plan() and its Mission and PlanResult, the scenario reader, the reports, the reach and the
/// moving lander's footprint, the geometry, the dispersion campaigns. The solver's internals
/// (collocation/, nlp/, kkt/) have headers of their own; the lunar terrain is a separate
/// component (lunarsite::terrain, lunarsite/terrain.hpp).
#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/contour.hpp"
#include "lunarsite/decision.hpp"
#include "lunarsite/dispersion.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/footprint.hpp"
#include "lunarsite/geometry/tolerance.hpp"
#include "lunarsite/geometry/types.hpp"
#include "lunarsite/graph/dijkstra.hpp"
#include "lunarsite/map_frame.hpp"
#include "lunarsite/path.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/report.hpp"
#include "lunarsite/scenario.hpp"
#include "lunarsite/simulate.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/vehicle.hpp"
#include "lunarsite/version.hpp"
#include "lunarsite/vertical_descent.hpp"

namespace lunarsite {
/// The library's version string, "MAJOR.MINOR.PATCH".
const char* version() noexcept;
}  // namespace lunarsite
