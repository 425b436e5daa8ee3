// lunarsite::geometry alone: a shortest path round a crater (CGAL through the component).
#include <cmath>
#include <iostream>

#include "lunarsite/decision.hpp"

int main() {
  const auto p = lunarsite::shortest_path({lunarsite::Circle{{0, 0}, 1}}, {-2, 0}, {2, 0});
  const double want = 2 * std::sqrt(3.0) + 3.14159265358979323846 / 3;  // two tangents and an arc
  std::cout << "geometry: path " << (p ? p->length : -1) << " km (want " << want << ")\n";
  return p && std::abs(p->length - want) < 1e-12 ? 0 : 1;
}
