// The map frame's projection through PROJ: one projected CRS (the IAU 2015 Moon sphere with an
// azimuthal equidistant conversion centred on the frame), and the operation from the Moon's
// geographic CRS to it. The WKT written to files and the numbers used by the planner come from
// the same PROJ objects.
#include <proj.h>
#include <proj_experimental.h>  // the CRS builders (stable since PROJ 6)

#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>

#include "lunarsite/errors.hpp"
#include "lunarsite/terrain.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite::terrain {
namespace {

struct ContextDeleter {
  void operator()(PJ_CONTEXT* c) const { proj_context_destroy(c); }
};
struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
using Context = std::unique_ptr<PJ_CONTEXT, ContextDeleter>;
using Pj = std::unique_ptr<PJ, PjDeleter>;

[[noreturn]] void proj_failure(PJ_CONTEXT* ctx, const std::string& what) {
  const int err = proj_context_errno(ctx);
  throw Error("PROJ: " + what + (err ? std::string(": ") + proj_context_errno_string(ctx, err) : std::string()));
}

class ProjMapProjection final : public MapProjection {
 public:
  explicit ProjMapProjection(const MapFrame& f) : frame_(f), ctx_(proj_context_create()) {
    PJ_CONTEXT* c = ctx_.get();
    if (!c) throw Error("PROJ: cannot create a context");
    Pj geog(proj_create_from_database(c, "IAU_2015", "30100", PJ_CATEGORY_CRS, 0, nullptr));
    if (!geog) proj_failure(c, "the IAU_2015:30100 Moon CRS is not in PROJ's database");
    // PROJ 9.1 writes +proj=aeqd as EPSG method 9832, "Modified Azimuthal Equidistant", whose
    // formulas on a sphere are the exact azimuthal equidistant projection (EPSG's 1125, which
    // PROJ 9.1 cannot yet run); tests/test_terrain.cpp checks the numbers against cs2cs.
    Pj conv(proj_create_conversion_azimuthal_equidistant(c, f.lat_deg, f.lon_deg, 0.0, 0.0, "degree",
                                                         units::kDeg, "kilometre", units::kMetresPerKm));
    if (!conv) proj_failure(c, "cannot make the azimuthal equidistant conversion");
    Pj cs(proj_create_cartesian_2D_cs(c, PJ_CART2D_EASTING_NORTHING, "kilometre", units::kMetresPerKm));
    std::ostringstream name;
    name.precision(10);
    name << "lunarsite map frame: Moon aeqd at " << f.lat_deg << " N, " << f.lon_deg << " E";
    crs_.reset(proj_create_projected_crs(c, name.str().c_str(), geog.get(), conv.get(), cs.get()));
    if (!crs_) proj_failure(c, "cannot make the map frame's CRS");
    Pj op(proj_create_crs_to_crs_from_pj(c, geog.get(), crs_.get(), nullptr, nullptr));
    if (!op) proj_failure(c, "no operation from the Moon's geographic CRS to the map frame");
    op_.reset(proj_normalize_for_visualization(c, op.get()));  // longitude, latitude order
    if (!op_) proj_failure(c, "cannot normalise the map frame's operation");
    const char* wkt = proj_as_wkt(c, crs_.get(), PJ_WKT2_2019, nullptr);
    if (!wkt) proj_failure(c, "cannot write the map frame's CRS as WKT");
    wkt_ = wkt;
    std::ostringstream ps;
    ps.precision(17);
    ps << "+proj=aeqd +lat_0=" << f.lat_deg << " +lon_0=" << f.lon_deg << " +x_0=0 +y_0=0 +R=1737400 +units=km +no_defs";
    proj_string_ = ps.str();
  }

  const MapFrame& frame() const override { return frame_; }

  Vec2 to_map(GeoPoint p) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    proj_errno_reset(op_.get());
    const PJ_COORD r = proj_trans(op_.get(), PJ_FWD, proj_coord(p.lon_deg, p.lat_deg, 0, 0));
    if (!std::isfinite(r.xy.x) || !std::isfinite(r.xy.y) || r.xy.x == HUGE_VAL)
      throw Error("the point (" + std::to_string(p.lat_deg) + ", " + std::to_string(p.lon_deg) +
                  ") has no place on the map (the frame's antipode)");
    return {r.xy.x, r.xy.y};
  }

  GeoPoint to_geo(Vec2 p) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    const PJ_COORD r = proj_trans(op_.get(), PJ_INV,
                                  proj_coord(p.x, p.y, 0, 0));
    if (!std::isfinite(r.lp.lam) || !std::isfinite(r.lp.phi) || r.lp.lam == HUGE_VAL)
      throw Error("the map point (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                  ") km is beyond the Moon (farther than half its circumference from the frame centre)");
    double lon = r.lp.lam;
    while (lon > 180.0) lon -= 360.0;
    while (lon <= -180.0) lon += 360.0;
    return {r.lp.phi, lon};
  }

  std::string crs_wkt() const override { return wkt_; }
  std::string proj_string() const override { return proj_string_; }

 private:
  MapFrame frame_;
  Context ctx_;
  Pj crs_, op_;
  std::string wkt_, proj_string_;
  mutable std::mutex mutex_;  // a PJ object is not thread-safe
};
}  // namespace

std::shared_ptr<const MapProjection> make_map_projection(const MapFrame& frame) {
  if (!(std::abs(frame.lat_deg) <= 90.0) || !std::isfinite(frame.lon_deg))
    throw InvalidParameter("frame.lat", "must be between -90 and 90 degrees");
  return std::make_shared<ProjMapProjection>(frame);
}

ScenarioReadOptions read_options() {
  ScenarioReadOptions o;
  o.projection = [](const MapFrame& f) { return make_map_projection(f); };
  return o;
}

}  // namespace lunarsite::terrain
