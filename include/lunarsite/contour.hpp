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
///    in phi, periodically (a moving lander's footprint).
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

  Vec2 center() const { return center_; }
  bool is_circle() const { return radii_.size() == 1; }
  /// r(phi), km.
  double radius_at(double bearing_rad) const;
  /// center + r(phi) (cos phi, sin phi).
  Vec2 point_at(double bearing_rad) const;
  double min_radius() const;
  double max_radius() const;
  /// The samples: one value for a circle, n for a polar contour.
  const std::vector<double>& samples() const { return radii_; }
  /// True for a contour made by circle() or polar() (finite, positive radii).
  bool valid() const;

 private:
  Vec2 center_;
  std::vector<double> radii_{0.0};
};

}  // namespace lunarsite
