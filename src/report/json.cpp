#include <nlohmann/json.hpp>

#include <cmath>

#include "lunarsite/report.hpp"
#include "lunarsite/version.hpp"
#include "report/common.hpp"

namespace lunarsite {
namespace {
using nlohmann::json;
json pt(Vec2 p) { return json::array({p.x, p.y}); }
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json primitive(const PathPrimitive& p) {
  if (const auto* s = std::get_if<PathSegment>(&p))
    return {{"type", "segment"}, {"from", pt(s->from)}, {"to", pt(s->to)}, {"length_km", length(p)}};
  const auto& a = std::get<PathArc>(p);
  return {{"type", "arc"},         {"center", pt(a.center)},          {"radius_km", a.radius},
          {"start_angle_rad", a.start_angle}, {"end_angle_rad", a.end_angle},
          {"direction", a.direction > 0 ? "ccw" : "cw"}, {"length_km", length(p)}};
}
json path(const Path& p) {
  json pieces = json::array();
  for (const auto& q : p.pieces) pieces.push_back(primitive(q));
  return {{"length_km", num(p.length)}, {"primitives", pieces}};
}
const char* status_name(CandidateStatus s) {
  switch (s) {
    case CandidateStatus::kReachable: return "reachable";
    case CandidateStatus::kInsideObstacle: return "inside_obstacle";
    case CandidateStatus::kUnreachable: return "unreachable";
  }
  return "unknown";
}
}  // namespace

std::string to_json(const DecisionReport& r) {
  const Scenario& sc = *r.scenario;
  const SiteDecision& d = *r.decision;
  json obstacles = json::array();
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) {
      obstacles.push_back({{"circle", {{"center", pt(c->center)}, {"radius", c->radius}}}});
    } else {
      json v = json::array();
      for (Vec2 p : std::get<Polygon>(o).vertices) v.push_back(pt(p));
      obstacles.push_back({{"polygon", v}});
    }
  }
  const VehicleParams& vp = sc.vehicle;
  json vehicle = {{"m0", vp.m0},         {"m_min", vp.m_min},
                  {"h0", vp.h0},         {"td_min", vp.td_min},
                  {"td_max", vp.td_max}, {"tatt_max", vp.tatt_max},
                  {"izz", vp.izz},       {"arm", vp.arm},
                  {"theta_min_deg", vp.theta_min / report::kDeg}, {"theta_max_deg", vp.theta_max / report::kDeg},
                  {"q_max_deg_s", vp.q_max / report::kDeg},      {"g", vp.g},
                  {"isp", vp.isp},       {"g0", vp.g0},
                  {"attitude_fuel", vp.attitude_fuel == AttitudeFuel::kSigned ? "signed" : "absolute"}};
  json input = {{"file", sc.source},
                {"lander", {{"position", pt(sc.lander)}}},
                {"target", pt(sc.target)},
                {"reachable", {{"radius", sc.radius ? json(*sc.radius) : json(nullptr)}, {"candidates", sc.candidates}}},
                {"obstacles", obstacles},
                {"vehicle", vehicle},
                {"rover", {{"clearance", sc.clearance}}}};
  json cands = json::array();
  int feasible = 0;
  for (const auto& c : d.candidates) {
    feasible += c.status == CandidateStatus::kReachable;
    cands.push_back({{"index", c.index},
                     {"bearing_deg", c.bearing_deg},
                     {"position", pt(c.position)},
                     {"feasible", c.status == CandidateStatus::kReachable},
                     {"status", status_name(c.status)},
                     {"reason", c.status == CandidateStatus::kInsideObstacle
                                    ? "inside or on obstacle #" + std::to_string(*c.obstacle)
                                    : (c.status == CandidateStatus::kUnreachable ? "no path to the target" : "")},
                     {"obstacle", c.obstacle ? json(*c.obstacle) : json(nullptr)},
                     {"path_length_km", num(c.path_length)}});
  }
  json out = {{"lunarsite_version", kVersion},
              {"input", input},
              {"radius", {{"km", r.radius}, {"source", r.radius_source}}},
              {"outcome", to_string(d.outcome)},
              {"reason", d.reason},
              {"candidates_feasible", feasible},
              {"candidates_total", static_cast<int>(d.candidates.size())},
              {"candidates", cands}};
  if (d.best) {
    const auto& c = d.candidates[static_cast<std::size_t>(*d.best)];
    out["chosen"] = {{"index", c.index}, {"bearing_deg", c.bearing_deg}, {"position", pt(c.position)},
                     {"path", path(d.best_path)}};
  } else {
    out["chosen"] = nullptr;
  }
  if (d.refined) {
    out["refined"] = {{"bearing_deg", d.refined->bearing_deg},
                      {"position", pt(d.refined->position)},
                      {"path", path(d.refined->path)}};
  } else {
    out["refined"] = nullptr;
  }
  if (r.reach) {
    const ReachResult& t = *r.reach;
    json hist = json::array();
    for (const auto& h : t.history)
      hist.push_back({{"intervals", h.intervals}, {"iterations", h.iterations}, {"seconds", h.seconds},
                      {"x_max_m", -h.objective}, {"error_estimate", h.max_error}, {"solver", h.solver_message}});
    json traj = {{"status", to_string(t.status)},   {"reason", t.reason},
                 {"x_max_m", t.x_max},              {"tf_s", t.tf},
                 {"fuel_used_kg", t.fuel_used},     {"iterations", t.iterations},
                 {"intervals", t.intervals},        {"error_estimate", t.error_estimate},
                 {"solve_seconds", t.solve_seconds}, {"mesh_history", hist}};
    if (t.simulation) {
      const auto& s = *t.simulation;
      traj["simulation"] = {{"h_final_m", s.h_final},         {"vx_final_m_s", s.vx_final},
                            {"vh_final_m_s", s.vh_final},     {"x_miss_m", s.x_miss},
                            {"min_altitude_m", s.min_altitude}, {"max_theta_violation_rad", s.max_theta_violation},
                            {"max_q_violation_rad_s", s.max_q_violation}, {"max_mass_violation_kg", s.max_mass_violation}};
    }
    out["trajectory"] = traj;
  } else {
    out["trajectory"] = nullptr;
  }
  const PlannerStats& st = d.stats;
  out["stats"] = {{"obstacle_pieces", st.obstacle_pieces}, {"graph_nodes", st.graph_nodes},
                  {"graph_edges", st.graph_edges},         {"segment_tests", st.segment_tests},
                  {"tolerance_km", st.tolerance_km},       {"prepare_seconds", st.prepare_seconds},
                  {"build_seconds", st.build_seconds},     {"search_seconds", st.search_seconds},
                  {"refine_seconds", st.refine_seconds}};
  return out.dump(2) + "\n";
}

}  // namespace lunarsite
