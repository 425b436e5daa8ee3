// lunarsite::terrain from an install: the map frame's projection (PROJ through the component)
// keeps the distance from the frame centre: 1 degree of latitude is R pi / 180 km.
#include <cmath>
#include <iostream>

#include "lunarsite/terrain.hpp"

int main() {
  const auto p = lunarsite::terrain::make_map_projection({-88.5, 45.0});
  const lunarsite::Vec2 m = p->to_map({-87.5, 45.0});
  const double want = lunarsite::kMoonRadiusKm * 3.14159265358979323846 / 180;
  std::cout << "terrain: 1 degree north is " << m.y << " km (want " << want << ")\n";
  return std::abs(m.x) < 1e-9 && std::abs(m.y - want) < 1e-9 ? 0 : 1;
}
