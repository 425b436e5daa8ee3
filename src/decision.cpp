#include "lunarsite/decision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "geometry/obstacle_set.hpp"
#include "graph/visibility_graph.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/geometry/tolerance.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;
using graph::PointRole;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

void poll(const PlannerOptions& o) {
  if (o.cancel && o.cancel()) throw Cancelled();
}

void check_coordinate(Vec2 p, const char* field) {
  if (!finite(p)) throw InvalidParameter(field, "must be finite");
  if (std::max(std::abs(p.x), std::abs(p.y)) > Tolerance::kMaxCoordinateKm)
    throw InvalidParameter(field, "lies beyond the documented bound of 1e9 km from the map's origin");
}

void check_obstacles(const std::vector<Obstacle>& obstacles) {
  validate_obstacles(obstacles);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const double m = Tolerance::kMaxCoordinateKm;
    bool ok = true;
    if (const auto* c = std::get_if<Circle>(&obstacles[i])) {
      ok = std::abs(c->center.x) + c->radius <= m && std::abs(c->center.y) + c->radius <= m;
    } else {
      for (Vec2 v : std::get<Polygon>(obstacles[i]).vertices) ok = ok && std::max(std::abs(v.x), std::abs(v.y)) <= m;
    }
    if (!ok) throw InvalidObstacle(i, "lies beyond the documented bound of 1e9 km from the map's origin");
  }
}

// The query in a frame centred on `origin`: the tolerance then follows the map's size, not its
// offset, and the answer does not depend on where the map's origin is.
struct LocalFrame {
  Vec2 origin;
  Vec2 in(Vec2 p) const { return p - origin; }
  Vec2 out(Vec2 p) const { return p + origin; }
  Obstacle in(const Obstacle& o) const {
    if (const auto* c = std::get_if<Circle>(&o)) return Circle{in(c->center), c->radius};
    Polygon p = std::get<Polygon>(o);
    for (Vec2& v : p.vertices) v = in(v);
    return p;
  }
  PathPrimitive out(const PathPrimitive& p) const {
    if (const auto* s = std::get_if<PathSegment>(&p)) return PathSegment{out(s->from), out(s->to)};
    PathArc a = std::get<PathArc>(p);
    a.center = out(a.center);
    return a;
  }
  Path out(const Path& p) const {
    Path r;
    r.length = p.length;
    for (const auto& q : p.pieces) r.pieces.push_back(out(q));
    return r;
  }
};

Path reversed_path(const Path& p) {
  Path r;
  r.length = p.length;
  for (auto it = p.pieces.rbegin(); it != p.pieces.rend(); ++it) r.pieces.push_back(reversed(*it));
  return r;
}

double local_extent(const std::vector<Obstacle>& obstacles, std::initializer_list<Vec2> points, double reach,
                    double clearance) {
  double e = reach;
  for (Vec2 p : points) e = std::max({e, std::abs(p.x), std::abs(p.y)});
  for (const Obstacle& o : obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) {
      e = std::max(e, std::max(std::abs(c->center.x), std::abs(c->center.y)) + c->radius);
    } else {
      for (const Vec2& v : std::get<Polygon>(o).vertices) e = std::max({e, std::abs(v.x), std::abs(v.y)});
    }
  }
  return e + clearance;
}

std::vector<Obstacle> to_local(const LocalFrame& f, const std::vector<Obstacle>& obstacles) {
  std::vector<Obstacle> out;
  out.reserve(obstacles.size());
  for (const Obstacle& o : obstacles) out.push_back(f.in(o));
  return out;
}

graph::BuildLimits limits_of(const PlannerOptions& o) {
  return graph::BuildLimits{o.max_graph_nodes, o.max_graph_edges, o.threads, o.cancel ? &o.cancel : nullptr};
}

// A query's target, candidate count and clearance.
void validate_scalars(const SiteQuery& q) {
  check_coordinate(q.target, "target");
  if (q.candidates < 1 || q.candidates > kMaxCandidates)
    throw InvalidParameter("candidates", "must be between 1 and " + std::to_string(kMaxCandidates));
  if (!std::isfinite(q.options.clearance) || q.options.clearance < 0.0)
    throw InvalidParameter("options.clearance", "must be a finite number >= 0");
}

// Everything of a query but its obstacles (PreparedMap checks those).
void validate_request(const SiteQuery& q) {
  if (!q.contour.valid()) throw InvalidParameter("contour", "must be a circle or polar contour with finite radii > 0 km");
  check_coordinate(q.contour.center(), "contour.center");
  if (q.contour.max_radius() > Tolerance::kMaxCoordinateKm)
    throw InvalidParameter("contour", "radius beyond the documented bound of 1e9 km");
  validate_scalars(q);
}

// Step 1, placement: candidate k at bearing 2 pi k / K on the contour; free unless inside or on
// an (inflated) obstacle. Free candidates become sink points of the graph.
struct Placement {
  std::vector<Vec2> points;  // 0: target, 1: escape point, then the free candidates
  std::vector<PointRole> roles;
  std::vector<std::uint32_t> node;  // by candidate index; 0 when on an obstacle
  bool any_free = false;
};

Placement place_candidates(const SiteQuery& q, const Contour& local, Vec2 target, const geom::ObstacleSet& obs,
                           geom::QueryScratch& s, std::vector<Candidate>& out) {
  Placement pl;
  const geom::Box& b = obs.bounds();
  const double span = std::max({b.x1 - b.x0, b.y1 - b.y0, 1.0});
  pl.points = {target, Vec2{std::max(b.x1, target.x) + span, std::max(b.y1, target.y) + span}};
  pl.roles = {PointRole::kHub, PointRole::kSink};
  pl.node.assign(static_cast<std::size_t>(q.candidates), 0);
  out.reserve(static_cast<std::size_t>(q.candidates));
  for (int k = 0; k < q.candidates; ++k) {
    if (k % 4096 == 0) poll(q.options);
    Candidate c;
    c.index = k;
    const double a = candidate_bearing(k, q.candidates);
    c.bearing_deg = 360.0 * k / q.candidates;  // exactly 360 k / K, as documented
    c.position = local.point_at(a);
    c.path_length = kInf;
    if (const auto hit = obs.inside_or_on(c.position, s)) {
      c.status = CandidateStatus::kInsideObstacle;
      c.obstacle = obs.piece(*hit).source;
    } else {
      c.status = CandidateStatus::kUnreachable;  // until the search finds a path
      pl.any_free = true;
      pl.node[static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(pl.points.size());
      pl.points.push_back(c.position);
      pl.roles.push_back(PointRole::kSink);
    }
    out.push_back(c);
  }
  return pl;
}

// Step 2, search: path lengths from the target; the best is the shortest, ties (within
// Tolerance::kTieRelative) to the lowest index.
void search(const ShortestPaths& sp, const Placement& pl, SiteDecision& out) {
  double best_len = kInf;
  for (Candidate& c : out.candidates) {
    if (c.status == CandidateStatus::kInsideObstacle) continue;
    const double d = sp.distance[pl.node[static_cast<std::size_t>(c.index)]];
    if (!std::isfinite(d)) continue;
    c.status = CandidateStatus::kReachable;
    c.path_length = d;
    if (Tolerance::shorter(d, best_len)) best_len = d, out.best = c.index;
  }
}

// Step 3, refinement: minimise L(bearing) along the contour on [b_k - step, b_k + step]: a
// dense scan, then golden-section search around the best sample. L is continuous; the
// result is never worse than candidate k.
RefinedSite refine(const SiteQuery& q, const Contour& local, const geom::ObstacleSet& obs,
                   const graph::VisibilityGraph& g, const ShortestPaths& sp, const Placement& pl, int best,
                   double best_len, geom::QueryScratch& s) {
  const double step = units::kTwoPi / q.candidates;
  const double a_k = candidate_bearing(best, q.candidates);
  auto L = [&](double a) {
    poll(q.options);
    const Vec2 p = local.point_at(a);
    if (obs.inside_or_on(p, s)) return kInf;
    return g.distance_to_point(sp, p, nullptr, s);
  };
  const int n_scan = 40;
  double best_a = a_k, best_v = best_len;
  for (int i = 0; i <= n_scan; ++i) {
    const double a = a_k - step + 2.0 * step * i / n_scan;
    const double v = L(a);
    if (Tolerance::shorter(v, best_v)) best_v = v, best_a = a;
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
    if (Tolerance::shorter(v, best_v)) best_v = v, best_a = a;
  RefinedSite r;
  r.bearing_deg = units::bearing_deg(best_a);
  r.position = local.point_at(best_a);
  Path p;
  if (best_a == a_k) {
    p = g.path_to(sp, pl.node[static_cast<std::size_t>(best)]);
  } else {
    g.distance_to_point(sp, r.position, &p, s);
  }
  r.path = reversed_path(p);
  r.path_length = p.length;
  return r;
}

// Results back in the caller's frame.
void to_world(const LocalFrame& f, SiteDecision& out) {
  for (Candidate& c : out.candidates) c.position = f.out(c.position);
  out.best_path = f.out(out.best_path);
  if (out.refined) out.refined->position = f.out(out.refined->position), out.refined->path = f.out(out.refined->path);
  for (PathPrimitive& e : out.graph_edges) e = f.out(e);
}

Contour local_contour(const Contour& c, const LocalFrame& f) {
  return c.with_center(f.in(c.center()));
}
}  // namespace

struct PreparedMap::Data {
  std::vector<Obstacle> obstacles;  // as given
  double clearance = 0.0;
  LocalFrame frame;
  double extent = 0.0;
  geom::ObstacleSet set;            // in the local frame
  Data(const std::vector<Obstacle>& obs, double c, LocalFrame f, double e, Tolerance tol)
      : obstacles(obs), clearance(c), frame(f), extent(e), set(to_local(f, obs), c, tol) {}
};

PreparedMap::PreparedMap(const std::vector<Obstacle>& obstacles, double clearance_km, Vec2 origin, double extent_km) {
  check_coordinate(origin, "origin");
  if (!std::isfinite(clearance_km) || clearance_km < 0.0)
    throw InvalidParameter("options.clearance", "must be a finite number >= 0");
  if (!std::isfinite(extent_km) || extent_km < 0.0) throw InvalidParameter("extent", "must be a finite number >= 0");
  check_obstacles(obstacles);
  const LocalFrame f{origin};
  const double extent = std::max(extent_km, local_extent(to_local(f, obstacles), {}, 0.0, clearance_km));
  data_ = std::make_shared<const Data>(obstacles, clearance_km, f, extent, Tolerance::for_extent(extent));
}
const std::vector<Obstacle>& PreparedMap::obstacles() const { return data_->obstacles; }
double PreparedMap::clearance_km() const { return data_->clearance; }
Vec2 PreparedMap::origin() const { return data_->frame.origin; }
double PreparedMap::extent_km() const { return data_->extent; }
double PreparedMap::tolerance_km() const { return data_->set.tolerance().abs; }
const std::vector<std::size_t>& PreparedMap::unresolved_obstacles() const { return data_->set.unresolved(); }
bool PreparedMap::covers(const Contour& contour, Vec2 target) const {
  const Vec2 c = data_->frame.in(contour.center()), t = data_->frame.in(target);
  const double reach = std::max(std::abs(c.x), std::abs(c.y)) + contour.max_radius();
  return reach <= data_->extent && std::max(std::abs(t.x), std::abs(t.y)) <= data_->extent;
}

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

double candidate_bearing(int k, int count) {
  return units::kTwoPi * static_cast<double>(k) / static_cast<double>(count);
}

std::optional<Path> shortest_path(const std::vector<Obstacle>& obstacles, Vec2 from, Vec2 to,
                                  const PlannerOptions& options) {
  check_coordinate(from, "from");
  check_coordinate(to, "to");
  if (!std::isfinite(options.clearance) || options.clearance < 0.0)
    throw InvalidParameter("options.clearance", "must be a finite number >= 0");
  const LocalFrame f{from};
  const Vec2 a{0.0, 0.0}, b = f.in(to);
  const PreparedMap map(obstacles, options.clearance, from, local_extent({}, {a, b}, 0.0, options.clearance));
  const geom::ObstacleSet& obs = map.data().set;
  geom::QueryScratch s = obs.make_scratch();
  if (obs.strictly_inside(a, s) || obs.strictly_inside(b, s)) return std::nullopt;
  const graph::VisibilityGraph g(obs, {b, a}, {PointRole::kHub, PointRole::kSink}, limits_of(options));
  poll(options);
  const ShortestPaths sp = dijkstra(g.csr(), 0);
  if (!std::isfinite(sp.distance[1])) return std::nullopt;
  return f.out(reversed_path(g.path_to(sp, 1)));
}

namespace {
SiteDecision decide_on(const PreparedMap& map, const SiteQuery& q);
}  // namespace

void validate_site_inputs(const SiteQuery& q) {
  validate_scalars(q);
  check_obstacles(q.obstacles);
}

SiteDecision decide_site(const SiteQuery& q) {
  validate_request(q);
  // The map's extent: the obstacles' own (PreparedMap adds it), the target's and the contour's.
  const LocalFrame f{q.contour.center()};
  const double extent = local_extent({}, {f.in(q.target)}, q.contour.max_radius(), q.options.clearance);
  return decide_on(PreparedMap(q.obstacles, q.options.clearance, f.origin, extent), q);
}

SiteDecision decide_site(const PreparedMap& map, const SiteQuery& q) {
  validate_request(q);
  if (!q.obstacles.empty()) throw InvalidParameter("obstacles", "must be empty: the prepared map holds them");
  if (q.options.clearance != map.clearance_km())
    throw InvalidParameter("options.clearance", "differs from the prepared map's clearance");
  if (!map.covers(q.contour, q.target))
    throw InvalidParameter("contour", "the contour or the target lies beyond the prepared map's extent");
  return decide_on(map, q);
}

namespace {
// " grown by the rover clearance (3 km)" when there is one: the obstacles a verdict speaks of.
std::string grown_by(double clearance_km) {
  if (!(clearance_km > 0)) return "";
  char b[64];
  std::snprintf(b, sizeof b, " grown by the rover clearance (%.6g km)", clearance_km);
  return b;
}

// The decision on a prepared map, for a query already checked against it.
SiteDecision decide_on(const PreparedMap& map, const SiteQuery& q) {
  SiteDecision out;
  auto t0 = Clock::now();
  const PreparedMap::Data& pm = map.data();
  const LocalFrame& f = pm.frame;
  const Contour contour = local_contour(q.contour, f);
  const Vec2 target = f.in(q.target);
  const geom::ObstacleSet& obs = pm.set;
  geom::QueryScratch s = obs.make_scratch();
  out.stats.obstacle_pieces = obs.size();
  out.stats.tolerance_km = obs.tolerance().abs;
  out.unresolved_obstacles = obs.unresolved();
  const Placement pl = place_candidates(q, contour, target, obs, s, out.candidates);
  if (const auto hit = obs.strictly_inside(target, s)) {
    out.outcome = SiteOutcome::kTargetInsideObstacle;
    out.target_obstacle = obs.piece(*hit).source;
    out.reason = "the target lies inside obstacle #" + std::to_string(*out.target_obstacle) + grown_by(q.options.clearance);
  } else if (!pl.any_free) {
    out.outcome = SiteOutcome::kNoFeasibleCandidate;
    out.reason = "every candidate lies on an obstacle" + grown_by(q.options.clearance);
  }
  out.stats.prepare_seconds = since(t0);
  if (out.outcome != SiteOutcome::kChosen) {
    to_world(f, out);
    return out;
  }

  t0 = Clock::now();
  const graph::VisibilityGraph g(obs, pl.points, pl.roles, limits_of(q.options));
  out.stats.build_seconds = since(t0);
  out.stats.graph_nodes = g.nodes().size();
  out.stats.graph_edges = g.edge_count();
  out.stats.segment_tests = g.segment_tests();
  if (q.options.export_graph) out.graph_edges = g.edge_geometry(1);  // without the escape point

  poll(q.options);
  t0 = Clock::now();
  const ShortestPaths sp = dijkstra(g.csr(), 0);
  search(sp, pl, out);
  out.stats.search_seconds = since(t0);
  if (!out.best) {
    const bool enclosed = !std::isfinite(sp.distance[1]);
    out.outcome = enclosed ? SiteOutcome::kTargetEnclosed : SiteOutcome::kNoReachableCandidate;
    out.reason = enclosed ? "obstacles enclose the target: no path leaves it"
                          : "no free candidate connects to the target";
    to_world(f, out);
    return out;
  }
  out.outcome = SiteOutcome::kChosen;
  out.reason = "shortest rover path among reachable candidates";
  const double best_len = out.candidates[static_cast<std::size_t>(*out.best)].path_length;
  out.best_path = reversed_path(g.path_to(sp, pl.node[static_cast<std::size_t>(*out.best)]));
  if (q.options.refine_site) {
    t0 = Clock::now();
    out.refined = refine(q, contour, obs, g, sp, pl, *out.best, best_len, s);
    out.stats.refine_seconds = since(t0);
  }
  to_world(f, out);
  return out;
}

}  // namespace

}  // namespace lunarsite
