#pragma once
/// @file geometry/types.hpp
/// Map geometry: points, circles (craters) and simple polygons (rocks), in km.
///
/// An obstacle is its *open* interior (see docs/scenario-format.md): a
/// path may touch a boundary but never enter an interior. Obstacles may overlap.
#include <cmath>
#include <cstddef>
#include <variant>
#include <vector>

namespace lunarsite {

/// A point or vector in the map plane (km).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline bool operator==(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }
inline bool operator!=(Vec2 a, Vec2 b) { return !(a == b); }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline double distance(Vec2 a, Vec2 b) { return norm(b - a); }
/// Unit vector at angle t (rad, counter-clockwise from +x).
inline Vec2 unit(double t) { return {std::cos(t), std::sin(t)}; }

/// A crater: the open disk |p - center| < radius.
struct Circle {
  Vec2 center;
  double radius = 0.0;
};

/// A rock: the open interior of a simple polygon, either orientation, convex or
/// not, without a repeated closing vertex.
struct Polygon {
  std::vector<Vec2> vertices;
};

using Obstacle = std::variant<Circle, Polygon>;

/// Checks every obstacle; throws InvalidObstacle naming the first bad one's index.
/// Rejected: non-finite numbers, radius <= 0, fewer than 3 vertices, repeated
/// consecutive vertices (including last == first), zero area, self-intersection.
void validate_obstacles(const std::vector<Obstacle>& obstacles);

}  // namespace lunarsite
