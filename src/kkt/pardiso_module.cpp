// liblunarsite_pardiso.so: the names Ipopt 3.11's Pardiso loader looks up (SONAME
// libpardiso.so), forwarding to liblunarsite_kkt. See lunarsite/kkt/structured_kkt.h.
#include "lunarsite/kkt/structured_kkt.h"

extern "C" {

__attribute__((visibility("default"))) void pardiso_ipopt_newinterface(void) {}

__attribute__((visibility("default"))) void pardisoinit(void* pt, const int* mtype, const int* solver, int* iparm,
                                                        double* dparm, int* error) {
  lunarsite_kkt_pardisoinit(pt, mtype, solver, iparm, dparm, error);
}

__attribute__((visibility("default"))) void pardiso(void** pt, const int* maxfct, const int* mnum, const int* mtype,
                                                    const int* phase, const int* n, const double* a, const int* ia,
                                                    const int* ja, const int* perm, const int* nrhs, int* iparm,
                                                    const int* msglvl, double* b, double* x, int* error,
                                                    double* dparm) {
  lunarsite_kkt_pardiso(pt, maxfct, mnum, mtype, phase, n, a, ia, ja, perm, nrhs, iparm, msglvl, b, x, error, dparm);
}

__attribute__((visibility("default"))) int lunarsite_pardiso_module_abi_version(void) {
  return LUNARSITE_KKT_ABI_VERSION;
}
}
