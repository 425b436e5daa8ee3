#include "kkt/mumps_ldlt.hpp"

#include <dmumps_c.h>

#include <algorithm>
#include <mutex>

#include "lunarsite/kkt/structured_kkt.h"

namespace lunarsite::kkt {
namespace {
constexpr int kUseCommWorld = -987654;  // MUMPS: the Fortran MPI_COMM_WORLD (the MPI stub's)

std::recursive_mutex& mumps_mutex() {
  static std::recursive_mutex m;
  return m;
}
}  // namespace
}  // namespace lunarsite::kkt

extern "C" void lunarsite_kkt_mumps_lock(void) { lunarsite::kkt::mumps_mutex().lock(); }
extern "C" void lunarsite_kkt_mumps_unlock(void) { lunarsite::kkt::mumps_mutex().unlock(); }

namespace lunarsite::kkt {

struct MumpsLdlt::Impl {
  DMUMPS_STRUC_C id{};
  bool initialised = false;
  std::vector<int> irn, jcn;
  std::vector<double> a;
  void call(int job) {
    // Each call holds the process-wide MUMPS lock (structured_kkt.h): Debian's sequential
    // MUMPS keeps global state in its MPI stub. Calls of two instances may interleave; they
    // must not overlap.
    const std::lock_guard<std::recursive_mutex> lock(mumps_mutex());
    id.job = job;
    dmumps_c(&id);
  }
  ~Impl() {
    if (initialised) call(-2);
  }
};

MumpsLdlt::MumpsLdlt() : impl_(std::make_unique<Impl>()) {}
MumpsLdlt::~MumpsLdlt() = default;

std::string MumpsLdlt::analyse(int n, const int* row_ptr, const int* col) {
  Impl& m = *impl_;
  if (!m.initialised) {
    m.id.par = 1;  // the host works (sequential)
    m.id.sym = 2;  // general symmetric
    m.id.comm_fortran = kUseCommWorld;
    m.call(-1);
    if (m.id.info[0] < 0) return "MUMPS initialisation failed, INFO(1) = " + std::to_string(m.id.info[0]);
    m.initialised = true;
  }
  m.irn.clear(), m.jcn.clear();
  for (int i = 0; i < n; ++i) {
    for (int p = row_ptr[i]; p < row_ptr[i + 1]; ++p) {
      m.irn.push_back(i + 1);
      m.jcn.push_back(col[p] + 1);
    }
  }
  m.a.assign(m.irn.size(), 0.0);
  m.id.n = n;
  m.id.nnz = static_cast<MUMPS_INT8>(m.irn.size());
  m.id.irn = m.irn.data();
  m.id.jcn = m.jcn.data();
  m.id.a = m.a.data();
  m.id.icntl[0] = -1, m.id.icntl[1] = -1, m.id.icntl[2] = -1, m.id.icntl[3] = 0;  // silent
  m.id.icntl[5] = 7;    // ICNTL(6): permutation/scaling, automatic
  m.id.icntl[6] = 7;    // ICNTL(7): ordering, automatic
  m.id.icntl[7] = 77;   // ICNTL(8): scaling, automatic
  m.id.icntl[9] = 0;    // ICNTL(10): no iterative refinement
  m.id.icntl[12] = 1;   // ICNTL(13): no ScaLAPACK on the root (exact inertia)
  m.id.icntl[13] = 1000;  // ICNTL(14): workspace margin, %
  m.id.cntl[0] = 1e-6;  // CNTL(1): pivot threshold
  m.call(1);
  if (m.id.info[0] < 0) return "MUMPS analysis failed, INFO(1) = " + std::to_string(m.id.info[0]);
  return {};
}

FactorStatus MumpsLdlt::factor(const double* values) {
  Impl& m = *impl_;
  std::copy(values, values + m.a.size(), m.a.begin());
  m.call(2);
  for (int attempt = 0; attempt < 20 && (m.id.info[0] == -8 || m.id.info[0] == -9); ++attempt) {
    m.id.icntl[13] *= 2;  // more workspace, as Ipopt does
    m.call(2);
  }
  const int info = m.id.info[0];
  if (info == -10) {
    detail_ = "MUMPS: numerically singular";
    return FactorStatus::kSingular;
  }
  if (info < 0) {
    detail_ = "MUMPS factorisation failed, INFO(1) = " + std::to_string(info);
    return FactorStatus::kIllConditioned;
  }
  negative_ = m.id.infog[11];
  return FactorStatus::kOk;
}

bool MumpsLdlt::solve(double* b) {
  Impl& m = *impl_;
  m.id.nrhs = 1;
  m.id.lrhs = m.id.n;
  m.id.rhs = b;
  m.call(3);
  return m.id.info[0] >= 0;
}

}  // namespace lunarsite::kkt
