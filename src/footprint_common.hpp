#pragma once
// Internal pieces of the footprint (footprint.cpp) that its tests reach.
#include <map>
#include <optional>

#include "lunarsite/contour.hpp"
#include "lunarsite/footprint.hpp"

namespace lunarsite::detail {

/// The footprint's contour through its half-plane's solves (r and slope dr/dphi, m and m/rad, by
/// offset from the velocity's bearing psi, offsets in [0, pi] with 0 and pi among them), mirrored
/// about psi and taken about `base`: the ellipse through ahead, across and behind, or a circle
/// (docs/moving-lander.md): Hermite when `how` asks for it and every slope is finite, else the
/// spline; `used` says which. None when that curve reaches r <= 0 between the bearings (each r
/// must be > 0): a footprint far thinner across its centre than along it can do that until
/// bearings are solved closer together.
std::optional<Contour> footprint_contour(Vec2 center, double psi, const std::map<double, double>& r_by_offset,
                                         const std::map<double, double>& slope_by_offset, FootprintInterpolation how,
                                         FootprintInterpolation* used = nullptr,
                                         FootprintBase base = FootprintBase::kEllipse);

}  // namespace lunarsite::detail
