#include "yaml_input.hpp"

#include <yaml-cpp/eventhandler.h>

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "lunarsite/scenario.hpp"

namespace lunarsite::yaml_input {
namespace {
int one_based(int v) { return v >= 0 ? v + 1 : 1; }

// Records where each document starts, and the first document's anchors and aliases.
struct DocumentEvents : YAML::EventHandler {
  std::vector<YAML::Mark> marks;
  std::map<YAML::anchor_t, Anchored> anchors;
  void anchor(const YAML::Mark& m, YAML::anchor_t a) {
    if (a != YAML::NullAnchor && marks.size() == 1) anchors[a] = Anchored{m.line, m.column, {}};
  }
  void OnDocumentStart(const YAML::Mark& m) override { marks.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { anchor(m, a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    if (const auto it = anchors.find(a); it != anchors.end() && marks.size() == 1)
      it->second.alias_lines.push_back(one_based(m.line));
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a, const std::string&) override { anchor(m, a); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    anchor(m, a);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    anchor(m, a);
  }
  void OnMapEnd() override {}
};
}  // namespace

Document load_one_document(const std::string& text, const std::string& name, const std::string& what) {
  try {
    Document d;
    d.root = YAML::Load(text);
    // A second document is an error. Debian's yaml-cpp 0.7 LoadAll can loop forever on some
    // malformed input (fixed upstream in yaml-cpp PR #1319), so the documents are counted with
    // the parser directly, two at most.
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentEvents events;
    if (parser.HandleNextDocument(events) && parser.HandleNextDocument(events) && events.marks.size() > 1) {
      const YAML::Mark m = events.marks[1];
      throw ScenarioError(name, one_based(m.line), one_based(m.column), "",
                          "a second YAML document, or text the first one does not take: " + what +
                              " holds exactly one document");
    }
    for (auto& [a, n] : events.anchors)
      if (!n.alias_lines.empty()) d.anchored.push_back(std::move(n));
    return d;
  } catch (const YAML::Exception& e) {
    throw ScenarioError(name, e.mark.line + 1, e.mark.column + 1, "", "YAML syntax error: " + e.msg);
  }
}

void Fields::fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
  const YAML::Mark m = n.Mark();
  std::string where;
  for (const Anchored& a : anchored_)
    if (a.line == m.line && a.column == m.column) {
      where = " (the value anchored here, which aliases repeat on line";
      where += a.alias_lines.size() > 1 ? "s " : " ";
      for (std::size_t i = 0; i < a.alias_lines.size(); ++i)
        where += (i == 0 ? "" : i + 1 == a.alias_lines.size() ? " and " : ", ") + std::to_string(a.alias_lines[i]);
      where += ": the key names the use)";
    }
  throw ScenarioError(file_, one_based(m.line), one_based(m.column), key, "'" + key + "': " + msg + where);
}

void Fields::only_keys(const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed) const {
  std::map<std::string, int> seen;  // key -> line of its first occurrence
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    const std::string path = where.empty() ? k : where + "." + k;
    if (const auto it = seen.find(k); it != seen.end())
      fail(kv.first, path, "duplicate key (first given on line " + std::to_string(it->second) + ")");
    seen.emplace(k, kv.first.Mark().line + 1);
    if (k == "<<" && kv.first.Tag() != "!" && !allowed.count(k))  // YAML 1.1's merge key, unquoted
      fail(kv.first, path,
           "a YAML merge key ('<<: *anchor') is not supported by the YAML reader (yaml-cpp takes '<<' for an "
           "ordinary key): write the keys out; an alias of a whole value ('circle: *anchor') works");
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(kv.first, path, "unknown key (allowed: " + list + ")");
    }
  }
}

double Fields::number(const YAML::Node& n, const std::string& key) const {
  if (!n) fail(YAML::Node(), key, "must be a number");
  if (!n.IsScalar()) fail(n, key, "must be a number");
  const std::string s = n.Scalar();
  const std::string& tag = n.Tag();
  if (tag == "!") fail(n, key, "must be a number, got the quoted string \"" + s + "\"");
  if (tag == "tag:yaml.org,2002:str") fail(n, key, "must be a number, got the string !!str " + s);
  if (tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int")
    fail(n, key, "must be a number, got a value tagged " + tag);
  if (s == ".nan" || s == ".NaN" || s == ".NAN") fail(n, key, "must be a finite number, got " + s);
  if (s == ".inf" || s == "-.inf" || s == "+.inf" || s == ".Inf" || s == "-.Inf")
    fail(n, key, "must be a finite number, got " + s);
  double v = 0;
  try {
    std::size_t used = 0;
    v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
  } catch (const std::out_of_range&) {  // 1e400, 1e-400: a number, but not one a double holds
    fail(n, key, "must be a number within a double's range (magnitude 2.2e-308 to 1.8e308, or 0), got '" + s + "'");
  } catch (const std::exception&) {
    fail(n, key, "must be a number, got '" + s + "'");
  }
  if (!std::isfinite(v)) fail(n, key, "must be a finite number, got " + s);
  return v;
}

}  // namespace lunarsite::yaml_input
