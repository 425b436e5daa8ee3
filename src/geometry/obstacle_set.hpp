#pragma once
// Prepared obstacles: inflated by the clearance, indexed in a uniform grid, and
// queried with the tolerance policy of lunarsite/geometry/tolerance.hpp.
#include <cstdint>
#include <optional>
#include <vector>

#include "lunarsite/geometry/tolerance.hpp"
#include "lunarsite/geometry/types.hpp"

namespace lunarsite::geom {

struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& o) const { return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1; }
};

/// One basic obstacle of the prepared set: a circle, or a counter-clockwise simple polygon.
struct Piece {
  bool is_circle = true;
  Circle circle;                  // when is_circle
  std::vector<Vec2> ring;         // when !is_circle: counter-clockwise vertices
  Box box{0, 0, 0, 0};
  Vec2 bound_center;              // a disk that contains the piece (quick rejection)
  double bound_radius = 0.0;
  bool convex = true;             // polygon with no reflex vertex (exact)
  std::size_t source = 0;         // index of the input obstacle it came from
};

/// Per-query scratch space, so that one ObstacleSet can be queried from several threads.
struct QueryScratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t current = 0;
};

/// True when obstacle `o`, grown by `clearance`, can block no segment and contain no point at
/// tolerance `tol` (tolerance.hpp): a circle whose radius plus the clearance is at most
/// tol.abs. A polygon always can: a segment that crosses one of its sides is blocked however
/// thin it is (a wall).
bool blocks_nothing(const Obstacle& o, double clearance, Tolerance tol);

class ObstacleSet {
 public:
  /// `obstacles` must be valid (validate_obstacles). With clearance c > 0 a circle's radius
  /// grows by c and a polygon becomes its Minkowski sum with a disk of radius c, stored as
  /// the polygon, one rectangle per side and one disk per vertex.
  ObstacleSet(const std::vector<Obstacle>& obstacles, double clearance, Tolerance tol);

  std::size_t size() const { return pieces_.size(); }
  const Piece& piece(std::size_t i) const { return pieces_[i]; }
  const Tolerance& tolerance() const { return tol_; }
  /// Input obstacles that block nothing at this tolerance (blocks_nothing), in order.
  const std::vector<std::size_t>& unresolved() const { return unresolved_; }
  /// Bounding box of every piece (empty map: a unit box at the origin).
  const Box& bounds() const { return bounds_; }
  QueryScratch make_scratch() const;

  /// True when the open segment (a, b) enters some piece's interior by more than the
  /// tolerance. Pieces `skip1` and `skip2` are ignored (the circles a tangent touches).
  /// `hint`, when given, names a piece to try first and receives the blocking piece: runs
  /// of segments from one node tend to be blocked by the same obstacle.
  bool segment_blocked(Vec2 a, Vec2 b, QueryScratch& s, long skip1 = -1, long skip2 = -1,
                       long* hint = nullptr) const;

  /// A piece whose interior contains p by more than the tolerance, other than `skip`.
  std::optional<std::size_t> strictly_inside(Vec2 p, QueryScratch& s, long skip = -1) const;

  /// A piece whose closed region (interior or boundary, within the tolerance) contains p.
  std::optional<std::size_t> inside_or_on(Vec2 p, QueryScratch& s) const;

  /// Angles (rad) at which circle piece `ci`'s boundary meets other pieces' boundaries.
  std::vector<double> circle_breakpoints(std::size_t ci, QueryScratch& s) const;

  /// Piece-level tests, exposed for tests.
  bool piece_blocks_segment(const Piece& p, Vec2 a, Vec2 b) const;
  bool piece_strictly_contains(const Piece& p, Vec2 q) const;

 private:
  template <class F>
  void visit_box(const Box& b, QueryScratch& s, F&& f) const;
  template <class F>
  void visit_segment(Vec2 a, Vec2 b, QueryScratch& s, F&& f) const;
  void add_piece(Piece p);
  void begin_query(QueryScratch& s) const;
  long col(double x) const;  // grid cell of a coordinate, clamped to the grid
  long row(double y) const;
  void build_grid();

  std::vector<Piece> pieces_;
  std::vector<std::size_t> unresolved_;
  Tolerance tol_;
  Box bounds_{-1, -1, 1, 1};
  // uniform grid
  double gx0_ = 0, gy0_ = 0, cell_ = 1;
  long nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_items_;
};

}  // namespace lunarsite::geom
