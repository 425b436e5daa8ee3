#pragma once
// Brute-force reference planner, written independently of the library's geometry:
// plain double arithmetic, no spatial index, no pruning, no tangent filter, no senses.
// Nodes: the query points, every polygon vertex, every tangent point (point-circle,
// vertex-circle, outer and inner bitangents) and every boundary intersection on a circle.
// Edges: every pair of nodes whose straight segment is free (O(n^2) pairs, each checked
// against every obstacle: O(n^3)), and every uncovered arc between consecutive circle nodes.
// Undirected O(V^2) Dijkstra. Used by the tests only.
#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>
#include <vector>

#include "lunarsite/geometry/types.hpp"
#include "lunarsite/units.hpp"

namespace ref {
using lunarsite::Circle;
using lunarsite::Obstacle;
using lunarsite::Polygon;
using lunarsite::Vec2;

using lunarsite::units::kPi;

inline double seg_point_dist(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double L2 = lunarsite::dot(ab, ab);
  double t = L2 > 0 ? lunarsite::dot(p - a, ab) / L2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return lunarsite::distance(p, a + t * ab);
}

// Winding-number inside test in plain doubles, and distance to the boundary.
inline bool poly_inside_strict(const std::vector<Vec2>& v, Vec2 p, double tol) {
  int wn = 0;
  const std::size_t n = v.size();
  double dmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % n];
    dmin = std::min(dmin, seg_point_dist(p, a, b));
    const double c = lunarsite::cross(b - a, p - a);
    if (a.y <= p.y) {
      if (b.y > p.y && c > 0) ++wn;
    } else if (b.y <= p.y && c < 0) {
      --wn;
    }
  }
  return wn != 0 && dmin > tol;
}

inline bool strictly_inside(const Obstacle& o, Vec2 p, double tol) {
  if (const auto* c = std::get_if<Circle>(&o)) return lunarsite::distance(p, c->center) < c->radius - tol;
  return poly_inside_strict(std::get<Polygon>(o).vertices, p, tol);
}

inline bool blocks(const Obstacle& o, Vec2 a, Vec2 b, double tol) {
  if (const auto* c = std::get_if<Circle>(&o)) return seg_point_dist(c->center, a, b) < c->radius - tol;
  const auto& v = std::get<Polygon>(o).vertices;
  const Vec2 ab = b - a;
  const double L = lunarsite::norm(ab);
  std::vector<double> ts{0.0, 1.0};
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const Vec2 p = v[i], q = v[(i + 1) % n], pq = q - p;
    const double den = lunarsite::cross(ab, pq);
    if (std::abs(den) > 1e-300) {
      const double t = lunarsite::cross(p - a, pq) / den, u = lunarsite::cross(p - a, ab) / den;
      if (t > 0 && t < 1 && u >= 0 && u <= 1) ts.push_back(t);
    }
    if (L > 0) {  // vertex p near the segment
      const double t = lunarsite::dot(p - a, ab) / (L * L);
      if (t > 0 && t < 1 && seg_point_dist(p, a, b) <= tol) ts.push_back(t);
    }
  }
  std::sort(ts.begin(), ts.end());
  for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
    if ((ts[k + 1] - ts[k]) * L <= tol) continue;
    if (poly_inside_strict(v, a + 0.5 * (ts[k] + ts[k + 1]) * ab, tol)) return true;
  }
  return false;
}

struct RNode {
  Vec2 p;
  int circle = -1;  // obstacle index when on a circle
  double angle = 0;
};

struct Reference {
  std::vector<Obstacle> obs;
  double tol;
  std::vector<RNode> nodes;
  std::vector<std::vector<std::pair<int, double>>> adj;

  Reference(std::vector<Obstacle> o, const std::vector<Vec2>& points, double tol_) : obs(std::move(o)), tol(tol_) {
    for (Vec2 p : points) nodes.push_back({p});
    std::vector<Vec2> pointlike = points;
    for (const auto& ob : obs)
      if (const auto* pg = std::get_if<Polygon>(&ob))
        for (Vec2 v : pg->vertices) nodes.push_back({v}), pointlike.push_back(v);
    auto on_circle = [&](int ci, double ang) {
      const Circle& c = std::get<Circle>(obs[static_cast<std::size_t>(ci)]);
      nodes.push_back({c.center + c.radius * lunarsite::unit(ang), ci, ang});
    };
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const auto* c = std::get_if<Circle>(&obs[i]);
      if (!c) continue;
      for (Vec2 p : pointlike) {
        const double d = lunarsite::distance(p, c->center);
        if (d < c->radius) continue;
        const double phi = std::atan2(p.y - c->center.y, p.x - c->center.x), al = std::acos(c->radius / d);
        on_circle(static_cast<int>(i), phi + al), on_circle(static_cast<int>(i), phi - al);
      }
      for (std::size_t j = 0; j < obs.size(); ++j) {
        if (j == i) continue;
        if (const auto* c2 = std::get_if<Circle>(&obs[j])) {
          const Vec2 dc = c2->center - c->center;
          const double d = lunarsite::norm(dc), phi = std::atan2(dc.y, dc.x);
          if (d == 0) continue;
          if (d > std::abs(c->radius - c2->radius)) {  // outer tangents
            const double g = std::acos((c->radius - c2->radius) / d);
            on_circle(static_cast<int>(i), phi + g), on_circle(static_cast<int>(i), phi - g);
          }
          if (d >= c->radius + c2->radius - tol) {  // inner tangents
            const double g = std::acos(std::min(1.0, (c->radius + c2->radius) / d));
            on_circle(static_cast<int>(i), phi + g), on_circle(static_cast<int>(i), phi - g);
          }
          if (d < c->radius + c2->radius && d > std::abs(c->radius - c2->radius)) {  // intersections
            const double g = std::acos((c->radius * c->radius + d * d - c2->radius * c2->radius) / (2 * c->radius * d));
            on_circle(static_cast<int>(i), phi + g), on_circle(static_cast<int>(i), phi - g);
          }
        } else {
          const auto& v = std::get<Polygon>(obs[j]).vertices;
          for (std::size_t k = 0; k < v.size(); ++k) {
            const Vec2 u = v[k], e = v[(k + 1) % v.size()] - u, w = u - c->center;
            const double A = lunarsite::dot(e, e), B = 2 * lunarsite::dot(w, e),
                         C = lunarsite::dot(w, w) - c->radius * c->radius, D = B * B - 4 * A * C;
            if (D < 0) continue;
            for (double t : {(-B - std::sqrt(D)) / (2 * A), (-B + std::sqrt(D)) / (2 * A)})
              if (t >= 0 && t <= 1) {
                const Vec2 q = u + t * e - c->center;
                on_circle(static_cast<int>(i), std::atan2(q.y, q.x));
              }
          }
        }
      }
    }
    for (auto& n : nodes)
      if (n.circle >= 0) {
        n.angle = std::fmod(n.angle, 2 * kPi);
        if (n.angle < 0) n.angle += 2 * kPi;
      }
    adj.assign(nodes.size(), {});
    // Every free pair of nodes.
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (inside_any(nodes[i].p, -1)) continue;
      for (std::size_t j = i + 1; j < nodes.size(); ++j) {
        if (inside_any(nodes[j].p, -1)) continue;
        bool free = true;
        for (std::size_t k = 0; k < obs.size() && free; ++k) free = !blocks(obs[k], nodes[i].p, nodes[j].p, tol);
        if (!free) continue;
        const double L = lunarsite::distance(nodes[i].p, nodes[j].p);
        adj[i].push_back({static_cast<int>(j), L}), adj[j].push_back({static_cast<int>(i), L});
      }
    }
    // Arcs.
    for (std::size_t ci = 0; ci < obs.size(); ++ci) {
      const auto* c = std::get_if<Circle>(&obs[ci]);
      if (!c) continue;
      std::vector<int> on;
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].circle == static_cast<int>(ci)) on.push_back(static_cast<int>(i));
      std::sort(on.begin(), on.end(), [&](int a, int b) { return nodes[a].angle < nodes[b].angle; });
      for (std::size_t k = 0; k + 1 < on.size() + 1 && on.size() > 1; ++k) {
        const int a = on[k], b = on[(k + 1) % on.size()];
        double sw = nodes[b].angle - nodes[a].angle;
        if (k + 1 == on.size()) sw += 2 * kPi;
        const Vec2 mid = c->center + c->radius * lunarsite::unit(nodes[a].angle + 0.5 * sw);
        if (inside_any(mid, static_cast<int>(ci))) continue;
        adj[a].push_back({b, c->radius * sw}), adj[b].push_back({a, c->radius * sw});
      }
    }
  }

  bool inside_any(Vec2 p, int skip) const {
    for (std::size_t k = 0; k < obs.size(); ++k)
      if (static_cast<int>(k) != skip && strictly_inside(obs[k], p, tol)) return true;
    return false;
  }

  std::vector<double> distances_from(int src) const {
    const std::size_t n = nodes.size();
    std::vector<double> d(n, std::numeric_limits<double>::infinity());
    std::vector<char> done(n, 0);
    d[static_cast<std::size_t>(src)] = 0;
    for (;;) {
      int u = -1;
      for (std::size_t i = 0; i < n; ++i)
        if (!done[i] && std::isfinite(d[i]) && (u < 0 || d[i] < d[static_cast<std::size_t>(u)])) u = static_cast<int>(i);
      if (u < 0) break;
      done[static_cast<std::size_t>(u)] = 1;
      for (auto [v, w] : adj[static_cast<std::size_t>(u)])
        d[static_cast<std::size_t>(v)] = std::min(d[static_cast<std::size_t>(v)], d[static_cast<std::size_t>(u)] + w);
    }
    return d;
  }
};

}  // namespace ref
