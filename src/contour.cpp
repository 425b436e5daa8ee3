#include "lunarsite/contour.hpp"

#include <algorithm>
#include <cmath>

#include "lunarsite/errors.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite {
namespace {
bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }
}  // namespace

Contour Contour::circle(Vec2 center, double radius_km) {
  if (!finite(center)) throw InvalidParameter("contour.center", "must be finite");
  if (!std::isfinite(radius_km) || radius_km <= 0.0)
    throw InvalidParameter("contour.radius", "must be a finite number > 0 km");
  Contour c;
  c.center_ = center, c.radii_ = {radius_km};
  return c;
}

Contour Contour::polar(Vec2 center, std::vector<double> radii_km) {
  if (!finite(center)) throw InvalidParameter("contour.center", "must be finite");
  if (radii_km.size() < 3) throw InvalidParameter("contour.radii", "needs at least 3 samples");
  for (double r : radii_km)
    if (!std::isfinite(r) || r <= 0.0) throw InvalidParameter("contour.radii", "every sample must be finite and > 0 km");
  Contour c;
  c.center_ = center, c.radii_ = std::move(radii_km);
  return c;
}

double Contour::radius_at(double bearing_rad) const {
  if (radii_.size() == 1) return radii_[0];
  const double n = static_cast<double>(radii_.size());
  double u = bearing_rad / units::kTwoPi;
  u -= std::floor(u);
  const double s = u * n;
  const auto i = std::min(static_cast<std::size_t>(s), radii_.size() - 1);
  const double w = s - static_cast<double>(i);
  return (1.0 - w) * radii_[i] + w * radii_[(i + 1) % radii_.size()];
}

Vec2 Contour::point_at(double bearing_rad) const { return center_ + radius_at(bearing_rad) * unit(bearing_rad); }

double Contour::min_radius() const { return *std::min_element(radii_.begin(), radii_.end()); }
double Contour::max_radius() const { return *std::max_element(radii_.begin(), radii_.end()); }

bool Contour::valid() const {
  return finite(center_) && !radii_.empty() &&
         std::all_of(radii_.begin(), radii_.end(), [](double r) { return std::isfinite(r) && r > 0.0; });
}

}  // namespace lunarsite
