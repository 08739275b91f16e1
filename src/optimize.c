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

#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

#include <nlopt.h>
#include <omp.h>

#include "fail.h"
#include "spec_impl.h"

#define fpeg_opt_fail(err, errlen, ...)                                        \
    fpeg_failf(err, errlen, FPEG_OPT_EINVAL, __VA_ARGS__)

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

/* ------------------------------------------------------------------ names */

const char *fpeg_opt_stop_str(fpeg_opt_stop s)
{
    static const char *const names[] = {
#define FPEG_X(id, name) name,
        FPEG_OPT_STOP_LIST(FPEG_X)
#undef FPEG_X
    };
    if ((int)s < 0 || s >= FPEG_OPT_STOP_COUNT)
        return "unknown";
    return names[s];
}

const char *fpeg_opt_origin_str(fpeg_opt_origin o)
{
    static const char *const names[] = {
#define FPEG_X(id, name) name,
        FPEG_OPT_ORIGIN_LIST(FPEG_X)
#undef FPEG_X
    };
    if ((int)o < 0 || o >= FPEG_OPT_ORIGIN_COUNT)
        return "unknown";
    return names[o];
}

const char *fpeg_opt_nlopt_str(int code)
{
    const char *t = nlopt_result_to_string((nlopt_result)code);
    return t ? t : "UNKNOWN";
}

void fpeg_opt_options_default(fpeg_opt_options *o)
{
    if (!o)
        return;
    o->threads = 0;
    o->interrupt = NULL;
    o->refine_factor = 4;
    o->refine_rtol = 1e-6;
    o->global_fraction = 0.25;
    o->active_rtol = 0.01;
}

const char *fpeg_opt_format(char *buf, size_t len, fpeg_dim dim, double si)
{
    return fpeg_display_format(buf, len, dim, NULL, si);
}

/* ------------------------------------------------------------- algorithms */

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

static int fpeg_opt_algo_takes_local(nlopt_algorithm a)
{
    return a == NLOPT_AUGLAG || a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS;
}

/* Upper-cases and strips a leading "NLOPT_" into out. */
static void fpeg_opt_algo_norm(const char *in, size_t n, char *out,
                               size_t outlen)
{
    size_t i, k = 0;
    if (n >= 6 && strncasecmp(in, "NLOPT_", 6) == 0) {
        in += 6;
        n -= 6;
    }
    for (i = 0; i < n && k + 1 < outlen; i++)
        out[k++] = (char)toupper((unsigned char)in[i]);
    out[k] = '\0';
}

#define FPEG_OPT_ALGO_HINT                                                     \
    "auto, LN_COBYLA, LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, AUGLAG+LN_SBPLX, "   \
    "GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, G_MLSL_LDS+LN_COBYLA"

/* One NLopt name (already normalised): known, compiled in, derivative-free. */
static int fpeg_opt_algo_one(const char *name, const char *written,
                             nlopt_algorithm *a, char *err, size_t errlen)
{
    int id = (int)nlopt_algorithm_from_string(name);
    if (id < 0 || id >= NLOPT_NUM_ALGORITHMS) {
        const char *names[NLOPT_NUM_ALGORITHMS + 1];
        const char *near;
        int k;
        for (k = 0; k < NLOPT_NUM_ALGORITHMS; k++)
            names[k] = nlopt_algorithm_to_string((nlopt_algorithm)k);
        names[k] = "auto";
        near = fpeg_suggest(name, names, NLOPT_NUM_ALGORITHMS + 1);
        if (near)
            return fpeg_opt_fail(err, errlen,
                                 "unknown algorithm '%s' (did you mean "
                                 "'%s'?)",
                                 written, near);
        return fpeg_opt_fail(err, errlen,
                             "unknown algorithm '%s' (use " FPEG_OPT_ALGO_HINT
                             ", or another derivative-free NLopt name)",
                             written);
    }
    if (strstr(nlopt_algorithm_name((nlopt_algorithm)id), "NOT COMPILED"))
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' is not compiled into this "
                             "NLopt",
                             written);
    if (name[0] && name[1] == 'D' && (name[0] == 'L' || name[0] == 'G'))
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' needs gradients, which a "
                             "simulated case does not give; use a "
                             "derivative-free one (" FPEG_OPT_ALGO_HINT ")",
                             written);
    if (id == NLOPT_AUGLAG_EQ || id == NLOPT_LN_AUGLAG_EQ)
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' is for equality "
                             "constraints, which an optimize spec does "
                             "not have; use AUGLAG",
                             written);
    if (id == NLOPT_LN_NEWUOA)
        return fpeg_opt_fail(err, errlen,
                             "algorithm '%s' takes no bounds; use "
                             "LN_NEWUOA_BOUND or LN_BOBYQA",
                             written);
    *a = (nlopt_algorithm)id;
    return 0;
}

/* Parses "auto", "NAME" or "NAME+LOCAL". */
static int fpeg_opt_algo_parse(const char *text, fpeg_opt_algo *al, char *err,
                               size_t errlen)
{
    char head[80], tail[80];
    const char *plus = strchr(text, '+');
    size_t hn = plus ? (size_t)(plus - text) : strlen(text);
    nlopt_algorithm a;
    int rc;

    al->local = (nlopt_algorithm)-1;
    if (strcasecmp(text, "auto") == 0) {
        al->strategy = FPEG_OPT_AUTO;
        al->main = NLOPT_LN_COBYLA;
        return 0;
    }
    fpeg_opt_algo_norm(text, hn, head, sizeof head);
    if ((rc = fpeg_opt_algo_one(head, text, &a, err, errlen)) != 0)
        return rc;
    /* Old spellings with an implied sub-algorithm. */
    if (a == NLOPT_LN_AUGLAG)
        a = NLOPT_AUGLAG;
    else if (a == NLOPT_GN_MLSL)
        a = NLOPT_G_MLSL;
    else if (a == NLOPT_GN_MLSL_LDS)
        a = NLOPT_G_MLSL_LDS;
    al->main = a;
    if (plus) {
        nlopt_algorithm loc;
        if (!fpeg_opt_algo_takes_local(a))
            return fpeg_opt_fail(
                err, errlen,
                "algorithm '%s': '%.*s' takes no sub-algorithm; only AUGLAG, "
                "G_MLSL and G_MLSL_LDS do (e.g. AUGLAG+LN_SBPLX)",
                text, (int)hn, text);
        fpeg_opt_algo_norm(plus + 1, strlen(plus + 1), tail, sizeof tail);
        if ((rc = fpeg_opt_algo_one(tail, plus + 1, &loc, err, errlen)) != 0)
            return rc;
        if (strncmp(tail, "LN_", 3) != 0 || loc == NLOPT_LN_AUGLAG)
            return fpeg_opt_fail(err, errlen,
                                 "algorithm '%s': the sub-algorithm must "
                                 "be a local derivative-free one (LN_*, "
                                 "not AUGLAG), found '%s'",
                                 text, plus + 1);
        al->local = loc;
    } else if (a == NLOPT_AUGLAG) {
        al->local = NLOPT_LN_SBPLX;
    } else if (a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS) {
        al->local = NLOPT_LN_COBYLA;
    }
    if (a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS || head[0] == 'G')
        al->strategy = FPEG_OPT_GLOBAL;
    else
        al->strategy = FPEG_OPT_MULTISTART;
    return 0;
}

/* ---------------------------------------------------------------- checks */

static int fpeg_opt_word(char c)
{
    return isalnum((unsigned char)c) || c == '_';
}

/* Finds `key:` (a whole word, outside comments, after byte `after`) and,
 * when value is given, that value right after it (optionally quoted).
 * Sets 1-based line and column of the value (or the key).  1 if found. */
static int fpeg_opt_locate(const char *text, const char *key, const char *value,
                           size_t after, size_t *line, size_t *col)
{
    size_t kn = strlen(key), i, ln = 1, ls = 0;
    int in_comment = 0;
    for (i = 0; text[i]; i++) {
        char c = text[i];
        if (c == '\n') {
            ln++;
            ls = i + 1;
            in_comment = 0;
            continue;
        }
        if (in_comment)
            continue;
        if (c == '#' && (i == ls || isspace((unsigned char)text[i - 1]))) {
            in_comment = 1;
            continue;
        }
        if (i < after || strncmp(text + i, key, kn) != 0 ||
            (i > 0 && fpeg_opt_word(text[i - 1])))
            continue;
        {
            size_t j = i + kn, v;
            while (text[j] == ' ' || text[j] == '\t')
                j++;
            if (text[j] != ':')
                continue;
            j++;
            while (text[j] == ' ' || text[j] == '\t')
                j++;
            v = j;
            if (value) {
                size_t vn = strlen(value);
                if (text[j] == '"' || text[j] == '\'')
                    j++;
                if (strncmp(text + j, value, vn) != 0 ||
                    fpeg_opt_word(text[j + vn]))
                    continue;
            }
            *line = ln;
            *col = (value ? v : i) - ls + 1;
            return 1;
        }
    }
    return 0;
}

static int fpeg_opt_check_fail(const fpeg_spec *s, const char *key,
                               const char *value, size_t after, char *err,
                               size_t errlen, const char *msg)
{
    size_t line, col;
    if (err && errlen) {
        if (s->text && fpeg_opt_locate(s->text, key, value, after, &line, &col))
            snprintf(err, errlen, "%s:%zu:%zu: %s", s->path, line, col, msg);
        else
            snprintf(err, errlen, "%s: optimize: %s", s->path, msg);
    }
    return FPEG_OPT_EINVAL;
}

/* Byte offset of `key:` in the text, 0 if not found. */
static size_t fpeg_opt_offset(const char *text, const char *key)
{
    size_t line, col, i, ln = 1;
    if (!text || !fpeg_opt_locate(text, key, NULL, 0, &line, &col))
        return 0;
    for (i = 0; text[i] && ln < line; i++)
        if (text[i] == '\n')
            ln++;
    return i + col - 1;
}

/* Defined for the model and not NaN by construction: the linear model
 * reports no pressure (MODEL.md), so p_max is NaN in every linear case. */
static int fpeg_opt_output_usable(fpeg_model m, int id)
{
    if (!fpeg_output_defined(m, (fpeg_output_id)id))
        return 0;
    return !(m == FPEG_MODEL_LINEAR && id == FPEG_OUT_p_max);
}

int fpeg_opt_check(const fpeg_spec *s, char *err, size_t errlen)
{
    const fpeg_spec_opt *o;
    fpeg_opt_algo al;
    char msg[512];
    int j;
    if (err && errlen)
        err[0] = '\0';
    if (!s)
        return fpeg_opt_fail(err, errlen, "no spec");
    o = &s->opt;
    if (s->kind != FPEG_SPEC_OPTIMIZE)
        return fpeg_opt_fail(err, errlen,
                             "%s: not an optimize spec (no 'optimize:' "
                             "section)",
                             s->path);
    if (fpeg_opt_algo_parse(o->algorithm, &al, msg, sizeof msg))
        return fpeg_opt_check_fail(s, "algorithm", o->algorithm, 0, err, errlen,
                                   msg);
    if (o->objective < 0 || o->objective >= FPEG_OUT_COUNT)
        return fpeg_opt_fail(err, errlen, "%s: optimize: no objective",
                             s->path);
    if (!fpeg_opt_output_usable(s->model, o->objective)) {
        const char *name =
            fpeg_output_info_get((fpeg_output_id)o->objective)->name;
        snprintf(msg, sizeof msg,
                 "%s: output '%s' is not defined for model '%s'",
                 o->sense > 0 ? "maximize" : "minimize", name,
                 fpeg_model_str(s->model));
        return fpeg_opt_check_fail(s, o->sense > 0 ? "maximize" : "minimize",
                                   name, 0, err, errlen, msg);
    }
    for (j = 0; j < o->ncons; j++) {
        const char *name =
            fpeg_output_info_get((fpeg_output_id)o->con_output[j])->name;
        if (fpeg_opt_output_usable(s->model, o->con_output[j]))
            continue;
        snprintf(msg, sizeof msg,
                 "constraint '%s': output not defined for model '%s'", name,
                 fpeg_model_str(s->model));
        return fpeg_opt_check_fail(s, name, NULL,
                                   fpeg_opt_offset(s->text, "constraints"), err,
                                   errlen, msg);
    }
    if (o->nvars < 1 || o->nvars > FPEG_SPEC_SOBOL_MAX_DIM) {
        snprintf(msg, sizeof msg, "variables: 1 to %d are allowed, found %d",
                 FPEG_SPEC_SOBOL_MAX_DIM, o->nvars);
        return fpeg_opt_check_fail(s, "variables", NULL, 0, err, errlen, msg);
    }
    return 0;
}

/* ---------------------------------------------------------------- problem */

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
    const volatile sig_atomic_t *interrupt;
    double deadline; /* monotonic seconds; INFINITY: none */
} fpeg_opt_problem;

static double fpeg_opt_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void fpeg_opt_problem_init(fpeg_opt_problem *P, const fpeg_spec *s,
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
    P->interrupt = op->interrupt;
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
static void fpeg_opt_point(const fpeg_opt_problem *P, const double *u,
                           double *x, fpeg_params *p)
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

static void fpeg_opt_params_from_x(const fpeg_opt_problem *P, const double *x,
                                   fpeg_params *p)
{
    int j;
    *p = P->base;
    for (j = 0; j < P->n; j++)
        *fpeg_param_ref(p, (fpeg_param_id)P->o->var_param[j]) = x[j];
}

static int fpeg_opt_feasible(const fpeg_opt_problem *P, int status, double obj,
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
static double fpeg_opt_violation(const fpeg_opt_problem *P, const double *cons)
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

static void fpeg_opt_evals_init(fpeg_opt_evals *e, int nvars, int ncons)
{
    memset(e, 0, sizeof *e);
    e->nvars = nvars;
    e->ncons = ncons;
}

static void fpeg_opt_evals_free(fpeg_opt_evals *e)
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
            return -1;                                                         \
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

static int fpeg_opt_evals_push(fpeg_opt_evals *e, int start, int index,
                               const double *x, double obj, const double *cons,
                               int feasible, int status)
{
    size_t i = e->n, nv = (size_t)e->nvars, nc = (size_t)e->ncons;
    if (fpeg_opt_evals_reserve(e, i + 1))
        return -1;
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

static int fpeg_opt_evals_append(fpeg_opt_evals *d, const fpeg_opt_evals *s)
{
    size_t nv = (size_t)d->nvars, nc = (size_t)d->ncons, i = d->n;
    if (s->n == 0)
        return 0;
    if (fpeg_opt_evals_reserve(d, d->n + s->n))
        return -1;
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

/* One result's row: objective and constrained outputs. */
static void fpeg_opt_row(const fpeg_opt_problem *P, const fpeg_result *r,
                         double *obj, double *cons)
{
    int j;
    *obj = r->v[P->o->objective];
    for (j = 0; j < P->o->ncons; j++)
        cons[j] = r->v[P->o->con_output[j]];
}

/* -------------------------------------------------------------- one search */

typedef struct {
    const fpeg_opt_problem *P;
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
} fpeg_opt_run;

static void fpeg_opt_run_init(fpeg_opt_run *R, const fpeg_opt_problem *P,
                              int id, fpeg_opt_origin origin, const double *u0)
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
    if (P->interrupt && *P->interrupt) {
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
        fpeg_opt_now() >= P->deadline) {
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
static void fpeg_opt_run_preload(fpeg_opt_run *R, const double *u, int status,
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
static void fpeg_opt_run_search(fpeg_opt_run *R)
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

/* ----------------------------------------------------------- global stage */

/* n points of the seed-shifted Sobol sequence in [0, 1)^d. */
static int fpeg_opt_sobol(size_t n, int d, uint64_t seed, double *u)
{
    double lo[FPEG_PARAM_COUNT], hi[FPEG_PARAM_COUNT], shift[FPEG_PARAM_COUNT];
    fpeg_design_rng rng;
    size_t i;
    int j;
    if (d < 1 || d > FPEG_PARAM_COUNT)
        return -1;
    for (j = 0; j < FPEG_PARAM_COUNT; j++) {
        lo[j] = 0.0;
        hi[j] = 1.0;
    }
    if (fpeg_design_fill("sobol", n, d, lo, hi, seed, u))
        return -1;
    fpeg_design_rng_seed(&rng, seed);
    for (j = 0; j < d; j++)
        shift[j] = fpeg_design_rng_uniform(&rng);
    for (i = 0; i < n; i++)
        for (j = 0; j < d; j++) {
            double v = u[i * (size_t)d + (size_t)j] + shift[j];
            u[i * (size_t)d + (size_t)j] = v >= 1.0 ? v - 1.0 : v;
        }
    return 0;
}

/* Runs the points u (n x d) in batches into the log as start -1.  Stops
 * early (between batches) on an interrupt or, after the first batch, the
 * deadline. */
static int fpeg_opt_sample(const fpeg_opt_problem *P, const double *u, size_t n,
                           int threads, fpeg_opt_evals *log,
                           int *stop_interrupt, int *stop_time)
{
    size_t chunk = n < FPEG_OPT_CHUNK ? n : FPEG_OPT_CHUNK, i0, i;
    fpeg_params *cases = malloc((chunk ? chunk : 1) * sizeof *cases);
    fpeg_result *res = malloc((chunk ? chunk : 1) * sizeof *res);
    double *x = malloc((chunk ? chunk : 1) * (size_t)P->n * sizeof *x);
    double cons[FPEG_OUT_COUNT], obj;
    int rc = 0;
    if (!cases || !res || !x) {
        rc = -1;
        goto done;
    }
    for (i0 = 0; i0 < n; i0 += chunk) {
        size_t m = n - i0 < chunk ? n - i0 : chunk;
        if (P->interrupt && *P->interrupt) {
            *stop_interrupt = 1;
            break;
        }
        /* max_time: checked after the first batch, which always runs */
        if (i0 > 0 && isfinite(P->deadline) && fpeg_opt_now() >= P->deadline) {
            *stop_time = 1;
            break;
        }
        for (i = 0; i < m; i++)
            fpeg_opt_point(P, u + (i0 + i) * (size_t)P->n, x + i * (size_t)P->n,
                           &cases[i]);
        fpeg_run_batch(P->model, &P->integ, cases, res, m, threads);
        for (i = 0; i < m; i++) {
            int feas;
            fpeg_opt_row(P, &res[i], &obj, cons);
            feas = fpeg_opt_feasible(P, (int)res[i].status, obj, cons);
            if (fpeg_opt_evals_push(log, -1, (int)(i0 + i),
                                    x + i * (size_t)P->n, obj, cons, feas,
                                    (int)res[i].status)) {
                rc = -1;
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

static void fpeg_opt_x_to_u(const fpeg_opt_problem *P, const double *x,
                            double *u)
{
    int j;
    for (j = 0; j < P->n; j++)
        u[j] = (x[j] - P->o->lo[j]) / (P->o->hi[j] - P->o->lo[j]);
}

/* Up to k rows of the sample as starts: the best feasible first, then the
 * least violating, at least dmin apart in u when enough are.  Returns the
 * count placed in rows[]. */
static int fpeg_opt_pick(const fpeg_opt_problem *P, const fpeg_opt_evals *e,
                         int k, double dmin, size_t *rows)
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
static int fpeg_opt_spec_start(const fpeg_opt_problem *P, double *u)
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
static void fpeg_opt_explain(const fpeg_opt_problem *P, const fpeg_opt_evals *e,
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
                 fpeg_output_info_get((fpeg_output_id)P->o->objective)->name,
                 count[best], e->n);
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

/* ------------------------------------------------------------ continuation */

/* Budgets: `total` cases over k runs, the first total % k one more. */
static long fpeg_opt_share(long total, int k, int i)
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
static void fpeg_opt_continue(const fpeg_opt_problem *P, fpeg_opt_run *runs,
                              int nruns, long used_before, long b_min,
                              double step, int threads)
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
        {
            int nth = threads < m ? threads : m;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
            for (i = 0; i < m; i++)
                fpeg_opt_run_search(sel[i]);
        }
    }
done:
    free(pick);
    free(sel);
}

/* -------------------------------------------------------------- the driver */

void fpeg_opt_result_destroy(fpeg_opt_result *r)
{
    if (!r)
        return;
    fpeg_opt_evals_free(&r->evals);
    free(r->starts);
    free(r);
}

static int fpeg_opt_fail_nomem(char *err, size_t errlen)
{
    if (err && errlen)
        snprintf(err, errlen, "optimize: out of memory");
    return FPEG_OPT_ENOMEM;
}

static void fpeg_opt_runs_free(fpeg_opt_run *runs, int k)
{
    int i;
    if (!runs)
        return;
    for (i = 0; i < k; i++)
        fpeg_opt_evals_free(&runs[i].log);
    free(runs);
}

static void fpeg_opt_runs_exec(fpeg_opt_run *runs, int k, int threads)
{
    int i;
    if (threads <= 0)
        threads = omp_get_max_threads();
    if (threads > k)
        threads = k;
    if (threads < 1)
        threads = 1;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (i = 0; i < k; i++)
        fpeg_opt_run_search(&runs[i]);
}

int fpeg_optimize(const fpeg_spec *s, const fpeg_opt_options *op_in,
                  fpeg_opt_result **out, char *err, size_t errlen)
{
    fpeg_opt_options op;
    fpeg_opt_problem P;
    fpeg_opt_result *R = NULL;
    fpeg_opt_evals sample;
    fpeg_opt_run *runs = NULL;
    double *u = NULL, t0 = fpeg_opt_now();
    int nruns = 0, i, rc, stop_int = 0, stop_time = 0, stop_budget = 0;
    int threads, converged_all = 1;
    const fpeg_spec_opt *o;

    if (out)
        *out = NULL;
    if (op_in)
        op = *op_in;
    else
        fpeg_opt_options_default(&op);
    if ((rc = fpeg_opt_check(s, err, errlen)) != 0)
        return rc;
    if (!out)
        return fpeg_opt_fail(err, errlen, "optimize: no result pointer");
    if (op.refine_factor < 1)
        op.refine_factor = 1;
    threads = op.threads > 0 ? op.threads : omp_get_max_threads();
    o = &s->opt;
    fpeg_opt_problem_init(&P, s, &op, t0);
    fpeg_opt_algo_parse(o->algorithm, &P.algo, NULL, 0);
    fpeg_opt_evals_init(&sample, P.n, o->ncons);

    R = calloc(1, sizeof *R);
    if (!R)
        return fpeg_opt_fail_nomem(err, errlen);
    R->model = s->model;
    R->opt = *o;
    R->threads = threads;
    fpeg_opt_evals_init(&R->evals, P.n, o->ncons);

    if (P.algo.strategy == FPEG_OPT_AUTO) {
        /* 1: the global sample, all lanes, all threads. */
        long ng = lround(op.global_fraction * (double)o->max_evals);
        int k = o->starts, has_spec;
        double us[FPEG_PARAM_COUNT], h, fscale = 0.0, fworst = 0.0;
        int have_worst = 0;
        size_t *rows, j;
        long rest, b_min;
        if (ng < 1)
            ng = 1;
        if (ng > o->max_evals)
            ng = o->max_evals;
        u = malloc((size_t)ng * (size_t)P.n * sizeof *u);
        if (!u || fpeg_opt_sobol((size_t)ng, P.n, P.seed, u) ||
            fpeg_opt_sample(&P, u, (size_t)ng, threads, &sample, &stop_int,
                            &stop_time))
            goto nomem;
        if ((long)sample.n < ng)
            converged_all = 0;
        for (j = 0; j < sample.n; j++)
            if (sample.status[j] == FPEG_STATUS_OK &&
                isfinite(sample.objective[j])) {
                double f = -(double)o->sense * sample.objective[j];
                if (fabs(sample.objective[j]) > fscale)
                    fscale = fabs(sample.objective[j]);
                if (!have_worst || f > fworst)
                    fworst = f;
                have_worst = 1;
            }
        if (!(fscale > 0))
            fscale = 1.0;
        /* 2: starts from the best distinct points (and the spec's). */
        h = pow((double)ng, -1.0 / (double)P.n);
        if (h < FPEG_OPT_STEP_MIN)
            h = FPEG_OPT_STEP_MIN;
        if (h > FPEG_OPT_STEP_MAX)
            h = FPEG_OPT_STEP_MAX;
        rest = o->max_evals - (long)sample.n;
        has_spec = rest > 0 && fpeg_opt_spec_start(&P, us);
        b_min = (long)FPEG_OPT_MIN_LOCAL * (P.n + 1);
        if ((long)k + has_spec > rest / b_min)
            k = (int)(rest / b_min - has_spec);
        if (k < 1 && !has_spec)
            k = rest > 0 ? 1 : 0;
        if (k < 0)
            k = 0;
        rows = malloc(((size_t)k + 1) * sizeof *rows);
        if (!rows)
            goto nomem;
        k = stop_int || stop_time
                ? 0
                : fpeg_opt_pick(&P, &sample, k, FPEG_OPT_DISTINCT * h, rows);
        if (k < 0) {
            free(rows);
            goto nomem;
        }
        if (stop_int || stop_time)
            has_spec = 0;
        nruns = k + has_spec;
        runs = calloc((size_t)(nruns ? nruns : 1), sizeof *runs);
        if (!runs) {
            free(rows);
            goto nomem;
        }
        for (i = 0; i < nruns; i++) {
            fpeg_opt_run *Rn = &runs[i];
            double ui[FPEG_PARAM_COUNT];
            if (has_spec && i == 0) {
                fpeg_opt_run_init(Rn, &P, i, FPEG_OPT_ORIGIN_SPEC, us);
            } else {
                size_t row = rows[i - has_spec];
                fpeg_opt_x_to_u(&P, sample.x + row * (size_t)P.n, ui);
                fpeg_opt_run_init(Rn, &P, i, FPEG_OPT_ORIGIN_SAMPLE, ui);
            }
            Rn->objscale = fscale;
            Rn->have_scale = 1;
            Rn->f_worst = fworst / fscale;
            Rn->have_worst = have_worst;
            Rn->step = h;
            Rn->budget = fpeg_opt_share(rest, nruns, i);
            if (!(has_spec && i == 0)) {
                size_t row = rows[i - has_spec];
                fpeg_opt_run_preload(Rn, Rn->u0, sample.status[row],
                                     sample.objective[row],
                                     sample.cons + row * (size_t)o->ncons);
            }
        }
        free(rows);
        snprintf(R->plan, sizeof R->plan,
                 "auto: %zu-point Sobol sample + %d LN_COBYLA start%s",
                 sample.n, nruns, nruns == 1 ? "" : "s");
        fpeg_opt_runs_exec(runs, nruns, threads);
        fpeg_opt_continue(&P, runs, nruns, (long)sample.n, b_min, h, threads);
    } else if (P.algo.strategy == FPEG_OPT_MULTISTART) {
        double us[FPEG_PARAM_COUNT];
        int has_spec = fpeg_opt_spec_start(&P, us), k = o->starts;
        if ((long)k + has_spec > o->max_evals)
            k = (int)(o->max_evals - has_spec > 0 ? o->max_evals - has_spec
                                                  : 0);
        nruns = k + has_spec;
        u = malloc(((size_t)k + 1) * (size_t)P.n * sizeof *u);
        runs = calloc((size_t)nruns, sizeof *runs);
        if (!u || !runs || (k > 0 && fpeg_opt_sobol((size_t)k, P.n, P.seed, u)))
            goto nomem;
        for (i = 0; i < nruns; i++) {
            fpeg_opt_run *Rn = &runs[i];
            if (has_spec && i == 0)
                fpeg_opt_run_init(Rn, &P, i, FPEG_OPT_ORIGIN_SPEC, us);
            else
                fpeg_opt_run_init(Rn, &P, i, FPEG_OPT_ORIGIN_SOBOL,
                                  u + (size_t)(i - has_spec) * (size_t)P.n);
            Rn->alg = P.algo.main;
            Rn->local = P.algo.local;
            Rn->budget = fpeg_opt_share(o->max_evals, nruns, i);
        }
        snprintf(R->plan, sizeof R->plan, "%s%s%s multistart from %d point%s",
                 nlopt_algorithm_to_string(P.algo.main),
                 (int)P.algo.local >= 0 ? "+" : "",
                 (int)P.algo.local >= 0
                     ? nlopt_algorithm_to_string(P.algo.local)
                     : "",
                 nruns, nruns == 1 ? "" : "s");
        fpeg_opt_runs_exec(runs, nruns, threads);
    } else {
        /* One global run, then COBYLA from its best point. */
        double us[FPEG_PARAM_COUNT], ub[FPEG_PARAM_COUNT];
        long b0 = lround(FPEG_OPT_GLOBAL_RUN_SHARE * (double)o->max_evals);
        fpeg_opt_run *G;
        long row;
        if (b0 < 1)
            b0 = 1;
        if (!fpeg_opt_spec_start(&P, us))
            for (i = 0; i < P.n; i++)
                us[i] = 0.5;
        runs = calloc(2, sizeof *runs);
        if (!runs)
            goto nomem;
        G = &runs[0];
        fpeg_opt_run_init(G, &P, 0, FPEG_OPT_ORIGIN_GLOBAL, us);
        G->alg = P.algo.main;
        G->local = P.algo.local;
        G->budget = b0;
        nruns = 1;
        fpeg_opt_run_search(G);
        snprintf(R->plan, sizeof R->plan, "%s%s%s, then LN_COBYLA polish",
                 nlopt_algorithm_to_string(P.algo.main),
                 (int)P.algo.local >= 0 ? "+" : "",
                 (int)P.algo.local >= 0
                     ? nlopt_algorithm_to_string(P.algo.local)
                     : "");
        row = G->best_row >= 0 ? G->best_row : G->lv_row;
        if (!G->oom && !G->stop_interrupt && !G->stop_time && row >= 0 &&
            o->max_evals - G->evals > 0) {
            fpeg_opt_run *Q = &runs[1];
            fpeg_opt_x_to_u(&P, G->log.x + (size_t)row * (size_t)P.n, ub);
            fpeg_opt_run_init(Q, &P, 1, FPEG_OPT_ORIGIN_POLISH, ub);
            Q->objscale = G->objscale;
            Q->have_scale = 1;
            Q->f_worst = G->f_worst;
            Q->have_worst = G->have_worst;
            Q->step = FPEG_OPT_POLISH_STEP;
            Q->budget = o->max_evals - G->evals;
            fpeg_opt_run_preload(Q, ub, G->log.status[row],
                                 G->log.objective[row],
                                 G->log.cons + (size_t)row * (size_t)o->ncons);
            nruns = 2;
            fpeg_opt_run_search(Q);
        }
    }

    /* 3: everything in order, and the best over all. */
    if (fpeg_opt_evals_append(&R->evals, &sample))
        goto nomem;
    R->starts = calloc((size_t)(nruns ? nruns : 1), sizeof *R->starts);
    if (!R->starts)
        goto nomem;
    R->nstarts = nruns;
    for (i = 0; i < nruns; i++) {
        fpeg_opt_run *Rn = &runs[i];
        fpeg_opt_start_info *si = &R->starts[i];
        double x0[FPEG_PARAM_COUNT];
        fpeg_params dummy;
        if (Rn->oom || fpeg_opt_evals_append(&R->evals, &Rn->log))
            goto nomem;
        si->id = Rn->id;
        si->origin = Rn->origin;
        fpeg_opt_point(&P, Rn->u0, x0, &dummy);
        memcpy(si->x0, x0, (size_t)P.n * sizeof *x0);
        si->evals = Rn->evals;
        si->segments = Rn->segments;
        si->nlopt_result = (int)Rn->result;
        si->found = Rn->best_row >= 0;
        si->best = si->found ? Rn->log.objective[Rn->best_row] : NAN;
        stop_int |= Rn->stop_interrupt;
        stop_time |= Rn->stop_time;
        if (Rn->stop_budget || Rn->result == NLOPT_MAXEVAL_REACHED)
            stop_budget = 1;
        if (!(Rn->result == NLOPT_SUCCESS || Rn->result == NLOPT_XTOL_REACHED ||
              Rn->result == NLOPT_FTOL_REACHED ||
              Rn->result == NLOPT_STOPVAL_REACHED))
            converged_all = 0;
    }
    if (P.algo.strategy == FPEG_OPT_GLOBAL && !stop_int && !stop_time)
        stop_budget = stop_budget || runs[0].result == NLOPT_MAXEVAL_REACHED;
    if (stop_int || (P.interrupt && *P.interrupt))
        R->stop = FPEG_OPT_STOP_INTERRUPTED;
    else if (stop_time)
        R->stop = FPEG_OPT_STOP_MAX_TIME;
    else if (stop_budget || !converged_all)
        R->stop = FPEG_OPT_STOP_MAX_EVALS;
    else
        R->stop = FPEG_OPT_STOP_CONVERGED;
    {
        size_t r;
        double bestval = 0.0;
        for (r = 0; r < R->evals.n; r++) {
            double val = (double)o->sense * R->evals.objective[r];
            if (R->evals.feasible[r] && (!R->found || val > bestval)) {
                R->found = 1;
                R->best_eval = r;
                bestval = val;
            }
        }
    }
    if (R->found) {
        fpeg_integrator fine = s->integ;
        const double *bx = R->evals.x + R->best_eval * (size_t)P.n;
        double a[FPEG_OUT_COUNT + 1], b[FPEG_OUT_COUNT + 1], worst = 0.0;
        int j;
        memcpy(R->best_x, bx, (size_t)P.n * sizeof *bx);
        fpeg_opt_params_from_x(&P, bx, &R->best_params);
        fpeg_run_case(P.model, &P.integ, &R->best_params, &R->best);
        fine.steps_per_cycle = s->integ.steps_per_cycle * op.refine_factor;
        R->best_steps = s->integ.steps_per_cycle;
        R->refine_steps = fine.steps_per_cycle;
        fpeg_run_case(P.model, &fine, &R->best_params, &R->refined);
        fpeg_opt_row(&P, &R->best, &a[0], a + 1);
        fpeg_opt_row(&P, &R->refined, &b[0], b + 1);
        R->refine_output = o->objective;
        for (j = 0; j <= o->ncons; j++) {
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
            R->refined.status != R->best.status || !(worst <= op.refine_rtol);
    } else {
        fpeg_opt_explain(&P, &R->evals, R->failure, sizeof R->failure);
    }
    R->wall_s = fpeg_opt_now() - t0;
    fpeg_opt_evals_free(&sample);
    fpeg_opt_runs_free(runs, nruns);
    free(u);
    *out = R;
    return FPEG_OPT_OK;

nomem:
    fpeg_opt_evals_free(&sample);
    fpeg_opt_runs_free(runs, nruns);
    free(u);
    fpeg_opt_result_destroy(R);
    return fpeg_opt_fail_nomem(err, errlen);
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
