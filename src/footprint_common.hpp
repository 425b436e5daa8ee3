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

/// The start of a check between the solves `a` and `b` at `share` of the way from a to b
/// (FootprintOptions::warp_below): the one of the two with multipliers (a 3-D solve; the planar
/// solves lifted onto the axis have none) and the smaller mesh, moved in time (warp_time) so
/// that its main engine's first burn and longest coast (burn_shape, control 0 between td_min and
/// td_max) fall where a's and b's interpolate to, linearly in the bearing, in seconds; its
/// history is the source's (whose smoothing the check keeps: warped_check_options). nullopt when
/// neither has multipliers, either has no such burn, a's and b's knots differ by more than
/// `knots` of the longer horizon (FootprintOptions::warp_knots), or the knots do not increase.
std::optional<ReachResult> warped_start(const VehicleParams& p, const ReachResult& a, const ReachResult& b,
                                        double share, double knots = 0.1);

/// The reach options of the footprint's bearing solves: `o.reach` with control switches settled
/// and resolved to the footprint's tolerance (FootprintOptions::bearing_switch_settle and
/// bearing_switch_resolution). The time limit, threads and callbacks are the caller's.
ReachOptions bearing_options(const FootprintOptions& o);

/// The options of a check solved from `start` (warped_start): smoothed from its first solve when
/// the source's last solve was smoothed, never otherwise (the warm first solve's iterations say
/// nothing about how hard the problem is, which is what MeshOptions::smoothing_trigger reads).
ReachOptions warped_check_options(ReachOptions o, const ReachResult& start);

}  // namespace lunarsite::detail
