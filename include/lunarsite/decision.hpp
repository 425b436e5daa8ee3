#pragma once
/// @file decision.hpp
/// Landing-site choice (the paper's Sections 2-3, corrected): candidates on the
/// reachable contour, a single-source shortest-path search from the original site,
/// and the candidate with the shortest rover path (ties go to the lowest index).
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/contour.hpp"
#include "lunarsite/geometry/types.hpp"
#include "lunarsite/path.hpp"

namespace lunarsite {

/// The most candidates a query may ask for: the scenario check, the CLI and the library
/// all use this one limit. Candidates are sinks of the graph (no candidate-to-candidate
/// edges), so the graph grows linearly with their number.
inline constexpr int kMaxCandidates = 100000;

struct PlannerOptions {
  /// Rover clearance c (km): obstacles are inflated by c (circles r + c; polygons by
  /// their Minkowski sum with a disk of radius c). Candidates need c of clearance too.
  double clearance = 0.0;
  /// Search the contour near the best candidate for the exact minimizer of path length.
  bool refine_site = true;
  /// Size guard: a graph larger than this is refused with LimitExceeded.
  std::size_t max_graph_nodes = 4'000'000;
  std::size_t max_graph_edges = 40'000'000;
  /// Threads for the graph's segment tests (1: none are started; 0: one per hardware thread).
  /// The graph, and so every answer, is identical for any number.
  unsigned threads = 1;
  /// Return the visibility graph's edges (segments and arcs) in SiteDecision::graph_edges.
  bool export_graph = false;
  /// Polled in the graph build, the search and the refinement (at least every few ms of
  /// work); when it returns true the call throws Cancelled.
  std::function<bool()> cancel;
};

struct SiteQuery {
  /// The reachable boundary, km; candidate bearings are about its centre (the lander's ground
  /// point, or a recentred footprint's centre, footprint.hpp).
  Contour contour;
  Vec2 target;                     ///< original landing site, km
  int candidates = 120;            ///< candidate k is at bearing 2 pi k / candidates, 1..kMaxCandidates
  std::vector<Obstacle> obstacles;
  PlannerOptions options;
};

enum class CandidateStatus {
  kReachable,       ///< free, and a path to the target exists
  kInsideObstacle,  ///< inside or on the boundary of an obstacle (obstacle names it)
  kUnreachable,     ///< free, but enclosed away from the target
};

struct Candidate {
  int index = 0;
  double bearing_deg = 0.0;
  Vec2 position;
  CandidateStatus status = CandidateStatus::kReachable;
  std::optional<std::size_t> obstacle;  ///< input index of the obstacle it lies in
  double path_length = 0.0;             ///< km; +inf unless reachable
};

enum class SiteOutcome {
  kChosen,                ///< best is set
  kTargetInsideObstacle,  ///< the target lies strictly inside an obstacle
  kTargetEnclosed,        ///< obstacles enclose the target: no path leaves it
  kNoFeasibleCandidate,   ///< every candidate lies on an obstacle
  kNoReachableCandidate,  ///< free candidates exist, but none connects to the target
};
const char* to_string(SiteOutcome o);

struct RefinedSite {
  double bearing_deg = 0.0;
  Vec2 position;
  double path_length = 0.0;
  Path path;  ///< from the refined site to the target
};

struct PlannerStats {
  std::size_t obstacle_pieces = 0;  ///< basic obstacles after inflation
  std::size_t graph_nodes = 0;
  std::size_t graph_edges = 0;
  std::size_t segment_tests = 0;
  double tolerance_km = 0.0;
  double prepare_seconds = 0.0;
  double build_seconds = 0.0;
  double search_seconds = 0.0;
  double refine_seconds = 0.0;
};

struct SiteDecision {
  SiteOutcome outcome = SiteOutcome::kChosen;
  std::string reason;  ///< human-readable explanation of the outcome
  std::vector<Candidate> candidates;
  std::optional<int> best;  ///< index of the chosen candidate
  Path best_path;           ///< from the chosen site to the target
  std::optional<RefinedSite> refined;
  std::optional<std::size_t> target_obstacle;  ///< for kTargetInsideObstacle
  PlannerStats stats;
  std::vector<PathPrimitive> graph_edges;  ///< when options.export_graph
  /// Obstacles (indices into the query's list) too small to block anything at the map's
  /// tolerance, the clearance included (PreparedMap::unresolved_obstacles).
  std::vector<std::size_t> unresolved_obstacles;
};

/// A map prepared once for many queries: the obstacles validated, inflated by the rover
/// clearance and indexed, in a local frame centred on `origin` (recentring, tolerance.hpp),
/// with the tolerance of a map that reaches `extent_km` from it (at least the obstacles'
/// own extent). The footprint's bearings, dispersion cases and re-plans on one map reuse it.
/// Cheap to copy (shared, immutable); safe to query from several threads.
class PreparedMap {
 public:
  /// Throws InvalidObstacle / InvalidParameter as decide_site does.
  PreparedMap(const std::vector<Obstacle>& obstacles, double clearance_km, Vec2 origin, double extent_km = 0.0);
  const std::vector<Obstacle>& obstacles() const;
  double clearance_km() const;
  Vec2 origin() const;
  /// How far from the origin queries may reach (km): the prepared tolerance fits them.
  double extent_km() const;
  double tolerance_km() const;
  /// Obstacles that block nothing at tolerance_km(): circles whose radius plus the clearance
  /// is at most the tolerance (geometry/tolerance.hpp). A path may cross them, and a point
  /// inside one is on its boundary. Indices into obstacles(), in order. (A polygon however
  /// thin blocks the paths that cross it.)
  const std::vector<std::size_t>& unresolved_obstacles() const;
  /// True when the contour and the target lie within extent_km() of the origin.
  bool covers(const Contour& contour, Vec2 target) const;

  struct Data;  ///< the prepared obstacle set (internal)
  const Data& data() const { return *data_; }

 private:
  std::shared_ptr<const Data> data_;
};

/// The decision on a prepared map: as decide_site(query) with the map's obstacles and
/// clearance; `query.obstacles` must be empty and `query.options.clearance` equal to the
/// map's (else InvalidParameter "obstacles" / "options.clearance"), and the query must lie
/// within the map's extent (else InvalidParameter "contour"). decide_site(query) is this
/// call on PreparedMap(query.obstacles, query.options.clearance, contour centre, extent).
SiteDecision decide_site(const PreparedMap& map, const SiteQuery& query);

/// Bearing of candidate k of `count`, rad: 2 pi k / count.
double candidate_bearing(int k, int count);

/// The shortest obstacle-free path from `from` to `to` (km), or nullopt when none exists
/// (an end strictly inside an obstacle, or the two ends in different free regions).
/// Uses options.clearance and the size guard; throws as decide_site does.
std::optional<Path> shortest_path(const std::vector<Obstacle>& obstacles, Vec2 from, Vec2 to,
                                  const PlannerOptions& options = {});

/// What decide_site(query) refuses before any work, the contour aside: the target, the
/// candidate count, the clearance and the obstacles (InvalidParameter / InvalidObstacle, named
/// as decide_site names them). plan() calls it before its reach solve, so that data the
/// decision would refuse is refused at once, not after the solve.
void validate_site_inputs(const SiteQuery& query);

/// Decides the site. Throws InvalidObstacle / InvalidParameter for malformed input (fields
/// named as in SiteQuery: "contour", "target", "candidates", "options.clearance"),
/// LimitExceeded when the graph would exceed the size guard and Cancelled when
/// options.cancel asks; every other outcome is a value.
SiteDecision decide_site(const SiteQuery& query);

}  // namespace lunarsite
