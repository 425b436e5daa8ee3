#include "lunarsite/dynamics.hpp"

#include <cmath>

namespace lunarsite {

LanderModel::LanderModel(const VehicleParams& p)
    : p_(p), signed_(p.attitude_fuel == AttitudeFuel::kSigned), c_(p.isp * p.g0) {}

void LanderModel::f(const double* x, const double* u, double* out) const {
  const double m = x[kM], th = x[kTheta], td = u[0];
  const double a = signed_ ? u[1] : u[1] + u[2];
  out[kX] = x[kVx];
  out[kH] = x[kVh];
  out[kVx] = td * std::cos(th) / m;
  out[kVh] = td * std::sin(th) / m - p_.g;
  out[kM] = -(td + a) / c_;
  out[kTheta] = x[kQ];
  out[kQ] = attitude_thrust(u) * p_.arm / p_.izz;
}

void LanderModel::jacobian(const double* x, const double* u, Eigen::Ref<Eigen::MatrixXd> J) const {
  J.setZero();
  const double m = x[kM], th = x[kTheta], td = u[0], c = std::cos(th), s = std::sin(th);
  const int U = 7;  // first control column
  J(kX, kVx) = 1;
  J(kH, kVh) = 1;
  J(kVx, kM) = -td * c / (m * m);
  J(kVx, kTheta) = -td * s / m;
  J(kVx, U) = c / m;
  J(kVh, kM) = -td * s / (m * m);
  J(kVh, kTheta) = td * c / m;
  J(kVh, U) = s / m;
  J(kM, U) = -1 / c_;
  J(kM, U + 1) = -1 / c_;
  if (!signed_) J(kM, U + 2) = -1 / c_;
  J(kTheta, kQ) = 1;
  J(kQ, U + 1) = p_.arm / p_.izz;
  if (!signed_) J(kQ, U + 2) = -p_.arm / p_.izz;
}

void LanderModel::hessian(const double* x, const double* u, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const {
  H.setZero();
  const double m = x[kM], th = x[kTheta], td = u[0], c = std::cos(th), s = std::sin(th);
  const double wx = w[kVx], wh = w[kVh];
  const int T = 7;  // T_D column
  // f_Vx = td c / m and f_Vh = td s / m.
  const double tt = -td * (wx * c + wh * s) / m;                 // d2/dth2
  const double tm = td * (wx * s - wh * c) / (m * m);            // d2/dth dm
  const double mm = 2 * td * (wx * c + wh * s) / (m * m * m);    // d2/dm2
  const double Tt = (-wx * s + wh * c) / m;                      // d2/dTD dth
  const double Tm = -(wx * c + wh * s) / (m * m);                // d2/dTD dm
  H(kTheta, kTheta) = tt;
  H(kTheta, kM) = H(kM, kTheta) = tm;
  H(kM, kM) = mm;
  H(T, kTheta) = H(kTheta, T) = Tt;
  H(T, kM) = H(kM, T) = Tm;
}

std::vector<std::pair<int, int>> LanderModel::jacobian_pattern() const {
  std::vector<std::pair<int, int>> p{{kX, kVx},  {kH, kVh},     {kVx, kM}, {kVx, kTheta}, {kVx, 7},
                                     {kVh, kM},  {kVh, kTheta}, {kVh, 7},  {kM, 7},       {kM, 8},
                                     {kTheta, kQ}, {kQ, 8}};
  if (!signed_) p.push_back({kM, 9}), p.push_back({kQ, 9});
  return p;
}

std::vector<std::pair<int, int>> LanderModel::hessian_pattern() const {
  return {{kM, kM}, {kTheta, kM}, {kTheta, kTheta}, {7, kM}, {7, kTheta}};
}

}  // namespace lunarsite
