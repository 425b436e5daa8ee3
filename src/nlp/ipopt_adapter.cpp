// Ipopt TNLP adapter: it adds no functionality and only delegates to an NlpProblem.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <type_traits>

#include "lunarsite/kkt/structured_kkt.h"
#include "lunarsite/nlp/ipopt_solver.hpp"
#include "nlp/kkt_select.hpp"

namespace lunarsite {
namespace {
using Ipopt::Index;
using Ipopt::Number;

class Adapter final : public Ipopt::TNLP {
 public:
  using Clock = std::chrono::steady_clock;
  Adapter(NlpProblem& p, const std::function<bool()>* cancel, NlpSolution* out, std::unique_lock<std::mutex>* build,
          Clock::time_point deadline)
      : p_(p), cancel_(cancel), out_(out), build_(build), deadline_(deadline) {}
  int iterations = 0;
  double objective = 0.0;
  bool out_of_time = false;  // the run stopped at its wall-clock deadline

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    // Ipopt asks for this once its algorithm is built: the build's global state is behind us.
    if (build_ && build_->owns_lock()) build_->unlock();
    n = p_.num_variables();
    m = p_.num_constraints();
    nnz_jac = static_cast<Index>(p_.jacobian_rows().size());
    nnz_h = static_cast<Index>(p_.hessian_rows().size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    p_.bounds(xl, xu, gl, gu);
    return true;
  }
  bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u, Index, bool init_l,
                          Number* lambda) override {
    if ((init_z || init_l) && !p_.has_initial_multipliers()) return false;
    if (init_x) p_.initial_point(x);
    if (init_z || init_l) p_.initial_multipliers(z_l, z_u, lambda);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = p_.objective(x);
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    p_.objective_gradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    p_.constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* r, Index* c, Number* v) override {
    if (!v) {
      std::copy(p_.jacobian_rows().begin(), p_.jacobian_rows().end(), r);
      std::copy(p_.jacobian_cols().begin(), p_.jacobian_cols().end(), c);
    } else {
      p_.jacobian_values(x, v);
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index, Index* r,
              Index* c, Number* v) override {
    if (!v) {
      std::copy(p_.hessian_rows().begin(), p_.hessian_rows().end(), r);
      std::copy(p_.hessian_cols().begin(), p_.hessian_cols().end(), c);
    } else {
      p_.hessian_values(x, sigma, lambda, v);
    }
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number, Number,
                             Number, Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    if (cancel_ && *cancel_ && (*cancel_)()) return false;
    if (Clock::now() >= deadline_) return !(out_of_time = true);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number* z_l, const Number* z_u, Index,
                         const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    objective = obj;
    const auto n = static_cast<std::size_t>(p_.num_variables()), m = static_cast<std::size_t>(p_.num_constraints());
    out_->z.assign(x, x + n), out_->z_l.assign(z_l, z_l + n), out_->z_u.assign(z_u, z_u + n);
    out_->lambda.assign(lambda, lambda + m);
  }

 private:
  NlpProblem& p_;
  const std::function<bool()>* cancel_;
  NlpSolution* out_;
  std::unique_lock<std::mutex>* build_;
  Clock::time_point deadline_;
};

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown";
}
}  // namespace

// Concurrent solves. Debian's Ipopt 3.11 links the sequential MUMPS, whose MPI stub keeps
// global state: no two calls into it may overlap (Ipopt itself serialises this only from 3.14
// on). So a solve on Ipopt's own MUMPS holds the process-wide MUMPS lock throughout
// (lunarsite_kkt_mumps_lock; the structured solver's own MUMPS fallback takes it per call). A
// solve on the structured solver runs concurrently with others, except while Ipopt builds its
// algorithm: that loads the Pardiso library into Ipopt's static function pointers
// (PardisoLoader.c, each time) and the module choice (kkt_select) is process-wide, so the
// build holds `build_mutex` until Ipopt's first call back (get_nlp_info). Once built, Ipopt
// only reads those pointers.
namespace {
std::mutex build_mutex;
struct MumpsLock {
  bool held = false;
  void lock() { lunarsite_kkt_mumps_lock(), held = true; }
  ~MumpsLock() {
    if (held) lunarsite_kkt_mumps_unlock();
  }
};

// Every option is set through these, its value checked against Ipopt's registration first:
// Ipopt prints its complaint about a refused value on stdout and then keeps its default, and the
// library neither prints nor guesses. Each returns empty when set, else why not.
Ipopt::SmartPtr<const Ipopt::RegisteredOption> registered(Ipopt::IpoptApplication& app, const std::string& name) {
  return app.RegOptions()->GetOption(name);
}
std::string set_checked(Ipopt::IpoptApplication& app, const std::string& name, Index value) {
  const auto reg = registered(app, name);
  if (!Ipopt::IsValid(reg)) return "Ipopt has no such option";
  if (reg->Type() != Ipopt::OT_Integer) return "it does not take an integer";
  if (!reg->IsValidIntegerSetting(value)) return "out of its range";
  return app.Options()->SetIntegerValue(name, value) ? "" : "refused";
}
std::string set_checked(Ipopt::IpoptApplication& app, const std::string& name, Number value) {
  const auto reg = registered(app, name);
  if (!Ipopt::IsValid(reg)) return "Ipopt has no such option";
  if (reg->Type() != Ipopt::OT_Number) return "it does not take a real number";
  if (!std::isfinite(value) || !reg->IsValidNumberSetting(value)) return "out of its range";
  return app.Options()->SetNumericValue(name, value) ? "" : "refused";
}
std::string set_checked(Ipopt::IpoptApplication& app, const std::string& name, const std::string& value) {
  const auto reg = registered(app, name);
  if (!Ipopt::IsValid(reg)) return "Ipopt has no such option";
  if (reg->Type() != Ipopt::OT_String) return "it does not take a string";
  if (!reg->IsValidStringSetting(value)) return "not one of its values";
  return app.Options()->SetStringValue(name, value) ? "" : "refused";
}

// An IpoptOptions::extra option: its text read as the type Ipopt registered the option with.
std::string set_extra_option(Ipopt::IpoptApplication& app, const std::string& name, const std::string& value) {
  const auto reg = registered(app, name);
  if (!Ipopt::IsValid(reg)) return "Ipopt has no such option";
  char* end = nullptr;
  switch (reg->Type()) {
    case Ipopt::OT_Integer: {
      const bool whole = !value.empty() && value.find_first_not_of("0123456789+-") == std::string::npos;
      const long iv = std::strtol(value.c_str(), &end, 10);
      if (!whole || *end != '\0' || iv != static_cast<Index>(iv)) return "it takes an integer";
      return set_checked(app, name, static_cast<Index>(iv));
    }
    case Ipopt::OT_Number: {
      const double dv = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0') return "it takes a real number";
      return set_checked(app, name, static_cast<Number>(dv));
    }
    case Ipopt::OT_String: return set_checked(app, name, value);
    default: return "of an unknown type";
  }
}
std::string text(Index v) { return std::to_string(v); }
std::string text(Number v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
std::string text(const std::string& v) { return v; }
}  // namespace

NlpResult solve_with_ipopt(NlpProblem& problem, const IpoptOptions& o) {
  std::unique_lock<std::mutex> build(build_mutex);
  MumpsLock mumps;
  const auto t0 = std::chrono::steady_clock::now();
  NlpResult res;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->RethrowNonIpoptException(false);
  // The first option refused ("name = value: why"); the solve then fails with it.
  std::string refused;
  auto set = [&](const std::string& name, const auto& value) {
    if (!refused.empty()) return;
    using V = std::decay_t<decltype(value)>;
    using As = std::conditional_t<std::is_integral_v<V>, Index,
                                  std::conditional_t<std::is_floating_point_v<V>, Number, std::string>>;
    const As v(value);
    const std::string why = set_checked(*app, name, v);
    if (!why.empty()) refused = name + " = " + text(v) + ": " + why;
  };
  set("tol", o.tol);
  set("acceptable_tol", o.acceptable_tol);
  set("max_iter", o.max_iter);
  // The budget is wall-clock time, kept by the adapter; Ipopt's own CPU-time limit is off (it
  // counts every thread of the process).
  set("max_cpu_time", 1e6);
  set("print_level", o.print_level);
  set("sb", "yes");
  // No options file unless asked for (extra "option_file_name"): Ipopt would otherwise read an
  // ipopt.opt in the working directory, and a file lying there would change every solve.
  set("option_file_name", "");
  const bool structured = detail::use_structured(problem, o, res.note);
  if (!structured) mumps.lock();
  // Cleared on every return below: no layout outlives this call on this thread.
  struct LayoutGuard {
    ~LayoutGuard() { lunarsite_kkt_clear_layout(); }
  } layout_guard;
  lunarsite_kkt_reset_stats();
  set("linear_solver", structured ? "pardiso" : "mumps");
  set("mumps_pivot_order", o.mumps_pivot_order);
  if (!(o.max_wall_time > 0)) {
    res.status = NlpStatus::kFailed;
    res.solver_message = "max_wall_time must be > 0";
    return res;
  }
  if (o.min_refinement_steps < -1) {
    res.status = NlpStatus::kFailed;
    res.solver_message = "min_refinement_steps must be >= -1, not " + std::to_string(o.min_refinement_steps);
    return res;
  }
  const int min_refine = o.min_refinement_steps >= 0 ? o.min_refinement_steps : structured ? 0 : 1;
  set("min_refinement_steps", min_refine);
  set("mu_strategy", o.mu_strategy);
  if (o.warm_start) {
    // The adaptive strategy ignores mu_init: a warm start uses the monotone one.
    set("mu_strategy", "monotone");
    set("mu_init", o.warm_mu_init);
    set("bound_push", o.warm_bound_push);
    set("bound_frac", o.warm_bound_push);
    if (problem.has_initial_multipliers()) {
      // Primal-dual warm start: Ipopt's warm-start pushes default to 1e-3, which would move
      // a converged point far off its active bounds.
      set("warm_start_init_point", "yes");
      set("mu_init", o.warm_dual_mu_init);
      for (const char* name : {"warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                               "warm_start_slack_bound_frac"})
        set(name, o.warm_bound_push);
      set("warm_start_mult_bound_push", o.warm_mult_push);
    }
  }
  for (const auto& [k, v] : o.extra) {
    if (!refused.empty()) break;
    const std::string why = set_extra_option(*app, k, v);
    if (!why.empty()) refused = k + " = " + v + ": " + why;
  }
  if (!refused.empty()) {
    res.status = NlpStatus::kFailed;
    res.solver_message = "Ipopt rejected option " + refused;
    return res;
  }
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    res.status = NlpStatus::kFailed;
    res.solver_message = "Ipopt initialization failed (invalid option?)";
    return res;
  }
  // From the start of the run: a wait for MUMPS counts too.
  const auto budget = std::chrono::duration<double>(std::min(o.max_wall_time, 1e9));
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(budget);
  Ipopt::SmartPtr<Adapter> tnlp = new Adapter(problem, &o.cancel, &res.solution, &build, deadline);
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(tnlp)));
  res.solver_message = status_name(st);
  res.iterations = tnlp->iterations;
  res.objective = tnlp->objective;
  switch (st) {
    case Ipopt::Solve_Succeeded: res.status = NlpStatus::kSolved; break;
    case Ipopt::Solved_To_Acceptable_Level: res.status = NlpStatus::kSolvedAcceptable; break;
    case Ipopt::Infeasible_Problem_Detected: res.status = NlpStatus::kInfeasible; break;
    case Ipopt::Maximum_Iterations_Exceeded: res.status = NlpStatus::kIterationLimit; break;
    case Ipopt::Maximum_CpuTime_Exceeded: res.status = NlpStatus::kTimeLimit; break;
    case Ipopt::User_Requested_Stop:
      res.status = tnlp->out_of_time ? NlpStatus::kTimeLimit : NlpStatus::kCancelled;
      if (tnlp->out_of_time) res.solver_message = "Maximum_WallTime_Exceeded";
      break;
    default: res.status = NlpStatus::kFailed; break;
  }
  if (structured) {
    lunarsite_kkt_stats ks{};
    lunarsite_kkt_get_stats(&ks);
    res.linear_solver = "structured";
    res.structured_factorizations = ks.structured_factorizations;
    res.split_factorizations = ks.split_factorizations;
    res.threaded_factorizations = ks.threaded_factorizations;
    res.mumps_factorizations = ks.mumps_factorizations;
    res.early_stops = ks.early_stops;
    if (ks.mumps_factorizations > 0)
      res.note = "structured KKT solver fell back to MUMPS for " + std::to_string(ks.mumps_factorizations) + " of " +
                 std::to_string(ks.mumps_factorizations + ks.structured_factorizations) +
                 " factorisations (last: " + ks.last_fallback + ")";
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace lunarsite
