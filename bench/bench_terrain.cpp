// bench_terrain: the terrain component's two heavy inputs against GDAL's own tools, run on the
// same files, on the same machine, in this process (docs/terrain.md):
//   - a 4096 x 4096 DEM to hazard polygons, against `gdaldem slope` on the same DEM;
//   - a region query over a 1.3-million-row Robbins-format catalog, against GDAL's CSV driver
//     counting the same rows (`ogrinfo -sql`), with the resident-memory growth of the read.
// The inputs are synthetic, made here (a seeded generator), in a temporary directory.
//
//   bench_terrain [--size N] [--rows N] [--keep DIR]
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "lunarsite/terrain.hpp"
#include "lunarsite/units.hpp"

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
long rss_kb() {
  std::ifstream s("/proc/self/status");
  std::string k;
  long v = 0;
  while (s >> k)
    if (k == "VmRSS:") return s >> v, v;
  return 0;
}
double timed_system(const std::string& cmd) {
  const double t0 = now();
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "bench_terrain: peer failed: %s\n", cmd.c_str());
  return now() - t0;
}
}  // namespace

int main(int argc, char** argv) {
  int size = 4096;
  long rows = 1296796;
  std::string keep;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--size") size = std::atoi(argv[i + 1]);
    else if (a == "--rows") rows = std::atol(argv[i + 1]);
    else if (a == "--keep") keep = argv[i + 1];
  }
  const std::string dir = keep.empty() ? (std::filesystem::temp_directory_path() / "lunarsite_bench_terrain").string() : keep;
  std::filesystem::create_directories(dir);
  const lunarsite::MapFrame frame{-88.5, 45.0};
  const auto proj = lunarsite::terrain::make_map_projection(frame);

  // ---- the DEM: 5 m cells, bowl craters of 10-400 m and metre-scale noise, in the frame's CRS.
  GDALAllRegister();
  const std::string dem = dir + "/dem.tif";
  {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(0, 1);
    const double px = 5.0;
    std::vector<float> z(static_cast<std::size_t>(size) * size);
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) z[static_cast<std::size_t>(r) * size + c] = static_cast<float>(0.3 * U(rng) + 0.01 * c);
    for (int k = 0; k < size / 8; ++k) {
      const double cx = U(rng) * size, cy = U(rng) * size, rad = (2 + 40 * std::pow(U(rng), 3)) ;
      for (int r = std::max(0, int(cy - 1.6 * rad)); r < std::min(size, int(cy + 1.6 * rad) + 1); ++r)
        for (int c = std::max(0, int(cx - 1.6 * rad)); c < std::min(size, int(cx + 1.6 * rad) + 1); ++c) {
          const double q = std::hypot(c - cx, r - cy) / rad;
          float& e = z[static_cast<std::size_t>(r) * size + c];
          if (q < 1) e += static_cast<float>(-0.4 * rad * px * (1 - q * q) * 0.5);
          else if (q < 1.6) e += static_cast<float>(0.04 * rad * px * std::exp(-8 * (q - 1)));
        }
    }
    GDALDatasetUniquePtr ds(GetGDALDriverManager()->GetDriverByName("GTiff")->Create(dem.c_str(), size, size, 1,
                                                                                    GDT_Float32, nullptr));
    double gt[6] = {-size * px / 2, px, 0, size * px / 2, 0, -px};
    ds->SetGeoTransform(gt);
    OGRSpatialReference s;
    s.SetFromUserInput("+proj=aeqd +lat_0=-88.5 +lon_0=45 +R=1737400 +units=m +no_defs +type=crs");
    ds->SetSpatialRef(&s);
    if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, size, size, z.data(), size, size, GDT_Float32, 0, 0, nullptr) != CE_None)
      return 1;
  }
  lunarsite::DemSource src;
  src.file = dem, src.max_slope_deg = 15, src.max_roughness_m = 1.0, src.baseline_m = 15;
  src.at = {"bench", 1, 1, "terrain.dem"};
  lunarsite::terrain::DemReport rep;
  const double t0 = now();
  const auto g = lunarsite::terrain::hazard_grid(src, rep);
  const double t_grid = now() - t0;
  const auto polys = lunarsite::terrain::hazard_polygons(g, src, *proj, rep);
  const double t_dem = now() - t0;
  const double t_peer = timed_system("gdaldem slope -q " + dem + " " + dir + "/slope.tif");
  std::printf("dem %dx%d: %zu hazard cells -> %zu polygons, %zu vertices: classify %.2f s, total %.2f s; "
              "gdaldem slope %.2f s; ratio lunarsite/gdaldem %.2f (target: total under 10 s)\n",
              size, size, rep.hazard_cells, polys.size(), rep.vertices, t_grid, t_dem, t_peer, t_dem / t_peer);

  // ---- the catalog: Robbins's 1,296,796 rows (column count and width like the real file).
  const std::string cat = dir + "/robbins.csv";
  {
    std::FILE* f = std::fopen(cat.c_str(), "w");
    std::fprintf(f, "CRATER_ID,LAT_CIRC_IMG,LON_CIRC_IMG,LAT_ELLI_IMG,LON_ELLI_IMG,DIAM_CIRC_IMG,DIAM_CIRC_SD_IMG,"
                    "DIAM_ELLI_MAJOR_IMG,DIAM_ELLI_MINOR_IMG,DIAM_ELLI_ECCEN_IMG,DIAM_ELLI_ELLIP_IMG,DIAM_ELLI_ANGLE_IMG,"
                    "LAT_ELLI_SD_IMG,LON_ELLI_SD_IMG,DIAM_ELLI_MAJOR_SD_IMG,DIAM_ELLI_MINOR_SD_IMG,DIAM_ELLI_ANGLE_SD_IMG,"
                    "DIAM_ELLI_ECCEN_SD_IMG,DIAM_ELLI_ELLIP_SD_IMG,ARC_IMG,PTS_RIM_IMG\n");
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(0, 1);
    for (long i = 0; i < rows; ++i) {
      const double lat = std::asin(2 * U(rng) - 1) / lunarsite::units::kDeg, lon = 360 * U(rng);
      const double d = 1.0 / std::pow(U(rng) + 1e-9, 0.5);
      std::fprintf(f, "%02d-1-%06ld,%.5f,%.5f,%.5f,%.5f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.2f,%.4f,%.4f,%.3f,%.3f,%.2f,%.4f,%.4f,%.4f,%d\n",
                   int(i % 90), i, lat, lon, lat, lon, d, 0.1 * d, d * 1.1, d * 0.9, 0.3, 1.1, 45.0, 0.001, 0.001, 0.1,
                   0.1, 3.0, 0.01, 0.01, 0.9, 40);
    }
    std::fclose(f);
  }
  lunarsite::CraterCatalogSource cs;
  cs.file = cat, cs.format = lunarsite::CraterCatalogSource::Format::kRobbins, cs.min_diameter_km = 1.0, cs.within_km = 100;
  cs.at = {"bench", 1, 1, "terrain.craters[0]"};
  lunarsite::terrain::CatalogReport cr;
  const long rss0 = rss_kb();
  const double c0 = now();
  const auto circles = lunarsite::terrain::read_crater_catalog(cs, *proj, cr);
  const double t_cat = now() - c0;
  const long rss1 = rss_kb();
  const double t_ogr = timed_system("ogrinfo -q -ro " + cat + " -sql \"SELECT COUNT(*) FROM robbins WHERE CAST(DIAM_CIRC_IMG AS float) >= 1\" > /dev/null");
  std::printf("catalog %ld rows (%.0f MB): %zu kept: %.2f s, resident memory +%ld kB; GDAL's CSV driver counting them "
              "%.2f s; ratio lunarsite/ogrinfo %.2f (target: a few seconds, memory bounded)\n",
              cr.rows, std::filesystem::file_size(cat) / 1e6, circles.size(), t_cat, rss1 - rss0, t_ogr, t_cat / t_ogr);
  if (keep.empty()) std::filesystem::remove_all(dir);
  return 0;
}
