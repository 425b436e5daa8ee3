// The library's pipeline: Contour, plan(), the planner's contract (ties, offsets, sinks,
// limits, cancellation, field names) and the reports' refusal of unfinished results.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <thread>

#include "lunarsite/dispersion.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/report.hpp"
#include "lunarsite/units.hpp"

using namespace lunarsite;
using units::kPi;

namespace {
SiteQuery paper_like(double dx = 0, double dy = 0) {
  SiteQuery q;
  const Vec2 o{dx, dy};
  q.contour = Contour::circle(o + Vec2{0, 0}, 11.01);
  q.target = o + Vec2{-68, 50};
  q.candidates = 120;
  q.obstacles = {Circle{o + Vec2{-24, 17}, 11}, Circle{o + Vec2{-36, 30}, 9}, Circle{o + Vec2{-14, 27}, 7.5},
                 Polygon{{o + Vec2{-20, -5}, o + Vec2{-16, -8}, o + Vec2{-12, -3}, o + Vec2{-17, 1}}},
                 Circle{o + Vec2{-47, 41}, 5.5}, Circle{o + Vec2{-5, 12}, 3}};
  return q;
}

Mission mission_with_radius(double r) {
  Mission m;
  m.scenario.source = "test";
  m.scenario.lander = {0, 0};
  m.scenario.target = {-30, 0};
  m.scenario.radius = r;
  m.scenario.candidates = 36;
  m.scenario.obstacles = {Circle{{-15, 0}, 3}};
  return m;
}
}  // namespace

TEST(Contour, CircleAndPolarPointsAreExactAtTheirDefinition) {
  const Contour c = Contour::circle({1, 2}, 3);
  EXPECT_TRUE(c.is_circle());
  const Vec2 p = c.point_at(kPi / 2);
  EXPECT_NEAR(p.x, 1.0, 1e-15);
  EXPECT_NEAR(p.y, 5.0, 1e-15);
  const Contour s = Contour::polar({0, 0}, {1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(s.radius_at(0), 1);
  EXPECT_DOUBLE_EQ(s.radius_at(kPi / 2), 2);
  EXPECT_DOUBLE_EQ(s.radius_at(kPi / 4), 1.5);           // linear in the bearing
  EXPECT_DOUBLE_EQ(s.radius_at(7 * kPi / 4), 2.5);       // wraps from the last sample to the first
  EXPECT_DOUBLE_EQ(s.radius_at(-kPi / 4), 2.5);          // periodic
  EXPECT_DOUBLE_EQ(s.radius_at(2 * kPi + kPi / 2), 2);
  EXPECT_EQ(s.min_radius(), 1);
  EXPECT_EQ(s.max_radius(), 4);
}

TEST(Contour, InvalidContoursAreRefusedWithTheirField) {
  try {
    Contour::circle({0, 0}, 0);
    FAIL();
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "contour.radius");
  }
  EXPECT_THROW(Contour::circle({NAN, 0}, 1), InvalidParameter);
  EXPECT_THROW(Contour::polar({0, 0}, {1, 2}), InvalidParameter);
  EXPECT_THROW(Contour::polar({0, 0}, {1, -2, 3}), InvalidParameter);
  EXPECT_FALSE(Contour{}.valid());
}

// The periodic cubic spline: exact at its knots, fourth-order accurate between them (a smooth
// periodic r sampled at non-uniform bearings: the error falls about 16 times when the knots
// double), periodic across 2 pi, and movable.
TEST(Contour, SplineThroughNonUniformBearingsConvergesToASmoothCurve) {
  auto r = [](double p) { return 10 + 3 * std::cos(p) + std::cos(2 * p - 0.3); };
  auto max_error = [&](int n) {
    std::vector<double> b, v;
    for (int i = 0; i < n; ++i) {
      const double t = units::kTwoPi * i / n;
      b.push_back(t + 0.3 * units::kTwoPi / n * std::sin(3.0 * i));  // non-uniform, increasing
      v.push_back(r(b.back()));
    }
    const Contour c = Contour::spline({1, -2}, b, v);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(c.radius_at(b[static_cast<std::size_t>(i)]), v[static_cast<std::size_t>(i)], 1e-12);
    double e = 0;
    for (int k = 0; k < 2000; ++k) {
      const double p = units::kTwoPi * k / 2000;
      e = std::max(e, std::abs(c.radius_at(p) - r(p)));
    }
    EXPECT_NEAR(c.radius_at(1.0 + units::kTwoPi), c.radius_at(1.0), 1e-12);
    EXPECT_NEAR(c.radius_at(-1.0), c.radius_at(units::kTwoPi - 1.0), 1e-12);
    const Contour m = c.with_center({5, 5});
    EXPECT_NEAR(m.point_at(0.4).x - 5, c.point_at(0.4).x - 1, 1e-12);
    EXPECT_GE(c.max_radius(), 13.9);
    return e;
  };
  const double e16 = max_error(16), e32 = max_error(32);
  EXPECT_LT(e16, 0.05);
  EXPECT_LT(e32, e16 / 10);
  EXPECT_THROW(Contour::spline({0, 0}, {0.0, 1.0}, {1, 2}), InvalidParameter);
  EXPECT_THROW(Contour::spline({0, 0}, {0.0, 2.0, 1.0}, {1, 2, 3}), InvalidParameter);
  EXPECT_THROW(Contour::spline({0, 0}, {0.0, 1.0, 7.0}, {1, 2, 3}), InvalidParameter);
  EXPECT_THROW(Contour::spline({0, 0}, {0.0, 1.0, 2.0}, {1, 0, 3}), InvalidParameter);
}

// The base ellipse by hand: an ellipse of semi-axes a (along the bearing 0.5) and b, centred c
// ahead of the point, reaches a + c ahead, a - c behind and b sqrt(1 - c^2 / a^2) across; every
// point it gives lies on the ellipse. A spline about it through samples of it is the ellipse; through
// samples of another smooth curve it passes through them and is periodic.
TEST(Contour, SplineAboutAnEllipseIsExactOnTheEllipse) {
  const Ellipse e{0.5, 3.0, 10.0, 7.0};
  EXPECT_NEAR(e.radius_at(0.5), 13.0, 1e-12);
  EXPECT_NEAR(e.radius_at(0.5 + kPi), 7.0, 1e-12);
  EXPECT_NEAR(e.radius_at(0.5 + kPi / 2), 7.0 * std::sqrt(1 - 0.09), 1e-12);
  EXPECT_NEAR(e.radius_at(0.5 - kPi / 2), 7.0 * std::sqrt(1 - 0.09), 1e-12);
  for (int k = 0; k < 360; ++k) {
    const double phi = kPi * k / 180, r = e.radius_at(phi);
    const double x = r * std::cos(phi - 0.5) - 3.0, y = r * std::sin(phi - 0.5);
    EXPECT_NEAR(x * x / 100 + y * y / 49, 1.0, 1e-12) << k;
  }
  // Near the edge (the point almost on the ellipse): no cancellation behind.
  const Ellipse edge{0.0, 10.0 - 1e-9, 10.0, 4.0};
  EXPECT_NEAR(edge.radius_at(kPi), 1e-9, 1e-15);
  std::vector<double> b, v, w;
  for (int i = 0; i < 9; ++i) {
    b.push_back(units::kTwoPi * i / 9 + 0.1);
    v.push_back(e.radius_at(b.back()));
    w.push_back(v.back() + 0.2 * std::cos(2 * b.back()));
  }
  const Contour on = Contour::spline({1, 2}, b, v, e);
  for (int k = 0; k < 100; ++k) EXPECT_NEAR(on.radius_at(0.0628 * k), e.radius_at(0.0628 * k), 1e-12);
  EXPECT_EQ(on.samples(), v);
  const Contour off = Contour::spline({1, 2}, b, w, e);
  for (std::size_t i = 0; i < b.size(); ++i) EXPECT_NEAR(off.radius_at(b[i]), w[i], 1e-12);
  EXPECT_NEAR(off.radius_at(1.0 + units::kTwoPi), off.radius_at(1.0), 1e-12);
  EXPECT_NEAR(off.point_at(0.3).x - 1, off.radius_at(0.3) * std::cos(0.3), 1e-12);
  try {
    Contour::spline({0, 0}, b, v, Ellipse{0.0, 10.0, 10.0, 4.0});  // the point on the ellipse
    FAIL();
  } catch (const InvalidParameter& ex) {
    EXPECT_EQ(ex.field(), "contour.ellipse");
  }
  EXPECT_THROW(Contour::spline({0, 0}, b, v, Ellipse{0.0, 0.0, -1.0, 4.0}), InvalidParameter);
  EXPECT_THROW(Contour::spline({0, 0}, b, v, Ellipse{0.0, 0.0, 1.0, NAN}), InvalidParameter);
}

// The checks both Hermite forms about an ellipse pass, `make` building one from (bearings, radii,
// slopes, base): the ellipse itself on its own samples, exact in value and slope at every sample
// (central differences), fourth order on `curve` (the error falls 13-19 times from 12 to 24
// samples), periodic, and refused without one finite slope per sample.
template <class Make, class Curve, class Slope>
void expect_hermite_about(const Ellipse& e, Make make, Curve curve, Slope curve_slope) {
  auto samples = [&](int n, bool on) {
    std::vector<double> b, v, s;
    for (int i = 0; i < n; ++i) {
      b.push_back(units::kTwoPi * i / n + 0.1);
      v.push_back(on ? e.radius_at(b.back()) : curve(b.back()));
      s.push_back(on ? e.slope_at(b.back()) : curve_slope(b.back()));
    }
    return make(b, v, s, e);
  };
  const Contour on = samples(5, true);
  for (int k = 0; k < 100; ++k) EXPECT_NEAR(on.radius_at(0.0628 * k), e.radius_at(0.0628 * k), 1e-12);
  auto max_error = [&](const Contour& c) {
    double m = 0;
    for (int k = 0; k < 1000; ++k) m = std::max(m, std::abs(c.radius_at(0.00628 * k) - curve(0.00628 * k)));
    return m;
  };
  const Contour c12 = samples(12, false), c24 = samples(24, false);
  for (std::size_t i = 0; i < c12.sample_bearings().size(); ++i) {
    const double b = c12.sample_bearings()[i], h = 1e-6;
    EXPECT_NEAR(c12.radius_at(b), curve(b), 1e-12);
    EXPECT_NEAR((c12.radius_at(b + h) - c12.radius_at(b - h)) / (2 * h), curve_slope(b), 1e-6);
  }
  const double ratio = max_error(c12) / max_error(c24);
  EXPECT_GT(ratio, 13.0) << ratio;
  EXPECT_LT(ratio, 19.0);
  EXPECT_NEAR(c12.radius_at(1.0 + units::kTwoPi), c12.radius_at(1.0), 1e-12);
  const std::vector<double> b{0.0, 2.0, 4.0}, v{5.0, 6.0, 7.0};
  EXPECT_THROW(make(b, v, {0.0, 1.0}, e), InvalidParameter);
  EXPECT_THROW(make(b, v, {0.0, NAN, 1.0}, e), InvalidParameter);
  EXPECT_THROW(make(b, v, {0.0, 0.0, 0.0}, Ellipse{0.0, 0.0, -1.0, 4.0}), InvalidParameter);
}

// The ellipse's slope against central differences of its radius; the Hermite contour about it:
// through samples of the ellipse (values and slopes) it is the ellipse; through samples of another
// smooth periodic curve it matches them in value and slope, and its error falls as h^4 (16 times
// from 12 to 24 samples in theory; measured 14.1).
TEST(Contour, HermiteAboutAnEllipseMatchesValuesAndSlopes) {
  for (const Ellipse& e : {Ellipse{0.5, 3.0, 10.0, 7.0}, Ellipse{-1.0, -2.0, 5.0, 9.0}, Ellipse{0.0, 0.0, 4.0, 4.0}})
    for (int k = 0; k < 72; ++k) {
      const double phi = 5 * kPi * k / 180, h = 1e-6;
      EXPECT_NEAR(e.slope_at(phi), (e.radius_at(phi + h) - e.radius_at(phi - h)) / (2 * h), 1e-7) << k;
    }
  const Ellipse e{0.5, 3.0, 10.0, 7.0};
  expect_hermite_about(
      e, [](std::vector<double> b, std::vector<double> v, const std::vector<double>& s, const Ellipse& base) { return Contour::hermite({1, 2}, b, v, s, base); },
      [&](double phi) { return e.radius_at(phi) + 0.2 * std::cos(2 * phi) + 0.1 * std::sin(3 * phi); },
      [&](double phi) { return e.slope_at(phi) - 0.4 * std::sin(2 * phi) + 0.3 * std::cos(3 * phi); });
}

// The ellipse as a factor (Contour::hermite_ratio): the ellipse itself on its own samples, exact
// in value and slope at every sample (checked by central differences), fourth order (the error
// falls about 16 times from 12 to 24 samples), and a curve that is the ellipse times a smooth
// factor interpolated as well as the additive form does on the additive curve above.
TEST(Contour, HermiteRatioAboutAnEllipseMatchesValuesAndSlopes) {
  const Ellipse e{0.5, 3.0, 10.0, 7.0};
  auto factor = [](double phi) { return 1 + 0.05 * std::cos(2 * phi) + 0.02 * std::sin(3 * phi); };
  auto factor_slope = [](double phi) { return -0.1 * std::sin(2 * phi) + 0.06 * std::cos(3 * phi); };
  expect_hermite_about(
      e, [](std::vector<double> b, std::vector<double> v, const std::vector<double>& s, const Ellipse& base) { return Contour::hermite_ratio({1, 2}, b, v, s, base); },
      [&](double phi) { return e.radius_at(phi) * factor(phi); },
      [&](double phi) { return e.slope_at(phi) * factor(phi) + e.radius_at(phi) * factor_slope(phi); });
  EXPECT_THROW(Contour::hermite_ratio({0, 0}, {0.0, 2.0, 4.0}, {5.0, -6.0, 7.0}, {0.0, 0.0, 0.0}, e), InvalidParameter);
}

// A moving lander: a radius override contradicts its footprint and is refused before any solve.
TEST(Plan, AMovingLanderRefusesARadius) {
  Mission m;
  m.scenario = parse_scenario("lander: {position: [0, 0], velocity: [30, 0, 0]}\ntarget: [5, 5]\nreachable: {candidates: 12}\n",
                              "moving");
  EXPECT_EQ(m.scenario.lander_velocity[0], 30.0);
  m.options.radius_km = 5.0;
  try {
    (void)plan(m);
    FAIL() << "a radius for a moving lander was accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.field(), "options.radius_km");
  }
}

// A moving lander without the fuel to land: the plan ends reach_failed on its footprint (it has
// no planar reach), and every report renders it. They had refused it as an internal error ("result.reach
// is missing"): the CLI exited 70 with --json, --svg or --geojson instead of 4.
TEST(Plan, AMovingLanderThatCannotLandIsReported) {
  for (const char* velocity : {"[30, 0, 0]", "[0, 0, -5]"}) {  // horizontal; vertical only (the planar circle)
    Mission m;
    m.scenario = parse_scenario(std::string("lander: {position: [0, 0], velocity: ") + velocity +
                                    "}\ntarget: [5, 5]\nreachable: {candidates: 12}\nvehicle: {m_min: 398}\n",
                                "moving");
    const PlanResult r = plan(m);
    ASSERT_EQ(r.status, PlanStatus::kReachFailed) << velocity;
    ASSERT_TRUE(r.footprint) << velocity;
    EXPECT_EQ(r.footprint->status, FootprintStatus::kCannotLand) << velocity;
    EXPECT_FALSE(r.reach) << velocity;
    EXPECT_NE(r.reason.find("cannot_land"), std::string::npos) << r.reason;
    const std::string j = to_json(m, r);
    EXPECT_NE(j.find("\"status\": \"reach_failed\""), std::string::npos) << velocity;
    EXPECT_NE(j.find("\"status\": \"cannot_land\""), std::string::npos) << velocity;  // the footprint's
    EXPECT_NE(to_geojson(m, r).find("\"status\":\"reach_failed\""), std::string::npos) << velocity;
    // The map's caption carries the whole reason, wrapped at spaces into lines that fit the figure
    // (127 characters of 15 px type); one line ran off the figure's edge before.
    const std::string svg = map_svg(m, r);
    const std::string open = "<text x=\"70\" y=\"22\" font-size=\"15\">";
    const auto at = svg.find(open);
    ASSERT_NE(at, std::string::npos);
    const std::string text = svg.substr(at + open.size(), svg.find("</text>", at) - at - open.size());
    // The first line, then each <tspan ...>line</tspan>. (No <regex>: GCC 12 warns inside it under the sanitizers.)
    std::vector<std::string> lines{text.substr(0, text.find("<tspan"))};
    for (auto q = text.find("<tspan"); q != std::string::npos; q = text.find("<tspan", q + 1)) {
      const auto b = text.find('>', q) + 1;
      lines.push_back(text.substr(b, text.find("</tspan>", b) - b));
    }
    std::string joined;
    for (const std::string& l : lines) {
      EXPECT_LE(l.size(), 127u) << l;
      joined += (joined.empty() ? "" : " ") + l;
    }
    EXPECT_GT(lines.size(), 1u) << velocity;
    EXPECT_EQ(joined, "reach_failed: " + r.reason) << velocity;
  }
}

// The time limit is the plan's: the divert gets what the footprint and the decision left of it.
// Until 25 December it had the whole limit again, and `--time-limit 60` could run 120 s. The
// progress callback spends the budget before the divert (deterministically, whatever the
// machine); with planar_on_axis off the divert of a vertically moving lander is a 3-D solve (2-3 s
// on the default vehicle), not the footprint's planar solve lifted.
TEST(Plan, TheDivertGetsWhatTheFootprintLeftOfTheTimeLimit) {
  Mission m;
  m.scenario = parse_scenario("lander: {position: [0, 0], velocity: [0, 0, -2]}\ntarget: [-30, 20]\n"
                              "reachable: {candidates: 12}\n",
                              "moving");
  m.options.reach.planar_on_axis = false;
  m.options.reach.solve.mesh.tolerance = 1e-3;  // the footprint's planar solve in a fraction of a second
  const double limit = 4.0;
  m.options.reach.solve.time_limit = limit;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  m.options.progress = [&](const std::string& stage, const std::string&) {
    if (stage == "divert") std::this_thread::sleep_for(std::chrono::duration<double>(limit + 0.05 - since()));
  };
  const PlanResult r = plan(m);
  ASSERT_TRUE(r.footprint);
  ASSERT_EQ(r.footprint->status, FootprintStatus::kCircle) << r.footprint->reason;  // within the limit
  ASSERT_EQ(r.status, PlanStatus::kChosen) << r.reason;  // the site stands on the footprint
  ASSERT_TRUE(r.divert);
  EXPECT_FALSE(r.divert->from_footprint);
  EXPECT_NE(r.divert->reach.status, ReachStatus::kConverged) << r.divert->reach.reason;
  bool said = false;
  for (const std::string& w : r.warnings)
    said = said || w.find("the time limit of 4 s ran out during the divert trajectory's solve") != std::string::npos ||
           w.find("the divert trajectory did not converge") != std::string::npos;
  EXPECT_TRUE(said) << (r.warnings.empty() ? std::string("no warning") : r.warnings.front());
  EXPECT_LT(r.total_seconds, limit + 3.0);  // the divert's first Ipopt iteration, with room for the sanitizers
}

// An obstacle the geometry cannot resolve is said, in the warnings and the JSON report.
TEST(Plan, ObstaclesNoThickerThanTheToleranceAreAWarning) {
  Mission m = mission_with_radius(5);
  m.scenario.obstacles.push_back(Circle{{-10, 0}, 1e-12});
  m.scenario.obstacles.push_back(Polygon{{{-20, 5}, {-19, 5}, {-19.5, 5 + 1e-12}}});  // a wall: not named
  m.scenario.obstacles.push_back(Circle{{-20, -4}, 2e-8});
  PlanResult r = plan(m);
  ASSERT_EQ(r.status, PlanStatus::kChosen);
  const std::string w = "obstacles #1, #3 are no thicker than the geometry's tolerance on this map (3e-08 km, 1e-9 of "
                        "its extent): they block no path and contain no point (docs/scenario-format.md)";
  EXPECT_EQ(r.warnings, std::vector<std::string>{w});
  EXPECT_NE(to_json(m, r).find(w), std::string::npos);
  m.scenario.obstacles.resize(2);
  m.options.clearance_km = 1e-8;
  r = plan(m);
  EXPECT_EQ(r.warnings, std::vector<std::string>{"obstacle #1 is no thicker than the geometry's tolerance on this map "
                                                 "(3e-08 km, 1e-9 of its extent), even grown by the rover clearance: it "
                                                 "blocks no path and contains no point (docs/scenario-format.md)"});
  m.options.clearance_km = 0.0;
  m.scenario.obstacles.pop_back();
  EXPECT_TRUE(plan(m).warnings.empty());
}

// The paper's premise is a target out of reach: a target inside the circle (and on no obstacle)
// is reachable itself, which the plan says in a warning; on the circle or outside it, nothing.
TEST(Plan, ATargetWithinReachIsAWarning) {
  auto warned = [](Vec2 target, std::vector<Obstacle> obstacles) {
    Mission m = mission_with_radius(5);
    m.scenario.target = target;
    m.scenario.obstacles = std::move(obstacles);
    const PlanResult r = plan(m);
    int n = 0;
    for (const std::string& w : r.warnings) n += w.find("the target lies inside the reachable circle") != std::string::npos;
    return n;
  };
  EXPECT_EQ(warned({-3, 0}, {}), 1);
  EXPECT_EQ(warned({0, 4.99}, {}), 1);
  EXPECT_EQ(warned({-5, 0}, {}), 0);  // on the circle: the paper's case
  EXPECT_EQ(warned({-30, 0}, {Circle{{-15, 0}, 3}}), 0);
  EXPECT_EQ(warned({-3, 0}, {Circle{{-3, 0}, 1}}), 0);  // inside an obstacle: no landing there
  Mission m = mission_with_radius(5);
  m.scenario.target = {-3, 0};
  m.scenario.obstacles = {};
  const PlanResult r = plan(m);
  EXPECT_EQ(r.status, PlanStatus::kChosen);  // the decision itself is the paper's
  EXPECT_NE(to_json(m, r).find("3.000 km from its centre, which reaches 5.000 km that way"), std::string::npos);
}

TEST(Planner, CandidatesSitOnAPolarContour) {
  SiteQuery q;
  q.contour = Contour::polar({5, 0}, {2, 4, 6, 8});
  q.target = {40, 0};
  q.candidates = 8;
  q.options.refine_site = false;
  const SiteDecision d = decide_site(q);
  ASSERT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_NEAR(d.candidates[2].position.x, 5.0, 1e-12);  // bearing 90 deg: r = 4
  EXPECT_NEAR(d.candidates[2].position.y, 4.0, 1e-12);
  EXPECT_NEAR(d.candidates[1].position.x, 5 + 3 * std::cos(kPi / 4), 1e-12);  // between samples: r = 3
  // No obstacles: the chosen candidate is the one nearest the target, (8.54, -3.54) at 315 deg.
  EXPECT_NEAR(d.candidates[7].position.x, 5 + 5 * std::cos(kPi / 4), 1e-12);
  EXPECT_EQ(*d.best, 7);
  for (const auto& c : d.candidates) EXPECT_NEAR(c.path_length, distance(c.position, q.target), 1e-12);
}

TEST(Planner, RefinementRunsAlongTheContour) {
  // No obstacles: the contour point nearest the target. On a polar contour that is not on the
  // lander-target line in general; brute force over a fine bearing grid is the reference.
  SiteQuery q;
  q.contour = Contour::polar({0, 0}, {5, 7, 4, 6, 5, 8});
  q.target = {-20, 13};
  q.candidates = 24;
  const SiteDecision d = decide_site(q);
  ASSERT_TRUE(d.refined);
  double best = INFINITY;
  for (int i = 0; i < 2000000; ++i) best = std::min(best, distance(q.contour.point_at(2 * kPi * i / 2000000), q.target));
  EXPECT_NEAR(d.refined->path_length, best, 1e-9);
  EXPECT_NEAR(distance(d.refined->position, q.contour.point_at(d.refined->bearing_deg * units::kDeg)), 0.0, 1e-12);
}

TEST(Planner, TiesGoToTheLowestIndexWithinTheTolerance) {
  // Target at the centre: every candidate is R away analytically, but the rounded lengths
  // differ in the last bits. Find a K where some candidate is shorter than candidate 0 in
  // floating point, so that a plain "<" would choose it.
  for (int K = 7; K < 400; ++K) {
    SiteQuery q;
    q.contour = Contour::circle({0.3, -0.7}, 10.0 / 3.0);
    q.target = {0.3, -0.7};
    q.candidates = K;
    q.options.refine_site = false;
    const SiteDecision d = decide_site(q);
    double lowest = d.candidates[0].path_length;
    for (const auto& c : d.candidates) lowest = std::min(lowest, c.path_length);
    if (!(lowest < d.candidates[0].path_length)) continue;
    EXPECT_EQ(*d.best, 0) << "K = " << K;
    return;
  }
  FAIL() << "no K in 7..399 has a rounding-level tie: the test cannot discriminate";
}

TEST(Planner, AnswerDoesNotDependOnTheMapOffset) {
  const SiteDecision base = decide_site(paper_like());
  ASSERT_EQ(base.outcome, SiteOutcome::kChosen);
  for (double off : {1e4, 1e6, 1e8}) {
    // Offsets that are exact multiples of 2^k keep the shifted inputs exact.
    const double dx = std::ldexp(std::round(off / 1024), 10), dy = -dx / 2;
    const SiteDecision d = decide_site(paper_like(dx, dy));
    ASSERT_EQ(d.outcome, SiteOutcome::kChosen) << off;
    EXPECT_EQ(*d.best, *base.best) << off;
    EXPECT_NEAR(d.best_path.length, base.best_path.length, 1e-9 * base.best_path.length) << off;
    EXPECT_NEAR(d.candidates[0].position.x - dx, base.candidates[0].position.x, 1e-12 * std::abs(dx) + 1e-12);
    EXPECT_NEAR(d.stats.tolerance_km, base.stats.tolerance_km, 1e-18);  // the local extent, not the offset
  }
  EXPECT_THROW(decide_site(paper_like(2e9, 0)), InvalidParameter);
  SiteQuery q = paper_like();
  q.obstacles.push_back(Circle{{3e9, 0}, 1});
  EXPECT_THROW(decide_site(q), InvalidObstacle);
}

TEST(Planner, CandidatesAreSinks) {
  // No obstacles: each candidate gets exactly one edge, from the target.
  SiteQuery q;
  q.contour = Contour::circle({0, 0}, 5);
  q.target = {20, 3};
  q.candidates = 5000;
  q.options.refine_site = false;
  const SiteDecision d = decide_site(q);
  EXPECT_LE(d.stats.graph_edges, static_cast<std::size_t>(q.candidates) + 2);
  // With obstacles, doubling K at most doubles the candidates' edges.
  SiteQuery a = paper_like(), b = paper_like();
  a.candidates = 2000, b.candidates = 4000;
  a.options.refine_site = b.options.refine_site = false;
  const auto ea = decide_site(a).stats.graph_edges, eb = decide_site(b).stats.graph_edges;
  EXPECT_LT(static_cast<double>(eb), 2.05 * static_cast<double>(ea));
}

TEST(Planner, TheDocumentedMaximumOfCandidatesFinishesQuickly) {
  SiteQuery q = paper_like();
  q.candidates = kMaxCandidates;
  const auto t0 = std::chrono::steady_clock::now();
  const SiteDecision d = decide_site(q);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(d.outcome, SiteOutcome::kChosen);
  EXPECT_LT(s, 30.0);
  q.candidates = kMaxCandidates + 1;
  EXPECT_THROW(decide_site(q), InvalidParameter);
}

TEST(Planner, SizeGuardRefusesWhileEdgesAreFound) {
  SiteQuery q = paper_like();
  q.candidates = kMaxCandidates;
  q.options.max_graph_edges = 1000;
  EXPECT_THROW(decide_site(q), LimitExceeded);
}

TEST(Planner, ErrorsNameLibraryFields) {
  auto field_of = [](const SiteQuery& q) {
    try {
      decide_site(q);
    } catch (const InvalidParameter& e) {
      return e.field();
    }
    return std::string("(none)");
  };
  SiteQuery q = paper_like();
  q.candidates = 0;
  EXPECT_EQ(field_of(q), "candidates");
  q = paper_like();
  q.options.clearance = -1;
  EXPECT_EQ(field_of(q), "options.clearance");
  q = paper_like();
  q.contour = Contour{};
  EXPECT_EQ(field_of(q), "contour");
  q = paper_like();
  q.target = {NAN, 0};
  EXPECT_EQ(field_of(q), "target");
}

TEST(Planner, CancellationStopsTheGraphBuildAndTheRefinement) {
  SiteQuery q = paper_like();
  q.candidates = 20000;
  int polls = 0;
  q.options.cancel = [&polls] { return ++polls > 3; };
  EXPECT_THROW(decide_site(q), Cancelled);
  q.options.threads = 2;
  polls = 0;
  EXPECT_THROW(decide_site(q), Cancelled);
}

TEST(Plan, GivenRadiusAndOverrides) {
  Mission m = mission_with_radius(5);
  PlanResult r = plan(m);
  EXPECT_EQ(r.status, PlanStatus::kChosen);
  EXPECT_EQ(r.radius_source, RadiusSource::kScenario);
  EXPECT_EQ(r.radius_km, 5);
  EXPECT_FALSE(r.reach);
  ASSERT_NE(r.chosen(), nullptr);
  EXPECT_EQ(r.decision->candidates.size(), 36u);
  m.options.radius_km = 4, m.options.candidates = 12, m.options.clearance_km = 0.5;
  r = plan(m);
  EXPECT_EQ(r.radius_source, RadiusSource::kOverride);
  EXPECT_EQ(r.radius_km, 4);
  EXPECT_EQ(r.decision->candidates.size(), 12u);
  EXPECT_EQ(r.clearance_km, 0.5);
  EXPECT_EQ(r.contour->center(), m.scenario.lander);
  m.options.radius_km = -1;
  EXPECT_THROW(plan(m), InvalidParameter);
}

// The front ends' options are checked where they are mapped, whether or not a reach is solved
// (with a given radius a time limit of -1 went unnoticed).
TEST(Plan, FrontEndOptionsOutOfRangeAreRefusedWithTheirField) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto field_of = [](const FrontEndOptions& f) -> std::string {
    MissionOptions o;
    try {
      apply_front_end(f, o);
    } catch (const InvalidParameter& e) {
      return e.field();
    }
    return "";
  };
  for (double t : {0.0, -1.0, nan, inf}) {
    FrontEndOptions f;
    f.time_limit = t;
    EXPECT_EQ(field_of(f), "time_limit") << t;
    f = {};
    f.mesh_tolerance = t;
    EXPECT_EQ(field_of(f), "mesh_tolerance") << t;
  }
  for (int k : {-1, kMaxCandidates + 1}) {
    FrontEndOptions f;
    f.candidates = k;
    EXPECT_EQ(field_of(f), "candidates") << k;
  }
  FrontEndOptions ok;
  ok.time_limit = 0.5, ok.mesh_tolerance = 1e-3, ok.candidates = kMaxCandidates, ok.threads = 3;
  MissionOptions o;
  apply_front_end(ok, o);
  EXPECT_EQ(o.reach.solve.time_limit, 0.5);
  EXPECT_EQ(o.reach.solve.mesh.tolerance, 1e-3);
  EXPECT_EQ(o.candidates, kMaxCandidates);
  EXPECT_EQ(o.planner.threads, 3u);
  EXPECT_EQ(o.footprint.threads, 3u);
  EXPECT_EQ(o.reach.solve.ipopt.kkt_threads, 2);  // a plan alone: the KKT solver's second chain on
}

// Plans side by side (a campaign's cases) take one thread each, their KKT solves' included: the
// second chain spins between tasks, and two per core tripled a two-thread campaign's time.
TEST(Plan, SetThreadsCoversTheGraphTheFootprintAndTheKktSolver) {
  MissionOptions o;
  set_threads(4, o);
  EXPECT_EQ(o.planner.threads, 4u);
  EXPECT_EQ(o.footprint.threads, 4u);
  EXPECT_EQ(o.reach.solve.ipopt.kkt_threads, 2);
  set_threads(1, o);
  EXPECT_EQ(o.planner.threads, 1u);
  EXPECT_EQ(o.footprint.threads, 1u);
  EXPECT_EQ(o.reach.solve.ipopt.kkt_threads, 1);
  set_threads(0, o);  // the machine's hardware threads
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  EXPECT_EQ(o.planner.threads, hw);
  EXPECT_EQ(o.reach.solve.ipopt.kkt_threads, hw >= 2 ? 2 : 1);
}

TEST(Plan, OutcomesAreValuesAndRender) {
  Mission m = mission_with_radius(5);
  m.scenario.obstacles = {Circle{{-30, 0}, 2}};  // the target inside a crater
  const PlanResult r = plan(m);
  EXPECT_EQ(r.status, PlanStatus::kNoSite);
  EXPECT_EQ(r.chosen(), nullptr);
  const std::string j = to_json(m, r);
  EXPECT_NE(j.find("\"status\": \"no_site\""), std::string::npos);
  EXPECT_NE(j.find("\"outcome\": \"target_inside_obstacle\""), std::string::npos);
  EXPECT_NE(map_svg(m, r).find("no_site"), std::string::npos);
  EXPECT_NE(to_geojson(m, r).find("\"status\":\"no_site\""), std::string::npos);
}

// A recentred footprint (footprint.hpp: its centre is not the lander's ground point): the map
// figure frames the contour about its own centre and marks that centre; the GeoJSON says so.
TEST(Reports, ARecentredFootprintShowsItsCentre) {
  Mission m = mission_with_radius(5);
  PlanResult r = plan(m);
  ASSERT_EQ(r.status, PlanStatus::kChosen);
  Footprint fp;
  fp.status = FootprintStatus::kSolved;
  fp.recentred = true;
  fp.center_km = {12, 40};  // beyond every other thing on the map (x in [-30, 5], y in [-5, 5])
  fp.center_offset_m = {12000, 40000};
  fp.speed = 80;
  fp.contour = Contour::circle(fp.center_km, 4);
  fp.ahead_km = fp.behind_km = fp.across_km = 4;
  r.footprint = fp;
  r.contour = fp.contour;
  const std::string svg = map_svg(m, r);
  EXPECT_NE(svg.find("footprint centre (12.0000, 40.0000) km"), std::string::npos);
  EXPECT_NE(svg.find(">footprint centre</text>"), std::string::npos);  // in the legend too
  // The y axis reaches the contour's top (44 km): a tick at 40 or above.
  EXPECT_NE(svg.find("text-anchor=\"end\">40</text>"), std::string::npos);
  const std::string gj = to_geojson(m, r);
  EXPECT_NE(gj.find("\"kind\":\"footprint_center\""), std::string::npos);
  EXPECT_NE(gj.find("\"recentred\":true"), std::string::npos);
  // Whole measures stay real numbers, so that a GIS types the fields Real on every run.
  EXPECT_NE(gj.find("\"ahead_km\":4.0,"), std::string::npos);
  EXPECT_NE(gj.find("\"speed_m_s\":80.0,"), std::string::npos);
  EXPECT_NE(gj.find("\"radius_km\":4.0}"), std::string::npos);
  r.footprint->recentred = false;  // a footprint about the ground point has no centre marker
  EXPECT_EQ(map_svg(m, r).find("footprint centre"), std::string::npos);
  EXPECT_EQ(to_geojson(m, r).find("footprint_center"), std::string::npos);
}

// A moving lander's map shows its horizontal velocity: an arrow from the ground point along it
// (40 px), the speed at its tip, the full velocity in its tooltip, and a legend entry. A lander
// at rest, or moving only vertically, has none.
TEST(Reports, AMovingLandersVelocityIsAnArrow) {
  Mission m = mission_with_radius(5);
  const PlanResult r = plan(m);
  ASSERT_EQ(r.status, PlanStatus::kChosen);
  EXPECT_EQ(map_svg(m, r).find("lander velocity"), std::string::npos);
  m.scenario.lander_velocity = {0.0, 0.0, -20.0};
  EXPECT_EQ(map_svg(m, r).find("lander velocity"), std::string::npos);
  m.scenario.lander_velocity = {-24.0, 18.0, 0.0};  // 30 m/s toward 143.13 deg
  const std::string svg = map_svg(m, r);
  EXPECT_NE(svg.find("<title>lander velocity: 30.0 m/s toward 143.1 deg</title>"), std::string::npos);
  EXPECT_NE(svg.find(">lander velocity</text>"), std::string::npos);  // the legend
  EXPECT_NE(svg.find(">30.0 m/s</text>"), std::string::npos);
  // The shaft runs from the lander's dot toward the velocity: -0.8 px east and -0.6 px north (up
  // the screen) per px, 31 px to the head's base.
  const auto dot = svg.find("r=\"3.5\" fill=\"#1f4e9e\"");
  ASSERT_NE(dot, std::string::npos);
  const auto cx = svg.rfind("cx=\"", dot), cy = svg.rfind("cy=\"", dot);
  const double X = std::stod(svg.substr(cx + 4)), Y = std::stod(svg.substr(cy + 4));
  const auto line = svg.find("<line x1=\"", svg.find("<title>lander velocity"));
  ASSERT_NE(line, std::string::npos);
  auto attr = [&](const char* name) { return std::stod(svg.substr(svg.find(name, line) + std::strlen(name))); };
  EXPECT_NEAR(attr("x1=\""), X, 0.01);
  EXPECT_NEAR(attr("y1=\""), Y, 0.01);
  EXPECT_NEAR(attr("x2=\""), X - 0.8 * 31, 0.01);
  EXPECT_NEAR(attr("y2=\""), Y - 0.6 * 31, 0.01);
  // The tooltip names a vertical motion only when there is one, in the summary's words (it always
  // said ", 0.0 m/s up").
  m.scenario.lander_velocity = {-24.0, 18.0, -5.0};
  EXPECT_NE(map_svg(m, r).find("<title>lander velocity: 30.0 m/s toward 143.1 deg, 5.0 m/s down</title>"),
            std::string::npos);
}

TEST(Reports, ACandidateIndexGivesWayToASiteLabel) {
  // Candidate 0 (east, on the circle of 5 km) has its index 14 px outside the circle. With the target
  // 0.4 km south of that candidate, the target's label (9 px right of its dot, 9 px up) lies over that
  // index: the index is left out, and the target's label drawn. Moved back, the index is drawn again.
  Mission m = mission_with_radius(5);
  const PlanResult r = plan(m);
  ASSERT_EQ(r.status, PlanStatus::kChosen);
  const std::string index0 = "font-size=\"11\" paint-order=\"stroke\" stroke=\"white\" stroke-width=\"3\" "
                             "stroke-linejoin=\"round\">0</text>";
  const std::string target = "stroke-linejoin=\"round\">target</text>";
  std::string svg = map_svg(m, r);
  EXPECT_NE(svg.find(index0), std::string::npos);
  EXPECT_NE(svg.find(target), std::string::npos);
  m.scenario.target = {5, -0.4};
  svg = map_svg(m, r);
  EXPECT_EQ(svg.find(index0), std::string::npos);
  EXPECT_NE(svg.find(target), std::string::npos);
  m.scenario.target = {5, -3};  // well below it
  EXPECT_NE(map_svg(m, r).find(index0), std::string::npos);
}

// Candidate dots shrink where they crowd, so that the contour under them shows: 2.6 px where their
// neighbours are far, 0.4 of the gap to the nearer one where closer, 1 px at least. Checked on the
// dots' own positions in the figure.
// The chosen and the refined site's labels stand on the sides of their marks away from each other.
// With the refined site up and right of the chosen one, "chosen site 15" stood (up and right of
// its dot) beside the refined ring, and "refined" (down and left of the ring) beside the chosen dot.
TEST(Reports, TheChosenAndRefinedLabelsStandAwayFromEachOther) {
  Mission m = mission_with_radius(10.59);
  m.scenario.target = {-30, 20};
  m.scenario.obstacles.clear();
  const PlanResult r = plan(m);
  ASSERT_EQ(r.status, PlanStatus::kChosen);
  ASSERT_TRUE(r.decision->refined);
  ASSERT_EQ(r.chosen()->index, 15);  // at 150 deg; the refined site at 146.3 deg, up and right of it
  const std::string svg = map_svg(m, r);
  // A mark's centre, and a label's box by the figure's own rule (0.6 em a character, 0.85 em above
  // the baseline, 0.2 em below).
  auto number_after = [&](std::size_t at, const std::string& key) {
    const auto p = svg.find(key, at);
    EXPECT_NE(p, std::string::npos) << key;
    return std::stod(svg.substr(p + key.size()));
  };
  auto centre = [&](const std::string& r_attr) {
    const auto at = svg.rfind("<circle cx=\"", svg.find(r_attr));
    return std::array<double, 2>{number_after(at, "cx=\""), number_after(at, "cy=\"")};
  };
  struct B { double x0, y0, x1, y1; };
  auto label_box = [&](const std::string& text) {
    const auto end = svg.find(">" + text + "</text>");
    EXPECT_NE(end, std::string::npos) << text;
    const auto at = svg.rfind("<text x=\"", end);
    const double x = number_after(at, "x=\""), y = number_after(at, "y=\""), w = 0.6 * 13 * static_cast<double>(text.size());
    const bool end_anchor = svg.compare(svg.find("text-anchor=\"", at) + 13, 3, "end") == 0;
    const double left = end_anchor ? x - w : x;
    return B{left, y - 0.85 * 13, left + w, y + 0.2 * 13};
  };
  auto overlaps = [](B a, B b) { return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1; };
  const auto chosen = centre("r=\"5.5\" fill=\"#e6007e\""), refined = centre("r=\"7.5\"");
  ASSERT_GT(refined[0], chosen[0]);  // right of it on the figure
  ASSERT_LT(refined[1], chosen[1]);  // and above
  const B ring{refined[0] - 10.5, refined[1] - 10.5, refined[0] + 10.5, refined[1] + 10.5};
  const B dot{chosen[0] - 8, chosen[1] - 8, chosen[0] + 8, chosen[1] + 8};
  const B chosen_label = label_box("chosen site 15"), refined_label = label_box("refined");
  EXPECT_FALSE(overlaps(chosen_label, ring));
  EXPECT_FALSE(overlaps(refined_label, dot));
  EXPECT_LT(chosen_label.x1, chosen[0]);   // left of its dot: away from the refined site
  EXPECT_GT(refined_label.x0, refined[0]);  // right of its ring
}

TEST(Reports, CandidateDotsShrinkWhereTheyCrowd) {
  struct Dot {
    double x, y, r;
  };
  auto dots = [](const std::string& svg) {
    std::vector<Dot> out;
    auto attr = [&](std::size_t at, const char* name) {
      const auto p = svg.rfind(std::string(" ") + name + "=\"", at) + std::strlen(name) + 3;
      return std::stod(svg.substr(p, svg.find('"', p) - p));
    };
    for (auto at = svg.find("<title>candidate "); at != std::string::npos; at = svg.find("<title>candidate ", at + 1))
      out.push_back({attr(at, "cx"), attr(at, "cy"), attr(at, "r")});
    return out;
  };
  Mission m = mission_with_radius(5);
  for (int k : {8, 360}) {  // 3.8 km apart (about 80 px), and 87 m (under 2 px)
    m.scenario.candidates = k;
    const std::vector<Dot> d = dots(map_svg(m, plan(m)));
    ASSERT_EQ(d.size(), static_cast<std::size_t>(k));
    for (std::size_t i = 0; i < d.size(); ++i) {
      const Dot &p = d[(i + d.size() - 1) % d.size()], &q = d[(i + 1) % d.size()];
      const double gap = std::min(std::hypot(d[i].x - p.x, d[i].y - p.y), std::hypot(d[i].x - q.x, d[i].y - q.y));
      EXPECT_NEAR(d[i].r, std::clamp(0.4 * gap, 1.0, 2.6), 0.06) << k << " candidates, dot " << i;
    }
    EXPECT_EQ(d[0].r, k == 8 ? 2.6 : 1.0);
  }
}

TEST(Plan, CancelledBeforeItStarts) {
  Mission m = mission_with_radius(5);
  m.options.cancel = [] { return true; };
  EXPECT_EQ(plan(m).status, PlanStatus::kCancelled);
  m.options.cancel = [n = 0]() mutable { return ++n > 1; };  // during the planner
  EXPECT_EQ(plan(m).status, PlanStatus::kCancelled);
}

TEST(Reports, UnfinishedResultsAreTypedErrorsNotCrashes) {
  const Mission m = mission_with_radius(5);
  const PlanResult empty;
  EXPECT_THROW(to_json(m, empty), InvalidParameter);
  EXPECT_THROW(map_svg(m, empty), InvalidParameter);
  EXPECT_THROW(to_geojson(m, empty), InvalidParameter);
  EXPECT_THROW(trajectory_csv(ReachResult{}), InvalidParameter);
  EXPECT_THROW(trajectory_svg(ReachResult{}, VehicleParams{}), InvalidParameter);
  PlanResult partial = plan(m);
  partial.decision->best = 99;  // not a candidate
  EXPECT_THROW(to_json(m, partial), InvalidParameter);
  partial = plan(m);
  partial.decision.reset();
  EXPECT_THROW(map_svg(m, partial), InvalidParameter);
  partial = plan(m);
  partial.decision->candidates[0].obstacle = 7;  // the mission has one obstacle
  EXPECT_THROW(to_geojson(m, partial), InvalidParameter);
  partial = plan(m);
  partial.status = PlanStatus::kReachFailed;  // without a reach
  EXPECT_THROW(to_json(m, partial), InvalidParameter);
}

TEST(Docs, TheVehicleTableMatchesTheLibrary) {
  // docs/scenario-format.md documents every field of kVehicleFields with its unit and default.
  std::ifstream in(std::string(LUNARSITE_SOURCE_DIR) + "/docs/scenario-format.md");
  ASSERT_TRUE(in) << "docs/scenario-format.md";
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  const VehicleParams defaults;
  for (const VehicleField& f : kVehicleFields) {
    const std::string head = "| `" + std::string(f.key) + "` | " + f.unit + " | ";
    const auto at = doc.find(head);
    ASSERT_NE(at, std::string::npos) << f.key << " is not documented with unit " << f.unit;
    if (std::string(f.key) == "g0") continue;  // "= g"
    const double documented = std::stod(doc.substr(at + head.size()));
    EXPECT_NEAR(documented, defaults.*f.member / f.to_si, 1e-9) << f.key;
  }
}

TEST(PreparedMap, ManyQueriesOnOneMapGiveTheAnswersOfSeparateCalls) {
  const SiteQuery base = paper_like();
  const PreparedMap map(base.obstacles, 0.0, {0, 0}, 200.0);
  EXPECT_EQ(map.obstacles().size(), base.obstacles.size());
  for (double r : {8.0, 11.01, 14.0}) {
    SiteQuery q = base;
    q.contour = Contour::circle({1.5, -2}, r);
    q.target = {-68, 50 + r};
    SiteQuery on_map = q;
    on_map.obstacles.clear();
    const SiteDecision a = decide_site(map, on_map), b = decide_site(q);
    ASSERT_EQ(a.outcome, b.outcome);
    ASSERT_TRUE(a.best && b.best);
    EXPECT_EQ(*a.best, *b.best) << r;
    EXPECT_NEAR(a.best_path.length, b.best_path.length, 1e-9) << r;
    for (std::size_t k = 0; k < a.candidates.size(); ++k) EXPECT_EQ(a.candidates[k].status, b.candidates[k].status);
  }
}

TEST(PreparedMap, QueriesThatDoNotFitAreRefused) {
  const SiteQuery base = paper_like();
  const PreparedMap map(base.obstacles, 0.5, {0, 0}, 100.0);
  SiteQuery q = base;
  EXPECT_THROW(decide_site(map, q), InvalidParameter);  // obstacles given twice
  q.obstacles.clear();
  EXPECT_THROW(decide_site(map, q), InvalidParameter);  // clearance 0 != 0.5
  q.options.clearance = 0.5;
  EXPECT_NO_THROW(decide_site(map, q));
  q.target = {5000, 0};
  EXPECT_FALSE(map.covers(q.contour, q.target));
  EXPECT_THROW(decide_site(map, q), InvalidParameter);  // beyond the prepared extent
}

// A scenario built or edited in code is checked before any solve: a lander off the map, terrain
// sources never read (the plan went on without their obstacles until 24 December), and a frame
// and a projection that do not go together each name their field.
namespace {
struct FakeProjection final : MapProjection {
  MapFrame f;
  explicit FakeProjection(MapFrame fr) : f(fr) {}
  const MapFrame& frame() const override { return f; }
  Vec2 to_map(GeoPoint) const override { return {0, 0}; }
  GeoPoint to_geo(Vec2) const override { return {}; }
  std::string crs_wkt() const override { return ""; }
  std::string proj_string() const override { return ""; }
};
}  // namespace

TEST(Plan, AScenarioEditedInCodeIsCheckedBeforeAnySolve) {
  auto field_of = [](const Mission& m) -> std::string {
    try {
      plan(m);
    } catch (const InvalidParameter& e) {
      return e.field() + ": " + e.what();
    }
    return "(planned)";
  };
  Mission ok;
  ok.scenario.lander = {0, 0}, ok.scenario.target = {5, 5}, ok.scenario.radius = 3.0, ok.scenario.candidates = 8;
  ASSERT_EQ(field_of(ok), "(planned)");
  Mission m = ok;
  m.scenario.lander.y = std::numeric_limits<double>::infinity();
  EXPECT_EQ(field_of(m).rfind("lander: ", 0), 0u) << field_of(m);
  m = ok;
  m.scenario.terrain.dem = DemSource{};
  EXPECT_EQ(field_of(m).rfind("terrain: ", 0), 0u) << field_of(m);
  EXPECT_NE(field_of(m).find("have not been read"), std::string::npos) << field_of(m);
  m = ok;
  m.scenario.terrain.craters.emplace_back();
  EXPECT_EQ(field_of(m).rfind("terrain: ", 0), 0u) << field_of(m);
  m = ok;
  m.scenario.frame = MapFrame{-85, 30};
  EXPECT_NE(field_of(m).find("projection: invalid parameter 'projection': is missing"), std::string::npos) << field_of(m);
  m.scenario.projection = std::make_shared<FakeProjection>(MapFrame{-85, 31});
  EXPECT_NE(field_of(m).find("centred elsewhere"), std::string::npos) << field_of(m);
  m.scenario.projection = std::make_shared<FakeProjection>(MapFrame{-85, 30 - 360});  // the same meridian
  EXPECT_EQ(field_of(m), "(planned)");
  m.scenario.frame.reset();
  EXPECT_NE(field_of(m).find("is set without the scenario's frame"), std::string::npos) << field_of(m);
}

// What the decision would refuse is refused before the reach solve, named as the mission's fields:
// candidates 0, a NaN target or clearance, a bad obstacle were found only once the reach (or a
// moving lander's footprint, tens of seconds) was solved, and a scenario's NaN radius was named
// 'options.radius_km'.
TEST(Plan, BadDecisionDataIsRefusedBeforeTheReachSolve) {
  std::vector<std::string> stages;
  Mission ok;
  ok.scenario.lander = {0, 0}, ok.scenario.target = {30, 5}, ok.scenario.candidates = 8;
  ok.scenario.lander_velocity = {30, 0, 0};  // a footprint to solve first
  ok.options.progress = [&](const std::string& stage, const std::string&) { stages.push_back(stage); };
  auto refused = [&](const Mission& m) -> std::string {
    stages.clear();
    try {
      plan(m);
    } catch (const InvalidParameter& e) {
      return (stages.empty() ? "" : "after a solve: ") + e.field();
    } catch (const InvalidObstacle& e) {
      return (stages.empty() ? "" : "after a solve: ") + std::string("obstacle ") + std::to_string(e.index());
    }
    return "(planned)";
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Mission m = ok;
  m.scenario.candidates = 0;
  EXPECT_EQ(refused(m), "candidates");
  m = ok, m.options.candidates = kMaxCandidates + 1;
  EXPECT_EQ(refused(m), "options.candidates");
  m = ok, m.scenario.target = {nan, 0};
  EXPECT_EQ(refused(m), "target");
  m = ok, m.scenario.target = {2e9, 0};
  EXPECT_EQ(refused(m), "target");
  m = ok, m.scenario.clearance = nan;
  EXPECT_EQ(refused(m), "clearance");
  m = ok, m.options.clearance_km = -1.0;
  EXPECT_EQ(refused(m), "options.clearance_km");
  m = ok, m.scenario.obstacles = {Circle{{5, 5}, 1}, Polygon{{{0, 0}, {1, 0}, {2, 0}}}};
  EXPECT_EQ(refused(m), "obstacle 1");
  m = ok, m.scenario.lander_velocity = {0, 0, 0};  // at rest: the radius is checked as the scenario's
  m.scenario.radius = nan;
  EXPECT_EQ(refused(m), "radius");
  m.scenario.radius = 5.0, m.options.radius_km = -2.0;
  EXPECT_EQ(refused(m), "options.radius_km");
  m.options.radius_km.reset();
  EXPECT_EQ(refused(m), "(planned)");
  EXPECT_EQ(std::count(stages.begin(), stages.end(), "reach"), 0);  // a given radius: no solve
}

// The reach's scales, time bounds and first guess follow h0, and below 1 m they fail: at 1e-12 m
// the reach "converged" on 3e-26 m (this lander hops 14 km from 1 m up), at 1e-300 m its best
// estimate was negative and the plan ended in an internal error. Such a vehicle is refused, and
// a lander 1 m up solves the hop.
TEST(Plan, AVehicleBelowOneMetreIsRefusedAndOneMetreUpHops) {
  for (const double h0 : {1e-300, 1e-12, 0.5}) {
    char text[200];
    std::snprintf(text, sizeof text, "lander: {position: [0, 0]}\ntarget: [-30, 0]\nreachable: {candidates: 12}\n"
                  "vehicle: {h0: %.17g}\n", h0);
    try {
      parse_scenario(text, "low");
      ADD_FAILURE() << h0 << " was not refused by the scenario";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.line(), 4);
      EXPECT_EQ(e.key(), "vehicle.h0");
      EXPECT_NE(std::string(e.what()).find("at least 1 m"), std::string::npos) << e.what();
    }
    Mission m = mission_with_radius(5);
    m.scenario.vehicle.h0 = h0;
    m.options.solve_reach = true;
    try {
      plan(m);
      ADD_FAILURE() << h0 << " was not refused by plan()";
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.field(), "h0");
      EXPECT_NE(std::string(e.what()).find("at least 1 m"), std::string::npos) << e.what();
    }
  }
  Mission m;
  m.scenario = parse_scenario("lander: {position: [0, 0]}\ntarget: [-30, 0]\nreachable: {candidates: 12}\n"
                              "vehicle: {h0: 1.0}\n", "hop");
  m.options.reach.solve.mesh.max_refinements = 0;  // the first mesh is enough to see the hop
  const PlanResult r = plan(m);
  ASSERT_TRUE(r.reach);
  EXPECT_EQ(r.reach->status, ReachStatus::kMeshBudgetExhausted);
  EXPECT_GT(r.reach->x_max, 10e3);  // 12.6 km on the first mesh, 14.5 km refined
  EXPECT_EQ(r.status, PlanStatus::kChosenUnconverged);
}

// The scenario and the dispersion spec share their YAML rules (src/yaml_input.hpp): one document,
// duplicate keys named with the first one's line, numbers that are numbers. The spec used to take
// the first of two documents silently.
TEST(InputFiles, TheDispersionSpecAndTheScenarioReadAlike) {
  auto error = [](auto&& parse) {
    try {
      parse();
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string spec = "seed: 1\ncases: 4\nvariables:\n  m0: {normal: {mean: 400.0, sd: 4.0}}\n";
  EXPECT_EQ(parse_dispersions(spec, "s.yaml").cases, 4);
  EXPECT_EQ(error([&] { parse_dispersions(spec + "---\nseed: 2\n", "s.yaml"); }),
            "s.yaml:5:1: a second YAML document, or text the first one does not take: a dispersion spec holds exactly "
            "one document");
  EXPECT_EQ(error([&] { parse_dispersions("seed: 1\ncases: 4\nseed: 2\nvariables: {}\n", "s.yaml"); }),
            "s.yaml:3:1: 'seed': duplicate key (first given on line 1)");
  EXPECT_EQ(error([&] { parse_dispersions("seed: 1\ncases: !!str 4\nvariables: {}\n", "s.yaml"); }),
            "s.yaml:2:8: 'cases': must be a number, got the string !!str 4");
  // The seed: decimal, or hexadecimal after 0x. 017 was read as octal 15.
  auto seed = [](const std::string& v) {
    return parse_dispersions("seed: " + v + "\ncases: 1\nvariables: {}\n", "s.yaml").seed;
  };
  EXPECT_EQ(seed("17"), 17u);
  EXPECT_EQ(seed("0x11"), 17u);
  EXPECT_EQ(seed("0"), 0u);
  EXPECT_EQ(seed("18446744073709551615"), 18446744073709551615u);
  for (const char* bad : {"017", "00", "0x-5", "-1", "+5", "0x", "1e3", "18446744073709551616", "!!str 5", "'5'"})
    EXPECT_EQ(error([&] { seed(bad); }), "s.yaml:1:7: 'seed': must be a whole number from 0 to 2^64-1, in decimal "
                                         "without a leading zero or in hexadecimal after 0x") << bad;
  const std::string scenario = "lander: {position: [0, 0]}\ntarget: [-30, 0]\nreachable: {radius: !!float 10, candidates: !!int 12}\n";
  EXPECT_EQ(parse_scenario(scenario, "m.yaml").radius, 10.0);
  EXPECT_EQ(error([&] { parse_scenario(scenario + "---\n", "m.yaml"); }),
            "m.yaml:4:1: a second YAML document, or text the first one does not take: a scenario file holds exactly one "
            "document");
  EXPECT_EQ(error([&] { parse_scenario("lander: {position: [0, !m 0]}\ntarget: [-30, 0]\nreachable: {}\n", "m.yaml"); }),
            "m.yaml:1:24: 'lander.position[1]': must be a number, got a value tagged !m");
  // A value repeated through aliases: yaml-cpp gives each use the anchor's position, and the message says so.
  EXPECT_EQ(error([&] {
              parse_scenario("lander: {position: [0, 0]}\ntarget: [-30, 0]\nreachable: {candidates: 4}\n"
                             "obstacles:\n  - circle: &c {center: [-20, 0], radius: 2.0}\n  - *c\n  - *c\n", "m.yaml");
            }),
            "m.yaml:5:13: 'obstacles[1]': must be one of {circle: {...}} or {polygon: [...]} (the value anchored here, "
            "which aliases repeat on lines 6 and 7: the key names the use)");
  EXPECT_EQ(parse_scenario("lander: {position: &p [0, 0]}\ntarget: [-30, 0]\nreachable: {candidates: 4}\n"
                           "obstacles:\n  - circle: {center: *p, radius: 1.0}\n", "m.yaml").obstacles.size(), 1u);
  EXPECT_EQ(error([&] { parse_dispersions("seed: &s 1\ncases: 4\nvariables: {m0: {normal: {mean: 1, sd: *s}}}\n"
                                          "x: *s\n", "s.yaml"); }),
            "s.yaml:4:1: 'x': unknown key (allowed: cases, seed, variables)");
}
