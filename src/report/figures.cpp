// Map figure (paper Fig. 4), trajectory panels (Fig. 3), GeoJSON and CSV.
#include <algorithm>
#include <limits>
#include <cmath>
#include <sstream>
#include <vector>

#include "lunarsite/bearing_reach.hpp"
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

namespace {
// Text with a white halo, legible over lines and fills.
std::string label(double x, double y, const std::string& text, const char* anchor = "start", int size = 13) {
  return "<text x=\"" + fmt(x, 1) + "\" y=\"" + fmt(y, 1) + "\" text-anchor=\"" + anchor + "\" font-size=\"" +
         std::to_string(size) + "\" paint-order=\"stroke\" stroke=\"white\" stroke-width=\"3\" stroke-linejoin=\"round\">" +
         text + "</text>\n";
}
// `text` in lines of at most `width` characters, broken at spaces (a word longer than that has a
// line of its own); `text` itself when it fits, and one empty line when it is empty.
std::vector<std::string> wrap_words(const std::string& text, std::size_t width) {
  if (text.size() <= width) return {text};
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  for (std::string word; in >> word;) {
    if (!line.empty() && line.size() + 1 + word.size() > width) lines.push_back(line), line.clear();
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}
constexpr int kCaptionPx = 15;       // the map caption's type size
constexpr double kCaptionEm = 0.55;  // a caption character's width, em (sans-serif, generous)
constexpr double kCaptionLine = 18;  // px between caption lines
// A rectangle on the figure, px.
struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& b) const { return x0 < b.x1 && b.x0 < x1 && y0 < b.y1 && b.y0 < y1; }
};
// A label, placed once: its SVG and the box it covers (about 0.6 em a character, 0.85 em above the
// baseline and 0.2 em below) come from the same numbers.
struct Label {
  double x, y;
  std::string text;
  const char* anchor;
  int size;
  std::string svg() const { return label(x, y, text, anchor, size); }
  Box box() const {
    const double w = 0.6 * size * static_cast<double>(text.size());
    const std::string a = anchor;
    const double left = a == "end" ? x - w : a == "middle" ? x - w / 2 : x;
    return {left, y - 0.85 * size, left + w, y + 0.2 * size};
  }
};
// A site's mark on the map: its shape's SVG, the box the shape covers, and its label.
struct SiteMark {
  std::string shape;
  Box box;
  Label label;
  bool covers(const Box& b) const { return box.overlaps(b) || label.box().overlaps(b); }
};
constexpr double kMarkMargin = 2;  // px kept clear around a mark's shape
Box square(double x, double y, double half) {
  half += kMarkMargin;
  return {x - half, y - half, x + half, y + half};
}
// A filled dot with a black outline (1 px).
SiteMark dot_mark(double x, double y, double radius, const char* fill, Label l) {
  std::ostringstream o;
  o << "<circle cx=\"" << fmt(x, 2) << "\" cy=\"" << fmt(y, 2) << "\" r=\"" << radius << "\" fill=\"" << fill
    << "\" stroke=\"black\"/>\n";
  return {o.str(), square(x, y, radius + 0.5), std::move(l)};
}
// A ring (2 px) with a tooltip.
SiteMark ring_mark(double x, double y, double radius, const char* color, const std::string& title, Label l) {
  std::ostringstream o;
  o << "<circle cx=\"" << fmt(x, 2) << "\" cy=\"" << fmt(y, 2) << "\" r=\"" << radius << "\" fill=\"none\" stroke=\""
    << color << "\" stroke-width=\"2\"><title>" << title << "</title></circle>\n";
  return {o.str(), square(x, y, radius + 1), std::move(l)};
}
constexpr const char* kFeasible = "#00a6b4";
constexpr const char* kBlocked = "#555555";
constexpr const char* kUnreachable = "#f29e1f";
constexpr const char* kChosen = "#e6007e";
constexpr const char* kRefined = "#7a00cc";
constexpr const char* kContour = "#1f4e9e";
constexpr const char* kTrack = "#2ca02c";  // a moving lander's divert ground track
// A cross (12 px, 2 px wide) with a tooltip.
SiteMark cross_mark(double x, double y, const std::string& title, Label l) {
  std::ostringstream o;
  o << "<path d=\"M" << fmt(x - 6, 2) << "," << fmt(y, 2) << "h12M" << fmt(x, 2) << "," << fmt(y - 6, 2) << "v12\" stroke=\""
    << kContour << "\" stroke-width=\"2\"><title>" << title << "</title></path>\n";
  return {o.str(), square(x, y, 6), std::move(l)};
}
// An arrow (40 px, 2 px wide, with a filled head) from (x, y) along the unit screen direction
// (ux, uy), with a tooltip: a moving lander's horizontal velocity.
SiteMark arrow_mark(double x, double y, double ux, double uy, const std::string& title, Label l) {
  constexpr double kLength = 40, kHead = 9, kHalf = 4.5;
  const double tx = x + kLength * ux, ty = y + kLength * uy;  // the tip
  const double bx = tx - kHead * ux, by = ty - kHead * uy;    // the middle of the head's base
  std::ostringstream o;
  o << "<g stroke=\"" << kContour << "\" fill=\"" << kContour << "\"><title>" << title << "</title><line x1=\"" << fmt(x, 2)
    << "\" y1=\"" << fmt(y, 2) << "\" x2=\"" << fmt(bx, 2) << "\" y2=\"" << fmt(by, 2) << "\" stroke-width=\"2\"/><polygon points=\""
    << fmt(tx, 2) << "," << fmt(ty, 2) << " " << fmt(bx - kHalf * uy, 2) << "," << fmt(by + kHalf * ux, 2) << " "
    << fmt(bx + kHalf * uy, 2) << "," << fmt(by - kHalf * ux, 2) << "\" stroke-width=\"1\"/></g>\n";
  const double m = kHalf + kMarkMargin;
  return {o.str(), {std::min(x, tx) - m, std::min(y, ty) - m, std::max(x, tx) + m, std::max(y, ty) + m}, std::move(l)};
}
}  // namespace

namespace {
// Map-figure steps: the axes and grid, the obstacles, the legend.
void svg_axes(std::ostringstream& o, const Frame& f) {
  const double x0 = f.x0, y0 = f.y0, x1 = f.x1, y1 = f.y1, s = f.s;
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
      << fmt(f.Y(y0) + 5, 1) << "\" stroke=\"black\"/><text x=\"" << fmt(f.X(t), 1) << "\" y=\"" << fmt(f.Y(y0) + 20, 1)
      << "\" text-anchor=\"middle\">" << fmtg(std::abs(t) < 1e-9 * step ? 0.0 : t) << "</text>\n";
  for (double t = std::ceil(y0 / step) * step; t <= y1; t += step)
    o << "<line x1=\"" << fmt(f.X(x0) - 5, 1) << "\" y1=\"" << fmt(f.Y(t), 1) << "\" x2=\"" << fmt(f.X(x0), 1)
      << "\" y2=\"" << fmt(f.Y(t), 1) << "\" stroke=\"black\"/><text x=\"" << fmt(f.X(x0) - 8, 1) << "\" y=\""
      << fmt(f.Y(t) + 5, 1) << "\" text-anchor=\"end\">" << fmtg(std::abs(t) < 1e-9 * step ? 0.0 : t) << "</text>\n";
  o << "<text x=\"" << fmt(f.X(0.5 * (x0 + x1)), 1) << "\" y=\"" << fmt(f.Y(y0) + 42, 1)
    << "\" text-anchor=\"middle\">x [km]</text>\n<text transform=\"translate(18," << fmt(f.Y(0.5 * (y0 + y1)), 1)
    << ") rotate(-90)\" text-anchor=\"middle\">y [km]</text>\n</g>\n";
}

void svg_obstacles(std::ostringstream& o, const Frame& f, const std::vector<Obstacle>& obstacles, double clearance) {
  const double s = f.s;
  // Obstacles; with a rover clearance c, a round-joined stroke of width 2c draws the
  // inflated region (the Minkowski sum with a disk) that the path keeps out of. The fills
  // are drawn first and the outlines above all of them, then the fills again without a
  // stroke: overlapping obstacles show only their union's outline.
  auto shapes = [&](const std::string& extra) {
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const auto& ob = obstacles[i];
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
  if (clearance > 0) {
    o << "<g fill=\"#e8dfcc\" stroke=\"#e8dfcc\" stroke-linejoin=\"round\" stroke-width=\"" << fmt(2 * clearance * s, 2)
      << "\">\n";
    shapes("");
    o << "</g>\n";
  }
  o << "<g fill=\"none\" stroke=\"#6b5a3a\" stroke-width=\"2\">\n";
  shapes("");
  o << "</g>\n<g fill=\"#c8b89a\" stroke=\"none\">\n";
  shapes("");
  o << "</g>\n";
}

struct LegendItem {
  std::string label;
  const char* kind;  // box, dash, line, ring, cross, arrow, dot, big
  const char* color;
};
void svg_legend(std::ostringstream& o, const std::vector<LegendItem>& items, double lx, double ly, double legend_w) {
  o << "<g>\n<rect x=\"" << lx << "\" y=\"" << ly << "\" width=\"" << legend_w - 15 << "\" height=\""
    << 22 * items.size() + 12 << "\" fill=\"white\" stroke=\"#999\"/>\n";
  int row = 0;
  for (const auto& it : items) {
    const double y = ly + 18 + 22 * row++;
    const std::string k = it.kind;
    if (k == "box")
      o << "<rect x=\"" << lx + 8 << "\" y=\"" << y - 7 << "\" width=\"18\" height=\"12\" fill=\"" << it.color << "\" stroke=\"#6b5a3a\"/>";
    else if (k == "dash" || k == "line")
      o << "<line x1=\"" << lx + 8 << "\" y1=\"" << y << "\" x2=\"" << lx + 26 << "\" y2=\"" << y << "\" stroke=\"" << it.color
        << "\" stroke-width=\"2\"" << (k == "dash" ? " stroke-dasharray=\"4,2\"" : "") << "/>";
    else if (k == "arrow")
      o << "<path d=\"M" << lx + 8 << "," << y << "h12\" stroke=\"" << it.color << "\" stroke-width=\"2\"/><polygon points=\""
        << lx + 27 << "," << y << " " << lx + 19 << "," << y - 4 << " " << lx + 19 << "," << y + 4 << "\" fill=\"" << it.color
        << "\"/>";
    else if (k == "cross")
      o << "<path d=\"M" << lx + 11 << "," << y << "h12M" << lx + 17 << "," << y - 6 << "v12\" stroke=\"" << it.color
        << "\" stroke-width=\"2\"/>";
    else if (k == "ring")
      o << "<circle cx=\"" << lx + 17 << "\" cy=\"" << y << "\" r=\"4\" fill=\"none\" stroke=\"" << it.color << "\" stroke-width=\"1.5\"/>";
    else
      o << "<circle cx=\"" << lx + 17 << "\" cy=\"" << y << "\" r=\"" << (k == "big" ? 5 : 3) << "\" fill=\"" << it.color
        << "\" stroke=\"" << (k == "big" ? "black" : "none") << "\"/>";
    o << "<text x=\"" << lx + 34 << "\" y=\"" << y + 5 << "\">" << it.label << "</text>\n";
  }
  o << "</g>\n";
}
}  // namespace

std::string map_svg(const Mission& m, const PlanResult& r, const MapFigureOptions& opt) {
  const report::View view = report::checked(m, r);
  const Scenario& sc = m.scenario;
  const SiteDecision* d = view.decision;
  const Candidate* best = view.chosen;
  const bool show_graph = opt.show_graph && d && !d->graph_edges.empty();
  double x0 = sc.target.x, y0 = sc.target.y, x1 = x0, y1 = y0;
  extend(x0, y0, x1, y1, sc.lander);
  // The contour about its own centre: a recentred footprint's is not the lander's ground point.
  if (r.contour) extend(x0, y0, x1, y1, r.contour->center(), r.contour->max_radius());
  if (r.divert)
    for (Vec2 p : r.divert->ground_track_km) extend(x0, y0, x1, y1, p);
  for (const auto& o : sc.obstacles) {
    if (const auto* c = std::get_if<Circle>(&o)) extend(x0, y0, x1, y1, c->center, c->radius);
    else
      for (Vec2 v : std::get<Polygon>(o).vertices) extend(x0, y0, x1, y1, v);
  }
  const double pad = 0.05 * std::max(x1 - x0, y1 - y0) + 1e-9;
  x0 -= pad, y0 -= pad, x1 += pad, y1 += pad;
  std::string cap;
  if (r.radius_km > 0) cap = "R = " + fmt(r.radius_km, 4) + " km (" + to_string(r.radius_source) + ")";
  if (r.solved_radius_km && r.radius_source != RadiusSource::kSolved) cap += ", solved reach " + fmt(*r.solved_radius_km, 4) + " km";
  if (r.footprint && r.footprint->contour)
    cap = r.footprint->status == FootprintStatus::kCircle
              ? "footprint: circle of " + fmt(r.footprint->ahead_km, 3) + " km (" + describe_motion(*r.footprint) + ")"
              : "footprint at " + describe_motion(*r.footprint) + ": ahead " + fmt(r.footprint->ahead_km, 3) +
                    " km, behind " + fmt(r.footprint->behind_km, 3) + " km" +
          (r.footprint->recentred ? " about (" + fmt(r.footprint->center_km.x, 2) + ", " + fmt(r.footprint->center_km.y, 2) +
                                        "), the ground point outside"
                                  : std::string());
  if (best) cap += (cap.empty() ? "" : ", ") + std::string("candidate ") + std::to_string(best->index) + ", path " +
                   fmt(d->best_path.length, 4) + " km";
  if (r.status != PlanStatus::kChosen) cap += (cap.empty() ? "" : "; ") + std::string(to_string(r.status)) + ": " + r.reason;
  // The caption, wrapped at spaces to the figure's width (a long reason ran off it); the plot
  // moves down by its extra lines.
  const double W = 900, left = 70, legend_w = 230;
  const std::vector<std::string> caption =
      wrap_words(cap, static_cast<std::size_t>((W + legend_w - left - 10) / (kCaptionEm * kCaptionPx)));
  const double top = 36 + kCaptionLine * static_cast<double>(caption.size() - 1);
  const double s = (W - left - 20) / (x1 - x0);
  const double H = top + (y1 - y0) * s + 60;
  const Frame f{x0, y0, x1, y1, s, left, top};
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fmt(W + legend_w, 0) << "\" height=\"" << fmt(H, 0)
    << "\" viewBox=\"0 0 " << fmt(W + legend_w, 0) << " " << fmt(H, 0) << "\" font-family=\"sans-serif\" font-size=\"14\">\n"
    << "<title>lunarsite: landing-site decision for " << report::xml_escape(sc.source) << "</title>\n"
    << "<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg_axes(o, f);
  // Everything inside the plot area is clipped to it.
  o << "<clipPath id=\"plot\"><rect x=\"" << fmt(f.X(x0), 1) << "\" y=\"" << fmt(f.Y(y1), 1) << "\" width=\""
    << fmt((x1 - x0) * s, 1) << "\" height=\"" << fmt((y1 - y0) * s, 1) << "\"/></clipPath>\n<g clip-path=\"url(#plot)\">\n";
  svg_obstacles(o, f, sc.obstacles, r.clearance_km);
  if (show_graph) {
    o << "<g fill=\"none\" stroke=\"#2a9d2a\" stroke-width=\"0.4\" stroke-dasharray=\"2,2\" opacity=\"0.6\">\n";
    for (const auto& e : d->graph_edges) o << "<path d=\"" << primitive_path(f, e) << "\"/>\n";
    o << "</g>\n";
  }
  // Paths: the refined site's (dashed) under the chosen candidate's.
  auto path_d = [&](const Path& p) {
    std::string out;
    for (const auto& q : p.pieces) out += primitive_path(f, q) + " ";
    return out;
  };
  const bool show_refined = best && d->refined && d->refined->position != best->position;
  if (best)
    o << "<path d=\"" << path_d(d->best_path) << "\" fill=\"none\" stroke=\"" << kChosen
      << "\" stroke-width=\"3\"><title>optimal rover path, " << fmt(d->best_path.length, 4) << " km</title></path>\n";
  if (show_refined)  // dashed above the chosen one, so both show where they coincide
    o << "<path d=\"" << path_d(d->refined->path) << "\" fill=\"none\" stroke=\"" << kRefined
      << "\" stroke-width=\"1.6\" stroke-dasharray=\"6,4\"><title>refined site's path, " << fmt(d->refined->path_length, 4)
      << " km</title></path>\n";
  // Candidates, then the reachable contour above them.
  // A dot is 2.6 px across at most, and 0.4 of the gap to its nearer neighbour where they crowd
  // (a moving lander's candidates bunch behind it and hid the contour), 1 px at least.
  bool drawn[3] = {false, false, false};
  if (d) {
    const auto& cs = d->candidates;
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const Candidate& c = cs[i];
      const int k = c.status == CandidateStatus::kReachable ? 0 : c.status == CandidateStatus::kInsideObstacle ? 1 : 2;
      drawn[k] = true;
      const char* col = k == 0 ? kFeasible : k == 1 ? kBlocked : kUnreachable;
      double gap = std::numeric_limits<double>::infinity();
      if (cs.size() > 1)
        for (std::size_t j : {(i + 1) % cs.size(), (i + cs.size() - 1) % cs.size()})
          gap = std::min(gap, distance(c.position, cs[j].position) * s);
      const double radius = std::clamp(0.4 * gap, 1.0, 2.6);
      o << "<circle cx=\"" << fmt(f.X(c.position.x), 2) << "\" cy=\"" << fmt(f.Y(c.position.y), 2) << "\" r=\""
        << fmt(radius, 1) << "\" fill=\"" << col << "\"><title>candidate " << c.index << "</title></circle>\n";
    }
  }
  if (r.contour) {
    const Contour& c = *r.contour;
    if (c.is_circle()) {
      o << "<circle cx=\"" << fmt(f.X(c.center().x), 2) << "\" cy=\"" << fmt(f.Y(c.center().y), 2) << "\" r=\""
        << fmt(c.samples()[0] * s, 2) << "\"";
    } else {
      o << "<polygon points=\"";
      for (int k = 0; k < 720; ++k) {
        const Vec2 p = c.point_at(units::kTwoPi * k / 720);
        o << fmt(f.X(p.x), 2) << "," << fmt(f.Y(p.y), 2) << " ";
      }
      o << "\"";
    }
    o << " fill=\"none\" stroke=\"" << kContour << "\" stroke-width=\"1.4\" stroke-dasharray=\"6,3\"/>\n";
  }
  // A moving lander's divert: the ground track from its ground point to the chosen site.
  const bool track = r.divert && r.divert->ground_track_km.size() > 1;
  if (track) {
    o << "<polyline fill=\"none\" stroke=\"" << kTrack << "\" stroke-width=\"2\" points=\"";
    for (Vec2 p : r.divert->ground_track_km) o << fmt(f.X(p.x), 2) << "," << fmt(f.Y(p.y), 2) << " ";
    o << "\"/>\n";
  }
  o << "</g>\n";
  // The site marks, placed once: each mark's drawing and the boxes it covers come from the same
  // numbers. They are drawn over the candidate indices, which are left out where a mark covers them.
  std::vector<SiteMark> marks;
  // A recentred footprint's centre (its bearings and the candidates' are about it): a cross.
  const bool recentred = r.footprint && r.footprint->recentred;
  if (recentred) {
    const double cx = f.X(r.footprint->center_km.x), cy = f.Y(r.footprint->center_km.y);
    marks.push_back(cross_mark(cx, cy, "footprint centre (" + fmt(r.footprint->center_km.x, 4) + ", " +
                                           fmt(r.footprint->center_km.y, 4) + ") km",
                               {cx + 9, cy + 18, "footprint centre", "start", 12}));
  }
  auto site = [&](Vec2 p, const char* fill, const std::string& text, double rad) {
    const double X = f.X(p.x), Y = f.Y(p.y);
    marks.push_back(dot_mark(X, Y, rad, fill, {X + 9, Y - 9, text, "start", 13}));
  };
  // A moving lander: its horizontal velocity as an arrow from its ground point, the lander's label
  // on the other side.
  const double ve = sc.lander_velocity[0], vn = sc.lander_velocity[1], speed = std::hypot(ve, vn);
  if (speed > 0) {
    const double ux = ve / speed, uy = -vn / speed;  // screen y points down
    const double X = f.X(sc.lander.x), Y = f.Y(sc.lander.y);
    marks.push_back(arrow_mark(X, Y, ux, uy, "lander velocity: " + describe_velocity(ve, vn, sc.lander_velocity[2]),
                               {X + 50 * ux, Y + 50 * uy + 4, fmt(speed, 1) + " m/s", ux >= 0 ? "start" : "end", 12}));
    marks.push_back(dot_mark(X, Y, 3.5, kContour, {X - 9 * ux, Y - 12 * uy + 4, "lander", ux > 0 ? "end" : "start", 13}));
  } else {
    site(sc.lander, kContour, "lander", 3.5);
  }
  site(sc.target, "#ffd400", "target", 6);
  // The chosen and the refined site are often a few pixels apart. Each label goes on the side of
  // its mark away from the other mark (by default the chosen one up and right, the refined one down
  // and left): with the refined site up and right of the chosen one, "chosen site N" had stood
  // beside the refined ring.
  double cx = 1, cy = -1;  // the chosen label's side: right (+1) or left, up (-1) or down
  if (best && show_refined) {
    const double dx = f.X(d->refined->position.x) - f.X(best->position.x);
    const double dy = f.Y(d->refined->position.y) - f.Y(best->position.y);
    if (std::hypot(dx, dy) < 120) {  // near enough for their labels to meet
      if (dx > 0) cx = -1;
      if (dy < 0) cy = 1;
    }
  }
  if (best) {
    const double X = f.X(best->position.x), Y = f.Y(best->position.y);
    marks.push_back(dot_mark(X, Y, 5.5, kChosen,
                             {X + 9 * cx, cy < 0 ? Y - 9 : Y + 18, "chosen site " + std::to_string(best->index),
                              cx > 0 ? "start" : "end", 13}));
  }
  if (show_refined) {
    const double X = f.X(d->refined->position.x), Y = f.Y(d->refined->position.y);
    marks.push_back(ring_mark(X, Y, 7.5, kRefined, "refined site",
                              {X - 10 * cx, cy < 0 ? Y + 20 : Y - 11, "refined", cx > 0 ? "end" : "start", 13}));
  }
  // Candidate indices, about every 30 degrees, outside the contour.
  if (d && r.contour && !d->candidates.empty()) {
    const std::size_t n = d->candidates.size(), every = std::max<std::size_t>(1, n / 12);
    for (std::size_t i = 0; i < n; i += every) {
      const Candidate& c = d->candidates[i];
      const double a = c.bearing_deg * units::kDeg;
      const Vec2 p = c.position + (14.0 / s) * unit(a);
      const Label l{f.X(p.x), f.Y(p.y) + 4, std::to_string(c.index), "middle", 11};
      const Box b = l.box();
      if (std::none_of(marks.begin(), marks.end(), [&](const SiteMark& mk) { return mk.covers(b); })) o << l.svg();
    }
  }
  for (const SiteMark& mk : marks) o << mk.shape << mk.label.svg();
  // Legend: only what is drawn.
  std::vector<LegendItem> items;
  if (!sc.obstacles.empty()) items.push_back({"crater / rock", "box", "#c8b89a"});
  if (r.clearance_km > 0 && !sc.obstacles.empty()) items.push_back({"rover clearance", "box", "#e8dfcc"});
  if (r.contour) items.push_back({r.footprint && !r.contour->is_circle() ? "reachable footprint" : "reachable contour", "dash", kContour});
  if (track) items.push_back({"divert ground track", "line", kTrack});
  if (drawn[0]) items.push_back({"feasible candidate", "dot", kFeasible});
  if (drawn[1]) items.push_back({"candidate on obstacle", "dot", kBlocked});
  if (drawn[2]) items.push_back({"unreachable candidate", "dot", kUnreachable});
  if (best) items.push_back({"optimal path", "line", kChosen});
  if (show_refined) items.push_back({"refined site and its path", "ring", kRefined});
  if (recentred) items.push_back({"footprint centre", "cross", kContour});
  if (speed > 0) items.push_back({"lander velocity", "arrow", kContour});
  items.push_back({"lander", "big", kContour});
  items.push_back({"target", "big", "#ffd400"});
  if (best) items.push_back({"chosen site", "big", kChosen});
  if (show_graph) items.push_back({"graph edges", "dash", "#2a9d2a"});
  svg_legend(o, items, W + 5, top + 10, legend_w);
  o << "<text x=\"" << left << "\" y=\"22\" font-size=\"" << kCaptionPx << "\">" << report::xml_escape(caption[0]);
  for (std::size_t i = 1; i < caption.size(); ++i)
    o << "<tspan x=\"" << left << "\" dy=\"" << kCaptionLine << "\">" << report::xml_escape(caption[i]) << "</tspan>";
  o << "</text>\n</svg>\n";
  return o.str();
}

namespace {
// Local engineering CRS of the map (km, x east, y north), in the GeoJSON 2008 "crs" member
// that GDAL reads; without it GDAL (and QGIS) would take the km for WGS 84 degrees.
constexpr const char* kLocalCrsWkt =
    "ENGCRS[\"lunarsite local map frame\",EDATUM[\"lunarsite map origin\"],CS[Cartesian,2],"
    "AXIS[\"easting (x)\",east,LENGTHUNIT[\"kilometre\",1000]],"
    "AXIS[\"northing (y)\",north,LENGTHUNIT[\"kilometre\",1000]]]";

double signed_area(const std::vector<Vec2>& v) {
  double a = 0;
  for (std::size_t i = 0; i < v.size(); ++i) a += cross(v[i], v[(i + 1) % v.size()]);
  return 0.5 * a;
}
// A counter-clockwise ring (RFC 7946 exterior), closed.
std::vector<Vec2> ccw_ring(std::vector<Vec2> v) {
  if (signed_area(v) < 0) std::reverse(v.begin(), v.end());
  v.push_back(v.front());
  return v;
}
// n points on a circle, counter-clockwise, on the circumscribed polygon (so the polygon
// contains the disk: conservative for hazards).
std::vector<Vec2> circle_ring(Vec2 c, double r, int n = 96) {
  std::vector<Vec2> v;
  const double rc = r / std::cos(report::kPi / n);
  for (int k = 0; k < n; ++k) v.push_back(c + rc * unit(2 * report::kPi * k / n));
  return v;
}
// The rover clearance zone of an obstacle: the disk r + c, or the polygon's Minkowski sum
// with a disk of radius c as convex pieces (the polygon's edge capsules and the polygon).
std::vector<std::vector<Vec2>> clearance_zone(const Obstacle& o, double c) {
  if (const auto* ci = std::get_if<Circle>(&o)) return {circle_ring(ci->center, ci->radius + c)};
  const auto& v = std::get<Polygon>(o).vertices;
  std::vector<std::vector<Vec2>> parts{v};
  const int n_arc = 16;
  const double rc = c / std::cos(report::kPi / (2 * n_arc));
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % v.size()];
    const Vec2 d = b - a;
    const double t = std::atan2(d.y, d.x);
    std::vector<Vec2> cap;  // half circle about b, then about a: counter-clockwise
    for (int k = 0; k <= n_arc; ++k) cap.push_back(b + rc * unit(t - report::kPi / 2 + report::kPi * k / n_arc));
    for (int k = 0; k <= n_arc; ++k) cap.push_back(a + rc * unit(t + report::kPi / 2 + report::kPi * k / n_arc));
    parts.push_back(cap);
  }
  return parts;
}
}  // namespace

std::string to_geojson(const Mission& m, const PlanResult& r) {
  const report::View view = report::checked(m, r);
  const Scenario& sc = m.scenario;
  const SiteDecision* d = view.decision;
  std::ostringstream o;
  auto xy = [&](Vec2 p) { return "[" + fmtg(p.x) + "," + fmtg(p.y) + "]"; };
  auto ring_text = [&](const std::vector<Vec2>& pts) {
    std::string ring;
    for (std::size_t k = 0; k < pts.size(); ++k) ring += (k ? "," : "") + xy(pts[k]);
    return "[" + ring + "]";
  };
  std::vector<std::string> feats;
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const bool crater = std::holds_alternative<Circle>(sc.obstacles[i]);
    const std::vector<Vec2> pts = crater ? circle_ring(std::get<Circle>(sc.obstacles[i]).center,
                                                       std::get<Circle>(sc.obstacles[i]).radius)
                                         : std::get<Polygon>(sc.obstacles[i]).vertices;
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"" + std::string(crater ? "crater" : "rock") +
                    "\",\"index\":" + std::to_string(i) + "},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[" +
                    ring_text(ccw_ring(pts)) + "]}}");
    if (r.clearance_km > 0) {
      std::string parts;
      for (const auto& part : clearance_zone(sc.obstacles[i], r.clearance_km))
        parts += (parts.empty() ? "[" : ",[") + ring_text(ccw_ring(part)) + "]";
      feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"clearance\",\"index\":" + std::to_string(i) +
                      ",\"clearance_km\":" + report::fmtreal(r.clearance_km) +
                      "},\"geometry\":{\"type\":\"MultiPolygon\",\"coordinates\":[" + parts + "]}}");
    }
  }
  if (r.contour) {
    std::vector<Vec2> pts;
    for (int k = 0; k < 360; ++k) pts.push_back(r.contour->point_at(2 * report::kPi * k / 360));
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"reachable_contour\",\"radius_km\":" +
                    report::fmtreal(r.contour->max_radius()) + "},\"geometry\":{\"type\":\"LineString\",\"coordinates\":" +
                    ring_text(ccw_ring(pts)) + "}}");
  }
  if (r.footprint && r.contour) {  // a moving lander: the footprint as the region it bounds
    std::vector<Vec2> pts;
    for (int k = 0; k < 360; ++k) pts.push_back(r.contour->point_at(2 * report::kPi * k / 360));
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"reachable_footprint\",\"ahead_km\":" +
                    report::fmtreal(r.footprint->ahead_km) + ",\"behind_km\":" + report::fmtreal(r.footprint->behind_km) + ",\"across_km\":" +
                    report::fmtreal(r.footprint->across_km) + ",\"speed_m_s\":" + report::fmtreal(r.footprint->speed) +
                    ",\"vertical_velocity_m_s\":" + report::fmtreal(r.footprint->vertical_velocity) +
                    ",\"recentred\":" + (r.footprint->recentred ? "true" : "false") +
                    "},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[" + ring_text(ccw_ring(pts)) + "]}}");
    if (r.footprint->recentred)  // the point its bearings and extents are measured from
      feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"footprint_center\"},\"geometry\":{\"type\":"
                      "\"Point\",\"coordinates\":" + xy(r.footprint->center_km) + "}}");
  }
  if (r.divert && r.divert->ground_track_km.size() > 1)
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"divert_ground_track\",\"tf_s\":" +
                    report::fmtreal(r.divert->reach.tf) + "},\"geometry\":{\"type\":\"LineString\",\"coordinates\":" +
                    ring_text(r.divert->ground_track_km) + "}}");
  if (d)
    for (const auto& c : d->candidates) {
      const std::string st = c.status == CandidateStatus::kReachable ? "reachable"
                             : c.status == CandidateStatus::kInsideObstacle ? "inside_obstacle" : "unreachable";
      feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"candidate\",\"index\":" + std::to_string(c.index) +
                      ",\"status\":\"" + st + "\",\"path_length_km\":" +
                      (std::isfinite(c.path_length) ? report::fmtreal(c.path_length) : "null") +
                      "},\"geometry\":{\"type\":\"Point\",\"coordinates\":" + xy(c.position) + "}}");
    }
  feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"target\"},\"geometry\":{\"type\":\"Point\","
                  "\"coordinates\":" + xy(sc.target) + "}}");
  feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"lander\"},\"geometry\":{\"type\":\"Point\","
                  "\"coordinates\":" + xy(sc.lander) + "}}");
  if (const Candidate* best = view.chosen) {
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"path\",\"length_km\":" + report::fmtreal(d->best_path.length) +
                    "},\"geometry\":{\"type\":\"LineString\",\"coordinates\":" + ring_text(sample(d->best_path)) + "}}");
    feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"chosen_site\",\"index\":" + std::to_string(best->index) +
                    "},\"geometry\":{\"type\":\"Point\",\"coordinates\":" + xy(best->position) + "}}");
    if (d->refined)
      feats.push_back("{\"type\":\"Feature\",\"properties\":{\"kind\":\"refined_site\",\"path_length_km\":" +
                      report::fmtreal(d->refined->path_length) + "},\"geometry\":{\"type\":\"Point\",\"coordinates\":" +
                      xy(d->refined->position) + "}}");
  }
  // With a map frame the CRS is the frame's projection on the Moon (docs/terrain.md), in km.
  const std::string crs = sc.projection ? sc.projection->crs_wkt() : std::string(kLocalCrsWkt);
  const std::string frame = sc.projection ? "aeqd on the Moon sphere: " + sc.projection->proj_string()
                                          : std::string("local Cartesian, x east, y north");
  o << "{\"type\":\"FeatureCollection\",\"crs\":{\"type\":\"name\",\"properties\":{\"name\":\""
    << report::json_escape(crs) << "\"}},\"properties\":{\"units\":\"km\",\"frame\":\"" << report::json_escape(frame)
    << "\",\"status\":\"" << to_string(r.status) << "\"},\"features\":[\n";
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
  report::require_trajectory(r);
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

std::string divert_csv(const Divert& d) {
  report::require_trajectory(d.reach);
  std::ostringstream o;
  o << "t_s,x_km,y_km,along_m,cross_m,h_m,v_along_m_s,v_cross_m_s,vh_m_s,m_kg,alpha_deg,beta_deg,q_alpha_deg_s,"
       "q_beta_deg_s,td_n,t_alpha_n,t_beta_n\n";
  for (std::size_t i = 0; i < d.t.size(); ++i) {
    const Eigen::VectorXd x = d.reach.trajectory.state(d.t[i]), u = d.reach.trajectory.control(d.t[i]);
    const bool absolute = u.size() == 5;  // [T_D, Ta+, Ta-, Tb+, Tb-] or signed [T_D, T_alpha, T_beta]
    const double ta = absolute ? u[1] - u[2] : u[1], tb = absolute ? u[3] - u[4] : u[2];
    o << fmtg(d.t[i]) << "," << fmtg(d.ground_track_km[i].x) << "," << fmtg(d.ground_track_km[i].y);
    for (int k = 0; k < 7; ++k) o << "," << fmtg(x[k]);
    for (int k = 7; k < 11; ++k) o << "," << fmtg(x[k] / report::kDeg);
    o << "," << fmtg(u[0]) << "," << fmtg(ta) << "," << fmtg(tb) << "\n";
  }
  return o.str();
}

namespace {
struct Series { std::string name; std::vector<double> v; const char* color; };
struct Bound { double v; std::string name; };
struct Panel { std::string title; std::vector<Series> series; std::vector<Bound> bounds; bool wide = false; };

// Time-series panels, two a row (a wide one takes a row), under a heading line.
std::string panels_svg(const std::string& heading, const std::vector<double>& t_samples, const std::vector<Panel>& panels) {
  const double pw = 430, ph = 200, gap = 72;
  std::size_t slots = 0;
  for (const Panel& P : panels) slots += P.wide ? 2 : 1;
  const double rows = static_cast<double>((slots + 1) / 2);
  const double W = 2 * pw + 3 * gap, H = rows * ph + (rows + 1) * gap;
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W
    << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << gap << "\" y=\"26\" font-size=\"15\">" << heading << "</text>\n";
  std::size_t slot = 0;
  const double tf = t_samples.empty() ? 1.0 : t_samples.back();
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Panel& P = panels[p];
    if (P.wide && slot % 2 == 1) ++slot;  // a wide panel starts a row
    const double w = P.wide ? 2 * pw + gap : pw;
    const double ox = gap + static_cast<double>(slot % 2) * (pw + gap), oy = gap + static_cast<double>(slot / 2) * (ph + gap);
    slot += P.wide ? 2 : 1;
    double lo = 1e300, hi = -1e300;
    for (const auto& se : P.series)
      for (double v : se.v) lo = std::min(lo, v), hi = std::max(hi, v);
    for (const auto& b : P.bounds) lo = std::min(lo, b.v), hi = std::max(hi, b.v);
    // A flat series (or one flat to rounding, like a cross-track channel of 1e-19 m) gets a unit span.
    if (!(hi - lo > 1e-9 * std::max({1.0, std::abs(hi), std::abs(lo)}))) {
      const double mid = 0.5 * (lo + hi);
      lo = mid - 1, hi = mid + 1;
    }
    const double m = 0.06 * (hi - lo);
    lo -= m, hi += m;
    auto X = [&](double t) { return ox + t / tf * w; };
    auto Y = [&](double v) { return oy + (hi - v) / (hi - lo) * ph; };
    const double ts = report::nice_step(tf, P.wide ? 12 : 6), vs = report::nice_step(hi - lo, 5);
    o << "<g stroke=\"#e4e4e4\" stroke-width=\"0.7\">\n";  // grid
    for (double t = 0; t <= tf + 1e-9; t += ts)
      o << "<line x1=\"" << fmt(X(t), 1) << "\" y1=\"" << oy << "\" x2=\"" << fmt(X(t), 1) << "\" y2=\"" << oy + ph << "\"/>\n";
    for (double v = std::ceil(lo / vs) * vs; v <= hi; v += vs)
      o << "<line x1=\"" << ox << "\" y1=\"" << fmt(Y(v), 1) << "\" x2=\"" << ox + w << "\" y2=\"" << fmt(Y(v), 1) << "\"/>\n";
    o << "</g>\n<rect x=\"" << ox << "\" y=\"" << oy << "\" width=\"" << w << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"black\"/>\n<text x=\"" << ox << "\" y=\"" << oy - 10 << "\" font-size=\"13\">" << P.title
      << "</text>\n";
    for (double t = 0; t <= tf + 1e-9; t += ts)
      o << "<line x1=\"" << fmt(X(t), 1) << "\" y1=\"" << oy + ph << "\" x2=\"" << fmt(X(t), 1) << "\" y2=\"" << oy + ph + 4
        << "\" stroke=\"black\"/><text x=\"" << fmt(X(t), 1) << "\" y=\"" << oy + ph + 17 << "\" text-anchor=\"middle\">"
        << fmtg(t) << "</text>\n";
    o << "<text x=\"" << ox + w / 2 << "\" y=\"" << oy + ph + 33 << "\" text-anchor=\"middle\">t [s]</text>\n";
    for (double v = std::ceil(lo / vs) * vs; v <= hi; v += vs)
      o << "<line x1=\"" << ox - 4 << "\" y1=\"" << fmt(Y(v), 1) << "\" x2=\"" << ox << "\" y2=\"" << fmt(Y(v), 1)
        << "\" stroke=\"black\"/><text x=\"" << ox - 6 << "\" y=\"" << fmt(Y(v) + 4, 1) << "\" text-anchor=\"end\">"
        << fmtg(std::abs(v) < 1e-9 * vs ? 0.0 : v) << "</text>\n";
    for (const auto& b : P.bounds)  // limits, dashed
      o << "<line x1=\"" << ox << "\" y1=\"" << fmt(Y(b.v), 1) << "\" x2=\"" << ox + w << "\" y2=\"" << fmt(Y(b.v), 1)
        << "\" stroke=\"#555\" stroke-width=\"1\" stroke-dasharray=\"5,3\"/><text x=\"" << ox + 4 << "\" y=\""
        << fmt(Y(b.v) + (b.v > 0.5 * (lo + hi) ? 12 : -4), 1) << "\" font-size=\"10\" fill=\"#555\">" << b.name << "</text>\n";
    // Curves (attitude pulses: thin, with the area to zero shaded so short pulses show).
    for (const auto& se : P.series) {
      if (P.wide) {
        o << "<polygon fill=\"" << se.color << "\" fill-opacity=\"0.25\" stroke=\"none\" points=\"" << fmt(X(0), 2) << ","
          << fmt(Y(0), 2) << " ";
        for (std::size_t i = 0; i < t_samples.size(); ++i) o << fmt(X(t_samples[i]), 2) << "," << fmt(Y(se.v[i]), 2) << " ";
        o << fmt(X(tf), 2) << "," << fmt(Y(0), 2) << "\"/>\n";
      }
      o << "<polyline fill=\"none\" stroke=\"" << se.color << "\" stroke-width=\"" << (P.wide ? 0.9 : 1.5) << "\" points=\"";
      for (std::size_t i = 0; i < t_samples.size(); ++i) o << fmt(X(t_samples[i]), 2) << "," << fmt(Y(se.v[i]), 2) << " ";
      o << "\"/>\n";
    }
    // Legend with line samples, top right inside the panel.
    const double lw = 70.0 * static_cast<double>(P.series.size() + (P.bounds.empty() ? 0 : 1)), lx = ox + w - lw - 6;
    o << "<rect x=\"" << lx << "\" y=\"" << oy + 6 << "\" width=\"" << lw << "\" height=\"20\" fill=\"white\" "
      << "fill-opacity=\"0.85\" stroke=\"#bbb\"/>\n";
    double x = lx + 6;
    for (const auto& se : P.series) {
      o << "<line x1=\"" << x << "\" y1=\"" << oy + 16 << "\" x2=\"" << x + 18 << "\" y2=\"" << oy + 16 << "\" stroke=\""
        << se.color << "\" stroke-width=\"2\"/><text x=\"" << x + 22 << "\" y=\"" << oy + 20 << "\">" << se.name << "</text>\n";
      x += 70;
    }
    if (!P.bounds.empty())
      o << "<line x1=\"" << x << "\" y1=\"" << oy + 16 << "\" x2=\"" << x + 18 << "\" y2=\"" << oy + 16
        << "\" stroke=\"#555\" stroke-dasharray=\"5,3\"/><text x=\"" << x + 22 << "\" y=\"" << oy + 20 << "\">limit</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}
}  // namespace

std::string trajectory_svg(const ReachResult& r, const VehicleParams& vp) {
  report::require_trajectory(r);
  const Sampled s = sample_traj(r);
  auto col = [&](auto fn) {
    std::vector<double> v;
    for (std::size_t i = 0; i < s.t.size(); ++i) v.push_back(fn(i));
    return v;
  };
  const double dq = vp.q_max / report::kDeg;
  const std::string sub_d = "T<tspan baseline-shift=\"sub\" font-size=\"9\">D</tspan>";
  const std::string sub_att = "T<tspan baseline-shift=\"sub\" font-size=\"9\">att</tspan>";
  const std::vector<Panel> panels = {
      {"downrange x and altitude h [km]",
       {{"x", col([&](std::size_t i) { return s.x[i][0] / 1e3; }), "#1f4e9e"},
        {"h", col([&](std::size_t i) { return s.x[i][1] / 1e3; }), "#d1008f"}},
       {}},
      {"velocities V<tspan baseline-shift=\"sub\" font-size=\"9\">x</tspan>, V<tspan baseline-shift=\"sub\" "
       "font-size=\"9\">h</tspan> [m/s]",
       {{"V<tspan baseline-shift=\"sub\" font-size=\"9\">x</tspan>", col([&](std::size_t i) { return s.x[i][2]; }), "#1f4e9e"},
        {"V<tspan baseline-shift=\"sub\" font-size=\"9\">h</tspan>", col([&](std::size_t i) { return s.x[i][3]; }), "#d1008f"}},
       {}},
      {"mass m [kg]", {{"m", col([&](std::size_t i) { return s.x[i][4]; }), "#2a7d2a"}}, {{vp.m_min, "m_min"}}},
      {"pitch θ [deg]",
       {{"θ", col([&](std::size_t i) { return s.x[i][5] / report::kDeg; }), "#1f4e9e"}},
       {{vp.theta_min / report::kDeg, "θ_min"}, {vp.theta_max / report::kDeg, "θ_max"}}},
      {"pitch rate q [deg/s]", {{"q", col([&](std::size_t i) { return s.x[i][6] / report::kDeg; }), "#d1008f"}},
       {{-dq, "−q_max"}, {dq, "q_max"}}},
      {"main thrust " + sub_d + " [N]", {{sub_d, col([&](std::size_t i) { return s.u[i][0]; }), "#e03c31"}},
       {{vp.td_min, "min"}, {vp.td_max, "max"}}},
      {"attitude thrust " + sub_att + " [N]", {{sub_att, col([&](std::size_t i) { return tatt(s.u[i]); }), "#7a00cc"}},
       {{-vp.tatt_max, "−max"}, {vp.tatt_max, "max"}}, true}};
  const std::string heading = "maximum-downrange trajectory: x_max = " + fmt(r.x_max / 1e3, 4) + " km, t_f = " +
                              fmt(r.tf, 2) + " s, fuel " + fmt(r.fuel_used, 2) + " kg (" + to_string(r.status) + ")";
  return panels_svg(heading, s.t, panels);
}

std::string divert_svg(const Divert& d, const VehicleParams& vp) {
  report::require_trajectory(d.reach);
  std::vector<Eigen::VectorXd> x, u;
  for (double t : d.t) x.push_back(d.reach.trajectory.state(t)), u.push_back(d.reach.trajectory.control(t));
  auto col = [&](auto fn) {
    std::vector<double> v;
    for (std::size_t i = 0; i < d.t.size(); ++i) v.push_back(fn(i));
    return v;
  };
  auto sub = [](const char* s) { return std::string("<tspan baseline-shift=\"sub\" font-size=\"9\">") + s + "</tspan>"; };
  const bool absolute = !u.empty() && u[0].size() == 5;  // [T_D, Ta+, Ta-, Tb+, Tb-] or [T_D, T_alpha, T_beta]
  auto ta = [&](std::size_t i) { return absolute ? u[i][1] - u[i][2] : u[i][1]; };
  auto tb = [&](std::size_t i) { return absolute ? u[i][3] - u[i][4] : u[i][2]; };
  const double c = TiltCone::half_angle(vp) / report::kDeg, dq = vp.q_max / report::kDeg;
  const auto [alpha_lo, alpha_hi] = TiltCone::alpha_limits(vp);
  std::vector<Bound> attitude_limits = {{-c, "−c"}, {c, "c"}};
  if (alpha_lo / report::kDeg != -c) attitude_limits.push_back({alpha_lo / report::kDeg, "α min"});
  if (alpha_hi / report::kDeg != c) attitude_limits.push_back({alpha_hi / report::kDeg, "α max"});
  const std::vector<Panel> panels = {
      {"along-track x′ and altitude h [km]",
       {{"x′", col([&](std::size_t i) { return x[i][0] / 1e3; }), "#1f4e9e"},
        {"h", col([&](std::size_t i) { return x[i][2] / 1e3; }), "#d1008f"}},
       {}},
      {"cross-track y′ [m] (left of the bearing)", {{"y′", col([&](std::size_t i) { return x[i][1]; }), "#2a7d2a"}}, {}},
      {"velocities [m/s]",
       {{"V" + sub("x′"), col([&](std::size_t i) { return x[i][3]; }), "#1f4e9e"},
        {"V" + sub("y′"), col([&](std::size_t i) { return x[i][4]; }), "#2a7d2a"},
        {"V" + sub("h"), col([&](std::size_t i) { return x[i][5]; }), "#d1008f"}},
       {}},
      {"mass m [kg]", {{"m", col([&](std::size_t i) { return x[i][6]; }), "#2a7d2a"}}, {{vp.m_min, "m_min"}}},
      {"attitude α, β [deg] (the tilt cone: cos α cos β ≥ cos c)",
       {{"α", col([&](std::size_t i) { return x[i][7] / report::kDeg; }), "#1f4e9e"},
        {"β", col([&](std::size_t i) { return x[i][8] / report::kDeg; }), "#2a7d2a"}},
       attitude_limits},
      {"attitude rates [deg/s]",
       {{"q" + sub("α"), col([&](std::size_t i) { return x[i][9] / report::kDeg; }), "#1f4e9e"},
        {"q" + sub("β"), col([&](std::size_t i) { return x[i][10] / report::kDeg; }), "#2a7d2a"}},
       {{-dq, "−q_max"}, {dq, "q_max"}}},
      {"main thrust T" + sub("D") + " [N]", {{"T" + sub("D"), col([&](std::size_t i) { return u[i][0]; }), "#e03c31"}},
       {{vp.td_min, "min"}, {vp.td_max, "max"}}},
      {"attitude thrusts T" + sub("α") + ", T" + sub("β") + " [N]",
       {{"T" + sub("α"), col(ta), "#7a00cc"}, {"T" + sub("β"), col(tb), "#2a7d2a"}},
       {{-vp.tatt_max, "−max"}, {vp.tatt_max, "max"}}, true}};
  const std::string from = d.from_center ? " from the footprint's centre (" + fmt(d.origin_km.x, 2) + ", " +
                                               fmt(d.origin_km.y, 2) + ") km"
                                         : std::string();
  const std::string heading = "divert along " + fmt(units::bearing_deg(d.bearing), 2) + " deg" + from + ": r = " +
                              fmt(d.reach.x_max / 1e3, 4) + " km, t_f = " + fmt(d.reach.tf, 2) + " s, fuel " +
                              fmt(d.reach.fuel_used, 2) + " kg (" + to_string(d.reach.status) + ")";
  return panels_svg(heading, d.t, panels);
}

}  // namespace lunarsite
