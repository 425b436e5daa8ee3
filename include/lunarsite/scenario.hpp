#pragma once
/// @file scenario.hpp
/// Scenario files (docs/scenario-format.md). Every error names the file, line, column and
/// key; duplicate keys, a second YAML document and quoted strings where numbers belong are
/// errors too.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/errors.hpp"
#include "lunarsite/geometry/types.hpp"
#include "lunarsite/vehicle.hpp"

namespace lunarsite {

/// A malformed or invalid scenario. what() is "FILE:LINE:COLUMN: message" (1-based), or
/// "FILE: message" when no position applies (line() == 0, e.g. a file that cannot be read).
class ScenarioError : public Error {
 public:
  ScenarioError(std::string file, int line, int column, std::string key, const std::string& message)
      : Error(line > 0 ? file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message
                       : file + ": " + message),
        file_(std::move(file)), line_(line), column_(column), key_(std::move(key)) {}
  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }
  int column() const noexcept { return column_; }
  /// Dotted path of the offending key, e.g. "obstacles[2].circle.radius".
  const std::string& key() const noexcept { return key_; }

 private:
  std::string file_;
  int line_, column_;
  std::string key_;
};

struct Scenario {
  std::string source;                 ///< file name, for messages
  Vec2 lander;                        ///< km
  /// The lander's velocity when it decides: east, north, up, m/s (docs/moving-lander.md).
  std::array<double, 3> lander_velocity{0.0, 0.0, 0.0};
  /// Interpolation tolerance of a moving lander's footprint, relative to r (FootprintOptions).
  double footprint_tolerance = 1e-4;
  Vec2 target;                        ///< km
  std::optional<double> radius;       ///< km; absent: solve the reach
  int candidates = 120;
  std::vector<Obstacle> obstacles;
  VehicleParams vehicle;              ///< SI; defaults are the paper's lander
  double clearance = 0.0;             ///< rover clearance, km
};

/// Parses YAML text; `name` is used in messages. Throws ScenarioError.
Scenario parse_scenario(const std::string& text, const std::string& name);
/// Reads and parses a file. Throws ScenarioError (also when it cannot be read).
Scenario load_scenario(const std::string& path);

}  // namespace lunarsite
