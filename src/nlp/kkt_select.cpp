#include <PardisoLoader.h>
#include <dlfcn.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "lunarsite/kkt/structured_kkt.h"
#include "lunarsite/nlp/kkt_layout.hpp"
#include "nlp/kkt_select.hpp"

namespace lunarsite::detail {
namespace {

// Makes Ipopt's Pardiso slot hold the structured solver. Ipopt 3.11 opens "libpardiso.so" by
// that bare name whenever it builds its algorithm; the module liblunarsite_pardiso.so has
// that SONAME, so once it is open (by its full path, next to liblunarsite_kkt) Ipopt's dlopen
// finds it among the loaded objects. It is checked here first, since Ipopt aborts the process
// on a Pardiso library that lacks a symbol. Caller holds the build mutex (ipopt_adapter.cpp).
// Returns an empty string on success, else why not.
std::string load_structured_solver(const std::string& requested) {
  static std::vector<std::pair<std::string, void*>> opened;  // kept open for the process
  std::string path = requested;
  if (path.empty()) {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&lunarsite_kkt_abi_version), &info) == 0 || !info.dli_fname)
      return "cannot locate liblunarsite_kkt in this process";
    path = info.dli_fname;
    const auto slash = path.find_last_of('/');
    path = (slash == std::string::npos ? std::string() : path.substr(0, slash + 1)) + LUNARSITE_KKT_PARDISO_MODULE;
  }
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    const char* e = dlerror();
    return "cannot load " + path + ": " + (e ? e : "unknown error");
  }
  std::string why;
  for (const char* sym : {"pardisoinit", "pardiso", "pardiso_ipopt_newinterface"})
    if (why.empty() && !dlsym(h, sym)) why = path + " lacks " + sym;
  using VersionFn = int (*)();
  auto version = reinterpret_cast<VersionFn>(dlsym(h, "lunarsite_pardiso_module_abi_version"));
  if (why.empty() && (!version || version() != LUNARSITE_KKT_ABI_VERSION))
    why = path + " is not lunarsite's Pardiso module of ABI version " + std::to_string(LUNARSITE_KKT_ABI_VERSION);
  if (why.empty()) {
    // Ipopt must find this very object under the bare name.
    void* by_name = dlopen(LSL_PardisoLibraryName(), RTLD_NOW | RTLD_NOLOAD);
    if (by_name != h) why = std::string("\"") + LSL_PardisoLibraryName() + "\" does not resolve to " + path;
    if (by_name) dlclose(by_name);
  }
  for (const auto& [p, held] : opened) {
    if (why.empty() && p != path) why = "Ipopt already holds another Pardiso library (" + p + ")";
  }
  if (!why.empty() || !opened.empty()) {
    dlclose(h);  // already held, or not to be held
    return why;
  }
  opened.emplace_back(path, h);
  return {};
}

}  // namespace

bool use_structured(const NlpProblem& problem, const IpoptOptions& o, std::string& note) {
  if (o.kkt_solver == KktSolver::kMumps) return false;
  int middle = -1;
  const std::vector<int> stages = ipopt_kkt_stages(problem, o.kkt_split ? &middle : nullptr);
  if (stages.empty()) {
    if (o.kkt_solver == KktSolver::kStructured) note = "the problem has no stage layout; MUMPS used";
    return false;
  }
  const std::string why = load_structured_solver(o.kkt_library);
  if (!why.empty()) {
    note = "structured KKT solver unavailable (" + why + "); MUMPS used";
    return false;
  }
  lunarsite_kkt_layout layout{};
  layout.n = static_cast<int>(stages.size());
  layout.stage = stages.data();
  layout.rcond_min = o.kkt_rcond_min;
  layout.residual_tol = o.kkt_residual_tol;
  layout.refine_steps = o.kkt_refine_steps;
  layout.expected_negative = problem.num_constraints();  // Ipopt's required count: c and d rows
  layout.middle = middle;
  layout.threads = o.kkt_threads;
  layout.early_stop = o.kkt_early_stop ? 1 : 0;
  if (o.kkt_threads_now) {
    layout.threads_now = [](void* f) -> int {
      try {
        return (*static_cast<const std::function<int()>*>(f))();
      } catch (...) {
        return 1;  // a C callback must not throw; one thread is always right
      }
    };
    layout.threads_context = const_cast<std::function<int()>*>(&o.kkt_threads_now);
  }
  if (lunarsite_kkt_set_layout(&layout) != 0) {
    note = "invalid structured KKT options; MUMPS used";
    return false;
  }
  return true;
}
}  // namespace lunarsite::detail
