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
  if (!(break_gap >= 1e-7 && break_gap * t_scale < tf_hi))
    throw InvalidParameter("break_gap", "need 1e-7 <= break_gap and break_gap * t_scale < tf_hi");
}

HermiteSimpson::HermiteSimpson(const DynamicsModel& model, const OcpSpec& spec, std::vector<double> mesh,
                               std::vector<double> breaks)
    : model_(model), spec_(spec), mesh_(std::move(mesh)), breaks_(std::move(breaks)) {
  spec_.validate(model);
  if (mesh_.size() < 2 || mesh_.front() != 0.0 || mesh_.back() != 1.0)
    throw InvalidParameter("mesh", "must run from 0 to 1 with at least one interval");
  for (std::size_t k = 0; k + 1 < mesh_.size(); ++k)
    if (!(mesh_[k + 1] > mesh_[k])) throw InvalidParameter("mesh", "must be strictly increasing");
  nx_ = model.nx(), nu_ = model.nu();
  N_ = static_cast<int>(mesh_.size()) - 1;
  const int nb = static_cast<int>(breaks_.size());
  B_ = 2 * nx_ + nu_;
  n_ = N_ * B_ + nx_ + nu_ + nb * nu_ + nb + 1;

  // Breaks must be mesh points; node k's time is s_k tf, or t_b at break b.
  std::vector<int> node_break(static_cast<std::size_t>(N_) + 1, -1);
  int last = 0;
  for (int b = 0; b < nb; ++b) {
    const auto it = std::find(mesh_.begin() + 1, mesh_.end() - 1, breaks_[static_cast<std::size_t>(b)]);
    if (it == mesh_.end() - 1) throw InvalidParameter("breaks", "each break must be a mesh point inside (0, 1)");
    const int node = static_cast<int>(it - mesh_.begin());
    if (node <= last) throw InvalidParameter("breaks", "must be increasing");
    node_break[static_cast<std::size_t>(node)] = b, last = node;
  }
  ib_.assign(static_cast<std::size_t>(N_), 0);
  hlin_.assign(static_cast<std::size_t>(N_), {});
  for (int k = 0; k < N_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const int ba = node_break[kk], bb = node_break[kk + 1];
    ib_[kk] = bb >= 0 ? ivb(bb) : iu(k + 1);
    auto& h = hlin_[kk];
    const double ctf = (bb >= 0 ? 0.0 : mesh_[kk + 1]) - (ba >= 0 ? 0.0 : mesh_[kk]);
    if (ctf != 0.0) h.push_back({itf(), ctf});
    if (bb >= 0) h.push_back({ibreak(bb), 1.0});
    if (ba >= 0) h.push_back({ibreak(ba), -1.0});
    if (ba >= 0 || bb >= 0) gap_rows_.push_back(k);
  }
  m_ = 2 * nx_ * N_ + static_cast<int>(gap_rows_.size());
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
    for (int b = 0; b < nb; ++b)
      z0_[static_cast<std::size_t>(ibreak(b))] = breaks_[static_cast<std::size_t>(b)] * z0_[static_cast<std::size_t>(itf())];
  }
  PatternSink pj;
  jacobian_impl(z0_.data(), pj);
  dedupe(pj.rc, jr_, jc_, jslot_);
  PatternSink ph;
  std::vector<double> lam(static_cast<std::size_t>(m_), 1.0);
  hessian_impl(z0_.data(), lam.data(), ph);
  dedupe(ph.rc, hr_, hc_, hslot_);
}

bool HermiteSimpson::stages(std::vector<int>& var_stage, std::vector<int>& con_stage) const {
  var_stage.assign(static_cast<std::size_t>(n_), -1);
  con_stage.assign(static_cast<std::size_t>(m_), -1);
  for (int k = 0; k < N_; ++k) {
    for (int i = ix(k); i < ix(k) + B_; ++i) var_stage[static_cast<std::size_t>(i)] = k;
    if (ib(k) != iu(k + 1))
      for (int j = 0; j < nu_; ++j) var_stage[static_cast<std::size_t>(ib(k) + j)] = k;
    // Each defect goes with the variable it defines through an identity, so that every leading
    // group of stages is a truncated problem of full row rank (docs/kkt-solver.md): the
    // Simpson defect defines X_{k+1} (stage k + 1), the Hermite defect Xm_k (stage k).
    for (int i = 0; i < nx_; ++i) {
      con_stage[static_cast<std::size_t>(2 * nx_ * k + i)] = k + 1;
      con_stage[static_cast<std::size_t>(2 * nx_ * k + nx_ + i)] = k;
    }
  }
  for (int i = ix(N_); i < ix(N_) + nx_ + nu_; ++i) var_stage[static_cast<std::size_t>(i)] = N_;
  return true;
}

double HermiteSimpson::interval_length(const double* z, int k) const {
  double h = 0;
  for (const Term& t : hlin_[static_cast<std::size_t>(k)]) h += t.coef * z[t.var];
  return h * spec_.t_scale;
}

void HermiteSimpson::bounds(double* zl, double* zu, double* gl, double* gu) const {
  const double inf = 2e19;  // Ipopt's default nlp_upper_bound_inf is 1e19
  auto clampinf = [&](double v) { return std::isfinite(v) ? v : (v > 0 ? inf : -inf); };
  auto control_bounds = [&](int at) {
    for (int j = 0; j < nu_; ++j) {
      zl[at + j] = clampinf(spec_.u_lo[j] / spec_.u_scale[j]);
      zu[at + j] = clampinf(spec_.u_hi[j] / spec_.u_scale[j]);
    }
  };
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
    control_bounds(iu(k));
  }
  const int nb = static_cast<int>(breaks_.size());
  for (int b = 0; b < nb; ++b) {
    control_bounds(ivb(b));
    zl[ibreak(b)] = 0.0;
    zu[ibreak(b)] = spec_.tf_hi / spec_.t_scale;
  }
  zl[itf()] = spec_.tf_lo / spec_.t_scale;
  zu[itf()] = spec_.tf_hi / spec_.t_scale;
  for (int r = 0; r < 2 * nx_ * N_; ++r) gl[r] = gu[r] = 0.0;
  for (int r = 2 * nx_ * N_; r < m_; ++r) gl[r] = spec_.break_gap, gu[r] = inf;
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
  const auto nxs = static_cast<std::size_t>(nx_);
  std::vector<double> Fa(nxs), Fb(nxs), Fm(nxs), um(static_cast<std::size_t>(nu_));
  for (int k = 0; k < N_; ++k) {
    const double h = interval_length(z, k) / spec_.t_scale;
    eval_point(z + ix(k), z + ia(k), Fa.data(), nullptr);
    eval_point(z + ix(k + 1), z + ib(k), Fb.data(), nullptr);
    for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[ia(k) + j] + z[ib(k) + j]);
    eval_point(z + im(k), um.data(), Fm.data(), nullptr);
    double* S = g + 2 * nx_ * k;
    double* H = S + nx_;
    for (int i = 0; i < nx_; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      S[i] = z[ix(k + 1) + i] - z[ix(k) + i] - h / 6.0 * (Fa[ii] + 4 * Fm[ii] + Fb[ii]);
      H[i] = z[im(k) + i] - 0.5 * (z[ix(k) + i] + z[ix(k + 1) + i]) - h / 8.0 * (Fa[ii] - Fb[ii]);
    }
  }
  int r = 2 * nx_ * N_;
  for (int k : gap_rows_) g[r++] = interval_length(z, k) / spec_.t_scale;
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
    eval_point(z + ix(k), z + a, Fa.data(), &Ja);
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
  int r = 2 * nx_ * N_;
  for (int k : gap_rows_) {
    for (const Term& t : hlin_[static_cast<std::size_t>(k)]) sink.add(r, t.var, t.coef);
    ++r;
  }
}

void HermiteSimpson::jacobian_values(const double* z, double* values) const {
  std::fill(values, values + jr_.size(), 0.0);
  ValueSink s{values, &jslot_};
  jacobian_impl(z, s);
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
  Eigen::MatrixXd J, H;
  auto lower = [&](int r, int c, double v) { sink.add(std::max(r, c), std::min(r, c), v); };
  for (int k = 0; k < N_; ++k) {
    const auto& hk = hlin_[static_cast<std::size_t>(k)];
    const double h = interval_length(z, k) / spec_.t_scale;  // scaled length
    const int a = ia(k), b = ib(k);
    const double* lS = lambda + 2 * nx_ * k;
    const double* lH = lS + nx_;
    // An interval end: state block xi, control block ci, weights mu (times h).
    auto end_point = [&](int xi, int ci) {
      eval_point(z + xi, z + ci, F.data(), &J);
      hess_point(z + xi, z + ci, mu.data(), H);
      auto g = [&](int l) { return l < nx_ ? xi + l : ci + l - nx_; };
      for (const auto& [p, q] : hp_) lower(g(p), g(q), h * H(p, q));
      for (int c : jcols_) {
        double v = 0;
        for (int i = 0; i < nx_; ++i) v += mu[static_cast<std::size_t>(i)] * J(i, c);
        for (const Term& t : hk) lower(t.var, g(c), t.coef * v);
      }
    };
    for (std::size_t i = 0; i < nxs; ++i) mu[i] = -lS[i] / 6.0 - lH[i] / 8.0;
    end_point(ix(k), a);
    for (std::size_t i = 0; i < nxs; ++i) mu[i] = -lS[i] / 6.0 + lH[i] / 8.0;
    end_point(ix(k + 1), b);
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
}

void HermiteSimpson::hessian_values(const double* z, double sigma, const double* lambda, double* values) const {
  (void)sigma;  // the objective is linear
  std::fill(values, values + hr_.size(), 0.0);
  ValueSink s{values, &hslot_};
  hessian_impl(z, lambda, s);
}

void HermiteSimpson::initial_multipliers(double* z_l, double* z_u, double* lambda) const {
  std::copy(zl0_.begin(), zl0_.end(), z_l);
  std::copy(zu0_.begin(), zu0_.end(), z_u);
  std::copy(lambda0_.begin(), lambda0_.end(), lambda);
}

CollocationDuals HermiteSimpson::duals(const NlpSolution& sol) const {
  CollocationDuals d;
  if (sol.empty()) return d;
  const auto n = static_cast<std::size_t>(n_), m = static_cast<std::size_t>(m_);
  if (sol.z.size() != n || sol.z_l.size() != n || sol.z_u.size() != n || sol.lambda.size() != m)
    throw InvalidParameter("solution", "its sizes do not fit this transcription");
  const double* z = sol.z.data();
  auto net = [&](int v) { return sol.z_u[static_cast<std::size_t>(v)] - sol.z_l[static_cast<std::size_t>(v)]; };
  std::vector<double> h(static_cast<std::size_t>(N_)), wn(static_cast<std::size_t>(N_) + 1, 0.0);
  std::vector<double> wu(static_cast<std::size_t>(n_), 0.0);  // weight of each control block, at its first index
  d.t.assign(static_cast<std::size_t>(N_) + 1, 0.0);
  for (int k = 0; k < N_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    h[kk] = interval_length(z, k);
    d.t[kk + 1] = d.t[kk] + h[kk];
    wn[kk] += h[kk] / 6, wn[kk + 1] += h[kk] / 6;
    wu[static_cast<std::size_t>(ia(k))] += h[kk] / 2, wu[static_cast<std::size_t>(ib(k))] += h[kk] / 2;
  }
  d.simpson.resize(nx_, N_), d.hermite.resize(nx_, N_);
  d.x_start.resize(nx_, N_), d.x_mid.resize(nx_, N_), d.x_end.resize(nx_, N_);
  d.u_start.resize(nu_, N_), d.u_end.resize(nu_, N_);
  // Unscaled: the NLP's Lagrangian is the physical one divided by obj_scale_, with rows and
  // variables divided by their scales.
  for (int k = 0; k < N_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    for (int i = 0; i < nx_; ++i) {
      const double c = obj_scale_ / spec_.x_scale[i];
      d.simpson(i, k) = c * sol.lambda[static_cast<std::size_t>(2 * nx_ * k + i)];
      d.hermite(i, k) = c * sol.lambda[static_cast<std::size_t>(2 * nx_ * k + nx_ + i)] / h[kk];
      d.x_start(i, k) = c * net(ix(k) + i) / wn[kk];
      d.x_mid(i, k) = c * net(im(k) + i) / (4 * h[kk] / 6);
      d.x_end(i, k) = c * net(ix(k + 1) + i) / wn[kk + 1];
    }
    for (int j = 0; j < nu_; ++j) {
      const double c = obj_scale_ / spec_.u_scale[j];
      d.u_start(j, k) = c * net(ia(k) + j) / wu[static_cast<std::size_t>(ia(k))];
      d.u_end(j, k) = c * net(ib(k) + j) / wu[static_cast<std::size_t>(ib(k))];
    }
  }
  d.x_final.resize(nx_);
  for (int i = 0; i < nx_; ++i) d.x_final[i] = obj_scale_ / spec_.x_scale[i] * net(ix(N_) + i);
  return d;
}

CollocatedTrajectory HermiteSimpson::trajectory(const std::vector<double>& z) const {
  std::vector<double> t(static_cast<std::size_t>(N_) + 1, 0.0);
  Eigen::MatrixXd X(nx_, N_ + 1), Ua(nu_, N_), Ub(nu_, N_), Xm(nx_, N_);
  for (int k = 0; k <= N_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    for (int i = 0; i < nx_; ++i) X(i, k) = z[static_cast<std::size_t>(ix(k) + i)] * spec_.x_scale[i];
    if (k == N_) break;
    t[kk + 1] = t[kk] + interval_length(z.data(), k);
    for (int j = 0; j < nu_; ++j) {
      Ua(j, k) = z[static_cast<std::size_t>(ia(k) + j)] * spec_.u_scale[j];
      Ub(j, k) = z[static_cast<std::size_t>(ib(k) + j)] * spec_.u_scale[j];
    }
    for (int i = 0; i < nx_; ++i) Xm(i, k) = z[static_cast<std::size_t>(im(k) + i)] * spec_.x_scale[i];
  }
  return CollocatedTrajectory(model_, std::move(t), std::move(X), std::move(Ua), std::move(Ub), std::move(Xm));
}

void HermiteSimpson::set_initial_guess(const CollocatedTrajectory& g, const CollocationDuals* duals) {
  if (g.empty() || g.node_states().rows() != nx_ || g.start_controls().rows() != nu_)
    throw InvalidParameter("guess", "needs a trajectory with " + std::to_string(nx_) + " states and " +
                                        std::to_string(nu_) + " controls");
  const double tf = g.final_time();
  z0_.assign(static_cast<std::size_t>(n_), 0.0);
  auto put_u = [&](int at, const Eigen::VectorXd& u) {
    for (int j = 0; j < nu_; ++j) z0_[static_cast<std::size_t>(at + j)] = u[j] / spec_.u_scale[j];
  };
  auto put_x = [&](int at, const Eigen::VectorXd& x) {
    for (int i = 0; i < nx_; ++i) z0_[static_cast<std::size_t>(at + i)] = x[i] / spec_.x_scale[i];
  };
  for (int k = 0; k <= N_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    put_x(ix(k), g.state(mesh_[kk] * tf));
    if (k == N_) break;
    // Each interval's end controls from the guess interval holding its middle, so that a
    // jump of the guess at a shared node lands on the right side.
    const double ta = mesh_[kk] * tf, tb = mesh_[kk + 1] * tf, tm = 0.5 * (ta + tb);
    put_u(ia(k), g.control_within(ta, tm));
    put_u(ib(k), g.control_within(tb, tm));
    put_x(im(k), g.state(tm));
  }
  z0_[static_cast<std::size_t>(itf())] = tf / spec_.t_scale;
  for (std::size_t b = 0; b < breaks_.size(); ++b)
    z0_[static_cast<std::size_t>(ibreak(static_cast<int>(b)))] = breaks_[b] * tf / spec_.t_scale;
  zl0_.clear(), zu0_.clear(), lambda0_.clear();
  if (duals && !duals->empty()) map_duals(*duals);
}

namespace {
// Value at time `at` of a quantity sampled at interval midpoints, linear between them.
double at_midpoints(const std::vector<double>& t, const Eigen::MatrixXd& M, int row, double at) {
  const int N = static_cast<int>(M.cols());
  auto mid = [&](int k) { return 0.5 * (t[static_cast<std::size_t>(k)] + t[static_cast<std::size_t>(k) + 1]); };
  if (at <= mid(0)) return M(row, 0);
  if (at >= mid(N - 1)) return M(row, N - 1);
  const int k = locate_on_mesh(t, at, at).first;
  const int a = at < mid(k) ? k - 1 : k;
  const double w = (at - mid(a)) / (mid(a + 1) - mid(a));
  return (1 - w) * M(row, a) + w * M(row, a + 1);
}
}  // namespace

void HermiteSimpson::map_duals(const CollocationDuals& d) {
  const auto& t = d.t;
  const auto N = static_cast<Eigen::Index>(t.size()) - 1;
  const bool fits = N >= 1 && d.simpson.rows() == nx_ && d.simpson.cols() == N && d.hermite.rows() == nx_ &&
                    d.hermite.cols() == N && d.x_start.rows() == nx_ && d.x_start.cols() == N &&
                    d.x_mid.rows() == nx_ && d.x_mid.cols() == N && d.x_end.rows() == nx_ && d.x_end.cols() == N &&
                    d.u_start.rows() == nu_ && d.u_start.cols() == N && d.u_end.rows() == nu_ &&
                    d.u_end.cols() == N && d.x_final.size() == nx_;
  if (!fits) throw InvalidParameter("duals", "sizes do not match this model and a mesh of " + std::to_string(N) + " intervals");
  for (Eigen::Index k = 0; k < N; ++k)
    if (!(t[static_cast<std::size_t>(k) + 1] > t[static_cast<std::size_t>(k)]))
      throw InvalidParameter("duals", "node times must increase");
  const double tf_new = z0_[static_cast<std::size_t>(itf())] * spec_.t_scale;
  const double stretch = t.back() / tf_new;  // evaluate the old duals at the same normalised time
  std::vector<double> net(static_cast<std::size_t>(n_), 0.0);
  lambda0_.assign(static_cast<std::size_t>(m_), 0.0);
  auto state_density = [&](int i, double at, double inside) {  // through start, midpoint, end
    const auto [k, s] = locate_on_mesh(t, at, inside);
    return s <= 0.5 ? (1 - 2 * s) * d.x_start(i, k) + 2 * s * d.x_mid(i, k)
                    : (2 - 2 * s) * d.x_mid(i, k) + (2 * s - 1) * d.x_end(i, k);
  };
  auto control_density = [&](int j, double at, double inside) {
    const auto [k, s] = locate_on_mesh(t, at, inside);
    return (1 - s) * d.u_start(j, k) + s * d.u_end(j, k);
  };
  double ta = 0;
  for (int k = 0; k < N_; ++k) {
    const double h = interval_length(z0_.data(), k);
    const double tb = ta + h * stretch, tm = 0.5 * (ta + tb);
    for (int i = 0; i < nx_; ++i) {
      const double c = spec_.x_scale[i] / obj_scale_;  // back to this NLP's scaling
      lambda0_[static_cast<std::size_t>(2 * nx_ * k + i)] = c * at_midpoints(t, d.simpson, i, tm);
      lambda0_[static_cast<std::size_t>(2 * nx_ * k + nx_ + i)] = c * at_midpoints(t, d.hermite, i, tm) * h;
      net[static_cast<std::size_t>(ix(k) + i)] += c * state_density(i, ta, tm) * h / 6;
      net[static_cast<std::size_t>(ix(k + 1) + i)] += c * state_density(i, tb, tm) * h / 6;
      net[static_cast<std::size_t>(im(k) + i)] = c * state_density(i, tm, tm) * 4 * h / 6;
    }
    for (int j = 0; j < nu_; ++j) {
      const double c = spec_.u_scale[j] / obj_scale_;
      net[static_cast<std::size_t>(ia(k) + j)] += c * control_density(j, ta, tm) * h / 2;
      net[static_cast<std::size_t>(ib(k) + j)] += c * control_density(j, tb, tm) * h / 2;
    }
    ta = tb;
  }
  for (int i = 0; i < nx_; ++i) net[static_cast<std::size_t>(ix(N_) + i)] = spec_.x_scale[i] / obj_scale_ * d.x_final[i];
  zl0_.resize(static_cast<std::size_t>(n_)), zu0_.resize(static_cast<std::size_t>(n_));
  for (std::size_t v = 0; v < net.size(); ++v) zl0_[v] = std::max(-net[v], 0.0), zu0_[v] = std::max(net[v], 0.0);
}

}  // namespace lunarsite
