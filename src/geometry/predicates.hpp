#pragma once
// Exact geometric predicates on double coordinates (CGAL Epick and a filtered
// exact fallback). Internal to the library: the public headers stay CGAL-free.
#include <cmath>
#include <vector>

#include "lunarsite/geometry/types.hpp"

namespace lunarsite::geom {

int orientation_exact(Vec2 a, Vec2 b, Vec2 c);
int dot_sign_exact(Vec2 a, Vec2 b, Vec2 c);

// Static floating-point filter (Shewchuk's orient2d bound, ccwerrboundA): when the
// double result clears the bound its sign is exact; otherwise CGAL decides.
constexpr double kFilterA = 3.3306690738754716e-16;
constexpr double kFilterUnderflow = 1e-280;

/// Sign of the orientation of (a, b, c): +1 left turn, -1 right turn, 0 collinear. Exact.
inline int orientation(Vec2 a, Vec2 b, Vec2 c) {
  const double l = (b.x - a.x) * (c.y - a.y), r = (b.y - a.y) * (c.x - a.x);
  const double det = l - r, err = kFilterA * (std::abs(l) + std::abs(r));
  if (err > kFilterUnderflow || det == 0.0) {
    if (det > err) return 1;
    if (-det > err) return -1;
  }
  return orientation_exact(a, b, c);
}

/// Sign of dot(b - a, c - a). Exact.
inline int dot_sign(Vec2 a, Vec2 b, Vec2 c) {
  const double l = (b.x - a.x) * (c.x - a.x), r = (b.y - a.y) * (c.y - a.y);
  const double d = l + r, err = kFilterA * (std::abs(l) + std::abs(r));
  if (err > kFilterUnderflow) {
    if (d > err) return 1;
    if (-d > err) return -1;
  }
  return dot_sign_exact(a, b, c);
}

/// Compares |p - q|^2 with d2: -1 smaller, 0 equal, +1 larger. Exact for the given doubles.
int compare_sq_dist(Vec2 p, Vec2 q, double d2);

/// Compares the squared distance from p to the closed segment [a, b] with d2. Exact.
int compare_sq_dist_segment(Vec2 p, Vec2 a, Vec2 b, double d2);

/// Where p lies relative to a simple polygon: +1 inside, 0 on the boundary, -1 outside. Exact.
int polygon_side(const std::vector<Vec2>& poly, Vec2 p);

/// True when closed segments [a, b] and [c, d] share a point. Exact.
bool segments_intersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

/// Twice the signed area (positive for counter-clockwise). Floating point.
double signed_area2(const std::vector<Vec2>& poly);

}  // namespace lunarsite::geom
