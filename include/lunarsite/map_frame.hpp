#pragma once
/// @file map_frame.hpp
/// Lunar coordinates for the flat map (docs/terrain.md). A scenario may name a map frame, a
/// point on the Moon in planetocentric latitude and longitude; the map is then the azimuthal
/// equidistant projection centred there, on the IAU 2015 Moon sphere (R = 1737.4 km), in km,
/// x east and y north. The core only carries the frame and an abstract projection; the
/// projection itself is PROJ's, in the optional component lunarsite::terrain
/// (include/lunarsite/terrain.hpp), which scenario readers are handed through
/// ScenarioReadOptions.
#include <functional>
#include <memory>
#include <string>

#include "lunarsite/geometry/types.hpp"

namespace lunarsite {

/// The IAU 2015 Moon sphere's radius (PROJ's IAU_2015:30100), km.
inline constexpr double kMoonRadiusKm = 1737.4;

/// A point on the Moon: planetocentric latitude (-90..90) and east longitude, degrees.
struct GeoPoint {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

/// The map's centre on the Moon.
struct MapFrame {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

/// Map <-> Moon. Implementations are thread-safe.
class MapProjection {
 public:
  virtual ~MapProjection() = default;
  virtual const MapFrame& frame() const = 0;
  /// Map point (km) of a point on the Moon. Throws lunarsite::Error if it has none (the antipode).
  virtual Vec2 to_map(GeoPoint p) const = 0;
  /// Point on the Moon of a map point (km); longitude in (-180, 180].
  virtual GeoPoint to_geo(Vec2 p) const = 0;
  /// The map's projected CRS in km, as OGC WKT2 (the frame's aeqd on the Moon sphere).
  virtual std::string crs_wkt() const = 0;
  /// The PROJ string of the same projection, for people and cs2cs.
  virtual std::string proj_string() const = 0;
};

/// Builds a projection for a frame: lunarsite::terrain::make_map_projection, where built.
using ProjectionFactory = std::function<std::shared_ptr<const MapProjection>(const MapFrame&)>;

}  // namespace lunarsite
