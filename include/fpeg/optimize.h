/* fpeg: the optimizer.  Searches the box of an `optimize:` spec for the
 * design that maximises (or minimises) one output subject to bounds on
 * others, with NLopt (Johnson, "The NLopt nonlinear-optimization package",
 * http://github.com/stevengj/nlopt) on simulated cases.
 *
 *   fpeg_spec *s = fpeg_spec_load(path, FPEG_SPEC_EXPECT_OPTIMIZE, err, n);
 *   fpeg_opt_options o;  fpeg_opt_options_default(&o);
 *   fpeg_opt_result *r;
 *   if (fpeg_optimize(s, &o, &r, err, n) == FPEG_OK && r->found)
 *       ... r->best_x, r->best, r->refined ...
 *   fpeg_opt_result_destroy(r);
 *
 * The search works in normalised variables u in [0, 1]^n; every evaluation is
 * one case built from the spec's unresolved base parameters plus the
 * variables, run by the lane engine.  A case whose status is not ok is
 * infeasible; NLopt only ever sees finite numbers (a penalty for those).
 * A design is feasible when its status is ok, the objective is finite and
 * every constraint holds exactly (min <= value <= max).
 *
 * Algorithms (the spec's `algorithm:`):
 *   auto       a deterministic global sample (Sobol, randomly shifted by the
 *              seed) of a quarter of max_evals, run in one batch; the best
 *              `starts` distinct feasible points (and the spec's start) then
 *              start LN_COBYLA searches with the constraints as NLopt
 *              inequality constraints, spread over threads (each start
 *              gets at least 20 (n+1) cases: fewer starts on a small
 *              budget).  Budget a search leaves unused goes to searches
 *              that ran out of it, restarted from their best point.
 *   LN_*       a multistart of that local algorithm from the spec's start and
 *              `starts` points of the shifted Sobol sequence.  LN_COBYLA takes
 *              the constraints; the others (LN_BOBYQA, LN_SBPLX,
 *              LN_NELDERMEAD, LN_PRAXIS, LN_NEWUOA_BOUND) see them as an exact
 *              penalty.  AUGLAG[+LN_x] (default LN_SBPLX) is a multistart too.
 *   GN_*       one run of that global algorithm over the whole box (penalty,
 *              unless it takes constraints: GN_ISRES, GN_ORIG_DIRECT[_L]),
 *              then an LN_COBYLA polish from its best point.  G_MLSL[_LDS]
 *              [+LN_x] (default LN_COBYLA) is global too.  `starts` is not
 *              used.
 * Gradient-based algorithms (LD_*, GD_*) are refused: a simulated case has no
 * derivatives.  Names follow nlopt_algorithm_to_string, with or without the
 * NLOPT_ prefix, in any case.
 *
 * Determinism: every start's search depends only on the spec, its start id
 * and seeds derived from `seed` and that id, never on the thread count or the
 * order in which threads finish; the best design is the best feasible
 * evaluation over all of them, ties going to the lowest start id, then the
 * earliest evaluation.  Only max_time and an interrupt make a result depend
 * on timing.
 *
 * Threads: fpeg_optimize runs cases over OpenMP threads and calls no HDF5;
 * fpeg_opt_write_h5 is single-threaded (HDF5's serial build). */
#ifndef FPEG_OPTIMIZE_H
#define FPEG_OPTIMIZE_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "fpeg/engine.h"
#include "fpeg/error.h"
#include "fpeg/h5out.h"
#include "fpeg/params.h"
#include "fpeg/spec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Why the search ended.  Precedence when several apply: interrupted, then
 * max_time, then max_evals, then converged. */
#define FPEG_OPT_STOP_LIST(X)                                                  \
    X(CONVERGED, "converged")                                                  \
    X(MAX_EVALS, "max_evals")                                                  \
    X(MAX_TIME, "max_time")                                                    \
    X(INTERRUPTED, "interrupted")

typedef enum {
#define FPEG_X(id, name) FPEG_OPT_STOP_##id,
    FPEG_OPT_STOP_LIST(FPEG_X)
#undef FPEG_X
        FPEG_OPT_STOP_COUNT
} fpeg_opt_stop;

const char *fpeg_opt_stop_str(fpeg_opt_stop s);

/* Where a start came from. */
#define FPEG_OPT_ORIGIN_LIST(X)                                                \
    X(SPEC, "spec start")                                                      \
    X(SAMPLE, "best of the global sample")                                     \
    X(SOBOL, "Sobol point")                                                    \
    X(GLOBAL, "global algorithm")                                              \
    X(POLISH, "LN_COBYLA polish")

typedef enum {
#define FPEG_X(id, name) FPEG_OPT_ORIGIN_##id,
    FPEG_OPT_ORIGIN_LIST(FPEG_X)
#undef FPEG_X
        FPEG_OPT_ORIGIN_COUNT
} fpeg_opt_origin;

const char *fpeg_opt_origin_str(fpeg_opt_origin o);
/* NLopt's name of an nlopt_result ("XTOL_REACHED", ...). */
const char *fpeg_opt_nlopt_str(int code);

/* One local search of the optimizer, opaque (fpeg_opt_options.searches). */
typedef struct fpeg_opt_run fpeg_opt_search;

typedef struct {
    int threads; /* <= 0: the OpenMP default */
    /* NULL, or a flag (set by a SIGINT handler) polled at every evaluation:
     * nonzero stops the search cleanly, keeping the best so far. */
    const volatile sig_atomic_t *interrupt;
    int refine_factor;      /* the best design is re-run at this many
                             * times steps_per_cycle (default 4) */
    double refine_rtol;     /* a larger relative disagreement is flagged
                             * (default 1e-6) */
    double global_fraction; /* auto: share of max_evals for the global
                             * sample (default 0.25) */
    double active_rtol;     /* a constraint within this relative distance
                             * of its bound is active (default 0.01) */
    /* NULL (the default): the global sample runs through fpeg_run_batch.
     * Else it runs through batch, which must give what fpeg_run_batch gives
     * (results[i] of cases[i], bit for bit) and return FPEG_OK or an
     * fpeg_err; the MPI build spreads the sample over its ranks so. */
    int (*batch)(void *user, fpeg_model model, const fpeg_integrator *in,
                 const fpeg_params *cases, fpeg_result *results, size_t n,
                 int threads);
    void *batch_user;
    /* NULL (the default): the local searches of one stage (the starts,
     * then each continuation round) run on this process's threads.  Else
     * searches runs them: runs[0..k-1] are independent, each is finished
     * with fpeg_opt_search_exec wherever it runs (the MPI build ships them
     * to other ranks and back), and it returns FPEG_OK once every one holds
     * its finished state, or an fpeg_err having touched none (they then run
     * here).  The answer does not depend on where a search ran. */
    int (*searches)(void *user, fpeg_opt_search *const *runs, int k,
                    int threads);
    void *searches_user;
} fpeg_opt_options;

void fpeg_opt_options_default(fpeg_opt_options *o);
/* Runs one search handed to fpeg_opt_options.searches, on the calling
 * thread (any thread: searches share nothing). */
void fpeg_opt_search_exec(fpeg_opt_search *run);

/* Every evaluation, in output order: the global sample (start -1), then each
 * start's evaluations in the order its search made them, starts by id. */
typedef struct {
    size_t n;
    int nvars, ncons;
    int32_t *start;    /* -1: the global sample; else the start id */
    int32_t *index;    /* 0, 1, ... within its start */
    double *x;         /* n x nvars, SI */
    double *objective; /* the objective output (NaN where undefined) */
    double *cons;      /* n x ncons: each constrained output */
    signed char *feasible;
    signed char *status; /* fpeg_status */
    size_t cap;          /* allocated rows (private) */
} fpeg_opt_evals;

typedef struct {
    int id;
    fpeg_opt_origin origin;
    double x0[FPEG_PARAM_COUNT]; /* the start point, SI, per variable */
    long evals;                  /* cases this start simulated */
    int segments;                /* local searches run (auto restarts one
                                  * that ran out of budget from its best
                                  * point while budget is left) */
    int nlopt_result;            /* what nlopt_optimize returned */
    int found;                   /* it evaluated a feasible design */
    double best;                 /* its best feasible objective */
} fpeg_opt_start_info;

typedef struct {
    fpeg_model model;
    fpeg_spec_opt opt; /* the problem, copied from the spec */
    char plan[160];    /* what ran, e.g. "auto: 1000 Sobol + 8 x LN_COBYLA" */
    fpeg_opt_evals evals;
    int nstarts;
    fpeg_opt_start_info *starts;

    int found;                       /* a feasible design was evaluated */
    size_t best_eval;                /* its row in evals */
    double best_x[FPEG_PARAM_COUNT]; /* per variable, SI */
    fpeg_params best_params;         /* base + variables, unresolved */
    fpeg_result best;                /* at best_steps (the spec's) */
    fpeg_result refined;             /* at refine_steps */
    int best_steps, refine_steps;
    double refine_rel; /* largest relative change of the objective and the
                        * constrained outputs under refinement */
    int refine_output; /* the output (fpeg_output_id) that moved most */
    int refine_warn;   /* refine_rel > refine_rtol or the status changed */

    fpeg_opt_stop stop;
    double wall_s;
    int threads; /* OpenMP threads used */
    /* When nothing feasible was found: the most common reason, e.g.
     * "gap < 50 mm (1000 of 1000 evaluations; largest gap 33.8 mm)". */
    char failure[384];
} fpeg_opt_result;

/* Checks what the parser leaves to the optimizer: a known, derivative-free
 * algorithm; objective and constraints defined for the model; at most
 * FPEG_SPEC_SOBOL_MAX_DIM variables.  0, or FPEG_EINVAL with
 * "FILE:LINE:COLUMN: message" (or "FILE: optimize: ..." where the key cannot
 * be located in the text) in err. */
int fpeg_opt_check(const fpeg_spec *s, char *err, size_t errlen);

/* Runs the search.  FPEG_OK with *out set (found may still be 0: nothing
 * feasible; see failure), or an error code with a message in err and *out
 * NULL.  o NULL: the defaults. */
int fpeg_optimize(const fpeg_spec *s, const fpeg_opt_options *o,
                  fpeg_opt_result **out, char *err, size_t errlen);

void fpeg_opt_result_destroy(fpeg_opt_result *r); /* NULL is a no-op */

/* The objective of spec o for result r: the output, or for a `fit:` the
 * weighted misfit sum w ((out - target) / target)^2 (NAN when an output is
 * not finite). */
double fpeg_opt_objective_value(const fpeg_spec_opt *o, const fpeg_result *r);
/* Name, dimension and long name of output id, or of the objective `fit`
 * when id is FPEG_OPT_FIT. */
const fpeg_output_info *fpeg_opt_output_info(int id);
/* Whether constraint j of o is a fit output (unbounded, logged only). */
int fpeg_opt_is_fit_entry(const fpeg_spec_opt *o, int j);

/* Constraint j (0 .. opt.ncons-1) against a result: bit 1 when its min and
 * bit 2 when its max is within active_rtol of the bound (relative to the
 * bound's magnitude; both bounds' span when that is 0). */
int fpeg_opt_active(const fpeg_opt_result *r, int j, const fpeg_result *res,
                    double active_rtol);

/* A value in the unit engineers read (mm, bar, kg, Hz, W, N s/m, ...), e.g.
 * "35 mm".  Returns buf. */
const char *fpeg_opt_format(char *buf, size_t len, fpeg_dim dim, double si);

/* Writes every evaluation, the best design and its refinement to path (HDF5,
 * netCDF-4 compatible: dimension `eval`), atomically as fpeg_h5_write_sweep
 * does.  meta as for sweep files (title defaults to "fpeg optimize").
 * FPEG_OK, or an fpeg_err with a message naming the file in err. */
int fpeg_opt_write_h5(const char *path, const fpeg_opt_result *r,
                      const fpeg_h5_meta *meta, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
