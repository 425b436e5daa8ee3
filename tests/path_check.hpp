#pragma once
// Checks that a path is continuous, has the reported length and stays out of every
// open obstacle interior (segments exactly by the reference test, arcs by dense sampling).
#include <gtest/gtest.h>

#include "lunarsite/path.hpp"
#include "reference_planner.hpp"

inline void expect_valid_path(const lunarsite::Path& path, lunarsite::Vec2 from, lunarsite::Vec2 to,
                              const std::vector<lunarsite::Obstacle>& obs, double tol) {
  using namespace lunarsite;
  ASSERT_FALSE(path.pieces.empty());
  EXPECT_LT(distance(start_point(path.pieces.front()), from), 1e-9 * (1 + norm(from)));
  EXPECT_LT(distance(end_point(path.pieces.back()), to), 1e-9 * (1 + norm(to)));
  double sum = 0;
  for (std::size_t i = 0; i < path.pieces.size(); ++i) {
    const auto& pc = path.pieces[i];
    sum += length(pc);
    if (i + 1 < path.pieces.size()) {
      EXPECT_LT(distance(end_point(pc), start_point(path.pieces[i + 1])), 1e-9 * (1 + norm(end_point(pc))));
    }
    if (const auto* s = std::get_if<PathSegment>(&pc)) {
      for (std::size_t k = 0; k < obs.size(); ++k) {
        EXPECT_FALSE(ref::blocks(obs[k], s->from, s->to, 10 * tol)) << "segment " << i << " enters obstacle " << k;
      }
    } else {
      const auto& a = std::get<PathArc>(pc);
      for (int j = 1; j < 64; ++j) {
        const double t = a.start_angle + (a.end_angle - a.start_angle) * j / 64.0;
        const Vec2 p = a.center + a.radius * unit(t);
        for (std::size_t k = 0; k < obs.size(); ++k) {
          EXPECT_FALSE(ref::strictly_inside(obs[k], p, 10 * tol)) << "arc " << i << " enters obstacle " << k;
        }
      }
    }
  }
  EXPECT_NEAR(sum, path.length, 1e-9 * (1 + path.length));
}
