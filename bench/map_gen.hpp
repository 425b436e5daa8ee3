#pragma once
// Deterministic random maps for the benchmarks: craters and rocks scattered over a square
// whose side grows with the count, so that density stays constant.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "lunarsite/decision.hpp"
#include "lunarsite/units.hpp"

namespace bench {
inline lunarsite::SiteQuery random_query(int n, unsigned seed, bool polygons_only, int max_vertices = 8) {
  using namespace lunarsite;
  using units::kPi;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const double side = 10.0 * std::sqrt(static_cast<double>(n));
  SiteQuery q;
  q.contour = Contour::circle({0.5 * side, 0.5 * side}, 0.2 * side);
  q.target = {0.02 * side, 0.97 * side};
  q.candidates = 120;
  q.options.refine_site = false;
  while (static_cast<int>(q.obstacles.size()) < n) {
    const Vec2 c{side * U(rng), side * U(rng)};
    if (distance(c, q.target) < 5 || std::abs(distance(c, q.contour.center()) - q.contour.radius_at(0)) < 3) continue;
    if (!polygons_only && U(rng) < 0.5) {
      q.obstacles.push_back(Circle{c, 0.5 + 2.0 * U(rng)});
      continue;
    }
    const int k = 3 + static_cast<int>(U(rng) * (max_vertices - 2));
    std::vector<double> a(static_cast<std::size_t>(k));
    for (double& x : a) x = 2 * kPi * U(rng);
    std::sort(a.begin(), a.end());
    Polygon p;
    const double r = 0.5 + 2.0 * U(rng);
    for (double x : a) p.vertices.push_back(c + r * (0.5 + 0.5 * U(rng)) * unit(x));
    try {
      validate_obstacles({p});
    } catch (...) {
      continue;
    }
    if (polygons_only) {  // keep polygons disjoint for the peer (general position)
      bool clash = false;
      for (const auto& o : q.obstacles) {
        const auto& v = std::get<Polygon>(o).vertices;
        Vec2 cc{0, 0};
        for (auto w : v) cc = cc + (1.0 / v.size()) * w;
        if (distance(cc, c) < 5.0) clash = true;
      }
      if (clash) continue;
    }
    q.obstacles.push_back(std::move(p));
  }
  return q;
}
}  // namespace bench
