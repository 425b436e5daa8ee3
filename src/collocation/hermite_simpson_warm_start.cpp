// Warm starts (a trajectory and its duals mapped onto this mesh) and the reconstruction of
// trajectories and duals from a solver's result, for collocation/hermite_simpson.hpp.
#include <algorithm>
#include <cmath>
#include <string>

#include "lunarsite/collocation/hermite_simpson.hpp"
#include "lunarsite/errors.hpp"

namespace lunarsite {

void HermiteSimpson::initial_multipliers(double* z_l, double* z_u, double* lambda) const {
  std::copy(zl0_.begin(), zl0_.end(), z_l);
  std::copy(zu0_.begin(), zu0_.end(), z_u);
  std::copy(lambda0_.begin(), lambda0_.end(), lambda);
}

void HermiteSimpson::check_sizes(const NlpSolution& sol) const {
  const auto n = static_cast<std::size_t>(n_), m = static_cast<std::size_t>(m_);
  if (sol.z.size() != n || sol.z_l.size() != n || sol.z_u.size() != n || sol.lambda.size() != m)
    throw InvalidParameter("solution", "its sizes do not fit this transcription");
}

CollocationDuals HermiteSimpson::duals(const NlpSolution& sol) const {
  CollocationDuals d;
  if (sol.empty()) return d;
  check_sizes(sol);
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
      d.simpson(i, k) = c * sol.lambda[static_cast<std::size_t>(row_simpson(k) + i)];
      d.x_start(i, k) = c * net(ix(k) + i) / wn[kk];
      d.x_end(i, k) = c * net(ix(k + 1) + i) / wn[kk + 1];
      if (separated()) {
        d.hermite(i, k) = c * sol.lambda[static_cast<std::size_t>(row_hermite(k) + i)] / h[kk];
        d.x_mid(i, k) = c * net(im(k) + i) / (4 * h[kk] / 6);
      }
    }
    if (!separated()) {
      // No Hermite rows: their multipliers follow from stationarity in the eliminated midpoint
      // state of the separated form, lH = (4 h/6) Jm_x^T lS - w - Jc^T eta (scaled), w the
      // multipliers of the midpoint-bound rows (the separated form's midpoint bound multipliers)
      // and eta those of the midpoint path rows (Jc their Jacobian), so that these duals
      // warm-start either form.
      Eigen::MatrixXd Jm;
      std::vector<double> Fm(static_cast<std::size_t>(nx_)), um(static_cast<std::size_t>(nu_));
      const Eigen::VectorXd xm = compressed_midpoint(z, k);
      for (int j = 0; j < nu_; ++j) um[static_cast<std::size_t>(j)] = 0.5 * (z[ia(k) + j] + z[ib(k) + j]);
      eval_point(xm.data(), um.data(), Fm.data(), &Jm);
      const Eigen::Map<const Eigen::VectorXd> lS(sol.lambda.data() + row_simpson(k), nx_);
      Eigen::VectorXd w = Eigen::VectorXd::Zero(nx_);
      for (std::size_t j = 0; j < mid_bounded_.size(); ++j)
        w[mid_bounded_[j]] = sol.lambda[static_cast<std::size_t>(row_midpoint_bounds(k)) + j];
      Eigen::VectorXd lH = (4 * h[kk] / spec_.t_scale / 6) * (Jm.leftCols(nx_).transpose() * lS) - w;
      if (nc_ > 0) {
        Eigen::MatrixXd Jc;
        path_point(xm.data(), nullptr, &Jc);
        lH -= Jc.transpose() * Eigen::Map<const Eigen::VectorXd>(sol.lambda.data() + row_path_mid(k), nc_);
      }
      for (int i = 0; i < nx_; ++i) {
        const double c = obj_scale_ / spec_.x_scale[i];
        d.hermite(i, k) = c * lH[i] / h[kk];
        d.x_mid(i, k) = c * w[i] / (4 * h[kk] / 6);
      }
    }
    for (int j = 0; j < nu_; ++j) {
      const double c = obj_scale_ / spec_.u_scale[j];
      d.u_start(j, k) = c * net(ia(k) + j) / wu[static_cast<std::size_t>(ia(k))];
      d.u_end(j, k) = c * net(ib(k) + j) / wu[static_cast<std::size_t>(ib(k))];
    }
  }
  d.x_final.resize(nx_);
  for (int i = 0; i < nx_; ++i) d.x_final[i] = obj_scale_ / spec_.x_scale[i] * net(ix(N_) + i);
  if (nc_ > 0) {  // path rows are unscaled: only the objective scale
    d.path_node = Eigen::MatrixXd::Zero(nc_, N_ + 1);
    d.path_mid.resize(nc_, N_);
    for (int k = 0; k <= N_; ++k)
      for (int i = 0; i < nc_; ++i) {
        const auto kk = static_cast<std::size_t>(k);
        if (row_path_node(k) >= 0)
          d.path_node(i, k) = obj_scale_ * sol.lambda[static_cast<std::size_t>(row_path_node(k) + i)] / wn[kk];
        if (k < N_)
          d.path_mid(i, k) = obj_scale_ * sol.lambda[static_cast<std::size_t>(row_path_mid(k) + i)] / (4 * h[kk] / 6);
      }
  }
  return d;
}

Eigen::VectorXd HermiteSimpson::initial_state_sensitivity(const NlpSolution& sol) const {
  if (sol.empty()) return {};
  check_sizes(sol);
  const auto n = static_cast<std::size_t>(n_);
  // d(scaled objective)/d(scaled x0_i) = (grad f + Jac^T lambda)_i over node 0's state columns.
  std::vector<double> grad(n);
  objective_gradient(sol.z.data(), grad.data());
  Eigen::VectorXd g(nx_);
  for (int i = 0; i < nx_; ++i) g[i] = grad[static_cast<std::size_t>(ix(0) + i)];
  std::vector<double> values(jr_.size());
  jacobian_values(sol.z.data(), values.data());
  for (std::size_t e = 0; e < values.size(); ++e) {
    const int i = jc_[e] - ix(0);
    if (i >= 0 && i < nx_) g[i] += sol.lambda[static_cast<std::size_t>(jr_[e])] * values[e];
  }
  Eigen::VectorXd s(nx_);
  for (int i = 0; i < nx_; ++i)  // physical objective = obj_scale * scaled; x0_i = x_scale_i * z
    s[i] = std::isfinite(spec_.x0[i]) ? g[i] * obj_scale_ / spec_.x_scale[i] : NAN;
  return s;
}

Eigen::VectorXd HermiteSimpson::upper_bound_sensitivity(const NlpSolution& sol) const {
  if (sol.empty()) return {};
  check_sizes(sol);
  // Minimising, dV/du = -z_U for a variable's upper bound u (scaled), and -max(lambda, 0) for a
  // row's upper bound (Ipopt's lambda is positive where the upper side is active).
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nx_);
  auto zu = [&](int v) { return sol.z_u[static_cast<std::size_t>(v)]; };
  for (int k = 0; k <= N_; ++k)
    for (int i = 0; i < nx_; ++i) {
      const bool fixed = (k == 0 && std::isfinite(spec_.x0[i])) || (k == N_ && std::isfinite(spec_.xf[i]));
      if (!fixed) g[i] -= zu(ix(k) + i);
      if (k < N_ && separated()) g[i] -= zu(im(k) + i);
    }
  if (!separated())
    for (int k = 0; k < N_; ++k)
      for (std::size_t j = 0; j < mid_bounded_.size(); ++j)
        g[mid_bounded_[j]] -= std::max(0.0, sol.lambda[static_cast<std::size_t>(row_midpoint_bounds(k)) + j]);
  Eigen::VectorXd s(nx_);
  for (int i = 0; i < nx_; ++i) s[i] = std::isfinite(spec_.x_hi[i]) ? g[i] * obj_scale_ / spec_.x_scale[i] : NAN;
  return s;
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
    if (separated()) {
      for (int i = 0; i < nx_; ++i) Xm(i, k) = z[static_cast<std::size_t>(im(k) + i)] * spec_.x_scale[i];
    } else {
      const Eigen::VectorXd xm = compressed_midpoint(z.data(), k);
      for (int i = 0; i < nx_; ++i) Xm(i, k) = xm[i] * spec_.x_scale[i];
    }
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
    if (separated()) put_x(im(k), g.state(tm));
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
  // Linear from an interval's start through its midpoint to its end.
  auto through = [](double s, double start, double mid, double end) {
    return s <= 0.5 ? (1 - 2 * s) * start + 2 * s * mid : (2 - 2 * s) * mid + (2 * s - 1) * end;
  };
  auto state_density = [&](int i, double at, double inside) {
    const auto [k, s] = locate_on_mesh(t, at, inside);
    return through(s, d.x_start(i, k), d.x_mid(i, k), d.x_end(i, k));
  };
  // Path-constraint multipliers, when the duals have them for this many constraints.
  const bool path = nc_ > 0 && d.path_node.rows() == nc_ && d.path_node.cols() == N + 1 && d.path_mid.rows() == nc_ &&
                    d.path_mid.cols() == N;
  auto path_density = [&](int i, double at, double inside) {
    const auto [k, s] = locate_on_mesh(t, at, inside);
    return through(s, d.path_node(i, k), d.path_mid(i, k), d.path_node(i, k + 1));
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
      lambda0_[static_cast<std::size_t>(row_simpson(k) + i)] = c * at_midpoints(t, d.simpson, i, tm);
      net[static_cast<std::size_t>(ix(k) + i)] += c * state_density(i, ta, tm) * h / 6;
      net[static_cast<std::size_t>(ix(k + 1) + i)] += c * state_density(i, tb, tm) * h / 6;
      if (separated()) {
        lambda0_[static_cast<std::size_t>(row_hermite(k) + i)] = c * at_midpoints(t, d.hermite, i, tm) * h;
        net[static_cast<std::size_t>(im(k) + i)] = c * state_density(i, tm, tm) * 4 * h / 6;
      }
    }
    for (std::size_t j = 0; j < mid_bounded_.size(); ++j) {  // compressed: the midpoint-bound rows
      const int i = mid_bounded_[j];
      lambda0_[static_cast<std::size_t>(row_midpoint_bounds(k)) + j] =
          spec_.x_scale[i] / obj_scale_ * state_density(i, tm, tm) * 4 * h / 6;
    }
    for (int i = 0; i < nc_ && path; ++i) {  // weighted like the state bounds; path rows are unscaled
      if (row_path_node(k) >= 0) lambda0_[static_cast<std::size_t>(row_path_node(k) + i)] += path_density(i, ta, tm) * h / 6 / obj_scale_;
      if (row_path_node(k + 1) >= 0)
        lambda0_[static_cast<std::size_t>(row_path_node(k + 1) + i)] += path_density(i, tb, tm) * h / 6 / obj_scale_;
      lambda0_[static_cast<std::size_t>(row_path_mid(k) + i)] = path_density(i, tm, tm) * 4 * h / 6 / obj_scale_;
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
