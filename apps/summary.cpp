#include "summary.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <string>

#include "lunarsite/lunarsite.hpp"

namespace site_decider {
namespace {
std::string f(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string f(const char* format, ...) {
  char b[512];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(b, sizeof b, format, ap);
  va_end(ap);
  return b;
}
}  // namespace

void print_summary(std::ostream& out, const lunarsite::Mission& m, const lunarsite::PlanResult& r) {
  using namespace lunarsite;
  out << "site_decider " << version() << " — " << m.scenario.source << "\n";
  if (r.reach) {
    const ReachResult& t = *r.reach;
    if (has_solution(t.status)) {
      out << f("solved reach: %.4f km (%s; tf %.2f s, fuel %.2f kg, %d intervals, %d Ipopt iterations, %.2f s)\n",
               t.x_max / 1000.0, to_string(t.status), t.tf, t.fuel_used, t.intervals, t.iterations, t.total_seconds);
      double smoothing = 0;  // MeshOptions::control_smoothing, when a hard first solve brought it in
      for (const MeshIteration& h : t.history) smoothing = std::max(smoothing, h.control_smoothing);
      if (smoothing > 0)
        out << f("              with control smoothing %g on the re-solves (the first took %d Ipopt iterations; "
                 "docs/reach-performance.md)\n",
                 smoothing, t.history.front().iterations);
    } else {
      out << "solved reach: none (" << to_string(t.status) << ")\n";
    }
  } else if (r.footprint) {
    const Footprint& fp = *r.footprint;
    const std::string motion = describe_motion(fp);
    if (fp.status == FootprintStatus::kCircle)  // no sweep: a lander at rest, or moving only vertically
      out << f("footprint:    circle of %.4f km (%s: the planar reach; %d Ipopt iterations, %.1f s)\n", fp.ahead_km,
               motion.c_str(), fp.iterations, fp.seconds);
    else if (fp.contour)
      out << f("footprint:    ahead %.4f km, across %.4f km, behind %.4f km%s (%s; %s; %d bearing "
               "solves, %d Ipopt iterations, interpolation error %.2g (%.2g m), %.1f s)\n",
               fp.ahead_km, fp.across_km, fp.behind_km,
               fp.recentred ? f(" about (%.4f, %.4f) km, the ground point outside", fp.center_km.x, fp.center_km.y).c_str()
                            : "",
               to_string(fp.status), motion.c_str(), fp.bearing_solves, fp.iterations, fp.max_interpolation_error,
               fp.max_interpolation_error_m, fp.seconds);
    else
      out << f("footprint:    none (%s; %s; %d bearing solves, %d Ipopt iterations, %.1f s)\n", to_string(fp.status),
               motion.c_str(), fp.bearing_solves, fp.iterations, fp.seconds);
  } else {
    out << "solved reach: not solved (a radius is given)\n";
  }
  if (r.given_radius_km)
    out << f("given radius: %.4f km (from the %s)\n", *r.given_radius_km,
             m.options.radius_km ? "--radius option" : "scenario");
  if (r.radius_km > 0) out << f("radius used:  %.4f km (%s)\n", r.radius_km, to_string(r.radius_source));
  if (r.decision) {
    // Why the others are not: "0 feasible / 120 total" alone did not say whether they lay on
    // obstacles or were cut off from the target.
    int feasible = 0, inside = 0, cut_off = 0;
    for (const auto& c : r.decision->candidates) {
      feasible += c.status == CandidateStatus::kReachable;
      inside += c.status == CandidateStatus::kInsideObstacle;
      cut_off += c.status == CandidateStatus::kUnreachable;
    }
    out << "candidates: " << feasible << " feasible / " << r.decision->candidates.size() << " total";
    std::string why;
    if (inside > 0) why = f("%d on an obstacle", inside);
    if (cut_off > 0) why += (why.empty() ? "" : ", ") + f("%d with no path to the target", cut_off);
    if (r.clearance_km > 0)
      why += (why.empty() ? "" : "; ") + f("obstacles grown by the rover clearance, %.6g km", r.clearance_km);
    if (!why.empty()) out << " (" << why << ")";
    out << "\n";
  }
  if (const Candidate* c = r.chosen()) {
    const SiteDecision& d = *r.decision;
    const std::size_t pieces = d.best_path.pieces.size();
    out << f("chosen site: candidate %d at (%.4f, %.4f) km, bearing %.2f deg; rover path %.4f km (%zu %s)\n",
             c->index, c->position.x, c->position.y, c->bearing_deg, d.best_path.length, pieces,
             pieces == 1 ? "piece" : "pieces");
    if (d.refined)
      out << f("refined site:  (%.4f, %.4f) km, bearing %.4f deg; rover path %.4f km\n", d.refined->position.x,
               d.refined->position.y, d.refined->bearing_deg, d.refined->path_length);
  }
  if (r.divert) {
    const Divert& dv = *r.divert;
    if (has_solution(dv.reach.status))
      out << f("divert:       along %.2f deg, lands %.1f m from the site (%stf %.2f s, fuel %.2f kg, %d intervals",
               units::bearing_deg(dv.bearing), dv.miss_km * 1000,
               dv.reach.status == ReachStatus::kConverged ? "" : (std::string(to_string(dv.reach.status)) + "; ").c_str(),
               dv.reach.tf, dv.reach.fuel_used, dv.reach.intervals)
          << (dv.from_footprint ? std::string(": the footprint's planar solve, no solve of its own)\n")
                                : f(", %d Ipopt iterations, %.2f s)\n", dv.reach.iterations, dv.reach.total_seconds));
    else
      out << "divert:       not solved (" << to_string(dv.reach.status) << ": " << dv.reach.reason << ")\n";
  }
  if (r.decision) {
    const PlannerStats& s = r.decision->stats;
    out << f("timings: reach %.3f s, graph %.3f s (%zu nodes, %zu edges), search %.3f s, refine %.3f s\n",
             r.reach ? r.reach->total_seconds : r.footprint ? r.footprint->seconds : 0.0, s.build_seconds, s.graph_nodes, s.graph_edges, s.search_seconds,
             s.refine_seconds);
  }
}

}  // namespace site_decider
