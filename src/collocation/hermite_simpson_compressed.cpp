// The compressed Hermite-Simpson form (collocation/hermite_simpson.hpp): the midpoint state is
// eliminated through the Hermite defect, and the Simpson defect, its exact Jacobian and the
// exact Hessian of its Lagrangian are formed per interval over the interval's local variables,
// by the chain rule of the midpoint (docs/transcription.md).
#include <algorithm>
#include <cmath>
#include <map>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "assembly_sinks.hpp"

namespace lunarsite {

// Interval k's local results over its nL local variables.
struct HermiteSimpson::Local {
  Eigen::VectorXd S;   // Simpson defect, nx
  Eigen::MatrixXd JS;  // d (S, Xm_bounded, c(Xm)) / d w, R_ x nL
  Eigen::MatrixXd HL;  // d2 (lambda . S) / d w2, nL x nL
};

std::vector<int> HermiteSimpson::local_variables(int k) const {
  std::vector<int> v;
  v.reserve(static_cast<std::size_t>(2 * (nx_ + nu_)) + hlin_[static_cast<std::size_t>(k)].size());
  for (int i = 0; i < nx_; ++i) v.push_back(ix(k) + i);
  for (int j = 0; j < nu_; ++j) v.push_back(ia(k) + j);
  for (int i = 0; i < nx_; ++i) v.push_back(ix(k + 1) + i);
  for (int j = 0; j < nu_; ++j) v.push_back(ib(k) + j);
  for (const Term& t : hlin_[static_cast<std::size_t>(k)]) v.push_back(t.var);
  return v;
}

Eigen::VectorXd HermiteSimpson::compressed_midpoint(const double* xa, const double* xb, double h, const double* Fa,
                                                    const double* Fb) const {
  Eigen::VectorXd xm(nx_);
  for (int i = 0; i < nx_; ++i) xm[i] = 0.5 * (xa[i] + xb[i]) + h / 8.0 * (Fa[i] - Fb[i]);
  return xm;
}

Eigen::VectorXd HermiteSimpson::compressed_midpoint(const double* z, int k) const {
  Eigen::VectorXd Fa(nx_), Fb(nx_);
  eval_point(z + ix(k), z + ia(k), Fa.data(), nullptr);
  eval_point(z + ix(k + 1), z + ib(k), Fb.data(), nullptr);
  return compressed_midpoint(z + ix(k), z + ix(k + 1), interval_length(z, k) / spec_.t_scale, Fa.data(), Fb.data());
}

// With w = (Xa, Ua, Xb, Ub, v) the local variables (scaled), h = sum_j c_j v_j, and
//   Xm = (Xa + Xb)/2 + h/8 (Fa - Fb),  Um = (Ua + Ub)/2,  D = d(Xm, Um)/dw,
//   S  = Xb - Xa - h/6 (Fa + 4 Fm + Fb),
//   dS/dw = E - h/6 (Ga + Gb + 4 Jm D) - 1/6 (Fa + 4 Fm + Fb) grad(h)^T,
// where Ga, Gb are the model Jacobians at the ends placed on their columns and E = d(Xb - Xa)/dw.
// With g = Jm^T lambda and nu = g_x, the Hessian of lambda . S is
//   Ha(mu_a) + Hb(mu_b) - 4h/6 D^T Hm(lambda) D + grad(h) r^T + r grad(h)^T,
//   mu_a = -h/6 lambda - h^2/12 nu,  mu_b = -h/6 lambda + h^2/12 nu,
//   r = -1/6 (Ga + Gb)^T lambda - 4/6 (h/8 (Ga - Gb)^T nu + D^T g),
// H*(mu) being the model Hessian of mu . F at that point (the terms h/8 (Fa - Fb) of Xm carry
// the second derivatives of the ends, and h the cross terms with the times). The midpoint-bound
// rows are entries of Xm: their Jacobian rows are those of D, and with their multipliers w
// (as an nx vector, zero for the unbounded states) they add h/8 w to mu_a, -h/8 w to mu_b and
// 1/8 (Ga - Gb)^T w to r. The midpoint path rows c(Xm) (OcpSpec::path) have the Jacobian
// Jc Dx (Dx: the state rows of D); with their multipliers eta their Hessian is
// Dx^T Hc(eta) Dx plus the second derivatives of Xm weighted by Jc^T eta, which therefore joins w.
void HermiteSimpson::compressed_local(const double* z, int k, const double* lambda, Local& out,
                                      std::mt19937_64* random) const {
  const auto& hk = hlin_[static_cast<std::size_t>(k)];
  const int nxu = nx_ + nu_, oXa = 0, oUa = nx_, oXb = nxu, oUb = nxu + nx_, oV = 2 * nxu;
  const int nL = oV + static_cast<int>(hk.size());
  std::uniform_real_distribution<double> draw_u(1.0, 2.0);
  auto draw = [&] { return draw_u(*random); };
  auto point = [&](const double* xs, const double* us, Eigen::VectorXd& F, Eigen::MatrixXd& J) {
    F.resize(nx_);
    if (random) {
      for (int i = 0; i < nx_; ++i) F[i] = draw();
      J = Eigen::MatrixXd::Zero(nx_, nxu);
      for (const auto& [i, j] : jx_) J(i, j) = draw();
      for (const auto& [i, j] : ju_) J(i, nx_ + j) = draw();
    } else {
      eval_point(xs, us, F.data(), &J);
    }
  };
  auto hessian = [&](const double* xs, const double* us, const Eigen::VectorXd& w, Eigen::MatrixXd& H) {
    if (random) {
      H = Eigen::MatrixXd::Zero(nxu, nxu);
      for (const auto& [p, q] : hp_) H(p, q) = H(q, p) = draw();
    } else {
      hess_point(xs, us, w.data(), H);
    }
  };

  double h = 0;
  Eigen::VectorXd grad_h = Eigen::VectorXd::Zero(nL);
  for (std::size_t j = 0; j < hk.size(); ++j) {
    const double c = random ? draw() : hk[j].coef;
    h += c * (random ? draw() : z[hk[j].var]);
    grad_h[oV + static_cast<int>(j)] = c;
  }
  const double* xa = z + ix(k);
  const double* ua = z + ia(k);
  const double* xb = z + ix(k + 1);
  const double* ub = z + ib(k);
  Eigen::VectorXd Fa, Fb, Fm;
  Eigen::MatrixXd Ja, Jb, Jm;
  point(xa, ua, Fa, Ja);
  point(xb, ub, Fb, Jb);
  const Eigen::VectorXd xm = compressed_midpoint(xa, xb, h, Fa.data(), Fb.data());
  Eigen::VectorXd um(nu_);
  for (int j = 0; j < nu_; ++j) um[j] = 0.5 * (ua[j] + ub[j]);
  point(xm.data(), um.data(), Fm, Jm);

  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nx_, nx_);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nxu, nL), Ga = Eigen::MatrixXd::Zero(nx_, nL), Gb = Ga;
  Ga.middleCols(oXa, nxu) = Ja;
  Gb.middleCols(oXb, nxu) = Jb;
  D.topRows(nx_) = (h / 8.0) * (Ga - Gb);
  D.block(0, oXa, nx_, nx_) += 0.5 * I;
  D.block(0, oXb, nx_, nx_) += 0.5 * I;
  D.topRows(nx_) += ((Fa - Fb) / 8.0) * grad_h.transpose();
  D.block(nx_, oUa, nu_, nu_).setIdentity();
  D.block(nx_, oUb, nu_, nu_).setIdentity();
  D.bottomRows(nu_) *= 0.5;

  const Eigen::VectorXd Fsum = Fa + 4 * Fm + Fb;
  out.S = Eigen::Map<const Eigen::VectorXd>(xb, nx_) - Eigen::Map<const Eigen::VectorXd>(xa, nx_) - (h / 6.0) * Fsum;
  out.JS = (-h / 6.0) * (Ga + Gb + 4 * Jm * D) - (Fsum / 6.0) * grad_h.transpose();
  out.JS.block(0, oXa, nx_, nx_) -= I;
  out.JS.block(0, oXb, nx_, nx_) += I;
  const auto nbm = static_cast<Eigen::Index>(mid_bounded_.size());
  out.JS.conservativeResize(nx_ + nbm + nc_, Eigen::NoChange);
  for (Eigen::Index j = 0; j < nbm; ++j) out.JS.row(nx_ + j) = D.row(mid_bounded_[static_cast<std::size_t>(j)]);
  Eigen::MatrixXd Jc;  // path Jacobian at the midpoint, nc x nx
  if (nc_ > 0) {
    if (random) {
      Jc = Eigen::MatrixXd::Zero(nc_, nx_);
      for (const auto& [i, j] : pjac_) Jc(i, j) = draw();
    } else {
      path_point(xm.data(), nullptr, &Jc);
    }
    out.JS.bottomRows(nc_) = Jc * D.topRows(nx_);
  }
  if (!lambda) return;

  Eigen::VectorXd lam(nx_), w = Eigen::VectorXd::Zero(nx_);
  for (int i = 0; i < nx_; ++i) lam[i] = random ? draw() : lambda[i];
  for (Eigen::Index j = 0; j < nbm; ++j) w[mid_bounded_[static_cast<std::size_t>(j)]] = random ? draw() : lambda[nx_ + j];
  Eigen::MatrixXd Hc;  // Hessian of eta . c at the midpoint, nx x nx
  if (nc_ > 0) {
    Eigen::VectorXd eta(nc_);
    for (int i = 0; i < nc_; ++i) eta[i] = random ? draw() : lambda[nx_ + nbm + i];
    w += Jc.transpose() * eta;
    if (random) {
      Hc = Eigen::MatrixXd::Zero(nx_, nx_);
      for (const auto& [p, q] : phess_) Hc(p, q) = Hc(q, p) = draw();
    } else {
      path_hessian(xm.data(), eta.data(), Hc);
    }
  }
  const Eigen::VectorXd g = Jm.transpose() * lam;
  const Eigen::VectorXd nu = g.head(nx_);
  const Eigen::VectorXd mu_a = (-h / 6.0) * lam - (h * h / 12.0) * nu + (h / 8.0) * w;
  const Eigen::VectorXd mu_b = (-h / 6.0) * lam + (h * h / 12.0) * nu - (h / 8.0) * w;
  Eigen::MatrixXd Ha, Hb, Hm;
  hessian(xa, ua, mu_a, Ha);
  hessian(xb, ub, mu_b, Hb);
  hessian(xm.data(), um.data(), lam, Hm);
  out.HL = (-4.0 * h / 6.0) * (D.transpose() * Hm * D);
  out.HL.block(oXa, oXa, nxu, nxu) += Ha;
  out.HL.block(oXb, oXb, nxu, nxu) += Hb;
  const Eigen::VectorXd r = (-1.0 / 6.0) * ((Ga + Gb).transpose() * lam) -
                            (4.0 / 6.0) * ((h / 8.0) * ((Ga - Gb).transpose() * nu) + D.transpose() * g) +
                            (1.0 / 8.0) * ((Ga - Gb).transpose() * w);
  out.HL += grad_h * r.transpose() + r * grad_h.transpose();
  if (nc_ > 0) out.HL += D.topRows(nx_).transpose() * Hc * D.topRows(nx_);
}

void HermiteSimpson::build_local_patterns() {
  // Local structure depends only on how many variables h_k has (tf and up to two breaks).
  std::mt19937_64 random(20261215);
  for (int k = 0; k < N_; ++k) {
    const int nv = static_cast<int>(hlin_[static_cast<std::size_t>(k)].size());
    if (local_patterns_.count(nv)) continue;
    Local l;
    std::vector<double> lam(static_cast<std::size_t>(R_), 1.0);
    compressed_local(z0_.data(), k, lam.data(), l, &random);
    LocalPattern& p = local_patterns_[nv];
    for (int c = 0; c < l.JS.cols(); ++c)
      for (int r = 0; r < R_; ++r)
        if (l.JS(r, c) != 0.0) p.jac.emplace_back(r, c);
    for (int a = 0; a < l.HL.rows(); ++a)
      for (int b = 0; b <= a; ++b)
        if (l.HL(a, b) != 0.0 || l.HL(b, a) != 0.0) p.hess.emplace_back(a, b);
  }
}

template <class Sink>
void HermiteSimpson::compressed_jacobian(const double* z, Sink& sink) const {
  Local l;
  for (int k = 0; k < N_; ++k) {
    const std::vector<int> vars = local_variables(k);
    compressed_local(z, k, nullptr, l, nullptr);
    const int r0 = row_simpson(k);
    for (const auto& [r, c] : local_patterns_.at(static_cast<int>(hlin_[static_cast<std::size_t>(k)].size())).jac)
      sink.add(r0 + r, vars[static_cast<std::size_t>(c)], l.JS(r, c));
  }
  node_path_jacobian(z, sink);
  int r = gap_row0_;
  for (int k : gap_rows_) {
    for (const Term& t : hlin_[static_cast<std::size_t>(k)]) sink.add(r, t.var, t.coef);
    ++r;
  }
}

template <class Sink>
void HermiteSimpson::compressed_hessian(const double* z, const double* lambda, Sink& sink) const {
  Local l;
  for (int k = 0; k < N_; ++k) {
    const std::vector<int> vars = local_variables(k);
    compressed_local(z, k, lambda + row_simpson(k), l, nullptr);
    for (const auto& [a, b] : local_patterns_.at(static_cast<int>(hlin_[static_cast<std::size_t>(k)].size())).hess) {
      const int va = vars[static_cast<std::size_t>(a)], vb = vars[static_cast<std::size_t>(b)];
      sink.add(std::max(va, vb), std::min(va, vb), l.HL(a, b));
    }
  }
  node_path_hessian(z, lambda, sink);
}

template void HermiteSimpson::compressed_jacobian(const double*, PatternSink&) const;
template void HermiteSimpson::compressed_jacobian(const double*, ValueSink&) const;
template void HermiteSimpson::compressed_hessian(const double*, const double*, PatternSink&) const;
template void HermiteSimpson::compressed_hessian(const double*, const double*, ValueSink&) const;

}  // namespace lunarsite
