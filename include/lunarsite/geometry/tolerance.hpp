#pragma once
/// @file geometry/tolerance.hpp
/// The one tolerance policy of the geometry, in one place.
///
/// Decisions about *input* data (orientation of three input points, whether an
/// input vertex is inside a polygon or a circle, whether two input sides cross)
/// are made with CGAL's exact predicates (Epick) and need no tolerance.
///
/// Tangent points, circle intersections and arc midpoints are *constructed* in
/// floating point, so they sit up to a few ulps off the boundary they lie on.
/// Every decision that involves a constructed point is still taken by an exact
/// predicate, but against a boundary moved by `abs` km:
///  - "strictly inside" an obstacle means inside by more than `abs`
///    (a constructed point within `abs` of a boundary is *on* it: free);
///  - a segment is blocked by a circle when it passes closer than r - abs to the
///    centre, and by a polygon when it crosses a side more than abs from its own ends or
///    a piece of it lies inside by more than abs (a polygon thinner than abs holds no
///    point but is still a wall);
///  - so a circle whose radius, grown by the clearance, is at most abs blocks nothing and
///    holds nothing: the decision names it (SiteDecision::unresolved_obstacles) and
///    plan() warns;
///  - two circles whose gap is at most `abs` touch (their inner tangent exists);
///  - a candidate within `abs` of a boundary is on it (infeasible).
/// `abs` is relative to the map's extent: 1e-9 of the largest coordinate
/// magnitude, never below 1e-12 km. At the paper's 100 km map that is 0.1 mm.
///
/// Coordinates are first recentred on the lander's ground point (decide_site and
/// shortest_path do it), so the extent is the map's size, not its offset: the answer does
/// not depend on where the map's origin is. Input coordinates beyond kMaxCoordinateKm = 1e9 km
/// are refused (InvalidParameter or InvalidObstacle): a double's spacing there is 0.12 mm,
/// the tolerance of a 100 km map, so the input itself would carry more rounding than the
/// geometry resolves. (The Moon's circumference is 10,917 km.)
///
/// Two path lengths within kTieRelative of each other (relative to the larger) are a tie;
/// ties go to the lowest candidate index.
#include <algorithm>
#include <cmath>

namespace lunarsite {

struct Tolerance {
  double abs = 1e-9;  ///< km

  static constexpr double kMaxCoordinateKm = 1e9;
  static constexpr double kTieRelative = 1e-12;
  /// True when a is shorter than b by more than the tie tolerance.
  static bool shorter(double a, double b) {
    if (!std::isfinite(b)) return a < b;
    return a < b - kTieRelative * std::max(a, b);
  }

  /// The policy's tolerance for a map whose coordinates reach `extent` km.
  static Tolerance for_extent(double extent) {
    return Tolerance{std::max(1e-9 * extent, 1e-12)};
  }
};

}  // namespace lunarsite
