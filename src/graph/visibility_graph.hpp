#pragma once
// The tangent visibility graph of a set of circles and polygons (Section 3 of the
// paper, made exact: tangent points from angles, never from slope-intercept lines).
//
// Nodes: the query points, polygon vertices that are convex toward free space, and
// the tangent points of point-circle, vertex-circle and circle-circle (outer and inner)
// tangents, plus the points where a circle's boundary meets another obstacle's. Nodes
// strictly inside another obstacle are dropped.
// Edges: free straight segments that are tangent at both ends (a polygon side is one
// of them), and arcs between consecutive nodes of a circle that no other obstacle covers.
// No cusps: every circle node exists twice, once per sense of travel (counter-clockwise,
// clockwise); a segment leaves a circle in the sense it arrived and arcs keep their sense.
#include <cstdint>
#include <functional>
#include <vector>

#include "geometry/obstacle_set.hpp"
#include "lunarsite/graph/dijkstra.hpp"
#include "lunarsite/path.hpp"

namespace lunarsite::graph {

struct Node {
  enum Kind : std::uint8_t { kPoint, kVertex, kCircle };
  Vec2 p;
  Kind kind = kPoint;
  long piece = -1;          // polygon piece (kVertex) or circle piece (kCircle)
  std::uint32_t vertex = 0; // vertex index in the piece's ring (kVertex)
  double angle = 0.0;       // kCircle: angle of p about the centre, [0, 2pi)
  int sense = 0;            // kCircle: +1 counter-clockwise, -1 clockwise
};

struct BuildLimits {
  std::size_t max_nodes = 4'000'000;
  std::size_t max_edges = 40'000'000;  ///< checked while edges are found, before they are stored
  unsigned threads = 1;  ///< worker threads for the segment tests; 0: one per hardware thread
  /// Polled once per outer item of each loop, from the worker threads (so it must be
  /// thread-safe); true throws Cancelled.
  const std::function<bool()>* cancel = nullptr;
};

/// What a query point is in the graph.
enum class PointRole : std::uint8_t {
  kOff,   ///< no edges (a point inside an obstacle)
  kHub,   ///< edges both ways, to every visible hub, vertex and tangent (the search's source)
  kSink,  ///< edges only into it, and none from other points: a shortest path never bends at a
          ///< free point, so sinks (candidates) need no edges among themselves
};

class VisibilityGraph {
 public:
  /// `points` become nodes 0..points.size()-1, with the given roles.
  VisibilityGraph(const geom::ObstacleSet& obstacles, const std::vector<Vec2>& points,
                  const std::vector<PointRole>& roles, BuildLimits limits = {});

  const CsrGraph& csr() const { return csr_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  std::size_t edge_count() const { return csr_.target.size(); }
  std::size_t segment_tests() const { return segment_tests_; }

  /// Every edge once (segments with the lower node id first, arcs counter-clockwise),
  /// leaving out the edges of node `skip`.
  std::vector<PathPrimitive> edge_geometry(std::uint32_t skip) const;

  /// The path from the source of `sp` to `node`, in travel order from the source.
  Path path_to(const ShortestPaths& sp, std::uint32_t node) const;

  /// Shortest distance from the source of `sp` to a free point q that is not a node
  /// (+inf if unreachable); when `path` is given it receives the path from the source to q.
  double distance_to_point(const ShortestPaths& sp, Vec2 q, Path* path, geom::QueryScratch& s) const;

 private:
  struct Ring {  // the nodes on one circle, sorted by angle
    std::vector<double> angle;
    std::vector<std::uint32_t> ccw_id;  // cw id = ccw id + 1
    std::vector<char> arc_free;         // arc from k to k+1 (cyclic) is uncovered
  };
  struct Work;  // the parallel loop and the edge budget of one build step
  std::vector<std::size_t> add_points_and_vertices(const std::vector<Vec2>& points, const std::vector<PointRole>& roles,
                                                   geom::QueryScratch& s);
  void add_point_pairs(Work& work);
  void add_point_circle_tangents(Work& work, const std::vector<std::size_t>& circles);
  void add_bitangents(Work& work, const std::vector<std::size_t>& circles);
  void add_arcs(const std::vector<std::size_t>& circles, geom::QueryScratch& s);
  void finish();
  long own_convex(const Node& u) const;
  std::uint32_t add_circle_node(long piece, double angle);
  bool tangent_at_vertex(const Node& u, Vec2 q) const;
  void add_edge(std::uint32_t a, std::uint32_t b, double len, std::uint8_t kind);
  void check_limits() const;

  const geom::ObstacleSet& obs_;
  BuildLimits limits_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> pointlike_;  // hub points and vertex nodes
  std::vector<std::uint32_t> sinks_;      // sink points
  std::vector<Ring> rings_;               // indexed by piece id (empty for polygons)
  std::vector<std::uint32_t> ef_, et_;
  std::vector<double> ew_;
  std::vector<std::uint8_t> ek_;
  CsrGraph csr_;
  std::vector<std::uint8_t> edge_kind_;  // by CSR slot: 0 segment, 1 arc
  std::size_t segment_tests_ = 0;
};

}  // namespace lunarsite::graph
