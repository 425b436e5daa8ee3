#include "lunarsite/collocation/hermite_simpson.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "lunarsite/collocation/quadrature_reduction.hpp"
#include "lunarsite/errors.hpp"

// The transcription's layout: variables, bounds, stages and the objective. The defects and
// their derivatives are in hermite_simpson_defects.cpp, the warm start and the reconstruction
// of trajectories and duals in hermite_simpson_warm_start.cpp.
namespace lunarsite {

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
  if (path) {
    if (path->size() < 1 || path->lower().size() != path->size() || path->upper().size() != path->size())
      throw InvalidParameter("path", "needs at least one constraint and bounds of its size");
    for (const auto& [i, j] : path->jacobian_pattern())
      if (i < 0 || i >= path->size() || j < 0 || j >= nx) throw InvalidParameter("path", "Jacobian pattern out of range");
  }
  if (!(break_gap >= 1e-7 && break_gap * t_scale < tf_hi))
    throw InvalidParameter("break_gap", "need 1e-7 <= break_gap and break_gap * t_scale < tf_hi");
}

HermiteSimpson::HermiteSimpson(const DynamicsModel& model, const OcpSpec& spec, std::vector<double> mesh,
                               std::vector<double> breaks, HermiteSimpsonForm form, double control_smoothing)
    : model_(model), spec_(spec), mesh_(std::move(mesh)), breaks_(std::move(breaks)), form_(form),
      smoothing_(control_smoothing) {
  spec_.validate(model);
  if (!(smoothing_ >= 0 && std::isfinite(smoothing_))) throw InvalidParameter("control_smoothing", "must be >= 0");
  if (mesh_.size() < 2 || mesh_.front() != 0.0 || mesh_.back() != 1.0)
    throw InvalidParameter("mesh", "must run from 0 to 1 with at least one interval");
  for (std::size_t k = 0; k + 1 < mesh_.size(); ++k)
    if (!(mesh_[k + 1] > mesh_[k])) throw InvalidParameter("mesh", "must be strictly increasing");
  nx_ = model.nx(), nu_ = model.nu();
  N_ = static_cast<int>(mesh_.size()) - 1;
  {
    auto var_scale = [&](int j) { return j < nx_ ? spec_.x_scale[j] : spec_.u_scale[j - nx_]; };
    jscale_.resize(nx_, nx_ + nu_), hscale_.resize(nx_ + nu_, nx_ + nu_);
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j < nx_ + nu_; ++j) jscale_(i, j) = spec_.t_scale * var_scale(j) / spec_.x_scale[i];
    for (int a = 0; a < nx_ + nu_; ++a)
      for (int b = 0; b < nx_ + nu_; ++b) hscale_(a, b) = spec_.t_scale * var_scale(a) * var_scale(b);
  }
  const int nb = static_cast<int>(breaks_.size());
  B_ = separated() ? 2 * nx_ + nu_ : nx_ + nu_;
  if (!separated())
    for (int i = 0; i < nx_; ++i)
      if (std::isfinite(spec_.x_lo[i]) || std::isfinite(spec_.x_hi[i])) mid_bounded_.push_back(i);
  if (spec_.path) nc_ = spec_.path->size();
  // Compressed: interval k's rows are its Simpson defect, its midpoint-bound rows and its
  // midpoint path rows, in that order (the midpoint state is a function of the interval).
  R_ = separated() ? 2 * nx_ : nx_ + static_cast<int>(mid_bounded_.size()) + nc_;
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
  int rows = R_ * N_;
  if (spec_.path) {
    pjac_ = spec_.path->jacobian_pattern();
    phess_ = spec_.path->hessian_pattern();
    // A node gets rows unless every state its constraints depend on is fixed there.
    std::vector<char> used(static_cast<std::size_t>(nx_), 0);
    for (const auto& e : pjac_) used[static_cast<std::size_t>(e.second)] = 1;
    auto fixed = [&](const Eigen::VectorXd& v, int i) { return std::isfinite(v[i]); };
    path_node_row_.assign(static_cast<std::size_t>(N_) + 1, -1);
    for (int k = 0; k <= N_; ++k) {
      bool all_fixed = true;
      for (int i = 0; i < nx_; ++i)
        if (used[static_cast<std::size_t>(i)] && !((k == 0 && fixed(spec_.x0, i)) || (k == N_ && fixed(spec_.xf, i))))
          all_fixed = false;
      if (!all_fixed) path_node_row_[static_cast<std::size_t>(k)] = rows, rows += nc_;
    }
    if (separated()) path_mid_row0_ = rows, rows += nc_ * N_;
  }
  gap_row0_ = rows;
  m_ = rows + static_cast<int>(gap_rows_.size());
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
  if (!separated()) build_local_patterns();
  build_patterns();
}

bool HermiteSimpson::stages(std::vector<int>& var_stage, std::vector<int>& con_stage) const {
  stage_layout(var_stage, con_stage, N_);
  return true;
}

bool HermiteSimpson::split_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle) const {
  middle = N_ >= 8 ? N_ / 2 : -1;
  stage_layout(var_stage, con_stage, middle >= 0 ? middle : N_);
  // A quadrature state that is free at the end (the downrange) would make every trailing group
  // singular: shifting it by a constant along the group leaves every defect there unchanged, and
  // nothing in the Hessian sees it. Its final value in the border pins it: the last interval's
  // defects then change with the shift.
  if (middle >= 0)
    for (int i : quadrature_states(model_, spec_))
      if (std::isnan(spec_.xf[i])) var_stage[static_cast<std::size_t>(ix(N_) + i)] = -1;
  return true;
}

void HermiteSimpson::stage_layout(std::vector<int>& var_stage, std::vector<int>& con_stage, int split) const {
  var_stage.assign(static_cast<std::size_t>(n_), -1);
  con_stage.assign(static_cast<std::size_t>(m_), -1);
  for (int k = 0; k < N_; ++k) {
    // Split elimination: from node `split` on, interval k goes with its start node k (its
    // Simpson defect defines X_k backward, its Hermite defect Xm_k), so that every trailing
    // group of stages is of full row rank, whatever the end conditions fix.
    const int ki = k < split ? k + 1 : k;
    // Node k (its state and start control) is stage k; everything of interval k else is stage
    // k + 1, with its end node: the midpoint state, the end control at a break, both defects and
    // the path rows at the midpoint. Each defect then goes with the variable it defines through
    // an identity (the Simpson defect X_{k+1}, the Hermite defect Xm_k), so that every leading
    // group of stages is a truncated problem of full row rank (docs/kkt-solver.md), and stage k
    // couples forward only through node k's state and control: the structured solver's update
    // then costs |X_k| + |U_k| right-hand sides per stage, whatever the form.
    for (int i = ix(k); i < ix(k) + nx_ + nu_; ++i) var_stage[static_cast<std::size_t>(i)] = k;
    if (separated())
      for (int i = im(k); i < im(k) + nx_; ++i) var_stage[static_cast<std::size_t>(i)] = ki;
    if (ib(k) != iu(k + 1))
      for (int j = 0; j < nu_; ++j) var_stage[static_cast<std::size_t>(ib(k) + j)] = ki;
    // Compressed form: the midpoint-bound rows go with the Simpson defect (their slacks keep
    // every leading group of full row rank).
    for (int r = 0; r < R_; ++r) con_stage[static_cast<std::size_t>(row_simpson(k) + r)] = ki;
    // Path constraints go with the point they hold at.
    for (int i = 0; i < nc_; ++i) {
      if (row_path_node(k) >= 0) con_stage[static_cast<std::size_t>(row_path_node(k) + i)] = k;
      con_stage[static_cast<std::size_t>(row_path_mid(k) + i)] = ki;
    }
  }
  // The last node alone would be a stage without rows (the downrange's zero Hessian makes it
  // singular): split, it goes with the last interval and its start node.
  const int last = split < N_ ? N_ - 1 : N_;
  for (int i = ix(N_); i < ix(N_) + nx_ + nu_; ++i) var_stage[static_cast<std::size_t>(i)] = last;
  for (int i = 0; i < nc_ && row_path_node(N_) >= 0; ++i) con_stage[static_cast<std::size_t>(row_path_node(N_) + i)] = last;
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
      if (k < N_ && separated()) {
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
  for (int r = 0; r < R_ * N_; ++r) gl[r] = gu[r] = 0.0;
  for (int k = 0; k < N_ && !separated(); ++k)
    for (std::size_t j = 0; j < mid_bounded_.size(); ++j) {
      const int i = mid_bounded_[j], r = row_midpoint_bounds(k) + static_cast<int>(j);
      gl[r] = clampinf(spec_.x_lo[i] / spec_.x_scale[i]);
      gu[r] = clampinf(spec_.x_hi[i] / spec_.x_scale[i]);
    }
  if (nc_ > 0) {
    const Eigen::VectorXd lo = spec_.path->lower(), hi = spec_.path->upper();
    auto put = [&](int r0) {
      for (int i = 0; i < nc_; ++i) gl[r0 + i] = clampinf(lo[i]), gu[r0 + i] = clampinf(hi[i]);
    };
    for (int k = 0; k <= N_; ++k)
      if (row_path_node(k) >= 0) put(row_path_node(k));
    for (int k = 0; k < N_; ++k) put(row_path_mid(k));
  }
  for (int r = gap_row0_; r < m_; ++r) gl[r] = spec_.break_gap, gu[r] = inf;
}

void HermiteSimpson::initial_point(double* z) const { std::copy(z0_.begin(), z0_.end(), z); }

double HermiteSimpson::objective(const double* z) const {
  double J = spec_.tf_weight * spec_.t_scale * z[itf()];
  for (int i = 0; i < nx_; ++i) J += spec_.final_weight[i] * spec_.x_scale[i] * z[ix(N_) + i];
  double P = 0;  // the control-smoothing term (constructor)
  if (smoothing_ > 0)
    for (int k = 0; k < N_; ++k)
      for (int j = 0; j < nu_; ++j) {
        const double d = z[ib(k) + j] - z[ia(k) + j];
        P += d * d;
      }
  return J / obj_scale_ + smoothing_ * P;
}

void HermiteSimpson::objective_gradient(const double* z, double* g) const {
  std::fill(g, g + n_, 0.0);
  g[itf()] = spec_.tf_weight * spec_.t_scale / obj_scale_;
  for (int i = 0; i < nx_; ++i) g[ix(N_) + i] = spec_.final_weight[i] * spec_.x_scale[i] / obj_scale_;
  if (smoothing_ > 0)
    for (int k = 0; k < N_; ++k)
      for (int j = 0; j < nu_; ++j) {
        const double d = 2 * smoothing_ * (z[ib(k) + j] - z[ia(k) + j]);
        g[ib(k) + j] += d, g[ia(k) + j] -= d;
      }
}

// Scaled dynamics at a scaled point: F = t_scale f(Sx xs, Su us) / Sx and its Jacobian
// J = t_scale diag(1/Sx) [df/dx df/du] diag(Sx, Su).

}  // namespace lunarsite
