// DEM hazards (docs/terrain.md): GDAL reads the raster and its CRS, every cell is classified by
// a plane fit over the baseline window, GDAL polygonizes the hazard cells, and OGR (GEOS) grows
// and simplifies the polygons in the map frame so that they stay conservative.
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <ogr_geometry.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "lunarsite/errors.hpp"
#include "lunarsite/terrain.hpp"
#include "lunarsite/units.hpp"
#include "terrain/gdal_common.hpp"

namespace lunarsite::terrain {
namespace {

[[noreturn]] void dem_error(const DemSource& src, const std::string& msg) {
  throw ScenarioError(src.at.file, src.at.line, src.at.column, src.at.key + ".file",
                      "'" + src.at.key + ".file': the DEM '" + src.file + "' " + msg);
}

// Metres per unit of the band's heights: GDAL's unit names for metres and kilometres, in any
// case; 0 for a unit lunarsite does not know (refused, never guessed to be metres).
double metres_per_height_unit(std::string unit) {
  std::transform(unit.begin(), unit.end(), unit.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* m : {"", "m", "metre", "metres", "meter", "meters"})
    if (unit == m) return 1.0;
  for (const char* km : {"km", "kilometre", "kilometres", "kilometer", "kilometers"})
    if (unit == km) return 1000.0;
  return 0.0;
}

// Fits z = a + b u + c v over the valid cells of the window around (col, row) and flags the cell.
struct Classifier {
  const std::vector<float>& z;
  const std::vector<unsigned char>& valid;
  int w, h, half;
  double dx, dy;  // metres per column and per row (signed as the geotransform)
  double max_slope_tan, max_rough;

  unsigned char classify(int col, int row) const {
    const std::size_t c0 = static_cast<std::size_t>(row) * w + col;
    if (!valid[c0]) return HazardGrid::kNoData;
    const double zc = z[c0];
    const int r0 = std::max(0, row - half), r1 = std::min(h - 1, row + half);
    const int q0 = std::max(0, col - half), q1 = std::min(w - 1, col + half);
    double n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0, sz = 0, suz = 0, svz = 0;
    for (int r = r0; r <= r1; ++r) {
      const double v = (r - row) * dy;
      const std::size_t base = static_cast<std::size_t>(r) * w;
      for (int q = q0; q <= q1; ++q) {
        if (!valid[base + q]) continue;
        const double u = (q - col) * dx, dz = z[base + q] - zc;
        n += 1, su += u, sv += v, suu += u * u, suv += u * v, svv += v * v;
        sz += dz, suz += u * dz, svz += v * dz;
      }
    }
    // Normal equations [n su sv; su suu suv; sv suv svv] [a b c] = [sz suz svz], by Cramer.
    const double det = n * (suu * svv - suv * suv) - su * (su * svv - suv * sv) + sv * (su * suv - suu * sv);
    const double scale = n * suu * svv;
    if (n < 3 || !(std::abs(det) > 1e-9 * scale)) return HazardGrid::kNoData;
    const double a = (sz * (suu * svv - suv * suv) - su * (suz * svv - suv * svz) + sv * (suz * suv - suu * svz)) / det;
    const double b = (n * (suz * svv - svz * suv) - sz * (su * svv - suv * sv) + sv * (su * svz - suz * sv)) / det;
    const double c = (n * (suu * svz - suv * suz) - su * (su * svz - suz * sv) + sz * (su * suv - suu * sv)) / det;
    unsigned char f = 0;
    if (std::sqrt(b * b + c * c) > max_slope_tan) f |= HazardGrid::kSteep;
    double worst = 0;
    for (int r = r0; r <= r1; ++r) {
      const double v = (r - row) * dy;
      const std::size_t base = static_cast<std::size_t>(r) * w;
      for (int q = q0; q <= q1; ++q) {
        if (!valid[base + q]) continue;
        const double u = (q - col) * dx;
        worst = std::max(worst, std::abs(z[base + q] - zc - (a + b * u + c * v)));
      }
    }
    if (worst > max_rough) f |= HazardGrid::kRough;
    return f;
  }
};

}  // namespace

HazardGrid hazard_grid(const DemSource& src, DemReport& report, const TerrainCancel& cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  register_gdal();
  report = DemReport{};
  report.file = src.file;
  CplErrorCapture capture;
  GDALDatasetUniquePtr ds(GDALDataset::Open(src.file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) dem_error(src, "cannot be read: " + capture.message("not a raster GDAL knows"));
  if (ds->GetRasterCount() < 1) dem_error(src, "has no raster band");
  HazardGrid g;
  g.width = ds->GetRasterXSize(), g.height = ds->GetRasterYSize();
  if (ds->GetGeoTransform(g.geotransform.data()) != CE_None) dem_error(src, "has no georeferencing (geotransform)");
  const auto& gt = g.geotransform;
  if (gt[2] != 0.0 || gt[4] != 0.0) dem_error(src, "is rotated or sheared: warp it north-up first (gdalwarp)");
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  if (!srs || srs->IsEmpty()) dem_error(src, "has no CRS: lunarsite will not guess where it lies");
  const double a = srs->GetSemiMajor();
  if (!(std::abs(a - kMoonRadiusKm * 1000.0) < 10000.0))
    dem_error(src, "is not on the Moon: its CRS '" + std::string(srs->GetName() ? srs->GetName() : "?") +
                       "' has a semi-major axis of " + std::to_string(a) + " m");
  if (!srs->IsProjected())
    dem_error(src, "is in geographic (lat/lon) coordinates: project it first (gdalwarp -t_srs ...), so that its "
                   "cells have a size in metres");
  const double to_m = srs->GetLinearUnits();
  report.crs = srs->GetName() ? srs->GetName() : "";
  report.crs_id = identify_crs(*srs, report.crs_confidence);
  char* wkt = nullptr;
  const char* const wkt_options[] = {"FORMAT=WKT2_2019", nullptr};
  srs->exportToWkt(&wkt, wkt_options);
  g.crs_wkt = wkt ? wkt : "";
  CPLFree(wkt);

  // Before any cell is read.
  const double dx = gt[1] * to_m, dy = gt[5] * to_m;
  if (!(std::isfinite(dx) && std::isfinite(dy) && dx != 0.0 && dy != 0.0)) {
    char b[96];
    std::snprintf(b, sizeof b, "has a degenerate pixel size (%.6g x %.6g m)", dx, dy);
    dem_error(src, b);
  }

  GDALRasterBand* band = ds->GetRasterBand(1);
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  const std::string unit = band->GetUnitType() ? band->GetUnitType() : "";
  const double unit_m = metres_per_height_unit(unit);
  if (unit_m == 0.0)
    dem_error(src, "has heights in '" + unit + "', a unit lunarsite does not know (m or km; a DEM in other units "
                   "must be converted first, e.g. gdal_translate -scale)");
  // A height is raw x scale + offset (GDAL's band scaling, e.g. a PDS3 LOLA product's 0.5 m
  // steps): the scale applies; the offset cancels in every plane fit and is not added, which
  // keeps float32's resolution (an offset of 1737.4 km would leave 0.125 m).
  int has_scale = 0;
  const double z_scale = band->GetScale(&has_scale);
  if (!std::isfinite(z_scale) || z_scale == 0.0) {
    char b[64];
    std::snprintf(b, sizeof b, "%.6g", z_scale);  // std::to_string would print 0.000000
    dem_error(src, std::string("has a band scale of ") + b + ": its heights would all be equal");
  }
  const double z_to_m = unit_m * std::abs(z_scale);
  report.height_scale_m = z_to_m;
  const std::size_t cells = static_cast<std::size_t>(g.width) * g.height;
  std::vector<float> z(cells);
  if (band->RasterIO(GF_Read, 0, 0, g.width, g.height, z.data(), g.width, g.height, GDT_Float32, 0, 0, nullptr) !=
      CE_None)
    dem_error(src, "cannot be read: " + capture.message("read error"));
  std::vector<unsigned char> valid(cells);
  for (std::size_t i = 0; i < cells; ++i) {
    const bool ok = std::isfinite(z[i]) && !(has_nodata && static_cast<double>(z[i]) == static_cast<double>(static_cast<float>(nodata)));
    valid[i] = ok;
    if (ok) z[i] = static_cast<float>(z[i] * z_to_m);
  }
  report.width = g.width, report.height = g.height;
  report.pixel_m = std::max(std::abs(dx), std::abs(dy));
  // A baseline wider than the raster would fit one plane to all of it: refused, which also keeps
  // the window's side within the raster's (and an int).
  const double extent_m = std::max(g.width * std::abs(dx), g.height * std::abs(dy));
  if (!(src.baseline_m <= extent_m)) {
    const SourceRef at = src.baseline_at.key.empty()
                             ? SourceRef{src.at.file, src.at.line, src.at.column, src.at.key + ".baseline_m"}
                             : src.baseline_at;
    char msg[512];
    std::snprintf(msg, sizeof msg, "'%s': %.6g m is wider than the DEM '%s' (%d x %d cells of %.6g m: %.6g m across)",
                  at.key.c_str(), src.baseline_m, src.file.c_str(), g.width, g.height, report.pixel_m, extent_m);
    throw ScenarioError(at.file, at.line, at.column, at.key, msg);
  }
  // The odd window side nearest the baseline, three cells at least.
  const int half = std::max(1, static_cast<int>(std::lround((src.baseline_m / report.pixel_m - 1.0) / 2.0)));
  report.window = 2 * half + 1;
  const Classifier cls{z, valid, g.width, g.height, half, dx, dy,
                       std::tan(src.max_slope_deg * units::kDeg), src.max_roughness_m};
  g.flags.assign(cells, 0);
  // Rows interleaved over the threads, the calling one among them: it alone polls `cancel` (which
  // may need it, as Python's signal check does), and a cancel stops every thread at its next row.
  const unsigned threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::atomic<bool> stop{false};
  auto rows = [&](unsigned t) {
    for (int row = static_cast<int>(t); row < g.height && !stop.load(std::memory_order_relaxed);
         row += static_cast<int>(threads)) {
      for (int col = 0; col < g.width; ++col)
        g.flags[static_cast<std::size_t>(row) * g.width + col] = cls.classify(col, row);
      if (t == 0 && cancel && cancel()) stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(rows, t);
  try {
    rows(0);
  } catch (...) {  // a cancel that throws: the other threads stop and are joined before it goes on
    stop = true;
    for (auto& th : pool) th.join();
    throw;
  }
  for (auto& th : pool) th.join();
  if (stop) throw Cancelled();
  report.cells = cells;
  for (std::size_t i = 0; i < cells; ++i) {
    const unsigned char f = g.flags[i];
    report.hazard_cells += f != 0;
    report.nodata_cells += !valid[i];
    report.unfit_cells += valid[i] && (f & HazardGrid::kNoData) != 0;
    report.steep_cells += (f & HazardGrid::kSteep) != 0;
    report.rough_cells += (f & HazardGrid::kRough) != 0;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return g;
}

std::vector<Polygon> hazard_polygons(const HazardGrid& g, const DemSource& src, const MapProjection& projection,
                                     DemReport& report) {
  const auto t0 = std::chrono::steady_clock::now();
  register_gdal();
  CplErrorCapture capture;
  const double tol = src.tolerance_m.value_or(report.pixel_m);
  report.tolerance_m = tol;
  std::vector<Polygon> out;
  if (report.hazard_cells == 0) return out;

  OGRSpatialReference dem_srs, map_srs;
  dem_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  map_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (dem_srs.importFromWkt(g.crs_wkt.c_str()) != OGRERR_NONE) dem_error(src, "has a CRS GDAL cannot read back");
  if (map_srs.importFromWkt(projection.crs_wkt().c_str()) != OGRERR_NONE)
    throw Error("GDAL cannot read the map frame's CRS: " + capture.message("?"));

  // The mask as an in-memory raster, polygonized into an in-memory layer.
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDriver* vmem = GetGDALDriverManager()->GetDriverByName("Memory");
  if (!mem || !vmem) throw Error("GDAL lacks its MEM or Memory driver");
  GDALDatasetUniquePtr mask(mem->Create("", g.width, g.height, 1, GDT_Byte, nullptr));
  mask->SetGeoTransform(const_cast<double*>(g.geotransform.data()));
  std::vector<unsigned char> bits(g.flags.size());
  for (std::size_t i = 0; i < bits.size(); ++i) bits[i] = g.flags[i] != 0;
  GDALRasterBand* mb = mask->GetRasterBand(1);
  if (mb->RasterIO(GF_Write, 0, 0, g.width, g.height, bits.data(), g.width, g.height, GDT_Byte, 0, 0, nullptr) != CE_None)
    throw Error("GDAL: cannot fill the hazard mask: " + capture.message("?"));
  GDALDatasetUniquePtr vds(vmem->Create("", 0, 0, 0, GDT_Unknown, nullptr));
  OGRLayer* layer = vds->CreateLayer("hazards", nullptr, wkbPolygon, nullptr);
  OGRFieldDefn field("hazard", OFTInteger);
  layer->CreateField(&field);
  if (GDALPolygonize(mb, mb, layer, 0, nullptr, nullptr, nullptr) != CE_None)
    throw Error("GDAL: polygonize failed: " + capture.message("?"));

  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&dem_srs, &map_srs));
  if (!ct) dem_error(src, "cannot be reprojected into the map frame: " + capture.message("no transformation"));
  OGRMultiPolygon cells;
  layer->ResetReading();
  for (auto& feature : *layer) {
    OGRGeometry* geom = feature->GetGeometryRef();
    if (!geom) continue;
    std::unique_ptr<OGRGeometry> copy(geom->clone());
    if (copy->transform(ct.get()) != OGRERR_NONE)
      dem_error(src, "has cells that cannot be reprojected into the map frame (too far from its centre?)");
    if (auto* poly = dynamic_cast<OGRPolygon*>(copy.get())) cells.addGeometry(poly);
  }
  // Grow by 2/3 and simplify by 1/3 of the tolerance: the result contains the cells (with a
  // margin of about 1/3) and lies within the tolerance of them.
  const double tol_km = tol / units::kMetresPerKm;  // the map frame is in km
  std::unique_ptr<OGRGeometry> grown(cells.Buffer(2.0 * tol_km / 3.0, 8));
  if (!grown) throw Error("GDAL/GEOS: cannot grow the hazard polygons: " + capture.message("?"));
  std::unique_ptr<OGRGeometry> simple(grown->SimplifyPreserveTopology(tol_km / 3.0));
  if (!simple) throw Error("GDAL/GEOS: cannot simplify the hazard polygons: " + capture.message("?"));
  auto take = [&](const OGRPolygon& p) {
    const OGRLinearRing* ring = p.getExteriorRing();
    if (!ring || ring->getNumPoints() < 4) return;
    report.holes_filled += static_cast<std::size_t>(p.getNumInteriorRings());
    Polygon q;
    const int n = ring->getNumPoints() - 1;  // the closing point repeats the first
    for (int i = 0; i < n; ++i)
      q.vertices.push_back({ring->getX(i), ring->getY(i)});
    report.vertices += q.vertices.size();
    out.push_back(std::move(q));
  };
  if (const auto* p = dynamic_cast<const OGRPolygon*>(simple.get())) {
    take(*p);
  } else if (const auto* mp = dynamic_cast<const OGRMultiPolygon*>(simple.get())) {
    for (const OGRPolygon* part : *mp) take(*part);
  } else if (!simple->IsEmpty()) {
    throw Error("GDAL/GEOS: the hazard polygons came back as " + std::string(simple->getGeometryName()));
  }
  report.polygons = out.size();
  report.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<Polygon> dem_hazards(const DemSource& source, const MapProjection& projection, DemReport& report,
                                 const TerrainCancel& cancel) {
  const HazardGrid g = hazard_grid(source, report, cancel);
  return hazard_polygons(g, source, projection, report);
}

}  // namespace lunarsite::terrain
