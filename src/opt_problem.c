/* fpeg: the optimizer's problem: the box, the scaled variables u in
 * [0, 1]^n, feasibility and violation of a case, the evaluation log. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/optimize.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "opt_impl.h"
#include <time.h>

/* ---------------------------------------------------------------- problem */

void fpeg_opt_problem_init(fpeg_opt_problem *P, const fpeg_spec *s,
                           const fpeg_opt_options *op, double t0)
{
    const fpeg_spec_opt *o = &s->opt;
    int j;
    memset(P, 0, sizeof *P);
    P->model = s->model;
    P->integ = s->integ;
    P->base = s->base;
    P->o = o;
    P->n = o->nvars;
    P->seed = o->seed;
    P->op = *op;
    P->deadline = o->max_time > 0 ? t0 + o->max_time : INFINITY;
    for (j = 0; j < o->ncons; j++) {
        int b;
        for (b = 0; b < 2; b++) {
            double bound = b ? o->con_max[j] : o->con_min[j];
            double scale = fabs(bound);
            if (isnan(bound))
                continue;
            if (!(scale > 0) && !isnan(o->con_min[j]) && !isnan(o->con_max[j]))
                scale = o->con_max[j] - o->con_min[j];
            if (!(scale > 0))
                scale = 1.0;
            P->g_con[P->m] = j;
            P->g_sign[P->m] = b ? 1.0 : -1.0;
            P->g_bound[P->m] = bound;
            P->g_scale[P->m] = scale;
            P->m++;
        }
    }
}

/* Variables from u (clamped into the box), and the case to run. */
void fpeg_opt_point(const fpeg_opt_problem *P, const double *u, double *x,
                    fpeg_params *p)
{
    int j;
    *p = P->base;
    for (j = 0; j < P->n; j++) {
        double lo = P->o->lo[j], hi = P->o->hi[j], uj = u[j], v;
        if (!(uj >= 0.0))
            uj = 0.0;
        if (uj > 1.0)
            uj = 1.0;
        v = lo + uj * (hi - lo);
        if (v > hi)
            v = hi;
        if (v < lo)
            v = lo;
        x[j] = v;
        *fpeg_param_ref(p, (fpeg_param_id)P->o->var_param[j]) = v;
    }
}

void fpeg_opt_params_from_x(const fpeg_opt_problem *P, const double *x,
                            fpeg_params *p)
{
    int j;
    *p = P->base;
    for (j = 0; j < P->n; j++)
        *fpeg_param_ref(p, (fpeg_param_id)P->o->var_param[j]) = x[j];
}

int fpeg_opt_feasible(const fpeg_opt_problem *P, int status, double obj,
                      const double *cons)
{
    int i;
    if (status != FPEG_STATUS_OK || !isfinite(obj))
        return 0;
    for (i = 0; i < P->m; i++) {
        double v = cons[P->g_con[i]];
        if (!isfinite(v))
            return 0;
        if (P->g_sign[i] > 0 ? v > P->g_bound[i] : v < P->g_bound[i])
            return 0;
    }
    return 1;
}

/* Sum of the normalised violations (undefined values count 1 each). */
double fpeg_opt_violation(const fpeg_opt_problem *P, const double *cons)
{
    double s = 0.0;
    int i;
    for (i = 0; i < P->m; i++) {
        double v = cons[P->g_con[i]];
        double g = isfinite(v)
                       ? P->g_sign[i] * (v - P->g_bound[i]) / P->g_scale[i]
                       : 1.0;
        if (g > 0)
            s += g;
    }
    return s;
}

/* ------------------------------------------------------------ evaluations */

void fpeg_opt_evals_init(fpeg_opt_evals *e, int nvars, int ncons)
{
    memset(e, 0, sizeof *e);
    e->nvars = nvars;
    e->ncons = ncons;
}

void fpeg_opt_evals_free(fpeg_opt_evals *e)
{
    free(e->start);
    free(e->index);
    free(e->x);
    free(e->objective);
    free(e->cons);
    free(e->feasible);
    free(e->status);
    memset(e, 0, sizeof *e);
}

#define FPEG_OPT_GROW(ptr, count)                                              \
    do {                                                                       \
        void *q_ = realloc((ptr), (count) * sizeof *(ptr) + 1);                \
        if (!q_)                                                               \
            return FPEG_ENOMEM;                                                \
        (ptr) = q_;                                                            \
    } while (0)

static int fpeg_opt_evals_reserve(fpeg_opt_evals *e, size_t need)
{
    size_t cap = e->cap ? e->cap : 64;
    size_t nv = (size_t)e->nvars, nc = (size_t)e->ncons;
    if (need <= e->cap)
        return 0;
    while (cap < need)
        cap *= 2;
    FPEG_OPT_GROW(e->start, cap);
    FPEG_OPT_GROW(e->index, cap);
    FPEG_OPT_GROW(e->x, cap * nv);
    FPEG_OPT_GROW(e->objective, cap);
    FPEG_OPT_GROW(e->cons, cap * nc);
    FPEG_OPT_GROW(e->feasible, cap);
    FPEG_OPT_GROW(e->status, cap);
    e->cap = cap;
    return 0;
}

int fpeg_opt_evals_push(fpeg_opt_evals *e, int start, int index,
                        const double *x, double obj, const double *cons,
                        int feasible, int status)
{
    size_t i = e->n, nv = (size_t)e->nvars, nc = (size_t)e->ncons;
    if (fpeg_opt_evals_reserve(e, i + 1))
        return FPEG_ENOMEM;
    e->start[i] = start;
    e->index[i] = index;
    if (nv)
        memcpy(e->x + i * nv, x, nv * sizeof *x);
    e->objective[i] = obj;
    if (nc)
        memcpy(e->cons + i * nc, cons, nc * sizeof *cons);
    e->feasible[i] = (signed char)feasible;
    e->status[i] = (signed char)status;
    e->n++;
    return 0;
}

int fpeg_opt_evals_append(fpeg_opt_evals *d, const fpeg_opt_evals *s)
{
    size_t nv = (size_t)d->nvars, nc = (size_t)d->ncons, i = d->n;
    if (s->n == 0)
        return 0;
    if (fpeg_opt_evals_reserve(d, d->n + s->n))
        return FPEG_ENOMEM;
    memcpy(d->start + i, s->start, s->n * sizeof *s->start);
    memcpy(d->index + i, s->index, s->n * sizeof *s->index);
    if (nv)
        memcpy(d->x + i * nv, s->x, s->n * nv * sizeof *s->x);
    memcpy(d->objective + i, s->objective, s->n * sizeof *s->objective);
    if (nc)
        memcpy(d->cons + i * nc, s->cons, s->n * nc * sizeof *s->cons);
    memcpy(d->feasible + i, s->feasible, s->n * sizeof *s->feasible);
    memcpy(d->status + i, s->status, s->n * sizeof *s->status);
    d->n += s->n;
    return 0;
}

double fpeg_opt_objective_value(const fpeg_spec_opt *o, const fpeg_result *r)
{
    if (o->objective != FPEG_OPT_FIT)
        return r->v[o->objective];
    double sum = 0.0;
    for (int k = 0; k < o->nfit; k++) {
        double e =
            (r->v[o->fit_output[k]] - o->fit_target[k]) / o->fit_target[k];
        sum += o->fit_weight[k] * e * e;
    }
    return isfinite(sum) ? sum : NAN;
}

const fpeg_output_info *fpeg_opt_output_info(int id)
{
    static const fpeg_output_info fit = {
        "fit", FPEG_DIM_NONE,
        "weighted squared relative misfit to the fit targets"};
    return id == FPEG_OPT_FIT ? &fit : fpeg_output_info_get((fpeg_output_id)id);
}

int fpeg_opt_is_fit_entry(const fpeg_spec_opt *o, int j)
{
    return o->nfit > 0 && j >= o->ncons - o->nfit && j < o->ncons;
}

/* One result's row: objective and constrained outputs. */
void fpeg_opt_row(const fpeg_opt_problem *P, const fpeg_result *r, double *obj,
                  double *cons)
{
    int j;
    *obj = fpeg_opt_objective_value(P->o, r);
    for (j = 0; j < P->o->ncons; j++)
        cons[j] = r->v[P->o->con_output[j]];
}

void fpeg_opt_result_destroy(fpeg_opt_result *r)
{
    if (!r)
        return;
    fpeg_opt_evals_free(&r->evals);
    free(r->starts);
    free(r);
}

int fpeg_opt_active(const fpeg_opt_result *r, int j, const fpeg_result *res,
                    double active_rtol)
{
    const fpeg_spec_opt *o;
    double v, lo, hi, span;
    int bits = 0;
    if (!r || !res || j < 0 || j >= r->opt.ncons)
        return 0;
    o = &r->opt;
    v = res->v[o->con_output[j]];
    lo = o->con_min[j];
    hi = o->con_max[j];
    span = (!isnan(lo) && !isnan(hi)) ? hi - lo : 0.0;
    if (!isfinite(v))
        return 0;
    if (!isnan(lo)) {
        double sc = fabs(lo) > 0 ? fabs(lo) : (span > 0 ? span : 1.0);
        if (fabs(v - lo) <= active_rtol * sc)
            bits |= 1;
    }
    if (!isnan(hi)) {
        double sc = fabs(hi) > 0 ? fabs(hi) : (span > 0 ? span : 1.0);
        if (fabs(v - hi) <= active_rtol * sc)
            bits |= 2;
    }
    return bits;
}
