// Terrain sources into obstacles: the scenario's catalogs and DEM, read in order.
#include <string>
#include <vector>

#include "lunarsite/terrain.hpp"

namespace lunarsite::terrain {

TerrainReport load_terrain(Scenario& sc, const TerrainCancel& cancel) {
  TerrainReport report;
  report.origins.assign(sc.obstacles.size(), "");
  if (sc.terrain.empty()) return report;
  if (!sc.projection) throw InvalidParameter("scenario.projection", "terrain sources need the map frame's projection");
  // Built aside and taken at the end: an error or a cancel leaves the scenario as it was.
  std::vector<Obstacle> obstacles = sc.obstacles;
  for (const CraterCatalogSource& src : sc.terrain.craters) {
    CatalogReport cr;
    std::vector<std::string> ids;
    std::vector<Circle> circles = read_crater_catalog(src, *sc.projection, cr, &ids);
    cr.first_obstacle = obstacles.size();
    for (std::size_t i = 0; i < circles.size(); ++i) {
      obstacles.emplace_back(circles[i]);
      report.origins.push_back("crater " + ids[i]);
    }
    report.catalogs.push_back(cr);
  }
  if (sc.terrain.dem) {
    DemReport dr;
    std::vector<Polygon> polys = dem_hazards(*sc.terrain.dem, *sc.projection, dr, cancel);
    dr.first_obstacle = obstacles.size();
    for (auto& p : polys) {
      obstacles.emplace_back(std::move(p));
      report.origins.push_back("dem");
    }
    report.dem = dr;
  }
  try {
    validate_obstacles(obstacles);
  } catch (const InvalidObstacle& e) {  // a terrain obstacle the planner cannot take: a defect here
    throw Error("terrain: obstacle #" + std::to_string(e.index()) + " (" + report.origins[e.index()] +
                ") is invalid: " + e.what());
  }
  sc.obstacles = std::move(obstacles);
  sc.terrain = TerrainSources{};
  return report;
}

Scenario load_scenario(const std::string& path, TerrainReport* report) {
  Scenario sc = lunarsite::load_scenario(path, read_options());
  TerrainReport r = load_terrain(sc);
  if (report) *report = std::move(r);
  return sc;
}

}  // namespace lunarsite::terrain
