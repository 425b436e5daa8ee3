#pragma once
/// @file scenario.hpp
/// Scenario files (docs/scenario-format.md). Every error names the file, line, column and
/// key; duplicate keys, a second YAML document and quoted strings where numbers belong are
/// errors too.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/errors.hpp"
#include "lunarsite/geometry/types.hpp"
#include "lunarsite/map_frame.hpp"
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

/// Where a key sits in the scenario file, for messages about what it names (a catalog, a DEM).
struct SourceRef {
  std::string file;          ///< the scenario file
  int line = 0, column = 0;  ///< 1-based; 0: no position
  std::string key;           ///< dotted path, e.g. "terrain.craters[0]"
};

/// A crater catalog to read (docs/terrain.md): each kept crater becomes a circle.
struct CraterCatalogSource {
  enum class Format { kRobbins, kTable };
  std::string file;  ///< as given, resolved against the scenario file's directory
  Format format = Format::kRobbins;
  double min_diameter_km = 0.0;  ///< smaller craters are left out
  double within_km = 0.0;        ///< craters whose rim comes within this distance of the frame centre
  SourceRef at;
};

/// A DEM whose hazard cells become polygons (docs/terrain.md).
struct DemSource {
  std::string file;  ///< as given, resolved against the scenario file's directory
  double max_slope_deg = 0.0;
  double max_roughness_m = 0.0;
  double baseline_m = 0.0;                ///< side of the plane-fit window, at most the DEM's extent
  std::optional<double> tolerance_m;      ///< polygon simplification error; default one pixel
  SourceRef at;                           ///< the `dem` map
  SourceRef baseline_at;                  ///< its `baseline_m` (refused when wider than the DEM)
};

/// Terrain data named by the scenario; lunarsite::terrain::load_terrain turns it into obstacles.
struct TerrainSources {
  std::vector<CraterCatalogSource> craters;
  std::optional<DemSource> dem;
  bool empty() const { return craters.empty() && !dem; }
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
  /// The map's centre on the Moon (docs/terrain.md); the map is then its aeqd projection, and
  /// `projection` (set with it) converts. Without a frame the map is an unreferenced plane.
  std::optional<MapFrame> frame;
  std::shared_ptr<const MapProjection> projection;
  /// Catalogs and DEMs still to be read (lunarsite::terrain::load_terrain); their obstacles are
  /// appended to `obstacles` then, and the sources cleared.
  TerrainSources terrain;
};

/// How a scenario is read. Without a projection factory a `frame`, a `{lat, lon}` point or a
/// `terrain` key is an error that says the terrain component is missing.
struct ScenarioReadOptions {
  ProjectionFactory projection;
};

/// Parses YAML text; `name` is used in messages. Throws ScenarioError.
/// Terrain files are resolved against the current directory.
Scenario parse_scenario(const std::string& text, const std::string& name, const ScenarioReadOptions& options = {});
/// A whole input file's text. Throws ScenarioError "FILE: reason" when it cannot be read.
std::string read_input_file(const std::string& path);
/// Reads and parses a file. Throws ScenarioError (also when it cannot be read). Terrain files
/// are resolved against the file's directory.
Scenario load_scenario(const std::string& path, const ScenarioReadOptions& options = {});

}  // namespace lunarsite
