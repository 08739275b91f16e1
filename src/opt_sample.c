/* fpeg: the optimizer's global stage (a shifted Sobol' sample through
 * src/design.h), the choice of starts from it, and the explanation when
 * nothing feasible was found. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/optimize.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "design.h"
#include "opt_impl.h"

/* ----------------------------------------------------------- global stage */

/* Runs the points u (n x d) in batches into the log as start -1.  Stops
 * early (between batches) on an interrupt or, after the first batch, the
 * deadline. */
int fpeg_opt_sample(const fpeg_opt_problem *P, const double *u, size_t n,
                    int threads, fpeg_opt_evals *log, int *stop_interrupt,
                    int *stop_time)
{
    size_t chunk = n < FPEG_OPT_CHUNK ? n : FPEG_OPT_CHUNK, i0, i;
    fpeg_params *cases = malloc((chunk ? chunk : 1) * sizeof *cases);
    fpeg_result *res = malloc((chunk ? chunk : 1) * sizeof *res);
    double *x = malloc((chunk ? chunk : 1) * (size_t)P->n * sizeof *x);
    double cons[FPEG_OUT_COUNT], obj;
    int rc = 0;
    if (!cases || !res || !x) {
        rc = FPEG_ENOMEM;
        goto done;
    }
    for (i0 = 0; i0 < n; i0 += chunk) {
        size_t m = n - i0 < chunk ? n - i0 : chunk;
        if (P->op.interrupt && *P->op.interrupt) {
            *stop_interrupt = 1;
            break;
        }
        /* max_time: checked after the first batch, which always runs */
        if (i0 > 0 && isfinite(P->deadline) && fpeg_clock() >= P->deadline) {
            *stop_time = 1;
            break;
        }
        for (i = 0; i < m; i++)
            fpeg_opt_point(P, u + (i0 + i) * (size_t)P->n, x + i * (size_t)P->n,
                           &cases[i]);
        if (P->op.batch) {
            rc = P->op.batch(P->op.batch_user, P->model, &P->integ, cases, res,
                             m, threads);
            if (rc != FPEG_OK)
                goto done;
        } else if (fpeg_run_batch(P->model, &P->integ, cases, res, m,
                                  threads)) {
            rc = FPEG_ENOMEM; /* the model is known: lanes not allocated */
            goto done;
        }
        for (i = 0; i < m; i++) {
            int feas;
            fpeg_opt_row(P, &res[i], &obj, cons);
            feas = fpeg_opt_feasible(P, (int)res[i].status, obj, cons);
            if (fpeg_opt_evals_push(log, -1, (int)(i0 + i),
                                    x + i * (size_t)P->n, obj, cons, feas,
                                    (int)res[i].status)) {
                rc = FPEG_ENOMEM;
                goto done;
            }
        }
    }
done:
    free(cases);
    free(res);
    free(x);
    return rc;
}

/* ---------------------------------------------------------------- starts */

typedef struct {
    size_t row;
    int feasible;
    double key; /* feasible: -sense obj; else the violation */
} fpeg_opt_cand;

static int fpeg_opt_cand_cmp(const void *a, const void *b)
{
    const fpeg_opt_cand *x = a, *y = b;
    if (x->feasible != y->feasible)
        return x->feasible ? -1 : 1;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return x->row < y->row ? -1 : (x->row > y->row);
}

void fpeg_opt_x_to_u(const fpeg_opt_problem *P, const double *x, double *u)
{
    int j;
    for (j = 0; j < P->n; j++)
        u[j] = (x[j] - P->o->lo[j]) / (P->o->hi[j] - P->o->lo[j]);
}

/* Up to k rows of the sample as starts: the best feasible first, then the
 * least violating, at least dmin apart in u when enough are.  Returns the
 * count placed in rows[]. */
int fpeg_opt_pick(const fpeg_opt_problem *P, const fpeg_opt_evals *e, int k,
                  double dmin, size_t *rows)
{
    fpeg_opt_cand *c = malloc((e->n ? e->n : 1) * sizeof *c);
    size_t nc = 0, i;
    int got = 0, pass, j;
    if (!c)
        return -1;
    for (i = 0; i < e->n; i++) {
        double obj = e->objective[i];
        const double *cons = e->cons + i * (size_t)e->ncons;
        if (e->status[i] != FPEG_STATUS_OK || !isfinite(obj))
            continue;
        c[nc].row = i;
        c[nc].feasible = e->feasible[i];
        c[nc].key = e->feasible[i] ? -(double)P->o->sense * obj
                                   : fpeg_opt_violation(P, cons);
        nc++;
    }
    qsort(c, nc, sizeof *c, fpeg_opt_cand_cmp);
    for (pass = 0; pass < 2 && got < k; pass++) {
        for (i = 0; i < nc && got < k; i++) {
            double ui[FPEG_PARAM_COUNT];
            int ok = 1;
            fpeg_opt_x_to_u(P, e->x + c[i].row * (size_t)P->n, ui);
            for (j = 0; j < got && ok; j++) {
                double uj[FPEG_PARAM_COUNT], d2 = 0.0;
                int t;
                if (rows[j] == c[i].row) {
                    ok = 0;
                    break;
                }
                fpeg_opt_x_to_u(P, e->x + rows[j] * (size_t)P->n, uj);
                for (t = 0; t < P->n; t++)
                    d2 += (ui[t] - uj[t]) * (ui[t] - uj[t]);
                if (pass == 0 && d2 < dmin * dmin)
                    ok = 0;
            }
            if (ok)
                rows[got++] = c[i].row;
        }
    }
    free(c);
    return got;
}

/* The spec's start point in u, when any variable has a start: given starts,
 * else the base value when inside the box, else the middle. */
int fpeg_opt_spec_start(const fpeg_opt_problem *P, double *u)
{
    const fpeg_spec_opt *o = P->o;
    int j, any = 0;
    for (j = 0; j < P->n; j++)
        if (!isnan(o->start[j]))
            any = 1;
    if (!any)
        return 0;
    for (j = 0; j < P->n; j++) {
        double v = o->start[j];
        if (isnan(v)) {
            v = fpeg_param_value(&P->base, (fpeg_param_id)o->var_param[j]);
            if (!(v >= o->lo[j] && v <= o->hi[j]))
                v = 0.5 * (o->lo[j] + o->hi[j]);
        }
        u[j] = (v - o->lo[j]) / (o->hi[j] - o->lo[j]);
    }
    return 1;
}

/* --------------------------------------------------------------- failure */

/* Why nothing was feasible: the most common first failure. */
void fpeg_opt_explain(const fpeg_opt_problem *P, const fpeg_opt_evals *e,
                      char *buf, size_t len)
{
    /* reasons: 0..FPEG_STATUS_COUNT-1 statuses, then the objective, then a
     * constraint function each */
    enum { NR = FPEG_STATUS_COUNT + 1 + FPEG_OPT_MAXG };
    size_t count[NR], i, first_invalid = (size_t)-1;
    double closest[NR];
    int r, best = -1;
    char b1[64], b2[64];
    memset(count, 0, sizeof count);
    for (r = 0; r < NR; r++)
        closest[r] = NAN;
    if (e->n == 0) {
        snprintf(buf, len, "nothing was evaluated");
        return;
    }
    for (i = 0; i < e->n; i++) {
        const double *cons = e->cons + i * (size_t)e->ncons;
        int st = e->status[i];
        if (st != FPEG_STATUS_OK) {
            r = st >= 0 && st < FPEG_STATUS_COUNT ? st : FPEG_STATUS_INVALID;
            if (r == FPEG_STATUS_INVALID && first_invalid == (size_t)-1)
                first_invalid = i;
        } else if (!isfinite(e->objective[i])) {
            r = FPEG_STATUS_COUNT;
        } else {
            double worst = 0.0;
            int k, wk = -1;
            for (k = 0; k < P->m; k++) {
                double v = cons[P->g_con[k]];
                double g = isfinite(v) ? P->g_sign[k] * (v - P->g_bound[k]) /
                                             P->g_scale[k]
                                       : INFINITY;
                if (g > worst) {
                    worst = g;
                    wk = k;
                }
            }
            if (wk < 0)
                continue; /* feasible: not called then */
            r = FPEG_STATUS_COUNT + 1 + wk;
            {
                double v = cons[P->g_con[wk]];
                if (isfinite(v) &&
                    (isnan(closest[r]) ||
                     (P->g_sign[wk] > 0 ? v < closest[r] : v > closest[r])))
                    closest[r] = v;
            }
        }
        count[r]++;
    }
    for (r = 0; r < NR; r++)
        if (count[r] > 0 && (best < 0 || count[r] > count[best]))
            best = r;
    if (best < 0) {
        snprintf(buf, len, "no evaluation failed (internal inconsistency)");
    } else if (best < FPEG_STATUS_COUNT) {
        char why[256] = "";
        if (best == FPEG_STATUS_INVALID && first_invalid != (size_t)-1) {
            fpeg_params p;
            char msg[200];
            fpeg_opt_params_from_x(P, e->x + first_invalid * (size_t)P->n, &p);
            if (fpeg_params_resolve(&p, msg, sizeof msg))
                snprintf(why, sizeof why, ": %s", msg);
        }
        snprintf(buf, len, "status %s%s (%zu of %zu evaluations)",
                 fpeg_status_str((fpeg_status)best), why, count[best], e->n);
    } else if (best == FPEG_STATUS_COUNT) {
        snprintf(buf, len, "objective '%s' undefined (%zu of %zu evaluations)",
                 fpeg_opt_output_info(P->o->objective)->name, count[best],
                 e->n);
    } else {
        int k = best - FPEG_STATUS_COUNT - 1, j = P->g_con[k];
        const fpeg_output_info *info =
            fpeg_output_info_get((fpeg_output_id)P->o->con_output[j]);
        fpeg_opt_format(b1, sizeof b1, info->dim, P->g_bound[k]);
        if (isnan(closest[best]))
            snprintf(buf, len, "%s %s %s (%zu of %zu evaluations)", info->name,
                     P->g_sign[k] > 0 ? ">" : "<", b1, count[best], e->n);
        else
            snprintf(
                buf, len, "%s %s %s (%zu of %zu evaluations; %s %s seen %s)",
                info->name, P->g_sign[k] > 0 ? ">" : "<", b1, count[best], e->n,
                P->g_sign[k] > 0 ? "smallest" : "largest", info->name,
                fpeg_opt_format(b2, sizeof b2, info->dim, closest[best]));
    }
}
