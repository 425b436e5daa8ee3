// lunarsite::terrain: the map frame against cs2cs figures and spherical trigonometry, the
// scenario's lunar keys, crater catalogs written here (Robbins and table formats), DEM hazards
// on synthetic DEMs written here through GDAL (known slopes, steps and holes), and the
// GeoPackage read back through GDAL.
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "lunarsite/plan.hpp"
#include "lunarsite/terrain.hpp"
#include "lunarsite/units.hpp"

namespace lt = lunarsite::terrain;
using lunarsite::Circle;
using lunarsite::GeoPoint;
using lunarsite::MapFrame;
using lunarsite::Polygon;
using lunarsite::ScenarioError;
using lunarsite::Vec2;
using lunarsite::units::kDeg;

namespace {

std::string temp_dir() {
  static const std::string dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("lunarsite_terrain_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}
std::string write_file(const std::string& name, const std::string& text) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Great-circle distance on the Moon sphere (km): the aeqd map keeps it from the centre.
double great_circle_km(GeoPoint a, GeoPoint b) {
  const double p1 = a.lat_deg * kDeg, p2 = b.lat_deg * kDeg, dl = (b.lon_deg - a.lon_deg) * kDeg;
  const double h = std::pow(std::sin(0.5 * (p2 - p1)), 2) + std::cos(p1) * std::cos(p2) * std::pow(std::sin(0.5 * dl), 2);
  return 2.0 * lunarsite::kMoonRadiusKm * std::asin(std::sqrt(h));
}

// ---- the map frame -----------------------------------------------------------------------------

// Figures from PROJ 9.1's cs2cs, run by hand:
//   echo "LON LAT" | cs2cs +proj=longlat +R=1737400 +to +proj=aeqd +lat_0=LAT0 +lon_0=LON0 +R=1737400 +units=km -f %.9f
struct Cs2csCase {
  MapFrame frame;
  GeoPoint point;
  double x_km, y_km;
};
const Cs2csCase kCs2cs[] = {
    {{-89.5, 45.0}, {-88.4, 30.0}, -12.556391053, 31.702760488},
    {{0.0, 0.0}, {10.5, -3.25}, -97.444693728, 318.564446121},
    {{45.0, 170.0}, {40.0, -175.0}, 347.048118593, -120.250649126},   // across the 180th meridian
    {{-30.0, -179.5}, {-31.0, 179.2}, -33.790808357, -30.516962491},
    {{10.0, -10.0}, {11.0, 350.0}, 0.0, 30.323350424},                // 0-360 E longitudes
    {{89.9, 0.0}, {88.0, 180.0}, 0.0, 63.679035891},                  // across the pole
};

TEST(MapFrame, MatchesCs2csFigures) {
  for (const auto& c : kCs2cs) {
    const auto p = lt::make_map_projection(c.frame);
    const Vec2 m = p->to_map(c.point);
    EXPECT_NEAR(m.x, c.x_km, 2e-9);
    EXPECT_NEAR(m.y, c.y_km, 2e-9);
  }
}

TEST(MapFrame, KeepsDistancesFromTheCentreAndRoundTrips) {
  const MapFrame frames[] = {{0.0, 0.0}, {-89.9, 0.0}, {45.0, 170.0}, {-30.0, -179.5}, {90.0, 0.0}};
  for (const MapFrame& f : frames) {
    const auto p = lt::make_map_projection(f);
    EXPECT_NEAR(p->to_map({f.lat_deg, f.lon_deg}).x, 0.0, 1e-9);
    for (double brg = 0; brg < 360; brg += 37)
      for (double dist_deg : {0.01, 0.5, 3.0, 20.0}) {
        // A point at dist_deg along bearing brg, by spherical trigonometry.
        const double la = f.lat_deg * kDeg, d = dist_deg * kDeg, b = brg * kDeg;
        const double lat2 = std::asin(std::sin(la) * std::cos(d) + std::cos(la) * std::sin(d) * std::cos(b));
        const double lon2 = f.lon_deg * kDeg + std::atan2(std::sin(b) * std::sin(d) * std::cos(la),
                                                          std::cos(d) - std::sin(la) * std::sin(lat2));
        const GeoPoint g{lat2 / kDeg, lon2 / kDeg};
        const Vec2 m = p->to_map(g);
        EXPECT_NEAR(std::hypot(m.x, m.y), great_circle_km({f.lat_deg, f.lon_deg}, g), 1e-7) << dist_deg;
        const GeoPoint back = p->to_geo(m);
        EXPECT_NEAR(back.lat_deg, g.lat_deg, 1e-9);
        if (std::abs(g.lat_deg) < 89.99) {
          EXPECT_NEAR(std::remainder(back.lon_deg - g.lon_deg, 360.0), 0.0, 1e-8);
          EXPECT_GT(back.lon_deg, -180.0);
          EXPECT_LE(back.lon_deg, 180.0);
        }
      }
  }
}

TEST(MapFrame, WrapsLongitudesAndRefusesTheAntipode) {
  const auto p = lt::make_map_projection({10.0, -10.0});
  const Vec2 a = p->to_map({11.0, 350.0}), b = p->to_map({11.0, -10.0});
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  EXPECT_THROW(p->to_map({-10.0, 170.0}), lunarsite::Error);
  EXPECT_NE(p->crs_wkt().find("Moon (2015) - Sphere"), std::string::npos);
  EXPECT_NE(p->crs_wkt().find("1737400"), std::string::npos);
}

// ---- the scenario's lunar keys -----------------------------------------------------------------

const char* kFramed = R"(frame: {lat: -89.5, lon: 45}
lander: {position: {lat: -89.5, lon: 45}}
target: {lat: -88.4, lon: 30}
reachable: {radius: 11.0, candidates: 36}
obstacles:
  - circle: {center: [1, 2], radius: 0.5}
  - polygon: [{lat: -89.4, lon: 40}, {lat: -89.4, lon: 50}, [3.0, -3.0]]
)";

TEST(ScenarioFrame, ProjectsLatLonPoints) {
  const auto sc = lunarsite::parse_scenario(kFramed, "f.yaml", lt::read_options());
  ASSERT_TRUE(sc.frame && sc.projection);
  EXPECT_NEAR(sc.lander.x, 0.0, 1e-9);
  EXPECT_NEAR(sc.target.x, -12.556391053, 2e-9);
  EXPECT_NEAR(sc.target.y, 31.702760488, 2e-9);
  const auto& poly = std::get<Polygon>(sc.obstacles[1]);
  EXPECT_DOUBLE_EQ(poly.vertices[2].x, 3.0);
  const Vec2 v0 = sc.projection->to_map({-89.4, 40});
  EXPECT_DOUBLE_EQ(poly.vertices[0].x, v0.x);
}

void expect_error(const std::string& text, int line, const std::string& key, const std::string& words,
                  const lunarsite::ScenarioReadOptions& o = lt::read_options()) {
  try {
    lunarsite::parse_scenario(text, "s.yaml", o);
    ADD_FAILURE() << "no error for\n" << text;
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ScenarioFrame, ErrorsNameTheLineAndKey) {
  const std::string tail = "target: [1, 1]\nreachable: {radius: 5, candidates: 8}\n";
  expect_error("lander: {position: {lat: 1, lon: 2}}\n" + tail, 1, "lander.position", "needs the scenario's 'frame'");
  expect_error("frame: {lat: 91, lon: 0}\nlander: {position: [0, 0]}\n" + tail, 1, "frame.lat", "between -90 and 90");
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: {lat: 1}}\n" + tail, 2, "lander.position.lon",
               "required key is missing");
  expect_error("frame: {lat: 1, lon: 0, alt: 3}\nlander: {position: [0, 0]}\n" + tail, 1, "frame.alt", "unknown key");
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: {lat: -1, lon: 180}}\n" + tail, 2, "lander.position",
               "antipode");
  expect_error("lander: {position: [0, 0]}\n" + tail + "terrain: {dem: {file: x.tif}}\n", 4, "terrain",
               "needs the scenario's 'frame'");
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: [0, 0]}\n" + tail +
                   "terrain:\n  craters:\n    - {file: c.csv, format: csv, within_km: 5}\n",
               7, "terrain.craters[0].format", "'robbins' or 'table'");
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: [0, 0]}\n" + tail +
                   "terrain:\n  craters:\n    - {file: c.csv, format: robbins}\n",
               7, "terrain.craters[0].within_km", "required");
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: [0, 0]}\n" + tail +
                   "terrain:\n  dem: {file: d.tif, max_slope_deg: 95, max_roughness_m: 1, baseline_m: 10}\n",
               6, "terrain.dem.max_slope_deg", "below 90");
  // The obstacles grow by 2/3 of the simplification tolerance: not beyond the map's bound.
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: [0, 0]}\n" + tail +
                   "terrain:\n  dem: {file: d.tif, max_slope_deg: 9, max_roughness_m: 1, baseline_m: 10,\n"
                   "        tolerance_m: 1e300}\n",
               7, "terrain.dem.tolerance_m", "at most 1e12 m");
  // Without the terrain component (no projection factory) the keys say what is missing.
  expect_error("frame: {lat: 1, lon: 0}\nlander: {position: [0, 0]}\n" + tail, 1, "frame", "terrain component", {});
}

// ---- crater catalogs ---------------------------------------------------------------------------

lunarsite::CraterCatalogSource catalog(const std::string& path, lunarsite::CraterCatalogSource::Format f, double dmin,
                                       double within) {
  lunarsite::CraterCatalogSource s;
  s.file = path, s.format = f, s.min_diameter_km = dmin, s.within_km = within;
  s.at = {"s.yaml", 9, 5, "terrain.craters[0]"};
  return s;
}

TEST(CraterCatalog, RobbinsRowsAreFilteredWrappedAndProjected) {
  // Frame at 10 N, 350 E (= -10): longitudes 0-360 E as Robbins gives them.
  const std::string path = write_file("robbins.csv",
                                      "CRATER_ID,LAT_CIRC_IMG,LON_CIRC_IMG,LAT_ELLI_IMG,DIAM_CIRC_IMG\r\n"
                                      "00-1-000001,10.1,350.2,10.1,2.0\r\n"      // kept: 7 km away
                                      "00-1-000002,10.0,349.0,10.0,0.5\r\n"      // below 1 km
                                      "00-1-000003,-40.0,10.0,-40,30.0\r\n"      // far (latitude alone)
                                      "00-1-000004,10.0,353.0,10.0,4.0\r\n"      // 90 km east: far
                                      "00-1-000005,10.0,351.5,10.0,20.0\r\n"     // 45 km away, rim at 35: kept
                                      "\r\n"
                                      "00-1-000006,9.9,-9.9,9.9,1.5\r\n");       // negative longitude: kept
  const auto proj = lt::make_map_projection({10.0, -10.0});
  lt::CatalogReport rep;
  std::vector<std::string> ids;
  const auto circles =
      lt::read_crater_catalog(catalog(path, lunarsite::CraterCatalogSource::Format::kRobbins, 1.0, 40.0), *proj, rep, &ids);
  EXPECT_EQ(rep.rows, 6u);
  EXPECT_EQ(rep.kept, 3u);
  EXPECT_EQ(rep.below_min_diameter, 1u);
  EXPECT_EQ(rep.beyond_distance, 2u);
  ASSERT_EQ(circles.size(), 3u);
  EXPECT_EQ(ids[0], "00-1-000001");
  EXPECT_EQ(ids[2], "00-1-000006");
  const Vec2 c0 = proj->to_map({10.1, -9.8});
  EXPECT_NEAR(circles[0].center.x, c0.x, 1e-9);
  EXPECT_NEAR(circles[0].center.y, c0.y, 1e-9);
  // The radius covers the crater: at least D/2, enlarged by less than the aeqd's scale there.
  EXPECT_GE(circles[0].radius, 1.0);
  EXPECT_LT(circles[0].radius, 1.0 + 1e-5);
  EXPECT_GE(circles[1].radius, 10.0);
  // Every rim point of a kept crater (spherical trigonometry) lies inside its map circle.
  const GeoPoint centre{10.0, -8.5};
  for (double brg = 0; brg < 360; brg += 10) {
    const double la = centre.lat_deg * kDeg, d = 10.0 / lunarsite::kMoonRadiusKm, b = brg * kDeg;
    const double lat2 = std::asin(std::sin(la) * std::cos(d) + std::cos(la) * std::sin(d) * std::cos(b));
    const double lon2 = centre.lon_deg * kDeg + std::atan2(std::sin(b) * std::sin(d) * std::cos(la),
                                                           std::cos(d) - std::sin(la) * std::sin(lat2));
    const Vec2 rim = proj->to_map({lat2 / kDeg, lon2 / kDeg});
    EXPECT_LE(lunarsite::distance(rim, circles[1].center), circles[1].radius) << brg;
  }
}

TEST(CraterCatalog, TableFormatWithQuotedNames) {
  const std::string path = write_file("table.csv",
                                      "Name,Diameter (km),Latitude,Longitude\n"
                                      "\"Shackleton, the rim\",21.0,-89.67,129.78\n"
                                      "\"de Gerlache\",32.0,-88.5,-87.1\n"
                                      // every field quoted: the quoted fields' storage grows within one row
                                      "\"Sverdrup\",\"12.5\",\"-89.6\",\"131.0\"\n");
  const auto proj = lt::make_map_projection({-89.5, 130.0});
  lt::CatalogReport rep;
  std::vector<std::string> ids;
  const auto c = lt::read_crater_catalog(catalog(path, lunarsite::CraterCatalogSource::Format::kTable, 0, 20.0), *proj,
                                         rep, &ids);
  EXPECT_EQ(rep.rows, 3u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(ids[0], "Shackleton, the rim");
  EXPECT_EQ(ids[1], "Sverdrup");
  const Vec2 sv = proj->to_map({-89.6, 131.0});
  EXPECT_NEAR(c[1].center.x, sv.x, 1e-9);
  EXPECT_NEAR(c[1].center.y, sv.y, 1e-9);
  EXPECT_GE(c[1].radius, 6.25);
  EXPECT_GE(c[0].radius, 10.5);
  EXPECT_LT(c[0].radius, 10.5 * (1 + 1e-4));  // the aeqd's scale 20 km out: 1 + 5e-5
}

void expect_catalog_error(const std::string& name, const std::string& text, int line, const std::string& key,
                          const std::string& words,
                          lunarsite::CraterCatalogSource::Format f = lunarsite::CraterCatalogSource::Format::kRobbins) {
  const std::string path = write_file(name, text);
  const auto proj = lt::make_map_projection({0.0, 0.0});
  lt::CatalogReport rep;
  try {
    lt::read_crater_catalog(catalog(path, f, 0, 100), *proj, rep);
    ADD_FAILURE() << "no error for " << name;
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), path) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(CraterCatalog, MalformedRowsNameFileLineAndColumn) {
  const std::string h = "CRATER_ID,LAT_CIRC_IMG,LON_CIRC_IMG,DIAM_CIRC_IMG\n";
  expect_catalog_error("e1.csv", h + "a,1,2,3\nb,1,x2,3\n", 3, "LON_CIRC_IMG", "must be a number, got 'x2'");
  expect_catalog_error("e2.csv", h + "a,1,2,3\nb,95,2,3\n", 3, "LAT_CIRC_IMG", "between -90 and 90");
  expect_catalog_error("e3.csv", h + "a,1,2,-3\n", 2, "DIAM_CIRC_IMG", "> 0 km");
  expect_catalog_error("e4.csv", h + "a,1,2\n", 2, "", "has 3 fields");
  expect_catalog_error("e5.csv", "ID,LAT,LON,D\n1,2,3,4\n", 1, "", "lacks the column(s) LAT_CIRC_IMG LON_CIRC_IMG");
  expect_catalog_error("e6.csv", h + "a,,2,3\n", 2, "LAT_CIRC_IMG", "is empty");
  // A number no double holds is not "not a number" (until 25 December it read "must be a number").
  expect_catalog_error("e6b.csv", h + "a,1,2,1e400\n", 2, "DIAM_CIRC_IMG",
                       "must be a number within a double's range (magnitude 2.2e-308 to 1.8e308, or 0), got '1e400'");
  expect_catalog_error("e6c.csv", h + "a,1e-400,2,3\n", 2, "LAT_CIRC_IMG", "within a double's range");
  expect_catalog_error("e7.csv", "Diameter (m),Lat,Lon\n1,2,3\n", 1, "Diameter (m)", "in km",
                       lunarsite::CraterCatalogSource::Format::kTable);
  expect_catalog_error("e8.csv", h + "\"a,1,2,3\n", 2, "", "unterminated");
  // A rim around to the frame's antipode (here the centre is the antipode itself, which has no
  // map point: an internal error until 24 December).
  expect_catalog_error("e9.csv", h + "a,1,2,3\nb,0,180,11000\n", 3, "DIAM_CIRC_IMG",
                       "a crater 11000 km across, 5458 km from the frame's centre, reaches around the Moon");
  expect_catalog_error("e10.csv", h + "b,0,-179.9,10900\n", 2, "DIAM_CIRC_IMG", "to its antipode");
  // A file that cannot be opened names the scenario's key.
  const auto proj = lt::make_map_projection({0.0, 0.0});
  lt::CatalogReport rep;
  try {
    lt::read_crater_catalog(catalog(temp_dir() + "/absent.csv", lunarsite::CraterCatalogSource::Format::kRobbins, 0, 1),
                            *proj, rep);
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.line(), 9);
    EXPECT_EQ(e.key(), "terrain.craters[0].file");
  }
}

// ---- DEM hazards -------------------------------------------------------------------------------

// Writes a GeoTIFF of w x h cells of `px` metres whose top-left corner is (x0, y0) in `srs_wkt`
// (metres), elevations z(col, row); NaN cells get the nodata value -9999.
std::string write_dem(const std::string& name, int w, int h, double px, double x0, double y0, const std::string& srs,
                      const std::function<double(int, int)>& z) {
  GDALAllRegister();
  const std::string path = temp_dir() + "/" + name;
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDatasetUniquePtr ds(drv->Create(path.c_str(), w, h, 1, GDT_Float32, nullptr));
  double gt[6] = {x0, px, 0, y0, 0, -px};
  ds->SetGeoTransform(gt);
  if (!srs.empty()) {
    OGRSpatialReference s;
    s.SetFromUserInput(srs.c_str());
    ds->SetSpatialRef(&s);
  }
  std::vector<float> v(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double e = z(c, r);
      v[static_cast<std::size_t>(r) * w + c] = std::isnan(e) ? -9999.0f : static_cast<float>(e);
    }
  GDALRasterBand* b = ds->GetRasterBand(1);
  b->SetNoDataValue(-9999.0);
  EXPECT_EQ(b->RasterIO(GF_Write, 0, 0, w, h, v.data(), w, h, GDT_Float32, 0, 0, nullptr), CE_None);
  return path;
}

lunarsite::DemSource dem_source(const std::string& path, double slope, double rough, double baseline,
                                std::optional<double> tol = std::nullopt) {
  lunarsite::DemSource s;
  s.file = path, s.max_slope_deg = slope, s.max_roughness_m = rough, s.baseline_m = baseline, s.tolerance_m = tol;
  s.at = {"s.yaml", 12, 3, "terrain.dem"};
  return s;
}

// Point in or on a polygon (even-odd; "on" within 1e-9 km), and the distance to its boundary.
double boundary_distance(const Polygon& p, Vec2 q) {
  double best = 1e300;
  const auto& v = p.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % v.size()], d = b - a;
    const double t = std::clamp(lunarsite::dot(q - a, d) / lunarsite::dot(d, d), 0.0, 1.0);
    best = std::min(best, lunarsite::distance(q, a + t * d));
  }
  return best;
}
bool inside(const Polygon& p, Vec2 q) {
  bool in = false;
  const auto& v = p.vertices;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
    if ((v[i].y > q.y) != (v[j].y > q.y) && q.x < (v[j].x - v[i].x) * (q.y - v[i].y) / (v[j].y - v[i].y) + v[i].x)
      in = !in;
  return in;
}
bool covered(const std::vector<Polygon>& ps, Vec2 q) {
  for (const auto& p : ps)
    if (inside(p, q) || boundary_distance(p, q) < 1e-9) return true;
  return false;
}

// The DEM's frame: its CRS is the map frame's own aeqd, in metres, so a cell (c, r) is the
// square [x0 + c px, x0 + (c+1) px] x [y0 - (r+1) px, y0 - r px] on the map.
const MapFrame kDemFrame{-85.0, 30.0};
std::string dem_frame_srs() {
  return "+proj=aeqd +lat_0=-85 +lon_0=30 +R=1737400 +units=m +no_defs +type=crs";
}

TEST(DemHazards, KnownSlopesStepsAndHolesAreFlagged) {
  // 120 x 100 cells of 5 m. A 5 degree tilt everywhere (safe under 10), a 20 degree ramp over
  // columns 20..39 (steep), a 3 m step at column 80 (rough), a hole of no data at rows 70..74,
  // columns 50..54.
  const double px = 5.0;
  auto z = [&](int c, int r) -> double {
    if (r >= 70 && r < 75 && c >= 50 && c < 55) return std::nan("");
    double e = std::tan(5 * kDeg) * r * px;
    if (c >= 20 && c < 40) e += std::tan(20 * kDeg) * (c - 20) * px;
    if (c >= 40) e += std::tan(20 * kDeg) * 20 * px;
    if (c >= 80) e += 3.0;
    return e;
  };
  const std::string path = write_dem("known.tif", 120, 100, px, -300, 250, dem_frame_srs(), z);
  lt::DemReport rep;
  const lt::HazardGrid g = lt::hazard_grid(dem_source(path, 10.0, 0.5, 15.0), rep);
  EXPECT_EQ(rep.window, 3);
  EXPECT_EQ(rep.nodata_cells, 25u);
  using F = lt::HazardGrid;
  auto flag = [&](int c, int r) { return g.flags[static_cast<std::size_t>(r) * g.width + c]; };
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 120; ++c) {
      const bool hole = r >= 70 && r < 75 && c >= 50 && c < 55;
      if (hole) {
        EXPECT_TRUE(flag(c, r) & F::kNoData);
      }
      if (c >= 21 && c <= 38) {
        EXPECT_TRUE(flag(c, r) & F::kSteep) << c << "," << r;
      }
      if (c == 79 || c == 80) {
        EXPECT_TRUE(flag(c, r) & F::kRough) << c << "," << r;
      }
      // Cells whose window meets neither the ramp's edges, the step nor the hole are safe: a
      // tilted plane fits them exactly (slope 5 < 10 degrees, residual 0).
      const bool near_feature = (c >= 19 && c <= 41) || (c >= 78 && c <= 81);
      if (!near_feature && !hole) {
        EXPECT_EQ(flag(c, r), 0) << c << "," << r;
      }
    }
  EXPECT_EQ(rep.hazard_cells, static_cast<std::size_t>(std::count_if(g.flags.begin(), g.flags.end(), [](unsigned char f) { return f != 0; })));
  EXPECT_EQ(rep.crs_id, "");
}

TEST(DemHazards, PolygonsContainEveryHazardCellAndStayWithinTheTolerance) {
  const double px = 5.0, x0 = -300, y0 = 250;
  // Blobs of hazard: a steep square, a diagonal line of rough spikes, a hole, the raster edge.
  auto z = [&](int c, int r) -> double {
    if (r >= 60 && r < 64 && c >= 10 && c < 30) return std::nan("");
    if (c >= 30 && c < 45 && r >= 20 && r < 35) return (c - 30) * px * std::tan(30 * kDeg);
    if (c == r + 40 && c > 60 && c < 100) return 2.0;
    if (c > 110 && r < 5) return (r + c) * 3.0;
    return 0.0;
  };
  const std::string path = write_dem("blobs.tif", 120, 100, px, x0, y0, dem_frame_srs(), z);
  const auto proj = lt::make_map_projection(kDemFrame);
  for (double tol : {5.0, 12.0}) {
    lt::DemReport rep;
    const auto src = dem_source(path, 12.0, 0.5, 15.0, tol);
    const lt::HazardGrid g = lt::hazard_grid(src, rep);
    const auto polys = lt::hazard_polygons(g, src, *proj, rep);
    ASSERT_GT(rep.hazard_cells, 0u);
    ASSERT_FALSE(polys.empty());
    EXPECT_EQ(rep.polygons, polys.size());
    EXPECT_NO_THROW(lunarsite::validate_obstacles(std::vector<lunarsite::Obstacle>(polys.begin(), polys.end())));
    const double km = 1e-3;
    // Every hazard cell (its corners and centre) is inside a polygon.
    std::vector<Vec2> hazard_centres;
    for (int r = 0; r < g.height; ++r)
      for (int c = 0; c < g.width; ++c) {
        if (!g.hazard(c, r)) continue;
        const double xl = (x0 + c * px) * km, xr = (x0 + (c + 1) * px) * km;
        const double yt = (y0 - r * px) * km, yb = (y0 - (r + 1) * px) * km;
        for (Vec2 q : {Vec2{xl, yt}, Vec2{xr, yt}, Vec2{xl, yb}, Vec2{xr, yb}, Vec2{0.5 * (xl + xr), 0.5 * (yt + yb)}})
          ASSERT_TRUE(covered(polys, q)) << "hazard cell " << c << "," << r << " tol " << tol;
        hazard_centres.push_back({0.5 * (xl + xr), 0.5 * (yt + yb)});
      }
    // No safe cell centre inside a polygon lies farther than the tolerance from a hazard cell
    // (the distance to the nearest hazard cell's square: centre distance less half a diagonal).
    std::size_t safe_inside = 0;
    for (int r = 0; r < g.height; ++r)
      for (int c = 0; c < g.width; ++c) {
        if (g.hazard(c, r)) continue;
        const Vec2 q{(x0 + (c + 0.5) * px) * km, (y0 - (r + 0.5) * px) * km};
        bool in = false;
        for (const auto& p : polys) in = in || inside(p, q);
        if (!in) continue;
        ++safe_inside;
        double best = 1e300;
        for (Vec2 h : hazard_centres) best = std::min(best, std::max(std::abs(h.x - q.x), std::abs(h.y - q.y)));
        const double to_square = std::max(0.0, best - 0.5 * px * km);
        EXPECT_LE(to_square, tol * km + 1e-9) << "safe cell " << c << "," << r << " tol " << tol;
      }
    EXPECT_GT(safe_inside, 0u);  // the polygons do grow: the check above is not empty
    EXPECT_EQ(rep.holes_filled, 0u);
    EXPECT_DOUBLE_EQ(rep.tolerance_m, tol);
  }
}

TEST(DemHazards, SafeIslandsInsideAHazardRingAreFilledAndCounted) {
  auto z = [](int c, int r) -> double {
    const bool ring = (c >= 20 && c < 80 && (r == 20 || r == 21 || r == 78 || r == 79)) ||
                      (r >= 20 && r < 80 && (c == 20 || c == 21 || c == 78 || c == 79));
    return ring ? std::nan("") : 0.0;
  };
  const std::string path = write_dem("ring.tif", 100, 100, 2.0, 0, 200, dem_frame_srs(), z);
  const auto proj = lt::make_map_projection(kDemFrame);
  lt::DemReport rep;
  const auto polys = lt::dem_hazards(dem_source(path, 10, 1, 6), *proj, rep);
  ASSERT_EQ(polys.size(), 1u);
  EXPECT_EQ(rep.holes_filled, 1u);
  EXPECT_TRUE(inside(polys[0], {0.1, 0.1}));  // the island's centre, (50, 50) cells
}

TEST(DemHazards, ADemInThePolarStereographicCrsIsReprojected) {
  // LOLA's polar products use IAU_2015:30135 (south polar stereographic on the Moon sphere).
  // A steep square around a point given in lat/lon must come out around its map position.
  const auto proj = lt::make_map_projection(kDemFrame);
  OGRSpatialReference geo, ps;
  geo.SetFromUserInput("+proj=longlat +R=1737400 +no_defs +type=crs");
  ps.SetFromUserInput("IAU_2015:30135");
  geo.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  ps.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&geo, &ps));
  double x = kDemFrame.lon_deg + 0.05, y = kDemFrame.lat_deg + 0.02;  // lon, lat
  ASSERT_TRUE(ct->Transform(1, &x, &y));
  const double px = 5.0, x0 = std::floor(x / px) * px - 50 * px, y0 = std::floor(y / px) * px + 50 * px;
  auto z = [](int c, int r) -> double { return (c >= 45 && c < 55 && r >= 45 && r < 55) ? c * 10.0 : 0.0; };
  const std::string path = write_dem("polar.tif", 100, 100, px, x0, y0, "IAU_2015:30135", z);
  lt::DemReport rep;
  const auto src = dem_source(path, 10, 5, 15);
  const lt::HazardGrid g = lt::hazard_grid(src, rep);
  const auto polys = lt::hazard_polygons(g, src, *proj, rep);
  EXPECT_EQ(rep.crs_id, "IAU_2015:30135");
  EXPECT_GE(rep.crs_confidence, 50);
  ASSERT_EQ(polys.size(), 1u);
  const Vec2 centre = proj->to_map({kDemFrame.lat_deg + 0.02, kDemFrame.lon_deg + 0.05});
  EXPECT_TRUE(inside(polys[0], centre));
  // Every hazard cell's corners, taken from the polar grid to lat/lon by GDAL and onto the map by
  // the frame's projection, are covered (the grid is turned by ~30 degrees on the map).
  std::unique_ptr<OGRCoordinateTransformation> back(OGRCreateCoordinateTransformation(&ps, &geo));
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      if (!g.hazard(c, r)) continue;
      for (int k = 0; k < 4; ++k) {
        double cx = x0 + (c + k % 2) * px, cy = y0 - (r + k / 2) * px;
        ASSERT_TRUE(back->Transform(1, &cx, &cy));
        ASSERT_TRUE(covered(polys, proj->to_map({cy, cx}))) << c << "," << r;
      }
    }
  // 10 steep cells and the window's cell on each side: 12 x 5 m, grown by at most 5 m a side.
  double area = 0;
  const auto& v = polys[0].vertices;
  for (std::size_t i = 0; i < v.size(); ++i) area += lunarsite::cross(v[i], v[(i + 1) % v.size()]);
  area = std::abs(area) / 2 * 1e6;  // m^2
  EXPECT_GT(area, 60.0 * 60.0);
  EXPECT_LT(area, 70.0 * 70.0);
}

// hazard_grid refuses the DEM `src` names with a ScenarioError at the scenario's terrain.dem.file
// key, whose message holds `words`.
void expect_dem_refused(const lunarsite::DemSource& src, const std::string& words) {
  lt::DemReport rep;
  try {
    lt::hazard_grid(src, rep);
    ADD_FAILURE() << src.file;
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.key(), "terrain.dem.file");
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(DemHazards, ADemThatIsNotOnTheMoonOrHasNoCrsIsRefused) {
  auto flat = [](int, int) { return 0.0; };
  auto expect = [](const std::string& path, const std::string& words) {
    expect_dem_refused(dem_source(path, 10, 1, 10), words);
  };
  expect(write_dem("earth.tif", 10, 10, 5, 500000, 4000000, "EPSG:32633", flat), "is not on the Moon");
  expect(write_dem("nocrs.tif", 10, 10, 5, 0, 0, "", flat), "has no CRS");
  expect(write_dem("geo.tif", 10, 10, 0.001, 0, 0, "IAU_2015:30100", flat), "geographic");
  expect(temp_dir() + "/absent.tif", "cannot be read");
  // A geotransform whose pixels have no width (a VRT can say so): refused, not polygonized into slivers.
  const std::string tif = write_dem("flat.tif", 2, 2, 5, 0, 0, "IAU_2015:30135", flat);
  expect(write_file("zero.vrt", "<VRTDataset rasterXSize=\"2\" rasterYSize=\"2\"><SRS>IAU_2015:30135</SRS>"
                                "<GeoTransform>0, 0, 0, 0, 0, -5</GeoTransform><VRTRasterBand dataType=\"Float32\" "
                                "band=\"1\"><SimpleSource><SourceFilename>" + tif + "</SourceFilename><SourceBand>1"
                                "</SourceBand></SimpleSource></VRTRasterBand></VRTDataset>\n"),
         "has a degenerate pixel size (0 x -5 m)");
  expect(write_file("text.tif", "not a raster\n"), "cannot be read");
}

// Sets a DEM's band scale, offset and unit, as GDAL reads them back (GeoTIFF metadata).
void set_band(const std::string& path, double scale, double offset, const std::string& unit) {
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE));
  ASSERT_TRUE(ds);
  GDALRasterBand* b = ds->GetRasterBand(1);
  b->SetScale(scale);
  b->SetOffset(offset);
  b->SetUnitType(unit.c_str());
}

// A height is raw x scale (+ offset) in the band's unit: the scale and the unit change the
// slopes and the roughness, the offset (which cancels in a plane fit) changes nothing. Raw
// heights tilt by tan 8 degrees per metre, with a raw step of 3 at column 20.
TEST(DemHazards, TheBandsScaleAndUnitMakeTheHeightsMetres) {
  const double px = 5.0;
  auto z = [&](int c, int) { return std::tan(8 * kDeg) * c * px + (c >= 20 ? 3.0 : 0.0); };
  struct Case {
    double scale, offset;
    std::string unit;
    double metres_per_step;
  };
  for (const Case& k : {Case{1, 0, "", 1}, Case{1, 1737400, "metre", 1}, Case{2, 0, "m", 2},
                        Case{-2, 5, "Meters", 2}, Case{0.5, 1737400, "m", 0.5}, Case{0.001, 0, "KILOMETERS", 1}}) {
    const std::string path = write_dem("scaled.tif", 40, 10, px, -100, 25, dem_frame_srs(), z);
    set_band(path, k.scale, k.offset, k.unit);
    lt::DemReport rep;
    const lt::HazardGrid g = lt::hazard_grid(dem_source(path, 12.0, 1.2, 15.0), rep);
    EXPECT_DOUBLE_EQ(rep.height_scale_m, k.metres_per_step) << k.scale << " " << k.unit;
    // The tilt in metres is tan 8 deg x the step: steep (above 12 degrees) from 1.52 m per step.
    // A 3-cell fit across the raw step of 3 leaves a residual of 1 step: rough (above 1.2 m) from
    // 1.2 m per step.
    const bool steep = std::tan(8 * kDeg) * k.metres_per_step > std::tan(12 * kDeg);
    const bool rough = k.metres_per_step > 1.2;
    for (int c = 0; c < 40; ++c) {
      const unsigned char f = g.flags[static_cast<std::size_t>(5) * g.width + c];
      const std::string what = std::to_string(k.scale) + " '" + k.unit + "' col " + std::to_string(c);
      if (c < 18 || c > 21) {
        EXPECT_EQ((f & lt::HazardGrid::kSteep) != 0, steep) << what;
        EXPECT_EQ(f & lt::HazardGrid::kRough, 0) << what;
      }
      if (c == 19 || c == 20) {
        EXPECT_EQ((f & lt::HazardGrid::kRough) != 0, rough) << what;
      }
    }
  }
  // A unit that is not a length lunarsite knows, and a zero scale, are refused by name.
  for (const auto& [scale, unit, words] : {std::tuple{1.0, std::string("ft"), "a unit lunarsite does not know"},
                                           std::tuple{0.0, std::string("m"), "band scale of 0"}}) {
    const std::string path = write_dem("badunit.tif", 10, 10, px, -100, 25, dem_frame_srs(), z);
    set_band(path, scale, 0, unit);
    expect_dem_refused(dem_source(path, 12.0, 1.0, 15.0), words);
  }
}

// A baseline wider than the DEM is refused at the baseline's own key (one of 1e12 m once
// overflowed into a silent 3-cell window), and a lone cell, which no plane fits, is a hazard
// counted as such.
TEST(DemHazards, ABaselineWiderThanTheDemIsRefusedAndALoneCellIsUnfit) {
  auto flat = [](int, int) { return 0.0; };
  const std::string path = write_dem("narrow.tif", 8, 4, 5.0, -100, 25, dem_frame_srs(), flat);
  lt::DemReport rep;
  EXPECT_NO_THROW(lt::hazard_grid(dem_source(path, 10, 1, 40.0), rep));  // exactly the 8 cells across
  EXPECT_EQ(rep.window, 9);  // 7 and 9 are as near to 8: the larger, clipped at the edges
  for (const double baseline : {40.001, 1e12, 1e300, std::numeric_limits<double>::infinity()}) {
    lunarsite::DemSource s = dem_source(path, 10, 1, baseline);
    s.baseline_at = {"s.yaml", 14, 17, "terrain.dem.baseline_m"};
    try {
      lt::hazard_grid(s, rep);
      ADD_FAILURE() << baseline;
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.line(), 14);
      EXPECT_EQ(e.column(), 17);
      EXPECT_EQ(e.key(), "terrain.dem.baseline_m");
      EXPECT_NE(std::string(e.what()).find("8 x 4 cells of 5 m: 40 m across"), std::string::npos) << e.what();
    }
  }
  // Without the baseline's own position, the dem map's, with the key spelled out.
  try {
    lt::hazard_grid(dem_source(path, 10, 1, 1e12), rep);
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), 12);
    EXPECT_EQ(e.key(), "terrain.dem.baseline_m");
  }
  const std::string one = write_dem("one.tif", 1, 1, 5.0, -100, 25, dem_frame_srs(), flat);
  const lt::HazardGrid g = lt::hazard_grid(dem_source(one, 10, 1, 5.0), rep);
  EXPECT_EQ(g.flags[0], lt::HazardGrid::kNoData);
  EXPECT_EQ(rep.hazard_cells, 1u);
  EXPECT_EQ(rep.nodata_cells, 0u);
  EXPECT_EQ(rep.unfit_cells, 1u);
}

// A cancel stops the classification within a few rows, polled on the calling thread alone (a
// Python signal check needs it); load_terrain then leaves the scenario as it was, its catalog
// craters not appended either.
TEST(DemHazards, ACancelStopsTheClassificationOnTheCallingThread) {
  auto tilt = [](int c, int r) { return 0.1 * c + 0.05 * r; };
  const std::string path = write_dem("cancel.tif", 200, 400, 5.0, -100, 25, dem_frame_srs(), tilt);
  const std::thread::id caller = std::this_thread::get_id();
  int polls = 0;
  bool elsewhere = false;
  auto after = [&](int n) {
    return [&, n] {
      elsewhere = elsewhere || std::this_thread::get_id() != caller;
      return ++polls >= n;
    };
  };
  lt::DemReport rep;
  EXPECT_THROW(lt::hazard_grid(dem_source(path, 10, 1, 15), rep, after(3)), lunarsite::Cancelled);
  EXPECT_EQ(polls, 3);
  EXPECT_FALSE(elsewhere);
  polls = 0;
  EXPECT_NO_THROW(lt::hazard_grid(dem_source(path, 10, 1, 15), rep, after(1000000)));
  EXPECT_GE(polls, 400 / 4);  // every row of the calling thread's share
  EXPECT_FALSE(elsewhere);
  // A cancel that throws: its exception, once the other threads are joined (not std::terminate).
  EXPECT_THROW(lt::hazard_grid(dem_source(path, 10, 1, 15), rep, [] () -> bool { throw std::runtime_error("x"); }),
               std::runtime_error);

  lunarsite::Scenario sc = lunarsite::parse_scenario(
      "frame: {lat: -85, lon: 30}\nlander: {position: [0, 0]}\ntarget: [1, 1]\nreachable: {radius: 2, candidates: 8}\n"
      "obstacles:\n  - circle: {center: [5, 5], radius: 1}\n",
      "s.yaml", lt::read_options());
  sc.terrain.craters.push_back(catalog(write_file("one.csv", "CRATER_ID,LAT_CIRC_IMG,LON_CIRC_IMG,DIAM_CIRC_IMG\n"
                                                              "a,-85,30,2\n"),
                                       lunarsite::CraterCatalogSource::Format::kRobbins, 0, 50));
  sc.terrain.dem = dem_source(path, 10, 1, 15);
  polls = 0;
  EXPECT_THROW(lt::load_terrain(sc, after(2)), lunarsite::Cancelled);
  EXPECT_EQ(sc.obstacles.size(), 1u);
  EXPECT_FALSE(sc.terrain.empty());
  const lt::TerrainReport done = lt::load_terrain(sc);
  EXPECT_EQ(sc.obstacles.size(), 2u + done.dem->polygons);
  EXPECT_TRUE(sc.terrain.empty());
}

// ---- a plan written as a GeoPackage --------------------------------------------------------------

TEST(GeoPackage, LayersAndTheMoonCrsReadBack) {
  lunarsite::Mission m;
  m.scenario = lunarsite::parse_scenario(kFramed, "f.yaml", lt::read_options());
  const lunarsite::PlanResult r = lunarsite::plan(m);
  ASSERT_EQ(r.status, lunarsite::PlanStatus::kChosen);
  const std::string bytes = lt::to_geopackage(m, r, {"", "dem"});
  const std::string path = write_file("plan.gpkg", bytes);
  GDALAllRegister();
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  ASSERT_TRUE(ds);
  std::vector<std::string> names;
  for (int i = 0; i < ds->GetLayerCount(); ++i) names.push_back(ds->GetLayer(i)->GetName());
  for (const char* n : {"obstacles", "contour", "candidates", "path", "sites"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  OGRLayer* obstacles = ds->GetLayerByName("obstacles");
  EXPECT_EQ(obstacles->GetFeatureCount(), 2);
  const OGRSpatialReference* srs = obstacles->GetSpatialRef();
  ASSERT_TRUE(srs);
  EXPECT_NEAR(srs->GetSemiMajor(), 1737400.0, 1e-6);
  EXPECT_DOUBLE_EQ(srs->GetLinearUnits(), 1000.0);
  obstacles->ResetReading();
  std::vector<std::string> origins;
  for (auto& f : *obstacles) origins.push_back(f->GetFieldAsString("origin"));
  EXPECT_EQ(origins, (std::vector<std::string>{"scenario", "dem"}));
  EXPECT_EQ(ds->GetLayerByName("candidates")->GetFeatureCount(), 36);
  // Measures are reals whatever their values (the contour's radius here is a whole 11 km), an
  // index an integer.
  const OGRFeatureDefn* contour = ds->GetLayerByName("contour")->GetLayerDefn();
  ASSERT_GE(contour->GetFieldIndex("radius_km"), 0);
  EXPECT_EQ(contour->GetFieldDefn(contour->GetFieldIndex("radius_km"))->GetType(), OFTReal);
  EXPECT_EQ(contour->GetFieldDefn(contour->GetFieldIndex("index"))->GetType(), OFTInteger);
  for (auto& f : *ds->GetLayerByName("contour")) EXPECT_DOUBLE_EQ(f->GetFieldAsDouble("radius_km"), 11.0);
  // The chosen site's point equals the plan's, in km on the frame's map.
  OGRLayer* sites = ds->GetLayerByName("sites");
  bool found = false;
  for (auto& f : *sites)
    if (std::string(f->GetFieldAsString("kind")) == "chosen_site") {
      const auto* p = f->GetGeometryRef()->toPoint();
      EXPECT_NEAR(p->getX(), r.chosen()->position.x, 1e-8);  // 10 significant digits, as the GeoJSON's
      EXPECT_NEAR(p->getY(), r.chosen()->position.y, 1e-8);
      found = true;
    }
  EXPECT_TRUE(found);
  // Without a frame there are no lunar coordinates to write.
  lunarsite::Mission flat;
  flat.scenario = lunarsite::parse_scenario("lander: {position: [0, 0]}\ntarget: [3, 3]\nreachable: {radius: 1, candidates: 4}\n", "p.yaml");
  EXPECT_THROW(lt::to_geopackage(flat, lunarsite::plan(flat)), lunarsite::InvalidParameter);
}

}  // namespace
