// Dispersion campaigns (docs/campaigns.md): the spec, reproducible draws, one JSON line per case.
#include "lunarsite/dispersion.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lunarsite/units.hpp"
#include "yaml_input.hpp"

namespace lunarsite {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014): a fixed, documented generator, so draws are the same
// with any compiler and standard library.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double open01() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
  double normal() {  // Box-Muller, one value per pair of draws
    const double u = open01(), v = uniform01();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(units::kTwoPi * v);
  }
};

double sample(const Distribution& d, SplitMix64& g) {
  switch (d.kind) {
    case Distribution::Kind::kUniform: return d.low + (d.high - d.low) * g.uniform01();
    case Distribution::Kind::kNormal: return d.mean + d.sd * g.normal();
    case Distribution::Kind::kTruncatedNormal:
      // Rejection: the parser keeps the interval's probability above 1e-3, so 100000 tries
      // fail with probability below 1e-43.
      for (int i = 0; i < 100000; ++i) {
        const double x = d.mean + d.sd * g.normal();
        if (x >= d.low && x <= d.high) return x;
      }
      throw Error("truncated normal: no draw inside [" + std::to_string(d.low) + ", " + std::to_string(d.high) + "]");
  }
  return d.mean;
}

// P(low <= X <= high) for X ~ N(mean, sd).
double normal_mass(const Distribution& d) {
  auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - d.mean) / (d.sd * std::sqrt(2.0))); };
  return cdf(d.high) - cdf(d.low);
}

class SpecParser : yaml_input::Fields {
 public:
  SpecParser(std::string file, std::vector<yaml_input::Anchored> anchored)
      : Fields(std::move(file), std::move(anchored)) {}
  Distribution distribution(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap() || n.size() != 1) fail(n, key, "must be one of {normal: {mean, sd}}, {uniform: {low, high}} or "
                                                  "{truncated_normal: {mean, sd, low, high}}");
    only_keys(n, key, {"normal", "uniform", "truncated_normal"});
    Distribution d;
    auto need = [&](const YAML::Node& m, const std::string& k, const char* name) {
      if (!m[name]) fail(m, k + "." + name, "required key is missing");
      return number(m[name], k + "." + name);
    };
    if (const YAML::Node m = n["normal"]) {
      const std::string k = key + ".normal";
      if (!m.IsMap()) fail(m, k, "must be {mean, sd}");
      only_keys(m, k, {"mean", "sd"});
      d.kind = Distribution::Kind::kNormal, d.mean = need(m, k, "mean"), d.sd = need(m, k, "sd");
      if (!(d.sd >= 0)) fail(m["sd"], k + ".sd", "must be >= 0");
    } else if (const YAML::Node u = n["uniform"]) {
      const std::string k = key + ".uniform";
      if (!u.IsMap()) fail(u, k, "must be {low, high}");
      only_keys(u, k, {"low", "high"});
      d.kind = Distribution::Kind::kUniform, d.low = need(u, k, "low"), d.high = need(u, k, "high");
      if (!(d.low <= d.high)) fail(u["high"], k + ".high", "must be >= low");
    } else {
      const YAML::Node t = n["truncated_normal"];
      const std::string k = key + ".truncated_normal";
      if (!t.IsMap()) fail(t, k, "must be {mean, sd, low, high}");
      only_keys(t, k, {"mean", "sd", "low", "high"});
      d.kind = Distribution::Kind::kTruncatedNormal;
      d.mean = need(t, k, "mean"), d.sd = need(t, k, "sd"), d.low = need(t, k, "low"), d.high = need(t, k, "high");
      if (!(d.sd > 0)) fail(t["sd"], k + ".sd", "must be > 0");
      if (!(d.low < d.high)) fail(t["high"], k + ".high", "must be > low");
      if (!(normal_mass(d) >= 1e-3))
        fail(t, k, "the interval [low, high] holds less than 1e-3 of the normal's probability");
    }
    return d;
  }
  DispersionSpec parse(const YAML::Node& root) {
    DispersionSpec s;
    s.source = file();
    if (!root.IsMap()) fail(root, "(document)", "a dispersion spec is a mapping with seed, cases and variables");
    only_keys(root, "", {"seed", "cases", "variables"});
    if (!root["seed"]) fail(root, "seed", "required key is missing");
    const YAML::Node seed = root["seed"];
    const char* seed_rule =
        "must be a whole number from 0 to 2^64-1, in decimal without a leading zero or in hexadecimal after 0x";
    if (!seed.IsScalar() || (seed.Tag() != "?" && seed.Tag() != "tag:yaml.org,2002:int")) fail(seed, "seed", seed_rule);
    try {
      std::size_t used = 0;
      const std::string t = seed.Scalar();
      // Decimal, or hexadecimal after 0x; a leading zero would be octal to std::stoull (and to
      // YAML 1.1), so 017 is refused rather than read as 15.
      const bool hex = t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X');
      if (t.empty() || !std::isdigit(static_cast<unsigned char>(t[0])) || (!hex && t.size() > 1 && t[0] == '0') ||
          (hex && !std::isxdigit(static_cast<unsigned char>(t[2]))))
        throw std::invalid_argument(t);
      s.seed = std::stoull(hex ? t.substr(2) : t, &used, hex ? 16 : 10);
      if (hex) used += 2;
      if (used != t.size()) throw std::invalid_argument(t);
    } catch (const std::exception&) {
      fail(seed, "seed", seed_rule);
    }
    if (!root["cases"]) fail(root, "cases", "required key is missing");
    const double n = number(root["cases"], "cases");
    if (n != std::floor(n) || n < 1 || n > 1e9) fail(root["cases"], "cases", "must be a whole number from 1 to 1e9");
    s.cases = static_cast<long>(n);
    if (!root["variables"]) fail(root, "variables", "required key is missing");
    const YAML::Node v = root["variables"];
    if (!v.IsMap()) fail(v, "variables", "must be a mapping of variable: distribution");
    only_keys(v, "variables", std::set<std::string>(std::begin(kDispersionVariables), std::end(kDispersionVariables)));
    for (const char* name : kDispersionVariables)
      if (v[name]) s.variables.emplace_back(name, distribution(v[name], std::string("variables.") + name));
    return s;
  }
};


}  // namespace

DispersionSpec parse_dispersions(const std::string& text, const std::string& name) {
  yaml_input::Document doc = yaml_input::load_one_document(text, name, "a dispersion spec");
  const YAML::Node root = doc.root;
  if (!root.IsDefined() || root.IsNull()) throw ScenarioError(name, 1, 1, "", "empty dispersion spec");
  try {
    return SpecParser(name, std::move(doc.anchored)).parse(root);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(name, e.mark.line + 1, e.mark.column + 1, "", "malformed dispersion spec: " + e.msg);
  }
}

DispersionSpec load_dispersions(const std::string& path) { return parse_dispersions(read_input_file(path), path); }

std::uint64_t case_seed(std::uint64_t master, long index) {
  SplitMix64 g{master ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(index) + 1))};
  return g.next();
}

std::vector<std::pair<std::string, double>> draw(const DispersionSpec& spec, long index) {
  if (index < 0 || index >= spec.cases)
    throw InvalidParameter("index", "case " + std::to_string(index) + " is outside the campaign's 0.." +
                                        std::to_string(spec.cases - 1));
  SplitMix64 g{case_seed(spec.seed, index)};
  std::vector<std::pair<std::string, double>> values;
  for (const auto& [name, dist] : spec.variables) values.emplace_back(name, sample(dist, g));
  return values;
}

void check_campaign(const Mission& base, const DispersionSpec& spec) {
  (void)spec;
  if (base.scenario.radius || base.options.radius_km)
    throw InvalidParameter("reachable.radius",
                           "a campaign solves each case's reach for its dispersed vehicle and state: remove the "
                           "scenario's reachable.radius (and --radius)");
}

DispersedCase disperse(const Mission& base, const DispersionSpec& spec, long index) {
  check_campaign(base, spec);
  DispersedCase c;
  c.index = index;
  c.seed = case_seed(spec.seed, index);
  c.values = draw(spec, index);
  c.mission = base;
  VehicleParams& v = c.mission.scenario.vehicle;
  auto& vel = c.mission.scenario.lander_velocity;
  for (const auto& [name, x] : c.values) {
    if (name == "m0") v.m0 = x;
    else if (name == "m_min") v.m_min = x;
    else if (name == "isp") v.isp = x;
    else if (name == "thrust_scale") v.td_min *= x, v.td_max *= x;
    else if (name == "h0") v.h0 = x;
    else if (name == "velocity_east") vel[0] = x;
    else if (name == "velocity_north") vel[1] = x;
    else if (name == "velocity_up") vel[2] = x;
  }
  try {
    v.validate();
  } catch (const InvalidParameter& e) {
    c.invalid = e.what();
  }
  return c;
}

CaseResult run_case(const Mission& base, const DispersionSpec& spec, long index) {
  using nlohmann::json;
  const DispersedCase c = disperse(base, spec, index);
  json inputs = json::object();
  for (const auto& [name, x] : c.values) inputs[name] = x;
  json line = {{"case", c.index}, {"seed", std::to_string(c.seed)}, {"inputs", inputs}};
  auto pt = [](Vec2 p) { return json::array({p.x, p.y}); };
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  if (!c.invalid.empty()) {
    line["status"] = "invalid_case";
    line["reason"] = c.invalid;
    for (const char* k : {"radius_km", "reach_km", "reach", "footprint", "chosen", "refined"}) line[k] = nullptr;
    line["candidates_feasible"] = 0;
    line["candidates_total"] = 0;
    return {"invalid_case", line.dump() + "\n", ""};
  }
  Mission m = c.mission;
  m.options.progress = nullptr;  // a campaign's cases report through their lines
  m.options.divert = false;      // nor do they carry a moving lander's divert trajectory: one solve less each
  const PlanResult r = plan(m);
  line["status"] = to_string(r.status);
  line["reason"] = r.reason;
  line["warnings"] = r.warnings;
  line["radius_km"] = r.radius_km > 0 ? json(r.radius_km) : json(nullptr);
  // The farthest landing: the circle's radius, or the footprint's largest (km).
  line["reach_km"] = r.contour ? json(r.contour->max_radius()) : json(nullptr);
  // The planar reach: the plan's, or the one a vertically moving lander's footprint solved.
  const ReachResult* reach = r.reach ? &*r.reach : (r.footprint && r.footprint->planar ? &*r.footprint->planar : nullptr);
  if (reach) {
    const ReachResult& t = *reach;
    const bool ok = has_solution(t.status);
    const VehicleParams& v = m.scenario.vehicle;
    line["reach"] = {{"status", to_string(t.status)},
                     {"x_max_m", ok ? json(t.x_max) : json(nullptr)},
                     {"tf_s", ok ? json(t.tf) : json(nullptr)},
                     {"fuel_used_kg", ok ? json(t.fuel_used) : json(nullptr)},
                     {"fuel_margin_kg", ok ? json(v.m0 - v.m_min - t.fuel_used) : json(nullptr)},
                     {"iterations", t.iterations},
                     {"intervals", t.intervals}};
  } else {
    line["reach"] = nullptr;
  }
  if (r.footprint) {
    const Footprint& f = *r.footprint;
    const bool ok = f.contour.has_value();
    line["footprint"] = {{"status", to_string(f.status)},
                         {"recentred", f.recentred},
                         {"ahead_km", ok ? json(f.ahead_km) : json(nullptr)},
                         {"behind_km", ok ? json(f.behind_km) : json(nullptr)},
                         {"across_km", ok ? json(f.across_km) : json(nullptr)},
                         {"bearing_solves", f.bearing_solves},
                         {"iterations", f.iterations}};
  } else {
    line["footprint"] = nullptr;
  }
  int feasible = 0;
  const SiteDecision* d = r.decision ? &*r.decision : nullptr;
  if (d)
    for (const auto& cand : d->candidates) feasible += cand.status == CandidateStatus::kReachable;
  line["candidates_feasible"] = feasible;
  line["candidates_total"] = d ? static_cast<int>(d->candidates.size()) : 0;
  if (const Candidate* ch = r.chosen()) {
    line["chosen"] = {{"index", ch->index}, {"bearing_deg", ch->bearing_deg}, {"position", pt(ch->position)},
                      {"path_length_km", num(ch->path_length)}};
    line["refined"] = d->refined ? json{{"bearing_deg", d->refined->bearing_deg},
                                        {"position", pt(d->refined->position)},
                                        {"path_length_km", num(d->refined->path_length)}}
                                 : json(nullptr);
  } else {
    line["chosen"] = nullptr;
    line["refined"] = nullptr;
  }
  std::string cause;
  if (r.status == PlanStatus::kReachFailed)
    cause = r.footprint ? to_string(r.footprint->status) : reach ? to_string(reach->status) : "";
  return {to_string(r.status), line.dump() + "\n", cause};
}

}  // namespace lunarsite
