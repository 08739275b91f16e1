/* fpeg: the flat C API for foreign-function callers (api.h).  Only glue: the
 * arrays are copied into the library's structs through its own tables, and
 * every computation is the public functions' own. */
#include "fpeg/api.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fpeg/error.h"
#include "fpeg/sweep.h"

static void api_message(char *err, size_t errlen, const char *text)
{
    if (err && errlen)
        snprintf(err, errlen, "%s", text);
}

/* ---- tables -------------------------------------------------------------- */

int fpeg_api_param_count(void)
{
    return FPEG_PARAM_COUNT;
}
int fpeg_api_output_count(void)
{
    return FPEG_OUT_COUNT;
}
int fpeg_api_model_count(void)
{
    return FPEG_MODEL_COUNT;
}
int fpeg_api_status_count(void)
{
    return FPEG_STATUS_COUNT;
}

const char *fpeg_api_param_name(int id)
{
    const fpeg_param_info *p = fpeg_param_info_get((fpeg_param_id)id);
    return p ? p->name : NULL;
}

const char *fpeg_api_param_unit(int id)
{
    const fpeg_param_info *p = fpeg_param_info_get((fpeg_param_id)id);
    return p ? fpeg_dim_si_unit(p->dim) : NULL;
}

const char *fpeg_api_output_name(int id)
{
    const fpeg_output_info *o = fpeg_output_info_get((fpeg_output_id)id);
    return o ? o->name : NULL;
}

const char *fpeg_api_output_unit(int id)
{
    const fpeg_output_info *o = fpeg_output_info_get((fpeg_output_id)id);
    return o ? fpeg_dim_si_unit(o->dim) : NULL;
}

const char *fpeg_api_output_long_name(int id)
{
    const fpeg_output_info *o = fpeg_output_info_get((fpeg_output_id)id);
    return o ? o->long_name : NULL;
}

static const char *const api_integrator_names[] = {
#define FPEG_X(type, field) #field,
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
};
#define API_INTEGRATOR_COUNT                                                   \
    ((int)(sizeof api_integrator_names / sizeof api_integrator_names[0]))

int fpeg_api_integrator_count(void)
{
    return API_INTEGRATOR_COUNT;
}

const char *fpeg_api_integrator_name(int i)
{
    return i >= 0 && i < API_INTEGRATOR_COUNT ? api_integrator_names[i] : NULL;
}

/* ---- arrays <-> structs -------------------------------------------------- */

static void api_params_from(fpeg_params *p, const double *v)
{
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        *fpeg_param_ref(p, (fpeg_param_id)i) = v[i];
}

void fpeg_api_params_default(double *v)
{
    fpeg_params p;
    fpeg_params_default(&p);
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        v[i] = fpeg_param_value(&p, (fpeg_param_id)i);
}

/* An INT setting arrives as a double; a fraction or one out of int's range
 * is refused rather than truncated. */
static int api_int_setting(const char *name, double v, int *out, char *err,
                           size_t errlen)
{
    if (!(v == floor(v)) || v < -2147483647.0 || v > 2147483647.0) {
        if (err && errlen)
            snprintf(err, errlen, "integrator %s: not an integer: %.17g", name,
                     v);
        return FPEG_EINVAL;
    }
    *out = (int)v;
    return FPEG_OK;
}

static int api_integrator_from(fpeg_integrator *in, const double *v, char *err,
                               size_t errlen)
{
    int k = 0;
    fpeg_integrator_default(in);
    if (!v)
        return FPEG_OK;
#define API_SET_INT(field)                                                     \
    if (api_int_setting(#field, v[k], &in->field, err, errlen))                \
        return FPEG_EINVAL;
#define API_SET_DOUBLE(field) in->field = v[k];
#define FPEG_X(type, field)                                                    \
    API_SET_##type(field);                                                     \
    k++;
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
#undef API_SET_INT
#undef API_SET_DOUBLE
    if (fpeg_integrator_check(in, err, errlen))
        return FPEG_EINVAL;
    return FPEG_OK;
}

void fpeg_api_integrator_default(double *v)
{
    fpeg_integrator in;
    int k = 0;
    fpeg_integrator_default(&in);
#define FPEG_X(type, field) v[k++] = (double)in.field;
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
}

static void api_outputs_to(const fpeg_result *r, double *outputs, int *status)
{
    if (outputs)
        memcpy(outputs, r->v, sizeof r->v);
    if (status)
        *status = (int)r->status;
}

/* ---- parameters and cases ------------------------------------------------ */

int fpeg_api_param_parse(const char *name, const char *text, int *id,
                         double *si, char *err, size_t errlen)
{
    char uerr[256];
    int found = fpeg_param_find(name);
    if (found < 0) {
        const char *near = fpeg_param_suggest(name);
        if (err && errlen && near)
            snprintf(err, errlen, "unknown parameter '%s' (did you mean '%s'?)",
                     name ? name : "", near);
        else if (err && errlen)
            snprintf(err, errlen, "unknown parameter '%s'", name ? name : "");
        return FPEG_EINVAL;
    }
    if (fpeg_unit_parse(text, fpeg_param_info_get((fpeg_param_id)found)->dim,
                        si, uerr, sizeof uerr)) {
        if (err && errlen)
            snprintf(err, errlen, "%s: %s", name, uerr);
        return FPEG_EINVAL;
    }
    *id = found;
    return FPEG_OK;
}

void fpeg_api_params_check(const double *params, char *err, size_t errlen)
{
    fpeg_params p;
    api_params_from(&p, params);
    if (fpeg_params_resolve(&p, err, errlen) == 0)
        api_message(err, errlen, "");
}

/* The checks every run makes: a known model and integrator settings. */
static int api_setup(int model, const double *integ, fpeg_integrator *in,
                     char *err, size_t errlen)
{
    if (model < 0 || model >= FPEG_MODEL_COUNT) {
        if (err && errlen)
            snprintf(err, errlen, "unknown model number %d", model);
        return FPEG_EINVAL;
    }
    return api_integrator_from(in, integ, err, errlen);
}

int fpeg_api_run(int model, const double *integ, const double *params, size_t n,
                 int threads, double *outputs, int *status, char *err,
                 size_t errlen)
{
    fpeg_integrator in;
    fpeg_params *cases;
    fpeg_result *res;
    if (api_setup(model, integ, &in, err, errlen))
        return FPEG_EINVAL;
    if (n == 0)
        return FPEG_OK;
    if (n == 1) { /* the path `fpeg run` takes */
        fpeg_params p;
        fpeg_result r;
        api_params_from(&p, params);
        fpeg_run_case((fpeg_model)model, &in, &p, &r);
        api_outputs_to(&r, outputs, status);
        return FPEG_OK;
    }
    cases = malloc(n * sizeof *cases);
    res = malloc(n * sizeof *res);
    if (!cases || !res) {
        free(cases);
        free(res);
        api_message(err, errlen, "out of memory");
        return FPEG_ENOMEM;
    }
    for (size_t i = 0; i < n; i++)
        api_params_from(&cases[i], params + i * FPEG_PARAM_COUNT);
    fpeg_run_batch((fpeg_model)model, &in, cases, res, n, threads);
    for (size_t i = 0; i < n; i++)
        api_outputs_to(&res[i], outputs ? outputs + i * FPEG_OUT_COUNT : NULL,
                       status ? status + i : NULL);
    free(cases);
    free(res);
    return FPEG_OK;
}

typedef struct {
    double *rows;
    size_t cap, n;
} api_trace_buf;

static int api_trace_row(void *user, const double row[5])
{
    api_trace_buf *b = user;
    if (b->n < b->cap)
        memcpy(b->rows + 5 * b->n, row, 5 * sizeof *row);
    b->n++;
    return 0;
}

int fpeg_api_trace(int model, const double *integ, const double *params,
                   double *rows, size_t cap, size_t *nrows, double *outputs,
                   int *status, char *err, size_t errlen)
{
    fpeg_integrator in;
    fpeg_params p;
    fpeg_result r;
    api_trace_buf b = {rows, rows ? cap : 0, 0};
    if (api_setup(model, integ, &in, err, errlen))
        return FPEG_EINVAL;
    api_params_from(&p, params);
    fpeg_run_case_traced((fpeg_model)model, &in, &p, &r, api_trace_row, &b);
    api_outputs_to(&r, outputs, status);
    if (nrows)
        *nrows = b.n;
    return FPEG_OK;
}

/* ---- specs: sweep and optimize ------------------------------------------- */

static fpeg_spec *api_spec(const char *path, const char *text, int expect,
                           char *err, size_t errlen)
{
    if (text)
        return fpeg_spec_parse(text, strlen(text), path, expect, err, errlen);
    return fpeg_spec_load(path, expect, err, errlen);
}

int fpeg_api_sweep(const char *path, const char *text, const char *out_path,
                   int threads, size_t *ncases, char *err, size_t errlen)
{
    fpeg_spec *s = api_spec(path, text, FPEG_SPEC_EXPECT_SWEEP, err, errlen);
    fpeg_sweep *w;
    int rc;
    size_t ran, slab;
    if (!s)
        return FPEG_EINVAL;
    if (!out_path)
        out_path = s->output;
    if (!out_path) {
        api_message(err, errlen,
                    "no output file: give one or set `output:` in the spec");
        fpeg_spec_destroy(s);
        return FPEG_EINVAL;
    }
    w = fpeg_sweep_create(s, out_path, err, errlen);
    if (!w) {
        fpeg_spec_destroy(s);
        return FPEG_EINVAL;
    }
    if (ncases)
        *ncases = fpeg_sweep_total(w);
    threads = fpeg_sweep_threads(threads);
    slab = (size_t)threads * FPEG_LANES * 64;
    rc = fpeg_sweep_begin(w, "fpeg_api_sweep", err, errlen);
    while (rc == 0 && fpeg_sweep_done(w) < fpeg_sweep_total(w))
        rc = fpeg_sweep_step(w, slab, threads, &ran, err, errlen);
    if (rc == 0) {
        fpeg_h5_meta meta;
        memset(&meta, 0, sizeof meta);
        meta.threads = threads;
        rc = fpeg_sweep_finish(w, &meta, err, errlen);
    }
    fpeg_sweep_destroy(w);
    fpeg_spec_destroy(s);
    return rc; /* sweep.h returns error.h's codes */
}

int fpeg_api_optimize(const char *path, const char *text, const char *out_path,
                      int threads, fpeg_opt_result **out, char *err,
                      size_t errlen)
{
    fpeg_opt_options o;
    fpeg_spec *s = api_spec(path, text, FPEG_SPEC_EXPECT_OPTIMIZE, err, errlen);
    int rc;
    *out = NULL;
    if (!s)
        return FPEG_EINVAL;
    if (fpeg_opt_check(s, err, errlen)) {
        fpeg_spec_destroy(s);
        return FPEG_EINVAL;
    }
    fpeg_opt_options_default(&o);
    o.threads = threads;
    rc = fpeg_optimize(s, &o, out, err, errlen);
    if (rc == FPEG_OK && out_path) {
        fpeg_h5_meta meta;
        memset(&meta, 0, sizeof meta);
        meta.title = s->title;
        meta.spec_text = s->text;
        meta.spec_sha256 = s->sha256;
        meta.spec_path = s->path;
        meta.integ = &s->integ;
        meta.threads = (*out)->threads;
        if (fpeg_opt_write_h5(out_path, *out, &meta, err, errlen)) {
            fpeg_opt_result_destroy(*out);
            *out = NULL;
            rc = FPEG_EIO;
        }
    }
    fpeg_spec_destroy(s);
    return rc;
}

/* ---- optimizer results --------------------------------------------------- */

double fpeg_api_opt_number(const fpeg_opt_result *r, const char *key)
{
    static const char *const best_keys[] = {
        "best_start", "best_eval", "steps_per_cycle", "refined_steps_per_cycle",
        "refine_rel"};
    if (!r || !key)
        return NAN;
    for (size_t i = 0; i < sizeof best_keys / sizeof best_keys[0]; i++)
        if (!strcmp(key, best_keys[i]) && !r->found)
            return NAN;
    if (!strcmp(key, "found"))
        return r->found;
    if (!strcmp(key, "model"))
        return (double)r->model;
    if (!strcmp(key, "sense"))
        return r->opt.sense;
    if (!strcmp(key, "objective"))
        return r->opt.objective;
    if (!strcmp(key, "nvars"))
        return r->opt.nvars;
    if (!strcmp(key, "ncons"))
        return r->opt.ncons;
    if (!strcmp(key, "evaluations"))
        return (double)r->evals.n;
    if (!strcmp(key, "starts"))
        return r->nstarts;
    if (!strcmp(key, "best_start"))
        return r->evals.start[r->best_eval];
    if (!strcmp(key, "best_eval"))
        return (double)r->best_eval;
    if (!strcmp(key, "steps_per_cycle"))
        return r->best_steps;
    if (!strcmp(key, "refined_steps_per_cycle"))
        return r->refine_steps;
    if (!strcmp(key, "refine_rel"))
        return r->refine_rel;
    if (!strcmp(key, "wall_s"))
        return r->wall_s;
    if (!strcmp(key, "threads"))
        return r->threads;
    return NAN;
}

const char *fpeg_api_opt_text(const fpeg_opt_result *r, const char *key)
{
    if (!r || !key)
        return NULL;
    if (!strcmp(key, "algorithm"))
        return r->opt.algorithm;
    if (!strcmp(key, "plan"))
        return r->plan;
    if (!strcmp(key, "stop_reason"))
        return fpeg_opt_stop_str(r->stop);
    if (!strcmp(key, "failure"))
        return r->failure;
    return NULL;
}

int fpeg_api_opt_var(const fpeg_opt_result *r, int j, double *best)
{
    if (!r || j < 0 || j >= r->opt.nvars)
        return -1;
    if (best)
        *best = r->found ? r->best_x[j] : NAN;
    return r->opt.var_param[j];
}

int fpeg_api_opt_constraint(const fpeg_opt_result *r, int j, int *active)
{
    fpeg_opt_options o;
    if (!r || j < 0 || j >= r->opt.ncons)
        return -1;
    fpeg_opt_options_default(&o);
    if (active)
        *active =
            r->found ? fpeg_opt_active(r, j, &r->best, o.active_rtol) != 0 : 0;
    return r->opt.con_output[j];
}

int fpeg_api_opt_outputs(const fpeg_opt_result *r, int which, double *outputs,
                         int *status)
{
    if (!r || !r->found)
        return FPEG_ENOTFOUND;
    api_outputs_to(which ? &r->refined : &r->best, outputs, status);
    return FPEG_OK;
}

void fpeg_api_opt_evals(const fpeg_opt_result *r, int *start, int *index,
                        double *x, double *objective, int *feasible,
                        int *status)
{
    const fpeg_opt_evals *e = &r->evals;
    for (size_t i = 0; i < e->n; i++) {
        if (start)
            start[i] = e->start[i];
        if (index)
            index[i] = e->index[i];
        if (objective)
            objective[i] = e->objective[i];
        if (feasible)
            feasible[i] = e->feasible[i];
        if (status)
            status[i] = e->status[i];
    }
    if (x && e->n)
        memcpy(x, e->x, e->n * (size_t)e->nvars * sizeof *x);
}
