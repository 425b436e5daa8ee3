// Adversarial geometry: each case asserts the right answer or the right typed refusal.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "lunarsite/decision.hpp"
#include "lunarsite/footprint.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/errors.hpp"
#include "path_check.hpp"

using namespace lunarsite;
namespace {
using lunarsite::units::kPi;
double len(const std::vector<Obstacle>& obs, Vec2 a, Vec2 b) {
  const auto p = shortest_path(obs, a, b);
  return p ? p->length : INFINITY;
}
SiteQuery basic() {
  SiteQuery q;
  q.contour = Contour::circle({20, 0}, 5);
  q.target = {0, 0};
  q.candidates = 12;
  return q;
}
}  // namespace

TEST(Adversarial, NearTangentSegments) {
  // The straight line y = 1 + d passes a unit circle at distance 1 + d from its centre. The
  // map's tolerance is 1e-9 of its extent (3 km here): 3e-9 km.
  for (double d : {1e-6, 1e-9, 1e-12, 0.0, -1e-12, -1e-9}) {
    const auto p = shortest_path({Circle{{0, 0}, 1}}, {-3, 1 + d}, {3, 1 + d});
    ASSERT_TRUE(p);
    EXPECT_EQ(p->pieces.size(), 1u) << d;  // grazing within the tolerance: straight through
    EXPECT_NEAR(p->length, 6.0, 1e-12) << d;
  }
  for (double d : {-1e-8, -1e-6, -1e-3}) {  // cutting in by more: a detour around the circle
    const auto p = shortest_path({Circle{{0, 0}, 1}}, {-3, 1 + d}, {3, 1 + d});
    ASSERT_TRUE(p);
    EXPECT_EQ(p->pieces.size(), 3u) << d;
    EXPECT_GE(p->length, 6.0) << d;
    EXPECT_LT(p->length, 6.0 + 1e-3) << d;
    expect_valid_path(*p, {-3, 1 + d}, {3, 1 + d}, {Circle{{0, 0}, 1}}, 3e-9);
  }
}

TEST(Adversarial, CirclesAlmostTouchingOrOverlappingBy1e12) {
  for (double gap : {1e-12, 0.0, -1e-12}) {
    const std::vector<Obstacle> obs{Circle{{0, 1 + gap / 2}, 1}, Circle{{0, -1 - gap / 2}, 1}};
    // Within the tolerance the circles touch: the touching point is free, the line y = 0 passes.
    EXPECT_NEAR(len(obs, {-3, 0}, {3, 0}), 6.0, 1e-9) << gap;
  }
  // Overlapping by far more than the tolerance: the path goes round the pair.
  const std::vector<Obstacle> lens{Circle{{0, 0.999}, 1}, Circle{{0, -0.999}, 1}};
  EXPECT_GT(len(lens, {-3, 0}, {3, 0}), 6.5);
}

TEST(Adversarial, HugeCoordinatesAndTinyRadii) {
  const double big = 1e6;
  // Around one circle, translated to 1e6 km: same length as at the origin.
  EXPECT_NEAR(len({Circle{{big, big}, 1}}, {big - 2, big}, {big + 2, big}), 2 * std::sqrt(3.0) + kPi / 3, 1e-6);
  // A 1e-9 km crater on the straight line is avoided by a detour of almost nothing.
  const double L = len({Circle{{0, 0}, 1e-9}}, {-1, 0}, {1, 0});
  EXPECT_GE(L, 2.0);
  EXPECT_LT(L, 2.0 + 1e-8);
}

TEST(Adversarial, PolygonWithThousandsOfCollinearVertices) {
  // A square whose bottom side is split into 4000 collinear pieces.
  Polygon p;
  for (int i = 0; i <= 4000; ++i) p.vertices.push_back({-1.0 + 2.0 * i / 4000, -1.0});
  p.vertices.push_back({1, 1});
  p.vertices.push_back({-1, 1});
  EXPECT_NEAR(len({p}, {-2, 0}, {2, 0}), 2 + 2 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(len({p}, {-2, -1}, {2, -1}), 4.0, 1e-9);  // along the split side
}

TEST(Adversarial, DuplicateObstaclesAndAnObstacleInsideAnother) {
  const Polygon sq{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
  const Polygon inner{{{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}}};
  const double one = len({sq}, {-2, 0.3}, {2, -0.2});
  EXPECT_NEAR(len({sq, sq, sq}, {-2, 0.3}, {2, -0.2}), one, 1e-12);
  EXPECT_NEAR(len({sq, inner, Circle{{0, 0}, 0.7}}, {-2, 0.3}, {2, -0.2}), one, 1e-12);
  EXPECT_NEAR(len({Circle{{0, 0}, 1}, Circle{{0, 0}, 1}}, {-2, 0}, {2, 0}), 2 * std::sqrt(3.0) + kPi / 3, 1e-12);
}

TEST(Adversarial, NonFiniteInputIsRefusedWithTypedErrors) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(shortest_path({Circle{{nan, 0}, 1}}, {0, 5}, {1, 5}), InvalidObstacle);
  EXPECT_THROW(shortest_path({Circle{{0, 0}, inf}}, {0, 5}, {1, 5}), InvalidObstacle);
  EXPECT_THROW(shortest_path({}, {nan, 0}, {1, 1}), InvalidParameter);
  SiteQuery q = basic();
  EXPECT_THROW(q.contour = Contour::circle({20, 0}, nan), InvalidParameter);
  q.contour = Contour{};
  EXPECT_THROW(decide_site(q), InvalidParameter);
  q = basic();
  q.target = {inf, 0};
  EXPECT_THROW(decide_site(q), InvalidParameter);
  q = basic();
  q.options.clearance = -1;
  EXPECT_THROW(decide_site(q), InvalidParameter);
  q = basic();
  q.candidates = 0;
  EXPECT_THROW(decide_site(q), InvalidParameter);
}

TEST(Adversarial, EmptyMap) {
  const SiteDecision d = decide_site(basic());
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_EQ(*d.best, 6);  // (15, 0), straight at 15 km
  EXPECT_NEAR(d.best_path.length, 15.0, 1e-12);
  ASSERT_TRUE(d.refined);
  EXPECT_NEAR(d.refined->path_length, 15.0, 1e-9);
}

TEST(Adversarial, CandidateAndTargetExactlyOnBoundaries) {
  SiteQuery q = basic();
  // Candidate 6 at (15, 0) lies exactly on this square's side; the target on a circle.
  q.obstacles = {Polygon{{{15, -1}, {16, -1}, {16, 1}, {15, 1}}}, Circle{{-1, 0}, 1}};
  const SiteDecision d = decide_site(q);
  EXPECT_EQ(d.candidates[6].status, CandidateStatus::kInsideObstacle);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_NE(*d.best, 6);
  const auto& c = d.candidates[static_cast<std::size_t>(*d.best)];
  expect_valid_path(d.best_path, c.position, q.target, q.obstacles, d.stats.tolerance_km);
}

TEST(Adversarial, SizeGuardIsATypedRefusal) {
  SiteQuery q = basic();
  for (int i = 0; i < 30; ++i) q.obstacles.push_back(Circle{{5.0 + i, 8.0}, 0.3});
  q.options.max_graph_nodes = 50;
  EXPECT_THROW(decide_site(q), LimitExceeded);
}

TEST(Reentrancy, TwoThreadsDecideTwoScenariosAtOnce) {
  SiteQuery a = basic(), b = basic();
  for (int i = 0; i < 20; ++i) {
    a.obstacles.push_back(Circle{{2.0 + i * 0.9, std::sin(i) * 3}, 0.4});
    b.obstacles.push_back(Polygon{{{1.0 + i, -2}, {1.5 + i, -2}, {1.2 + i, 2.5}}});
  }
  const SiteDecision sa = decide_site(a), sb = decide_site(b);
  SiteDecision ta, tb;
  for (int rep = 0; rep < 5; ++rep) {
    std::thread t1([&] { ta = decide_site(a); });
    std::thread t2([&] { tb = decide_site(b); });
    t1.join();
    t2.join();
    ASSERT_TRUE(ta.best && tb.best);
    EXPECT_EQ(*ta.best, *sa.best);
    EXPECT_EQ(*tb.best, *sb.best);
    EXPECT_EQ(ta.best_path.length, sa.best_path.length);
    EXPECT_EQ(tb.best_path.length, sb.best_path.length);
  }
}

TEST(Reentrancy, ParallelGraphBuildGivesTheIdenticalAnswer) {
  SiteQuery q = basic();
  q.candidates = 36;
  for (int i = 0; i < 40; ++i) {
    const double x = 1.0 + (i % 8) * 2.1, y = -6.0 + (i / 8) * 2.7;
    if (i % 3) q.obstacles.push_back(Circle{{x, y}, 0.5 + 0.1 * (i % 4)});
    else q.obstacles.push_back(Polygon{{{x - 0.6, y - 0.5}, {x + 0.7, y - 0.4}, {x + 0.1, y + 0.8}}});
  }
  const SiteDecision one = decide_site(q);
  q.options.threads = 2;
  const SiteDecision two = decide_site(q);
  q.options.threads = 0;
  const SiteDecision all = decide_site(q);
  ASSERT_TRUE(one.best);
  for (const SiteDecision* d : {&two, &all}) {
    EXPECT_EQ(d->stats.graph_nodes, one.stats.graph_nodes);
    EXPECT_EQ(d->stats.graph_edges, one.stats.graph_edges);
    EXPECT_EQ(d->stats.segment_tests, one.stats.segment_tests);
    ASSERT_TRUE(d->best);
    EXPECT_EQ(*d->best, *one.best);
    for (std::size_t k = 0; k < one.candidates.size(); ++k)
      EXPECT_EQ(d->candidates[k].path_length, one.candidates[k].path_length) << k;  // bit for bit
  }
}

// Two reach solves on the structured KKT solver are inside their Ipopt iterations at the same
// time (each one's per-iteration callback waits, up to a minute, until the other has started
// iterating: a process-wide lock around the solves would make the first wait out the
// minute), a third on Ipopt's own MUMPS runs beside them, and each gives the answer it gives
// alone, bit for bit.
TEST(Reentrancy, ReachSolvesOnTheStructuredSolverRunAtOnce) {
  ReachOptions o;
  o.simulate = false;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = 24;
  ReachOptions om = o;
  om.solve.ipopt.kkt_solver = KktSolver::kMumps;
  const VehicleParams p;
  const ReachResult alone = solve_reach(p, o), alone_mumps = solve_reach(p, om);
  ASSERT_EQ(alone.status, ReachStatus::kMeshBudgetExhausted) << alone.reason;
  std::atomic<int> iterating{0};
  std::atomic<bool> waited_out{false};
  auto meet = [&] {
    bool first = true;
    return [&iterating, &waited_out, first]() mutable {
      if (first) {
        first = false;
        ++iterating;
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (iterating.load() < 2) {
          if (std::chrono::steady_clock::now() > until) {
            waited_out = true;
            break;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      }
      return false;
    };
  };
  ReachOptions oa = o, ob = o;
  oa.solve.ipopt.cancel = meet();
  ob.solve.ipopt.cancel = meet();
  ReachResult ra, rb, rm;
  std::thread ta([&] { ra = solve_reach(p, oa); });
  std::thread tb([&] { rb = solve_reach(p, ob); });
  std::thread tm([&] { rm = solve_reach(p, om); });
  ta.join(), tb.join(), tm.join();
  EXPECT_FALSE(waited_out.load()) << "the two structured solves did not run at the same time";
  for (const ReachResult* r : {&ra, &rb}) {
    EXPECT_EQ(r->x_max, alone.x_max);
    EXPECT_EQ(r->iterations, alone.iterations);
    ASSERT_EQ(r->history.size(), 1u);
    EXPECT_EQ(r->history[0].linear_solver, "structured");
  }
  EXPECT_EQ(rm.x_max, alone_mumps.x_max);
  EXPECT_EQ(rm.iterations, alone_mumps.iterations);
}

// The time budget is wall-clock time, not Ipopt's process CPU time (which counts every thread's,
// so concurrent solves spent each other's budgets, and which a solve waiting burns none of): a
// solve whose every iteration waits 30 ms, asleep, stops at its 0.2 s budget with kTimeLimit,
// where it takes about 1.5 s to finish; with a generous budget it finishes as alone.
TEST(Budget, TheTimeBudgetIsWallClockTime) {
  ReachOptions o;
  o.simulate = false;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = 24;
  const VehicleParams p;
  const ReachResult alone = solve_reach(p, o);
  ASSERT_EQ(alone.status, ReachStatus::kMeshBudgetExhausted) << alone.reason;  // refinement off: a solution
  ASSERT_GT(alone.iterations, 20);
  o.solve.ipopt.cancel = [] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    return false;
  };
  ReachOptions tight = o;
  tight.solve.ipopt.max_wall_time = 0.2;
  const auto t0 = std::chrono::steady_clock::now();
  const ReachResult cut = solve_reach(p, tight);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(cut.status, ReachStatus::kTimeLimit) << cut.reason;
  EXPECT_EQ(cut.solver_message, "Maximum_WallTime_Exceeded");
  EXPECT_LT(cut.iterations, alone.iterations);
  EXPECT_LT(took, 0.2 + 10 * 0.03 + 5.0);  // the budget, an iteration's wait and slack for a slow machine
  ReachOptions ample = o;
  ample.solve.time_limit = 1e4;
  const ReachResult full = solve_reach(p, ample);
  EXPECT_EQ(full.status, alone.status);
  EXPECT_EQ(full.x_max, alone.x_max);
  EXPECT_EQ(full.iterations, alone.iterations);
}

// A footprint's bearing solves on two threads: the caller's per-round callback is entered by one
// solve at a time (it counts in a plain int, which ThreadSanitizer watches), as often as on one
// thread.
TEST(Reentrancy, AFootprintOnTwoThreadsCallsItsCallbackOneAtATime) {
  FootprintOptions o;
  o.reach.simulate = false;
  o.reach.solve.mesh.refine = false;  // one mesh round a solve: cheap under ThreadSanitizer
  o.reach.solve.mesh.initial_intervals = 30;
  o.initial_bearings = 3, o.max_bearings = 3;  // one batch of three solves
  int rounds = 0;
  o.reach.solve.on_iteration = [&rounds](const MeshIteration&) { ++rounds; };
  const VehicleParams p;
  const Footprint one = solve_footprint(p, {0, 0}, Eigen::Vector3d(20, 0, 0), o);
  const int rounds_one = rounds;
  ASSERT_TRUE(has_contour(one.status)) << one.reason;
  ASSERT_EQ(rounds_one, 3);
  rounds = 0;
  o.threads = 2;
  const Footprint two = solve_footprint(p, {0, 0}, Eigen::Vector3d(20, 0, 0), o);
  EXPECT_EQ(rounds, rounds_one);
  ASSERT_EQ(two.solves.size(), one.solves.size());
  for (std::size_t k = 0; k < one.solves.size(); ++k) EXPECT_EQ(two.solves[k].r_m, one.solves[k].r_m) << k;
}
