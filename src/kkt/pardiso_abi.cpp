// The Pardiso ABI over the stage LDL^T, with the MUMPS fallback and the per-thread side channel.
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "kkt/mumps_ldlt.hpp"
#include "kkt/stage_ldlt.hpp"
#include "kkt/thread_choice.hpp"
#include "lunarsite/kkt/structured_kkt.h"

namespace lunarsite::kkt {
namespace {

struct Layout {
  bool set = false;
  std::vector<int> stage;
  double rcond_min = 1e-14;
  double residual_tol = 1e-12;
  int refine_steps = 3;
  bool force_mumps = false;
  int expected_negative = -1;
  int middle = -1;
  int threads = 1;
  bool early_stop = true;
  int (*threads_now)(void*) = nullptr;
  void* threads_context = nullptr;
};

thread_local Layout t_layout;
thread_local lunarsite_kkt_stats t_stats{};

// Process-wide: the solver objects alive (one per Ipopt solve on this library, from its symbolic
// phase to its release) and the cores the process's solves share. A solve runs its second chain
// on a thread of its own only while every live solve could have one too (2 x live <= cores):
// the chains spin between tasks, and more of them than cores cost several times the time
// (a campaign's two cases on two cores: 3x; two plans from two Python threads: 4.5x).
std::atomic<int> g_live{0};
std::atomic<int> g_cores{0};  // lunarsite_kkt_set_cores; 0: detected_cores()

int detected_cores() {
  static const int n = [] {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
    const unsigned h = std::thread::hardware_concurrency();
    return h > 0 ? static_cast<int>(h) : 2;  // unknown: as asked
  }();
  return n;
}

int cores() {
  const int c = g_cores.load(std::memory_order_relaxed);
  return c > 0 ? c : detected_cores();
}

// The threads a call runs on, for `requested` (1 or 2): 2 only while the cores allow it.
int allowed_threads(int requested) {
  return requested >= 2 && 2 * g_live.load(std::memory_order_relaxed) <= cores() ? 2 : 1;
}

// Cores set by lunarsite_kkt_set_cores are the process's own: the solvers then do not measure
// whether the second chain pays (ThreadChoice), they take it whenever allowed.
bool measuring() { return g_cores.load(std::memory_order_relaxed) == 0; }
ThreadChoiceMemory g_choice;  // what the solvers measured last

void note_fallback(const std::string& why) {
  std::strncpy(t_stats.last_fallback, why.c_str(), sizeof t_stats.last_fallback - 1);
  t_stats.last_fallback[sizeof t_stats.last_fallback - 1] = '\0';
}

// Pardiso error codes used here.
constexpr int kOk = 0, kInconsistent = -1, kNoMemory = -2, kZeroPivot = -4, kInternal = -5;

class Solver {
 public:
  Solver() { g_live.fetch_add(1, std::memory_order_relaxed); }
  ~Solver() { g_live.fetch_sub(1, std::memory_order_relaxed); }
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  int analyse(int n, const int* ia, const int* ja) {
    n_ = n;
    row_ptr_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int i = 0; i <= n; ++i) row_ptr_[static_cast<std::size_t>(i)] = ia[i] - 1;
    const int nnz = row_ptr_.back();
    if (nnz < 0 || row_ptr_.front() != 0) return kInconsistent;
    col_.assign(static_cast<std::size_t>(nnz), 0);
    for (int p = 0; p < nnz; ++p) col_[static_cast<std::size_t>(p)] = ja[p] - 1;
    a_ = nullptr;
    choice_ = ThreadChoice(g_choice, n);
    layout_ = t_layout;
    structured_ = false;
    mumps_ready_ = false;
    std::string why;
    if (layout_.force_mumps) {
      why = "MUMPS requested";
    } else if (!layout_.set) {
      why = "no stage layout set";
    } else if (static_cast<int>(layout_.stage.size()) != n) {
      why = "the layout has " + std::to_string(layout_.stage.size()) + " rows, the matrix " + std::to_string(n);
    } else {
      StageLdltOptions o;
      o.rcond_min = layout_.rcond_min;
      o.middle = layout_.middle;
      o.threads = allowed_threads(layout_.threads);
      o.early_stop = layout_.early_stop;
      why = ldlt_.analyse(n, row_ptr_.data(), col_.data(), layout_.stage.data(), o);
      structured_ = why.empty();
    }
    if (!structured_) note_fallback("structure: " + why);
    return kOk;
  }

  // Returns a Pardiso error code; sets the inertia into iparm.
  int factor(const double* a, int* iparm) {
    // Not copied: the caller passes the same values with every phase (Pardiso's interface), and
    // the solve phase's are the ones its residual is measured against.
    a_ = a;
    a_norm_ = -1;  // ||A||_inf, formed by the first residual() (which reads every entry anyway)
    on_mumps_ = false;
    if (structured_) {
      const bool timed = sync_threads();
      const int threads = ldlt_.threads();
      const auto t0 = std::chrono::steady_clock::now();
      // The condition tests wait when the inertia is one Ipopt rejects (it then factorises
      // again without solving); the first solve runs them.
      const FactorStatus f = ldlt_.factor(a_, layout_.expected_negative);
      if (timed && f == FactorStatus::kOk && !ldlt_.stopped() && !ldlt_.condition_deferred())
        choice_.record(threads, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (f == FactorStatus::kOk) {
        ++t_stats.structured_factorizations;
        if (ldlt_.middle_stage() + 1 < ldlt_.stages()) {
          ++t_stats.split_factorizations;
          if (ldlt_.threads() >= 2) ++t_stats.threaded_factorizations;
        }
        if (ldlt_.stopped()) ++t_stats.early_stops;
        report_inertia(ldlt_.inertia().positive, ldlt_.inertia().negative, iparm);
        return kOk;
      }
      note_fallback("pivot: " + ldlt_.detail());
    }
    return factor_mumps(iparm);
  }

  int solve(const double* a, double* b, double* x, int nrhs, bool overwrite, int* iparm) {
    if (a) a_ = a;
    if (!a_) return kInconsistent;  // no values: no factorisation
    iparm[6] = 0;
    for (int r = 0; r < nrhs; ++r) {
      double* br = b + static_cast<std::ptrdiff_t>(r) * n_;
      double* out = overwrite ? br : x + static_cast<std::ptrdiff_t>(r) * n_;
      std::vector<double>& rhs = rhs_;
      std::vector<double>& z = z_;
      std::vector<double>& res = res_;
      rhs.assign(br, br + n_);
      z = rhs;
      ++t_stats.solves;
      if (!on_mumps_ && (ldlt_.stopped() || ldlt_.condition_deferred())) {
        // A factorisation whose condition tests waited runs them; one that stopped early (Ipopt
        // solves with a wrong inertia only when it does not test the inertia) is completed first.
        sync_threads();
        if ((ldlt_.stopped() ? ldlt_.factor(a_) : ldlt_.finish_condition_test()) != FactorStatus::kOk) {
          note_fallback("pivot: " + ldlt_.detail());
          const int e = factor_mumps(iparm);
          if (e != kOk) return e;
        }
      }
      if (!on_mumps_) {
        sync_threads();
        ldlt_.solve(z.data());
        int steps = 0;
        residual(rhs, z, res);
        while (!accurate(rhs, z, res) && steps < layout_.refine_steps) {
          ldlt_.solve(res.data());
          for (int i = 0; i < n_; ++i) z[static_cast<std::size_t>(i)] += res[static_cast<std::size_t>(i)];
          residual(rhs, z, res);
          ++steps, ++t_stats.refinement_steps, ++iparm[6];
        }
        if (!accurate(rhs, z, res)) {
          // The stage pivots lost accuracy: this factorisation goes to MUMPS.
          ++t_stats.residual_fallbacks;
          note_fallback("residual after refinement");
          const int e = factor_mumps(iparm);
          if (e != kOk) return e;
        }
      }
      if (on_mumps_) {
        z = rhs;
        if (!mumps_.solve(z.data())) return kInternal;
      }
      std::copy(z.begin(), z.end(), out);
    }
    return kOk;
  }

 private:
  // The thread count for the next call into the stage LDL^T: the caller's (lunarsite_kkt_layout's
  // threads, or threads_now), as far as the process's other live solves leave a core for it and,
  // unless the cores are set, as far as two threads were measured to pay (ThreadChoice). True
  // when a factorisation on these threads is to be timed for that measurement.
  bool sync_threads() {
    const int asked = layout_.threads_now ? layout_.threads_now(layout_.threads_context) : layout_.threads;
    const int allowed = allowed_threads(asked);
    const bool timed = allowed >= 2 && measuring();
    ldlt_.set_threads(timed ? choice_.next() : allowed);
    return timed;
  }
  int factor_mumps(int* iparm) {
    if (!mumps_ready_) {
      const std::string e = mumps_.analyse(n_, row_ptr_.data(), col_.data());
      if (!e.empty()) return note_fallback(e), kInternal;
      mumps_ready_ = true;
    }
    const FactorStatus f = mumps_.factor(a_);
    ++t_stats.mumps_factorizations;
    if (f == FactorStatus::kSingular) return kZeroPivot;
    if (f != FactorStatus::kOk) return note_fallback(mumps_.detail()), kInternal;
    on_mumps_ = true;
    report_inertia(n_ - mumps_.negative_eigenvalues(), mumps_.negative_eigenvalues(), iparm);
    return kOk;
  }
  // Ipopt 3.11's Pardiso interface takes max(IPARM(23), required) as the negative count, so
  // it cannot see too few negative eigenvalues (its MUMPS interface can, and regularises).
  // When the layout says how many are required, too few is reported as one too many: Ipopt
  // then sees the wrong inertia it would have seen through MUMPS.
  void report_inertia(int positive, int negative, int* iparm) const {
    iparm[21] = positive;
    iparm[22] = layout_.expected_negative >= 0 && negative < layout_.expected_negative ? layout_.expected_negative + 1
                                                                                       : negative;
  }
  // r = b - A z; on the first call after a factorisation also ||A||_inf (a_norm_).
  void residual(const std::vector<double>& b, const std::vector<double>& z, std::vector<double>& r) {
    r = b;
    const bool norm = a_norm_ < 0;
    std::vector<double>& rows = row_sum_;
    if (norm) rows.assign(static_cast<std::size_t>(n_), 0.0);
    for (int i = 0; i < n_; ++i) {
      for (int p = row_ptr_[static_cast<std::size_t>(i)]; p < row_ptr_[static_cast<std::size_t>(i) + 1]; ++p) {
        const auto j = static_cast<std::size_t>(col_[static_cast<std::size_t>(p)]);
        const double v = a_[p];
        r[static_cast<std::size_t>(i)] -= v * z[j];
        if (j != static_cast<std::size_t>(i)) r[j] -= v * z[static_cast<std::size_t>(i)];
        if (norm) {
          rows[static_cast<std::size_t>(i)] += std::abs(v);
          if (j != static_cast<std::size_t>(i)) rows[j] += std::abs(v);
        }
      }
    }
    if (norm) {
      a_norm_ = 0;
      for (double s : rows) a_norm_ = std::max(a_norm_, s);
    }
  }
  // r = b - A z, as residual() gives it.
  bool accurate(const std::vector<double>& b, const std::vector<double>& z, const std::vector<double>& r) const {
    double rn = 0, zn = 0, bn = 0;
    for (int i = 0; i < n_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      rn = std::max(rn, std::abs(r[k])), zn = std::max(zn, std::abs(z[k])), bn = std::max(bn, std::abs(b[k]));
    }
    return std::isfinite(rn) && rn <= layout_.residual_tol * (a_norm_ * zn + bn);
  }

  int n_ = 0;
  std::vector<int> row_ptr_, col_;
  const double* a_ = nullptr;  // the values of the last factorisation or solve call
  std::vector<double> row_sum_, rhs_, z_, res_;  // scratch of factor() and solve()
  double a_norm_ = 0;
  Layout layout_;
  bool structured_ = false, mumps_ready_ = false, on_mumps_ = false;
  StageLdlt ldlt_;
  MumpsLdlt mumps_;
  ThreadChoice choice_{g_choice, 0};  // made again for each matrix (analyse)
};

}  // namespace
}  // namespace lunarsite::kkt

using lunarsite::kkt::Solver;

extern "C" {

int lunarsite_kkt_set_layout(const lunarsite_kkt_layout* layout) {
  try {
    if (!layout || layout->n <= 0 || !layout->stage || !(layout->residual_tol > 0) || !(layout->rcond_min >= 0) ||
        layout->refine_steps < 0 || layout->middle < -1 || layout->threads < 1 || layout->threads > 2)
      return -1;
    for (int i = 0; i < layout->n; ++i)
      if (layout->stage[i] < -1) return -1;
    auto& t = lunarsite::kkt::t_layout;
    t.stage.assign(layout->stage, layout->stage + layout->n);
    t.rcond_min = layout->rcond_min;
    t.residual_tol = layout->residual_tol;
    t.refine_steps = layout->refine_steps;
    t.force_mumps = layout->force_mumps != 0;
    t.expected_negative = layout->expected_negative;
    t.middle = layout->middle;
    t.threads = layout->threads;
    t.early_stop = layout->early_stop != 0;
    t.threads_now = layout->threads_now;
    t.threads_context = layout->threads_context;
    t.set = true;
    return 0;
  } catch (...) {
    return -1;
  }
}

void lunarsite_kkt_clear_layout(void) { lunarsite::kkt::t_layout = lunarsite::kkt::Layout{}; }

void lunarsite_kkt_get_stats(lunarsite_kkt_stats* stats) {
  if (stats) *stats = lunarsite::kkt::t_stats;
}

void lunarsite_kkt_reset_stats(void) { lunarsite::kkt::t_stats = lunarsite_kkt_stats{}; }

int lunarsite_kkt_abi_version(void) { return LUNARSITE_KKT_ABI_VERSION; }

void lunarsite_kkt_set_cores(int cores) { lunarsite::kkt::g_cores.store(cores > 0 ? cores : 0); }

int lunarsite_kkt_cores(void) { return lunarsite::kkt::cores(); }

int lunarsite_kkt_live_solvers(void) { return lunarsite::kkt::g_live.load(); }

void lunarsite_kkt_pardisoinit(void* pt, const int* mtype, const int* solver, int* iparm, double* dparm, int* error) {
  (void)solver;
  std::memset(pt, 0, 64 * sizeof(void*));
  std::fill(iparm, iparm + 64, 0);
  std::fill(dparm, dparm + 64, 0.0);
  iparm[0] = 1;
  *error = (mtype && *mtype == -2) ? 0 : lunarsite::kkt::kInconsistent;
}

void lunarsite_kkt_pardiso(void** pt, const int* maxfct, const int* mnum, const int* mtype, const int* phase, const int* n,
             const double* a, const int* ia, const int* ja, const int* perm, const int* nrhs, int* iparm,
             const int* msglvl, double* b, double* x, int* error, double* dparm) {
  using namespace lunarsite::kkt;
  (void)maxfct, (void)mnum, (void)perm, (void)msglvl, (void)dparm;
  try {
    *error = kOk;
    auto*& s = reinterpret_cast<Solver*&>(pt[0]);
    const int ph = *phase;
    if (ph == -1 || ph == 0) {
      delete s;
      s = nullptr;
      return;
    }
    if (*mtype != -2 || *n <= 0) {
      *error = kInconsistent;
      return;
    }
    iparm[13] = 0;  // never perturbed pivots: Ipopt then never redoes the analysis for them
    if (ph == 11 || ph == 12 || ph == 13) {
      if (!s) s = new Solver;
      *error = s->analyse(*n, ia, ja);
      if (*error != kOk) return;
    }
    if (!s) {
      *error = kInconsistent;
      return;
    }
    if (ph == 12 || ph == 13 || ph == 22 || ph == 23) {
      *error = s->factor(a, iparm);
      if (*error != kOk) return;
    }
    if (ph == 13 || ph == 23 || ph == 33) *error = s->solve(a, b, x, *nrhs, iparm[5] == 1, iparm);
    if (ph != 11 && ph != 12 && ph != 13 && ph != 22 && ph != 23 && ph != 33) *error = kInconsistent;
  } catch (const std::bad_alloc&) {
    *error = kNoMemory;
  } catch (...) {
    *error = kInternal;
  }
}

}  // extern "C"
