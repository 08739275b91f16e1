/* fpeg: one local (or global) NLopt search of the optimizer and the
 * continuation rounds of the auto strategy (see optimize.c for the
 * methods). */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/optimize.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "opt_impl.h"

#include "design.h"

/* -------------------------------------------------------------- one search */

void fpeg_opt_run_init(fpeg_opt_run *R, const fpeg_opt_problem *P, int id,
                       fpeg_opt_origin origin, const double *u0)
{
    memset(R, 0, sizeof *R);
    R->P = P;
    R->id = id;
    R->origin = origin;
    memcpy(R->u0, u0, (size_t)P->n * sizeof *u0);
    R->best_row = R->lv_row = -1;
    R->alg = NLOPT_LN_COBYLA;
    R->local = (nlopt_algorithm)-1;
    R->objscale = 1.0;
    R->result = NLOPT_FAILURE;
    fpeg_opt_evals_init(&R->log, P->n, P->o->ncons);
}

/* f and g for NLopt from one evaluation's row. */
static void fpeg_opt_score(fpeg_opt_run *R, int status, double obj,
                           const double *cons)
{
    const fpeg_opt_problem *P = R->P;
    int ran = status == FPEG_STATUS_OK && isfinite(obj);
    double f, pen = 0.0;
    int i;
    if (ran) {
        f = -(double)P->o->sense * obj / R->objscale;
        if (!R->have_worst || f > R->f_worst) {
            R->f_worst = f;
            R->have_worst = 1;
        }
    } else {
        f = (R->have_worst ? R->f_worst : 0.0) + 1.0;
    }
    for (i = 0; i < P->m; i++) {
        double v = cons[P->g_con[i]];
        double g = isfinite(v)
                       ? P->g_sign[i] * (v - P->g_bound[i]) / P->g_scale[i]
                       : 1.0;
        if (!isfinite(g))
            g = 1.0;
        R->g_last[i] = g;
        if (g > 0)
            pen += g;
    }
    R->f_last = R->penalty ? f + FPEG_OPT_PENALTY * pen : f;
}

static void fpeg_opt_set_scale(fpeg_opt_run *R, int status, double obj)
{
    if (R->have_scale)
        return;
    R->have_scale = 1;
    if (status == FPEG_STATUS_OK && isfinite(obj) && fabs(obj) > 0)
        R->objscale = fabs(obj);
}

/* Simulates u, records it and scores it into the cache. */
static void fpeg_opt_simulate(fpeg_opt_run *R, const double *u)
{
    const fpeg_opt_problem *P = R->P;
    double x[FPEG_PARAM_COUNT], cons[FPEG_OUT_COUNT], obj;
    fpeg_params p;
    fpeg_result r;
    int feas;
    fpeg_opt_point(P, u, x, &p);
    if (R->pool)
        fpeg_opt_pool_eval(R->pool, R->slot, &p, &r);
    else
        fpeg_run_case(P->model, &P->integ, &p, &r);
    fpeg_opt_row(P, &r, &obj, cons);
    feas = fpeg_opt_feasible(P, (int)r.status, obj, cons);
    if (fpeg_opt_evals_push(&R->log, R->id, (int)R->evals, x, obj, cons, feas,
                            (int)r.status)) {
        R->oom = 1;
    } else {
        long row = (long)R->log.n - 1;
        double val = (double)P->o->sense * obj;
        if (feas && (R->best_row < 0 || val > R->best_val)) {
            R->best_row = row;
            R->best_val = val;
        }
        if (r.status == FPEG_STATUS_OK && isfinite(obj)) {
            double viol = fpeg_opt_violation(P, cons);
            if (R->lv_row < 0 || viol < R->lv_val) {
                R->lv_row = row;
                R->lv_val = viol;
            }
        }
    }
    R->evals++;
    fpeg_opt_set_scale(R, (int)r.status, obj);
    fpeg_opt_score(R, (int)r.status, obj, cons);
    memcpy(R->u_last, u, (size_t)P->n * sizeof *u);
    R->have_last = 1;
}

static int fpeg_opt_same(const double *a, const double *b, int n)
{
    int j;
    for (j = 0; j < n; j++)
        if (fabs(a[j] - b[j]) > FPEG_OPT_SAME_U)
            return 0;
    return 1;
}

static int fpeg_opt_should_stop(fpeg_opt_run *R)
{
    const fpeg_opt_problem *P = R->P;
    if (R->oom)
        return 1;
    if (P->op.interrupt && *P->op.interrupt) {
        R->stop_interrupt = 1;
        return 1;
    }
    if (R->evals >= R->budget) {
        R->stop_budget = 1;
        return 1;
    }
    /* max_time: never before the first evaluation, so a search always
     * reports what it finished (however loaded the machine). */
    if (R->evals > 0 && isfinite(P->deadline) &&
        fpeg_clock() >= P->deadline) {
        R->stop_time = 1;
        return 1;
    }
    return 0;
}

/* Makes the cache hold u's scores, simulating it when needed. */
static void fpeg_opt_visit(fpeg_opt_run *R, const double *u)
{
    int i;
    if (R->have_last && fpeg_opt_same(u, R->u_last, R->P->n))
        return;
    if (fpeg_opt_should_stop(R)) {
        /* Finite answers NLopt will discard: it stops at once. */
        if (R->opt)
            nlopt_force_stop(R->opt);
        R->f_last = (R->have_worst ? R->f_worst : 0.0) + 1.0;
        for (i = 0; i < R->P->m; i++)
            R->g_last[i] = 1.0;
        R->have_last = 0;
        return;
    }
    fpeg_opt_simulate(R, u);
}

static double fpeg_opt_nlopt_f(unsigned n, const double *u, double *grad,
                               void *data)
{
    fpeg_opt_run *R = data;
    (void)n;
    (void)grad;
    fpeg_opt_visit(R, u);
    return R->f_last;
}

static void fpeg_opt_nlopt_g(unsigned m, double *res, unsigned n,
                             const double *u, double *grad, void *data)
{
    fpeg_opt_run *R = data;
    (void)n;
    (void)grad;
    fpeg_opt_visit(R, u);
    memcpy(res, R->g_last, m * sizeof *res);
}

/* Seeds the cache with an evaluation already made elsewhere (the global
 * sample), so the search's first call does not simulate it again. */
void fpeg_opt_run_preload(fpeg_opt_run *R, const double *u, int status,
                          double obj, const double *cons)
{
    fpeg_opt_set_scale(R, status, obj);
    fpeg_opt_score(R, status, obj, cons);
    memcpy(R->u_last, u, (size_t)R->P->n * sizeof *u);
    R->have_last = 1;
}

static unsigned long fpeg_opt_run_seed(uint64_t seed, int id)
{
    uint64_t x = seed ^ (UINT64_C(0x9e3779b97f4a7c15) * (uint64_t)(id + 2));
    return (unsigned long)fpeg_design_splitmix64(&x);
}

static void fpeg_opt_set_stops(nlopt_opt opt, const fpeg_spec_opt *o,
                               double xtol_floor)
{
    double xtol = o->xtol_rel > xtol_floor ? o->xtol_rel : xtol_floor;
    if (xtol > 0) {
        nlopt_set_xtol_rel(opt, xtol);
        nlopt_set_xtol_abs1(opt, xtol); /* u spans [0, 1] */
    }
    if (o->ftol_rel > 0)
        nlopt_set_ftol_rel(opt, o->ftol_rel);
}

/* Runs R's algorithm from R->u0.  R->u0 may already be in the cache. */
void fpeg_opt_run_search(fpeg_opt_run *R)
{
    const fpeg_opt_problem *P = R->P;
    unsigned n = (unsigned)P->n;
    double u[FPEG_PARAM_COUNT], fmin = 0.0, tol[FPEG_OPT_MAXG];
    nlopt_opt opt;
    int i;

    if (!R->have_last || !fpeg_opt_same(R->u0, R->u_last, P->n)) {
        if (fpeg_opt_should_stop(R))
            return;
        fpeg_opt_simulate(R, R->u0); /* the start: its case sets the scale */
    }
    if (R->oom || fpeg_opt_should_stop(R))
        return;
    opt = nlopt_create(R->alg, n);
    if (!opt) {
        R->oom = 1;
        return;
    }
    nlopt_set_lower_bounds1(opt, 0.0);
    nlopt_set_upper_bounds1(opt, 1.0);
    nlopt_set_min_objective(opt, fpeg_opt_nlopt_f, R);
    R->penalty = 0;
    if (P->m > 0) {
        for (i = 0; i < P->m; i++)
            tol[i] = 0.0;
        if (nlopt_add_inequality_mconstraint(
                opt, (unsigned)P->m, fpeg_opt_nlopt_g, R, tol) != NLOPT_SUCCESS)
            R->penalty = 1;
    }
    /* The cached start was scored before the penalty was known. */
    if (R->penalty && R->have_last) {
        double pen = 0.0;
        for (i = 0; i < P->m; i++)
            if (R->g_last[i] > 0)
                pen += R->g_last[i];
        R->f_last += FPEG_OPT_PENALTY * pen;
    }
    fpeg_opt_set_stops(opt, P->o, 0.0);
    /* NLopt counts calls; the start may be a call that simulates nothing. */
    nlopt_set_maxeval(opt, (int)(R->budget - R->evals + 1 > 2000000000L
                                     ? 2000000000L
                                     : R->budget - R->evals + 1));
    if (R->step > 0)
        nlopt_set_initial_step1(opt, R->step);
    if ((int)R->local >= 0) {
        nlopt_opt loc = nlopt_create(R->local, n);
        if (!loc) {
            nlopt_destroy(opt);
            R->oom = 1;
            return;
        }
        fpeg_opt_set_stops(loc, P->o,
                           R->alg == NLOPT_AUGLAG ? 0.0 : FPEG_OPT_MLSL_XTOL);
        nlopt_set_local_optimizer(opt, loc);
        nlopt_destroy(loc); /* opt keeps its own copy */
    }
    for (i = 0; i < P->n; i++)
        u[i] = R->u0[i];
    R->opt = opt;
    R->segments++;
    R->stop_budget = 0;
    /* Stochastic algorithms draw from NLopt's generator, thread-local in
     * Debian's build: seeded here, in this thread, right before the run. */
    nlopt_srand(fpeg_opt_run_seed(P->seed, R->id));
    R->result = nlopt_optimize(opt, u, &fmin);
    R->opt = NULL;
    nlopt_destroy(opt);
}

/* ------------------------------------------------------------ continuation */

/* Budgets: `total` cases over k runs, the first total % k one more. */
long fpeg_opt_share(long total, int k, int i)
{
    long b = total / k;
    return b + (i < total % k ? 1 : 0);
}

static int fpeg_opt_run_better(const fpeg_opt_run *a, const fpeg_opt_run *b)
{
    if ((a->best_row >= 0) != (b->best_row >= 0))
        return a->best_row >= 0;
    if (a->best_row >= 0 && a->best_val != b->best_val)
        return a->best_val > b->best_val;
    if (a->best_row < 0 && a->lv_row >= 0 && b->lv_row >= 0 &&
        a->lv_val != b->lv_val)
        return a->lv_val < b->lv_val;
    return a->id < b->id;
}

/* auto: budget left when searches converge early goes to the searches that
 * ran out of it, best first, each restarted from its best point with half
 * the first step.  Every decision depends on finished, deterministic runs
 * only, so the result still does not depend on the thread count. */
void fpeg_opt_continue(const fpeg_opt_problem *P, fpeg_opt_run *runs, int nruns,
                       long used_before, long b_min, double step, int threads)
{
    int round, i, j;
    int *pick = malloc((size_t)(nruns ? nruns : 1) * sizeof *pick);
    fpeg_opt_run **sel = malloc((size_t)(nruns ? nruns : 1) * sizeof *sel);
    if (!pick || !sel) {
        free(pick);
        free(sel);
        return; /* continuing is an extra: without memory, skip it */
    }
    for (round = 0; round < FPEG_OPT_ROUNDS; round++) {
        long used = used_before, left;
        int nc = 0, m;
        for (i = 0; i < nruns; i++) {
            fpeg_opt_run *R = &runs[i];
            used += R->evals;
            if (R->oom || R->stop_interrupt || R->stop_time)
                goto done;
            if ((R->result == NLOPT_MAXEVAL_REACHED || R->stop_budget) &&
                (R->best_row >= 0 || R->lv_row >= 0))
                pick[nc++] = i;
        }
        left = P->o->max_evals - used;
        if (nc == 0 || left < b_min / 2)
            break;
        /* best first (insertion sort: nruns is small) */
        for (i = 1; i < nc; i++)
            for (j = i; j > 0 &&
                        fpeg_opt_run_better(&runs[pick[j]], &runs[pick[j - 1]]);
                 j--) {
                int t = pick[j];
                pick[j] = pick[j - 1];
                pick[j - 1] = t;
            }
        m = (int)(left / b_min);
        if (m < 1)
            m = 1;
        if (m > nc)
            m = nc;
        step *= 0.5;
        if (step < FPEG_OPT_STEP_MIN)
            step = FPEG_OPT_STEP_MIN;
        for (i = 0; i < m; i++) {
            fpeg_opt_run *R = &runs[pick[i]];
            long row = R->best_row >= 0 ? R->best_row : R->lv_row;
            double ub[FPEG_PARAM_COUNT];
            fpeg_opt_x_to_u(P, R->log.x + (size_t)row * (size_t)P->n, ub);
            memcpy(R->u0, ub, (size_t)P->n * sizeof *ub);
            R->budget = R->evals + fpeg_opt_share(left, m, i);
            R->step = step;
            R->result = NLOPT_FAILURE;
            fpeg_opt_run_preload(
                R, ub, R->log.status[row], R->log.objective[row],
                R->log.cons + (size_t)row * (size_t)P->o->ncons);
            sel[i] = R;
        }
        fpeg_opt_exec(P, sel, m, threads);
    }
done:
    free(pick);
    free(sel);
}

void fpeg_opt_runs_free(fpeg_opt_run *runs, int k)
{
    int i;
    if (!runs)
        return;
    for (i = 0; i < k; i++)
        fpeg_opt_evals_free(&runs[i].log);
    free(runs);
}

void fpeg_opt_search_exec(fpeg_opt_search *run)
{
    fpeg_opt_run_search(run);
}

/* The searches of fpeg_opt_exec, in order. */
typedef struct {
    int next, k;
} fpeg_opt_counter;

static int fpeg_opt_counter_take(void *user)
{
    fpeg_opt_counter *c = user;
    return c->next < c->k ? c->next++ : -1;
}

void fpeg_opt_exec(const fpeg_opt_problem *P, fpeg_opt_run *const *sel, int k,
                   int threads)
{
    fpeg_opt_counter c = {0, k};
    if (k > 1 && P->op.searches &&
        P->op.searches(P->op.searches_user, sel, k, threads) == FPEG_OK)
        return;
    /* One search alone gains nothing from a pool; several share lane sets
     * (opt_pool.c).  Without a pool they run one after the other. */
    if (k > 1 && fpeg_opt_pool_run(P, sel, k, fpeg_opt_counter_take, &c,
                                   threads) == FPEG_OK)
        return;
    for (int i = c.next; i < k; i++)
        fpeg_opt_run_search(sel[i]);
}

void fpeg_opt_runs_exec(const fpeg_opt_problem *P, fpeg_opt_run *runs, int k,
                        int threads)
{
    fpeg_opt_run **sel = malloc((size_t)(k > 0 ? k : 1) * sizeof *sel);
    int i;
    if (!sel) {
        /* no memory for k pointers: one search after the other */
        for (i = 0; i < k; i++)
            fpeg_opt_run_search(&runs[i]);
        return;
    }
    for (i = 0; i < k; i++)
        sel[i] = &runs[i];
    fpeg_opt_exec(P, sel, k, threads);
    free(sel);
}

/* ------------------------------------------------------------ as bytes */

/* The bytes: the struct (pointers meaningless elsewhere, rebound at
 * unpack; every rank of a job runs one build), then the log's n rows,
 * doubles first: x, objective, cons, then start, index, feasible, status. */
static size_t fpeg_opt_log_bytes(size_t n, size_t nv, size_t nc)
{
    return n * (nv + 1 + nc) * sizeof(double) + 2 * n * sizeof(int32_t) + 2 * n;
}

size_t fpeg_opt_run_packed_size(const fpeg_opt_run *R)
{
    return sizeof *R + fpeg_opt_log_bytes(R->log.n, (size_t)R->log.nvars,
                                          (size_t)R->log.ncons);
}

#define FPEG_OPT_PUT(p, src, bytes)                                            \
    do {                                                                       \
        if ((bytes) > 0)                                                       \
            memcpy(p, src, bytes);                                             \
        p += (bytes);                                                          \
    } while (0)

size_t fpeg_opt_run_packed_bound(const fpeg_opt_run *R)
{
    /* a search stops at its budget: one row an evaluation */
    size_t rows = R->log.n, b = R->budget > 0 ? (size_t)R->budget + 2 : 2;
    if (b > rows)
        rows = b;
    return sizeof *R +
           fpeg_opt_log_bytes(rows, (size_t)R->log.nvars, (size_t)R->log.ncons);
}

void fpeg_opt_run_pack(const fpeg_opt_run *R, unsigned char *buf)
{
    const fpeg_opt_evals *e = &R->log;
    size_t n = e->n, nv = (size_t)e->nvars, nc = (size_t)e->ncons;
    unsigned char *p = buf;
    FPEG_OPT_PUT(p, R, sizeof *R);
    FPEG_OPT_PUT(p, e->x, n * nv * sizeof *e->x);
    FPEG_OPT_PUT(p, e->objective, n * sizeof *e->objective);
    FPEG_OPT_PUT(p, e->cons, n * nc * sizeof *e->cons);
    FPEG_OPT_PUT(p, e->start, n * sizeof *e->start);
    FPEG_OPT_PUT(p, e->index, n * sizeof *e->index);
    FPEG_OPT_PUT(p, e->feasible, n);
    FPEG_OPT_PUT(p, e->status, n);
}

int fpeg_opt_run_unpack(fpeg_opt_run *R, const fpeg_opt_problem *P,
                        const unsigned char *buf, size_t len)
{
    fpeg_opt_run in;
    fpeg_opt_evals view;
    size_t n, nv = (size_t)P->n, nc = (size_t)P->o->ncons;
    const unsigned char *p = buf + sizeof in;
    if (len < sizeof in)
        return FPEG_EINVAL;
    memcpy(&in, buf, sizeof in);
    n = in.log.n;
    if (in.log.nvars != P->n || in.log.ncons != P->o->ncons ||
        n > (len - sizeof in) / (sizeof(double) * (nv + 1 + nc)) ||
        len != sizeof in + fpeg_opt_log_bytes(n, nv, nc))
        return FPEG_EINVAL;
    /* the rows it points at are rows it has */
    if (in.best_row < -1 || in.best_row >= (long)n || in.lv_row < -1 ||
        in.lv_row >= (long)n || in.evals < (long)n || in.id < 0)
        return FPEG_EINVAL;
    /* The rows, read in place (doubles first: aligned as buf is). */
    memset(&view, 0, sizeof view);
    view.n = n;
    view.nvars = P->n;
    view.ncons = P->o->ncons;
    view.x = (double *)(uintptr_t)p;
    view.objective = view.x + n * nv;
    view.cons = view.objective + n;
    view.start = (int32_t *)(void *)(view.cons + n * nc);
    view.index = view.start + n;
    view.feasible = (signed char *)(view.index + n);
    view.status = view.feasible + n;
    fpeg_opt_evals_free(&R->log);
    *R = in;
    R->P = P;
    R->opt = NULL;
    R->pool = NULL;
    fpeg_opt_evals_init(&R->log, P->n, P->o->ncons);
    if (fpeg_opt_evals_append(&R->log, &view)) {
        R->oom = 1; /* its rows are lost: it stops the optimizer */
        R->best_row = R->lv_row = -1;
        return FPEG_ENOMEM;
    }
    return FPEG_OK;
}
