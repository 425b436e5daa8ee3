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
///    cubic spline through them (a moving lander's footprint, footprint.hpp), optionally about
///    a base ellipse: the spline then interpolates r minus the ellipse's r and adds it back;
///  - a Hermite contour, r and its slope dr/dphi sampled at n increasing bearings and
///    interpolated by the piecewise cubic through both (C1), about a base ellipse likewise.
#include <vector>

#include "lunarsite/geometry/types.hpp"

namespace lunarsite {

/// An ellipse about a point inside it, as r(phi) from that point: semi-axes `along` (on the
/// bearing `axis`) and `across`, its own centre `offset` km from the point along `axis`.
/// A moving lander's footprint is close to one: its reach at rest, carried along by its
/// velocity (docs/moving-lander.md).
struct Ellipse {
  double axis = 0.0;    ///< bearing of the `along` semi-axis, rad
  double offset = 0.0;  ///< km, |offset| < along
  double along = 1.0;   ///< km
  double across = 1.0;  ///< km
  /// Throws InvalidParameter ("contour.ellipse") unless finite, the semi-axes > 0 and the
  /// point inside (|offset| < along).
  void validate() const;
  /// The distance from the point to the ellipse along the bearing, km (> 0).
  double radius_at(double bearing_rad) const;
  /// Its derivative with respect to the bearing, km/rad.
  double slope_at(double bearing_rad) const;
};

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
  /// The same about a base ellipse (validated): the spline interpolates r - base.radius_at
  /// through the samples, and r(phi) = base.radius_at(phi) + that spline. On samples of the
  /// ellipse itself it is the ellipse.
  static Contour spline(Vec2 center, std::vector<double> bearings_rad, std::vector<double> radii_km,
                        const Ellipse& base);
  /// Piecewise cubic Hermite interpolation about a base ellipse (validated): on each interval
  /// between samples (cyclically) the cubic through r - base.radius_at and its slope
  /// slopes[i] - base.slope_at at both ends; r(phi) = base.radius_at(phi) + that cubic. It
  /// is C1, exact at the samples in value and slope, and on samples of the ellipse it is the
  /// ellipse. `slopes_km_per_rad` is dr/dphi at each bearing. Throws InvalidParameter as
  /// spline() does, and unless there is one finite slope per sample.
  static Contour hermite(Vec2 center, std::vector<double> bearings_rad, std::vector<double> radii_km,
                         const std::vector<double>& slopes_km_per_rad, const Ellipse& base);
  /// The same with the base as a factor: the cubic through q = r / base.radius_at and its slope
  /// (dr/dphi base - r dbase/dphi) / base^2 at both ends; r(phi) = base.radius_at(phi) * that
  /// cubic. C1, exact at the samples in value and slope, the ellipse on its own samples. Throws
  /// as hermite() does.
  static Contour hermite_ratio(Vec2 center, std::vector<double> bearings_rad, std::vector<double> radii_km,
                               const std::vector<double>& slopes_km_per_rad, const Ellipse& base);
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
  /// The samples: one value for a circle, n for a polar, spline or Hermite contour.
  const std::vector<double>& samples() const { return radii_; }
  /// The sample bearings of a spline or Hermite contour (empty for the other forms).
  const std::vector<double>& sample_bearings() const { return bearings_; }
  /// True for a contour made by circle() or polar() (finite, positive radii).
  bool valid() const;

 private:
  static Contour hermite_about(Vec2 center, std::vector<double> bearings_rad, std::vector<double> radii_km,
                               const std::vector<double>& slopes_km_per_rad, const Ellipse& base, bool factor);
  Vec2 center_;
  std::vector<double> radii_{0.0};
  // spline: bearings, the interpolated values there (r, or r - base) and their second derivatives;
  // Hermite: the same bearings and values, and their slopes (dr/dphi - base's) instead
  std::vector<double> bearings_, knots_, second_, slopes_;
  bool has_base_ = false;
  bool base_factor_ = false;  // hermite_ratio: the values are r / base, and r = base * the cubic
  Ellipse base_;
};

}  // namespace lunarsite
