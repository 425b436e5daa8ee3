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
///    centre, and by a polygon when a piece of it lies inside by more than abs;
///  - two circles whose gap is at most `abs` touch (their inner tangent exists);
///  - a candidate within `abs` of a boundary is on it (infeasible).
/// `abs` is relative to the map's extent: 1e-9 of the largest coordinate
/// magnitude, never below 1e-12 km. At the paper's 100 km map that is 0.1 mm.
#include <algorithm>

namespace lunarsite {

struct Tolerance {
  double abs = 1e-9;  ///< km

  /// The policy's tolerance for a map whose coordinates reach `extent` km.
  static Tolerance for_extent(double extent) {
    return Tolerance{std::max(1e-9 * extent, 1e-12)};
  }
};

}  // namespace lunarsite
