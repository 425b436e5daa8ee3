// The plan as a GeoPackage (docs/terrain.md). The features are the GeoJSON report's (one place
// makes the map's geometry); GDAL reads them back and writes them as layers of a GeoPackage in
// /vsimem, whose bytes are returned.
#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lunarsite/report.hpp"
#include "lunarsite/terrain.hpp"
#include "terrain/gdal_common.hpp"

namespace lunarsite::terrain {
namespace {

// A /vsimem file removed when it goes out of scope.
struct MemFile {
  std::string name;
  explicit MemFile(const std::string& stem) {
    static std::atomic<unsigned long> counter{0};
    name = "/vsimem/lunarsite_" + std::to_string(reinterpret_cast<std::uintptr_t>(this)) + "_" +
           std::to_string(counter++) + "_" + stem;
  }
  ~MemFile() { VSIUnlink(name.c_str()); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
};

const char* layer_of(const std::string& kind) {
  if (kind == "crater" || kind == "rock") return "obstacles";
  if (kind == "clearance") return "clearance";
  if (kind == "reachable_contour") return "contour";
  if (kind == "candidate") return "candidates";
  if (kind == "path") return "path";
  if (kind == "reachable_footprint") return "footprint";
  if (kind == "divert_ground_track") return "divert";
  return "sites";  // lander, target, chosen_site, refined_site, footprint_center
}

}  // namespace

std::string to_geopackage(const Mission& m, const PlanResult& r, const std::vector<std::string>& origins) {
  if (!m.scenario.projection)
    throw InvalidParameter("scenario.frame", "a GeoPackage needs the scenario's map frame (lunar coordinates)");
  register_gdal();
  CplErrorCapture capture;
  const std::string geojson = to_geojson(m, r);
  MemFile in("plan.geojson"), out("plan.gpkg");
  VSILFILE* f = VSIFileFromMemBuffer(in.name.c_str(), reinterpret_cast<GByte*>(const_cast<char*>(geojson.data())),
                                     static_cast<vsi_l_offset>(geojson.size()), FALSE);
  if (!f) throw Error("GDAL: cannot stage the GeoJSON in memory");
  VSIFCloseL(f);
  GDALDatasetUniquePtr src(GDALDataset::Open(in.name.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  if (!src || src->GetLayerCount() != 1) throw Error("GDAL cannot read the plan's GeoJSON: " + capture.message("?"));
  OGRLayer* features = src->GetLayer(0);
  OGRSpatialReference srs;
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (srs.importFromWkt(m.scenario.projection->crs_wkt().c_str()) != OGRERR_NONE)
    throw Error("GDAL cannot read the map frame's CRS: " + capture.message("?"));

  GDALDriver* gpkg = GetGDALDriverManager()->GetDriverByName("GPKG");
  if (!gpkg) throw Error("GDAL lacks its GPKG driver");
  {
    GDALDatasetUniquePtr dst(gpkg->Create(out.name.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!dst) throw Error("GDAL cannot create the GeoPackage: " + capture.message("?"));
    struct Spec {
      const char* name;
      OGRwkbGeometryType type;
    };
    const Spec specs[] = {{"obstacles", wkbPolygon},  {"clearance", wkbMultiPolygon}, {"contour", wkbLineString},
                          {"candidates", wkbPoint},   {"path", wkbLineString},        {"sites", wkbPoint},
                          {"footprint", wkbPolygon},  {"divert", wkbLineString}};
    std::map<std::string, OGRLayer*> layers;
    const OGRFeatureDefn* in_defn = features->GetLayerDefn();
    for (const Spec& s : specs) {
      if (std::string(s.name) == "clearance" && !(r.clearance_km > 0)) continue;
      if (std::string(s.name) == "footprint" && !(r.footprint && r.contour)) continue;
      if (std::string(s.name) == "divert" && !(r.divert && r.divert->ground_track_km.size() > 1)) continue;
      OGRLayer* l = dst->CreateLayer(s.name, &srs, s.type, nullptr);
      if (!l) throw Error(std::string("GDAL cannot create the layer ") + s.name + ": " + capture.message("?"));
      for (int i = 0; i < in_defn->GetFieldCount(); ++i) {
        OGRFieldDefn fd(in_defn->GetFieldDefn(i));
        // GDAL types a GeoJSON property by the values it sees: a whole number (a radius of 11 km,
        // a speed of 80 m/s) would make the field an integer in this file and a real in the next.
        // Every number but an index and a boolean is a measure: real.
        if ((fd.GetType() == OFTInteger || fd.GetType() == OFTInteger64) && fd.GetSubType() != OFSTBoolean &&
            std::string(fd.GetNameRef()) != "index")
          fd.SetType(OFTReal);
        l->CreateField(&fd);
      }
      if (std::string(s.name) == "obstacles") {
        OGRFieldDefn origin("origin", OFTString);
        l->CreateField(&origin);
      }
      layers[s.name] = l;
    }
    dst->StartTransaction();
    features->ResetReading();
    for (auto& feat : *features) {
      const std::string kind = feat->GetFieldAsString("kind");
      const auto it = layers.find(layer_of(kind));
      if (it == layers.end()) continue;
      OGRFeature o(it->second->GetLayerDefn());
      o.SetFrom(feat.get(), TRUE);
      if (it->first == "obstacles") {
        const int index = feat->GetFieldAsInteger("index");
        const bool known = index >= 0 && static_cast<std::size_t>(index) < origins.size();
        o.SetField("origin", known && !origins[static_cast<std::size_t>(index)].empty()
                                 ? origins[static_cast<std::size_t>(index)].c_str()
                                 : "scenario");
      }
      if (it->second->CreateFeature(&o) != OGRERR_NONE)
        throw Error("GDAL cannot write a " + kind + " feature: " + capture.message("?"));
    }
    if (dst->CommitTransaction() != OGRERR_NONE) throw Error("GDAL cannot commit the GeoPackage: " + capture.message("?"));
  }  // closes the GeoPackage
  vsi_l_offset size = 0;
  GByte* bytes = VSIGetMemFileBuffer(out.name.c_str(), &size, FALSE);
  if (!bytes) throw Error("GDAL wrote no GeoPackage: " + capture.message("?"));
  return std::string(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(size));
}

}  // namespace lunarsite::terrain
