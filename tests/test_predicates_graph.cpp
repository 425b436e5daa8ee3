// Exact predicates on degenerate input, the obstacle set's tolerance policy, and
// Dijkstra against Bellman-Ford on random graphs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "geometry/obstacle_set.hpp"
#include "geometry/predicates.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/graph/dijkstra.hpp"

using namespace lunarsite;
using namespace lunarsite::geom;

TEST(Predicates, OrientationIsExactWhereDoublesCancel) {
  // Classic failure of a naive determinant: nearly collinear points with large offsets.
  const Vec2 a{0.5, 0.5}, b{12, 12}, c{24, 24};
  EXPECT_EQ(orientation(a, b, c), 0);
  const Vec2 p{0.5 + std::ldexp(1.0, -52), 0.5};
  EXPECT_EQ(orientation(p, b, c), -1);  // p is 2^-52 right of y = x: p->b->c turns right
  EXPECT_EQ(orientation(Vec2{0, 0}, Vec2{1, 0}, Vec2{0, 1}), 1);
  EXPECT_EQ(orientation(Vec2{0, 0}, Vec2{0, 1}, Vec2{1, 0}), -1);
}

TEST(Predicates, SegmentDistanceComparisonIsExact) {
  // Vertical segment x = 1 from y = -1 to 1; point at origin is at distance exactly 1.
  EXPECT_EQ(compare_sq_dist_segment({0, 0}, {1, -1}, {1, 1}, 1.0), 0);
  EXPECT_EQ(compare_sq_dist_segment({0, 0}, {1, -1}, {1, 1}, std::nextafter(1.0, 2.0)), -1);
  EXPECT_EQ(compare_sq_dist_segment({0, 0}, {1, -1}, {1, 1}, std::nextafter(1.0, 0.0)), 1);
  // Closest point is an endpoint.
  EXPECT_EQ(compare_sq_dist_segment({0, 0}, {3, 4}, {6, 8}, 25.0), 0);
  // Diagonal line, tangent distance sqrt(2)/2 -> 0.5 squared.
  EXPECT_EQ(compare_sq_dist_segment({0, 0}, {1, 0}, {0, 1}, 0.5), 0);
  // Degenerate segment.
  EXPECT_EQ(compare_sq_dist_segment({0, 0}, {1, 0}, {1, 0}, 1.0), 0);
}

TEST(Predicates, PolygonSideOnBoundaryVerticesAndVerticalSides) {
  const std::vector<Vec2> sq{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(polygon_side(sq, {0.5, 0.5}), 1);
  EXPECT_EQ(polygon_side(sq, {1, 0.5}), 0);   // on a vertical side
  EXPECT_EQ(polygon_side(sq, {0.5, 1}), 0);   // on a horizontal side
  EXPECT_EQ(polygon_side(sq, {1, 1}), 0);     // on a vertex
  EXPECT_EQ(polygon_side(sq, {2, 0.5}), -1);
  EXPECT_EQ(polygon_side(sq, {-1, 0}), -1);   // on the line of a side, outside
  std::vector<Vec2> cw(sq.rbegin(), sq.rend());
  EXPECT_EQ(polygon_side(cw, {0.5, 0.5}), 1);
  EXPECT_EQ(polygon_side(cw, {0, 0.25}), 0);
}

TEST(ObstacleSetPolicy, ConstructedPointsWithinToleranceAreOnTheBoundary) {
  const Tolerance tol{1e-9};
  const ObstacleSet s({Circle{{0, 0}, 1}, Polygon{{{2, 0}, {3, 0}, {3, 1}, {2, 1}}}}, 0.0, tol);
  QueryScratch q = s.make_scratch();
  EXPECT_FALSE(s.strictly_inside({1 - 1e-12, 0}, q));  // on the circle, up to rounding
  EXPECT_TRUE(s.strictly_inside({1 - 1e-6, 0}, q));
  EXPECT_FALSE(s.strictly_inside({2 + 1e-12, 0.5}, q));  // on the square's left side
  EXPECT_TRUE(s.strictly_inside({2.5, 0.5}, q));
  // Candidate policy: on the boundary (within tolerance) is inside_or_on.
  EXPECT_TRUE(s.inside_or_on({1 + 1e-12, 0}, q));
  EXPECT_FALSE(s.inside_or_on({1 + 1e-6, 0}, q));
  // A tangent segment grazing the circle is free; one cutting it by 1e-6 is not.
  EXPECT_FALSE(s.segment_blocked({-2, 1}, {2, 1}, q));
  EXPECT_TRUE(s.segment_blocked({-2, 1 - 1e-6}, {2, 1 - 1e-6}, q));
  // Along a vertical side, and through the square.
  EXPECT_FALSE(s.segment_blocked({2, -1}, {2, 3}, q));
  EXPECT_TRUE(s.segment_blocked({2.5, -1}, {2.5, 3}, q));
  // Entirely inside the square, touching nothing.
  EXPECT_TRUE(s.segment_blocked({2.2, 0.5}, {2.8, 0.5}, q));
}

// A circle no thicker than the tolerance blocks nothing (tolerance.hpp): the set names it, and a
// segment through it passes. One just thicker is not named, and blocks. A polygon is never
// named: one thinner than the tolerance contains no point, but a segment across it is blocked.
TEST(ObstacleSetPolicy, CirclesNoThickerThanTheToleranceBlockNothingAndAreNamed) {
  const Tolerance tol{1e-9};
  const Polygon sliver{{{0, 0}, {1, 0}, {0.5, 1e-10}}};
  EXPECT_TRUE(blocks_nothing(Circle{{0, 0}, 1e-9}, 0.0, tol));
  EXPECT_FALSE(blocks_nothing(Circle{{0, 0}, 2e-9}, 0.0, tol));
  EXPECT_TRUE(blocks_nothing(Circle{{0, 0}, 5e-10}, 5e-10, tol));
  EXPECT_FALSE(blocks_nothing(Circle{{0, 0}, 5e-10}, 6e-10, tol));
  EXPECT_FALSE(blocks_nothing(sliver, 0.0, tol));

  const ObstacleSet s({Circle{{0, 0}, 1e-9}, Circle{{10, 0}, 2e-9}, sliver, Circle{{20, 0}, 1e-300}}, 0.0, tol);
  EXPECT_EQ(s.unresolved(), (std::vector<std::size_t>{0, 3}));
  QueryScratch q = s.make_scratch();
  EXPECT_FALSE(s.segment_blocked({-1, 0}, {-1e-3, 0}, q));  // into the tiny circle's centre
  EXPECT_FALSE(s.segment_blocked({-1, 1e-10}, {1, 1e-10}, q, 2));  // through it, the sliver skipped
  EXPECT_FALSE(s.strictly_inside({0, 0}, q));
  EXPECT_FALSE(s.strictly_inside({20, 0}, q));
  EXPECT_FALSE(s.segment_blocked({19, 0}, {21, 0}, q));
  EXPECT_TRUE(s.segment_blocked({9, 0}, {11, 0}, q));  // the one just thicker
  EXPECT_FALSE(s.strictly_inside({0.5, 5e-11}, q));     // the sliver holds no point...
  EXPECT_TRUE(s.segment_blocked({0.5, -1}, {0.5, 1}, q, 0));  // ...but is a wall
}

TEST(Dijkstra, MatchesBellmanFordOnRandomGraphs) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  for (int rep = 0; rep < 50; ++rep) {
    const std::size_t n = 2 + static_cast<std::size_t>(U(rng) * 60);
    std::vector<std::uint32_t> f, t;
    std::vector<double> w;
    const std::size_t m = static_cast<std::size_t>(U(rng) * 4 * static_cast<double>(n));
    for (std::size_t e = 0; e < m; ++e) {
      f.push_back(static_cast<std::uint32_t>(U(rng) * static_cast<double>(n)));
      t.push_back(static_cast<std::uint32_t>(U(rng) * static_cast<double>(n)));
      w.push_back(U(rng) < 0.1 ? 0.0 : U(rng));
    }
    const CsrGraph g = make_csr(n, f, t, w);
    const ShortestPaths sp = dijkstra(g, 0);
    std::vector<double> bf(n, std::numeric_limits<double>::infinity());
    bf[0] = 0;
    for (std::size_t it = 0; it < n; ++it)
      for (std::size_t e = 0; e < m; ++e) bf[t[e]] = std::min(bf[t[e]], bf[f[e]] + w[e]);
    for (std::size_t v = 0; v < n; ++v) {
      if (!std::isfinite(bf[v])) {
        EXPECT_FALSE(std::isfinite(sp.distance[v]));
        continue;
      }
      EXPECT_NEAR(sp.distance[v], bf[v], 1e-12);
      // The predecessor chain reproduces the distance.
      double sum = 0;
      for (std::uint32_t x = static_cast<std::uint32_t>(v); sp.pred_vertex[x] != ShortestPaths::kNone;
           x = sp.pred_vertex[x])
        sum += g.weight[sp.pred_edge[x]];
      EXPECT_NEAR(sum, bf[v], 1e-12);
    }
  }
}

TEST(Dijkstra, RefusesMalformedGraphsWithTypedErrors) {
  EXPECT_THROW(make_csr(2, {0}, {2}, {1.0}), InvalidParameter);            // vertex outside
  EXPECT_THROW(make_csr(2, {0}, {1}, {-1.0}), InvalidParameter);           // negative weight
  EXPECT_THROW(make_csr(2, {0}, {1}, {std::nan("")}), InvalidParameter);   // NaN weight
  EXPECT_THROW(make_csr(2, {0, 1}, {1}, {1.0}), InvalidParameter);         // ragged
  const ShortestPaths sp = dijkstra(make_csr(2, {0}, {1}, {1.0}), 7);       // source outside: nothing reachable
  EXPECT_FALSE(std::isfinite(sp.distance[0]));
}
