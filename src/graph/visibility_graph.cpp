#include "graph/visibility_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <atomic>
#include <exception>
#include <mutex>
#include <numeric>
#include <thread>

#include "geometry/predicates.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite::graph {
namespace {
using units::kTwoPi;
double wrap(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  if (a >= kTwoPi) a = 0.0;
  return a;
}
int sgn(double v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }
constexpr std::uint8_t kSeg = 0, kArc = 1;

// Appends a piece in travel order: zero-length pieces are dropped and an arc that continues
// the previous one (same circle, same direction) extends it, so a path reads as the rover
// drives it.
void append(std::vector<PathPrimitive>& out, const PathPrimitive& p) {
  if (length(p) == 0.0) return;
  if (!out.empty())
    if (auto* last = std::get_if<PathArc>(&out.back()))
      if (const auto* a = std::get_if<PathArc>(&p))
        if (last->center == a->center && last->radius == a->radius && last->direction == a->direction &&
            std::abs(wrap(last->end_angle) - wrap(a->start_angle)) < 1e-12) {
          last->end_angle += a->end_angle - a->start_angle;
          return;
        }
  out.push_back(p);
}
}  // namespace

std::uint32_t VisibilityGraph::add_circle_node(long piece, double angle) {
  const Circle& c = obs_.piece(static_cast<std::size_t>(piece)).circle;
  const double a = wrap(angle);
  const Vec2 p = c.center + c.radius * unit(a);
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{p, Node::kCircle, piece, 0, a, +1});
  nodes_.push_back(Node{p, Node::kCircle, piece, 0, a, -1});
  rings_[static_cast<std::size_t>(piece)].angle.push_back(a);
  rings_[static_cast<std::size_t>(piece)].ccw_id.push_back(id);
  return id;
}

bool VisibilityGraph::tangent_at_vertex(const Node& u, Vec2 q) const {
  if (u.kind != Node::kVertex) return true;
  const auto& ring = obs_.piece(static_cast<std::size_t>(u.piece)).ring;
  const std::size_t n = ring.size();
  const Vec2 prev = ring[(u.vertex + n - 1) % n], next = ring[(u.vertex + 1) % n];
  return geom::orientation(q, u.p, prev) * geom::orientation(q, u.p, next) >= 0;
}

void VisibilityGraph::add_edge(std::uint32_t a, std::uint32_t b, double len, std::uint8_t kind) {
  ef_.push_back(a), et_.push_back(b), ew_.push_back(len), ek_.push_back(kind);
}

void VisibilityGraph::check_limits() const {
  if (nodes_.size() > limits_.max_nodes)
    throw LimitExceeded("visibility graph exceeds max_nodes = " + std::to_string(limits_.max_nodes));
  if (ef_.size() > limits_.max_edges)
    throw LimitExceeded("visibility graph exceeds max_edges = " + std::to_string(limits_.max_edges));
}


// The parallel part of a build step: the outer items are tested in parallel (each worker with
// its own scratch), and the step then commits nodes and edges serially in the outer index's
// order, so the graph is identical for any number of threads. Each item's found edges are
// counted when the item is done, so the size guard refuses before the edges are stored; the
// cancellation callback is polled once per outer item.
struct VisibilityGraph::Work {
  const geom::ObstacleSet& obs;
  const BuildLimits& limits;
  std::size_t stored_edges = 0;  // edges committed before this step
  std::size_t& segment_tests;
  std::atomic<std::size_t> pending{0};

  void reserve(std::size_t k) {
    if (stored_edges + (pending += k) > limits.max_edges)
      throw LimitExceeded("visibility graph exceeds max_edges = " + std::to_string(limits.max_edges));
  }

  template <class Body>  // body(i, scratch, tests)
  void parallel_for(std::size_t n, Body&& body) {
    const unsigned nthreads = limits.threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : limits.threads;
    std::atomic<std::size_t> next{0};
    std::atomic<std::size_t> tests{0};
    pending = 0;
    auto work = [&] {
      geom::QueryScratch sc = obs.make_scratch();
      std::size_t local = 0;
      for (std::size_t i; (i = next.fetch_add(1)) < n;) {
        if (limits.cancel && *limits.cancel && (*limits.cancel)()) throw Cancelled();
        body(i, sc, local);
      }
      tests += local;
    };
    const unsigned extra = static_cast<unsigned>(std::min<std::size_t>(nthreads, std::max<std::size_t>(n, 1)) - 1);
    std::vector<std::thread> pool;
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto guarded = [&] {
      try {
        work();
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;
      }
    };
    for (unsigned t = 0; t < extra; ++t) pool.emplace_back(guarded);
    guarded();
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);
    segment_tests += tests;
  }
};

// A segment that is tangent at a vertex of a convex polygon cannot enter that polygon (its
// line supports it), so the polygon need not be tested.
long VisibilityGraph::own_convex(const Node& u) const {
  return u.kind == Node::kVertex && obs_.piece(static_cast<std::size_t>(u.piece)).convex ? u.piece : -1;
}

VisibilityGraph::VisibilityGraph(const geom::ObstacleSet& obs, const std::vector<Vec2>& points,
                                 const std::vector<PointRole>& roles, BuildLimits limits)
    : obs_(obs), limits_(limits) {
  geom::QueryScratch s = obs.make_scratch();
  const std::vector<std::size_t> circles = add_points_and_vertices(points, roles, s);
  Work work{obs, limits_, 0, segment_tests_, {0}};
  work.stored_edges = ef_.size();
  add_point_pairs(work);
  work.stored_edges = ef_.size();
  add_point_circle_tangents(work, circles);
  work.stored_edges = ef_.size();
  add_bitangents(work, circles);
  add_arcs(circles, s);
  finish();
}

// Step 1: the query points, and the polygon vertices that are convex toward free space (not
// inside another obstacle). Returns the circle pieces.
std::vector<std::size_t> VisibilityGraph::add_points_and_vertices(const std::vector<Vec2>& points,
                                                                  const std::vector<PointRole>& roles,
                                                                  geom::QueryScratch& s) {
  const geom::ObstacleSet& obs = obs_;
  rings_.resize(obs.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    nodes_.push_back(Node{points[i], Node::kPoint, -1, 0, 0.0, 0});
    if (roles[i] == PointRole::kHub) pointlike_.push_back(static_cast<std::uint32_t>(i));
    if (roles[i] == PointRole::kSink) sinks_.push_back(static_cast<std::uint32_t>(i));
  }
  std::vector<std::size_t> circles;
  for (std::size_t pi = 0; pi < obs.size(); ++pi) {
    const geom::Piece& pc = obs.piece(pi);
    if (pc.is_circle) {
      circles.push_back(pi);
      continue;
    }
    const std::size_t n = pc.ring.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 v = pc.ring[k];
      if (geom::orientation(pc.ring[(k + n - 1) % n], v, pc.ring[(k + 1) % n]) <= 0) continue;  // reflex/flat
      if (obs.strictly_inside(v, s, static_cast<long>(pi))) continue;
      pointlike_.push_back(static_cast<std::uint32_t>(nodes_.size()));
      nodes_.push_back(Node{v, Node::kVertex, static_cast<long>(pi), static_cast<std::uint32_t>(k), 0.0, 0});
    }
  }
  check_limits();
  return circles;
}

// Step 2, point/vertex pairs: free segments tangent at both ends. Hubs pair with later hubs
// (edges both ways); each sink pairs with every hub (one edge, into the sink).
void VisibilityGraph::add_point_pairs(Work& work) {
  const geom::ObstacleSet& obs = obs_;
  const std::size_t nh = pointlike_.size(), items = nh + sinks_.size();
  std::vector<std::vector<std::uint32_t>> found(items);
  work.parallel_for(items, [&](std::size_t i, geom::QueryScratch& sc, std::size_t& tests) {
    const bool sink = i >= nh;
    const Node& u = nodes_[sink ? sinks_[i - nh] : pointlike_[i]];
    long hint = -1;
    for (std::size_t j = sink ? 0 : i + 1; j < nh; ++j) {
      const Node& w = nodes_[pointlike_[j]];
      if (!tangent_at_vertex(u, w.p) || !tangent_at_vertex(w, u.p)) continue;
      ++tests;
      if (obs.segment_blocked(u.p, w.p, sc, own_convex(u), own_convex(w), &hint)) continue;
      found[i].push_back(static_cast<std::uint32_t>(j));
    }
    work.reserve(found[i].size() * (sink ? 1 : 2));
  });
  for (std::size_t i = 0; i < items; ++i) {
    const bool sink = i >= nh;
    const std::uint32_t uid = sink ? sinks_[i - nh] : pointlike_[i];
    for (std::uint32_t j : found[i]) {
      const double len = distance(nodes_[uid].p, nodes_[pointlike_[j]].p);
      add_edge(pointlike_[j], uid, len, kSeg);
      if (!sink) add_edge(uid, pointlike_[j], len, kSeg);
    }
    check_limits();
  }
}

// Step 3, point/vertex to circle tangents.
void VisibilityGraph::add_point_circle_tangents(Work& work, const std::vector<std::size_t>& circles) {
  const geom::ObstacleSet& obs = obs_;
  const double tol = obs.tolerance().abs;
  struct Tangent {
    std::uint32_t circle;  // index into `circles`
    double angle;
    bool on_circle;        // u lies on the circle: one tangent point, either sense
  };
  const std::size_t nh = pointlike_.size(), items = nh + sinks_.size();
  auto item_node = [&](std::size_t i) { return i < nh ? pointlike_[i] : sinks_[i - nh]; };
  std::vector<std::vector<Tangent>> found(items);
  work.parallel_for(items, [&](std::size_t i, geom::QueryScratch& sc, std::size_t& tests) {
    const Node& u = nodes_[item_node(i)];
    long hint = -1;
    for (std::size_t c = 0; c < circles.size(); ++c) {
      const std::size_t ci = circles[c];
      const Circle& C = obs.piece(ci).circle;
      const Vec2 dv = u.p - C.center;
      const double d = norm(dv), r = C.radius;
      if (d < r - tol) continue;
      const double phi = std::atan2(dv.y, dv.x);
      const double alpha = d > r ? std::acos(r / d) : 0.0;
      for (int sgn_a : {+1, -1}) {
        if (alpha == 0.0 && sgn_a < 0) break;
        const double ang = phi + sgn_a * alpha;
        const Vec2 T = C.center + r * unit(ang);
        if (!tangent_at_vertex(u, T)) continue;
        ++tests;
        if (obs.segment_blocked(u.p, T, sc, static_cast<long>(ci), own_convex(u), &hint)) continue;
        if (obs.strictly_inside(T, sc, static_cast<long>(ci))) continue;
        found[i].push_back(Tangent{static_cast<std::uint32_t>(c), ang, alpha == 0.0});
      }
    }
    work.reserve(4 * found[i].size());
  });
  for (std::size_t i = 0; i < items; ++i) {
    const bool sink = i >= nh;
    const std::uint32_t uid = item_node(i);
    for (const Tangent& tg : found[i]) {
      const std::size_t ci = circles[tg.circle];
      const Circle& C = obs.piece(ci).circle;
      const Vec2 up = nodes_[uid].p;
      const Vec2 T = C.center + C.radius * unit(tg.angle);
      const std::uint32_t t = add_circle_node(static_cast<long>(ci), tg.angle);
      const double len = distance(up, T);
      const int sense = sgn(cross(T - C.center, T - up));
      if (tg.on_circle || sense == 0) {  // u on the circle: either sense
        add_edge(t + 1, uid, len, kSeg), add_edge(t, uid, len, kSeg);
        if (!sink) add_edge(uid, t, len, kSeg), add_edge(uid, t + 1, len, kSeg);
      } else {
        const std::uint32_t arrive = sense > 0 ? t : t + 1, leave = sense > 0 ? t + 1 : t;
        add_edge(leave, uid, len, kSeg);
        if (!sink) add_edge(uid, arrive, len, kSeg);
      }
    }
    check_limits();
  }
}

// Step 4, circle-circle bitangents (outer and inner).
void VisibilityGraph::add_bitangents(Work& work, const std::vector<std::size_t>& circles) {
  const geom::ObstacleSet& obs = obs_;
  const double tol = obs.tolerance().abs;
  struct Bitangent {
    std::uint32_t b;  // index into `circles`
    double psi;       // angle of the tangent point on the first circle
    bool inner;
  };
  std::vector<std::vector<Bitangent>> found(circles.size());
  work.parallel_for(circles.size(), [&](std::size_t a, geom::QueryScratch& sc, std::size_t& tests) {
    long hint = -1;
    for (std::size_t b = a + 1; b < circles.size(); ++b) {
      const std::size_t ia = circles[a], ib = circles[b];
      const Circle& A = obs.piece(ia).circle;
      const Circle& B = obs.piece(ib).circle;
      const Vec2 dc = B.center - A.center;
      const double d = norm(dc);
      if (d == 0.0) continue;
      const double phi = std::atan2(dc.y, dc.x);
      Bitangent tans[4];
      int nt = 0;
      if (d > std::abs(A.radius - B.radius) + tol) {
        const double g = std::acos(std::clamp((A.radius - B.radius) / d, -1.0, 1.0));
        tans[nt++] = {static_cast<std::uint32_t>(b), phi + g, false};
        tans[nt++] = {static_cast<std::uint32_t>(b), phi - g, false};
      }
      if (d >= A.radius + B.radius - tol) {
        const double g = std::acos(std::min(1.0, (A.radius + B.radius) / d));
        tans[nt++] = {static_cast<std::uint32_t>(b), phi + g, true};
        if (g > 0.0) tans[nt++] = {static_cast<std::uint32_t>(b), phi - g, true};
      }
      for (int k = 0; k < nt; ++k) {
        const Vec2 n = unit(tans[k].psi);
        const Vec2 T1 = A.center + A.radius * n;
        const Vec2 T2 = tans[k].inner ? B.center - B.radius * n : B.center + B.radius * n;
        ++tests;
        if (obs.segment_blocked(T1, T2, sc, static_cast<long>(ia), static_cast<long>(ib), &hint)) continue;
        if (obs.strictly_inside(T1, sc, static_cast<long>(ia)) || obs.strictly_inside(T2, sc, static_cast<long>(ib)))
          continue;
        found[a].push_back(tans[k]);
      }
    }
    work.reserve(4 * found[a].size());
  });
  for (std::size_t a = 0; a < circles.size(); ++a) {
    for (const Bitangent& tg : found[a]) {
      const std::size_t ia = circles[a], ib = circles[tg.b];
      const Circle& A = obs.piece(ia).circle;
      const Circle& B = obs.piece(ib).circle;
      const Vec2 n = unit(tg.psi);
      const Vec2 T1 = A.center + A.radius * n;
      const Vec2 T2 = tg.inner ? B.center - B.radius * n : B.center + B.radius * n;
      const double len = distance(T1, T2);
      const double ang2 = tg.inner ? tg.psi + kTwoPi / 2 : tg.psi;
      const std::uint32_t t1 = add_circle_node(static_cast<long>(ia), tg.psi);
      const std::uint32_t t2 = add_circle_node(static_cast<long>(ib), ang2);
      Vec2 dirs[2] = {T2 - T1, Vec2{-n.y, n.x}};
      int ndir = 1;
      if (len <= tol) dirs[0] = Vec2{-n.y, n.x}, dirs[1] = Vec2{n.y, -n.x}, ndir = 2;  // touching circles
      for (int q = 0; q < ndir; ++q) {
        const int s1 = sgn(cross(T1 - A.center, dirs[q])), s2 = sgn(cross(T2 - B.center, dirs[q]));
        if (s1 == 0 || s2 == 0) continue;
        add_edge(s1 > 0 ? t1 : t1 + 1, s2 > 0 ? t2 : t2 + 1, len, kSeg);
        add_edge(s2 > 0 ? t2 + 1 : t2, s1 > 0 ? t1 + 1 : t1, len, kSeg);
      }
    }
    check_limits();
  }
}

// Step 5, arcs between consecutive nodes of each circle, where no other obstacle covers them.
void VisibilityGraph::add_arcs(const std::vector<std::size_t>& circles, geom::QueryScratch& s) {
  const geom::ObstacleSet& obs = obs_;
  for (std::size_t ci : circles) {
    Ring& ring = rings_[ci];
    if (ring.angle.empty()) continue;
    for (double a : obs.circle_breakpoints(ci, s)) add_circle_node(static_cast<long>(ci), a);
    const std::size_t m = ring.angle.size();
    std::vector<std::size_t> order(m);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return ring.angle[x] != ring.angle[y] ? ring.angle[x] < ring.angle[y] : ring.ccw_id[x] < ring.ccw_id[y];
    });
    Ring sorted;
    for (std::size_t k : order) sorted.angle.push_back(ring.angle[k]), sorted.ccw_id.push_back(ring.ccw_id[k]);
    sorted.arc_free.assign(m, 0);
    const Circle& C = obs.piece(ci).circle;
    for (std::size_t k = 0; k < m && m > 1; ++k) {
      const std::size_t nx = (k + 1) % m;
      double sweep = sorted.angle[nx] - sorted.angle[k];
      if (nx == 0) sweep += kTwoPi;
      const Vec2 mid = C.center + C.radius * unit(sorted.angle[k] + 0.5 * sweep);
      if (obs.strictly_inside(mid, s, static_cast<long>(ci))) continue;
      sorted.arc_free[k] = 1;
      const double len = C.radius * sweep;
      add_edge(sorted.ccw_id[k], sorted.ccw_id[nx], len, kArc);
      add_edge(sorted.ccw_id[nx] + 1, sorted.ccw_id[k] + 1, len, kArc);
    }
    if (m == 1) sorted.arc_free.assign(1, 1);  // an isolated circle: nothing covers it
    ring = std::move(sorted);
  }
  check_limits();
}

// Step 6: the CSR graph.
void VisibilityGraph::finish() {
  std::vector<std::uint32_t> slot;
  csr_ = make_csr(nodes_.size(), ef_, et_, ew_, &slot);
  edge_kind_.assign(ek_.size(), kSeg);
  for (std::size_t i = 0; i < ek_.size(); ++i) edge_kind_[slot[i]] = ek_[i];
  ef_.clear(), et_.clear(), ew_.clear(), ek_.clear();
  ef_.shrink_to_fit(), et_.shrink_to_fit(), ew_.shrink_to_fit(), ek_.shrink_to_fit();
}

std::vector<PathPrimitive> VisibilityGraph::edge_geometry(std::uint32_t skip) const {
  std::vector<PathPrimitive> out;
  for (std::uint32_t u = 0; u < nodes_.size(); ++u)
    for (std::uint32_t e = csr_.offset[u]; e < csr_.offset[u + 1]; ++e) {
      const std::uint32_t v = csr_.target[e];
      if (u == skip || v == skip) continue;
      const Node& a = nodes_[u];
      if (edge_kind_[e] == kSeg) {
        if (u < v) out.push_back(PathSegment{a.p, nodes_[v].p});
      } else if (a.sense > 0) {
        const Circle& C = obs_.piece(static_cast<std::size_t>(a.piece)).circle;
        out.push_back(PathArc{C.center, C.radius, a.angle, a.angle + csr_.weight[e] / C.radius, 1});
      }
    }
  return out;
}

Path VisibilityGraph::path_to(const ShortestPaths& sp, std::uint32_t node) const {
  Path path;
  if (node >= sp.distance.size() || !std::isfinite(sp.distance[node])) return path;
  std::vector<PathPrimitive> backwards;
  for (std::uint32_t v = node; sp.pred_vertex[v] != ShortestPaths::kNone; v = sp.pred_vertex[v]) {
    const std::uint32_t u = sp.pred_vertex[v], e = sp.pred_edge[v];
    const Node& a = nodes_[u];
    const Node& b = nodes_[v];
    if (edge_kind_[e] == kSeg) {
      backwards.push_back(PathSegment{a.p, b.p});
    } else {
      const Circle& C = obs_.piece(static_cast<std::size_t>(a.piece)).circle;
      const double sweep = csr_.weight[e] / C.radius;
      backwards.push_back(PathArc{C.center, C.radius, a.angle, a.angle + a.sense * sweep, a.sense});
    }
  }
  for (auto it = backwards.rbegin(); it != backwards.rend(); ++it) append(path.pieces, *it);
  path.length = sp.distance[node];
  return path;
}

double VisibilityGraph::distance_to_point(const ShortestPaths& sp, Vec2 q, Path* path,
                                          geom::QueryScratch& s) const {
  double best = std::numeric_limits<double>::infinity();
  std::uint32_t best_node = ShortestPaths::kNone;
  PathArc best_arc{};
  bool use_arc = false;
  Vec2 best_from{};
  for (std::uint32_t uid : pointlike_) {
    const Node& u = nodes_[uid];
    if (!std::isfinite(sp.distance[uid])) continue;
    const double cand = sp.distance[uid] + distance(u.p, q);
    if (cand >= best || !tangent_at_vertex(u, q) || obs_.segment_blocked(u.p, q, s)) continue;
    best = cand, best_node = uid, use_arc = false, best_from = u.p;
  }
  const double tol = obs_.tolerance().abs;
  for (std::size_t ci = 0; ci < rings_.size(); ++ci) {
    const Ring& ring = rings_[ci];
    if (ring.angle.empty()) continue;
    const Circle& C = obs_.piece(ci).circle;
    const Vec2 dv = q - C.center;
    const double d = norm(dv);
    if (d < C.radius - tol) continue;
    const double phi = std::atan2(dv.y, dv.x);
    const double alpha = d > C.radius ? std::acos(C.radius / d) : 0.0;
    for (int sa : {+1, -1}) {
      if (alpha == 0.0 && sa < 0) break;
      const double ang = wrap(phi + sa * alpha);
      const Vec2 T = C.center + C.radius * unit(ang);
      const int sense = sgn(cross(T - C.center, q - T));
      // Interval of the ring that contains ang: item k <= ang < item k+1 (cyclic).
      const std::size_t m = ring.angle.size();
      const auto it = std::upper_bound(ring.angle.begin(), ring.angle.end(), ang);
      const std::size_t k = it == ring.angle.begin() ? m - 1 : static_cast<std::size_t>(it - ring.angle.begin()) - 1;
      if (!ring.arc_free[k]) continue;
      const std::size_t nx = (k + 1) % m;
      for (int sv : {+1, -1}) {
        if (sense != 0 && sv != sense) continue;
        const std::uint32_t from = sv > 0 ? ring.ccw_id[k] : ring.ccw_id[nx] + 1;
        if (!std::isfinite(sp.distance[from])) continue;
        const double a0 = nodes_[from].angle;
        const double sweep = sv > 0 ? wrap(ang - a0) : wrap(a0 - ang);
        const double cand = sp.distance[from] + C.radius * sweep + distance(T, q);
        if (cand >= best) continue;
        if (obs_.strictly_inside(T, s, static_cast<long>(ci)) ||
            obs_.segment_blocked(T, q, s, static_cast<long>(ci)))
          continue;
        best = cand, best_node = from, use_arc = true, best_from = T;
        best_arc = PathArc{C.center, C.radius, a0, a0 + sv * sweep, sv};
      }
    }
  }
  if (path && best_node != ShortestPaths::kNone) {
    *path = path_to(sp, best_node);
    if (use_arc) append(path->pieces, best_arc);
    append(path->pieces, PathSegment{best_from, q});
    path->length = best;
  }
  return best;
}

}  // namespace lunarsite::graph
