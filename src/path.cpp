#include "lunarsite/path.hpp"

#include <cmath>

namespace lunarsite {

double length(const PathPrimitive& p) {
  if (const auto* s = std::get_if<PathSegment>(&p)) return distance(s->from, s->to);
  const auto& a = std::get<PathArc>(p);
  return a.radius * std::abs(a.end_angle - a.start_angle);
}

Vec2 start_point(const PathPrimitive& p) {
  if (const auto* s = std::get_if<PathSegment>(&p)) return s->from;
  const auto& a = std::get<PathArc>(p);
  return a.center + a.radius * unit(a.start_angle);
}

Vec2 end_point(const PathPrimitive& p) {
  if (const auto* s = std::get_if<PathSegment>(&p)) return s->to;
  const auto& a = std::get<PathArc>(p);
  return a.center + a.radius * unit(a.end_angle);
}

PathPrimitive reversed(const PathPrimitive& p) {
  if (const auto* s = std::get_if<PathSegment>(&p)) return PathSegment{s->to, s->from};
  auto a = std::get<PathArc>(p);
  std::swap(a.start_angle, a.end_angle);
  a.direction = -a.direction;
  return a;
}

}  // namespace lunarsite
