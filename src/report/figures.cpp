// Map figure (paper Fig. 4), trajectory panels (Fig. 3), GeoJSON and CSV.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "lunarsite/dynamics.hpp"
#include "lunarsite/report.hpp"
#include "report/common.hpp"

namespace lunarsite {
namespace report {
double nice_step(double span, int n) {
  const double raw = span / std::max(n, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}
}  // namespace report

namespace {
using report::fmt;
using report::fmtg;

// World (km) to SVG pixels, y up.
struct Frame {
  double x0, y0, x1, y1, s, ox, oy;
  double X(double x) const { return ox + (x - x0) * s; }
  double Y(double y) const { return oy + (y1 - y) * s; }
};

void extend(double& x0, double& y0, double& x1, double& y1, Vec2 p, double r = 0) {
  x0 = std::min(x0, p.x - r), y0 = std::min(y0, p.y - r), x1 = std::max(x1, p.x + r), y1 = std::max(y1, p.y + r);
}

std::string arc_path(const Frame& f, const PathArc& a) {
  const Vec2 s = a.center + a.radius * unit(a.start_angle), e = a.center + a.radius * unit(a.end_angle);
  const double sweep = std::abs(a.end_angle - a.start_angle);
  std::ostringstream o;
  o << "M" << fmt(f.X(s.x), 2) << "," << fmt(f.Y(s.y), 2);
  if (sweep >= 2 * report::kPi - 1e-9) {  // full circle: two halves
    const Vec2 m = a.center + a.radius * unit(a.start_angle + a.direction * report::kPi);
    o << " A" << fmt(a.radius * f.s, 2) << "," << fmt(a.radius * f.s, 2) << " 0 0 " << (a.direction > 0 ? 0 : 1) << " "
      << fmt(f.X(m.x), 2) << "," << fmt(f.Y(m.y), 2);
  }
  // y is flipped: counter-clockwise in the world is clockwise on screen (sweep-flag 0).
  o << " A" << fmt(a.radius * f.s, 2) << "," << fmt(a.radius * f.s, 2) << " 0 " << (sweep > report::kPi ? 1 : 0) << " "
    << (a.direction > 0 ? 0 : 1) << " " << fmt(f.X(e.x), 2) << "," << fmt(f.Y(e.y), 2);
  return o.str();
}

std::string primitive_path(const Frame& f, const PathPrimitive& p) {
  if (const auto* s = std::get_if<PathSegment>(&p))
    return "M" + fmt(f.X(s->from.x), 2) + "," + fmt(f.Y(s->from.y), 2) + " L" + fmt(f.X(s->to.x), 2) + "," +
           fmt(f.Y(s->to.y), 2);
  return arc_path(f, std::get<PathArc>(p));
}

std::vector<Vec2> sample(const Path& p, int per_arc = 48) {
  std::vector<Vec2> pts;
  for (const auto& q : p.pieces) {
    if (const auto* s = std::get_if<PathSegment>(&q)) {
      if (pts.empty()) pts.push_back(s->from);
      pts.push_back(s->to);
    } else {
      const auto& a = std::get<PathArc>(q);
      for (int i = pts.empty() ? 0 : 1; i <= per_arc; ++i)
        pts.push_back(a.center + a.radius * unit(a.start_angle + (a.end_angle - a.start_angle) * i / per_arc));
    }
  }
  return pts;
}
}  // namespace

std::string map_svg(const DecisionReport& r, bool show_graph) {
  const Scenario& sc = *r.scenario;
  const SiteDecision& d = *r.decision;
  double x0 = sc.target.x, y0 = sc.target.y, x1 = x0, y1 = y0;
  extend(x0, y0, x1, y1, sc.lander, r.radius);
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) extend(x0, y0, x1, y1, c->center, c->radius);
    else
      for (Vec2 v : std::get<Polygon>(o).vertices) extend(x0, y0, x1, y1, v);
  }
  const double pad = 0.05 * std::max(x1 - x0, y1 - y0) + 1e-9;
  x0 -= pad, y0 -= pad, x1 += pad, y1 += pad;
  const double W = 900, left = 70, top = 30, legend_w = 210;
  const double s = (W - left - 20) / (x1 - x0);
  const double H = top + (y1 - y0) * s + 60;
  const Frame f{x0, y0, x1, y1, s, left, top};
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fmt(W + legend_w, 0) << "\" height=\"" << fmt(H, 0)
    << "\" viewBox=\"0 0 " << fmt(W + legend_w, 0) << " " << fmt(H, 0) << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<title>lunarsite: landing-site decision for " << sc.source << "</title>\n"
    << "<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // Axes with ticks (km).
  const double step = report::nice_step(std::max(x1 - x0, y1 - y0), 8);
  o << "<g stroke=\"#ddd\" stroke-width=\"0.5\">\n";
  for (double t = std::ceil(x0 / step) * step; t <= x1; t += step)
    o << "<line x1=\"" << fmt(f.X(t), 1) << "\" y1=\"" << fmt(f.Y(y0), 1) << "\" x2=\"" << fmt(f.X(t), 1) << "\" y2=\""
      << fmt(f.Y(y1), 1) << "\"/>\n";
  for (double t = std::ceil(y0 / step) * step; t <= y1; t += step)
    o << "<line x1=\"" << fmt(f.X(x0), 1) << "\" y1=\"" << fmt(f.Y(t), 1) << "\" x2=\"" << fmt(f.X(x1), 1) << "\" y2=\""
      << fmt(f.Y(t), 1) << "\"/>\n";
  o << "</g>\n<rect x=\"" << fmt(f.X(x0), 1) << "\" y=\"" << fmt(f.Y(y1), 1) << "\" width=\"" << fmt((x1 - x0) * s, 1)
    << "\" height=\"" << fmt((y1 - y0) * s, 1) << "\" fill=\"none\" stroke=\"black\"/>\n<g>\n";
  for (double t = std::ceil(x0 / step) * step; t <= x1; t += step)
    o << "<line x1=\"" << fmt(f.X(t), 1) << "\" y1=\"" << fmt(f.Y(y0), 1) << "\" x2=\"" << fmt(f.X(t), 1) << "\" y2=\""
      << fmt(f.Y(y0) + 5, 1) << "\" stroke=\"black\"/><text x=\"" << fmt(f.X(t), 1) << "\" y=\"" << fmt(f.Y(y0) + 18, 1)
      << "\" text-anchor=\"middle\">" << fmtg(std::abs(t) < 1e-9 * step ? 0.0 : t) << "</text>\n";
  for (double t = std::ceil(y0 / step) * step; t <= y1; t += step)
    o << "<line x1=\"" << fmt(f.X(x0) - 5, 1) << "\" y1=\"" << fmt(f.Y(t), 1) << "\" x2=\"" << fmt(f.X(x0), 1)
      << "\" y2=\"" << fmt(f.Y(t), 1) << "\" stroke=\"black\"/><text x=\"" << fmt(f.X(x0) - 8, 1) << "\" y=\""
      << fmt(f.Y(t) + 4, 1) << "\" text-anchor=\"end\">" << fmtg(std::abs(t) < 1e-9 * step ? 0.0 : t) << "</text>\n";
  o << "<text x=\"" << fmt(f.X(0.5 * (x0 + x1)), 1) << "\" y=\"" << fmt(f.Y(y0) + 38, 1)
    << "\" text-anchor=\"middle\">x [km]</text>\n<text transform=\"translate(18," << fmt(f.Y(0.5 * (y0 + y1)), 1)
    << ") rotate(-90)\" text-anchor=\"middle\">y [km]</text>\n</g>\n";
  // Everything inside the plot area is clipped to it.
  o << "<clipPath id=\"plot\"><rect x=\"" << fmt(f.X(x0), 1) << "\" y=\"" << fmt(f.Y(y1), 1) << "\" width=\""
    << fmt((x1 - x0) * s, 1) << "\" height=\"" << fmt((y1 - y0) * s, 1) << "\"/></clipPath>\n<g clip-path=\"url(#plot)\">\n";
  // Obstacles; with a rover clearance c, a round-joined stroke of width 2c draws the
  // inflated region (the Minkowski sum with a disk) that the path keeps out of.
  auto shapes = [&](const std::string& extra) {
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const auto& ob = sc.obstacles[i];
      if (const auto* c = std::get_if<Circle>(&ob)) {
        o << "<circle cx=\"" << fmt(f.X(c->center.x), 2) << "\" cy=\"" << fmt(f.Y(c->center.y), 2) << "\" r=\""
          << fmt(c->radius * s, 2) << "\"" << extra << "><title>obstacle #" << i << " (crater)</title></circle>\n";
      } else {
        o << "<polygon points=\"";
        for (Vec2 v : std::get<Polygon>(ob).vertices) o << fmt(f.X(v.x), 2) << "," << fmt(f.Y(v.y), 2) << " ";
        o << "\"" << extra << "><title>obstacle #" << i << " (rock)</title></polygon>\n";
      }
    }
  };
  if (sc.clearance > 0) {
    o << "<g fill=\"#e8dfcc\" stroke=\"#e8dfcc\" stroke-linejoin=\"round\" stroke-width=\"" << fmt(2 * sc.clearance * s, 2)
      << "\">\n";
    shapes("");
    o << "</g>\n";
  }
  o << "<g fill=\"#c8b89a\" fill-opacity=\"0.75\" stroke=\"#6b5a3a\" stroke-width=\"1\">\n";
  shapes("");
  o << "</g>\n";
  if (show_graph) {
    o << "<g fill=\"none\" stroke=\"#2a9d2a\" stroke-width=\"0.4\" stroke-dasharray=\"2,2\" opacity=\"0.6\">\n";
    for (const auto& e : d.graph_edges) o << "<path d=\"" << primitive_path(f, e) << "\"/>\n";
    o << "</g>\n";
  }
  // Reachable circle.
  o << "<circle cx=\"" << fmt(f.X(sc.lander.x), 2) << "\" cy=\"" << fmt(f.Y(sc.lander.y), 2) << "\" r=\""
    << fmt(r.radius * s, 2) << "\" fill=\"none\" stroke=\"#1f4e9e\" stroke-width=\"1.2\" stroke-dasharray=\"6,3\"/>\n";
  // Optimal path.
  if (d.best) {
    o << "<path d=\"";
    for (const auto& p : d.best_path.pieces) o << primitive_path(f, p) << " ";
    o << "\" fill=\"none\" stroke=\"#d1008f\" stroke-width=\"2.2\"><title>optimal rover path, "
      << fmt(d.best_path.length, 4) << " km</title></path>\n";
  }
  o << "</g>\n";
  // Candidates.
  for (const auto& c : d.candidates) {
    const char* col = c.status == CandidateStatus::kReachable ? "#00b7c7"
                      : c.status == CandidateStatus::kInsideObstacle ? "#e03c31" : "#f29e1f";
    o << "<circle cx=\"" << fmt(f.X(c.position.x), 2) << "\" cy=\"" << fmt(f.Y(c.position.y), 2)
      << "\" r=\"2.6\" fill=\"" << col << "\"><title>candidate " << c.index << "</title></circle>\n";
  }
  auto marker = [&](Vec2 p, const char* fill, const char* label, double rad) {
    o << "<circle cx=\"" << fmt(f.X(p.x), 2) << "\" cy=\"" << fmt(f.Y(p.y), 2) << "\" r=\"" << rad << "\" fill=\"" << fill
      << "\" stroke=\"black\"/><text x=\"" << fmt(f.X(p.x) + 8, 2) << "\" y=\"" << fmt(f.Y(p.y) - 8, 2) << "\">" << label
      << "</text>\n";
  };
  marker(sc.lander, "#1f4e9e", "lander", 3.5);
  marker(sc.target, "#ffd400", "target", 6);
  if (d.best) marker(d.candidates[static_cast<std::size_t>(*d.best)].position, "#ff0000", "chosen site", 5.5);
  if (d.refined)
    o << "<circle cx=\"" << fmt(f.X(d.refined->position.x), 2) << "\" cy=\"" << fmt(f.Y(d.refined->position.y), 2)
      << "\" r=\"4\" fill=\"none\" stroke=\"#7a00cc\" stroke-width=\"1.5\"><title>refined site</title></circle>\n";
  // Legend.
  const double lx = W + 5, ly = top + 10;
  struct Item { const char* label; const char* kind; const char* color; };
  const Item items[] = {{"crater / rock", "box", "#c8b89a"},      {"rover clearance", "box", "#e8dfcc"},       {"reachable circle", "dash", "#1f4e9e"},
                        {"feasible candidate", "dot", "#00b7c7"},  {"candidate on obstacle", "dot", "#e03c31"},
                        {"unreachable candidate", "dot", "#f29e1f"}, {"optimal path", "line", "#d1008f"},
                        {"target", "big", "#ffd400"},              {"chosen site", "big", "#ff0000"},
                        {"refined site", "ring", "#7a00cc"},       {"graph edges", "dash", "#2a9d2a"}};
  o << "<g>\n<rect x=\"" << lx << "\" y=\"" << ly << "\" width=\"" << legend_w - 15 << "\" height=\""
    << 22 * (9 + (show_graph ? 1 : 0) + (sc.clearance > 0 ? 1 : 0)) + 10 << "\" fill=\"white\" stroke=\"#999\"/>\n";
  int row = 0;
  for (const auto& it : items) {
    if (!show_graph && std::string(it.label) == "graph edges") continue;
    if (!(sc.clearance > 0) && std::string(it.label) == "rover clearance") continue;
    const double y = ly + 18 + 22 * row++;
    const std::string k = it.kind;
    if (k == "box")
      o << "<rect x=\"" << lx + 8 << "\" y=\"" << y - 7 << "\" width=\"18\" height=\"12\" fill=\"" << it.color << "\" stroke=\"#6b5a3a\"/>";
    else if (k == "dash" || k == "line")
      o << "<line x1=\"" << lx + 8 << "\" y1=\"" << y << "\" x2=\"" << lx + 26 << "\" y2=\"" << y << "\" stroke=\"" << it.color
        << "\" stroke-width=\"2\"" << (k == "dash" ? " stroke-dasharray=\"4,2\"" : "") << "/>";
    else if (k == "ring")
      o << "<circle cx=\"" << lx + 17 << "\" cy=\"" << y << "\" r=\"4\" fill=\"none\" stroke=\"" << it.color << "\" stroke-width=\"1.5\"/>";
    else
      o << "<circle cx=\"" << lx + 17 << "\" cy=\"" << y << "\" r=\"" << (k == "big" ? 5 : 3) << "\" fill=\"" << it.color
        << "\" stroke=\"" << (k == "big" ? "black" : "none") << "\"/>";
    o << "<text x=\"" << lx + 34 << "\" y=\"" << y + 4 << "\">" << it.label << "</text>\n";
  }
  o << "</g>\n";
  std::string cap = "R = " + fmt(r.radius, 4) + " km (" + r.radius_source + ")";
  if (d.best) cap += ", path " + fmt(d.best_path.length, 4) + " km";
  o << "<text x=\"" << left << "\" y=\"18\" font-size=\"14\">" << cap << "</text>\n</svg>\n";
  return o.str();
}

std::string to_geojson(const DecisionReport& r) {
  // Coordinates are the map's local Cartesian frame in km (not longitude/latitude).
  const Scenario& sc = *r.scenario;
  const SiteDecision& d = *r.decision;
  std::ostringstream o;
  auto xy = [&](Vec2 p) { return "[" + fmtg(p.x) + "," + fmtg(p.y) + "]"; };
  std::vector<std::string> feats;
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    std::string ring;
    std::vector<Vec2> pts;
    std::string kind;
    if (const auto* c = std::get_if<Circle>(&sc.obstacles[i])) {
      kind = "crater";
      for (int k = 0; k < 64; ++k) pts.push_back(c->center + c->radius * unit(2 * report::kPi * k / 64));
    } else {
      kind = "rock";
      pts = std::get<Polygon>(sc.obstacles[i]).vertices;
    }
    pts.push_back(pts.front());
    for (std::size_t k = 0; k < pts.size(); ++k) ring += (k ? "," : "") + xy(pts[k]);
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"" + kind + "\",\"index\":" + std::to_string(i) +
                    "},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[[" + ring + "]]}}");
  }
  for (const auto& c : d.candidates) {
    const std::string st = c.status == CandidateStatus::kReachable ? "reachable"
                           : c.status == CandidateStatus::kInsideObstacle ? "inside_obstacle" : "unreachable";
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"candidate\",\"index\":" + std::to_string(c.index) +
                    ",\"status\":\"" + st + "\",\"path_length_km\":" +
                    (std::isfinite(c.path_length) ? fmtg(c.path_length) : "null") +
                    "},\"geometry\":{\"type\":\"Point\",\"coordinates\":" + xy(c.position) + "}}");
  }
  feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"target\"},\"geometry\":{\"type\":\"Point\","
                  "\"coordinates\":" + xy(sc.target) + "}}");
  feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"lander\"},\"geometry\":{\"type\":\"Point\","
                  "\"coordinates\":" + xy(sc.lander) + "}}");
  if (d.best) {
    const auto pts = sample(d.best_path);
    std::string line;
    for (std::size_t k = 0; k < pts.size(); ++k) line += (k ? "," : "") + xy(pts[k]);
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"path\",\"length_km\":" + fmtg(d.best_path.length) +
                    "},\"geometry\":{\"type\":\"LineString\",\"coordinates\":[" + line + "]}}");
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"chosen_site\",\"index\":" + std::to_string(*d.best) +
                    "},\"geometry\":{\"type\":\"Point\",\"coordinates\":" +
                    xy(d.candidates[static_cast<std::size_t>(*d.best)].position) + "}}");
  }
  if (d.refined)
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"refined_site\",\"path_length_km\":" +
                    fmtg(d.refined->path_length) + "},\"geometry\":{\"type\":\"Point\",\"coordinates\":" +
                    xy(d.refined->position) + "}}");
  o << "{\"type\":\"FeatureCollection\",\"properties\":{\"units\":\"km\",\"frame\":\"local Cartesian, x east, y north\"},"
       "\"features\":[\n";
  for (std::size_t k = 0; k < feats.size(); ++k) o << feats[k] << (k + 1 < feats.size() ? ",\n" : "\n");
  o << "]}\n";
  return o.str();
}

namespace {
struct Sampled {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x, u;
};
Sampled sample_traj(const ReachResult& r) {
  Sampled s;
  const auto& tn = r.trajectory.node_times();
  for (std::size_t k = 0; k < tn.size(); ++k) {
    for (int half = 0; half < 2; ++half) {
      if (half == 1 && k + 1 == tn.size()) break;
      const double t = half == 0 ? tn[k] : 0.5 * (tn[k] + tn[k + 1]);
      s.t.push_back(t), s.x.push_back(r.trajectory.state(t)), s.u.push_back(r.trajectory.control(t));
    }
  }
  return s;
}
double tatt(const Eigen::VectorXd& u) { return u.size() == 3 ? u[1] - u[2] : u[1]; }
}  // namespace

std::string trajectory_csv(const ReachResult& r) {
  std::ostringstream o;
  o << "t_s,x_m,h_m,vx_m_s,vh_m_s,m_kg,theta_deg,q_deg_s,td_n,tatt_n\n";
  const Sampled s = sample_traj(r);
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const auto& x = s.x[i];
    o << fmtg(s.t[i]) << "," << fmtg(x[0]) << "," << fmtg(x[1]) << "," << fmtg(x[2]) << "," << fmtg(x[3]) << ","
      << fmtg(x[4]) << "," << fmtg(x[5] / report::kDeg) << "," << fmtg(x[6] / report::kDeg) << "," << fmtg(s.u[i][0])
      << "," << fmtg(tatt(s.u[i])) << "\n";
  }
  return o.str();
}

std::string trajectory_svg(const ReachResult& r) {
  const Sampled s = sample_traj(r);
  struct Series { std::string name; std::vector<double> v; const char* color; };
  struct Panel { std::string title; std::vector<Series> series; };
  auto col = [&](auto fn) {
    std::vector<double> v;
    for (std::size_t i = 0; i < s.t.size(); ++i) v.push_back(fn(i));
    return v;
  };
  const std::vector<Panel> panels = {
      {"downrange x and altitude h [km]",
       {{"x", col([&](std::size_t i) { return s.x[i][0] / 1e3; }), "#1f4e9e"},
        {"h", col([&](std::size_t i) { return s.x[i][1] / 1e3; }), "#d1008f"}}},
      {"velocities Vx and Vh [m/s]",
       {{"Vx", col([&](std::size_t i) { return s.x[i][2]; }), "#1f4e9e"},
        {"Vh", col([&](std::size_t i) { return s.x[i][3]; }), "#d1008f"}}},
      {"mass m [kg]", {{"m", col([&](std::size_t i) { return s.x[i][4]; }), "#2a7d2a"}}},
      {"attitude theta [deg] and rate q [deg/s]",
       {{"theta", col([&](std::size_t i) { return s.x[i][5] / report::kDeg; }), "#1f4e9e"},
        {"q", col([&](std::size_t i) { return s.x[i][6] / report::kDeg; }), "#d1008f"}}},
      {"main thrust T_D [N]", {{"T_D", col([&](std::size_t i) { return s.u[i][0]; }), "#e03c31"}}},
      {"attitude thrust T_att [N]", {{"T_att", col([&](std::size_t i) { return tatt(s.u[i]); }), "#7a00cc"}}}};
  const double pw = 420, ph = 210, gap = 70;
  const double W = 2 * pw + 3 * gap, H = 3 * ph + 4 * gap;
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W
    << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << gap << "\" y=\"24\" font-size=\"14\">maximum-downrange trajectory: x_max = " << fmt(r.x_max / 1e3, 4)
    << " km, tf = " << fmt(r.tf, 2) << " s, fuel " << fmt(r.fuel_used, 2) << " kg (" << to_string(r.status) << ")</text>\n";
  const double tf = s.t.empty() ? 1.0 : s.t.back();
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const double ox = gap + static_cast<double>(p % 2) * (pw + gap), oy = gap + static_cast<double>(p / 2) * (ph + gap);
    double lo = 1e300, hi = -1e300;
    for (const auto& se : panels[p].series)
      for (double v : se.v) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(hi > lo)) lo -= 1, hi += 1;
    const double m = 0.05 * (hi - lo);
    lo -= m, hi += m;
    auto X = [&](double t) { return ox + t / tf * pw; };
    auto Y = [&](double v) { return oy + (hi - v) / (hi - lo) * ph; };
    o << "<rect x=\"" << ox << "\" y=\"" << oy << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"black\"/>\n<text x=\"" << ox << "\" y=\"" << oy - 8 << "\" font-size=\"12\">"
      << panels[p].title << "</text>\n";
    const double ts = report::nice_step(tf, 6);
    for (double t = 0; t <= tf + 1e-9; t += ts)
      o << "<line x1=\"" << fmt(X(t), 1) << "\" y1=\"" << oy + ph << "\" x2=\"" << fmt(X(t), 1) << "\" y2=\"" << oy + ph + 4
        << "\" stroke=\"black\"/><text x=\"" << fmt(X(t), 1) << "\" y=\"" << oy + ph + 16 << "\" text-anchor=\"middle\">"
        << fmtg(t) << "</text>\n";
    o << "<text x=\"" << ox + pw / 2 << "\" y=\"" << oy + ph + 30 << "\" text-anchor=\"middle\">t [s]</text>\n";
    const double vs = report::nice_step(hi - lo, 5);
    for (double v = std::ceil(lo / vs) * vs; v <= hi; v += vs)
      o << "<line x1=\"" << ox - 4 << "\" y1=\"" << fmt(Y(v), 1) << "\" x2=\"" << ox << "\" y2=\"" << fmt(Y(v), 1)
        << "\" stroke=\"black\"/><text x=\"" << ox - 6 << "\" y=\"" << fmt(Y(v) + 4, 1) << "\" text-anchor=\"end\">"
        << fmtg(std::abs(v) < 1e-9 * vs ? 0.0 : v) << "</text>\n";
    int li = 0;
    for (const auto& se : panels[p].series) {
      o << "<polyline fill=\"none\" stroke=\"" << se.color << "\" stroke-width=\"1.3\" points=\"";
      for (std::size_t i = 0; i < s.t.size(); ++i) o << fmt(X(s.t[i]), 2) << "," << fmt(Y(se.v[i]), 2) << " ";
      // Series names above the panel's top-right corner, clear of the curves.
      o << "\"/>\n<text x=\"" << ox + pw - 45 * (static_cast<double>(panels[p].series.size()) - li++) << "\" y=\""
        << oy - 8 << "\" fill=\"" << se.color << "\" font-weight=\"bold\">" << se.name << "</text>\n";
    }
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace lunarsite
