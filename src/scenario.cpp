#include "lunarsite/scenario.hpp"

#include "lunarsite/decision.hpp"
#include "lunarsite/geometry/tolerance.hpp"
#include "lunarsite/units.hpp"

#include <yaml-cpp/yaml.h>

#include "yaml_input.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace lunarsite {
namespace {

class Parser : yaml_input::Fields {
 public:
  Parser(std::string file, const ScenarioReadOptions& options, std::string base_dir,
         std::vector<yaml_input::Anchored> anchored)
      : Fields(std::move(file), std::move(anchored)), options_(options), base_dir_(std::move(base_dir)) {}

  YAML::Node need_map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(n, key, "must be a mapping");
    return n;
  }

  int integer(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v != std::floor(v) || std::abs(v) > 1e9) fail(n, key, "must be a whole number");
    return static_cast<int>(v);
  }

  // [x, y] in km, or {lat: .., lon: ..} in degrees on the frame's Moon.
  Vec2 point(const YAML::Node& n, const std::string& key) const {
    if (n.IsMap()) {
      only_keys(n, key, {"lat", "lon"});
      if (!n["lat"]) fail(n, key + ".lat", "required key is missing");
      if (!n["lon"]) fail(n, key + ".lon", "required key is missing");
      const GeoPoint g{number(n["lat"], key + ".lat"), number(n["lon"], key + ".lon")};
      if (std::abs(g.lat_deg) > 90) fail(n["lat"], key + ".lat", "must be between -90 and 90 degrees");
      if (std::abs(g.lon_deg) > 360) fail(n["lon"], key + ".lon", "must be between -360 and 360 degrees");
      if (!projection_) fail(n, key, "a {lat, lon} point needs the scenario's 'frame'");
      try {
        return projection_->to_map(g);
      } catch (const Error& e) {
        fail(n, key, e.what());
      }
    }
    if (!n.IsSequence() || n.size() != 2) fail(n, key, "must be a point [x, y] in km, or {lat, lon} in degrees");
    return Vec2{coordinate(n[0], key + "[0]"), coordinate(n[1], key + "[1]")};
  }

  // A map coordinate or length, km: the planner refuses anything beyond kMaxCoordinateKm
  // (geometry/tolerance.hpp), so the file is refused here, where the value is.
  double coordinate(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (std::abs(v) > Tolerance::kMaxCoordinateKm) fail(n, key, kBeyondBound);
    return v;
  }
  static constexpr const char* kBeyondBound = "lies beyond the documented bound of 1e9 km from the map's origin";

  SourceRef ref(const YAML::Node& n, const std::string& key) const {
    const YAML::Mark m = n.Mark();
    return {file(), m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1, key};
  }

  double positive(const YAML::Node& map, const std::string& where, const char* name, bool required,
                  double fallback) const {
    const std::string key = where + "." + name;
    if (!map[name]) {
      if (required) fail(map, key, "required key is missing");
      return fallback;
    }
    const double v = number(map[name], key);
    if (!(v > 0)) fail(map[name], key, "must be > 0");
    return v;
  }

  std::string file_name(const YAML::Node& n, const std::string& key) const {
    if (!n || !n.IsScalar() || n.Scalar().empty()) fail(n ? n : YAML::Node(), key, "must be a file name");
    const std::filesystem::path p(n.Scalar());
    return p.is_absolute() || base_dir_.empty() ? p.string() : (std::filesystem::path(base_dir_) / p).string();
  }

  void frame(const YAML::Node& f, Scenario& sc) {
    need_map(f, "frame");
    only_keys(f, "frame", {"lat", "lon"});
    if (!f["lat"]) fail(f, "frame.lat", "required key is missing");
    if (!f["lon"]) fail(f, "frame.lon", "required key is missing");
    MapFrame fr{number(f["lat"], "frame.lat"), number(f["lon"], "frame.lon")};
    if (std::abs(fr.lat_deg) > 90) fail(f["lat"], "frame.lat", "must be between -90 and 90 degrees");
    if (std::abs(fr.lon_deg) > 360) fail(f["lon"], "frame.lon", "must be between -360 and 360 degrees");
    fr.lon_deg = std::remainder(fr.lon_deg, 360.0);  // (-180, 180]
    if (fr.lon_deg == -180.0) fr.lon_deg = 180.0;
    if (!options_.projection)
      fail(f, "frame",
           "lunar coordinates need the terrain component (lunarsite::terrain, built with GDAL and PROJ); this build "
           "of lunarsite has none");
    sc.frame = fr;
    sc.projection = options_.projection(fr);
    projection_ = sc.projection.get();
  }

  void terrain(const YAML::Node& t, Scenario& sc) {
    need_map(t, "terrain");
    if (!options_.projection)
      fail(t, "terrain",
           "crater catalogs and DEMs need the terrain component (lunarsite::terrain, built with GDAL and PROJ); this "
           "build of lunarsite has none");
    if (!sc.frame) fail(t, "terrain", "needs the scenario's 'frame' (the map's centre in lat/lon)");
    only_keys(t, "terrain", {"craters", "dem"});
    if (const YAML::Node cs = t["craters"]; cs && !cs.IsNull()) {
      if (!cs.IsSequence()) fail(cs, "terrain.craters", "must be a list of catalogs");
      for (std::size_t i = 0; i < cs.size(); ++i) {
        const std::string key = "terrain.craters[" + std::to_string(i) + "]";
        const YAML::Node c = need_map(cs[i], key);
        only_keys(c, key, {"file", "format", "min_diameter_km", "within_km"});
        CraterCatalogSource src;
        src.at = ref(c, key);
        if (!c["file"]) fail(c, key + ".file", "required key is missing");
        src.file = file_name(c["file"], key + ".file");
        if (!c["format"]) fail(c, key + ".format", "required key is missing");
        const std::string fmt = c["format"].IsScalar() ? c["format"].Scalar() : "";
        if (fmt == "robbins") src.format = CraterCatalogSource::Format::kRobbins;
        else if (fmt == "table") src.format = CraterCatalogSource::Format::kTable;
        else fail(c["format"], key + ".format", "must be 'robbins' or 'table'");
        if (c["min_diameter_km"]) {
          src.min_diameter_km = number(c["min_diameter_km"], key + ".min_diameter_km");
          if (src.min_diameter_km < 0) fail(c["min_diameter_km"], key + ".min_diameter_km", "must be >= 0 km");
        }
        src.within_km = positive(c, key, "within_km", true, 0.0);
        if (src.within_km > 0.5 * units::kPi * kMoonRadiusKm)
          fail(c["within_km"], key + ".within_km", "must be at most a quarter of the Moon's circumference (2729 km)");
        sc.terrain.craters.push_back(src);
      }
    }
    if (const YAML::Node d = t["dem"]; d && !d.IsNull()) {
      const std::string key = "terrain.dem";
      need_map(d, key);
      only_keys(d, key, {"file", "max_slope_deg", "max_roughness_m", "baseline_m", "tolerance_m"});
      DemSource src;
      src.at = ref(d, key);
      if (!d["file"]) fail(d, key + ".file", "required key is missing");
      src.file = file_name(d["file"], key + ".file");
      src.max_slope_deg = positive(d, key, "max_slope_deg", true, 0.0);
      if (src.max_slope_deg >= 90) fail(d["max_slope_deg"], key + ".max_slope_deg", "must be below 90 degrees");
      src.max_roughness_m = positive(d, key, "max_roughness_m", true, 0.0);
      src.baseline_m = positive(d, key, "baseline_m", true, 0.0);
      src.baseline_at = ref(d["baseline_m"], key + ".baseline_m");
      if (d["tolerance_m"]) {
        src.tolerance_m = positive(d, key, "tolerance_m", true, 0.0);
        // The obstacles grow by 2/3 of it: beyond the map's bound they could not be planned on.
        if (*src.tolerance_m > Tolerance::kMaxCoordinateKm * 1000.0)
          fail(d["tolerance_m"], key + ".tolerance_m", "must be at most 1e12 m (the map's bound of 1e9 km)");
      }
      sc.terrain.dem = src;
    }
  }

  Scenario parse(const YAML::Node& root) {
    Scenario sc;
    sc.source = file();
    if (!root.IsDefined() || root.IsNull()) {
      throw ScenarioError(file(), 1, 1, "", "empty scenario: 'lander', 'target' and 'reachable' are required");
    }
    need_map(root, "(document)");
    only_keys(root, "", {"lander", "target", "reachable", "obstacles", "vehicle", "rover", "frame", "terrain"});
    if (const YAML::Node f = root["frame"]; f && !f.IsNull()) frame(f, sc);
    if (!root["lander"]) fail(root, "lander", "required key is missing");
    const YAML::Node lander = need_map(root["lander"], "lander");
    only_keys(lander, "lander", {"position", "velocity"});
    if (!lander["position"]) fail(lander, "lander.position", "required key is missing");
    sc.lander = point(lander["position"], "lander.position");
    if (const YAML::Node v = lander["velocity"]; v && !v.IsNull()) {
      if (!v.IsSequence() || v.size() != 3) fail(v, "lander.velocity", "must be [east, north, up] in m/s");
      for (std::size_t i = 0; i < 3; ++i) {
        const std::string k = "lander.velocity[" + std::to_string(i) + "]";
        sc.lander_velocity[i] = number(v[i], k);
        if (std::abs(sc.lander_velocity[i]) > 1e4) fail(v[i], k, "must be within +-10000 m/s");
      }
    }
    if (!root["target"]) fail(root, "target", "required key is missing");
    sc.target = point(root["target"], "target");
    if (!root["reachable"]) fail(root, "reachable", "required key is missing");
    const YAML::Node reach = need_map(root["reachable"], "reachable");
    only_keys(reach, "reachable", {"radius", "candidates", "footprint_tolerance"});
    if (reach["radius"] && !reach["radius"].IsNull()) {
      const double r = number(reach["radius"], "reachable.radius");
      if (!(r > 0)) fail(reach["radius"], "reachable.radius", "must be > 0 km");
      if (r > Tolerance::kMaxCoordinateKm) fail(reach["radius"], "reachable.radius", "must be at most 1e9 km");
      if (sc.lander_velocity != std::array<double, 3>{0.0, 0.0, 0.0})
        fail(reach["radius"], "reachable.radius",
             "a radius describes a lander at rest; a moving lander's footprint is solved (remove the radius or "
             "lander.velocity)");
      sc.radius = r;
    }
    if (reach["footprint_tolerance"]) {
      sc.footprint_tolerance = number(reach["footprint_tolerance"], "reachable.footprint_tolerance");
      if (!(sc.footprint_tolerance >= 1e-6 && sc.footprint_tolerance <= 0.5))
        fail(reach["footprint_tolerance"], "reachable.footprint_tolerance", "must be between 1e-6 and 0.5");
    }
    if (!reach["candidates"]) fail(reach, "reachable.candidates", "required key is missing");
    sc.candidates = integer(reach["candidates"], "reachable.candidates");
    if (sc.candidates < 1 || sc.candidates > kMaxCandidates)
      fail(reach["candidates"], "reachable.candidates", "must be between 1 and " + std::to_string(kMaxCandidates));
    if (const YAML::Node obs = root["obstacles"]; obs && !obs.IsNull()) {
      if (!obs.IsSequence()) fail(obs, "obstacles", "must be a list");
      for (std::size_t i = 0; i < obs.size(); ++i) sc.obstacles.push_back(obstacle(obs[i], i));
    }
    if (const YAML::Node v = root["vehicle"]; v && !v.IsNull()) vehicle(need_map(v, "vehicle"), sc.vehicle);
    if (const YAML::Node r = root["rover"]; r && !r.IsNull()) {
      need_map(r, "rover");
      only_keys(r, "rover", {"clearance"});
      if (r["clearance"]) {
        sc.clearance = number(r["clearance"], "rover.clearance");
        if (sc.clearance < 0) fail(r["clearance"], "rover.clearance", "must be >= 0 km");
      }
    }
    if (const YAML::Node t = root["terrain"]; t && !t.IsNull()) terrain(t, sc);
    return sc;
  }

 private:
  Obstacle obstacle(const YAML::Node& n, std::size_t i) {
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    if (!n.IsMap() || n.size() != 1) fail(n, key, "must be one of {circle: {...}} or {polygon: [...]}");
    only_keys(n, key, {"circle", "polygon"});
    Obstacle o;
    if (const YAML::Node c = n["circle"]) {
      const std::string ck = key + ".circle";
      need_map(c, ck);
      only_keys(c, ck, {"center", "radius"});
      if (!c["center"]) fail(c, ck + ".center", "required key is missing");
      if (!c["radius"]) fail(c, ck + ".radius", "required key is missing");
      Circle circle{point(c["center"], ck + ".center"), number(c["radius"], ck + ".radius")};
      if (!(circle.radius > 0)) fail(c["radius"], ck + ".radius", "must be > 0 km");
      const double m = Tolerance::kMaxCoordinateKm;
      if (std::abs(circle.center.x) + circle.radius > m || std::abs(circle.center.y) + circle.radius > m)
        fail(c["radius"], ck + ".radius", std::string("the circle ") + kBeyondBound);
      o = circle;
    } else {
      const YAML::Node p = n["polygon"];
      const std::string pk = key + ".polygon";
      if (!p.IsSequence()) fail(p, pk, "must be a list of [x, y] vertices");
      Polygon poly;
      for (std::size_t k = 0; k < p.size(); ++k) poly.vertices.push_back(point(p[k], pk + "[" + std::to_string(k) + "]"));
      o = poly;
    }
    try {
      validate_obstacles({o});
    } catch (const InvalidObstacle& e) {
      std::string msg = e.what();
      const std::string pre = "invalid obstacle #0: ";
      if (msg.rfind(pre, 0) == 0) msg = msg.substr(pre.size());
      fail(n, key, msg);
    }
    return o;
  }

  void vehicle(const YAML::Node& v, VehicleParams& p) {
    std::set<std::string> allowed{"attitude_fuel"};
    for (const auto& f : kVehicleFields) allowed.insert(f.key);
    only_keys(v, "vehicle", allowed);
    for (const auto& f : kVehicleFields)
      if (v[f.key]) p.*f.member = number(v[f.key], std::string("vehicle.") + f.key) * f.to_si;
    const bool g0_given = static_cast<bool>(v["g0"]);
    if (v["g"] && !g0_given) p.g0 = p.g;  // the paper's convention: the mass-flow gravity is g
    if (const YAML::Node af = v["attitude_fuel"]) {
      const std::string s = af.IsScalar() ? af.Scalar() : "";
      if (s == "absolute") p.attitude_fuel = AttitudeFuel::kAbsolute;
      else if (s == "signed") p.attitude_fuel = AttitudeFuel::kSigned;
      else fail(af, "vehicle.attitude_fuel", "must be 'absolute' or 'signed'");
    }
    try {
      p.validate();
    } catch (const InvalidParameter& e) {
      std::string f = e.field();
      for (const auto& vf : kVehicleFields)
        if (f == vf.field) f = vf.key;
      const YAML::Node at = v[f] ? v[f] : v;
      std::string msg = e.what();
      const std::string pre = "invalid parameter '" + e.field() + "': ";
      if (msg.rfind(pre, 0) == 0) msg = msg.substr(pre.size());
      fail(at, "vehicle." + f, msg);
    }
  }

  const ScenarioReadOptions& options_;
  std::string base_dir_;
  const MapProjection* projection_ = nullptr;
};
}  // namespace

static Scenario parse_text(const std::string& text, const std::string& name, const ScenarioReadOptions& options,
                    const std::string& base_dir) {
  yaml_input::Document doc = yaml_input::load_one_document(text, name, "a scenario file");
  const YAML::Node root = doc.root;
  try {
    return Parser(name, options, base_dir, std::move(doc.anchored)).parse(root);
  } catch (const YAML::Exception& e) {  // e.g. a key that is not a scalar
    throw ScenarioError(name, e.mark.line + 1, e.mark.column + 1, "", "malformed scenario: " + e.msg);
  }
}

Scenario parse_scenario(const std::string& text, const std::string& name, const ScenarioReadOptions& options) {
  return parse_text(text, name, options, "");
}

std::string read_input_file(const std::string& path) {
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ScenarioError(path, 0, 0, "", std::string("cannot open the file for reading: ") +
                                            (err ? std::strerror(err) : "unknown error"));
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError(path, 0, 0, "", "cannot read: " + std::string(std::strerror(EISDIR)));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, 0, "", "cannot read the file: " + std::string(std::strerror(errno ? errno : EIO)));
  return ss.str();
}

Scenario load_scenario(const std::string& path, const ScenarioReadOptions& options) {
  return parse_text(read_input_file(path), path, options, std::filesystem::path(path).parent_path().string());
}

}  // namespace lunarsite
