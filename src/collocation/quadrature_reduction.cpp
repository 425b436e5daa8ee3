#include "lunarsite/collocation/quadrature_reduction.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "lunarsite/errors.hpp"

namespace lunarsite {

std::vector<int> quadrature_states(const DynamicsModel& model, const OcpSpec& spec) {
  const int nx = model.nx();
  std::vector<char> read(static_cast<std::size_t>(nx), 0);  // some f_j, or the path, depends on it
  for (const auto& [i, j] : model.jacobian_pattern())
    if (j < nx) read[static_cast<std::size_t>(j)] = 1;
  for (const auto& [p, q] : model.hessian_pattern()) {
    if (p < nx) read[static_cast<std::size_t>(p)] = 1;
    if (q < nx) read[static_cast<std::size_t>(q)] = 1;
  }
  if (spec.path) {
    for (const auto& e : spec.path->jacobian_pattern()) read[static_cast<std::size_t>(e.second)] = 1;
    for (const auto& [p, q] : spec.path->hessian_pattern())
      read[static_cast<std::size_t>(p)] = read[static_cast<std::size_t>(q)] = 1;
  }
  std::vector<int> out;
  for (int i = 0; i < nx; ++i)
    if (!read[static_cast<std::size_t>(i)] && std::isinf(spec.x_lo[i]) && spec.x_lo[i] < 0 && std::isinf(spec.x_hi[i]) &&
        spec.x_hi[i] > 0 && std::isfinite(spec.x0[i]) && (std::isnan(spec.xf[i]) || std::isfinite(spec.xf[i])))
      out.push_back(i);
  return out;
}

QuadratureReduction::QuadratureReduction(const HermiteSimpson& full, std::vector<int> states)
    : full_(full), states_(std::move(states)) {
  const int n = full.num_variables(), m = full.num_constraints(), N = full.intervals();
  const int nx = full.iu(0) - full.ix(0);
  if (states_.empty()) throw InvalidParameter("states", "names no quadrature state");
  for (std::size_t s = 0; s < states_.size(); ++s)
    if (states_[s] < 0 || (s > 0 && states_[s] <= states_[s - 1]) || states_[s] >= nx)
      throw InvalidParameter("states", "must be distinct states of the model, increasing");
  std::vector<double> zl(static_cast<std::size_t>(n)), zu(zl.size()), gl(static_cast<std::size_t>(m)), gu(gl.size());
  full.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  std::vector<double> grad(zl.size());
  {
    std::vector<double> z0(zl.size());
    full.initial_point(z0.data());
    full.objective_gradient(z0.data(), grad.data());
  }
  std::vector<char> drop_var(static_cast<std::size_t>(n), 0), drop_row(static_cast<std::size_t>(m), 0);
  std::vector<int> own(static_cast<std::size_t>(n), -1);  // dropped variable -> its quadrature
  const double inf = 1e19;
  for (std::size_t s = 0; s < states_.size(); ++s) {
    Quadrature q;
    q.state = states_[s];
    const auto i0 = static_cast<std::size_t>(full.ix(0) + q.state), iN = static_cast<std::size_t>(full.ix(N) + q.state);
    if (!(zl[i0] == zu[i0])) throw InvalidParameter("states", "state " + std::to_string(q.state) + " has no initial value");
    q.q0 = zl[i0];
    q.weight = grad[iN];
    if (zl[iN] == zu[iN]) {
      // A given final value: its objective term is the constant the full problem has.
      q.qf = zl[iN];
      q.end_row = 0;  // numbered below
      q.constant = q.weight * q.qf;
      q.weight = 0.0;
    } else if (!(zl[iN] <= -inf && zu[iN] >= inf)) {
      throw InvalidParameter("states", "state " + std::to_string(q.state) + " has a final bound");
    }
    for (int k = 0; k <= N; ++k) {
      const auto v = static_cast<std::size_t>(full.ix(k) + q.state);
      if (k > 0 && k < N && !(zl[v] <= -inf && zu[v] >= inf))
        throw InvalidParameter("states", "state " + std::to_string(q.state) + " is bounded");
      drop_var[v] = 1, own[v] = static_cast<int>(s);
      if (k < N && full.separated()) {
        const auto w = static_cast<std::size_t>(full.im(k) + q.state);
        drop_var[w] = 1, own[w] = static_cast<int>(s);
        q.hermite_rows.push_back(full.row_hermite(k) + q.state);
        drop_row[static_cast<std::size_t>(q.hermite_rows.back())] = 1;
      }
      if (k < N) {
        q.simpson_rows.push_back(full.row_simpson(k) + q.state);
        drop_row[static_cast<std::size_t>(q.simpson_rows.back())] = 1;
      }
    }
    quad_.push_back(std::move(q));
  }
  std::vector<int> var_map(static_cast<std::size_t>(n), -1), row_map(static_cast<std::size_t>(m), -1);
  for (int v = 0; v < n; ++v)
    if (!drop_var[static_cast<std::size_t>(v)]) var_map[static_cast<std::size_t>(v)] = static_cast<int>(kept_var_.size()), kept_var_.push_back(v);
  for (int r = 0; r < m; ++r)
    if (!drop_row[static_cast<std::size_t>(r)]) row_map[static_cast<std::size_t>(r)] = static_cast<int>(kept_row_.size()), kept_row_.push_back(r);
  for (std::size_t s = 0; s < quad_.size(); ++s)
    if (quad_[s].end_row >= 0) {
      quad_[s].end_row = static_cast<int>(kept_row_.size() + end_.size());
      end_.push_back(static_cast<int>(s));
    }
  // Which quadrature's Simpson row each dropped row is (-1: a Hermite row).
  std::vector<int> simpson_of(static_cast<std::size_t>(m), -1);
  for (std::size_t s = 0; s < quad_.size(); ++s)
    for (int r : quad_[s].simpson_rows) simpson_of[static_cast<std::size_t>(r)] = static_cast<int>(s);

  const auto& fr = full.jacobian_rows();
  const auto& fc = full.jacobian_cols();
  qjac_.assign(quad_.size(), {});
  for (std::size_t e = 0; e < fr.size(); ++e) {
    const auto r = static_cast<std::size_t>(fr[e]), c = static_cast<std::size_t>(fc[e]);
    if (!drop_row[r]) {
      if (drop_var[c])
        throw InvalidParameter("states", "a kept row depends on state " + std::to_string(quad_[static_cast<std::size_t>(own[c])].state));
      jr_.push_back(row_map[r]), jc_.push_back(var_map[c]), jkept_.push_back(static_cast<int>(e));
    } else if (simpson_of[r] >= 0) {
      const auto s = static_cast<std::size_t>(simpson_of[r]);
      if (drop_var[c]) {
        if (own[c] != static_cast<int>(s))
          throw InvalidParameter("states", "a Simpson row of state " + std::to_string(quad_[s].state) +
                                               " depends on another quadrature state");
        continue;  // the +-1 on the state itself
      }
      qjac_[s].push_back({static_cast<int>(e), var_map[c], -1});
    }
  }
  // The end rows' entries: one per column that any Simpson row of the quadrature has.
  for (int s : end_) {
    std::map<int, int> slot;
    for (Term& t : qjac_[static_cast<std::size_t>(s)]) {
      const auto it = slot.find(t.col);
      if (it != slot.end()) {
        t.slot = it->second;
      } else {
        t.slot = static_cast<int>(jr_.size());
        slot.emplace(t.col, t.slot);
        jr_.push_back(quad_[static_cast<std::size_t>(s)].end_row), jc_.push_back(t.col);
      }
    }
  }
  const auto& hrf = full.hessian_rows();
  const auto& hcf = full.hessian_cols();
  for (std::size_t e = 0; e < hrf.size(); ++e) {
    const auto r = static_cast<std::size_t>(hrf[e]), c = static_cast<std::size_t>(hcf[e]);
    if (drop_var[r] || drop_var[c]) throw InvalidParameter("states", "the Hessian reads a quadrature state");
    hr_.push_back(var_map[r]), hc_.push_back(var_map[c]), hkept_.push_back(static_cast<int>(e));
  }
  zf_.assign(static_cast<std::size_t>(n), 0.0);
  df_.assign(static_cast<std::size_t>(n), 0.0);
  gf_.assign(static_cast<std::size_t>(m), 0.0);
  jf_.assign(fr.size(), 0.0);
  lf_.assign(static_cast<std::size_t>(m), 0.0);
  hf_.assign(hrf.size(), 0.0);
}

void QuadratureReduction::at(const double* z, bool jacobian) const {
  const std::size_t n = kept_var_.size();
  if (last_z_.size() != n || std::memcmp(last_z_.data(), z, n * sizeof(double)) != 0) {
    last_z_.assign(z, z + n);
    for (std::size_t v = 0; v < n; ++v) zf_[static_cast<std::size_t>(kept_var_[v])] = z[v];
    have_g_ = have_j_ = false;
  }
  if (!have_g_) full_.constraints(zf_.data(), gf_.data()), have_g_ = true;
  if (jacobian && !have_j_) full_.jacobian_values(zf_.data(), jf_.data()), have_j_ = true;
}

// With the state itself at 0, the Simpson row of interval j is -q_j.
double QuadratureReduction::increment(const Quadrature& q) const {
  double sum = 0;
  for (int r : q.simpson_rows) sum -= gf_[static_cast<std::size_t>(r)];
  return sum;
}

std::vector<double> QuadratureReduction::reduce(const std::vector<double>& z_full) const {
  if (z_full.size() != zf_.size()) throw InvalidParameter("z_full", "does not fit the full problem");
  std::vector<double> z(kept_var_.size());
  for (std::size_t v = 0; v < z.size(); ++v) z[v] = z_full[static_cast<std::size_t>(kept_var_[v])];
  return z;
}

void QuadratureReduction::bounds(double* z_l, double* z_u, double* g_l, double* g_u) const {
  std::vector<double> zl(zf_.size()), zu(zf_.size()), gl(gf_.size()), gu(gf_.size());
  full_.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  for (std::size_t v = 0; v < kept_var_.size(); ++v) {
    z_l[v] = zl[static_cast<std::size_t>(kept_var_[v])];
    z_u[v] = zu[static_cast<std::size_t>(kept_var_[v])];
  }
  for (std::size_t r = 0; r < kept_row_.size(); ++r) {
    g_l[r] = gl[static_cast<std::size_t>(kept_row_[r])];
    g_u[r] = gu[static_cast<std::size_t>(kept_row_[r])];
  }
  for (int s : end_) {
    const Quadrature& q = quad_[static_cast<std::size_t>(s)];
    g_l[q.end_row] = g_u[q.end_row] = q.qf;
  }
}

void QuadratureReduction::initial_point(double* z) const {
  std::vector<double> zf(zf_.size());
  full_.initial_point(zf.data());
  for (std::size_t v = 0; v < kept_var_.size(); ++v) z[v] = zf[static_cast<std::size_t>(kept_var_[v])];
}

double QuadratureReduction::objective(const double* z) const {
  at(z, false);
  double J = full_.objective(zf_.data());  // its quadrature terms see 0
  for (const Quadrature& q : quad_) J += q.end_row >= 0 ? q.constant : q.weight * (q.q0 + increment(q));
  return J;
}

void QuadratureReduction::objective_gradient(const double* z, double* grad) const {
  at(z, true);
  full_.objective_gradient(zf_.data(), df_.data());
  for (std::size_t v = 0; v < kept_var_.size(); ++v) grad[v] = df_[static_cast<std::size_t>(kept_var_[v])];
  for (std::size_t s = 0; s < quad_.size(); ++s)
    for (const Term& t : qjac_[s]) grad[t.col] -= quad_[s].weight * jf_[static_cast<std::size_t>(t.entry)];
}

void QuadratureReduction::constraints(const double* z, double* g) const {
  at(z, false);
  for (std::size_t r = 0; r < kept_row_.size(); ++r) g[r] = gf_[static_cast<std::size_t>(kept_row_[r])];
  for (int s : end_) {
    const Quadrature& q = quad_[static_cast<std::size_t>(s)];
    g[q.end_row] = q.q0 + increment(q);
  }
}

void QuadratureReduction::jacobian_values(const double* z, double* values) const {
  at(z, true);
  for (std::size_t e = 0; e < jkept_.size(); ++e) values[e] = jf_[static_cast<std::size_t>(jkept_[e])];
  std::fill(values + jkept_.size(), values + jr_.size(), 0.0);
  for (int s : end_)
    for (const Term& t : qjac_[static_cast<std::size_t>(s)]) values[t.slot] -= jf_[static_cast<std::size_t>(t.entry)];
}

void QuadratureReduction::hessian_values(const double* z, double sigma, const double* lambda, double* values) const {
  at(z, false);
  std::fill(lf_.begin(), lf_.end(), 0.0);  // the Hermite rows of the quadratures stay 0
  for (std::size_t r = 0; r < kept_row_.size(); ++r) lf_[static_cast<std::size_t>(kept_row_[r])] = lambda[r];
  for (const Quadrature& q : quad_) {
    const double w = -(sigma * q.weight + (q.end_row >= 0 ? lambda[q.end_row] : 0.0));
    for (int r : q.simpson_rows) lf_[static_cast<std::size_t>(r)] = w;
  }
  full_.hessian_values(zf_.data(), sigma, lf_.data(), hf_.data());
  for (std::size_t e = 0; e < hkept_.size(); ++e) values[e] = hf_[static_cast<std::size_t>(hkept_[e])];
}

void QuadratureReduction::initial_multipliers(double* z_l, double* z_u, double* lambda) const {
  std::vector<double> zl(zf_.size()), zu(zf_.size()), l(gf_.size());
  full_.initial_multipliers(zl.data(), zu.data(), l.data());
  for (std::size_t v = 0; v < kept_var_.size(); ++v) {
    z_l[v] = zl[static_cast<std::size_t>(kept_var_[v])];
    z_u[v] = zu[static_cast<std::size_t>(kept_var_[v])];
  }
  for (std::size_t r = 0; r < kept_row_.size(); ++r) lambda[r] = l[static_cast<std::size_t>(kept_row_[r])];
  // At a solution every Simpson multiplier of the quadrature is -(w + lambda_end): take their mean.
  for (int s : end_) {
    const Quadrature& q = quad_[static_cast<std::size_t>(s)];
    double mean = 0;
    for (int r : q.simpson_rows) mean += l[static_cast<std::size_t>(r)];
    mean /= static_cast<double>(q.simpson_rows.size());
    lambda[q.end_row] = -mean - q.weight;
  }
}

bool QuadratureReduction::stages(std::vector<int>& var_stage, std::vector<int>& con_stage) const {
  int middle = -1;
  return reduce_stages(var_stage, con_stage, middle, false);
}

bool QuadratureReduction::split_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle) const {
  return reduce_stages(var_stage, con_stage, middle, true);
}

bool QuadratureReduction::reduce_stages(std::vector<int>& var_stage, std::vector<int>& con_stage, int& middle,
                                        bool split) const {
  std::vector<int> vs, cs;
  middle = -1;
  if (!(split ? full_.split_stages(vs, cs, middle) : full_.stages(vs, cs))) return false;
  var_stage.resize(kept_var_.size());
  con_stage.assign(kept_row_.size() + end_.size(), -1);
  for (std::size_t v = 0; v < kept_var_.size(); ++v) var_stage[v] = vs[static_cast<std::size_t>(kept_var_[v])];
  for (std::size_t r = 0; r < kept_row_.size(); ++r) con_stage[r] = cs[static_cast<std::size_t>(kept_row_[r])];
  return true;
}

NlpSolution QuadratureReduction::expand(const NlpSolution& red) const {
  NlpSolution out;
  if (red.empty()) return out;
  const std::size_t n = kept_var_.size(), m = kept_row_.size() + end_.size();
  if (red.z.size() != n || red.z_l.size() != n || red.z_u.size() != n || red.lambda.size() != m)
    throw InvalidParameter("solution", "does not fit the reduced problem");
  at(red.z.data(), false);
  out.z = zf_;
  out.z_l.assign(zf_.size(), 0.0), out.z_u.assign(zf_.size(), 0.0), out.lambda.assign(gf_.size(), 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    const auto f = static_cast<std::size_t>(kept_var_[v]);
    out.z_l[f] = red.z_l[v], out.z_u[f] = red.z_u[v];
  }
  for (std::size_t r = 0; r < kept_row_.size(); ++r) out.lambda[static_cast<std::size_t>(kept_row_[r])] = red.lambda[r];
  const int N = full_.intervals();
  for (const Quadrature& q : quad_) {
    // Node values from the Simpson rows (each is -q_j with the state at 0), then midpoints from
    // the Hermite rows (each is -h_j/8 (Fa - Fb) there).
    // A given final value is kept exactly, as the full problem's fixed variable is: the end row's
    // residual (within Ipopt's tolerance) then sits in the last Simpson defect, as it would there.
    double x = q.q0;
    out.z[static_cast<std::size_t>(full_.ix(0) + q.state)] = x;
    for (int k = 0; k < N; ++k) {
      x -= gf_[static_cast<std::size_t>(q.simpson_rows[static_cast<std::size_t>(k)])];
      out.z[static_cast<std::size_t>(full_.ix(k + 1) + q.state)] = k + 1 == N && q.end_row >= 0 ? q.qf : x;
    }
    for (int k = 0; k < N && !q.hermite_rows.empty(); ++k)
      out.z[static_cast<std::size_t>(full_.im(k) + q.state)] =
          0.5 * (out.z[static_cast<std::size_t>(full_.ix(k) + q.state)] + out.z[static_cast<std::size_t>(full_.ix(k + 1) + q.state)]) -
          gf_[static_cast<std::size_t>(q.hermite_rows[static_cast<std::size_t>(k)])];
    const double lam = -(q.weight + (q.end_row >= 0 ? red.lambda[static_cast<std::size_t>(q.end_row)] : 0.0));
    for (int r : q.simpson_rows) out.lambda[static_cast<std::size_t>(r)] = lam;
  }
  return out;
}

}  // namespace lunarsite
