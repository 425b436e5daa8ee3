#include "lunarsite/decision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "geometry/obstacle_set.hpp"
#include "graph/visibility_graph.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/geometry/tolerance.hpp"

namespace lunarsite {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

Path reversed_path(const Path& p) {
  Path r;
  r.length = p.length;
  for (auto it = p.pieces.rbegin(); it != p.pieces.rend(); ++it) r.pieces.push_back(reversed(*it));
  return r;
}

double map_extent(const SiteQuery& q) {
  double e = std::max({std::abs(q.lander.x), std::abs(q.lander.y), std::abs(q.target.x), std::abs(q.target.y)});
  e = std::max(e, std::max(std::abs(q.lander.x), std::abs(q.lander.y)) + q.radius);
  for (const Obstacle& o : q.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) {
      e = std::max(e, std::max(std::abs(c->center.x), std::abs(c->center.y)) + c->radius);
    } else {
      for (const Vec2& v : std::get<Polygon>(o).vertices) e = std::max({e, std::abs(v.x), std::abs(v.y)});
    }
  }
  return e + q.options.clearance;
}
}  // namespace

const char* to_string(SiteOutcome o) {
  switch (o) {
    case SiteOutcome::kChosen: return "chosen";
    case SiteOutcome::kTargetInsideObstacle: return "target_inside_obstacle";
    case SiteOutcome::kTargetEnclosed: return "target_enclosed";
    case SiteOutcome::kNoFeasibleCandidate: return "no_feasible_candidate";
    case SiteOutcome::kNoReachableCandidate: return "no_reachable_candidate";
  }
  return "unknown";
}

Vec2 candidate_position(Vec2 lander, double radius, int k, int count) {
  const double a = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(count);
  return lander + radius * unit(a);
}

std::optional<Path> shortest_path(const std::vector<Obstacle>& obstacles, Vec2 from, Vec2 to,
                                  const PlannerOptions& options) {
  if (!finite(from)) throw InvalidParameter("from", "must be finite");
  if (!finite(to)) throw InvalidParameter("to", "must be finite");
  if (!std::isfinite(options.clearance) || options.clearance < 0.0)
    throw InvalidParameter("clearance", "must be a finite number >= 0");
  validate_obstacles(obstacles);
  SiteQuery q;
  q.lander = from, q.target = to, q.radius = 0.0, q.obstacles = obstacles, q.options = options;
  const geom::ObstacleSet obs(obstacles, options.clearance, Tolerance::for_extent(map_extent(q)));
  geom::QueryScratch s = obs.make_scratch();
  if (obs.strictly_inside(from, s) || obs.strictly_inside(to, s)) return std::nullopt;
  const graph::VisibilityGraph g(obs, {to, from}, {1, 1},
                                 graph::BuildLimits{options.max_graph_nodes, options.max_graph_edges, options.threads});
  const ShortestPaths sp = dijkstra(g.csr(), 0);
  if (!std::isfinite(sp.distance[1])) return std::nullopt;
  return reversed_path(g.path_to(sp, 1));
}

SiteDecision decide_site(const SiteQuery& q) {
  if (!finite(q.lander)) throw InvalidParameter("lander.position", "must be finite");
  if (!finite(q.target)) throw InvalidParameter("target", "must be finite");
  if (!std::isfinite(q.radius) || q.radius <= 0.0) throw InvalidParameter("reachable.radius", "must be a finite number > 0");
  if (q.candidates < 1 || q.candidates > 1'000'000)
    throw InvalidParameter("reachable.candidates", "must be between 1 and 1000000");
  if (!std::isfinite(q.options.clearance) || q.options.clearance < 0.0)
    throw InvalidParameter("clearance", "must be a finite number >= 0");
  validate_obstacles(q.obstacles);

  SiteDecision out;
  auto t0 = Clock::now();
  const Tolerance tol = Tolerance::for_extent(map_extent(q));
  const geom::ObstacleSet obs(q.obstacles, q.options.clearance, tol);
  geom::QueryScratch s = obs.make_scratch();
  out.stats.obstacle_pieces = obs.size();
  out.stats.tolerance_km = tol.abs;

  // Candidates: free unless inside or on an (inflated) obstacle.
  std::vector<Vec2> points{q.target};
  const geom::Box& b = obs.bounds();
  const double span = std::max({b.x1 - b.x0, b.y1 - b.y0, 1.0});
  points.push_back(Vec2{std::max(b.x1, q.target.x) + span, std::max(b.y1, q.target.y) + span});  // escape point
  std::vector<char> free{1, 1};
  std::vector<std::uint32_t> cand_node(static_cast<std::size_t>(q.candidates), 0);
  bool any_feasible = false;
  for (int k = 0; k < q.candidates; ++k) {
    Candidate c;
    c.index = k;
    c.bearing_deg = 360.0 * k / q.candidates;
    c.position = candidate_position(q.lander, q.radius, k, q.candidates);
    c.path_length = kInf;
    if (const auto hit = obs.inside_or_on(c.position, s)) {
      c.status = CandidateStatus::kInsideObstacle;
      c.obstacle = obs.piece(*hit).source;
    } else {
      c.status = CandidateStatus::kUnreachable;  // until the search finds a path
      any_feasible = true;
      cand_node[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(points.size());
      points.push_back(c.position);
      free.push_back(1);
    }
    out.candidates.push_back(c);
  }
  if (const auto hit = obs.strictly_inside(q.target, s)) {
    out.outcome = SiteOutcome::kTargetInsideObstacle;
    out.target_obstacle = obs.piece(*hit).source;
    out.reason = "the target lies inside obstacle #" + std::to_string(*out.target_obstacle);
    free[0] = 0;
  }
  out.stats.prepare_seconds = since(t0);
  if (out.outcome == SiteOutcome::kTargetInsideObstacle) return out;
  if (!any_feasible) {
    out.outcome = SiteOutcome::kNoFeasibleCandidate;
    out.reason = "every candidate lies on an obstacle";
    return out;
  }

  t0 = Clock::now();
  const graph::VisibilityGraph g(obs, points, free,
                                 graph::BuildLimits{q.options.max_graph_nodes, q.options.max_graph_edges, q.options.threads});
  out.stats.build_seconds = since(t0);
  out.stats.graph_nodes = g.nodes().size();
  out.stats.graph_edges = g.edge_count();
  out.stats.segment_tests = g.segment_tests();
  if (q.options.export_graph) out.graph_edges = g.edge_geometry(1);  // without the escape point

  t0 = Clock::now();
  const ShortestPaths sp = dijkstra(g.csr(), 0);
  double best_len = kInf;
  for (Candidate& c : out.candidates) {
    if (c.status == CandidateStatus::kInsideObstacle) continue;
    const double d = sp.distance[cand_node[static_cast<std::size_t>(c.index)]];
    if (!std::isfinite(d)) continue;
    c.status = CandidateStatus::kReachable;
    c.path_length = d;
    if (d < best_len) best_len = d, out.best = c.index;
  }
  out.stats.search_seconds = since(t0);
  if (!out.best) {
    const bool enclosed = !std::isfinite(sp.distance[1]);
    out.outcome = enclosed ? SiteOutcome::kTargetEnclosed : SiteOutcome::kNoReachableCandidate;
    out.reason = enclosed ? "obstacles enclose the target: no path leaves it"
                          : "no free candidate connects to the target";
    return out;
  }
  out.outcome = SiteOutcome::kChosen;
  out.reason = "shortest rover path among reachable candidates";
  out.best_path = reversed_path(g.path_to(sp, cand_node[static_cast<std::size_t>(*out.best)]));

  if (q.options.refine_site) {
    // Minimise L(bearing) on [b_k - step, b_k + step]: a dense scan, then golden-section
    // search around the best sample. L is continuous; the result is never worse than b_k.
    t0 = Clock::now();
    const double step = 2.0 * kPi / q.candidates;
    const double a_k = step * (*out.best);
    auto L = [&](double a) {
      const Vec2 p = q.lander + q.radius * unit(a);
      if (obs.inside_or_on(p, s)) return kInf;
      return g.distance_to_point(sp, p, nullptr, s);
    };
    const int n_scan = 40;
    double best_a = a_k, best_v = best_len;
    std::vector<double> vals(n_scan + 1);
    for (int i = 0; i <= n_scan; ++i) {
      const double a = a_k - step + 2.0 * step * i / n_scan;
      vals[static_cast<std::size_t>(i)] = L(a);
      if (vals[static_cast<std::size_t>(i)] < best_v) best_v = vals[static_cast<std::size_t>(i)], best_a = a;
    }
    double lo = best_a - 2.0 * step / n_scan, hi = best_a + 2.0 * step / n_scan;
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo), f1 = L(x1), f2 = L(x2);
    for (int it = 0; it < 200 && (hi - lo) > 1e-13; ++it) {
      if (f1 <= f2) {
        hi = x2, x2 = x1, f2 = f1, x1 = hi - gr * (hi - lo), f1 = L(x1);
      } else {
        lo = x1, x1 = x2, f1 = f2, x2 = lo + gr * (hi - lo), f2 = L(x2);
      }
    }
    for (const auto& [a, v] : {std::pair{x1, f1}, std::pair{x2, f2}})
      if (v < best_v) best_v = v, best_a = a;
    RefinedSite r;
    r.bearing_deg = best_a * 180.0 / kPi;
    r.position = q.lander + q.radius * unit(best_a);
    Path p;
    if (best_a == a_k) {
      p = g.path_to(sp, cand_node[static_cast<std::size_t>(*out.best)]);
    } else {
      g.distance_to_point(sp, r.position, &p, s);
    }
    r.path = reversed_path(p);
    r.path_length = p.length;
    out.refined = std::move(r);
    out.stats.refine_seconds = since(t0);
  }
  return out;
}

}  // namespace lunarsite
