#include "lunarsite/collocation/hermite_simpson.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "lunarsite/errors.hpp"

namespace lunarsite {
namespace {
// Sinks for the single assembly code path: the pattern pass records positions, the value
// pass adds each contribution into its (deduplicated) slot.
struct PatternSink {
  std::vector<std::pair<int, int>> rc;
  void add(int r, int c, double) { rc.emplace_back(r, c); }
};
struct ValueSink {
  double* out;
  const std::vector<int>* slot;
  std::size_t cursor = 0;
  void add(int, int, double v) { out[(*slot)[cursor++]] += v; }
};
void dedupe(const std::vector<std::pair<int, int>>& rc, std::vector<int>& rows, std::vector<int>& cols,
            std::vector<int>& slot) {
  std::map<std::pair<int, int>, int> index;
  for (const auto& p : rc) index.emplace(p, 0);
  rows.clear(), cols.clear();
  int k = 0;
  for (auto& [p, i] : index) i = k++, rows.push_back(p.first), cols.push_back(p.second);
  slot.clear();
  for (const auto& p : rc) slot.push_back(index[p]);
}
}  // namespace

void OcpSpec::validate(const DynamicsModel& model) const {
  const Eigen::Index nx = model.nx(), nu = model.nu();
  auto sz = [](const Eigen::VectorXd& v, Eigen::Index n, const char* name) {
    if (v.size() != n) throw InvalidParameter(name, "has size " + std::to_string(v.size()) + ", expected " + std::to_string(n));
  };
  sz(x_lo, nx, "x_lo"), sz(x_hi, nx, "x_hi"), sz(u_lo, nu, "u_lo"), sz(u_hi, nu, "u_hi");
  sz(x0, nx, "x0"), sz(xf, nx, "xf"), sz(final_weight, nx, "final_weight");
  sz(x_scale, nx, "x_scale"), sz(u_scale, nu, "u_scale");
  for (Eigen::Index i = 0; i < nx; ++i) {
    if (!(x_lo[i] <= x_hi[i])) throw InvalidParameter("x_lo", "exceeds x_hi at state " + std::to_string(i));
    if (!(x_scale[i] > 0)) throw InvalidParameter("x_scale", "must be > 0");
  }
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (!(u_lo[i] <= u_hi[i])) throw InvalidParameter("u_lo", "exceeds u_hi at control " + std::to_string(i));
    if (!(u_scale[i] > 0)) throw InvalidParameter("u_scale", "must be > 0");
  }
  if (!(tf_lo > 0 && tf_lo <= tf_hi)) throw InvalidParameter("tf_lo", "need 0 < tf_lo <= tf_hi");
  if (!(t_scale > 0)) throw InvalidParameter("t_scale", "must be > 0");
}

HermiteSimpson::HermiteSimpson(const DynamicsModel& model, const OcpSpec& spec, std::vector<double> mesh)
    : model_(model), spec_(spec), mesh_(std::move(mesh)) {
  spec_.validate(model);
  if (mesh_.size() < 2 || mesh_.front() != 0.0 || mesh_.back() != 1.0)
    throw InvalidParameter("mesh", "must run from 0 to 1 with at least one interval");
  for (std::size_t k = 0; k + 1 < mesh_.size(); ++k)
    if (!(mesh_[k + 1] > mesh_[k])) throw InvalidParameter("mesh", "must be strictly increasing");
  nx_ = model.nx(), nu_ = model.nu();
  N_ = static_cast<int>(mesh_.size()) - 1;
  B_ = 2 * nx_ + nu_;
  n_ = N_ * B_ + nx_ + nu_ + 1;
  m_ = 2 * nx_ * N_;
  obj_scale_ = std::abs(spec_.tf_weight) * spec_.t_scale;
  for (int i = 0; i < nx_; ++i) obj_scale_ = std::max(obj_scale_, std::abs(spec_.final_weight[i]) * spec_.x_scale[i]);
  if (obj_scale_ == 0) obj_scale_ = 1;

  std::set<std::pair<int, int>> dx;
  std::set<int> cols;
  for (const auto& [i, j] : model.jacobian_pattern()) {
    cols.insert(j);
    if (j < nx_) jx_.emplace_back(i, j), dx.insert({i, j});
    else ju_.emplace_back(i, j - nx_);
  }
  for (int i = 0; i < nx_; ++i) dx.insert({i, i});
  dx_.assign(dx.begin(), dx.end());
  jcols_.assign(cols.begin(), cols.end());
  hp_ = model.hessian_pattern();

  // Default initial point: the middle of the bounds (fixed ends where given), tf mid-range.
  z0_.assign(static_cast<std::size_t>(n_), 0.0);
  {
    std::vector<double> zl(static_cast<std::size_t>(n_)), zu(static_cast<std::size_t>(n_));
    std::vector<double> gl(static_cast<std::size_t>(m_)), gu(static_cast<std::size_t>(m_));
    bounds(zl.data(), zu.data(), gl.data(), gu.data());
    for (int i = 0; i < n_; ++i) {
      const double lo = zl[static_cast<std::size_t>(i)], hi = zu[static_cast<std::size_t>(i)];
      z0_[static_cast<std::size_t>(i)] = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi)
                                          : std::isfinite(lo) ? lo : std::isfinite(hi) ? hi : 0.0;
    }
  }
  PatternSink pj;
  jacobian_impl(z0_.data(), pj);
  dedupe(pj.rc, jr_, jc_, jslot_);
  PatternSink ph;
  std::vector<double> lam(static_cast<std::size_t>(m_), 1.0);
  hessian_impl(z0_.data(), lam.data(), ph);
  dedupe(ph.rc, hr_, hc_, hslot_);
}

void HermiteSimpson::bounds(double* zl, double* zu, double* gl, double* gu) const {
  const double inf = 2e19;  // Ipopt's default nlp_upper_bound_inf is 1e19
  auto clampinf = [&](double v) { return std::isfinite(v) ? v : (v > 0 ? inf : -inf); };
  for (int k = 0; k <= N_; ++k) {
    for (int i = 0; i < nx_; ++i) {
      double lo = spec_.x_lo[i], hi = spec_.x_hi[i];
      if (k == 0 && std::isfinite(spec_.x0[i])) lo = hi = spec_.x0[i];
      if (k == N_ && std::isfinite(spec_.xf[i])) lo = hi = spec_.xf[i];
      zl[ix(k) + i] = clampinf(lo / spec_.x_scale[i]);
      zu[ix(k) + i] = clampinf(hi / spec_.x_scale[i]);
      if (k < N_) {
        zl[im(k) + i] = clampinf(spec_.x_lo[i] / spec_.x_scale[i]);
        zu[im(k) + i] = clampinf(spec_.x_hi[i] / spec_.x_scale[i]);
      }
    }
    for (int j = 0; j < nu_; ++j) {
      zl[iu(k) + j] = clampinf(spec_.u_lo[j] / spec_.u_scale[j]);
      zu[iu(k) + j] = clampinf(spec_.u_hi[j] / spec_.u_scale[j]);
    }
  }
  zl[itf()] = spec_.tf_lo / spec_.t_scale;
  zu[itf()] = spec_.tf_hi / spec_.t_scale;
  for (int r = 0; r < m_; ++r) gl[r] = gu[r] = 0.0;
}

void HermiteSimpson::initial_point(double* z) const { std::copy(z0_.begin(), z0_.end(), z); }

double HermiteSimpson::objective(const double* z) const {
  double J = spec_.tf_weight * spec_.t_scale * z[itf()];
  for (int i = 0; i < nx_; ++i) J += spec_.final_weight[i] * spec_.x_scale[i] * z[ix(N_) + i];
  return J / obj_scale_;
}

void HermiteSimpson::objective_gradient(const double* z, double* g) const {
  (void)z;
  std::fill(g, g + n_, 0.0);
  g[itf()] = spec_.tf_weight * spec_.t_scale / obj_scale_;
  for (int i = 0; i < nx_; ++i) g[ix(N_) + i] = spec_.final_weight[i] * spec_.x_scale[i] / obj_scale_;
}

// Scaled dynamics at a scaled point: F = t_scale f(Sx xs, Su us) / Sx and its Jacobian
// J = t_scale diag(1/Sx) [df/dx df/du] diag(Sx, Su).
void HermiteSimpson::eval_point(const double* xs, const double* us, double* F, Eigen::MatrixXd* J) const {
  double x[32], u[32], f[32];
  for (int i = 0; i < nx_; ++i) x[i] = xs[i] * spec_.x_scale[i];
  for (int j = 0; j < nu_; ++j) u[j] = us[j] * spec_.u_scale[j];
  model_.f(x, u, f);
  for (int i = 0; i < nx_; ++i) F[i] = spec_.t_scale * f[i] / spec_.x_scale[i];
  if (J) {
    J->resize(nx_, nx_ + nu_);
    model_.jacobian(x, u, *J);
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j < nx_ + nu_; ++j) {
        const double d = j < nx_ ? spec_.x_scale[j] : spec_.u_scale[j - nx_];
        (*J)(i, j) *= spec_.t_scale * d / spec_.x_scale[i];
      }
  }
}

// H = t_scale diag(Sx,Su) (sum_i w_i / Sx_i * d2 f_i) diag(Sx,Su): the Hessian of w . F(xs, us).
void HermiteSimpson::hess_point(const double* xs, const double* us, const double* w, Eigen::MatrixXd& H) const {
  double x[32], u[32], ws[32];
  for (int i = 0; i < nx_; ++i) x[i] = xs[i] * spec_.x_scale[i], ws[i] = w[i] / spec_.x_scale[i];
  for (int j = 0; j < nu_; ++j) u[j] = us[j] * spec_.u_scale[j];
  H.resize(nx_ + nu_, nx_ + nu_);
  model_.hessian(x, u, ws, H);
  for (int a = 0; a < nx_ + nu_; ++a)
    for (int b = 0; b < nx_ + nu_; ++b) {
      const double da = a < nx_ ? spec_.x_scale[a] : spec_.u_scale[a - nx_];
      const double db = b < nx_ ? spec_.x_scale[b] : spec_.u_scale[b - nx_];
      H(a, b) *= spec_.t_scale * da * db;
    }
}

void HermiteSimpson::constraints(const double* z, double* g) const {
  const double tf = z[itf()];
  std::vector<double> Fk(static_cast<std::size_t>(nx_)), Fk1(static_cast<std::size_t>(nx_)),
      Fm(static_cast<std::size_t>(nx_)), um(static_cast<std::size_t>(nu_));
  eval_point(z + ix(0), z + iu(0), Fk.data(), nullptr);
  for (int k = 0; k < N_; ++k) {
    const double dk = mesh_[static_cast<std::size_t>(k) + 1] - mesh_[static_cast<std::size_t>(k)];
    eval_point(z + ix(k + 1), z + iu(k + 1), Fk1.data(), nullptr);
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[iu(k) + j] + z[iu(k + 1) + j]);
    eval_point(z + im(k), um.data(), Fm.data(), nullptr);
    double* S = g + 2 * nx_ * k;
    double* H = S + nx_;
    for (int i = 0; i < nx_; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      S[i] = z[ix(k + 1) + i] - z[ix(k) + i] - dk * tf / 6.0 * (Fk[ii] + 4 * Fm[ii] + Fk1[ii]);
      H[i] = z[im(k) + i] - 0.5 * (z[ix(k) + i] + z[ix(k + 1) + i]) - dk * tf / 8.0 * (Fk[ii] - Fk1[ii]);
    }
    std::swap(Fk, Fk1);
  }
}

template <class Sink>
void HermiteSimpson::jacobian_impl(const double* z, Sink& sink) const {
  const double tf = z[itf()];
  const auto nxs = static_cast<std::size_t>(nx_);
  std::vector<double> Fk(nxs), Fk1(nxs), Fm(nxs), um(static_cast<std::size_t>(nu_));
  Eigen::MatrixXd Jk, Jk1, Jm;
  eval_point(z + ix(0), z + iu(0), Fk.data(), &Jk);
  for (int k = 0; k < N_; ++k) {
    const double dk = mesh_[static_cast<std::size_t>(k) + 1] - mesh_[static_cast<std::size_t>(k)];
    const double cS = dk / 6.0, cH = dk / 8.0;
    eval_point(z + ix(k + 1), z + iu(k + 1), Fk1.data(), &Jk1);
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[iu(k) + j] + z[iu(k + 1) + j]);
    eval_point(z + im(k), um.data(), Fm.data(), &Jm);
    const int rS = 2 * nx_ * k, rH = rS + nx_;
    // Simpson rows
    for (const auto& [i, j] : dx_) sink.add(rS + i, ix(k) + j, -(i == j) - cS * tf * Jk(i, j));
    for (const auto& [i, j] : ju_) sink.add(rS + i, iu(k) + j, -cS * tf * (Jk(i, nx_ + j) + 2 * Jm(i, nx_ + j)));
    for (const auto& [i, j] : jx_) sink.add(rS + i, im(k) + j, -4 * cS * tf * Jm(i, j));
    for (const auto& [i, j] : dx_) sink.add(rS + i, ix(k + 1) + j, (i == j) - cS * tf * Jk1(i, j));
    for (const auto& [i, j] : ju_) sink.add(rS + i, iu(k + 1) + j, -cS * tf * (Jk1(i, nx_ + j) + 2 * Jm(i, nx_ + j)));
    for (int i = 0; i < nx_; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      sink.add(rS + i, itf(), -cS * (Fk[ii] + 4 * Fm[ii] + Fk1[ii]));
    }
    // Hermite rows
    for (const auto& [i, j] : dx_) sink.add(rH + i, ix(k) + j, -0.5 * (i == j) - cH * tf * Jk(i, j));
    for (const auto& [i, j] : ju_) sink.add(rH + i, iu(k) + j, -cH * tf * Jk(i, nx_ + j));
    for (int i = 0; i < nx_; ++i) sink.add(rH + i, im(k) + i, 1.0);
    for (const auto& [i, j] : dx_) sink.add(rH + i, ix(k + 1) + j, -0.5 * (i == j) + cH * tf * Jk1(i, j));
    for (const auto& [i, j] : ju_) sink.add(rH + i, iu(k + 1) + j, cH * tf * Jk1(i, nx_ + j));
    for (int i = 0; i < nx_; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      sink.add(rH + i, itf(), -cH * (Fk[ii] - Fk1[ii]));
    }
    std::swap(Fk, Fk1);
    std::swap(Jk, Jk1);
  }
}

void HermiteSimpson::jacobian_values(const double* z, double* values) const {
  std::fill(values, values + jr_.size(), 0.0);
  ValueSink s{values, &jslot_};
  jacobian_impl(z, s);
}

template <class Sink>
void HermiteSimpson::hessian_impl(const double* z, const double* lambda, Sink& sink) const {
  const double tf = z[itf()];
  const auto nxs = static_cast<std::size_t>(nx_);
  std::vector<double> mu(nxs), nu(nxs), F(nxs), um(static_cast<std::size_t>(nu_));
  Eigen::MatrixXd J, H;
  const int T = itf();
  for (int k = 0; k <= N_; ++k) {
    // Weight of F_k in the Lagrangian, without the factor tf.
    std::fill(mu.begin(), mu.end(), 0.0);
    if (k < N_) {
      const double dk = mesh_[static_cast<std::size_t>(k) + 1] - mesh_[static_cast<std::size_t>(k)];
      const double* lS = lambda + 2 * nx_ * k;
      const double* lH = lS + nx_;
      for (std::size_t i = 0; i < nxs; ++i) mu[i] += -dk / 6.0 * lS[i] - dk / 8.0 * lH[i];
    }
    if (k > 0) {
      const double dk = mesh_[static_cast<std::size_t>(k)] - mesh_[static_cast<std::size_t>(k) - 1];
      const double* lS = lambda + 2 * nx_ * (k - 1);
      const double* lH = lS + nx_;
      for (std::size_t i = 0; i < nxs; ++i) mu[i] += -dk / 6.0 * lS[i] + dk / 8.0 * lH[i];
    }
    eval_point(z + ix(k), z + iu(k), F.data(), &J);
    hess_point(z + ix(k), z + iu(k), mu.data(), H);
    for (const auto& [a, b] : hp_) sink.add(ix(k) + a, ix(k) + b, tf * H(a, b));
    for (int c : jcols_) {
      double v = 0;
      for (int i = 0; i < nx_; ++i) v += mu[static_cast<std::size_t>(i)] * J(i, c);
      sink.add(T, ix(k) + c, v);
    }
    if (k == N_) break;
    // Midpoint k: weight -4 h/6 lambda_S; its control is the mean of U_k and U_{k+1}.
    const double dk = mesh_[static_cast<std::size_t>(k) + 1] - mesh_[static_cast<std::size_t>(k)];
    const double* lS = lambda + 2 * nx_ * k;
    for (std::size_t i = 0; i < nxs; ++i) nu[i] = -4.0 * dk / 6.0 * lS[i];
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[iu(k) + j] + z[iu(k + 1) + j]);
    eval_point(z + im(k), um.data(), F.data(), &J);
    hess_point(z + im(k), um.data(), nu.data(), H);
    for (const auto& [a, b] : hp_) {
      const double v = tf * H(a, b);
      if (a < nx_) {  // state-state (b <= a < nx)
        sink.add(im(k) + a, im(k) + b, v);
      } else if (b < nx_) {  // control a, state b
        const int ca = a - nx_;
        sink.add(im(k) + b, iu(k) + ca, 0.5 * v);
        sink.add(iu(k + 1) + ca, im(k) + b, 0.5 * v);
      } else {  // control-control
        const int ca = a - nx_, cb = b - nx_;
        sink.add(iu(k) + ca, iu(k) + cb, 0.25 * v);
        sink.add(iu(k + 1) + ca, iu(k + 1) + cb, 0.25 * v);
        sink.add(iu(k + 1) + ca, iu(k) + cb, 0.25 * v);
        if (ca != cb) sink.add(iu(k + 1) + cb, iu(k) + ca, 0.25 * v);
      }
    }
    for (int c : jcols_) {
      double v = 0;
      for (int i = 0; i < nx_; ++i) v += nu[static_cast<std::size_t>(i)] * J(i, c);
      if (c < nx_) {
        sink.add(T, im(k) + c, v);
      } else {
        sink.add(T, iu(k) + c - nx_, 0.5 * v);
        sink.add(T, iu(k + 1) + c - nx_, 0.5 * v);
      }
    }
  }
}

void HermiteSimpson::hessian_values(const double* z, double sigma, const double* lambda, double* values) const {
  (void)sigma;  // the objective is linear
  std::fill(values, values + hr_.size(), 0.0);
  ValueSink s{values, &hslot_};
  hessian_impl(z, lambda, s);
}

void HermiteSimpson::set_solution(const double* z, const double* lambda) {
  z_sol_.assign(z, z + n_);
  lambda_sol_.assign(lambda, lambda + m_);
}

CollocatedTrajectory HermiteSimpson::trajectory(const std::vector<double>& z) const {
  const double tf = z[static_cast<std::size_t>(itf())] * spec_.t_scale;
  std::vector<double> t(static_cast<std::size_t>(N_) + 1);
  Eigen::MatrixXd X(nx_, N_ + 1), U(nu_, N_ + 1), Xm(nx_, N_);
  for (int k = 0; k <= N_; ++k) {
    t[static_cast<std::size_t>(k)] = mesh_[static_cast<std::size_t>(k)] * tf;
    for (int i = 0; i < nx_; ++i) X(i, k) = z[static_cast<std::size_t>(ix(k) + i)] * spec_.x_scale[i];
    for (int j = 0; j < nu_; ++j) U(j, k) = z[static_cast<std::size_t>(iu(k) + j)] * spec_.u_scale[j];
    if (k < N_)
      for (int i = 0; i < nx_; ++i) Xm(i, k) = z[static_cast<std::size_t>(im(k) + i)] * spec_.x_scale[i];
  }
  return CollocatedTrajectory(model_, std::move(t), std::move(X), std::move(U), std::move(Xm));
}

void HermiteSimpson::set_initial_guess(const CollocatedTrajectory& g) {
  const double tf = g.final_time();
  z0_.assign(static_cast<std::size_t>(n_), 0.0);
  for (int k = 0; k <= N_; ++k) {
    const double t = mesh_[static_cast<std::size_t>(k)] * tf;
    const Eigen::VectorXd x = g.state(t), u = g.control(t);
    for (int i = 0; i < nx_; ++i) z0_[static_cast<std::size_t>(ix(k) + i)] = x[i] / spec_.x_scale[i];
    for (int j = 0; j < nu_; ++j) z0_[static_cast<std::size_t>(iu(k) + j)] = u[j] / spec_.u_scale[j];
    if (k < N_) {
      const double tm = 0.5 * (mesh_[static_cast<std::size_t>(k)] + mesh_[static_cast<std::size_t>(k) + 1]) * tf;
      const Eigen::VectorXd xm = g.state(tm);
      for (int i = 0; i < nx_; ++i) z0_[static_cast<std::size_t>(im(k) + i)] = xm[i] / spec_.x_scale[i];
    }
  }
  z0_[static_cast<std::size_t>(itf())] = tf / spec_.t_scale;
}

}  // namespace lunarsite
