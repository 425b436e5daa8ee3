#include <nlohmann/json.hpp>

#include <cmath>

#include "lunarsite/errors.hpp"
#include "lunarsite/report.hpp"
#include "lunarsite/units.hpp"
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

namespace report {
void require_trajectory(const ReachResult& reach) {
  if (reach.trajectory.empty()) throw InvalidParameter("reach.trajectory", "is empty: the reach was not solved");
}
std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}
std::string json_escape(const std::string& s) {
  const std::string q = json(s).dump();
  return q.substr(1, q.size() - 2);
}
View checked(const Mission& m, const PlanResult& r) {
  auto bad = [](const std::string& field, const std::string& what) { throw InvalidParameter(field, what); };
  View v{m.scenario, r};
  switch (r.status) {
    case PlanStatus::kCancelled: throw InvalidParameter("result", "a cancelled or default plan result has nothing to report");
    case PlanStatus::kChosen:
    case PlanStatus::kChosenUnconverged:
    case PlanStatus::kNoSite:
      if (!r.decision) bad("result.decision", "is missing for status " + std::string(to_string(r.status)));
      if (!r.contour || !r.contour->valid()) bad("result.contour", "is missing or invalid");
      break;
    case PlanStatus::kReachFailed:  // the reach solve's, or a moving lander's footprint's
      if (!r.reach && !r.footprint) bad("result.reach", "and result.footprint are missing for status reach_failed");
      break;
    case PlanStatus::kRadiusBeyondReach:
      if (!r.reach) bad("result.reach", "is missing for status " + std::string(to_string(r.status)));
      break;
  }
  if (r.decision) {
    const SiteDecision& d = *r.decision;
    for (std::size_t i = 0; i < d.candidates.size(); ++i) {
      if (d.candidates[i].index != static_cast<int>(i)) bad("result.decision.candidates", "indices are not 0..K-1");
      if (d.candidates[i].obstacle && *d.candidates[i].obstacle >= m.scenario.obstacles.size())
        bad("result.decision.candidates", "names an obstacle the mission does not have");
    }
    if (d.best && (*d.best < 0 || static_cast<std::size_t>(*d.best) >= d.candidates.size()))
      bad("result.decision.best", "is not a candidate index");
    if (d.target_obstacle && *d.target_obstacle >= m.scenario.obstacles.size())
      bad("result.decision.target_obstacle", "names an obstacle the mission does not have");
    v.decision = &d;
  }
  v.chosen = r.chosen();
  if ((r.status == PlanStatus::kChosen || r.status == PlanStatus::kChosenUnconverged) && !v.chosen)
    bad("result.decision.best", "is missing for a chosen site");
  return v;
}
}  // namespace report

std::string to_json(const Mission& m, const PlanResult& r, const JsonOptions& jo) {
  auto secs = [&jo](double s) { return jo.timings ? json(s) : json(nullptr); };
  const report::View view = report::checked(m, r);
  const Scenario& sc = m.scenario;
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
  json vehicle = json::object();
  for (const VehicleField& f : kVehicleFields) vehicle[f.key] = vp.*f.member / f.to_si;
  vehicle["attitude_fuel"] = vp.attitude_fuel == AttitudeFuel::kSigned ? "signed" : "absolute";
  json input = {{"file", sc.source},
                {"lander", {{"position", pt(sc.lander)}, {"velocity", sc.lander_velocity}}},
                {"target", pt(sc.target)},
                {"reachable", {{"radius", sc.radius ? json(*sc.radius) : json(nullptr)},
                               {"candidates", m.options.candidates > 0 ? m.options.candidates : sc.candidates},
                               {"footprint_tolerance", sc.footprint_tolerance}}},
                {"obstacles", obstacles},
                {"vehicle", vehicle},
                {"rover", {{"clearance", r.clearance_km}}}};
  json cands = json::array();
  int feasible = 0;
  const SiteDecision* d = view.decision;
  if (d)
    for (const auto& c : d->candidates) {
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
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json out = {{"lunarsite_version", kVersion},
              {"input", input},
              {"status", to_string(r.status)},
              {"warnings", r.warnings},
              {"radius",
               {{"km", r.radius_km > 0 ? json(r.radius_km) : json(nullptr)},
                {"source", to_string(r.radius_source)},
                {"given_km", opt(r.given_radius_km)},
                {"solved_km", opt(r.solved_radius_km)}}},
              {"outcome", d ? json(to_string(d->outcome)) : json(nullptr)},
              {"reason", r.reason},
              {"candidates_feasible", feasible},
              {"candidates_total", d ? static_cast<int>(d->candidates.size()) : 0},
              {"candidates", cands}};
  if (const Candidate* c = view.chosen) {
    out["chosen"] = {{"index", c->index}, {"bearing_deg", c->bearing_deg}, {"position", pt(c->position)},
                     {"path", path(d->best_path)}};
  } else {
    out["chosen"] = nullptr;
  }
  if (view.chosen && d->refined) {
    out["refined"] = {{"bearing_deg", d->refined->bearing_deg},
                      {"position", pt(d->refined->position)},
                      {"path", path(d->refined->path)}};
  } else {
    out["refined"] = nullptr;
  }
  if (r.reach) {
    const ReachResult& t = *r.reach;
    json hist = json::array();
    for (const auto& h : t.history)
      hist.push_back({{"intervals", h.intervals}, {"iterations", h.iterations}, {"seconds", secs(h.seconds)},
                      {"x_max_m", -h.objective}, {"error_estimate", h.max_error}, {"solver", h.solver_message},
                      {"control_smoothing", h.control_smoothing}, {"warm_duals", h.warm_duals}});
    const bool solved = has_solution(t.status);
    json traj = {{"status", to_string(t.status)},   {"reason", t.reason},
                 {"x_max_m", solved ? json(t.x_max) : json(nullptr)},
                 {"tf_s", solved ? json(t.tf) : json(nullptr)},
                 {"fuel_used_kg", solved ? json(t.fuel_used) : json(nullptr)}, {"iterations", t.iterations},
                 {"intervals", t.intervals},        {"error_estimate", t.error_estimate},
                 {"solve_seconds", secs(t.solve_seconds)}, {"mesh_history", hist}};
    // d x_max / d (start), from the multipliers (docs/transcription.md, "Sensitivity to the initial state").
    const Eigen::VectorXd& sv = t.initial_sensitivity;
    if (solved && sv.size() == LanderModel::kQ + 1) {  // the planar model's states
      traj["sensitivity"] = {{"h0_m_per_m", sv[LanderModel::kH]},
                             {"m0_m_per_kg", t.m0_sensitivity},
                             {"vx0_m_per_m_s", sv[LanderModel::kVx]},
                             {"vh0_m_per_m_s", sv[LanderModel::kVh]}};
    } else {
      traj["sensitivity"] = nullptr;
    }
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
  if (r.footprint) {
    const Footprint& f = *r.footprint;
    json solves = json::array();
    for (const BearingSolve& s : f.solves) {
      // ahead and behind (offsets 0 and pi) are their own mirror images, to the bit
      const double bearing = units::bearing_deg(f.velocity_bearing + s.offset);
      solves.push_back({{"bearing_deg", bearing},
                        {"mirrored_deg", s.on_axis() ? bearing : units::bearing_deg(f.velocity_bearing - s.offset)},
                        {"r_km", has_solution(s.status) ? json(s.r_m / 1000) : json(nullptr)},
                        {"status", to_string(s.status)},
                        {"iterations", s.iterations},
                        {"reused", s.reused},
                        {"warped", s.warped},
                        {"seconds", secs(s.seconds)},
                        {"check_error", std::isnan(s.check_error) ? json(nullptr) : json(s.check_error)},
                        {"slope_km_per_rad", has_solution(s.status) && std::isfinite(s.slope_m_per_rad)
                                                 ? json(s.slope_m_per_rad / 1000)
                                                 : json(nullptr)}});
    }
    const bool c = f.contour.has_value();
    out["footprint"] = {{"status", to_string(f.status)},
                        {"reason", f.reason},
                        {"velocity_bearing_deg", units::bearing_deg(f.velocity_bearing)},
                        {"center", pt(f.center_km)},
                        {"recentred", f.recentred},
                        {"speed_m_s", f.speed},
                        {"vertical_velocity_m_s", f.vertical_velocity},
                        {"ahead_km", c ? json(f.ahead_km) : json(nullptr)},
                        {"behind_km", c ? json(f.behind_km) : json(nullptr)},
                        {"across_km", c ? json(f.across_km) : json(nullptr)},
                        {"interpolation", c ? json(to_string(f.interpolation)) : json(nullptr)},
                        {"interpolation_base", c ? json(to_string(f.base)) : json(nullptr)},
                        {"max_interpolation_error", c ? json(f.max_interpolation_error) : json(nullptr)},
                        {"max_interpolation_error_m", c ? json(f.max_interpolation_error_m) : json(nullptr)},
                        {"tolerance", sc.footprint_tolerance},
                        {"solves", solves},
                        {"bearing_solves", f.bearing_solves},
                        {"iterations", f.iterations},
                        {"seconds", secs(f.seconds)}};
  } else {
    out["footprint"] = nullptr;
  }
  if (r.divert) {  // a moving lander's trajectory to the chosen site (docs/moving-lander.md)
    const Divert& dv = *r.divert;
    const ReachResult& t = dv.reach;
    const bool ok = has_solution(t.status);
    json track = json::array();
    for (Vec2 p : dv.ground_track_km) track.push_back(pt(p));
    json div = {{"bearing_deg", units::bearing_deg(dv.bearing)},
                {"origin", pt(dv.origin_km)},
                {"status", to_string(t.status)},
                {"reason", t.reason},
                {"r_km", ok ? json(t.x_max / 1000) : json(nullptr)},
                {"tf_s", ok ? json(t.tf) : json(nullptr)},
                {"fuel_used_kg", ok ? json(t.fuel_used) : json(nullptr)},
                {"iterations", t.iterations},
                {"intervals", t.intervals},
                {"landing", ok ? pt(dv.landing_km) : json(nullptr)},
                {"miss_km", ok ? json(dv.miss_km) : json(nullptr)},
                {"ground_track", track},
                {"solve_seconds", secs(t.solve_seconds)},
                {"from_footprint", dv.from_footprint}};
    if (t.simulation)
      div["simulation"] = {{"h_final_m", t.simulation->h_final},
                           {"x_miss_m", t.simulation->x_miss},
                           {"y_final_m", t.simulation->y_final},
                           {"v_final_m_s", std::sqrt(std::pow(t.simulation->vx_final, 2) + std::pow(t.simulation->vy_final, 2) +
                                                     std::pow(t.simulation->vh_final, 2))}};
    else
      div["simulation"] = nullptr;
    out["divert"] = div;
  } else {
    out["divert"] = nullptr;
  }
  if (sc.projection) {  // lunar coordinates (docs/terrain.md)
    const MapProjection& pr = *sc.projection;
    auto geo = [&pr](Vec2 p) {
      const GeoPoint g = pr.to_geo(p);
      return json{{"lat", g.lat_deg}, {"lon", g.lon_deg}};
    };
    auto vertices = [&](const Path& p) {
      json v = json::array();
      if (!p.pieces.empty()) v.push_back(geo(start_point(p.pieces.front())));
      for (const auto& q : p.pieces) v.push_back(geo(end_point(q)));
      return v;
    };
    json g = {{"frame", {{"lat", pr.frame().lat_deg}, {"lon", pr.frame().lon_deg}}},
              {"proj", pr.proj_string()},
              {"lander", geo(sc.lander)},
              {"target", geo(sc.target)},
              {"chosen", nullptr},
              {"refined", nullptr}};
    if (view.chosen) g["chosen"] = {{"position", geo(view.chosen->position)}, {"path_vertices", vertices(d->best_path)}};
    if (view.chosen && d->refined)
      g["refined"] = {{"position", geo(d->refined->position)}, {"path_vertices", vertices(d->refined->path)}};
    out["geographic"] = g;
  } else {
    out["geographic"] = nullptr;
  }
  const PlannerStats st = d ? d->stats : PlannerStats{};
  out["stats"] = {{"obstacle_pieces", st.obstacle_pieces}, {"graph_nodes", st.graph_nodes},
                  {"graph_edges", st.graph_edges},         {"segment_tests", st.segment_tests},
                  {"tolerance_km", st.tolerance_km},       {"prepare_seconds", secs(st.prepare_seconds)},
                  {"build_seconds", secs(st.build_seconds)}, {"search_seconds", secs(st.search_seconds)},
                  {"refine_seconds", secs(st.refine_seconds)},
                  {"reach_seconds", secs(r.reach ? r.reach->total_seconds : r.footprint ? r.footprint->seconds : 0.0)},
                  {"total_seconds", secs(r.total_seconds)}};
  return out.dump(2) + "\n";
}

}  // namespace lunarsite
