// The maximum-downrange solve against independent truth: the converged reference of
// the errata, forward simulation, a bang-bang problem with an analytic answer, and
// typed outcomes for bad parameters and for too little fuel.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>

#include "lunarsite/collocation/mesh_refinement.hpp"
#include "lunarsite/units.hpp"
#include "lunarsite/collocation/ocp_solver.hpp"
#include "lunarsite/errors.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/bearing_reach.hpp"
#include "lunarsite/dynamics.hpp"
#include "lunarsite/report.hpp"
#include "lunarsite/simulate.hpp"
#include "kkt_cores.hpp"

using namespace lunarsite;
namespace {
// Minimum-time double integrator: xdot = v, vdot = u, |u| <= 1, (0,0) -> (1,0).
// Bang-bang: u = +1 on [0, 1], -1 on [1, 2]; tf = 2.
class DoubleIntegrator final : public DynamicsModel {
 public:
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void f(const double* x, const double* u, double* o) const override { o[0] = x[1], o[1] = u[0]; }
  void jacobian(const double*, const double*, Eigen::Ref<Eigen::MatrixXd> J) const override {
    J.setZero();
    J(0, 1) = 1, J(1, 2) = 1;
  }
  void hessian(const double*, const double*, const double*, Eigen::Ref<Eigen::MatrixXd> H) const override { H.setZero(); }
  std::vector<std::pair<int, int>> jacobian_pattern() const override { return {{0, 1}, {1, 2}}; }
  std::vector<std::pair<int, int>> hessian_pattern() const override { return {}; }
};

// Budgets that no test machine reaches (sanitizer builds are several times slower): the
// figures below must not depend on the machine's speed.
ReachOptions generous() {
  ReachOptions o;
  o.solve.time_limit = 1e4;
  o.solve.ipopt.max_wall_time = 1e4;
  return o;
}
// One solve serves every check of the default problem (ctest runs each TEST in its own process).
const ReachResult& default_solution() {
  static const ReachResult r = solve_reach(VehicleParams{}, generous());
  return r;
}
void check_converged_optimum(const ReachResult& r);
void check_forward_simulation(const ReachResult& r);
void check_end_conditions_and_bounds(const ReachResult& r);
void check_bang_off_bang(const ReachResult& r);
// Minimum time from (0, 0) to (1, 0) with |u| <= 1.
OcpSpec double_integrator_spec() {
  OcpSpec s;
  s.x_lo = Eigen::Vector2d(-INFINITY, -INFINITY), s.x_hi = Eigen::Vector2d(INFINITY, INFINITY);
  s.u_lo = Eigen::VectorXd::Constant(1, -1.0), s.u_hi = Eigen::VectorXd::Constant(1, 1.0);
  s.x0 = Eigen::Vector2d(0, 0), s.xf = Eigen::Vector2d(1, 0);
  s.tf_lo = 0.1, s.tf_hi = 10, s.tf_weight = 1.0;
  s.final_weight = Eigen::Vector2d::Zero();
  s.x_scale = Eigen::Vector2d(1, 1), s.u_scale = Eigen::VectorXd::Constant(1, 1.0), s.t_scale = 1;
  return s;
}
// Double-integrator starting point: x along the normalised mesh, everything else 0, tf = 3.
std::vector<double> straight_line_guess(const HermiteSimpson& hs) {
  std::vector<double> z(static_cast<std::size_t>(hs.num_variables()), 0.0);
  for (int k = 0; k <= hs.intervals(); ++k) z[static_cast<std::size_t>(hs.ix(k))] = hs.mesh()[static_cast<std::size_t>(k)];
  z[static_cast<std::size_t>(hs.itf())] = 3.0;
  return z;
}
// Reference optimum (errata: CasADi switch-time solution, checked by forward simulation).
constexpr double kXmaxAbs162 = 10920.5;
}  // namespace

TEST(MinimumTimeDoubleIntegrator, BangBangAnswerToAnalyticValue) {
  const DoubleIntegrator m;
  const OcpSpec s = double_integrator_spec();
  OcpSolveOptions o;
  o.mesh.initial_intervals = 10;
  o.mesh.min_interval = 1e-6;
  const OcpSolveResult r = solve_ocp(m, s, straight_line_guess, o);
  ASSERT_EQ(r.outcome, OcpSolveResult::Outcome::kConverged) << r.solver_message;
  EXPECT_NEAR(r.trajectory.final_time(), 2.0, 1e-6);
  // Switch at t = 1: full positive before, full negative after.
  EXPECT_NEAR(r.trajectory.control(0.5)[0], 1.0, 1e-6);
  EXPECT_NEAR(r.trajectory.control(1.5)[0], -1.0, 1e-6);
  // Peak velocity at the switch. The objective is only second-order sensitive to how sharply
  // the control switches, so at Ipopt's tolerance the switch is smeared over ~0.02 s.
  EXPECT_NEAR(r.trajectory.state(1.0)[1], 1.0, 5e-4);
  EXPECT_NEAR(r.trajectory.state(2.0)[0], 1.0, 1e-9);
}

// A phase break at a free switch time: the break starts at t = 0.9 (a mesh point at 0.3 of
// tf = 3) and the NLP moves it onto the switch. With the control constant on each side, the
// collocation is exact: three intervals give the analytic answer to solver tolerance.
TEST(MinimumTimeDoubleIntegrator, FreeSwitchTimeLandsOnTheSwitchWithThreeIntervals) {
  const DoubleIntegrator m;
  const OcpSpec s = double_integrator_spec();
  HermiteSimpson hs(m, s, {0.0, 0.3, 0.7, 1.0}, {0.3});
  ASSERT_EQ(hs.phases(), 2);
  std::vector<double> z(static_cast<std::size_t>(hs.num_variables()), 0.0);
  for (int k = 0; k <= hs.intervals(); ++k) z[static_cast<std::size_t>(hs.ix(k))] = hs.mesh()[static_cast<std::size_t>(k)];
  z[static_cast<std::size_t>(hs.itf())] = 3.0;
  z[static_cast<std::size_t>(hs.ibreak(0))] = 0.9;
  hs.set_initial_point(z);
  IpoptOptions io;
  io.tol = 1e-10;
  const NlpResult nr = solve_with_ipopt(hs, io);
  ASSERT_EQ(nr.status, NlpStatus::kSolved) << nr.solver_message;
  const CollocatedTrajectory tr = hs.trajectory(nr.solution.z);
  EXPECT_NEAR(tr.final_time(), 2.0, 1e-8);
  EXPECT_NEAR(tr.node_times()[1], 1.0, 1e-7);  // the break, on the switch
  EXPECT_TRUE(tr.control_jumps_at(1));
  const double tb = tr.node_times()[1];
  EXPECT_NEAR(tr.control_before(tb)[0], 1.0, 1e-7);  // left and right limits at the break
  EXPECT_NEAR(tr.control(tb)[0], -1.0, 1e-7);
  EXPECT_NEAR(tr.state(1.0)[1], 1.0, 1e-7);  // peak velocity, exactly at the switch
  EXPECT_NEAR(tr.state(0.5)[0], 0.125, 1e-7);
  EXPECT_NEAR(tr.state(2.0)[0], 1.0, 1e-9);
  EXPECT_LT(interval_errors(m, tr)[0] + interval_errors(m, tr)[1] + interval_errors(m, tr)[2], 1e-7);
}

TEST(IpoptOptionsReachIpopt, AnInvalidOrderingIsRefusedNotIgnored) {
  const DoubleIntegrator m;
  HermiteSimpson hs(m, double_integrator_spec(), {0.0, 0.5, 1.0});
  IpoptOptions io;
  io.mumps_pivot_order = 99;
  testing::internal::CaptureStdout();
  const NlpResult nr = solve_with_ipopt(hs, io);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");  // refused before Ipopt could print it
  EXPECT_EQ(nr.status, NlpStatus::kFailed);
  EXPECT_NE(nr.solver_message.find("mumps_pivot_order = 99: out of its range"), std::string::npos) << nr.solver_message;
  io.mumps_pivot_order = 0;  // AMD: a valid choice solves
  EXPECT_EQ(solve_with_ipopt(hs, io).status, NlpStatus::kSolved);
}

// IpoptOptions::extra: each option is set as Ipopt registered it (a real given as "100" too), and
// one Ipopt does not have, or a value it would refuse, ends the solve kFailed naming the option,
// with nothing printed: Ipopt prints its complaint about a refused value on stdout, then keeps its
// default. The same for IpoptOptions' own fields.
TEST(IpoptOptionsReachIpopt, ExtraOptionsAreSetByTheirTypeAndRefusedSilently) {
  const DoubleIntegrator m;
  HermiteSimpson hs(m, double_integrator_spec(), {0.0, 0.5, 1.0});
  auto solve = [&](std::vector<std::pair<std::string, std::string>> extra, std::string* printed,
                   const std::function<void(IpoptOptions&)>& edit = nullptr) {
    IpoptOptions io;
    if (edit) edit(io);
    io.extra = std::move(extra);
    testing::internal::CaptureStdout();
    const NlpResult r = solve_with_ipopt(hs, io);
    *printed = testing::internal::GetCapturedStdout();
    return r;
  };
  std::string printed;
  const NlpResult ok =
      solve({{"barrier_tol_factor", "100"}, {"max_soc", "2"}, {"alpha_for_y", "full"}, {"mu_min", "1e-12"}}, &printed);
  EXPECT_EQ(ok.status, NlpStatus::kSolved) << ok.solver_message;
  EXPECT_EQ(printed, "");
  const struct {
    const char* name;
    const char* value;
    const char* why;
  } bad[] = {{"no_such_option", "1", "no such option"},
             {"max_soc", "2.5", "takes an integer"},
             {"max_soc", "-1", "out of its range"},
             {"barrier_tol_factor", "fast", "takes a real number"},
             {"barrier_tol_factor", "-1", "out of its range"},
             {"alpha_for_y", "sideways", "not one of its values"}};
  for (const auto& b : bad) {
    const NlpResult r = solve({{b.name, b.value}}, &printed);
    EXPECT_EQ(r.status, NlpStatus::kFailed) << b.name << " = " << b.value;
    EXPECT_NE(r.solver_message.find(std::string("option ") + b.name + " = " + b.value + ": "), std::string::npos)
        << r.solver_message;
    EXPECT_NE(r.solver_message.find(b.why), std::string::npos) << r.solver_message;
    EXPECT_EQ(printed, "") << b.name << " = " << b.value;
  }
  const NlpResult strategy = solve({}, &printed, [](IpoptOptions& io) { io.mu_strategy = "fast"; });
  EXPECT_EQ(strategy.status, NlpStatus::kFailed);
  EXPECT_NE(strategy.solver_message.find("mu_strategy = fast: not one of its values"), std::string::npos)
      << strategy.solver_message;
  EXPECT_EQ(printed, "");
  const NlpResult tol = solve({}, &printed, [](IpoptOptions& io) { io.tol = -1; });
  EXPECT_EQ(tol.status, NlpStatus::kFailed);
  EXPECT_NE(tol.solver_message.find("tol = -1: out of its range"), std::string::npos) << tol.solver_message;
  EXPECT_EQ(printed, "");
}

// An ipopt.opt in the working directory changes no solve: Ipopt reads one there by default.
// Named by extra "option_file_name", a file is read.
TEST(IpoptOptionsReachIpopt, AnOptionsFileInTheWorkingDirectoryIsReadOnlyWhenNamed) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lunarsite-ipopt-opt-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 0\n";
  const fs::path before = fs::current_path();
  struct Back {
    fs::path to, made;
    ~Back() {
      fs::current_path(to);
      fs::remove_all(made);
    }
  } back{before, dir};
  fs::current_path(dir);
  const DoubleIntegrator m;
  HermiteSimpson hs(m, double_integrator_spec(), {0.0, 0.5, 1.0});
  IpoptOptions io;
  const NlpResult plain = solve_with_ipopt(hs, io);
  EXPECT_EQ(plain.status, NlpStatus::kSolved) << plain.solver_message;
  EXPECT_GT(plain.iterations, 0);
  io.extra = {{"option_file_name", (dir / "ipopt.opt").string()}};
  testing::internal::CaptureStdout();
  const NlpResult named = solve_with_ipopt(hs, io);
  testing::internal::GetCapturedStdout();  // Ipopt names the file it reads
  EXPECT_EQ(named.status, NlpStatus::kIterationLimit) << named.solver_message;
}

TEST(MinimumTimeDoubleIntegrator, MeshBudgetReturnsTheBestSolutionWithTheReason) {
  const DoubleIntegrator m;
  const OcpSpec s = double_integrator_spec();
  OcpSolveOptions o;
  o.mesh.initial_intervals = 7;  // no node at the switch
  o.mesh.min_interval = 1e-9;
  o.mesh.max_refinements = 2;
  const auto guess = [](const HermiteSimpson& hs) {
    std::vector<double> z(static_cast<std::size_t>(hs.num_variables()), 0.0);
    z.back() = 3.0;
    return z;
  };
  const OcpSolveResult r = solve_ocp(m, s, guess, o);
  ASSERT_EQ(r.outcome, OcpSolveResult::Outcome::kMeshBudget);
  // The estimate is within the tolerance (the dynamics are polynomial); the switch kept it open,
  // and the reason says so.
  EXPECT_LE(r.error_estimate, o.mesh.tolerance);
  EXPECT_EQ(r.stop_reason,
            "max_refinements reached with the estimate within the tolerance but the control switches not resolved");
  ASSERT_TRUE(r.has_solution());
  EXPECT_EQ(r.history.size(), 3u);
  {  // Above a tolerance it cannot meet, the budget alone.
    OcpSolveOptions tight = o;
    tight.mesh.tolerance = 1e-300;
    const OcpSolveResult t = solve_ocp(m, s, guess, tight);
    ASSERT_EQ(t.outcome, OcpSolveResult::Outcome::kMeshBudget);
    EXPECT_EQ(t.stop_reason, "max_refinements reached");
  }
  double best = INFINITY;
  for (const auto& h : r.history) best = std::min(best, h.max_error);
  EXPECT_EQ(r.error_estimate, best);  // the solution kept is the one with the lowest estimate
  EXPECT_NEAR(r.trajectory.final_time(), 2.0, 1e-2);
}

// Primal-dual warm start. The speed-limited double integrator (v <= 0.8) has a state-
// constrained arc and bang arcs, so constraint, control-bound and state-bound multipliers
// are all nonzero: accelerate to 0.8 by t = 0.8, cruise to t = 1.25, brake; tf = 2.05.
namespace {
OcpSpec speed_limited_spec() {
  OcpSpec s = double_integrator_spec();
  s.x_hi[1] = 0.8;
  return s;
}
std::vector<double> uniform_mesh(int n) {
  std::vector<double> m(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) m[static_cast<std::size_t>(k)] = static_cast<double>(k) / n;
  m.back() = 1.0;
  return m;
}
// Solved cold on a uniform mesh of n intervals.
NlpSolution solve_cold(HermiteSimpson& hs) {
  hs.set_initial_point(straight_line_guess(hs));
  IpoptOptions io;
  io.tol = 1e-10;
  const NlpResult r = solve_with_ipopt(hs, io);
  EXPECT_EQ(r.status, NlpStatus::kSolved);
  return r.solution;
}
struct Multipliers {
  std::vector<double> zl, zu, lambda;
};
Multipliers starting_multipliers(const HermiteSimpson& hs) {
  Multipliers m;
  m.zl.resize(static_cast<std::size_t>(hs.num_variables()));
  m.zu.resize(m.zl.size());
  m.lambda.resize(static_cast<std::size_t>(hs.num_constraints()));
  hs.initial_multipliers(m.zl.data(), m.zu.data(), m.lambda.data());
  return m;
}
// From its own primal-dual solution (already set as the starting point), Ipopt has nothing
// left to do: solved in at most 3 iterations.
void expect_restarts_solved(HermiteSimpson& hs) {
  IpoptOptions io;
  io.tol = 1e-10;
  io.warm_start = true, io.warm_mu_init = 1e-10;
  const NlpResult nr = solve_with_ipopt(hs, io);
  ASSERT_EQ(nr.status, NlpStatus::kSolved);
  EXPECT_LE(nr.iterations, 3);
}
double max_abs(const std::vector<double>& v) {
  double a = 0;
  for (double x : v) a = std::max(a, std::abs(x));
  return a;
}
}  // namespace

TEST(PrimalDualWarmStart, MultipliersMapBackExactlyOnTheSameMesh) {
  const DoubleIntegrator m;
  const OcpSpec s = speed_limited_spec();
  HermiteSimpson a(m, s, uniform_mesh(9));
  const NlpSolution sa = solve_cold(a);
  ASSERT_NEAR(a.trajectory(sa.z).final_time(), 2.05, 2e-2);
  ASSERT_GT(max_abs(sa.z_u), 1e-3);  // the speed limit and u <= 1 are active
  HermiteSimpson b(m, s, uniform_mesh(9));
  EXPECT_FALSE(b.has_initial_multipliers());
  b.set_initial_guess(a.trajectory(sa.z), nullptr);
  EXPECT_FALSE(b.has_initial_multipliers());  // a primal guess carries none
  const CollocationDuals d = a.duals(sa);
  b.set_initial_guess(a.trajectory(sa.z), &d);
  ASSERT_TRUE(b.has_initial_multipliers());
  const Multipliers mb = starting_multipliers(b);
  for (std::size_t r = 0; r < mb.lambda.size(); ++r)
    EXPECT_NEAR(mb.lambda[r], sa.lambda[r], 1e-9 * (1 + std::abs(sa.lambda[r]))) << "row " << r;
  // Bound multipliers come back net (z_u - z_l) on every variable that is not fixed.
  std::vector<double> zl(mb.zl.size()), zu(mb.zl.size()), gl(mb.lambda.size()), gu(mb.lambda.size());
  a.bounds(zl.data(), zu.data(), gl.data(), gu.data());
  for (std::size_t v = 0; v + 1 < mb.zl.size(); ++v) {  // tf last: never at a bound here
    if (zl[v] == zu[v]) continue;
    const double want = sa.z_u[v] - sa.z_l[v];
    EXPECT_NEAR(mb.zu[v] - mb.zl[v], want, 1e-9 * (1 + std::abs(want))) << "variable " << v;
    EXPECT_GE(std::min(mb.zl[v], mb.zu[v]), 0.0);
  }
  // Multipliers of another model or a damaged mesh are refused, not read out of range.
  CollocationDuals wrong = d;
  wrong.u_start.conservativeResize(2, Eigen::NoChange);
  EXPECT_THROW(b.set_initial_guess(a.trajectory(sa.z), &wrong), InvalidParameter);
  wrong = d;
  wrong.t[3] = wrong.t[2];
  EXPECT_THROW(b.set_initial_guess(a.trajectory(sa.z), &wrong), InvalidParameter);
  b.set_initial_guess(a.trajectory(sa.z), &d);
  // From its own primal-dual solution, Ipopt has nothing left to do.
  expect_restarts_solved(b);
}

namespace {
// The two forms' solutions of one problem on one mesh: the same trajectory.
void expect_same_trajectory(const CollocatedTrajectory& ta, const CollocatedTrajectory& tc) {
  EXPECT_NEAR(tc.final_time(), ta.final_time(), 1e-8);
  EXPECT_LT((tc.node_states() - ta.node_states()).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((tc.midpoint_states() - ta.midpoint_states()).cwiseAbs().maxCoeff(), 1e-7);
}
// Each form restarts from the other's primal-dual solution (ta, da: separated; tc, dc: compressed).
void expect_restarts_from_each_other(const DynamicsModel& m, const OcpSpec& s, const CollocatedTrajectory& ta,
                                     const CollocationDuals& da, const CollocatedTrajectory& tc,
                                     const CollocationDuals& dc) {
  HermiteSimpson sep2(m, s, uniform_mesh(9), {}, HermiteSimpsonForm::kSeparated);
  sep2.set_initial_guess(tc, &dc);
  expect_restarts_solved(sep2);
  HermiteSimpson cmp2(m, s, uniform_mesh(9), {}, HermiteSimpsonForm::kCompressed);
  cmp2.set_initial_guess(ta, &da);
  expect_restarts_solved(cmp2);
}
}  // namespace

// The compressed form is the separated one with the midpoint states eliminated: the same
// solution, the Simpson multipliers equal, the midpoint-bound rows' multipliers equal to the
// separated form's midpoint bound multipliers, and duals that carry from either form to the other.
TEST(CompressedForm, SameSolutionAndMultipliersAsTheSeparatedForm) {
  const DoubleIntegrator m;
  const OcpSpec s = speed_limited_spec();
  HermiteSimpson sep(m, s, uniform_mesh(9), {}, HermiteSimpsonForm::kSeparated);
  HermiteSimpson cmp(m, s, uniform_mesh(9), {}, HermiteSimpsonForm::kCompressed);
  ASSERT_EQ(cmp.midpoint_bounded_states(), std::vector<int>({1}));  // the speed limit
  EXPECT_EQ(cmp.num_variables(), sep.num_variables() - 9 * 2);
  EXPECT_EQ(cmp.num_constraints(), sep.num_constraints() - 9 * 2 + 9);
  const NlpSolution a = solve_cold(sep);
  const NlpSolution c = solve_cold(cmp);
  const CollocatedTrajectory ta = sep.trajectory(a.z), tc = cmp.trajectory(c.z);
  expect_same_trajectory(ta, tc);
  const double lmax = max_abs(a.lambda);
  for (int k = 0; k < 9; ++k) {
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(c.lambda[static_cast<std::size_t>(cmp.row_simpson(k) + i)],
                  a.lambda[static_cast<std::size_t>(sep.row_simpson(k) + i)], 1e-6 * lmax) << "interval " << k;
    const auto v = static_cast<std::size_t>(sep.im(k) + 1);
    EXPECT_NEAR(c.lambda[static_cast<std::size_t>(cmp.row_midpoint_bounds(k))], a.z_u[v] - a.z_l[v], 1e-6 * lmax)
        << "interval " << k;
  }
  // Duals of the compressed solve rebuild the separated form's Hermite multipliers, and each
  // form restarts from the other's primal-dual solution in a few iterations.
  const CollocationDuals dc = cmp.duals(c), da = sep.duals(a);
  EXPECT_LT((dc.hermite - da.hermite).cwiseAbs().maxCoeff(), 1e-5 * (1 + da.hermite.cwiseAbs().maxCoeff()));
  EXPECT_LT((dc.x_mid - da.x_mid).cwiseAbs().maxCoeff(), 1e-5 * (1 + da.x_mid.cwiseAbs().maxCoeff()));
  expect_restarts_from_each_other(m, s, ta, da, tc, dc);
}

// End to end on the lander: the refined reach in the compressed form lands on the separated
// form's answer, with the structured KKT solver in every round.
TEST(CompressedForm, RefinedReachMatchesTheSeparatedForm) {
  VehicleParams p;
  ReachOptions o;
  o.simulate = true;
  const ReachResult a = solve_reach(p, o);
  o.solve.form = HermiteSimpsonForm::kCompressed;
  const ReachResult c = solve_reach(p, o);
  ASSERT_EQ(a.status, ReachStatus::kConverged) << a.reason;
  ASSERT_EQ(c.status, ReachStatus::kConverged) << c.reason;
  EXPECT_NEAR(c.x_max, a.x_max, 1e-7 * a.x_max);
  EXPECT_NEAR(c.x_max, 10920.5, 1e-4 * 10920.5);
  for (const MeshIteration& it : c.history) {
    EXPECT_EQ(it.linear_solver, "structured");
    EXPECT_EQ(it.mumps_factorizations, 0) << it.kkt_note;
  }
}

// The speed limit as a nonlinear path constraint instead of a bound, v^2 <= 0.64: the same
// minimum time, and its multipliers map back exactly on the same mesh and restart the solve.
namespace {
class SpeedSquared final : public StateConstraint {
 public:
  int size() const override { return 1; }
  Eigen::VectorXd lower() const override { return Eigen::VectorXd::Constant(1, -INFINITY); }
  Eigen::VectorXd upper() const override { return Eigen::VectorXd::Constant(1, 0.64); }
  void eval(const double* x, double* c) const override { c[0] = x[1] * x[1]; }
  void jacobian(const double* x, Eigen::Ref<Eigen::MatrixXd> J) const override { J.setZero(), J(0, 1) = 2 * x[1]; }
  void hessian(const double*, const double* w, Eigen::Ref<Eigen::MatrixXd> H) const override { H.setZero(), H(1, 1) = 2 * w[0]; }
  std::vector<std::pair<int, int>> jacobian_pattern() const override { return {{0, 1}}; }
  std::vector<std::pair<int, int>> hessian_pattern() const override { return {{1, 1}}; }
};
}  // namespace

TEST(PrimalDualWarmStart, PathConstraintMultipliersMapBackOnTheSameMesh) {
  const DoubleIntegrator m;
  OcpSpec s = double_integrator_spec();
  s.path = std::make_shared<SpeedSquared>();
  HermiteSimpson a(m, s, uniform_mesh(9));
  const NlpSolution sa = solve_cold(a);
  HermiteSimpson bounded(m, speed_limited_spec(), uniform_mesh(9));
  const NlpSolution sb = solve_cold(bounded);
  EXPECT_NEAR(a.trajectory(sa.z).final_time(), bounded.trajectory(sb.z).final_time(), 1e-7);
  double active = 0;
  for (int k = 0; k < 9; ++k) active = std::max(active, std::abs(sa.lambda[static_cast<std::size_t>(a.row_path_mid(k))]));
  ASSERT_GT(active, 1e-3);  // the constraint binds
  const CollocationDuals d = a.duals(sa);
  ASSERT_EQ(d.path_node.cols(), 10);
  HermiteSimpson b(m, s, uniform_mesh(9));
  b.set_initial_guess(a.trajectory(sa.z), &d);
  const Multipliers mb = starting_multipliers(b);
  for (std::size_t r = 0; r < mb.lambda.size(); ++r)
    EXPECT_NEAR(mb.lambda[r], sa.lambda[r], 1e-9 * (1 + std::abs(sa.lambda[r]))) << "row " << r;
  expect_restarts_solved(b);
}

// The compressed form with a path constraint: the rows c(Xm_k) at the eliminated midpoints give
// the separated form's solution and path multipliers, its duals rebuild the separated form's
// Hermite multipliers (which the path rows enter through stationarity in Xm_k), and each form
// restarts from the other's primal-dual solution.
TEST(CompressedForm, PathConstraintsGiveTheSeparatedFormsSolutionAndMultipliers) {
  const DoubleIntegrator m;
  OcpSpec s = double_integrator_spec();
  s.path = std::make_shared<SpeedSquared>();
  HermiteSimpson sep(m, s, uniform_mesh(9), {}, HermiteSimpsonForm::kSeparated);
  HermiteSimpson cmp(m, s, uniform_mesh(9), {}, HermiteSimpsonForm::kCompressed);
  EXPECT_EQ(cmp.num_constraints(), sep.num_constraints() - 9 * 2);  // no Hermite rows, no midpoint bounds
  const NlpSolution a = solve_cold(sep);
  const NlpSolution c = solve_cold(cmp);
  const CollocatedTrajectory ta = sep.trajectory(a.z), tc = cmp.trajectory(c.z);
  expect_same_trajectory(ta, tc);
  const double lmax = max_abs(a.lambda);
  double active = 0;
  for (int k = 0; k < 9; ++k) {
    const double la = a.lambda[static_cast<std::size_t>(sep.row_path_mid(k))];
    active = std::max(active, std::abs(la));
    EXPECT_NEAR(c.lambda[static_cast<std::size_t>(cmp.row_path_mid(k))], la, 1e-6 * lmax) << "interval " << k;
  }
  ASSERT_GT(active, 1e-3);  // the constraint binds at the midpoints
  const CollocationDuals dc = cmp.duals(c), da = sep.duals(a);
  EXPECT_LT((dc.hermite - da.hermite).cwiseAbs().maxCoeff(), 1e-5 * (1 + da.hermite.cwiseAbs().maxCoeff()));
  EXPECT_LT((dc.path_mid - da.path_mid).cwiseAbs().maxCoeff(), 1e-5 * (1 + da.path_mid.cwiseAbs().maxCoeff()));
  expect_restarts_from_each_other(m, s, ta, da, tc, dc);
}

// Duals are stored unscaled, so they carry over to the same problem with other scales: the
// mapped multipliers are what a cold solve of the rescaled NLP finds.
TEST(PrimalDualWarmStart, MultipliersCarryOverToOtherScales) {
  const DoubleIntegrator m;
  const OcpSpec s1 = speed_limited_spec();
  OcpSpec s2 = s1;
  s2.x_scale = Eigen::Vector2d(2.0, 0.5), s2.u_scale[0] = 4.0, s2.t_scale = 2.5;  // objective scale 2.5 too
  HermiteSimpson a(m, s1, uniform_mesh(9)), b(m, s2, uniform_mesh(9));
  const NlpSolution sa = solve_cold(a);
  const NlpSolution sb = solve_cold(b);
  const CollocationDuals d = a.duals(sa);
  HermiteSimpson c(m, s2, uniform_mesh(9));
  c.set_initial_guess(a.trajectory(sa.z), &d);
  const Multipliers mc = starting_multipliers(c);
  const double lmax = max_abs(sb.lambda);
  for (std::size_t r = 0; r < mc.lambda.size(); ++r) EXPECT_NEAR(mc.lambda[r], sb.lambda[r], 1e-6 * lmax) << "row " << r;
  std::vector<double> zb;
  for (std::size_t v = 0; v < mc.zl.size(); ++v) zb.push_back(sb.z_u[v] - sb.z_l[v]);
  for (int k = 0; k <= c.intervals(); ++k) {  // control bounds; the speed limit is not unique (see below)
    const auto v = static_cast<std::size_t>(c.iu(k));
    EXPECT_NEAR(mc.zu[v] - mc.zl[v], zb[v], 1e-6 * max_abs(zb)) << "control at node " << k;
  }
}

// On a finer mesh the mapped multipliers are the new solution's to within the mesh change:
// the Simpson ones (the costate) directly, the Hermite and bound ones scaled by the new
// quadrature weights. A density mapped without its weight would be off by the refinement
// factor 3.
TEST(PrimalDualWarmStart, MappedMultipliersApproximateTheFinerMeshSolution) {
  const DoubleIntegrator m;
  const OcpSpec s = speed_limited_spec();
  HermiteSimpson coarse(m, s, uniform_mesh(10));
  const NlpSolution sc = solve_cold(coarse);
  const CollocationDuals d = coarse.duals(sc);
  HermiteSimpson fine(m, s, uniform_mesh(30));
  fine.set_initial_guess(coarse.trajectory(sc.z), &d);
  const Multipliers start = starting_multipliers(fine);
  IpoptOptions io;
  io.tol = 1e-10;
  io.warm_start = true, io.warm_mu_init = 1e-8;
  const NlpResult warm = solve_with_ipopt(fine, io);
  ASSERT_EQ(warm.status, NlpStatus::kSolved);
  // Simpson rows: the costate (lambda_x constant, lambda_v piecewise linear).
  std::vector<double> dl;
  for (std::size_t r = 0; r < start.lambda.size(); ++r) dl.push_back(start.lambda[r] - warm.solution.lambda[r]);
  EXPECT_LT(max_abs(dl), 0.15 * max_abs(warm.solution.lambda));
  // Control bounds (u = +-1 on the bang arcs): the switching function, closely.
  auto net = [](const std::vector<double>& zl, const std::vector<double>& zu, int v) {
    return zu[static_cast<std::size_t>(v)] - zl[static_cast<std::size_t>(v)];
  };
  std::vector<double> du, uwant;
  for (int k = 0; k <= fine.intervals(); ++k) {
    uwant.push_back(net(warm.solution.z_l, warm.solution.z_u, fine.iu(k)));
    du.push_back(net(start.zl, start.zu, fine.iu(k)) - uwant.back());
  }
  EXPECT_GT(max_abs(uwant), 1e-2);
  EXPECT_LT(max_abs(du), 0.1 * max_abs(uwant));
  // The speed limit: state-bound multipliers of a collocated state constraint are not unique
  // from mesh to mesh (they sit on alternate nodes), so only where they are is checked: on
  // the cruise arc [0.8, 1.25] s, give or take one coarse interval.
  const CollocatedTrajectory tf = fine.trajectory(warm.solution.z);
  const double hc = 2.05 / 10;
  for (int k = 0; k < fine.intervals(); ++k) {
    const double tk = tf.node_times()[static_cast<std::size_t>(k)];
    const double tm = 0.5 * (tk + tf.node_times()[static_cast<std::size_t>(k) + 1]);
    for (const auto& [v, t] : {std::pair<int, double>{fine.ix(k) + 1, tk}, {fine.im(k) + 1, tm}}) {
      const double mv = net(start.zl, start.zu, v);
      EXPECT_GE(mv, -1e-12) << "the speed limit is an upper bound";
      if (mv > 1e-6) {
        EXPECT_GT(t, 0.8 - hc);
        EXPECT_LT(t, 1.25 + hc);
      }
    }
  }
  // And the warm start pays: fewer iterations than from the states and controls alone.
  HermiteSimpson primal(m, s, uniform_mesh(30));
  primal.set_initial_guess(coarse.trajectory(sc.z), nullptr);
  const NlpResult cold_duals = solve_with_ipopt(primal, io);
  ASSERT_EQ(cold_duals.status, NlpStatus::kSolved);
  EXPECT_LT(warm.iterations, cold_duals.iterations);
  EXPECT_NEAR(fine.trajectory(warm.solution.z).final_time(), primal.trajectory(cold_duals.solution.z).final_time(), 1e-8);
}

// End to end in the refinement loop: re-solves close to convergence start from the mapped
// multipliers, which saves iterations and changes nothing in the answer.
TEST(PrimalDualWarmStart, RefinementReachesTheSameAnswerInFewerIterations) {
  const DoubleIntegrator m;
  const OcpSpec s = double_integrator_spec();
  OcpSolveOptions o;
  o.mesh.initial_intervals = 9;  // no node at the switch
  o.mesh.min_interval = 1e-6;
  const OcpSolveResult dual = solve_ocp(m, s, straight_line_guess, o);
  o.mesh.warm_duals_below = 0;  // primal warm starts only
  const OcpSolveResult primal = solve_ocp(m, s, straight_line_guess, o);
  ASSERT_EQ(dual.outcome, OcpSolveResult::Outcome::kConverged) << dual.solver_message;
  ASSERT_EQ(primal.outcome, OcpSolveResult::Outcome::kConverged) << primal.solver_message;
  EXPECT_NEAR(dual.trajectory.final_time(), 2.0, 1e-6);
  EXPECT_NEAR(dual.trajectory.final_time(), primal.trajectory.final_time(), 1e-7);
  EXPECT_LT(dual.iterations, primal.iterations) << dual.iterations << " vs " << primal.iterations;
}

TEST(Reach, DefaultProblemMeetsEveryFigure) {
  const ReachResult& r = default_solution();
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  check_converged_optimum(r);
  check_forward_simulation(r);
  check_end_conditions_and_bounds(r);
  check_bang_off_bang(r);
}

namespace {
void check_converged_optimum(const ReachResult& r) {
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  EXPECT_NEAR(r.x_max / kXmaxAbs162, 1.0, 1e-4) << r.x_max;
  EXPECT_NEAR(r.tf, 267.4, 0.5);
  EXPECT_NEAR(r.fuel_used, 300.0, 1e-6);  // all the fuel is used
  EXPECT_LE(r.error_estimate, 1e-6);
}

void check_forward_simulation(const ReachResult& r) {
  ASSERT_TRUE(r.simulation);
  const SimulationCheck& s = *r.simulation;
  EXPECT_LT(std::abs(s.h_final), 1.0);
  EXPECT_LT(std::hypot(s.vx_final, s.vh_final), 0.1);
  EXPECT_LT(s.x_miss, 1.0);
  EXPECT_LT(std::abs(s.theta_final - lunarsite::units::kPi / 2), 1e-3);
  EXPECT_LT(std::abs(s.q_final), 1e-3);
  // Path constraints hold between the nodes too (no chatter, no excursion).
  EXPECT_GT(s.min_altitude, -1.0);
  EXPECT_LT(s.max_theta_violation, 1e-4);
  EXPECT_LT(s.max_q_violation, 1e-4);
  EXPECT_LT(s.max_mass_violation, 1e-3);
}

void check_end_conditions_and_bounds(const ReachResult& r) {
  const VehicleParams p;
  const auto& X = r.trajectory.node_states();
  const auto& Ua = r.trajectory.start_controls();
  const auto& Ub = r.trajectory.end_controls();
  const int N = r.trajectory.intervals();
  EXPECT_NEAR(X(1, N), 0.0, 1e-6);
  EXPECT_NEAR(X(2, N), 0.0, 1e-8);
  EXPECT_NEAR(X(3, N), 0.0, 1e-8);
  EXPECT_NEAR(X(5, N), lunarsite::units::kPi / 2, 1e-9);
  EXPECT_NEAR(X(6, N), 0.0, 1e-9);
  EXPECT_NEAR(X(1, 0), p.h0, 1e-6);
  EXPECT_NEAR(X(4, 0), p.m0, 1e-6);
  for (int k = 0; k <= N; ++k) {
    EXPECT_GE(X(1, k), -1e-6);
    EXPECT_GE(X(4, k), p.m_min - 1e-6);
    EXPECT_GE(X(5, k), p.theta_min - 1e-8);
    EXPECT_LE(X(5, k), p.theta_max + 1e-8);
    EXPECT_LE(std::abs(X(6, k)), p.q_max + 1e-8);
  }
  for (int k = 0; k < N; ++k)
    for (const Eigen::MatrixXd* U : {&Ua, &Ub}) {
      EXPECT_GE((*U)(0, k), -1e-6);
      EXPECT_LE((*U)(0, k), p.td_max + 1e-6);
      EXPECT_GE((*U)(1, k), -1e-6);
      EXPECT_LE((*U)(1, k), p.tatt_max + 1e-6);
    }
  // Evaluable at any time through the collocation polynomials: continuous at the nodes.
  const auto& t = r.trajectory.node_times();
  for (std::size_t k = 1; k + 1 < t.size(); k += 7) {
    const Eigen::VectorXd a = r.trajectory.state(t[k] - 1e-9), b = r.trajectory.state(t[k] + 1e-9);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4);
  }
}

void check_bang_off_bang(const ReachResult& r) {
  // Errata: off while pitching over (~4.7 s), full thrust to ~50 s, coast to ~216 s, full to touchdown.
  EXPECT_LT(r.trajectory.control(2.0)[0], 1.0);
  EXPECT_GT(r.trajectory.control(25.0)[0], 999.0);
  EXPECT_LT(r.trajectory.control(130.0)[0], 1.0);
  EXPECT_GT(r.trajectory.control(245.0)[0], 999.0);
}
}  // namespace

TEST(Reach, TighterToleranceChangesTheAnswerByLessThan1e5) {
  ReachOptions o = generous();
  o.solve.mesh.tolerance = 1e-7;
  const ReachResult fine = solve_reach(VehicleParams{}, o);
  ASSERT_EQ(fine.status, ReachStatus::kConverged) << fine.reason;
  EXPECT_NEAR(fine.x_max / default_solution().x_max, 1.0, 1e-5);
}

TEST(Reach, PaperReproductionSignedFuelAt1625) {
  const ReachResult r = solve_reach(VehicleParams::paper_reproduction(), generous());
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  EXPECT_NEAR(r.x_max, 11010.0, 10.0);
  ASSERT_TRUE(r.simulation);
  EXPECT_LT(std::abs(r.simulation->h_final), 1.0);
  EXPECT_LT(r.simulation->x_miss, 1.0);
}

TEST(Reach, TooLittleFuelIsATypedCannotLand) {
  VehicleParams p;
  p.m_min = 390;
  const ReachResult r = solve_reach(p);
  EXPECT_EQ(r.status, ReachStatus::kCannotLand);
  EXPECT_FALSE(has_solution(r.status));
  EXPECT_NE(r.reason.find("fuel exhausted"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.trajectory.empty());
}

TEST(Reach, FuelAboveTheImpulsiveBoundButStillTooLittle) {
  VehicleParams p;
  p.m_min = 180;  // 259 m/s of delta-v passes the impulsive bound of 255 m/s, gravity losses do not
  ReachOptions o;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = 20;
  const ReachResult r = solve_reach(p, o);
  EXPECT_FALSE(has_solution(r.status)) << to_string(r.status);
  EXPECT_TRUE(r.status == ReachStatus::kCannotLand || r.status == ReachStatus::kSolverFailure) << to_string(r.status);
}

// The public OCP of the reach: eq. (4) end conditions, eq. (5)-(7) bounds, objective -x(tf).
TEST(Reach, OcpSpecHoldsTheEndConditionsAndBounds) {
  VehicleParams p;
  p.h0 = 15e3, p.m_min = 150;
  const LanderModel model(p);
  const OcpSpec s = reach_ocp_spec(model);
  EXPECT_NO_THROW(s.validate(model));
  EXPECT_EQ(s.x0[LanderModel::kH], 15e3);
  EXPECT_EQ(s.x0[LanderModel::kM], p.m0);
  EXPECT_NEAR(s.x0[LanderModel::kTheta], lunarsite::units::kPi / 2, 1e-15);
  for (int i : {LanderModel::kH, LanderModel::kVx, LanderModel::kVh, LanderModel::kQ}) EXPECT_EQ(s.xf[i], 0.0);
  EXPECT_NEAR(s.xf[LanderModel::kTheta], lunarsite::units::kPi / 2, 1e-15);
  EXPECT_TRUE(std::isnan(s.xf[LanderModel::kX]) && std::isnan(s.xf[LanderModel::kM]));  // free
  EXPECT_EQ(s.x_lo[LanderModel::kM], 150.0);
  EXPECT_EQ(s.x_lo[LanderModel::kH], 0.0);
  EXPECT_EQ(s.x_hi[LanderModel::kQ], p.q_max);
  EXPECT_EQ(s.u_hi[0], p.td_max);
  EXPECT_EQ(s.final_weight[LanderModel::kX], -1.0);
  EXPECT_EQ(s.final_weight.cwiseAbs().sum(), 1.0);
}

// Re-planning from an earlier result: its mesh, trajectory and multipliers.
TEST(Reach, ReplanWithUnchangedDataTakesAFewIterations) {
  const ReachResult& base = default_solution();
  ASSERT_EQ(base.status, ReachStatus::kConverged);
  ASSERT_FALSE(base.duals.empty());
  const ReachResult again = solve_reach(VehicleParams{}, generous(), base);
  ASSERT_EQ(again.status, ReachStatus::kConverged) << again.reason;
  EXPECT_NEAR(again.x_max, base.x_max, 1e-8 * base.x_max);  // Ipopt re-converges to its tolerance
  EXPECT_EQ(again.intervals, base.intervals);
  EXPECT_LE(again.iterations, 10);
}

TEST(Reach, ReplanAfterAKilogramOfHoverFuelMatchesAColdSolve) {
  const ReachResult& base = default_solution();
  VehicleParams lighter;
  lighter.m0 = 399.0;
  const ReachResult warm = solve_reach(lighter, generous(), base);
  const ReachResult cold = solve_reach(lighter, generous());
  ASSERT_EQ(warm.status, ReachStatus::kConverged) << warm.reason;
  ASSERT_EQ(cold.status, ReachStatus::kConverged) << cold.reason;
  EXPECT_LT(warm.x_max, base.x_max - 10.0);  // less fuel, shorter reach
  EXPECT_NEAR(warm.x_max, cold.x_max, 1e-6 * cold.x_max);
  EXPECT_LT(warm.iterations, cold.iterations / 2);
  ASSERT_TRUE(warm.simulation.has_value());
  EXPECT_LT(std::abs(warm.simulation->h_final), 1.0);
  EXPECT_LT(warm.simulation->x_miss, 1.0);
}

TEST(Reach, ReplanFromAnUnusableResultIsRefused) {
  EXPECT_THROW(solve_reach(VehicleParams{}, generous(), ReachResult{}), InvalidParameter);
  VehicleParams signed_fuel;
  signed_fuel.attitude_fuel = AttitudeFuel::kSigned;  // two controls, not three
  ReachOptions quick = generous();
  quick.solve.mesh.refine = false, quick.solve.mesh.initial_intervals = 10;
  const ReachResult other = solve_reach(signed_fuel, quick);
  ASSERT_TRUE(has_solution(other.status)) << other.reason;
  EXPECT_THROW(solve_reach(VehicleParams{}, quick, other), InvalidParameter);
}

TEST(Reach, IdenticalRunToRun) {
  ReachOptions o = generous();
  o.solve.mesh.initial_intervals = 20;
  o.solve.mesh.max_refinements = 2;
  const ReachResult a = solve_reach(VehicleParams{}, o), b = solve_reach(VehicleParams{}, o);
  EXPECT_EQ(a.x_max, b.x_max);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.intervals, b.intervals);
}

TEST(Reach, BudgetsAreTypedOutcomes) {
  ReachOptions o;
  o.solve.ipopt.max_iter = 3;
  const ReachResult r = solve_reach(VehicleParams{}, o);
  EXPECT_EQ(r.status, ReachStatus::kIterationLimit);
  EXPECT_FALSE(has_solution(r.status));
}

// Mesh options out of range are refused with their field, before any solve: max_refinements -1
// ran as 0 (one mesh, ending mesh_budget_exhausted), stall_rounds 0 stopped at once, a jump
// tolerance of 0 split every interval with any control change until min_interval.
TEST(Reach, MeshOptionsOutOfRangeAreRefusedWithTheirField) {
  auto field = [](const ReachOptions& o) {
    try {
      solve_reach(VehicleParams{}, o);
    } catch (const InvalidParameter& e) {
      return e.field();
    }
    return std::string("solved");
  };
  ReachOptions o;
  o.solve.mesh.max_refinements = -1;
  EXPECT_EQ(field(o), "mesh.max_refinements");
  o = {}, o.solve.mesh.stall_rounds = 0;
  EXPECT_EQ(field(o), "mesh.stall_rounds");
  for (const double t : {0.0, -0.05, std::numeric_limits<double>::quiet_NaN()}) {
    o = {}, o.solve.mesh.jump_tolerance = t;
    EXPECT_EQ(field(o), "mesh.jump_tolerance") << t;
  }
  o = {}, o.solve.mesh.initial_intervals = 0;
  EXPECT_EQ(field(o), "mesh.initial_intervals");
  o = {}, o.solve.mesh.tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(field(o), "mesh.tolerance");
}

TEST(VehicleParams, ValidationNamesTheField) {
  auto field = [](VehicleParams p) {
    try {
      p.validate();
    } catch (const InvalidParameter& e) {
      return e.field();
    }
    return std::string("ok");
  };
  VehicleParams p;
  EXPECT_EQ(field(p), "ok");
  p = {}, p.m_min = 400;
  EXPECT_EQ(field(p), "m_min");
  p = {}, p.theta_min = 95 * lunarsite::units::kPi / 180;
  EXPECT_EQ(field(p), "theta_min");
  p = {}, p.theta_max = 85 * lunarsite::units::kPi / 180;
  EXPECT_EQ(field(p), "theta_max");
  p = {}, p.td_max = 0;
  EXPECT_EQ(field(p), "td_max");
  p = {}, p.isp = NAN;
  EXPECT_EQ(field(p), "isp");
  p = {}, p.g = INFINITY;
  EXPECT_EQ(field(p), "g");
  p = {}, p.izz = -1;
  EXPECT_EQ(field(p), "izz");
  EXPECT_THROW(solve_reach(p), InvalidParameter);
  // Bad options are refused even when the fuel check alone would answer "cannot land".
  VehicleParams little_fuel;
  little_fuel.m_min = 390;
  ReachOptions bad;
  bad.solve.mesh.tolerance = -1;
  EXPECT_THROW(solve_reach(little_fuel, bad), InvalidParameter);
}

// ---- The structured KKT solver end to end (docs/kkt-solver.md) ------------------------------
namespace lunarsite {
namespace {
ReachOptions uniform_reach(int intervals, KktSolver kkt) {
  ReachOptions o;
  o.simulate = false;
  o.solve.mesh.refine = false;
  o.solve.mesh.initial_intervals = intervals;
  o.solve.ipopt.kkt_solver = kkt;
  return o;
}
}  // namespace

// The quadrature states eliminated (collocation/quadrature_reduction.hpp) or kept: on one mesh the
// same NLP solution, to Ipopt's tolerance: x_max, the trajectory and the multipliers (a warm start
// from either feeds the next mesh). On the planar lander (x free, weighted) and on the 3-D lander
// across its velocity (x' weighted and y'(tf) = 0, a border row), with the structured KKT solver.
TEST(QuadratureReduction, SameSolutionAsTheFullTranscription) {
  const VehicleParams p;
  ReachOptions o = uniform_reach(40, KktSolver::kStructured);
  o.solve.ipopt.tol = 1e-10;
  auto expect_same = [](const ReachResult& a, const ReachResult& b) {
    ASSERT_TRUE(has_solution(a.status)) << a.reason;
    ASSERT_TRUE(has_solution(b.status)) << b.reason;
    EXPECT_NEAR(a.x_max, b.x_max, 1e-9 * b.x_max);
    const Eigen::MatrixXd dx = a.trajectory.node_states() - b.trajectory.node_states();
    EXPECT_LT(dx.cwiseAbs().maxCoeff(), 1e-5 * (1 + b.trajectory.node_states().cwiseAbs().maxCoeff()));
    EXPECT_LT((a.trajectory.midpoint_states() - b.trajectory.midpoint_states()).cwiseAbs().maxCoeff(),
              1e-5 * (1 + b.trajectory.midpoint_states().cwiseAbs().maxCoeff()));
    EXPECT_LT((a.duals.simpson - b.duals.simpson).cwiseAbs().maxCoeff(), 1e-4 * (1 + b.duals.simpson.cwiseAbs().maxCoeff()));
    EXPECT_EQ(a.history.back().linear_solver, "structured");
    EXPECT_EQ(a.history.back().mumps_factorizations, 0) << a.history.back().kkt_note;
  };
  o.solve.quadratures = QuadratureElimination::kAlways;
  const ReachResult r = solve_reach(p, o);
  o.solve.quadratures = QuadratureElimination::kOff;
  const ReachResult f = solve_reach(p, o);
  expect_same(r, f);
  o.planar_on_axis = false;
  const ReachResult f3 = solve_bearing_reach(p, units::kPi / 2, Eigen::Vector3d(30, 0, 0), o);
  o.solve.quadratures = QuadratureElimination::kAlways;
  const ReachResult r3 = solve_bearing_reach(p, units::kPi / 2, Eigen::Vector3d(30, 0, 0), o);
  expect_same(r3, f3);
  EXPECT_NEAR(r3.trajectory.node_states()(Lander3dModel::kY, 40), 0.0, 1e-6);  // on the ray
}

// The refined reach with the warm re-solves reduced (the default) lands on the full
// transcription's answer, and the simulation check passes.
TEST(QuadratureReduction, RefinedReachWithReducedWarmRoundsMatchesTheFullOne) {
  const VehicleParams p;
  ReachOptions o;
  EXPECT_EQ(o.solve.quadratures, QuadratureElimination::kWarmRounds);
  const ReachResult w = solve_reach(p, o);
  o.solve.quadratures = QuadratureElimination::kOff;
  const ReachResult f = solve_reach(p, o);
  ASSERT_EQ(f.status, ReachStatus::kConverged) << f.reason;
  ASSERT_EQ(w.status, ReachStatus::kConverged) << w.reason;
  EXPECT_NEAR(w.x_max, f.x_max, 1e-7 * f.x_max);
  ASSERT_TRUE(w.simulation.has_value());
  EXPECT_LT(std::abs(w.simulation->h_final), 1.0);
  EXPECT_LT(w.simulation->x_miss, 1.0);
}

TEST(StructuredKkt, SameIterationsAndAnswerAsMumps) {
  for (AttitudeFuel fuel : {AttitudeFuel::kAbsolute, AttitudeFuel::kSigned}) {
    VehicleParams p;
    p.attitude_fuel = fuel;
    const ReachResult m = solve_reach(p, uniform_reach(60, KktSolver::kMumps));
    const ReachResult s = solve_reach(p, uniform_reach(60, KktSolver::kStructured));
    ASSERT_TRUE(has_solution(m.status)) << m.reason;
    ASSERT_TRUE(has_solution(s.status)) << s.reason;
    EXPECT_EQ(s.iterations, m.iterations);
    EXPECT_NEAR(s.x_max, m.x_max, 1e-9 * m.x_max);
    ASSERT_EQ(s.history.size(), 1u);
    EXPECT_EQ(s.history[0].linear_solver, "structured");
    EXPECT_GT(s.history[0].structured_factorizations, s.iterations);
    EXPECT_EQ(s.history[0].mumps_factorizations, 0) << s.history[0].kkt_note;
    EXPECT_EQ(m.history[0].linear_solver, "mumps");
  }
}

TEST(StructuredKkt, RefinedSolveUsesItInEveryRoundBitIdentically) {
  ReachOptions o;
  o.simulate = false;
  const ReachResult a = solve_reach(VehicleParams{}, o);
  const ReachResult b = solve_reach(VehicleParams{}, o);
  ASSERT_EQ(a.status, ReachStatus::kConverged) << a.reason;
  EXPECT_NEAR(a.x_max, kXmaxAbs162, 1e-4 * kXmaxAbs162);
  for (const MeshIteration& it : a.history) {
    EXPECT_EQ(it.linear_solver, "structured");
    EXPECT_EQ(it.mumps_factorizations, 0) << it.kkt_note;
  }
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.x_max, b.x_max);  // bit for bit
  ReachOptions mumps = o;
  mumps.solve.ipopt.kkt_solver = KktSolver::kMumps;
  const ReachResult m = solve_reach(VehicleParams{}, mumps);
  EXPECT_EQ(m.iterations, a.iterations);
  EXPECT_NEAR(m.x_max, a.x_max, 1e-7 * a.x_max);
}

// The split elimination's backward chain on a second thread: every round split (the cold ones
// with the free downrange's final value in the border, docs/kkt-solver.md) and the same solve to
// the bit as on one thread, on the planar lander and on the 3-D lander across its velocity.
TEST(StructuredKkt, TwoThreadsGiveTheSameRefinedSolveToTheBit) {
  ReachOptions o;
  o.simulate = false;
  o.planar_on_axis = false;
  auto expect_same = [](const ReachResult& a, const ReachResult& b) {
    ASSERT_TRUE(has_solution(a.status)) << a.reason;
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.x_max, b.x_max);
    ASSERT_EQ(a.history.size(), b.history.size());
    const Eigen::MatrixXd xa = a.trajectory.node_states(), xb = b.trajectory.node_states();
    ASSERT_EQ(xa.size(), xb.size());
    EXPECT_EQ(std::memcmp(xa.data(), xb.data(), sizeof(double) * static_cast<std::size_t>(xa.size())), 0);
    for (std::size_t k = 0; k < a.history.size(); ++k) {
      const MeshIteration& h = a.history[k];
      EXPECT_EQ(h.mumps_factorizations, 0) << h.kkt_note;
      EXPECT_EQ(h.split_factorizations, h.structured_factorizations) << "round " << k;
    }
  };
  auto threaded = [](const ReachResult& r) {
    long n = 0, all = 0;
    for (const MeshIteration& h : r.history) n += h.threaded_factorizations, all += h.structured_factorizations;
    return std::make_pair(n, all);
  };
  const test_support::PinKktCores cores(2);  // a solve alone: two threads whenever asked, on any machine
  const ReachResult one = solve_reach(VehicleParams{}, o);
  const ReachResult one3 = solve_bearing_reach(VehicleParams{}, units::kPi / 2, Eigen::Vector3d(30, 0, 0), o);
  EXPECT_EQ(threaded(one).first, 0);
  o.solve.ipopt.kkt_threads = 2;
  const ReachResult two = solve_reach(VehicleParams{}, o);
  expect_same(two, one);
  EXPECT_EQ(threaded(two).first, threaded(two).second);
  expect_same(solve_bearing_reach(VehicleParams{}, units::kPi / 2, Eigen::Vector3d(30, 0, 0), o), one3);
  // The thread count chosen call by call (IpoptOptions::kkt_threads_now, in place of
  // kkt_threads): two threads on every third call, one otherwise.
  o.solve.ipopt.kkt_threads = 1;
  long calls = 0;
  o.solve.ipopt.kkt_threads_now = [&calls] { return ++calls % 3 == 0 ? 2 : 1; };
  const ReachResult mixed = solve_reach(VehicleParams{}, o);
  expect_same(mixed, one);
  EXPECT_GT(threaded(mixed).first, 0);
  EXPECT_LT(threaded(mixed).first, threaded(mixed).second);
  EXPECT_GT(calls, threaded(mixed).second);  // asked before the solves too
}

// Phase breaks: several border variables (tf, the break time) and inequality rows with slacks.
TEST(StructuredKkt, PhaseBreaksAndInequalityRows) {
  const DoubleIntegrator m;
  HermiteSimpson hs(m, double_integrator_spec(), {0.0, 0.3, 0.7, 1.0}, {0.3});
  std::vector<double> z = straight_line_guess(hs);
  z[static_cast<std::size_t>(hs.ibreak(0))] = 0.9;
  hs.set_initial_point(z);
  IpoptOptions io;
  io.tol = 1e-10;
  io.kkt_solver = KktSolver::kStructured;
  const NlpResult nr = solve_with_ipopt(hs, io);
  ASSERT_EQ(nr.status, NlpStatus::kSolved) << nr.solver_message;
  EXPECT_EQ(nr.linear_solver, "structured") << nr.note;
  EXPECT_GT(nr.structured_factorizations, 0);
  EXPECT_EQ(nr.mumps_factorizations, 0) << nr.note;
  EXPECT_NEAR(hs.trajectory(nr.solution.z).final_time(), 2.0, 1e-8);
}

TEST(StructuredKkt, AMissingLibraryFallsBackToMumpsWithANote) {
  ReachOptions o = uniform_reach(20, KktSolver::kStructured);
  o.solve.ipopt.kkt_library = "/nonexistent/liblunarsite_pardiso.so";
  const ReachResult r = solve_reach(VehicleParams{}, o);
  ASSERT_TRUE(has_solution(r.status)) << r.reason;
  EXPECT_EQ(r.history[0].linear_solver, "mumps");
  EXPECT_NE(r.history[0].kkt_note.find("cannot load"), std::string::npos) << r.history[0].kkt_note;
}

TEST(StructuredKkt, ABrokenLibraryFallsBackToMumpsWithANote) {
  ReachOptions o = uniform_reach(20, KktSolver::kStructured);
  o.solve.ipopt.kkt_library = LUNARSITE_KKT_LIBRARY;  // the solver itself: it lacks the Pardiso names
  const ReachResult r = solve_reach(VehicleParams{}, o);
  ASSERT_TRUE(has_solution(r.status)) << r.reason;
  EXPECT_EQ(r.history[0].linear_solver, "mumps");
  EXPECT_NE(r.history[0].kkt_note.find("lacks pardiso"), std::string::npos) << r.history[0].kkt_note;
}

TEST(StructuredKkt, MumpsOnRequestSaysNothing) {
  const ReachResult r = solve_reach(VehicleParams{}, uniform_reach(20, KktSolver::kMumps));
  ASSERT_TRUE(has_solution(r.status)) << r.reason;
  EXPECT_EQ(r.history[0].linear_solver, "mumps");
  EXPECT_EQ(r.history[0].kkt_note, "");
}

}  // namespace lunarsite

// ---- plan() with a solved reach, and cancelling a solve -------------------------------

TEST(PlanReach, TheSolvedRadiusIsUsedAndALargerGivenOneRefused) {
  Mission m;
  m.scenario.source = "test";
  m.scenario.target = {-68, 50};
  m.scenario.candidates = 24;
  m.scenario.obstacles = {Circle{{-24, 17}, 11}};
  PlanResult r = plan(m);
  ASSERT_EQ(r.status, PlanStatus::kChosen) << r.reason;
  ASSERT_TRUE(r.reach && r.solved_radius_km);
  EXPECT_EQ(r.radius_source, RadiusSource::kSolved);
  EXPECT_EQ(r.radius_km, r.reach->x_max / 1000.0);
  EXPECT_NEAR(r.radius_km, 10.9205, 1e-3);
  m.scenario.radius = 11.01;
  m.options.solve_reach = true;
  r = plan(m);
  EXPECT_EQ(r.status, PlanStatus::kRadiusBeyondReach);
  EXPECT_FALSE(r.decision);
  EXPECT_NE(to_json(m, r).find("radius_beyond_reach"), std::string::npos);
  m.scenario.radius = 9.0;
  r = plan(m);
  EXPECT_EQ(r.status, PlanStatus::kChosen);
  EXPECT_EQ(r.radius_source, RadiusSource::kSolved);
  EXPECT_EQ(*r.given_radius_km, 9.0);
  EXPECT_NEAR(r.radius_km, 10.9205, 1e-3);
}

TEST(PlanReach, AnUnconvergedReachIsFlagged) {
  Mission m;
  m.scenario.target = {-68, 50};
  m.scenario.candidates = 12;
  m.options.reach.solve.mesh.max_refinements = 0;  // one solve on the initial mesh: not converged
  const PlanResult r = plan(m);
  ASSERT_TRUE(r.reach);
  EXPECT_EQ(r.reach->status, ReachStatus::kMeshBudgetExhausted);
  EXPECT_EQ(r.status, PlanStatus::kChosenUnconverged);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("did not converge"), std::string::npos);
}

TEST(PlanReach, CancellingTheSolveEndsItWithinAnIteration) {
  ReachOptions o;
  int calls = 0;
  std::chrono::steady_clock::time_point asked;
  o.solve.ipopt.cancel = [&] {
    if (++calls == 10) asked = std::chrono::steady_clock::now();
    return calls >= 10;
  };
  const ReachResult r = solve_reach(VehicleParams{}, o);
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  EXPECT_EQ(r.status, ReachStatus::kCancelled);
  EXPECT_FALSE(has_solution(r.status));
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_LT(after, 1.0);
  Mission m;
  m.scenario.target = {-68, 50};
  m.options.cancel = [n = 0]() mutable { return ++n > 5; };
  EXPECT_EQ(plan(m).status, PlanStatus::kCancelled);
}

// Issue 11's stall (m_min 150 kg, h0 15 km, the paper's fuel model): the error estimate is met
// after a few rounds, and refining the control switches further moved x_max by less than 1e-5
// relative over 15 more rounds before the mesh budget ran out. Refinement now ends once two
// rounds in a row meet the estimate and agree on the objective to mesh.switch_settle.
TEST(Reach, AVehicleWhoseSwitchesKeepRefiningConvergesOnceTheySettle) {
  VehicleParams p = VehicleParams::paper_reproduction();
  p.m_min = 150, p.h0 = 15e3;
  const ReachResult r = solve_reach(p, ReachOptions{});
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  ASSERT_GE(r.history.size(), 2u);
  const MeshIteration& a = r.history[r.history.size() - 2];
  const MeshIteration& b = r.history.back();
  EXPECT_LE(a.max_error, ReachOptions{}.solve.mesh.tolerance);
  EXPECT_LE(b.max_error, ReachOptions{}.solve.mesh.tolerance);
  EXPECT_LE(std::abs(a.objective - b.objective), 1e-6 * std::abs(b.objective));
  // The last x(tf) of the old 21-round run was 3184.646 m. The NLP has nearby local optima
  // (docs/reach-performance.md); which one refinement ends on depends on its path, at the
  // 1e-5..1e-4 level: evening out the mesh on a stall ends this one on 3184.526 m.
  EXPECT_NEAR(r.x_max, 3184.65, 1e-4 * 3184.65);
  ASSERT_TRUE(r.simulation);
  EXPECT_LT(std::abs(r.simulation->h_final), 1.0);
  EXPECT_LT(r.simulation->x_miss, 10.0);
}

// A vehicle of bench_grid whose estimate hovered just above the tolerance for four rounds
// (1.57e-6 against 1e-6) and ended "refinement stalled"; with stall_rounds = 8 it converges.
TEST(Reach, AHeavyStrongVehicleConvergesPastAPlateauOfTheEstimate) {
  VehicleParams p;
  p.m0 = 500, p.m_min = 150, p.td_max = 1500, p.tatt_max = 80, p.isp = 250;
  const ReachResult r = solve_reach(p, ReachOptions{});
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  EXPECT_LE(r.error_estimate, ReachOptions{}.solve.mesh.tolerance);
  EXPECT_NEAR(r.x_max, 14301.2, 2e-4 * 14301.2);  // local optima: 14301.2 m, and 14303.4 m after evening out
  ASSERT_TRUE(r.simulation);
  EXPECT_LT(std::abs(r.simulation->h_final), 1.0);
}

// Control smoothing (MeshOptions::control_smoothing, smoothing_trigger): the grid's slowest
// vehicle (singular arcs: m_min 150 kg from 15 km) needs far more than 80 iterations on the
// first mesh, so its re-solves carry the term, and it converges in a few seconds (about 45 s
// and 1300 iterations without it); the default vehicle's first solve takes 41 and it is
// solved without the term, exactly as before.
TEST(Reach, ControlSmoothingComesInOnlyAfterAHardFirstSolve) {
  VehicleParams p;
  p.m_min = 150, p.h0 = 15e3;
  const ReachResult r = solve_reach(p, ReachOptions{});
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  ASSERT_GE(r.history.size(), 2u);
  EXPECT_GT(r.history.front().iterations, ReachOptions{}.solve.mesh.smoothing_trigger);
  EXPECT_EQ(r.history.front().control_smoothing, 0.0);
  EXPECT_FALSE(r.history.front().warm_duals);
  for (std::size_t i = 1; i < r.history.size(); ++i) {
    EXPECT_EQ(r.history[i].control_smoothing, ReachOptions{}.solve.mesh.control_smoothing) << "round " << i;
    // MeshOptions::hard_warm_duals_below: every re-solve of a hard problem from the multipliers,
    // the first one too (its estimate, 1.7e-2, is above warm_duals_below).
    EXPECT_TRUE(r.history[i].warm_duals) << "round " << i;
  }
  EXPECT_GT(r.history[0].max_error, ReachOptions{}.solve.mesh.warm_duals_below);
  EXPECT_LT(r.iterations, 950);  // 860 (1 048 with the first re-solve primal-only)
  // Without the term refinement ended between 3143.16 and 3143.28 m depending on its path
  // (nearby local optima, docs/reach-performance.md); with it 3143.42-3143.45 m.
  EXPECT_NEAR(r.x_max, 3143.3, 1e-4 * 3143.3);
  ASSERT_TRUE(r.simulation);
  EXPECT_LT(std::abs(r.simulation->h_final), 1.0);
  EXPECT_LT(r.simulation->x_miss, 10.0);

  const ReachResult nominal = solve_reach(VehicleParams{}, ReachOptions{});
  ASSERT_EQ(nominal.status, ReachStatus::kConverged);
  for (const MeshIteration& it : nominal.history) EXPECT_EQ(it.control_smoothing, 0.0);
  // The default vehicle's first solve is easy: its first re-solve (after an estimate of 2.7e-2)
  // starts from states and controls only, the later ones (below warm_duals_below) from the
  // multipliers too.
  ASSERT_GE(nominal.history.size(), 3u);
  EXPECT_FALSE(nominal.history[1].warm_duals);
  for (std::size_t i = 1; i < nominal.history.size(); ++i)
    EXPECT_EQ(nominal.history[i].warm_duals,
              nominal.history[i - 1].max_error < ReachOptions{}.solve.mesh.warm_duals_below)
        << "round " << i;
  ReachOptions never;
  never.solve.mesh.control_smoothing = 0;
  EXPECT_EQ(solve_reach(VehicleParams{}, never).x_max, nominal.x_max);  // bit for bit
  ReachOptions bad;
  bad.solve.mesh.smoothing_trigger = -1;
  EXPECT_THROW(solve_reach(VehicleParams{}, bad), InvalidParameter);
}

// MeshOptions::smoothing_after_rise: case 30 of a wide dispersion campaign (seed 777; docs/
// reach-performance.md, "21 December, fifth session"), a vehicle falling at 23 m/s from 15.9 km
// whose first solve is easy (36 iterations), so the first trigger never fires, but whose
// estimate rises between its first two re-solves (1.28e-2 to 1.36e-2, far above the tolerance).
// From the round after that one its re-solves carry the term; before it, the path is the one
// without the rule, iteration for iteration.
TEST(Reach, ControlSmoothingComesInAfterAnEstimateRoseFarAboveTheTolerance) {
  VehicleParams p;
  p.m0 = 446.17929638058354, p.m_min = 141.4333922413369, p.h0 = 15853.219333865023;
  p.td_max = 1440.7382284446478, p.isp = 319.1926824000799;
  PlanarStart start;
  start.vh = -23.082827915847464;
  const MeshOptions m = ReachOptions{}.solve.mesh;
  const ReachResult r = solve_reach(p, start, ReachOptions{});
  ASSERT_EQ(r.status, ReachStatus::kConverged) << r.reason;
  ASSERT_GE(r.history.size(), 3u);
  EXPECT_LE(r.history.front().iterations, m.smoothing_trigger);
  // The rule, recomputed from the history: smoothing from the round after the first rise to
  // above smoothing_rise_above times the tolerance.
  bool on = false;
  std::size_t first_smoothed = 0;
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    EXPECT_EQ(r.history[i].control_smoothing, on ? m.control_smoothing : 0.0) << "round " << i;
    if (on && first_smoothed == 0) first_smoothed = i;
    const double e = r.history[i].max_error;
    if (i >= 1 && e > m.smoothing_rise_above * m.tolerance && e > r.history[i - 1].max_error) on = true;
  }
  ASSERT_GT(first_smoothed, 1u) << "the estimate never rose: the rule was not exercised";
  ASSERT_TRUE(r.simulation);
  EXPECT_LT(std::abs(r.simulation->h_final), 1.0);
  EXPECT_LT(r.simulation->x_miss, 10.0);
  // Without the rule, 251 iterations to 25790.541 m; with it, 228 to 25790.485 m.
  EXPECT_NEAR(r.x_max, 25790.5, 1e-5 * 25790.5);

  ReachOptions off;
  off.solve.mesh.smoothing_after_rise = false;
  off.solve.mesh.max_refinements = static_cast<int>(first_smoothed);  // up to the round that differs
  const ReachResult q = solve_reach(p, start, off);
  ASSERT_EQ(q.history.size(), first_smoothed + 1);
  for (std::size_t i = 0; i < first_smoothed; ++i) {
    EXPECT_EQ(q.history[i].iterations, r.history[i].iterations) << "round " << i;
    EXPECT_EQ(q.history[i].objective, r.history[i].objective) << "round " << i;
  }
  EXPECT_EQ(q.history[first_smoothed].control_smoothing, 0.0);
  EXPECT_EQ(q.history[first_smoothed].intervals, r.history[first_smoothed].intervals);
  EXPECT_NE(q.history[first_smoothed].objective, r.history[first_smoothed].objective);

  ReachOptions bad;
  bad.solve.mesh.smoothing_rise_above = 0.5;
  EXPECT_THROW(solve_reach(p, start, bad), InvalidParameter);
}

// MeshOptions::hard_warm_duals_below set to warm_duals_below gives the hard vehicle the easy
// vehicles' rule: its first re-solve (after an estimate of 1.7e-2) starts from states and
// controls only. Two rounds suffice to see it. A threshold that is negative or NaN is refused.
TEST(Reach, AHardProblemsReSolvesTakeTheMultipliersBelowTheirOwnThreshold) {
  VehicleParams p;
  p.m_min = 150, p.h0 = 15e3;
  ReachOptions o;
  o.solve.mesh.max_refinements = 1;
  o.solve.mesh.hard_warm_duals_below = o.solve.mesh.warm_duals_below;
  const ReachResult r = solve_reach(p, o);
  ASSERT_EQ(r.history.size(), 2u) << r.reason;
  EXPECT_GT(r.history[0].iterations, o.solve.mesh.hard_warm_duals_trigger);
  EXPECT_GT(r.history[0].max_error, o.solve.mesh.warm_duals_below);
  EXPECT_FALSE(r.history[1].warm_duals);
  o.solve.mesh.hard_warm_duals_below = 2 * r.history[0].max_error;
  const ReachResult w = solve_reach(p, o);
  ASSERT_EQ(w.history.size(), 2u) << w.reason;
  EXPECT_EQ(w.history[0].iterations, r.history[0].iterations);  // the same first solve
  EXPECT_TRUE(w.history[1].warm_duals);
  for (double bad : {-1.0, std::nan("")}) {
    ReachOptions b;
    b.solve.mesh.hard_warm_duals_below = bad;
    EXPECT_THROW(solve_reach(VehicleParams{}, b), InvalidParameter) << bad;
  }
  ReachOptions b;
  b.solve.mesh.hard_warm_duals_trigger = -1;
  EXPECT_THROW(solve_reach(VehicleParams{}, b), InvalidParameter);
}

// MeshOptions::first_warm_duals_cap: a first re-solve from the first mesh's multipliers that runs
// past its cap is abandoned and solved from states and controls alone, which is then the solve
// without multipliers to the bit, its iterations counted on top. Here the default vehicle's first
// re-solve is made to start from the multipliers (warm_duals_below 1 instead of the rule's 1e-2,
// above its first estimate of 2.7e-2) with a cap of one iteration; the reference takes the
// multipliers from the second re-solve on, as the capped run does after its fallback.
TEST(Reach, AFirstReSolveFromMultipliersPastItsCapIsTheSolveWithout) {
  const VehicleParams p;
  ReachOptions ref;
  ref.solve.mesh.max_refinements = 2;
  ref.solve.mesh.warm_duals_below = 0.02;
  const ReachResult a = solve_reach(p, ref);
  ASSERT_EQ(a.history.size(), 3u) << a.reason;
  ASSERT_GT(a.history[0].max_error, 0.02);
  ASSERT_LT(a.history[1].max_error, 0.02);
  EXPECT_FALSE(a.history[1].warm_duals);
  EXPECT_TRUE(a.history[2].warm_duals);

  ReachOptions capped = ref;
  capped.solve.mesh.warm_duals_below = 1.0;
  capped.solve.mesh.first_warm_duals_cap = 0.01;  // ceil(0.01 x 41 first iterations) = 1
  const ReachResult c = solve_reach(p, capped);
  ASSERT_EQ(c.history.size(), 3u) << c.reason;
  EXPECT_EQ(c.history[0].abandoned_iterations, 0);
  EXPECT_EQ(c.history[1].abandoned_iterations, 1);
  EXPECT_FALSE(c.history[1].warm_duals);
  EXPECT_EQ(c.history[1].iterations, 1 + a.history[1].iterations);
  EXPECT_GT(c.history[1].structured_factorizations, a.history[1].structured_factorizations);
  EXPECT_EQ(c.history[2].abandoned_iterations, 0);  // the cap is the first re-solve's only
  EXPECT_EQ(c.history[2].iterations, a.history[2].iterations);
  EXPECT_EQ(c.iterations, a.iterations + 1);
  EXPECT_EQ(c.x_max, a.x_max);
  EXPECT_EQ(c.trajectory.node_states(), a.trajectory.node_states());

  // Without the cap the same run keeps the multipliers of its first re-solve: another path.
  capped.solve.mesh.first_warm_duals_cap = 0;
  const ReachResult u = solve_reach(p, capped);
  ASSERT_GE(u.history.size(), 2u) << u.reason;
  EXPECT_TRUE(u.history[1].warm_duals);
  EXPECT_EQ(u.history[1].abandoned_iterations, 0);
  EXPECT_NE(u.history[1].iterations, a.history[1].iterations);

  for (double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    ReachOptions b;
    b.solve.mesh.first_warm_duals_cap = bad;
    EXPECT_THROW(solve_reach(VehicleParams{}, b), InvalidParameter) << bad;
  }
}

// The two triggers are separate: control smoothing on every solve (smoothing_trigger = 0) leaves
// the default vehicle's multiplier rule as it was (its first re-solve from states and controls
// only), and a zero hard_warm_duals_trigger makes every problem hard for that rule alone.
TEST(Reach, SmoothingEverySolveDoesNotMakeEveryProblemHardForTheMultipliers) {
  ReachOptions o;
  o.solve.mesh.max_refinements = 1;
  o.solve.mesh.smoothing_trigger = 0;
  const ReachResult r = solve_reach(VehicleParams{}, o);
  ASSERT_EQ(r.history.size(), 2u) << r.reason;
  EXPECT_GT(r.history[0].control_smoothing, 0.0);
  EXPECT_GT(r.history[0].max_error, o.solve.mesh.warm_duals_below);
  EXPECT_FALSE(r.history[1].warm_duals);
  o.solve.mesh.smoothing_trigger = ReachOptions{}.solve.mesh.smoothing_trigger;
  o.solve.mesh.hard_warm_duals_trigger = 0;
  const ReachResult h = solve_reach(VehicleParams{}, o);
  ASSERT_EQ(h.history.size(), 2u) << h.reason;
  EXPECT_EQ(h.history[1].control_smoothing, 0.0);
  EXPECT_TRUE(h.history[1].warm_duals);
}
