#include "lunarsite/geometry/types.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

#include "geometry/predicates.hpp"
#include "lunarsite/errors.hpp"

namespace lunarsite {
namespace {
bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

void validate_polygon(std::size_t idx, const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  if (n < 3) throw InvalidObstacle(idx, "polygon has " + std::to_string(n) + " vertices; at least 3 are needed");
  for (std::size_t i = 0; i < n; ++i)
    if (!finite(v[i])) throw InvalidObstacle(idx, "vertex " + std::to_string(i) + " is not a finite number");
  for (std::size_t i = 0; i < n; ++i)
    if (v[i] == v[(i + 1) % n])
      throw InvalidObstacle(idx, "vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
                                     " coincide (repeated vertex or repeated closing vertex)");
  bool all_collinear = true;
  for (std::size_t i = 2; i < n && all_collinear; ++i) all_collinear = geom::orientation(v[0], v[1], v[i]) == 0;
  if (all_collinear) throw InvalidObstacle(idx, "polygon has zero area (all vertices collinear)");
  // Simplicity: non-adjacent sides must not meet; adjacent sides meet only at their shared vertex.
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % n];
    const double bx0 = std::min(a.x, b.x), bx1 = std::max(a.x, b.x);
    const double by0 = std::min(a.y, b.y), by1 = std::max(a.y, b.y);
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec2 c = v[j], d = v[(j + 1) % n];
      if (std::max(c.x, d.x) < bx0 || std::min(c.x, d.x) > bx1 || std::max(c.y, d.y) < by0 ||
          std::min(c.y, d.y) > by1)
        continue;
      const bool adjacent_next = (j == i + 1);
      const bool adjacent_prev = (i == 0 && j == n - 1);
      bool bad = false;
      if (adjacent_next) {  // share b == c: folding back along the same line is a self-overlap
        bad = geom::orientation(a, b, d) == 0 && geom::dot_sign(b, a, d) > 0;
      } else if (adjacent_prev) {  // share a == d
        bad = geom::orientation(c, a, b) == 0 && geom::dot_sign(a, c, b) > 0;
      } else {
        bad = geom::segments_intersect(a, b, c, d);
      }
      if (bad)
        throw InvalidObstacle(idx, "polygon is not simple: sides " + std::to_string(i) + " and " +
                                       std::to_string(j) + " intersect");
    }
  }
}
}  // namespace

void validate_obstacles(const std::vector<Obstacle>& obstacles) {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (const auto* c = std::get_if<Circle>(&obstacles[i])) {
      if (!finite(c->center)) throw InvalidObstacle(i, "circle centre is not a finite number");
      if (!std::isfinite(c->radius)) throw InvalidObstacle(i, "circle radius is not a finite number");
      if (c->radius <= 0.0) {
        char got[40];
        std::snprintf(got, sizeof got, "%.17g", c->radius);  // std::to_string printed -1e-9 as -0.000000
        throw InvalidObstacle(i, std::string("circle radius must be > 0, got ") + got);
      }
    } else {
      validate_polygon(i, std::get<Polygon>(obstacles[i]).vertices);
    }
  }
}

}  // namespace lunarsite
