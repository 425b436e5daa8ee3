#pragma once
// The YAML rules every lunarsite input file shares (docs/scenario-format.md, "Errors"): exactly
// one document, a position in every message, no duplicate or unknown key, and numbers that are
// numbers. The scenario and the dispersion spec read their fields through these.
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace lunarsite::yaml_input {

/// A node given an anchor (&a) that aliases (*a) repeat. yaml-cpp gives a repeated node the
/// anchor's position, so a message about one of its uses says so (Fields::fail).
struct Anchored {
  int line = 0, column = 0;      ///< 0-based, as YAML::Mark
  std::vector<int> alias_lines;  ///< 1-based
};

struct Document {
  YAML::Node root;
  std::vector<Anchored> anchored;
};

/// The text's one YAML document. Throws ScenarioError at the position: a syntax error, or a
/// second document (or text after the first); `what` names the file's kind ("a scenario file").
Document load_one_document(const std::string& text, const std::string& name, const std::string& what);

/// Field access with errors "FILE:LINE:COLUMN: 'key': message" (ScenarioError).
class Fields {
 public:
  explicit Fields(std::string file, std::vector<Anchored> anchored = {})
      : file_(std::move(file)), anchored_(std::move(anchored)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const;
  /// Every key of `map` is in `allowed`, and none is given twice (the second names the first's line).
  void only_keys(const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed) const;
  /// A finite number: a plain scalar (or one tagged !!float / !!int), never a quoted or !!str
  /// string, another tag, NaN or infinity.
  double number(const YAML::Node& n, const std::string& key) const;

 private:
  std::string file_;
  std::vector<Anchored> anchored_;
};

}  // namespace lunarsite::yaml_input
