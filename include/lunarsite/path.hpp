#pragma once
/// @file path.hpp
/// A rover path: straight segments and circular arcs, in km.
#include <variant>
#include <vector>

#include "lunarsite/geometry/types.hpp"

namespace lunarsite {

struct PathSegment {
  Vec2 from, to;
};

/// An arc of a circle, travelled from start_angle to end_angle (rad). direction is +1 for
/// counter-clockwise, -1 for clockwise; end_angle = start_angle + direction * sweep with
/// sweep in [0, 2*pi), so end_angle is not normalised. Its length is radius * sweep.
struct PathArc {
  Vec2 center;
  double radius = 0.0;
  double start_angle = 0.0;
  double end_angle = 0.0;
  int direction = 1;
};

using PathPrimitive = std::variant<PathSegment, PathArc>;

double length(const PathPrimitive& p);
Vec2 start_point(const PathPrimitive& p);
Vec2 end_point(const PathPrimitive& p);
/// The same primitive travelled the other way.
PathPrimitive reversed(const PathPrimitive& p);

struct Path {
  std::vector<PathPrimitive> pieces;
  double length = 0.0;  ///< sum of the pieces' lengths, km
};

}  // namespace lunarsite
