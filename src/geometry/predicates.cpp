#include "geometry/predicates.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>
#include <algorithm>

namespace lunarsite::geom {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P2 = K::Point_2;
P2 cg(Vec2 v) { return P2(v.x, v.y); }

int sign_of(CGAL::Sign s) { return s == CGAL::POSITIVE ? 1 : (s == CGAL::NEGATIVE ? -1 : 0); }
int cmp_of(CGAL::Comparison_result r) { return r == CGAL::LARGER ? 1 : (r == CGAL::SMALLER ? -1 : 0); }

// sign(cross(b - a, p - a)^2 - d2 * |b - a|^2), first in interval arithmetic, then exactly.
template <class NT>
NT line_distance_expr(Vec2 p, Vec2 a, Vec2 b, double d2) {
  const NT ux = NT(b.x) - NT(a.x), uy = NT(b.y) - NT(a.y);
  const NT wx = NT(p.x) - NT(a.x), wy = NT(p.y) - NT(a.y);
  const NT cr = ux * wy - uy * wx;
  return cr * cr - NT(d2) * (ux * ux + uy * uy);
}
}  // namespace

int orientation_exact(Vec2 a, Vec2 b, Vec2 c) { return sign_of(CGAL::orientation(cg(a), cg(b), cg(c))); }

int dot_sign_exact(Vec2 a, Vec2 b, Vec2 c) {
  // CGAL::angle(b, a, c) is the sign of dot(b - a, c - a): ACUTE > 0, RIGHT = 0, OBTUSE < 0.
  const CGAL::Angle an = CGAL::angle(cg(b), cg(a), cg(c));
  return an == CGAL::ACUTE ? 1 : (an == CGAL::RIGHT ? 0 : -1);
}

int compare_sq_dist(Vec2 p, Vec2 q, double d2) {
  {  // filter: |error| of dx^2 + dy^2 - d2 is below 8 eps (dx^2 + dy^2 + |d2|)
    const double dx = p.x - q.x, dy = p.y - q.y, s = dx * dx + dy * dy;
    const double e = s - d2, err = 8 * 2.220446049250313e-16 * (s + std::abs(d2));
    if (err > kFilterUnderflow) {
      if (e > err) return 1;
      if (-e > err) return -1;
    }
  }
  return cmp_of(CGAL::compare_squared_distance(cg(p), cg(q), d2));
}

int compare_sq_dist_segment(Vec2 p, Vec2 a, Vec2 b, double d2) {
  if (a == b) return compare_sq_dist(p, a, d2);
  if (dot_sign(a, b, p) <= 0) return compare_sq_dist(p, a, d2);  // closest point is a
  if (dot_sign(b, a, p) <= 0) return compare_sq_dist(p, b, d2);  // closest point is b
  // Closest point is interior: compare cross^2 / |b-a|^2 with d2.
  {  // double filter with a generous forward error bound
    constexpr double eps = 2.220446049250313e-16;
    const double ux = b.x - a.x, uy = b.y - a.y, wx = p.x - a.x, wy = p.y - a.y;
    const double S = std::abs(ux * wy) + std::abs(uy * wx), cr = ux * wy - uy * wx;
    const double L2 = ux * ux + uy * uy, E = 8 * eps * S;
    const double e = cr * cr - d2 * L2;
    const double err = 2 * std::abs(cr) * E + E * E + 8 * eps * (cr * cr + std::abs(d2) * L2);
    if (err > kFilterUnderflow) {
      if (e > err) return 1;
      if (-e > err) return -1;
    }
  }
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const CGAL::Interval_nt<false> e = line_distance_expr<CGAL::Interval_nt<false>>(p, a, b, d2);
    if (e.inf() > 0) return 1;
    if (e.sup() < 0) return -1;
  }
  const CGAL::Exact_rational e = line_distance_expr<CGAL::Exact_rational>(p, a, b, d2);
  return CGAL::sign(e) == CGAL::POSITIVE ? 1 : (CGAL::sign(e) == CGAL::NEGATIVE ? -1 : 0);
}

int polygon_side(const std::vector<Vec2>& poly, Vec2 p) {
  // Winding number with exact orientation tests (Sunday's algorithm); y comparisons are exact.
  int wn = 0;
  for (std::size_t i = 0, n = poly.size(); i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    const bool in_x = std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x);
    const bool in_y = std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
    const int o = (in_y || (a.y <= p.y) != (b.y <= p.y)) ? orientation(a, b, p) : 2;
    if (o == 0 && in_x && in_y) return 0;  // on this side
    if (a.y <= p.y) {
      if (b.y > p.y && o > 0) ++wn;
    } else if (b.y <= p.y && o < 0) {
      --wn;
    }
  }
  return wn != 0 ? 1 : -1;
}

bool segments_intersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  return CGAL::do_intersect(K::Segment_2(cg(a), cg(b)), K::Segment_2(cg(c), cg(d)));
}

double signed_area2(const std::vector<Vec2>& poly) {
  double s = 0.0;
  for (std::size_t i = 0, n = poly.size(); i < n; ++i) s += cross(poly[i], poly[(i + 1) % n]);
  return s;
}

}  // namespace lunarsite::geom
