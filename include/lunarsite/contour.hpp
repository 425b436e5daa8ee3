#pragma once
/// @file contour.hpp
/// The reachable boundary as a type: the closed curve on which candidate sites are placed
/// and along which the refined site is searched (docs/library.md).
///
/// A contour is star-shaped about its centre (the surface point below the lander): one
/// point per bearing. Bearings are angles in radians, counter-clockwise from the map's +x
/// axis, as in every report. Two forms:
///  - a circle, r(phi) = R (the paper's reachable circle, a lander at rest);
///  - a polar contour, r sampled at n equal bearings 2 pi i / n and interpolated linearly
///    in phi, periodically;
///  - a spline contour, r sampled at n increasing bearings and interpolated by the periodic
///    cubic spline through them (a moving lander's footprint, footprint.hpp).
#include <vector>

#include "lunarsite/geometry/types.hpp"

namespace lunarsite {

class Contour {
 public:
  /// A default contour is a circle of radius 0 about the origin; decide_site refuses it.
  Contour() = default;
  /// Throws InvalidParameter ("contour.center", "contour.radius") unless finite and radius > 0.
  static Contour circle(Vec2 center, double radius_km);
  /// Throws InvalidParameter unless there are >= 3 samples, each finite and > 0.
  static Contour polar(Vec2 center, std::vector<double> radii_km);
  /// Periodic cubic spline of r(phi) through (bearings[i], radii[i]): bearings strictly
  /// increasing within [0, 2 pi), at least 3. Throws InvalidParameter unless every sample is
  /// finite and > 0 and the spline stays > 0 between them.
  static Contour spline(Vec2 center, std::vector<double> bearings_rad, std::vector<double> radii_km);
  /// The same contour about another centre.
  Contour with_center(Vec2 center) const;

  Vec2 center() const { return center_; }
  bool is_circle() const { return radii_.size() == 1; }
  /// r(phi), km.
  double radius_at(double bearing_rad) const;
  /// center + r(phi) (cos phi, sin phi).
  Vec2 point_at(double bearing_rad) const;
  /// Extremes of r: over the samples, and for a spline also over 32 points per interval.
  double min_radius() const;
  double max_radius() const;
  /// The samples: one value for a circle, n for a polar or spline contour.
  const std::vector<double>& samples() const { return radii_; }
  /// The sample bearings of a spline contour (empty for the other forms).
  const std::vector<double>& sample_bearings() const { return bearings_; }
  /// True for a contour made by circle() or polar() (finite, positive radii).
  bool valid() const;

 private:
  Vec2 center_;
  std::vector<double> radii_{0.0};
  std::vector<double> bearings_, second_;  // spline: knots and r'' at them
};

}  // namespace lunarsite
