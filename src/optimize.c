/* fpeg: the optimizer (include/fpeg/optimize.h).
 *
 * Methods:
 *  - the global stage: Sobol' points (Sobol', USSR Comput. Math. Math. Phys.
 *    7 (1967) 86, via GSL's gsl_qrng_sobol) under a Cranley-Patterson
 *    rotation (Cranley & Patterson, SIAM J. Numer. Anal. 13 (1976) 904): one
 *    uniform shift per variable drawn from the seed, u = frac(s + shift),
 *    which keeps the sequence low-discrepancy and lets the seed matter;
 *  - local searches: COBYLA (Powell, "A direct search optimization method
 *    that models the objective and constraint functions by linear
 *    interpolation", Advances in Optimization and Numerical Analysis, 1994)
 *    through NLopt, constraints as NLopt inequality constraints scaled by
 *    their bounds;
 *  - algorithms that take no constraints see an exact (l1) penalty,
 *    f + rho sum max(0, g_i) (Fletcher, Practical Methods of Optimization,
 *    2nd ed., 1987, ch. 12.3), exact for rho above the largest Lagrange
 *    multiplier of the normalised problem.
 *
 * The objective NLopt minimises is f = -sense objective / scale, the
 * constraints g_i = (min - value) / |min| <= 0 and (value - max) / |max| <=
 * 0.  A case that fails (status not ok) gets f = (worst f seen) + 1 and its
 * undefined constraints +1: finite, worse than anything feasible.  NLopt
 * 2.7.1's COBYLA can return a worse point than one it evaluated, so the best
 * feasible evaluation is tracked here, never taken from NLopt. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/optimize.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include <omp.h>

#include "design.h"
#include "opt_impl.h"

/* -------------------------------------------------------------- the driver */

static int fpeg_opt_fail_nomem(char *err, size_t errlen)
{
    if (err && errlen)
        snprintf(err, errlen, "optimize: out of memory");
    return FPEG_ENOMEM;
}

/* The state of one fpeg_optimize call, handed from stage to stage. */
typedef struct {
    fpeg_opt_problem P;
    fpeg_opt_options op;
    const fpeg_spec_opt *o;
    int threads;
    fpeg_opt_evals sample; /* the global stage (auto), start -1 */
    fpeg_opt_run *runs;
    int nruns;
    double *u; /* Sobol' points in [0, 1]^n */
    int stop_int, stop_time, stop_budget, converged_all;
    fpeg_opt_result *R;
} fpeg_opt_driver;

/* auto, stage 1: the global sample on all lanes and threads; the scale of
 * the objective and its worst value among the cases that ran. */
static int fpeg_opt_auto_sample(fpeg_opt_driver *D, long ng, double *fscale,
                                double *fworst, int *have_worst)
{
    const fpeg_opt_problem *P = &D->P;
    const fpeg_opt_evals *e = &D->sample;
    D->u = malloc((size_t)ng * (size_t)P->n * sizeof *D->u);
    if (!D->u || fpeg_design_sobol_shifted((size_t)ng, P->n, P->seed, D->u) ||
        fpeg_opt_sample(P, D->u, (size_t)ng, D->threads, &D->sample,
                        &D->stop_int, &D->stop_time))
        return FPEG_ENOMEM;
    if ((long)e->n < ng)
        D->converged_all = 0;
    *fscale = 0.0;
    *fworst = 0.0;
    *have_worst = 0;
    for (size_t j = 0; j < e->n; j++)
        if (e->status[j] == FPEG_STATUS_OK && isfinite(e->objective[j])) {
            double f = -(double)D->o->sense * e->objective[j];
            if (fabs(e->objective[j]) > *fscale)
                *fscale = fabs(e->objective[j]);
            if (!*have_worst || f > *fworst)
                *fworst = f;
            *have_worst = 1;
        }
    if (!(*fscale > 0))
        *fscale = 1.0;
    return FPEG_OK;
}

/* auto, stage 2: how many local searches the rest of the budget allows, at
 * least FPEG_OPT_MIN_LOCAL cases per variable + 1 each. */
static int fpeg_opt_auto_count(int starts, int has_spec, long rest, long b_min)
{
    int k = starts;
    if ((long)k + has_spec > rest / b_min)
        k = (int)(rest / b_min - has_spec);
    if (k < 1 && !has_spec)
        k = rest > 0 ? 1 : 0;
    return k < 0 ? 0 : k;
}

/* auto, stage 2: the runs from the spec's start (first, when given) and the
 * chosen sample rows, sharing the rest of the budget. */
static void fpeg_opt_auto_runs(fpeg_opt_driver *D, const size_t *rows,
                               int has_spec, const double *us, double h,
                               long rest, double fscale, double fworst,
                               int have_worst)
{
    const fpeg_opt_problem *P = &D->P;
    const fpeg_opt_evals *e = &D->sample;
    for (int i = 0; i < D->nruns; i++) {
        fpeg_opt_run *Rn = &D->runs[i];
        double ui[FPEG_PARAM_COUNT];
        int from_spec = has_spec && i == 0;
        size_t row = from_spec ? 0 : rows[i - has_spec];
        if (from_spec) {
            fpeg_opt_run_init(Rn, P, i, FPEG_OPT_ORIGIN_SPEC, us);
        } else {
            fpeg_opt_x_to_u(P, e->x + row * (size_t)P->n, ui);
            fpeg_opt_run_init(Rn, P, i, FPEG_OPT_ORIGIN_SAMPLE, ui);
        }
        Rn->objscale = fscale;
        Rn->have_scale = 1;
        Rn->f_worst = fworst / fscale;
        Rn->have_worst = have_worst;
        Rn->step = h;
        Rn->budget = fpeg_opt_share(rest, D->nruns, i);
        if (!from_spec)
            fpeg_opt_run_preload(Rn, Rn->u0, e->status[row], e->objective[row],
                                 e->cons + row * (size_t)D->o->ncons);
    }
}

/* auto: a Sobol' sample of the box, then LN_COBYLA from its best distinct
 * points (and the spec's start), then continuation rounds. */
static int fpeg_opt_plan_auto(fpeg_opt_driver *D)
{
    const fpeg_opt_problem *P = &D->P;
    const fpeg_spec_opt *o = D->o;
    long ng = lround(D->op.global_fraction * (double)o->max_evals);
    double us[FPEG_PARAM_COUNT], h, fscale, fworst;
    int k, has_spec, have_worst, stopped;
    size_t *rows;
    long rest, b_min;
    if (ng < 1)
        ng = 1;
    if (ng > o->max_evals)
        ng = o->max_evals;
    if (fpeg_opt_auto_sample(D, ng, &fscale, &fworst, &have_worst))
        return FPEG_ENOMEM;
    h = pow((double)ng, -1.0 / (double)P->n);
    if (h < FPEG_OPT_STEP_MIN)
        h = FPEG_OPT_STEP_MIN;
    if (h > FPEG_OPT_STEP_MAX)
        h = FPEG_OPT_STEP_MAX;
    rest = o->max_evals - (long)D->sample.n;
    has_spec = rest > 0 && fpeg_opt_spec_start(P, us);
    b_min = (long)FPEG_OPT_MIN_LOCAL * (P->n + 1);
    k = fpeg_opt_auto_count(o->starts, has_spec, rest, b_min);
    rows = malloc(((size_t)k + 1) * sizeof *rows);
    if (!rows)
        return FPEG_ENOMEM;
    stopped = D->stop_int || D->stop_time;
    k = stopped ? 0
                : fpeg_opt_pick(P, &D->sample, k, FPEG_OPT_DISTINCT * h, rows);
    if (stopped)
        has_spec = 0;
    D->nruns = k < 0 ? 0 : k + has_spec;
    D->runs = calloc((size_t)(D->nruns ? D->nruns : 1), sizeof *D->runs);
    if (k < 0 || !D->runs) {
        free(rows);
        return FPEG_ENOMEM;
    }
    fpeg_opt_auto_runs(D, rows, has_spec, us, h, rest, fscale, fworst,
                       have_worst);
    free(rows);
    snprintf(D->R->plan, sizeof D->R->plan,
             "auto: %zu-point Sobol sample + %d LN_COBYLA start%s", D->sample.n,
             D->nruns, D->nruns == 1 ? "" : "s");
    fpeg_opt_runs_exec(P, D->runs, D->nruns, D->threads);
    fpeg_opt_continue(P, D->runs, D->nruns, (long)D->sample.n, b_min, h,
                      D->threads);
    return FPEG_OK;
}

/* "LN_SBPLX", "AUGLAG+LN_SBPLX" */
static void fpeg_opt_algo_name(const fpeg_opt_algo *a, char *buf, size_t len)
{
    snprintf(buf, len, "%s%s%s", nlopt_algorithm_to_string(a->main),
             (int)a->local >= 0 ? "+" : "",
             (int)a->local >= 0 ? nlopt_algorithm_to_string(a->local) : "");
}

/* A local algorithm from the spec's start and `starts` Sobol' points. */
static int fpeg_opt_plan_multistart(fpeg_opt_driver *D)
{
    const fpeg_opt_problem *P = &D->P;
    const fpeg_spec_opt *o = D->o;
    double us[FPEG_PARAM_COUNT];
    char name[128];
    int has_spec = fpeg_opt_spec_start(P, us), k = o->starts;
    if ((long)k + has_spec > o->max_evals)
        k = (int)(o->max_evals - has_spec > 0 ? o->max_evals - has_spec : 0);
    D->nruns = k + has_spec;
    D->u = malloc(((size_t)k + 1) * (size_t)P->n * sizeof *D->u);
    D->runs = calloc((size_t)D->nruns, sizeof *D->runs);
    if (!D->u || !D->runs ||
        (k > 0 && fpeg_design_sobol_shifted((size_t)k, P->n, P->seed, D->u)))
        return FPEG_ENOMEM;
    for (int i = 0; i < D->nruns; i++) {
        fpeg_opt_run *Rn = &D->runs[i];
        if (has_spec && i == 0)
            fpeg_opt_run_init(Rn, P, i, FPEG_OPT_ORIGIN_SPEC, us);
        else
            fpeg_opt_run_init(Rn, P, i, FPEG_OPT_ORIGIN_SOBOL,
                              D->u + (size_t)(i - has_spec) * (size_t)P->n);
        Rn->alg = P->algo.main;
        Rn->local = P->algo.local;
        Rn->budget = fpeg_opt_share(o->max_evals, D->nruns, i);
    }
    fpeg_opt_algo_name(&P->algo, name, sizeof name);
    snprintf(D->R->plan, sizeof D->R->plan, "%s multistart from %d point%s",
             name, D->nruns, D->nruns == 1 ? "" : "s");
    fpeg_opt_runs_exec(P, D->runs, D->nruns, D->threads);
    return FPEG_OK;
}

/* After a global run: LN_COBYLA from its best point with what is left. */
static void fpeg_opt_polish(fpeg_opt_driver *D)
{
    const fpeg_opt_problem *P = &D->P;
    const fpeg_opt_run *G = &D->runs[0];
    fpeg_opt_run *Q = &D->runs[1];
    long row = G->best_row >= 0 ? G->best_row : G->lv_row;
    double ub[FPEG_PARAM_COUNT];
    if (G->oom || G->stop_interrupt || G->stop_time || row < 0 ||
        D->o->max_evals - G->evals <= 0)
        return;
    fpeg_opt_x_to_u(P, G->log.x + (size_t)row * (size_t)P->n, ub);
    fpeg_opt_run_init(Q, P, 1, FPEG_OPT_ORIGIN_POLISH, ub);
    Q->objscale = G->objscale;
    Q->have_scale = 1;
    Q->f_worst = G->f_worst;
    Q->have_worst = G->have_worst;
    Q->step = FPEG_OPT_POLISH_STEP;
    Q->budget = D->o->max_evals - G->evals;
    fpeg_opt_run_preload(Q, ub, G->log.status[row], G->log.objective[row],
                         G->log.cons + (size_t)row * (size_t)D->o->ncons);
    D->nruns = 2;
    fpeg_opt_run_search(Q);
}

/* One global run, then COBYLA from its best point. */
static int fpeg_opt_plan_global(fpeg_opt_driver *D)
{
    const fpeg_opt_problem *P = &D->P;
    double us[FPEG_PARAM_COUNT];
    char name[128];
    long b0 = lround(FPEG_OPT_GLOBAL_RUN_SHARE * (double)D->o->max_evals);
    fpeg_opt_run *G;
    if (b0 < 1)
        b0 = 1;
    if (!fpeg_opt_spec_start(P, us))
        for (int i = 0; i < P->n; i++)
            us[i] = 0.5;
    D->runs = calloc(2, sizeof *D->runs);
    if (!D->runs)
        return FPEG_ENOMEM;
    G = &D->runs[0];
    fpeg_opt_run_init(G, P, 0, FPEG_OPT_ORIGIN_GLOBAL, us);
    G->alg = P->algo.main;
    G->local = P->algo.local;
    G->budget = b0;
    D->nruns = 1;
    fpeg_opt_run_search(G);
    fpeg_opt_algo_name(&P->algo, name, sizeof name);
    snprintf(D->R->plan, sizeof D->R->plan, "%s, then LN_COBYLA polish", name);
    fpeg_opt_polish(D);
    return FPEG_OK;
}

/* Stage 3: every evaluation in order (the sample, then each run) and what
 * each start did; the stop flags of all runs. */
static int fpeg_opt_collect(fpeg_opt_driver *D)
{
    fpeg_opt_result *R = D->R;
    if (fpeg_opt_evals_append(&R->evals, &D->sample))
        return FPEG_ENOMEM;
    R->starts = calloc((size_t)(D->nruns ? D->nruns : 1), sizeof *R->starts);
    if (!R->starts)
        return FPEG_ENOMEM;
    R->nstarts = D->nruns;
    for (int i = 0; i < D->nruns; i++) {
        const fpeg_opt_run *Rn = &D->runs[i];
        fpeg_opt_start_info *si = &R->starts[i];
        double x0[FPEG_PARAM_COUNT];
        fpeg_params dummy;
        nlopt_result res = Rn->result;
        if (Rn->oom || fpeg_opt_evals_append(&R->evals, &Rn->log))
            return FPEG_ENOMEM;
        si->id = Rn->id;
        si->origin = Rn->origin;
        fpeg_opt_point(&D->P, Rn->u0, x0, &dummy);
        memcpy(si->x0, x0, (size_t)D->P.n * sizeof *x0);
        si->evals = Rn->evals;
        si->segments = Rn->segments;
        si->nlopt_result = (int)res;
        si->found = Rn->best_row >= 0;
        si->best = si->found ? Rn->log.objective[Rn->best_row] : NAN;
        D->stop_int |= Rn->stop_interrupt;
        D->stop_time |= Rn->stop_time;
        if (Rn->stop_budget || res == NLOPT_MAXEVAL_REACHED)
            D->stop_budget = 1;
        /* ROUNDOFF_LIMITED: it got as close as rounding lets it (a search
         * at a tight xtol_rel), converged too, not out of budget */
        if (!(res == NLOPT_SUCCESS || res == NLOPT_XTOL_REACHED ||
              res == NLOPT_FTOL_REACHED || res == NLOPT_STOPVAL_REACHED ||
              res == NLOPT_ROUNDOFF_LIMITED))
            D->converged_all = 0;
    }
    return FPEG_OK;
}

/* Why the search ended (precedence in optimize.h). */
static fpeg_opt_stop fpeg_opt_stop_reason(const fpeg_opt_driver *D)
{
    int budget = D->stop_budget;
    if (D->P.algo.strategy == FPEG_OPT_GLOBAL && !D->stop_int && !D->stop_time)
        budget = budget || D->runs[0].result == NLOPT_MAXEVAL_REACHED;
    if (D->stop_int || (D->P.op.interrupt && *D->P.op.interrupt))
        return FPEG_OPT_STOP_INTERRUPTED;
    if (D->stop_time)
        return FPEG_OPT_STOP_MAX_TIME;
    if (budget || !D->converged_all)
        return FPEG_OPT_STOP_MAX_EVALS;
    return FPEG_OPT_STOP_CONVERGED;
}

/* The best feasible evaluation over all, the first of equals. */
static void fpeg_opt_find_best(fpeg_opt_result *R, int sense)
{
    double bestval = 0.0;
    for (size_t r = 0; r < R->evals.n; r++) {
        double val = (double)sense * R->evals.objective[r];
        if (R->evals.feasible[r] && (!R->found || val > bestval)) {
            R->found = 1;
            R->best_eval = r;
            bestval = val;
        }
    }
}

/* The best design again, at its steps and at refine_factor times them; the
 * output (objective or constraint) that moved most. */
static void fpeg_opt_refine(fpeg_opt_driver *D, const fpeg_spec *s)
{
    const fpeg_opt_problem *P = &D->P;
    const fpeg_spec_opt *o = D->o;
    fpeg_opt_result *R = D->R;
    fpeg_integrator fine = s->integ;
    const double *bx = R->evals.x + R->best_eval * (size_t)P->n;
    double a[FPEG_OUT_COUNT + 1], b[FPEG_OUT_COUNT + 1], worst = 0.0;
    memcpy(R->best_x, bx, (size_t)P->n * sizeof *bx);
    fpeg_opt_params_from_x(P, bx, &R->best_params);
    fpeg_run_case(P->model, &P->integ, &R->best_params, &R->best);
    fine.steps_per_cycle = s->integ.steps_per_cycle * D->op.refine_factor;
    R->best_steps = s->integ.steps_per_cycle;
    R->refine_steps = fine.steps_per_cycle;
    fpeg_run_case(P->model, &fine, &R->best_params, &R->refined);
    fpeg_opt_row(P, &R->best, &a[0], a + 1);
    fpeg_opt_row(P, &R->refined, &b[0], b + 1);
    R->refine_output = o->objective;
    /* A fit's misfit tends to 0, where a relative change means nothing: its
     * outputs (in the constraint list) are compared instead. */
    for (int j = o->objective == FPEG_OPT_FIT ? 1 : 0; j <= o->ncons; j++) {
        double d = fabs(a[j] - b[j]), m = fabs(b[j]);
        double rel = d == 0.0 ? 0.0 : d / (m > DBL_MIN ? m : DBL_MIN);
        if (isnan(rel))
            rel = INFINITY; /* NaN in either: no agreement */
        if (rel > worst) {
            worst = rel;
            R->refine_output = j == 0 ? o->objective : o->con_output[j - 1];
        }
    }
    R->refine_rel = worst;
    R->refine_warn =
        R->refined.status != R->best.status || !(worst <= D->op.refine_rtol);
}

static void fpeg_opt_driver_free(fpeg_opt_driver *D)
{
    fpeg_opt_evals_free(&D->sample);
    fpeg_opt_runs_free(D->runs, D->nruns);
    free(D->u);
}

/* The problem, the options and an empty result. */
static int fpeg_opt_driver_init(fpeg_opt_driver *D, const fpeg_spec *s,
                                const fpeg_opt_options *op_in, double t0)
{
    memset(D, 0, sizeof *D);
    if (op_in)
        D->op = *op_in;
    else
        fpeg_opt_options_default(&D->op);
    if (D->op.refine_factor < 1)
        D->op.refine_factor = 1;
    D->threads = D->op.threads > 0 ? D->op.threads : omp_get_max_threads();
    D->o = &s->opt;
    D->converged_all = 1;
    fpeg_opt_problem_init(&D->P, s, &D->op, t0);
    fpeg_opt_algo_parse(D->o->algorithm, &D->P.algo, NULL, 0);
    fpeg_opt_evals_init(&D->sample, D->P.n, D->o->ncons);
    D->R = calloc(1, sizeof *D->R);
    if (!D->R)
        return FPEG_ENOMEM;
    D->R->model = s->model;
    D->R->opt = *D->o;
    D->R->threads = D->threads;
    fpeg_opt_evals_init(&D->R->evals, D->P.n, D->o->ncons);
    return FPEG_OK;
}

int fpeg_optimize(const fpeg_spec *s, const fpeg_opt_options *op_in,
                  fpeg_opt_result **out, char *err, size_t errlen)
{
    fpeg_opt_driver D;
    double t0 = fpeg_clock();
    int rc;
    if (out)
        *out = NULL;
    if ((rc = fpeg_opt_check(s, err, errlen)) != 0)
        return rc;
    if (!out)
        return fpeg_opt_fail(err, errlen, "optimize: no result pointer");
    rc = fpeg_opt_driver_init(&D, s, op_in, t0);
    if (rc == FPEG_OK) {
        if (D.P.algo.strategy == FPEG_OPT_AUTO)
            rc = fpeg_opt_plan_auto(&D);
        else if (D.P.algo.strategy == FPEG_OPT_MULTISTART)
            rc = fpeg_opt_plan_multistart(&D);
        else
            rc = fpeg_opt_plan_global(&D);
    }
    if (rc == FPEG_OK)
        rc = fpeg_opt_collect(&D);
    if (rc != FPEG_OK) {
        fpeg_opt_driver_free(&D);
        fpeg_opt_result_destroy(D.R);
        return fpeg_opt_fail_nomem(err, errlen);
    }
    D.R->stop = fpeg_opt_stop_reason(&D);
    fpeg_opt_find_best(D.R, D.o->sense);
    if (D.R->found)
        fpeg_opt_refine(&D, s);
    else
        fpeg_opt_explain(&D.P, &D.R->evals, D.R->failure, sizeof D.R->failure);
    D.R->wall_s = fpeg_clock() - t0;
    fpeg_opt_driver_free(&D);
    *out = D.R;
    return FPEG_OK;
}
