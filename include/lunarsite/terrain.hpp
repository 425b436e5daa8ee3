#pragma once
/// @file terrain.hpp
/// lunarsite::terrain, the optional component for real terrain (docs/terrain.md): the map
/// frame's projection (PROJ), crater catalogs and DEM hazard maps turned into obstacles
/// (GDAL), and the plan written as a GeoPackage in lunar coordinates. It builds only where
/// GDAL and PROJ are found; LUNARSITE_HAVE_TERRAIN is then defined for its consumers.
///
/// Errors in a catalog or a DEM are ScenarioErrors that name the data file, the row's line
/// (for a catalog) and the column or the scenario key.
#include <array>
#include <functional>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lunarsite/map_frame.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/scenario.hpp"

namespace lunarsite::terrain {

/// The frame's azimuthal equidistant projection on the IAU 2015 Moon sphere (IAU_2015:30100),
/// through PROJ: `+proj=aeqd +lat_0=LAT +lon_0=LON +R=1737400`, map in km. Throws
/// InvalidParameter for a frame outside lat -90..90.
std::shared_ptr<const MapProjection> make_map_projection(const MapFrame& frame);

/// Scenario read options whose projection is make_map_projection.
ScenarioReadOptions read_options();

struct CatalogReport {
  std::string file;
  std::size_t rows = 0;                ///< data rows read
  std::size_t kept = 0;                ///< circles made
  std::size_t below_min_diameter = 0;  ///< rows left out by min_diameter_km
  std::size_t beyond_distance = 0;     ///< rows left out by within_km
  std::size_t first_obstacle = 0;      ///< index of its first circle in Scenario::obstacles
  double seconds = 0.0;
};

struct DemReport {
  std::string file;
  std::string crs;           ///< the DEM's CRS name, as read
  std::string crs_id;        ///< its identification ("IAU_2015:30135"), or "" when none matched
  int crs_confidence = 0;    ///< PROJ's confidence in crs_id, percent
  int width = 0, height = 0;
  double pixel_m = 0.0;      ///< pixel size (square pixels)
  int window = 0;            ///< plane-fit window side, pixels (odd)
  std::size_t cells = 0, hazard_cells = 0, nodata_cells = 0, steep_cells = 0, rough_cells = 0;
  std::size_t unfit_cells = 0;  ///< cells with data where fewer than three non-collinear cells fit a plane
  double height_scale_m = 1.0;  ///< metres per raw height step: the band's unit and |scale| (its offset cancels)
  std::size_t polygons = 0, vertices = 0;
  std::size_t holes_filled = 0;  ///< safe islands inside hazard polygons (no rover path enters them)
  double tolerance_m = 0.0;      ///< every obstacle lies within this of a hazard cell
  std::size_t first_obstacle = 0;
  double seconds = 0.0;
};

struct TerrainReport {
  std::vector<CatalogReport> catalogs;
  std::optional<DemReport> dem;
  /// Where each obstacle came from, index-aligned with Scenario::obstacles: "" for the
  /// scenario's own, "crater <id>" for a catalog's, "dem" for a hazard polygon.
  std::vector<std::string> origins;
};

/// Polled on the calling thread while a DEM is classified (every few rows; a long baseline at a
/// fine pixel takes minutes): true throws lunarsite::Cancelled. Empty: never.
using TerrainCancel = std::function<bool()>;

/// Reads the scenario's terrain sources into obstacles appended to sc.obstacles, and clears
/// them. Needs sc.projection. Throws ScenarioError (FILE:LINE for a malformed catalog row), and
/// Cancelled when `cancel` asks (sc is then unchanged).
TerrainReport load_terrain(Scenario& sc, const TerrainCancel& cancel = {});

/// lunarsite::load_scenario with the map projection, then load_terrain.
Scenario load_scenario(const std::string& path, TerrainReport* report = nullptr);

/// Reads one catalog (streamed: memory does not grow with the file). Circles are in map km,
/// their radius enlarged by the projection's largest scale over the rim, so that a circle
/// covers its crater on the map.
std::vector<Circle> read_crater_catalog(const CraterCatalogSource& source, const MapProjection& projection,
                                        CatalogReport& report, std::vector<std::string>* ids = nullptr);

/// A DEM's cells, classified: flags per cell, row-major from the top row.
struct HazardGrid {
  enum Flag : unsigned char { kSteep = 1, kRough = 2, kNoData = 4 };  ///< kNoData: no data, or no plane fits
  int width = 0, height = 0;
  std::array<double, 6> geotransform{};  ///< GDAL's: x = gt0 + col gt1, y = gt3 + row gt5 (north-up)
  std::string crs_wkt;                   ///< the DEM's CRS
  std::vector<unsigned char> flags;
  bool hazard(int col, int row) const { return flags[static_cast<std::size_t>(row) * width + col] != 0; }
};

/// Reads a DEM through GDAL and classifies every cell: slope from a least-squares plane over
/// the baseline window (clipped at the edges, cells without data left out), roughness the
/// largest residual from that plane, and no data (or fewer than three non-collinear cells) a
/// hazard. Throws ScenarioError for a DEM that cannot be read, has no CRS, is not on the Moon,
/// is not projected or not north-up. Throws Cancelled when `cancel` asks.
HazardGrid hazard_grid(const DemSource& source, DemReport& report, const TerrainCancel& cancel = {});

/// The hazard cells as polygons in map km, holes filled: polygonize, reproject into the map
/// frame, grow by 2/3 of the tolerance, simplify by 1/3 (topology preserved). Each polygon
/// contains the hazard cells it covers and lies within the tolerance of one.
std::vector<Polygon> hazard_polygons(const HazardGrid& grid, const DemSource& source, const MapProjection& projection,
                                     DemReport& report);

/// hazard_grid then hazard_polygons.: each contains the hazard cells near it and lies within
/// report.tolerance_m of one (docs/terrain.md).
std::vector<Polygon> dem_hazards(const DemSource& source, const MapProjection& projection, DemReport& report,
                                 const TerrainCancel& cancel = {});

/// The plan as a GeoPackage (bytes), in the frame's CRS in metres: layers obstacles, contour,
/// candidates, path and sites. Needs mission.scenario.projection; origins may be empty.
std::string to_geopackage(const Mission& mission, const PlanResult& result,
                          const std::vector<std::string>& origins = {});

}  // namespace lunarsite::terrain
