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

void Ellipse::validate() const {
  if (!std::isfinite(axis) || !std::isfinite(offset) || !std::isfinite(along) || !std::isfinite(across))
    throw InvalidParameter("contour.ellipse", "must be finite");
  if (!(along > 0 && across > 0)) throw InvalidParameter("contour.ellipse", "semi-axes must be > 0 km");
  if (!(std::abs(offset) < along))
    throw InvalidParameter("contour.ellipse", "the contour's centre must lie inside it (|offset| < along)");
}

double Ellipse::radius_at(double bearing_rad) const {
  // The ray r (cos t, sin t) from the point, in the ellipse's axes with its centre at (offset, 0):
  // ((r cos t - offset) / along)^2 + (r sin t / across)^2 = 1, i.e. A r^2 + B r + C = 0 with C < 0
  // (the point is inside), so exactly one root is positive. Written to avoid cancellation.
  const double t = bearing_rad - axis, ct = std::cos(t), st = std::sin(t);
  const double ia = 1 / (along * along), ib = 1 / (across * across);
  const double A = ct * ct * ia + st * st * ib, B = -2 * offset * ct * ia, C = offset * offset * ia - 1;
  const double q = std::sqrt(B * B - 4 * A * C);
  return B <= 0 ? (q - B) / (2 * A) : -2 * C / (q + B);
}

double Ellipse::slope_at(double bearing_rad) const {
  // Implicitly from A(t) r^2 + B(t) r + C = 0: dr/dt = -(A' r^2 + B' r) / (2 A r + B), where
  // 2 A r + B = q > 0 at the positive root.
  const double t = bearing_rad - axis, ct = std::cos(t), st = std::sin(t);
  const double ia = 1 / (along * along), ib = 1 / (across * across);
  const double A = ct * ct * ia + st * st * ib, B = -2 * offset * ct * ia;
  const double dA = 2 * st * ct * (ib - ia), dB = 2 * offset * st * ia;
  const double r = radius_at(bearing_rad);
  return -(dA * r * r + dB * r) / (2 * A * r + B);
}

namespace {
// Second derivatives of the periodic cubic spline through (bearings[i], values[i]): for knot i
// with gaps a = h_{i-1}, b = h_i (cyclic),
//   a M_{i-1} + 2 (a + b) M_i + b M_{i+1} = 6 ((v_{i+1} - v_i) / b - (v_i - v_{i-1}) / a).
std::vector<double> periodic_spline(const std::vector<double>& bearings, const std::vector<double>& values) {
  const std::size_t n = values.size();
  auto gap = [&](std::size_t i) {  // bearing i to i + 1, cyclically
    return i + 1 < n ? bearings[i + 1] - bearings[i] : bearings[0] + units::kTwoPi - bearings[n - 1];
  };
  // Dense and strictly diagonally dominant (2 (a + b) > a + b): Gaussian elimination needs no
  // pivoting. n is the number of solved bearings, tens.
  std::vector<std::vector<double>> A(n, std::vector<double>(n + 1, 0.0));  // augmented
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t prev = (i + n - 1) % n, next = (i + 1) % n;
    const double a = gap(prev), b = gap(i);
    A[i][prev] += a, A[i][i] += 2 * (a + b), A[i][next] += b;
    A[i][n] = 6 * ((values[next] - values[i]) / b - (values[i] - values[prev]) / a);
  }
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = k + 1; i < n; ++i) {
      const double f = A[i][k] / A[k][k];
      if (f != 0.0)
        for (std::size_t j = k; j <= n; ++j) A[i][j] -= f * A[k][j];
    }
  std::vector<double> M(n);
  for (std::size_t k = n; k-- > 0;) {
    double v = A[k][n];
    for (std::size_t j = k + 1; j < n; ++j) v -= A[k][j] * M[j];
    M[k] = v / A[k][k];
  }
  return M;
}

void check_samples(Vec2 center, const std::vector<double>& bearings, const std::vector<double>& radii) {
  if (!finite(center)) throw InvalidParameter("contour.center", "must be finite");
  const std::size_t n = radii.size();
  if (n < 3 || bearings.size() != n)
    throw InvalidParameter("contour.bearings", "needs at least 3 samples, one bearing per radius");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(radii[i]) || radii[i] <= 0.0)
      throw InvalidParameter("contour.radii", "every sample must be finite and > 0 km");
    if (!(bearings[i] >= 0.0 && bearings[i] < units::kTwoPi) || (i > 0 && !(bearings[i] > bearings[i - 1])))
      throw InvalidParameter("contour.bearings", "must increase strictly within [0, 2 pi)");
  }
}
}  // namespace

Contour Contour::spline(Vec2 center, std::vector<double> bearings, std::vector<double> radii) {
  check_samples(center, bearings, radii);
  Contour c;
  c.center_ = center, c.knots_ = radii, c.radii_ = std::move(radii), c.bearings_ = std::move(bearings);
  c.second_ = periodic_spline(c.bearings_, c.knots_);
  if (!(c.min_radius() > 0.0)) throw InvalidParameter("contour.radii", "the spline through them reaches r <= 0");
  return c;
}

Contour Contour::spline(Vec2 center, std::vector<double> bearings, std::vector<double> radii, const Ellipse& base) {
  check_samples(center, bearings, radii);
  base.validate();
  Contour c;
  c.center_ = center, c.has_base_ = true, c.base_ = base;
  c.knots_.resize(radii.size());
  for (std::size_t i = 0; i < radii.size(); ++i) c.knots_[i] = radii[i] - base.radius_at(bearings[i]);
  c.radii_ = std::move(radii), c.bearings_ = std::move(bearings);
  c.second_ = periodic_spline(c.bearings_, c.knots_);
  if (!(c.min_radius() > 0.0)) throw InvalidParameter("contour.radii", "the spline through them reaches r <= 0");
  return c;
}

Contour Contour::hermite(Vec2 center, std::vector<double> bearings, std::vector<double> radii,
                         const std::vector<double>& slopes, const Ellipse& base) {
  return hermite_about(center, std::move(bearings), std::move(radii), slopes, base, false);
}

Contour Contour::hermite_ratio(Vec2 center, std::vector<double> bearings, std::vector<double> radii,
                               const std::vector<double>& slopes, const Ellipse& base) {
  return hermite_about(center, std::move(bearings), std::move(radii), slopes, base, true);
}

Contour Contour::hermite_about(Vec2 center, std::vector<double> bearings, std::vector<double> radii,
                               const std::vector<double>& slopes, const Ellipse& base, bool factor) {
  check_samples(center, bearings, radii);
  base.validate();
  if (slopes.size() != radii.size() || !std::all_of(slopes.begin(), slopes.end(), [](double s) { return std::isfinite(s); }))
    throw InvalidParameter("contour.slopes", "needs one finite slope per sample");
  Contour c;
  c.center_ = center, c.has_base_ = true, c.base_factor_ = factor, c.base_ = base;
  c.knots_.resize(radii.size()), c.slopes_.resize(radii.size());
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const double b = base.radius_at(bearings[i]), db = base.slope_at(bearings[i]);
    // about the base: r - b and its slope; as a factor: r / b and (r' b - r b') / b^2
    c.knots_[i] = factor ? radii[i] / b : radii[i] - b;
    c.slopes_[i] = factor ? (slopes[i] * b - radii[i] * db) / (b * b) : slopes[i] - db;
  }
  c.radii_ = std::move(radii), c.bearings_ = std::move(bearings);
  if (!(c.min_radius() > 0.0)) throw InvalidParameter("contour.radii", "the curve through them reaches r <= 0");
  return c;
}

Contour Contour::with_center(Vec2 center) const {
  if (!finite(center)) throw InvalidParameter("contour.center", "must be finite");
  Contour c = *this;
  c.center_ = center;
  return c;
}

double Contour::radius_at(double bearing_rad) const {
  if (radii_.size() == 1) return radii_[0];
  if (!bearings_.empty()) {
    const std::size_t n = radii_.size();
    double phi = bearing_rad - units::kTwoPi * std::floor(bearing_rad / units::kTwoPi);
    // Interval [b_i, b_{i+1}) holding phi, cyclically (before b_0: the wrap-around interval).
    std::size_t i = static_cast<std::size_t>(std::upper_bound(bearings_.begin(), bearings_.end(), phi) - bearings_.begin());
    i = i == 0 ? n - 1 : i - 1;
    const std::size_t j = (i + 1) % n;
    const double h = j > i ? bearings_[j] - bearings_[i] : bearings_[0] + units::kTwoPi - bearings_[i];
    double t = phi - bearings_[i];
    if (t < 0) t += units::kTwoPi;
    const double A = (h - t) / h, B = t / h;
    const double v =
        slopes_.empty()
            ? A * knots_[i] + B * knots_[j] + ((A * A * A - A) * second_[i] + (B * B * B - B) * second_[j]) * h * h / 6
            : A * A * (1 + 2 * B) * knots_[i] + B * B * (1 + 2 * A) * knots_[j] +
                  h * A * B * (A * slopes_[i] - B * slopes_[j]);  // the cubic Hermite basis
    return !has_base_ ? v : base_factor_ ? v * base_.radius_at(phi) : v + base_.radius_at(phi);
  }
  const double n = static_cast<double>(radii_.size());
  double u = bearing_rad / units::kTwoPi;
  u -= std::floor(u);
  const double s = u * n;
  const auto i = std::min(static_cast<std::size_t>(s), radii_.size() - 1);
  const double w = s - static_cast<double>(i);
  return (1.0 - w) * radii_[i] + w * radii_[(i + 1) % radii_.size()];
}

Vec2 Contour::point_at(double bearing_rad) const { return center_ + radius_at(bearing_rad) * unit(bearing_rad); }

namespace {
template <class Pick>
double extreme(const Contour& c, const std::vector<double>& radii, const std::vector<double>& bearings, Pick pick) {
  double v = radii[0];
  for (double r : radii) v = pick(v, r);
  for (std::size_t i = 0; i < bearings.size(); ++i) {
    const double a = bearings[i], b = i + 1 < bearings.size() ? bearings[i + 1] : bearings[0] + units::kTwoPi;
    for (int k = 1; k < 32; ++k) v = pick(v, c.radius_at(a + (b - a) * k / 32.0));
  }
  return v;
}
}  // namespace

double Contour::min_radius() const {
  return extreme(*this, radii_, bearings_, [](double a, double b) { return std::min(a, b); });
}
double Contour::max_radius() const {
  return extreme(*this, radii_, bearings_, [](double a, double b) { return std::max(a, b); });
}

bool Contour::valid() const {
  return finite(center_) && !radii_.empty() &&
         std::all_of(radii_.begin(), radii_.end(), [](double r) { return std::isfinite(r) && r > 0.0; });
}

}  // namespace lunarsite
