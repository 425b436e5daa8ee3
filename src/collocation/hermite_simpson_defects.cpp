// The Hermite-Simpson defects, their exact Jacobian and Hessian (one assembly code path for
// the sparsity patterns and the values), for collocation/hermite_simpson.hpp.
#include <algorithm>
#include <utility>
#include <cmath>
#include <map>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "assembly_sinks.hpp"

namespace lunarsite {

void HermiteSimpson::build_patterns() {
  PatternSink pj;
  if (separated()) jacobian_impl(z0_.data(), pj);
  else compressed_jacobian(z0_.data(), pj);
  dedupe(pj.rc, jr_, jc_, jslot_);
  PatternSink ph;
  std::vector<double> lam(static_cast<std::size_t>(m_), 1.0);
  if (separated()) hessian_impl(z0_.data(), lam.data(), ph);
  else compressed_hessian(z0_.data(), lam.data(), ph);
  smoothing_hessian(1.0, ph);
  dedupe(ph.rc, hr_, hc_, hslot_);
}

void HermiteSimpson::eval_point(const double* xs, const double* us, double* F, Eigen::MatrixXd* J) const {
  double x[32], u[32], f[32];
  for (int i = 0; i < nx_; ++i) x[i] = xs[i] * spec_.x_scale[i];
  for (int j = 0; j < nu_; ++j) u[j] = us[j] * spec_.u_scale[j];
  model_.f(x, u, f);
  for (int i = 0; i < nx_; ++i) F[i] = spec_.t_scale * f[i] / spec_.x_scale[i];
  if (J) {
    J->resize(nx_, nx_ + nu_);
    model_.jacobian(x, u, *J);
    J->array() *= jscale_.array();
  }
}

// H = t_scale diag(Sx,Su) (sum_i w_i / Sx_i * d2 f_i) diag(Sx,Su): the Hessian of w . F(xs, us).
void HermiteSimpson::hess_point(const double* xs, const double* us, const double* w, Eigen::MatrixXd& H) const {
  double x[32], u[32], ws[32];
  for (int i = 0; i < nx_; ++i) x[i] = xs[i] * spec_.x_scale[i], ws[i] = w[i] / spec_.x_scale[i];
  for (int j = 0; j < nu_; ++j) u[j] = us[j] * spec_.u_scale[j];
  H.resize(nx_ + nu_, nx_ + nu_);
  model_.hessian(x, u, ws, H);
  H.array() *= hscale_.array();
}

void HermiteSimpson::constraints(const double* z, double* g) const {
  const auto nxs = static_cast<std::size_t>(nx_);
  std::vector<double> Fa(nxs), Fb(nxs), Fm(nxs), um(static_cast<std::size_t>(nu_));
  Eigen::VectorXd xm(nx_);
  for (int k = 0; k < N_; ++k) {
    const double h = interval_length(z, k) / spec_.t_scale;
    // Node k with the control the interval before ended on (no break there): evaluated already.
    if (k > 0 && ia(k) == ib(k - 1)) std::swap(Fa, Fb);
    else eval_point(z + ix(k), z + ia(k), Fa.data(), nullptr);
    eval_point(z + ix(k + 1), z + ib(k), Fb.data(), nullptr);
    if (separated()) xm = Eigen::Map<const Eigen::VectorXd>(z + im(k), nx_);
    else xm = compressed_midpoint(z + ix(k), z + ix(k + 1), h, Fa.data(), Fb.data());
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[ia(k) + j] + z[ib(k) + j]);
    eval_point(xm.data(), um.data(), Fm.data(), nullptr);
    double* S = g + row_simpson(k);
    for (int i = 0; i < nx_; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      S[i] = z[ix(k + 1) + i] - z[ix(k) + i] - h / 6.0 * (Fa[ii] + 4 * Fm[ii] + Fb[ii]);
    }
    if (separated()) {
      double* H = g + row_hermite(k);
      for (int i = 0; i < nx_; ++i) {
        const auto ii = static_cast<std::size_t>(i);
        H[i] = xm[i] - 0.5 * (z[ix(k) + i] + z[ix(k + 1) + i]) - h / 8.0 * (Fa[ii] - Fb[ii]);
      }
    } else {
      double* P = g + row_midpoint_bounds(k);
      for (std::size_t j = 0; j < mid_bounded_.size(); ++j) P[j] = xm[mid_bounded_[j]];
    }
    if (nc_ > 0) path_point(xm.data(), g + row_path_mid(k), nullptr);
  }
  for (int k = 0; k <= N_ && nc_ > 0; ++k)
    if (row_path_node(k) >= 0) path_point(z + ix(k), g + row_path_node(k), nullptr);
  int r = gap_row0_;
  for (int k : gap_rows_) g[r++] = interval_length(z, k) / spec_.t_scale;
}

// Path constraints at a scaled state: c(Sx xs) and J = dc/dx diag(Sx).
void HermiteSimpson::path_point(const double* xs, double* c, Eigen::MatrixXd* J) const {
  double x[32];
  for (int i = 0; i < nx_; ++i) x[i] = xs[i] * spec_.x_scale[i];
  if (c) spec_.path->eval(x, c);
  if (J) {
    J->resize(nc_, nx_);
    spec_.path->jacobian(x, *J);
    *J = *J * spec_.x_scale.asDiagonal();
  }
}

// H = diag(Sx) (sum_i w_i d2 c_i) diag(Sx).
void HermiteSimpson::path_hessian(const double* xs, const double* w, Eigen::MatrixXd& H) const {
  double x[32];
  for (int i = 0; i < nx_; ++i) x[i] = xs[i] * spec_.x_scale[i];
  H.resize(nx_, nx_);
  spec_.path->hessian(x, w, H);
  H = spec_.x_scale.asDiagonal() * H * spec_.x_scale.asDiagonal();
}

template <class Sink>
void HermiteSimpson::jacobian_impl(const double* z, Sink& sink) const {
  const auto nxs = static_cast<std::size_t>(nx_);
  std::vector<double> Fa(nxs), Fb(nxs), Fm(nxs), um(static_cast<std::size_t>(nu_));
  Eigen::MatrixXd Ja, Jb, Jm;
  for (int k = 0; k < N_; ++k) {
    const auto& hk = hlin_[static_cast<std::size_t>(k)];
    const double h = interval_length(z, k) / spec_.t_scale;  // scaled length
    const double cS = 1.0 / 6.0, cH = 1.0 / 8.0;
    const int a = ia(k), b = ib(k);
    if (k > 0 && a == ib(k - 1)) std::swap(Fa, Fb), std::swap(Ja, Jb);  // node k: as the interval before ended
    else eval_point(z + ix(k), z + a, Fa.data(), &Ja);
    eval_point(z + ix(k + 1), z + b, Fb.data(), &Jb);
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[a + j] + z[b + j]);
    eval_point(z + im(k), um.data(), Fm.data(), &Jm);
    const int rS = 2 * nx_ * k, rH = rS + nx_;
    // Simpson rows
    for (const auto& [i, j] : dx_) sink.add(rS + i, ix(k) + j, -(i == j) - cS * h * Ja(i, j));
    for (const auto& [i, j] : ju_) sink.add(rS + i, a + j, -cS * h * (Ja(i, nx_ + j) + 2 * Jm(i, nx_ + j)));
    for (const auto& [i, j] : jx_) sink.add(rS + i, im(k) + j, -4 * cS * h * Jm(i, j));
    for (const auto& [i, j] : dx_) sink.add(rS + i, ix(k + 1) + j, (i == j) - cS * h * Jb(i, j));
    for (const auto& [i, j] : ju_) sink.add(rS + i, b + j, -cS * h * (Jb(i, nx_ + j) + 2 * Jm(i, nx_ + j)));
    for (int i = 0; i < nx_; ++i)
      for (const Term& t : hk) {
        const auto ii = static_cast<std::size_t>(i);
        sink.add(rS + i, t.var, -cS * t.coef * (Fa[ii] + 4 * Fm[ii] + Fb[ii]));
      }
    // Hermite rows
    for (const auto& [i, j] : dx_) sink.add(rH + i, ix(k) + j, -0.5 * (i == j) - cH * h * Ja(i, j));
    for (const auto& [i, j] : ju_) sink.add(rH + i, a + j, -cH * h * Ja(i, nx_ + j));
    for (int i = 0; i < nx_; ++i) sink.add(rH + i, im(k) + i, 1.0);
    for (const auto& [i, j] : dx_) sink.add(rH + i, ix(k + 1) + j, -0.5 * (i == j) + cH * h * Jb(i, j));
    for (const auto& [i, j] : ju_) sink.add(rH + i, b + j, cH * h * Jb(i, nx_ + j));
    for (int i = 0; i < nx_; ++i)
      for (const Term& t : hk) {
        const auto ii = static_cast<std::size_t>(i);
        sink.add(rH + i, t.var, -cH * t.coef * (Fa[ii] - Fb[ii]));
      }
  }
  for (int k = 0; k < N_ && nc_ > 0; ++k) path_jacobian_at(z, row_path_mid(k), im(k), sink);
  node_path_jacobian(z, sink);
  int r = gap_row0_;
  for (int k : gap_rows_) {
    for (const Term& t : hlin_[static_cast<std::size_t>(k)]) sink.add(r, t.var, t.coef);
    ++r;
  }
}

template <class Sink>
void HermiteSimpson::path_jacobian_at(const double* z, int row, int xi, Sink& sink) const {
  Eigen::MatrixXd Jc;
  path_point(z + xi, nullptr, &Jc);
  for (const auto& [i, j] : pjac_) sink.add(row + i, xi + j, Jc(i, j));
}

template <class Sink>
void HermiteSimpson::node_path_jacobian(const double* z, Sink& sink) const {
  for (int k = 0; k <= N_ && nc_ > 0; ++k)
    if (row_path_node(k) >= 0) path_jacobian_at(z, row_path_node(k), ix(k), sink);
}

template <class Sink>
void HermiteSimpson::path_hessian_at(const double* z, const double* lambda, int row, int xi, Sink& sink) const {
  Eigen::MatrixXd Hc;
  path_hessian(z + xi, lambda + row, Hc);
  for (const auto& [p, q] : phess_) sink.add(std::max(xi + p, xi + q), std::min(xi + p, xi + q), Hc(p, q));
}

template <class Sink>
void HermiteSimpson::node_path_hessian(const double* z, const double* lambda, Sink& sink) const {
  for (int k = 0; k <= N_ && nc_ > 0; ++k)
    if (row_path_node(k) >= 0) path_hessian_at(z, lambda, row_path_node(k), ix(k), sink);
}
template void HermiteSimpson::node_path_jacobian(const double*, PatternSink&) const;
template void HermiteSimpson::node_path_jacobian(const double*, ValueSink&) const;
template void HermiteSimpson::node_path_hessian(const double*, const double*, PatternSink&) const;
template void HermiteSimpson::node_path_hessian(const double*, const double*, ValueSink&) const;

void HermiteSimpson::jacobian_values(const double* z, double* values) const {
  std::fill(values, values + jr_.size(), 0.0);
  ValueSink s{values, &jslot_};
  if (separated()) jacobian_impl(z, s);
  else compressed_jacobian(z, s);
}

// Per interval k, with multipliers lS (Simpson) and lH (Hermite) and the scaled length
// h = sum_j c_j v_j (linear in tf and the break times), the Lagrangian holds
// h (muA . Fa + muM . Fm + muB . Fb) plus linear terms, with muA = -(lS/6 + lH/8),
// muB = -(lS/6 - lH/8), muM = -4 lS/6. So the (x, u) blocks get h times the weighted model
// Hessians and the (v_j, (x, u)) entries c_j times the weighted model Jacobians.
template <class Sink>
void HermiteSimpson::hessian_impl(const double* z, const double* lambda, Sink& sink) const {
  const auto nxs = static_cast<std::size_t>(nx_);
  std::vector<double> mu(nxs), F(nxs), um(static_cast<std::size_t>(nu_));
  Eigen::MatrixXd J, Ja, Jb, H;  // Ja, Jb: the model Jacobian at the interval's start and end
  auto lower = [&](int r, int c, double v) { sink.add(std::max(r, c), std::min(r, c), v); };
  for (int k = 0; k < N_; ++k) {
    const auto& hk = hlin_[static_cast<std::size_t>(k)];
    const double h = interval_length(z, k) / spec_.t_scale;  // scaled length
    const int a = ia(k), b = ib(k);
    const double* lS = lambda + 2 * nx_ * k;
    const double* lH = lS + nx_;
    // An interval end: state block xi, control block ci, its model Jacobian Jp, weights mu (times h).
    auto end_point = [&](int xi, int ci, const Eigen::MatrixXd& Jp) {
      hess_point(z + xi, z + ci, mu.data(), H);
      auto g = [&](int l) { return l < nx_ ? xi + l : ci + l - nx_; };
      for (const auto& [p, q] : hp_) lower(g(p), g(q), h * H(p, q));
      for (int c : jcols_) {
        double v = 0;
        for (int i = 0; i < nx_; ++i) v += mu[static_cast<std::size_t>(i)] * Jp(i, c);
        for (const Term& t : hk) lower(t.var, g(c), t.coef * v);
      }
    };
    if (k > 0 && a == ib(k - 1)) std::swap(Ja, Jb);  // node k: as the interval before ended
    else eval_point(z + ix(k), z + a, F.data(), &Ja);
    eval_point(z + ix(k + 1), z + b, F.data(), &Jb);
    for (std::size_t i = 0; i < nxs; ++i) mu[i] = -lS[i] / 6.0 - lH[i] / 8.0;
    end_point(ix(k), a, Ja);
    for (std::size_t i = 0; i < nxs; ++i) mu[i] = -lS[i] / 6.0 + lH[i] / 8.0;
    end_point(ix(k + 1), b, Jb);
    // Midpoint: weight -4/6 lS; its control is the mean of the interval's end controls.
    for (std::size_t i = 0; i < nxs; ++i) mu[i] = -4.0 * lS[i] / 6.0;
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[a + j] + z[b + j]);
    eval_point(z + im(k), um.data(), F.data(), &J);
    hess_point(z + im(k), um.data(), mu.data(), H);
    for (const auto& [p, q] : hp_) {
      const double v = h * H(p, q);
      if (p < nx_) {  // state-state (q <= p < nx)
        lower(im(k) + p, im(k) + q, v);
      } else if (q < nx_) {  // control p, state q
        const int cp = p - nx_;
        lower(im(k) + q, a + cp, 0.5 * v);
        lower(b + cp, im(k) + q, 0.5 * v);
      } else {  // control-control
        const int cp = p - nx_, cq = q - nx_;
        lower(a + cp, a + cq, 0.25 * v);
        lower(b + cp, b + cq, 0.25 * v);
        lower(b + cp, a + cq, 0.25 * v);
        if (cp != cq) lower(b + cq, a + cp, 0.25 * v);
      }
    }
    for (int c : jcols_) {
      double v = 0;
      for (int i = 0; i < nx_; ++i) v += mu[static_cast<std::size_t>(i)] * J(i, c);
      for (const Term& t : hk) {
        if (c < nx_) {
          lower(t.var, im(k) + c, t.coef * v);
        } else {
          lower(t.var, a + c - nx_, 0.5 * t.coef * v);
          lower(t.var, b + c - nx_, 0.5 * t.coef * v);
        }
      }
    }
  }
  for (int k = 0; k < N_ && nc_ > 0; ++k) path_hessian_at(z, lambda, row_path_mid(k), im(k), sink);
  node_path_hessian(z, lambda, sink);
}

// sigma times the smoothing term's Hessian: 2 w per control at both ends of each interval,
// -2 w between them. Nothing without smoothing (the objective is then linear).
template <class Sink>
void HermiteSimpson::smoothing_hessian(double sigma, Sink& sink) const {
  if (!(smoothing_ > 0)) return;
  const double w = 2 * smoothing_ * sigma;
  for (int k = 0; k < N_; ++k)
    for (int j = 0; j < nu_; ++j) {
      const int a = ia(k) + j, b = ib(k) + j;
      sink.add(a, a, w);
      sink.add(b, b, w);
      sink.add(std::max(a, b), std::min(a, b), -w);
    }
}

void HermiteSimpson::hessian_values(const double* z, double sigma, const double* lambda, double* values) const {
  std::fill(values, values + hr_.size(), 0.0);
  ValueSink s{values, &hslot_};
  if (separated()) hessian_impl(z, lambda, s);
  else compressed_hessian(z, lambda, s);
  smoothing_hessian(sigma, s);
}

}  // namespace lunarsite
