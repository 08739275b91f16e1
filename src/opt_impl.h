/* fpeg: private parts of the optimizer (include/fpeg/optimize.h).
 *
 *   optimize.c     fpeg_optimize: the plan of each strategy, the result
 *   opt_check.c    names, options, algorithm parsing, fpeg_opt_check
 *   opt_problem.c  the problem (box, scaling, feasibility), evaluation log
 *   opt_sample.c   the global Sobol' stage, the starts, the explanation
 *   opt_local.c    one NLopt search, the continuation rounds */
#ifndef FPEG_OPT_IMPL_H
#define FPEG_OPT_IMPL_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include <nlopt.h>

#include "fail.h"
#include "clock.h"
#include "fpeg/error.h"
#include "fpeg/optimize.h"

#define fpeg_opt_fail(err, errlen, ...)                                        \
    fpeg_failf(err, errlen, FPEG_EINVAL, __VA_ARGS__)

/* Exact-penalty weight in normalised units (objective ~ 1, constraints
 * relative to their bounds). */
#define FPEG_OPT_PENALTY 10.0
/* Two points closer than this in u are the same point (NLopt rescales x and
 * may hand back x0 a rounding away from the x0 it was given). */
#define FPEG_OPT_SAME_U 1e-15
/* GN_* algorithms: their share of max_evals; the rest polishes. */
#define FPEG_OPT_GLOBAL_RUN_SHARE 0.8
/* The polish after a global algorithm starts with this step in u. */
#define FPEG_OPT_POLISH_STEP 0.05
/* auto: the local searches' first step, the sample spacing n_g^(-1/n),
 * kept inside these limits. */
#define FPEG_OPT_STEP_MIN 1e-3
#define FPEG_OPT_STEP_MAX 0.25
/* auto: starts closer than this many sample spacings count as one. */
#define FPEG_OPT_DISTINCT 2.0
/* auto: a local search gets at least this many cases per variable + 1,
 * fewer starts when the budget is small. */
#define FPEG_OPT_MIN_LOCAL 20
/* auto: rounds that continue searches which ran out of budget. */
#define FPEG_OPT_ROUNDS 4
/* MLSL's local searches stop at this xtol at the finest. */
#define FPEG_OPT_MLSL_XTOL 1e-4
/* Global-stage cases per batch between looks at the stop flags. */
#define FPEG_OPT_CHUNK 2048
/* Constraint functions: a min and a max per constrained output. */
#define FPEG_OPT_MAXG (2 * FPEG_OUT_COUNT)

typedef enum {
    FPEG_OPT_AUTO,       /* Sobol batch + COBYLA from the best points */
    FPEG_OPT_MULTISTART, /* a local algorithm from Sobol points */
    FPEG_OPT_GLOBAL      /* one global run + COBYLA polish */
} fpeg_opt_strategy;

typedef struct {
    fpeg_opt_strategy strategy;
    nlopt_algorithm main;
    nlopt_algorithm local; /* sub-algorithm of AUGLAG / MLSL, else -1 */
} fpeg_opt_algo;

typedef struct {
    fpeg_model model;
    fpeg_integrator integ;
    fpeg_params base;
    const fpeg_spec_opt *o;
    fpeg_opt_algo algo;
    int n;
    int m;                        /* constraint functions */
    int g_con[FPEG_OPT_MAXG];     /* constraint index j */
    double g_sign[FPEG_OPT_MAXG]; /* +1: value <= bound, -1: value >= bound */
    double g_bound[FPEG_OPT_MAXG];
    double g_scale[FPEG_OPT_MAXG];
    uint64_t seed;
    double deadline; /* monotonic seconds; INFINITY: none */
    /* the caller's options: the interrupt flag, the runners of the global
     * sample (batch) and of the local searches (searches), NULL: none */
    fpeg_opt_options op;
} fpeg_opt_problem;

typedef struct fpeg_opt_pool fpeg_opt_pool;

struct fpeg_opt_run {
    const fpeg_opt_problem *P;
    fpeg_opt_pool *pool; /* evaluates its cases (NULL: on its own) */
    int slot;            /* its place in the pool */
    int id;
    fpeg_opt_origin origin;
    double u0[FPEG_PARAM_COUNT];
    double step; /* first step in u; 0: NLopt's default */
    long budget; /* cases it may simulate */
    nlopt_algorithm alg, local;

    nlopt_opt opt;
    int penalty; /* constraints folded into the objective */
    double objscale;
    int have_scale;
    double f_worst; /* worst f of a case that ran (status ok) */
    int have_worst;

    /* the last point, so objective and constraints share one case */
    int have_last;
    double u_last[FPEG_PARAM_COUNT];
    double f_last, g_last[FPEG_OPT_MAXG];

    fpeg_opt_evals log;
    long evals;
    long best_row;   /* best feasible row in log, -1: none */
    double best_val; /* sense * objective there */
    long lv_row;     /* least-violating row whose case ran, -1: none */
    double lv_val;

    int stop_budget, stop_time, stop_interrupt, oom;
    nlopt_result result;
    int segments; /* searches run (auto continues unfinished ones) */
};
typedef struct fpeg_opt_run fpeg_opt_run;

/* opt_check.c */
int fpeg_opt_algo_parse(const char *text, fpeg_opt_algo *al, char *err,
                        size_t errlen);

/* opt_problem.c */
void fpeg_opt_problem_init(fpeg_opt_problem *P, const fpeg_spec *s,
                           const fpeg_opt_options *op, double t0);
void fpeg_opt_point(const fpeg_opt_problem *P, const double *u, double *x,
                    fpeg_params *p);
void fpeg_opt_params_from_x(const fpeg_opt_problem *P, const double *x,
                            fpeg_params *p);
int fpeg_opt_feasible(const fpeg_opt_problem *P, int status, double obj,
                      const double *cons);
double fpeg_opt_violation(const fpeg_opt_problem *P, const double *cons);
void fpeg_opt_evals_init(fpeg_opt_evals *e, int nvars, int ncons);
void fpeg_opt_evals_free(fpeg_opt_evals *e);
int fpeg_opt_evals_push(fpeg_opt_evals *e, int start, int index,
                        const double *x, double obj, const double *cons,
                        int feasible, int status);
int fpeg_opt_evals_append(fpeg_opt_evals *d, const fpeg_opt_evals *s);
void fpeg_opt_row(const fpeg_opt_problem *P, const fpeg_result *r, double *obj,
                  double *cons);

/* opt_local.c */
void fpeg_opt_run_init(fpeg_opt_run *R, const fpeg_opt_problem *P, int id,
                       fpeg_opt_origin origin, const double *u0);
void fpeg_opt_run_preload(fpeg_opt_run *R, const double *u, int status,
                          double obj, const double *cons);
void fpeg_opt_run_search(fpeg_opt_run *R);
long fpeg_opt_share(long total, int k, int i);
void fpeg_opt_continue(const fpeg_opt_problem *P, fpeg_opt_run *runs, int nruns,
                       long used_before, long b_min, double step, int threads);
void fpeg_opt_runs_free(fpeg_opt_run *runs, int k);
/* Runs sel[0..k-1]'s searches: through P->searches when there is one and
 * more than one search, else (or when it declines) on `threads` threads. */
void fpeg_opt_exec(const fpeg_opt_problem *P, fpeg_opt_run *const *sel, int k,
                   int threads);
void fpeg_opt_runs_exec(const fpeg_opt_problem *P, fpeg_opt_run *runs, int k,
                        int threads);
/* opt_pool.c: runs the searches runs[take(user)] (until take returns -1;
 * take is called under the pool's lock) on search threads of their own
 * whose cases are evaluated together, one batch a round, on `threads`
 * threads.  FPEG_OK, or FPEG_ENOMEM when no search thread could start
 * (nothing was taken then). */
typedef int (*fpeg_opt_take_fn)(void *user);
int fpeg_opt_pool_run(const fpeg_opt_problem *P, fpeg_opt_run *const *runs,
                      int k, fpeg_opt_take_fn take, void *take_user,
                      int threads);
/* A search thread's case: posted, and its result once the round ran. */
void fpeg_opt_pool_eval(fpeg_opt_pool *pool, int slot, const fpeg_params *p,
                        fpeg_result *r);

/* A search's whole state as bytes, for a run elsewhere (fpeg_opt_search_*
 * in fpeg/optimize.h): the size, and the bytes into buf. */
size_t fpeg_opt_run_packed_size(const fpeg_opt_run *R);
/* ... and the most it can be once its search has run. */
size_t fpeg_opt_run_packed_bound(const fpeg_opt_run *R);
void fpeg_opt_run_pack(const fpeg_opt_run *R, unsigned char *buf);
/* R's state from len bytes of fpeg_opt_run_pack (R's own log is freed
 * first), bound to P: FPEG_OK, FPEG_EINVAL for bytes that are not a search
 * of P's shape, FPEG_ENOMEM. */
int fpeg_opt_run_unpack(fpeg_opt_run *R, const fpeg_opt_problem *P,
                        const unsigned char *buf, size_t len);

/* opt_sample.c */
int fpeg_opt_sample(const fpeg_opt_problem *P, const double *u, size_t n,
                    int threads, fpeg_opt_evals *log, int *stop_interrupt,
                    int *stop_time);
void fpeg_opt_x_to_u(const fpeg_opt_problem *P, const double *x, double *u);
int fpeg_opt_pick(const fpeg_opt_problem *P, const fpeg_opt_evals *e, int k,
                  double dmin, size_t *rows);
int fpeg_opt_spec_start(const fpeg_opt_problem *P, double *u);
void fpeg_opt_explain(const fpeg_opt_problem *P, const fpeg_opt_evals *e,
                      char *buf, size_t len);

#endif
