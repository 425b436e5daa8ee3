#include "geometry/obstacle_set.hpp"

#include "lunarsite/units.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/predicates.hpp"

namespace lunarsite::geom {
namespace {
using units::kPi;

Box circle_box(const Circle& c) {
  return {c.center.x - c.radius, c.center.y - c.radius, c.center.x + c.radius, c.center.y + c.radius};
}
Box ring_box(const std::vector<Vec2>& v) {
  Box b{v[0].x, v[0].y, v[0].x, v[0].y};
  for (const Vec2& p : v) {
    b.x0 = std::min(b.x0, p.x), b.y0 = std::min(b.y0, p.y);
    b.x1 = std::max(b.x1, p.x), b.y1 = std::max(b.y1, p.y);
  }
  return b;
}
Box grow(Box b, double d) { return {b.x0 - d, b.y0 - d, b.x1 + d, b.y1 + d}; }
}  // namespace

bool blocks_nothing(const Obstacle& o, double clearance, Tolerance tol) {
  const auto* c = std::get_if<Circle>(&o);
  return c && c->radius + clearance <= tol.abs;
}

ObstacleSet::ObstacleSet(const std::vector<Obstacle>& obstacles, double clearance, Tolerance tol) : tol_(tol) {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (blocks_nothing(obstacles[i], clearance, tol)) unresolved_.push_back(i);
    if (const auto* c = std::get_if<Circle>(&obstacles[i])) {
      Piece p;
      p.is_circle = true;
      p.circle = Circle{c->center, c->radius + clearance};
      p.source = i;
      add_piece(std::move(p));
      continue;
    }
    std::vector<Vec2> ring = std::get<Polygon>(obstacles[i]).vertices;
    if (signed_area2(ring) < 0) std::reverse(ring.begin(), ring.end());
    if (clearance > 0) {
      // Minkowski sum with the disk of radius c: the polygon, a rectangle over each side
      // (c on both sides of it) and a disk on each vertex. Their union's open interior is
      // the open offset region.
      const std::size_t n = ring.size();
      for (std::size_t k = 0; k < n; ++k) {
        const Vec2 a = ring[k], b = ring[(k + 1) % n];
        const Vec2 d = b - a;
        const double L = norm(d);
        const Vec2 nrm{d.y / L * clearance, -d.x / L * clearance};  // outward for CCW
        Piece r;
        r.is_circle = false;
        r.ring = {a - nrm, b - nrm, b + nrm, a + nrm};
        if (signed_area2(r.ring) < 0) std::reverse(r.ring.begin(), r.ring.end());
        r.source = i;
        add_piece(std::move(r));
        Piece disk;
        disk.is_circle = true;
        disk.circle = Circle{a, clearance};
        disk.source = i;
        add_piece(std::move(disk));
      }
    }
    Piece p;
    p.is_circle = false;
    p.ring = std::move(ring);
    p.source = i;
    add_piece(std::move(p));
  }
  build_grid();
}

void ObstacleSet::add_piece(Piece p) {
  if (p.is_circle) {
    // Coincident circles: a duplicate adds nothing to the obstacle region.
    for (const Piece& q : pieces_)
      if (q.is_circle && q.circle.center == p.circle.center && q.circle.radius == p.circle.radius) return;
    p.box = circle_box(p.circle);
    p.bound_center = p.circle.center, p.bound_radius = p.circle.radius;
  } else {
    p.box = ring_box(p.ring);
    p.bound_center = Vec2{0.5 * (p.box.x0 + p.box.x1), 0.5 * (p.box.y0 + p.box.y1)};
    for (const Vec2& v : p.ring) p.bound_radius = std::max(p.bound_radius, distance(v, p.bound_center));
    p.bound_radius *= 1.0 + 1e-12;
    for (std::size_t k = 0, n = p.ring.size(); k < n && p.convex; ++k)
      p.convex = orientation(p.ring[(k + n - 1) % n], p.ring[k], p.ring[(k + 1) % n]) >= 0;
  }
  pieces_.push_back(std::move(p));
}

void ObstacleSet::build_grid() {
  if (pieces_.empty()) {
    bounds_ = {-1, -1, 1, 1};
  } else {
    bounds_ = pieces_[0].box;
    for (const Piece& p : pieces_) {
      bounds_.x0 = std::min(bounds_.x0, p.box.x0), bounds_.y0 = std::min(bounds_.y0, p.box.y0);
      bounds_.x1 = std::max(bounds_.x1, p.box.x1), bounds_.y1 = std::max(bounds_.y1, p.box.y1);
    }
  }
  const Box b = grow(bounds_, tol_.abs);
  const double w = std::max(b.x1 - b.x0, 1e-12), h = std::max(b.y1 - b.y0, 1e-12);
  // About two pieces per cell, at most 1024 cells a side.
  const double n = static_cast<double>(std::max<std::size_t>(pieces_.size(), 1));
  cell_ = std::max(std::sqrt(w * h / (n / 2.0 + 1.0)), std::max(w, h) / 1024.0);
  nx_ = std::clamp<long>(static_cast<long>(std::ceil(w / cell_)), 1, 1024);
  ny_ = std::clamp<long>(static_cast<long>(std::ceil(h / cell_)), 1, 1024);
  gx0_ = b.x0, gy0_ = b.y0;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx_ * ny_));
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const Box pb = grow(pieces_[i].box, tol_.abs + 1e-12 * cell_);
    for (long cx = col(pb.x0); cx <= col(pb.x1); ++cx)
      for (long cy = row(pb.y0); cy <= row(pb.y1); ++cy)
        cells[static_cast<std::size_t>(cy * nx_ + cx)].push_back(static_cast<std::uint32_t>(i));
  }
  cell_start_.assign(cells.size() + 1, 0);
  for (std::size_t c = 0; c < cells.size(); ++c)
    cell_start_[c + 1] = cell_start_[c] + static_cast<std::uint32_t>(cells[c].size());
  cell_items_.clear();
  cell_items_.reserve(cell_start_.back());
  for (const auto& c : cells) cell_items_.insert(cell_items_.end(), c.begin(), c.end());
}

long ObstacleSet::col(double x) const {
  return std::clamp<long>(static_cast<long>(std::floor((x - gx0_) / cell_)), 0, nx_ - 1);
}
long ObstacleSet::row(double y) const {
  return std::clamp<long>(static_cast<long>(std::floor((y - gy0_) / cell_)), 0, ny_ - 1);
}

// A new query: pieces stamped with the current value have been visited by it.
void ObstacleSet::begin_query(QueryScratch& s) const {
  if (s.stamp.size() != pieces_.size()) s.stamp.assign(pieces_.size(), 0);
  if (++s.current == 0) {
    std::fill(s.stamp.begin(), s.stamp.end(), 0);
    s.current = 1;
  }
}

QueryScratch ObstacleSet::make_scratch() const {
  QueryScratch s;
  s.stamp.assign(pieces_.size(), 0);
  return s;
}

template <class F>
void ObstacleSet::visit_box(const Box& q, QueryScratch& s, F&& f) const {
  if (!q.overlaps(grow(bounds_, tol_.abs))) return;
  begin_query(s);
  for (long cx = col(q.x0); cx <= col(q.x1); ++cx)
    for (long cy = row(q.y0); cy <= row(q.y1); ++cy) {
      const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const std::uint32_t id = cell_items_[k];
        if (s.stamp[id] == s.current) continue;
        s.stamp[id] = s.current;
        if (pieces_[id].box.overlaps(q) && f(static_cast<std::size_t>(id))) return;
      }
    }
}

template <class F>
void ObstacleSet::visit_segment(Vec2 a, Vec2 b, QueryScratch& s, F&& f) const {
  // Column by column: the cells a segment crosses, padded by the tolerance.
  const double pad = tol_.abs + 1e-9 * cell_;
  const Box sb{std::min(a.x, b.x) - pad, std::min(a.y, b.y) - pad, std::max(a.x, b.x) + pad,
               std::max(a.y, b.y) + pad};
  if (!sb.overlaps(grow(bounds_, tol_.abs))) return;
  begin_query(s);
  const double dx = b.x - a.x, dy = b.y - a.y;
  // Walk from a towards b: blockers near the segment's start are found first.
  const long c_first = col(a.x < b.x ? sb.x0 : sb.x1), c_last = col(a.x < b.x ? sb.x1 : sb.x0);
  const long c_step = c_first <= c_last ? 1 : -1;
  for (long cx = c_first;; cx += c_step) {
    const double cx0 = std::max(sb.x0, gx0_ + static_cast<double>(cx) * cell_);
    const double cx1 = std::min(sb.x1, gx0_ + static_cast<double>(cx + 1) * cell_);
    double ylo = sb.y0, yhi = sb.y1;
    if (std::abs(dx) > 0) {
      const double t0 = std::clamp((cx0 - a.x) / dx, 0.0, 1.0), t1 = std::clamp((cx1 - a.x) / dx, 0.0, 1.0);
      const double y0 = a.y + t0 * dy, y1 = a.y + t1 * dy;
      ylo = std::min(y0, y1) - pad, yhi = std::max(y0, y1) + pad;
    }
    const Box strip{cx0 - pad, ylo, cx1 + pad, yhi};
    const long r_first = row(dy >= 0 ? ylo : yhi), r_last = row(dy >= 0 ? yhi : ylo);
    const long r_step = r_first <= r_last ? 1 : -1;
    for (long cy = r_first;; cy += r_step) {
      const std::size_t c = static_cast<std::size_t>(cy * nx_ + cx);
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const std::uint32_t id = cell_items_[k];
        if (s.stamp[id] == s.current) continue;
        // Only pieces whose box meets the segment's strip in this column can meet the segment
        // here; one that does not stays unstamped, for a later column's strip.
        if (!pieces_[id].box.overlaps(strip)) continue;
        s.stamp[id] = s.current;
        if (f(static_cast<std::size_t>(id))) return;
      }
      if (cy == r_last) break;
    }
    if (cx == c_last) break;
  }
}

bool ObstacleSet::piece_strictly_contains(const Piece& p, Vec2 q) const {
  const double t = tol_.abs;
  if (p.is_circle) {
    const double r = p.circle.radius - t;
    return r > 0 && compare_sq_dist(q, p.circle.center, r * r) < 0;
  }
  if (q.x <= p.box.x0 || q.x >= p.box.x1 || q.y <= p.box.y0 || q.y >= p.box.y1) return false;
  if (polygon_side(p.ring, q) <= 0) return false;
  const std::size_t n = p.ring.size();
  for (std::size_t i = 0; i < n; ++i)
    if (compare_sq_dist_segment(q, p.ring[i], p.ring[(i + 1) % n], t * t) <= 0) return false;
  return true;
}

bool ObstacleSet::piece_blocks_segment(const Piece& p, Vec2 a, Vec2 b) const {
  const double t = tol_.abs;
  {  // quick rejection in doubles, with a wide margin: the bounding disk is clearly missed
    const Vec2 ab = b - a;
    const double L2 = dot(ab, ab);
    const double u = L2 > 0 ? std::clamp(dot(p.bound_center - a, ab) / L2, 0.0, 1.0) : 0.0;
    const Vec2 w = p.bound_center - (a + u * ab);
    const double m = p.bound_radius * (1 + 1e-9) + 1e-9 * (std::abs(a.x) + std::abs(a.y) + std::abs(b.x) + std::abs(b.y)) + t;
    if (dot(w, w) > m * m) return false;
  }
  if (p.is_circle) {
    const double r = p.circle.radius - t;
    return r > 0 && compare_sq_dist_segment(p.circle.center, a, b, r * r) < 0;
  }
  const double L = distance(a, b);
  if (L <= t) return piece_strictly_contains(p, 0.5 * (a + b));
  // Parameters where the segment meets the boundary; between two consecutive ones the
  // segment is entirely inside, outside or on the boundary, so its midpoint decides.
  double ts_buf[64];
  std::vector<double> ts_heap;
  std::size_t nts = 0;
  auto push = [&](double v) {
    if (nts < 64) ts_buf[nts++] = v;
    else {
      if (ts_heap.empty()) ts_heap.assign(ts_buf, ts_buf + 64);
      ts_heap.push_back(v);
      ++nts;
    }
  };
  push(0.0), push(1.0);
  const std::size_t n = p.ring.size();
  // Orientation of every vertex against the segment's line, once. All strictly on one
  // side: the segment cannot reach the polygon.
  int o_buf[64];
  std::vector<int> o_heap;
  int* o = o_buf;
  if (n > 64) o_heap.resize(n), o = o_heap.data();
  int pos = 0, neg = 0;
  for (std::size_t i = 0; i < n; ++i) {
    o[i] = orientation(a, b, p.ring[i]);
    pos += o[i] > 0, neg += o[i] < 0;
  }
  if (pos == static_cast<int>(n) || neg == static_cast<int>(n)) return false;
  const Vec2 ab = b - a;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const Vec2 u = p.ring[i], v = p.ring[j];
    if (o[i] == 0 && dot_sign(u, a, b) < 0) push(dot(u - a, ab) / dot(ab, ab));  // vertex u on the open segment
    if (o[i] * o[j] < 0) {
      const int oa = orientation(u, v, a), ob = orientation(u, v, b);
      if (oa * ob < 0) {  // proper crossing of this side
        const Vec2 uv = v - u;
        const double tc = cross(u - a, uv) / cross(ab, uv);
        if (tc * L > t && (1.0 - tc) * L > t) return true;
        push(std::clamp(tc, 0.0, 1.0));
      }
    }
  }
  double* ts = ts_heap.empty() ? ts_buf : ts_heap.data();
  std::sort(ts, ts + nts);
  for (std::size_t k = 0; k + 1 < nts; ++k) {
    if ((ts[k + 1] - ts[k]) * L <= t) continue;
    const double tm = 0.5 * (ts[k] + ts[k + 1]);
    if (piece_strictly_contains(p, a + tm * ab)) return true;
  }
  return false;
}

bool ObstacleSet::segment_blocked(Vec2 a, Vec2 b, QueryScratch& s, long skip1, long skip2, long* hint) const {
  if (hint && *hint >= 0 && *hint != skip1 && *hint != skip2 &&
      piece_blocks_segment(pieces_[static_cast<std::size_t>(*hint)], a, b))
    return true;
  bool blocked = false;
  visit_segment(a, b, s, [&](std::size_t id) {
    if (static_cast<long>(id) == skip1 || static_cast<long>(id) == skip2) return false;
    blocked = piece_blocks_segment(pieces_[id], a, b);
    if (blocked && hint) *hint = static_cast<long>(id);
    return blocked;
  });
  return blocked;
}

std::optional<std::size_t> ObstacleSet::strictly_inside(Vec2 p, QueryScratch& s, long skip) const {
  std::optional<std::size_t> hit;
  visit_box(Box{p.x, p.y, p.x, p.y}, s, [&](std::size_t id) {
    if (static_cast<long>(id) == skip) return false;
    if (piece_strictly_contains(pieces_[id], p)) hit = id;
    return hit.has_value();
  });
  return hit;
}

std::optional<std::size_t> ObstacleSet::inside_or_on(Vec2 p, QueryScratch& s) const {
  const double t = tol_.abs;
  std::optional<std::size_t> hit;
  visit_box(grow(Box{p.x, p.y, p.x, p.y}, t), s, [&](std::size_t id) {
    const Piece& pc = pieces_[id];
    bool in = false;
    if (pc.is_circle) {
      const double r = pc.circle.radius + t;
      in = compare_sq_dist(p, pc.circle.center, r * r) <= 0;
    } else {
      in = polygon_side(pc.ring, p) >= 0;
      for (std::size_t i = 0, n = pc.ring.size(); i < n && !in; ++i)
        in = compare_sq_dist_segment(p, pc.ring[i], pc.ring[(i + 1) % n], t * t) <= 0;
    }
    if (in) hit = id;
    return in;
  });
  return hit;
}

std::vector<double> ObstacleSet::circle_breakpoints(std::size_t ci, QueryScratch& s) const {
  std::vector<double> out;
  const Circle& C = pieces_[ci].circle;
  const Vec2 c = C.center;
  const double r = C.radius;
  visit_box(grow(pieces_[ci].box, tol_.abs), s, [&](std::size_t id) {
    if (id == ci) return false;
    const Piece& pc = pieces_[id];
    if (pc.is_circle) {
      const Vec2 d = pc.circle.center - c;
      const double D = norm(d), r2 = pc.circle.radius;
      if (D == 0 || D >= r + r2 || D <= std::abs(r - r2)) return false;
      const double phi = std::atan2(d.y, d.x);
      const double ca = std::clamp((r * r + D * D - r2 * r2) / (2 * r * D), -1.0, 1.0);
      const double al = std::acos(ca);
      out.push_back(phi + al), out.push_back(phi - al);
    } else {
      const std::size_t n = pc.ring.size();
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2 u = pc.ring[i], v = pc.ring[(i + 1) % n];
        const Vec2 e = v - u, w = u - c;
        const double A = dot(e, e), B = 2 * dot(w, e), Cq = dot(w, w) - r * r;
        const double disc = B * B - 4 * A * Cq;
        if (disc < 0) continue;
        const double sq = std::sqrt(disc);
        for (double tt : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)}) {
          if (tt < 0.0 || tt > 1.0) continue;
          const Vec2 q = u + tt * e - c;
          out.push_back(std::atan2(q.y, q.x));
        }
      }
    }
    return false;
  });
  for (double& a : out) {
    a = std::fmod(a, 2 * kPi);
    if (a < 0) a += 2 * kPi;
  }
  return out;
}

}  // namespace lunarsite::geom
