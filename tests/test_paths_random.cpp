// The planner against the brute-force reference on random maps of mixed, overlapping
// obstacles, and invariance of lengths under translation, rotation, scaling and reversal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lunarsite/decision.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/errors.hpp"
#include "path_check.hpp"
#include "reference_planner.hpp"

using namespace lunarsite;
namespace {
using lunarsite::units::kPi;

// A random simple polygon: star-shaped about its centre (angles sorted), convex or not.
Polygon random_polygon(std::mt19937_64& rng, Vec2 c, double size, bool convex) {
  std::uniform_real_distribution<double> U(0, 1);
  const int n = 3 + static_cast<int>(U(rng) * 6);
  std::vector<double> ang(static_cast<std::size_t>(n));
  for (double& a : ang) a = 2 * kPi * U(rng);
  std::sort(ang.begin(), ang.end());
  Polygon p;
  for (double a : ang) {
    const double r = convex ? size : size * (0.3 + 0.7 * U(rng));
    p.vertices.push_back(c + r * unit(a));
  }
  if (U(rng) < 0.5) std::reverse(p.vertices.begin(), p.vertices.end());
  return p;
}

std::vector<Obstacle> random_map(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Obstacle> obs;
  while (static_cast<int>(obs.size()) < n) {
    const Vec2 c{10 * U(rng), 10 * U(rng)};
    const double kind = U(rng);
    if (kind < 0.45) {
      obs.push_back(Circle{c, 0.3 + 1.7 * U(rng)});
    } else {
      Obstacle o = random_polygon(rng, c, 0.5 + 2 * U(rng), kind < 0.7);
      try {
        validate_obstacles({o});
      } catch (const Error&) {
        continue;  // a degenerate draw (e.g. two equal angles)
      }
      obs.push_back(std::move(o));
    }
  }
  return obs;
}

struct Scene {
  SiteQuery q;
};

Scene random_scene(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  Scene s;
  s.q.obstacles = random_map(rng, 2 + static_cast<int>(U(rng) * 7));
  s.q.target = {-2 + 14 * U(rng), -2 + 14 * U(rng)};
  const Vec2 lander{-2 + 14 * U(rng), -2 + 14 * U(rng)};
  s.q.contour = Contour::circle(lander, 1 + 4 * U(rng));
  s.q.candidates = 6;
  s.q.options.refine_site = false;
  return s;
}
}  // namespace

TEST(PathsRandom, AgreesWithBruteForceReferenceOn240Maps) {
  std::mt19937_64 rng(20261213);
  int compared = 0, chosen = 0;
  for (int m = 0; m < 240; ++m) {
    const Scene sc = random_scene(rng);
    const SiteDecision d = decide_site(sc.q);
    std::vector<Vec2> pts{sc.q.target};
    for (const auto& c : d.candidates) pts.push_back(c.position);
    const ref::Reference R(sc.q.obstacles, pts, d.stats.tolerance_km);
    const auto dist = R.distances_from(0);
    const bool target_blocked = R.inside_any(sc.q.target, -1);
    EXPECT_EQ(target_blocked, d.outcome == SiteOutcome::kTargetInsideObstacle) << "map " << m;
    if (target_blocked) continue;
    for (const auto& c : d.candidates) {
      const double want = dist[static_cast<std::size_t>(c.index) + 1];
      if (c.status == CandidateStatus::kInsideObstacle) continue;
      ++compared;
      if (!std::isfinite(want)) {
        EXPECT_EQ(c.status, CandidateStatus::kUnreachable) << "map " << m << " candidate " << c.index;
        continue;
      }
      ASSERT_EQ(c.status, CandidateStatus::kReachable) << "map " << m << " candidate " << c.index;
      EXPECT_NEAR(c.path_length, want, 1e-9 * want) << "map " << m << " candidate " << c.index;
    }
    if (d.best) {
      ++chosen;
      const auto& bc = d.candidates[static_cast<std::size_t>(*d.best)];
      expect_valid_path(d.best_path, bc.position, sc.q.target, sc.q.obstacles, d.stats.tolerance_km);
    }
  }
  EXPECT_GT(compared, 600);
  EXPECT_GT(chosen, 150);
}

TEST(PathsRandom, LengthsInvariantUnderRigidMotionScalingAndReversal) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int m = 0; m < 40; ++m) {
    Scene sc = random_scene(rng);
    const SiteDecision base = decide_site(sc.q);
    const double th = 2 * kPi * U(rng), sc_f = 0.01 + 100 * U(rng);
    const Vec2 shift{1000 * (U(rng) - 0.5), 1000 * (U(rng) - 0.5)};
    auto tf = [&](Vec2 p) {
      const Vec2 r{std::cos(th) * p.x - std::sin(th) * p.y, std::sin(th) * p.x + std::cos(th) * p.y};
      return shift + sc_f * r;
    };
    SiteQuery q2 = sc.q;
    q2.target = tf(sc.q.target);
    q2.contour = Contour::circle(tf(sc.q.contour.center()), sc.q.contour.radius_at(0) * sc_f);
    for (auto& o : q2.obstacles) {
      if (auto* c = std::get_if<Circle>(&o)) {
        c->center = tf(c->center), c->radius *= sc_f;
      } else {
        auto& v = std::get<Polygon>(o).vertices;
        for (auto& p : v) p = tf(p);
        std::reverse(v.begin(), v.end());
      }
    }
    // Candidates are placed by bearing, so rotate them with the map by comparing
    // point-to-point paths instead of candidate indices.
    for (const auto& c : base.candidates) {
      if (c.status != CandidateStatus::kReachable) continue;
      const auto p = shortest_path(q2.obstacles, tf(c.position), q2.target);
      ASSERT_TRUE(p) << "map " << m;
      EXPECT_NEAR(p->length, sc_f * c.path_length, 1e-9 * sc_f * c.path_length) << "map " << m;
    }
  }
}

TEST(PathsRandom, ClearanceKeepsTheRoverAwayFromEveryObstacle) {
  std::mt19937_64 rng(99);
  for (int m = 0; m < 40; ++m) {
    Scene sc = random_scene(rng);
    sc.q.options.clearance = 0.2;
    const SiteDecision d = decide_site(sc.q);
    if (!d.best) continue;
    // The path, checked against obstacles inflated explicitly (circles r + c, polygons as
    // polygon + side rectangles + vertex disks), never enters one.
    std::vector<Obstacle> inflated;
    for (const auto& o : sc.q.obstacles) {
      if (const auto* c = std::get_if<Circle>(&o)) {
        inflated.push_back(Circle{c->center, c->radius + 0.2});
        continue;
      }
      const auto& v = std::get<Polygon>(o).vertices;
      inflated.push_back(o);
      for (std::size_t i = 0; i < v.size(); ++i) {
        const Vec2 a = v[i], b = v[(i + 1) % v.size()], e = b - a;
        const Vec2 n = (0.2 / norm(e)) * Vec2{e.y, -e.x};
        inflated.push_back(Polygon{{a - n, b - n, b + n, a + n}});
        inflated.push_back(Circle{a, 0.2});
      }
    }
    const auto& bc = d.candidates[static_cast<std::size_t>(*d.best)];
    expect_valid_path(d.best_path, bc.position, sc.q.target, inflated, d.stats.tolerance_km);
    // and the candidate keeps c from every obstacle
    for (const auto& o : inflated) EXPECT_FALSE(ref::strictly_inside(o, bc.position, 0.0));
  }
}
