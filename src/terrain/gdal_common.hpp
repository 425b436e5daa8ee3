#pragma once
// What the terrain component's GDAL users share: one-time driver registration, GDAL's error
// messages captured instead of printed (the library never prints), and CRS identification.
#include <cpl_error.h>
#include <ogr_spatialref.h>

#include <string>

namespace lunarsite::terrain {

/// Registers GDAL's drivers once per process.
void register_gdal();

/// While alive, GDAL's errors and warnings on this thread are kept here, not printed.
class CplErrorCapture {
 public:
  CplErrorCapture();
  ~CplErrorCapture();
  CplErrorCapture(const CplErrorCapture&) = delete;
  CplErrorCapture& operator=(const CplErrorCapture&) = delete;
  /// The last error GDAL reported, or `fallback` when it reported none.
  std::string message(const std::string& fallback) const;

 private:
  static void CPL_STDCALL handler(CPLErr, CPLErrorNum, const char* msg);
  std::string last_;
};

/// "AUTHORITY:CODE" of the best match in PROJ's database with a confidence of 50% or more (a
/// GeoTIFF's round trip of an IAU CRS comes back at 50%: same parameters, other axis names),
/// or "". `confidence` gets its percentage (0 without a match).
std::string identify_crs(const OGRSpatialReference& srs, int& confidence);

}  // namespace lunarsite::terrain
