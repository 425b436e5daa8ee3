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

Lander3dModel::Lander3dModel(const VehicleParams& p)
    : p_(p), signed_(p.attitude_fuel == AttitudeFuel::kSigned), c_(p.isp * p.g0) {}

namespace {
// The thrust direction b(alpha, beta) and its first and second derivatives, per component
// (vx', vy', vh).
struct Axis {
  double u[3], ua[3], ub[3], uaa[3], uab[3], ubb[3];
  Axis(double a, double b) {
    const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
    const double U[3] = {sa * cb, sb, ca * cb};
    const double Ua[3] = {ca * cb, 0, -sa * cb};
    const double Ub[3] = {-sa * sb, cb, -ca * sb};
    const double Uaa[3] = {-sa * cb, 0, -ca * cb};
    const double Uab[3] = {-ca * sb, 0, sa * sb};
    const double Ubb[3] = {-sa * cb, -sb, -ca * cb};
    for (int i = 0; i < 3; ++i)
      u[i] = U[i], ua[i] = Ua[i], ub[i] = Ub[i], uaa[i] = Uaa[i], uab[i] = Uab[i], ubb[i] = Ubb[i];
  }
};
}  // namespace

void Lander3dModel::f(const double* x, const double* u, double* out) const {
  const double m = x[kM], td = u[0];
  const double a = signed_ ? -(u[1] + u[2]) : u[1] + u[2] + u[3] + u[4];
  const Axis ax(x[kAlpha], x[kBeta]);
  out[kX] = x[kVx], out[kY] = x[kVy], out[kH] = x[kVh];
  out[kVx] = td * ax.u[0] / m;
  out[kVy] = td * ax.u[1] / m;
  out[kVh] = td * ax.u[2] / m - p_.g;
  out[kM] = -(td + a) / c_;
  out[kAlpha] = x[kQa], out[kBeta] = x[kQb];
  out[kQa] = alpha_thrust(u) * p_.arm / p_.izz;
  out[kQb] = beta_thrust(u) * p_.arm / p_.izz;
}

void Lander3dModel::jacobian(const double* x, const double* u, Eigen::Ref<Eigen::MatrixXd> J) const {
  J.setZero();
  const double m = x[kM], td = u[0];
  const Axis ax(x[kAlpha], x[kBeta]);
  const int U = 11;  // first control column
  J(kX, kVx) = J(kY, kVy) = J(kH, kVh) = 1;
  for (int i = 0; i < 3; ++i) {
    const int r = kVx + i;
    J(r, kM) = -td * ax.u[i] / (m * m);
    J(r, kAlpha) = td * ax.ua[i] / m;
    J(r, kBeta) = td * ax.ub[i] / m;
    J(r, U) = ax.u[i] / m;
  }
  J(kM, U) = -1 / c_;
  for (int j = 1; j < nu(); ++j) J(kM, U + j) = signed_ ? 1 / c_ : -1 / c_;
  J(kAlpha, kQa) = J(kBeta, kQb) = 1;
  const double k = p_.arm / p_.izz;
  if (signed_) {
    J(kQa, U + 1) = k, J(kQb, U + 2) = k;
  } else {
    J(kQa, U + 1) = k, J(kQa, U + 2) = -k, J(kQb, U + 3) = k, J(kQb, U + 4) = -k;
  }
}

// sum_i w_i T_D u_i(alpha, beta) / m over (m, alpha, beta, T_D); the other components are linear.
void Lander3dModel::hessian(const double* x, const double* u, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const {
  H.setZero();
  const double m = x[kM], td = u[0];
  const Axis ax(x[kAlpha], x[kBeta]);
  double W = 0, Wa = 0, Wb = 0, Waa = 0, Wab = 0, Wbb = 0;
  for (int i = 0; i < 3; ++i) {
    const double wi = w[kVx + i];
    W += wi * ax.u[i], Wa += wi * ax.ua[i], Wb += wi * ax.ub[i];
    Waa += wi * ax.uaa[i], Wab += wi * ax.uab[i], Wbb += wi * ax.ubb[i];
  }
  const int T = 11;
  auto set = [&](int i, int j, double v) { H(i, j) = H(j, i) = v; };
  set(kM, kM, 2 * td * W / (m * m * m));
  set(kAlpha, kM, -td * Wa / (m * m));
  set(kBeta, kM, -td * Wb / (m * m));
  set(T, kM, -W / (m * m));
  set(kAlpha, kAlpha, td * Waa / m);
  set(kBeta, kAlpha, td * Wab / m);
  set(kBeta, kBeta, td * Wbb / m);
  set(T, kAlpha, Wa / m);
  set(T, kBeta, Wb / m);
}

std::vector<std::pair<int, int>> Lander3dModel::jacobian_pattern() const {
  std::vector<std::pair<int, int>> p{{kX, kVx}, {kY, kVy}, {kH, kVh}, {kAlpha, kQa}, {kBeta, kQb}};
  for (int r : {kVx, kVy, kVh})
    for (int c : {static_cast<int>(kM), static_cast<int>(kAlpha), static_cast<int>(kBeta), 11}) p.emplace_back(r, c);
  for (int j = 0; j < nu(); ++j) p.emplace_back(kM, 11 + j);
  if (signed_) {
    p.insert(p.end(), {{kQa, 12}, {kQb, 13}});
  } else {
    p.insert(p.end(), {{kQa, 12}, {kQa, 13}, {kQb, 14}, {kQb, 15}});
  }
  return p;
}

std::vector<std::pair<int, int>> Lander3dModel::hessian_pattern() const {
  return {{kM, kM}, {kAlpha, kM}, {kBeta, kM}, {11, kM}, {kAlpha, kAlpha}, {kBeta, kAlpha}, {kBeta, kBeta}, {11, kAlpha}, {11, kBeta}};
}

}  // namespace lunarsite
