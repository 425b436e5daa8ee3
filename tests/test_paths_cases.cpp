// Hand-derived shortest paths among circles and polygons.
#include <gtest/gtest.h>

#include <cmath>

#include "lunarsite/decision.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/errors.hpp"
#include "path_check.hpp"

using namespace lunarsite;
namespace {
using lunarsite::units::kPi;
Polygon square(double x0, double y0, double x1, double y1) { return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}}; }

// Lander at (20, 0), target at the origin, reachable radius 5 km: candidates between 15 and 25 km away.
SiteQuery lander_at_20km(int candidates) {
  SiteQuery q;
  q.contour = Contour::circle({20, 0}, 5);
  q.target = {0, 0};
  q.candidates = candidates;
  return q;
}

double len(const std::vector<Obstacle>& obs, Vec2 a, Vec2 b, PlannerOptions opt = {}) {
  const auto p = shortest_path(obs, a, b, opt);
  if (!p) return INFINITY;
  expect_valid_path(*p, a, b, obs, 1e-9);
  return p->length;
}
}  // namespace

TEST(PathsCases, StraightWhenNothingInTheWay) {
  EXPECT_NEAR(len({}, {0, 0}, {3, 4}), 5.0, 1e-12);
  EXPECT_NEAR(len({Circle{{10, 10}, 1}}, {0, 0}, {3, 4}), 5.0, 1e-12);
}

TEST(PathsCases, AroundOneCircleTangentArcTangent) {
  // d = 2, r = 1: tangent length sqrt(3) each side, the arc between the tangent points is pi/3.
  const std::vector<Obstacle> obs{Circle{{0, 0}, 1}};
  EXPECT_NEAR(len(obs, {-2, 0}, {2, 0}), 2 * std::sqrt(3.0) + kPi / 3, 1e-12);
  const auto p = shortest_path(obs, {-2, 0}, {2, 0});
  ASSERT_TRUE(p);
  ASSERT_EQ(p->pieces.size(), 3u);
  EXPECT_TRUE(std::holds_alternative<PathArc>(p->pieces[1]));
  EXPECT_NEAR(std::get<PathArc>(p->pieces[1]).radius, 1.0, 0.0);
}

TEST(PathsCases, AroundASquare) {
  const std::vector<Obstacle> obs{square(-1, -1, 1, 1)};
  EXPECT_NEAR(len(obs, {-2, 0}, {2, 0}), 2 + 2 * std::sqrt(2.0), 1e-12);
  // Either orientation of the polygon gives the same answer.
  const std::vector<Obstacle> cw{Polygon{{{-1, -1}, {-1, 1}, {1, 1}, {1, -1}}}};
  EXPECT_NEAR(len(cw, {-2, 0}, {2, 0}), 2 + 2 * std::sqrt(2.0), 1e-12);
}

TEST(PathsCases, ThroughTheGapBetweenTwoCircles) {
  const std::vector<Obstacle> obs{Circle{{0, 1.5}, 1}, Circle{{0, -1.5}, 1}};
  EXPECT_NEAR(len(obs, {-3, 0}, {3, 0}), 6.0, 1e-12);
}

TEST(PathsCases, TouchingCirclesLetThePathThroughTheTouchPoint) {
  const std::vector<Obstacle> obs{Circle{{0, 1}, 1}, Circle{{0, -1}, 1}};
  EXPECT_NEAR(len(obs, {-3, 0}, {3, 0}), 6.0, 1e-12);
}

TEST(PathsCases, OverlappingCirclesPathAvoidsTheLens) {
  const std::vector<Obstacle> obs{Circle{{-0.5, 0}, 1}, Circle{{0.5, 0}, 1}};
  // Around the right disk: two tangents of sqrt(9.25 - 1) and the arc between the tangent points.
  const double d = std::sqrt(9.25), alpha = std::acos(1 / d);
  const double up = std::atan2(3.0, -0.5) - alpha;
  const double expect = 2 * std::sqrt(8.25) + 2 * up;
  EXPECT_NEAR(len(obs, {0, -3}, {0, 3}), expect, 1e-12);
}

TEST(PathsCases, NonConvexUShapedPolygon) {
  const std::vector<Obstacle> obs{Polygon{{{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}}}};
  // Out of the slot over an arm's top corner, down the outer side, to below.
  const double expect = std::sqrt(1.25) + 1 + 3 + std::sqrt(1.5 * 1.5 + 1);
  EXPECT_NEAR(len(obs, {1.5, 2}, {1.5, -1}), expect, 1e-12);
  // A diagonal between two vertices of the same polygon that crosses its interior
  // without properly crossing a side is blocked: (0,0) -> (2,1) runs inside.
  EXPECT_GT(len(obs, {0, 0}, {2, 1}), std::sqrt(5.0) + 1e-6);
  // Along the top, touching the boundary only.
  EXPECT_NEAR(len(obs, {-1, 3}, {4, 3}), 5.0, 1e-12);
}

TEST(PathsCases, VerticalAndHorizontalSegments) {
  const std::vector<Obstacle> obs{square(0, 0, 1, 1)};
  EXPECT_NEAR(len(obs, {0.5, -1}, {0.5, 2}), 2 * std::sqrt(1.25) + 1, 1e-12);
  EXPECT_NEAR(len(obs, {0, -1}, {0, 2}), 3.0, 1e-12);   // along the left side
  EXPECT_NEAR(len(obs, {-1, 1}, {2, 1}), 3.0, 1e-12);   // along the top side
  EXPECT_NEAR(len(obs, {-1, 0.5}, {2, 0.5}), 2 * std::sqrt(1.25) + 1, 1e-12);
}

TEST(PathsCases, CircleTangentToASquare) {
  // The circle touches the square's top side at (0, 1): the line y = 1 grazes both.
  const std::vector<Obstacle> obs{square(-1, -1, 1, 1), Circle{{0, 2}, 1}};
  EXPECT_NEAR(len(obs, {-3, 1}, {3, 1}), 6.0, 1e-12);
}

TEST(PathsCases, CoincidentCirclesActAsOne) {
  const std::vector<Obstacle> one{Circle{{0, 0}, 1}};
  const std::vector<Obstacle> two{Circle{{0, 0}, 1}, Circle{{0, 0}, 1}};
  EXPECT_NEAR(len(two, {-2, 0}, {2, 0.5}), len(one, {-2, 0}, {2, 0.5}), 1e-12);
}

TEST(PathsCases, ConcentricCircleInsideAnother) {
  const std::vector<Obstacle> obs{Circle{{0, 0}, 1}, Circle{{0, 0}, 0.5}, Circle{{0.2, 0}, 0.3}};
  EXPECT_NEAR(len(obs, {-2, 0}, {2, 0}), 2 * std::sqrt(3.0) + kPi / 3, 1e-12);
}

TEST(PathsCases, EndpointOnABoundaryIsFree) {
  const std::vector<Obstacle> obs{Circle{{0, 0}, 1}};
  EXPECT_NEAR(len(obs, {-1, 0}, {-3, 0}), 2.0, 1e-12);
  EXPECT_NEAR(len(obs, {-1, 0}, {1, 0}), kPi, 1e-12);  // half-way round
  EXPECT_FALSE(shortest_path(obs, {0.5, 0}, {3, 0}));  // strictly inside
}

TEST(PathsCases, ClearanceInflatesCirclesAndPolygons) {
  PlannerOptions opt;
  opt.clearance = 0.5;
  // Circle r = 0.5 with c = 0.5 behaves like r = 1.
  EXPECT_NEAR(len({Circle{{0, 0}, 0.5}}, {-2, 0}, {2, 0}, opt), 2 * std::sqrt(3.0) + kPi / 3, 1e-12);
  // A segment obstacle thickened: square side 2 with c = 0.5 rounds its corners.
  // From (-3, 0) to (3, 0) around [-1,1]^2 inflated by 0.5: tangent to the corner disks.
  const std::vector<Obstacle> sq{square(-1, -1, 1, 1)};
  const double L = len(sq, {-3, 0}, {3, 0}, opt);
  // Reference: the same region made of explicit pieces.
  const std::vector<Obstacle> pieces{square(-1.5, -1, 1.5, 1), square(-1, -1.5, 1, 1.5), Circle{{-1, -1}, 0.5},
                                     Circle{{1, -1}, 0.5}, Circle{{1, 1}, 0.5}, Circle{{-1, 1}, 0.5}};
  EXPECT_NEAR(L, len(pieces, {-3, 0}, {3, 0}), 1e-12);
  EXPECT_GT(L, 6.0);
}

TEST(PathsCases, InvalidObstaclesAreRefusedWithTheirIndex) {
  auto idx = [](const std::vector<Obstacle>& o) {
    try {
      shortest_path(o, {0, 0}, {1, 1});
    } catch (const InvalidObstacle& e) {
      return static_cast<long>(e.index());
    }
    return -1L;
  };
  EXPECT_EQ(idx({Circle{{5, 5}, 1}, Circle{{0, 0}, 0}}), 1);
  EXPECT_EQ(idx({Circle{{5, 5}, -1}}), 0);
  EXPECT_EQ(idx({Polygon{{{0, 0}, {1, 0}}}}), 0);
  EXPECT_EQ(idx({Circle{{5, 5}, 1}, Polygon{{{0, 0}, {1, 0}, {2, 0}}}}), 1);                  // zero area
  EXPECT_EQ(idx({Polygon{{{0, 0}, {1, 0}, {0, 1}, {1, 1}}}}), 0);                             // bow tie
  EXPECT_EQ(idx({Polygon{{{0, 0}, {1, 0}, {1, 0}, {0, 1}}}}), 0);                             // repeated
  EXPECT_EQ(idx({Polygon{{{0, 0}, {1, 0}, {0, 1}, {0, 0}}}}), 0);                             // closing repeat
  EXPECT_EQ(idx({Polygon{{{0, 0}, {NAN, 0}, {0, 1}}}}), 0);                                   // NaN
  EXPECT_EQ(idx({Circle{{INFINITY, 0}, 1}}), 0);                                              // inf
  EXPECT_EQ(idx({Polygon{{{0, 0}, {2, 0}, {1, 0}, {1, 1}}}}), 0);                             // folds back
  // The radius in the message is the one given, to the last digit.
  try {
    shortest_path({Circle{{5, 5}, -1e-9}}, {0, 0}, {1, 1});
    ADD_FAILURE();
  } catch (const InvalidObstacle& e) {
    EXPECT_NE(std::string(e.what()).find("circle radius must be > 0, got -1.0000000000000001e-09"), std::string::npos)
        << e.what();
  }
}

TEST(Decision, EnclosedTargetIsATypedOutcome) {
  SiteQuery q = lander_at_20km(24);
  for (int k = 0; k < 12; ++k) q.obstacles.push_back(Circle{3.0 * unit(2 * kPi * k / 12), 1.2});
  const SiteDecision d = decide_site(q);
  EXPECT_EQ(d.outcome, SiteOutcome::kTargetEnclosed);
  EXPECT_FALSE(d.best);
  for (const auto& c : d.candidates) EXPECT_EQ(c.status, CandidateStatus::kUnreachable);
}

TEST(Decision, TargetInsideAnObstacle) {
  SiteQuery q = lander_at_20km(120);
  q.obstacles = {Circle{{10, 10}, 1}, Circle{{0, 0.5}, 1}};
  const SiteDecision d = decide_site(q);
  EXPECT_EQ(d.outcome, SiteOutcome::kTargetInsideObstacle);
  ASSERT_TRUE(d.target_obstacle);
  EXPECT_EQ(*d.target_obstacle, 1u);
  for (const auto& c : d.candidates) {
    EXPECT_NE(c.status, CandidateStatus::kReachable);
    EXPECT_FALSE(std::isfinite(c.path_length));
  }
}

// With a rover clearance the verdicts speak of the grown obstacles, and say so: a target 1.5 km
// from a crater's rim is not "inside" it, but inside it grown by 2 km.
TEST(Decision, VerdictsUnderAClearanceNameIt) {
  SiteQuery q = lander_at_20km(120);
  q.obstacles = {Circle{{0, 2.5}, 1}};  // the target (0, 0) is 1.5 km from its rim
  EXPECT_EQ(decide_site(q).outcome, SiteOutcome::kChosen);
  q.options.clearance = 2;
  const SiteDecision d = decide_site(q);
  EXPECT_EQ(d.outcome, SiteOutcome::kTargetInsideObstacle);
  EXPECT_EQ(d.reason, "the target lies inside obstacle #0 grown by the rover clearance (2 km)");
  q.options.clearance = 0;
  EXPECT_EQ(decide_site(q).reason.find("clearance"), std::string::npos);
  q = lander_at_20km(8);
  q.obstacles = {Circle{{20, 0}, 3}};  // every candidate within 3 km of its rim
  q.options.clearance = 3.5;
  const SiteDecision e = decide_site(q);
  EXPECT_EQ(e.outcome, SiteOutcome::kNoFeasibleCandidate);
  EXPECT_EQ(e.reason, "every candidate lies on an obstacle grown by the rover clearance (3.5 km)");
}

// A crater of 1e-12 km on the straight route is no thicker than the map's tolerance (1e-9 of
// its 25 km extent): the route crosses it, and the decision names it. A 1 m crater blocks.
TEST(Decision, ObstaclesNoThickerThanTheToleranceAreNamed) {
  SiteQuery q = lander_at_20km(8);
  q.obstacles = {Circle{{10, 3}, 1}, Circle{{7.5, 0}, 1e-12}};
  SiteDecision d = decide_site(q);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_EQ(d.unresolved_obstacles, (std::vector<std::size_t>{1}));
  EXPECT_NEAR(d.candidates[static_cast<std::size_t>(*d.best)].path_length, 15.0, 1e-12);
  q.obstacles[1] = Circle{{7.5, 0}, 1e-3};
  d = decide_site(q);
  EXPECT_TRUE(d.unresolved_obstacles.empty());
  EXPECT_GT(d.candidates[static_cast<std::size_t>(*d.best)].path_length, 15.0 + 1e-8);
  EXPECT_EQ(PreparedMap({Circle{{0, 0}, 1e-12}}, 0.0, {0, 0}, 25.0).unresolved_obstacles(),
            (std::vector<std::size_t>{0}));
  EXPECT_TRUE(PreparedMap({Circle{{0, 0}, 1e-12}}, 1e-3, {0, 0}, 25.0).unresolved_obstacles().empty());
}

TEST(Decision, TargetOnABoundaryIsFree) {
  SiteQuery q = lander_at_20km(4);
  q.obstacles = {Circle{{0, 1}, 1}};
  const SiteDecision d = decide_site(q);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_EQ(*d.best, 2);  // (15, 0)
  EXPECT_NEAR(d.candidates[2].path_length, 15.0, 1e-12);
}

TEST(Decision, NoFeasibleCandidate) {
  SiteQuery q = lander_at_20km(8);
  q.obstacles = {Circle{{20, 0}, 6}};
  const SiteDecision d = decide_site(q);
  EXPECT_EQ(d.outcome, SiteOutcome::kNoFeasibleCandidate);
  for (const auto& c : d.candidates) {
    EXPECT_EQ(c.status, CandidateStatus::kInsideObstacle);
    EXPECT_EQ(*c.obstacle, 0u);
  }
}

TEST(Decision, CandidateOnABoundaryIsInfeasible) {
  SiteQuery q = lander_at_20km(4);
  q.obstacles = {Circle{{15, 1}, 1}, Polygon{{{20, 5}, {21, 5}, {21, 6}}}};  // touch candidates 2 and 1
  const SiteDecision d = decide_site(q);
  EXPECT_EQ(d.candidates[2].status, CandidateStatus::kInsideObstacle);
  EXPECT_EQ(*d.candidates[2].obstacle, 0u);
  EXPECT_EQ(d.candidates[1].status, CandidateStatus::kInsideObstacle);
  EXPECT_EQ(*d.candidates[1].obstacle, 1u);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
}

TEST(Decision, TiesGoToTheLowerIndex) {
  SiteQuery q;
  q.contour = Contour::circle({0, 0}, 5);
  q.target = {0, 0};  // target at the centre: every candidate is at the same distance
  q.candidates = 12;
  q.options.refine_site = false;
  const SiteDecision d = decide_site(q);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_EQ(*d.best, 0);
}

// Bearings are reported in [0, 360): candidate k exactly at 360 k / K, and a refined site just
// below east at 359.x, not -0.x (it was rad_to_deg of an angle from -pi/K).
TEST(Decision, BearingsAreInZeroTo360) {
  SiteQuery q;
  q.contour = Contour::circle({0, 0}, 11);
  q.target = {50, -0.3};
  q.candidates = 120;
  const SiteDecision d = decide_site(q);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  for (const Candidate& c : d.candidates) EXPECT_EQ(c.bearing_deg, 360.0 * c.index / 120) << c.index;
  EXPECT_EQ(d.candidates[60].bearing_deg, 180.0);
  ASSERT_EQ(*d.best, 0);
  ASSERT_TRUE(d.refined);
  EXPECT_NEAR(d.refined->bearing_deg, 360.0 + std::atan2(-0.3, 50.0) * 180 / kPi, 1e-5);
  EXPECT_LT(d.refined->bearing_deg, 360.0);
  EXPECT_EQ(units::bearing_deg(-1e-18), 0.0);  // -5.7e-17 deg + 360 rounds to 360
  EXPECT_EQ(units::bearing_deg(-kPi / 2), 270.0);
  EXPECT_EQ(units::bearing_deg(5 * kPi), 180.0);
}

TEST(Decision, RefinedSiteIsTheExactMinimizerOnTheContour) {
  // No obstacles: the nearest contour point to the target is on the lander-target line.
  SiteQuery q;
  q.contour = Contour::circle({0, 0}, 11);
  q.target = {-68, 50};
  q.candidates = 120;
  const SiteDecision d = decide_site(q);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  ASSERT_TRUE(d.refined);
  const double exact = std::hypot(68.0, 50.0) - 11.0;
  EXPECT_NEAR(d.refined->path_length, exact, 1e-9);
  EXPECT_NEAR(d.refined->bearing_deg, std::atan2(50.0, -68.0) * 180 / kPi, 1e-5);
  EXPECT_LE(d.refined->path_length, d.candidates[static_cast<std::size_t>(*d.best)].path_length);
  // With an obstacle in the way the refined site is still no worse than the best candidate
  // and its path is valid.
  q.obstacles = {Circle{{-40, 29}, 6}, Polygon{{{-20, 10}, {-15, 12}, {-18, 18}}}};
  const SiteDecision e = decide_site(q);
  ASSERT_TRUE(e.refined);
  EXPECT_LE(e.refined->path_length, e.candidates[static_cast<std::size_t>(*e.best)].path_length + 1e-12);
  expect_valid_path(e.refined->path, e.refined->position, q.target, q.obstacles, 1e-9);
}
