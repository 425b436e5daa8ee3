#ifndef LUNARSITE_KKT_STRUCTURED_KKT_H
#define LUNARSITE_KKT_STRUCTURED_KKT_H
/* @file kkt/structured_kkt.h
 * liblunarsite_kkt: a stage-structured LDL^T for the KKT systems of a direct transcription,
 * behind the Pardiso (Basel >= 4.0) ABI that Ipopt 3.11 loads at run time for
 * linear_solver = pardiso. docs/kkt-solver.md describes the algorithm, the side channel and
 * the fallback.
 *
 * The side channel: before Ipopt factorises, the calling thread states which stage each row
 * of Ipopt's KKT matrix belongs to (lunarsite_kkt_set_layout). At each symbolic phase the
 * solver checks the matrix's pattern against that layout: rows may couple within a stage,
 * to the neighbouring stages and to the border (stage -1) only. A pattern that does not fit,
 * a missing layout, a singular or ill-conditioned stage pivot, or a solve whose residual is
 * too large after refinement falls back to the library's own call of Debian's MUMPS. The
 * layout only orders the elimination: a wrong one costs speed, never accuracy.
 *
 * Everything here is per thread (Ipopt calls the solver on the thread that runs the solve), but
 * the cores the solves share (lunarsite_kkt_set_cores) and the MUMPS lock.
 */
/* The library is built with hidden visibility: it exports these functions (and, for the project's
 * own tests, its internal solver classes), but no template instantiation of Eigen's, which a
 * program linking another Eigen would otherwise replace at load time. */
#ifndef LUNARSITE_KKT_API
#define LUNARSITE_KKT_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define LUNARSITE_KKT_ABI_VERSION 5

typedef struct lunarsite_kkt_layout {
  int n;              /* KKT dimension the layout is for */
  const int* stage;   /* n entries: stage of each KKT row (>= 0), or -1 for the border */
  double rcond_min;   /* stage pivots with a smaller reciprocal condition estimate fall back */
  double residual_tol;  /* a solve falls back when |b - A x|_inf > tol (|A|_inf |x|_inf + |b|_inf) */
  int refine_steps;   /* iterative refinement steps before that test gives up */
  int force_mumps;    /* nonzero: every factorisation by MUMPS (for comparisons) */
  int expected_negative;  /* negative eigenvalues Ipopt requires (its constraint rows), or -1.
                           * Fewer are reported as expected_negative + 1, since Ipopt 3.11's
                           * Pardiso interface reads max(IPARM(23), required) and would miss
                           * them (docs/kkt-solver.md). */
  int middle;         /* stage id of a split elimination's middle stage (docs/kkt-solver.md), or -1:
                       * stage by stage from the first. The stages after it must be grouped for
                       * an elimination from the last. */
  int threads;        /* 1, or 2: a split elimination's backward chain on a worker thread that
                       * spins for 2 ms after each task. The same results either way. Two only
                       * while the process's live solves leave a core for it (lunarsite_kkt_set_cores). */
  int (*threads_now)(void* context);  /* or NULL. Else called on the solving thread at the start of
                       * every factorisation and solve: 2 (or more) runs that call on two threads,
                       * anything else on one, in place of `threads`. The same results either way,
                       * so a caller can give a solve the second core once it runs alone. */
  void* threads_context;  /* passed to threads_now */
  int early_stop;     /* nonzero: a factorisation whose eliminated stages already prove more than
                       * expected_negative negative eigenvalues stops there and reports
                       * expected_negative + 1 (docs/kkt-solver.md). The same verdict for Ipopt. */
} lunarsite_kkt_layout;

typedef struct lunarsite_kkt_stats {
  long structured_factorizations; /* factorisations done by the stage LDL^T */
  long split_factorizations;      /* of those, split toward a middle stage */
  long threaded_factorizations;   /* of those, with the backward chain on the worker thread */
  long mumps_factorizations;      /* factorisations done by the MUMPS fallback */
  long solves;                    /* right-hand sides solved */
  long refinement_steps;          /* iterative refinement steps taken */
  long residual_fallbacks;        /* solves handed to MUMPS for their residual */
  long early_stops;               /* structured factorisations stopped early (wrong inertia) */
  char last_fallback[200];        /* why the last fallback happened ("" if none) */
} lunarsite_kkt_stats;

/* Copies the layout for this thread's next symbolic phases. 0 on success, -1 if invalid. */
LUNARSITE_KKT_API int lunarsite_kkt_set_layout(const lunarsite_kkt_layout* layout);
LUNARSITE_KKT_API void lunarsite_kkt_clear_layout(void);
/* The process-wide lock around Debian's sequential MUMPS, whose MPI stub keeps global state:
 * no two calls into it may overlap. This library's MUMPS fallback takes it for each call; a
 * caller that runs Ipopt with Ipopt's own MUMPS holds it for the whole solve. Recursive. */
LUNARSITE_KKT_API void lunarsite_kkt_mumps_lock(void);
LUNARSITE_KKT_API void lunarsite_kkt_mumps_unlock(void);
/* This thread's counters since the last reset. */
LUNARSITE_KKT_API void lunarsite_kkt_get_stats(lunarsite_kkt_stats* stats);
LUNARSITE_KKT_API void lunarsite_kkt_reset_stats(void);
LUNARSITE_KKT_API int lunarsite_kkt_abi_version(void);
/* Process-wide. A solve asked for two threads (threads or threads_now above) runs a call on two
 * only while 2 x (the solves alive in this library, lunarsite_kkt_live_solvers) <= the cores the
 * process's solves share: the worker threads spin between tasks, and more of them than cores
 * cost several times the time. One thread or two, the results are the same bits. The cores are
 * those of the process's affinity mask at the first call, unless set here (0: back to that);
 * a process under a CPU quota that its mask does not show should set them. Other processes are
 * not counted: with the cores not set, a solve allowed two threads also times probes of its
 * factorisations on one thread and on two, and keeps the second only while it pays
 * (docs/kkt-solver.md, "Other processes"). Cores set here are taken as the process's own: no
 * probes. */
LUNARSITE_KKT_API void lunarsite_kkt_set_cores(int cores);
LUNARSITE_KKT_API int lunarsite_kkt_cores(void);
LUNARSITE_KKT_API int lunarsite_kkt_live_solvers(void);

/* The Pardiso ABI (Basel >= 4.0, as Ipopt 3.11's PardisoLoader calls it). Only mtype -2
 * (real symmetric indefinite) and phases 11, 12, 13, 22, 23, 33, 0 and -1 are supported.
 * IPARM on output: [6] refinement steps, [13] perturbed pivots (always 0), [21] positive and
 * [22] negative eigenvalues. With iparm[5] = 1 the solution overwrites b, else it goes to x.
 * The values a are read, not copied: as with Pardiso, pass them with the solve phase too (the
 * residual of each solution, and a fallback to MUMPS, use the values given there), and keep
 * them alive and unchanged between a factorisation and its solves.
 *
 * Ipopt 3.11 opens its Pardiso library by the bare name "libpardiso.so" each time it builds
 * its algorithm. The module liblunarsite_pardiso.so, installed next to this library, has that
 * SONAME and exports pardisoinit, pardiso and pardiso_ipopt_newinterface, which call these
 * two; once lunarsite has opened the module by its full path, Ipopt's dlopen finds it among
 * the loaded objects by its SONAME. No file named libpardiso.so and no environment variable
 * are involved. */
LUNARSITE_KKT_API void lunarsite_kkt_pardisoinit(void* pt, const int* mtype, const int* solver, int* iparm,
                                                 double* dparm, int* error);
LUNARSITE_KKT_API void lunarsite_kkt_pardiso(void** pt, const int* maxfct, const int* mnum, const int* mtype,
                                             const int* phase, const int* n, const double* a, const int* ia,
                                             const int* ja, const int* perm, const int* nrhs, int* iparm,
                                             const int* msglvl, double* b, double* x, int* error, double* dparm);
/* The module's file name, in the directory of liblunarsite_kkt. */
#define LUNARSITE_KKT_PARDISO_MODULE "liblunarsite_pardiso.so"

#ifdef __cplusplus
}
#endif
#endif
