/* The flat C API (api.h): its tables match the library's, its runs equal
 * fpeg_run_case bit for bit for any case count and thread count, its
 * messages are the library's, a text spec sweeps to a file and an optimize
 * spec's accessors agree with the result struct. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fpeg/api.h"
#include "fpeg/error.h"
#include "testutil.h"

#define NP FPEG_PARAM_COUNT
#define NO FPEG_OUT_COUNT

static int same_double(double a, double b)
{
    return a == b || (isnan(a) && isnan(b));
}

static void test_tables(void)
{
    double d[NP];
    fpeg_params p;
    CHECK(fpeg_api_param_count() == NP, "%d", fpeg_api_param_count());
    CHECK(fpeg_api_output_count() == NO, "%d", fpeg_api_output_count());
    CHECK(fpeg_api_model_count() == FPEG_MODEL_COUNT, "models");
    CHECK(fpeg_api_status_count() == FPEG_STATUS_COUNT, "statuses");
    CHECK(!strcmp(fpeg_api_param_name(FPEG_PARAM_STROKE), "stroke"), "stroke");
    CHECK(!strcmp(fpeg_api_param_unit(FPEG_PARAM_P_INTAKE), "Pa"), "Pa");
    CHECK(!strcmp(fpeg_api_output_name(FPEG_OUT_power), "power"), "power");
    CHECK(!strcmp(fpeg_api_output_unit(FPEG_OUT_power), "W"), "W");
    CHECK(fpeg_api_param_name(NP) == NULL && fpeg_api_output_name(-1) == NULL,
          "out of range");
    CHECK(!strcmp(fpeg_api_integrator_name(0), "steps_per_cycle"), "first");
    CHECK(fpeg_api_integrator_name(fpeg_api_integrator_count()) == NULL, "end");
    fpeg_api_params_default(d);
    fpeg_params_default(&p);
    for (int i = 0; i < NP; i++)
        CHECK(same_double(d[i], fpeg_param_value(&p, (fpeg_param_id)i)), "%s",
              fpeg_api_param_name(i));
}

static void test_parse(void)
{
    char err[256];
    int id = -1;
    double si = 0.0;
    CHECK(fpeg_api_param_parse("stroke", "31.5 mm", &id, &si, err,
                               sizeof err) == FPEG_OK,
          "%s", err);
    CHECK(id == FPEG_PARAM_STROKE && si == 0.0315, "%d %g", id, si);
    CHECK(fpeg_api_param_parse("strok", "30 mm", &id, &si, err, sizeof err) ==
              FPEG_EINVAL,
          "unknown");
    CHECK(!strcmp(err, "unknown parameter 'strok' (did you mean 'stroke'?)"),
          "%s", err);
    CHECK(fpeg_api_param_parse("stroke", "30 kg", &id, &si, err, sizeof err) ==
              FPEG_EINVAL,
          "unit");
    CHECK(!strncmp(err, "stroke: ", 8) && strstr(err, "mass"), "%s", err);
}

static void test_runs(void)
{
    enum { N = 37 };
    static double params[N * NP], out1[N * NO], out2[N * NO], one[NO];
    int st1[N], st2[N], st;
    char err[256];
    double integ[16];
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    for (int i = 0; i < N; i++) {
        double *p = params + i * NP;
        fpeg_api_params_default(p);
        p[FPEG_PARAM_ETA_COMB] = 0.3 + 0.7 * i / (N - 1); /* ok .. collision */
        p[FPEG_PARAM_LOAD] = 250.0 + 83.7 * (i % 9);
    }
    params[5 * NP + FPEG_PARAM_BORE] = -1.0; /* invalid */
    CHECK(fpeg_api_run(FPEG_MODEL_OTTO, NULL, params, N, 1, out1, st1, err,
                       sizeof err) == FPEG_OK,
          "%s", err);
    CHECK(fpeg_api_run(FPEG_MODEL_OTTO, NULL, params, N, 2, out2, st2, err,
                       sizeof err) == FPEG_OK,
          "%s", err);
    int seen[FPEG_STATUS_COUNT] = {0};
    for (int i = 0; i < N; i++) {
        fpeg_params p;
        fpeg_result r;
        for (int k = 0; k < NP; k++)
            *fpeg_param_ref(&p, (fpeg_param_id)k) = params[i * NP + k];
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &r);
        fpeg_api_run(FPEG_MODEL_OTTO, NULL, params + i * NP, 1, 1, one, &st,
                     err, sizeof err);
        CHECK(st1[i] == (int)r.status && st2[i] == st1[i] && st == st1[i],
              "case %d: %d %d %d", i, st1[i], st2[i], (int)r.status);
        seen[st1[i]]++;
        for (int k = 0; k < NO; k++) {
            CHECK(same_double(out1[i * NO + k], r.v[k]) &&
                      same_double(out2[i * NO + k], r.v[k]) &&
                      same_double(one[k], r.v[k]),
                  "case %d %s", i, fpeg_api_output_name(k));
        }
    }
    CHECK(seen[FPEG_STATUS_OK] && seen[FPEG_STATUS_COLLISION] &&
              seen[FPEG_STATUS_INVALID] == 1,
          "ok %d collision %d invalid %d", seen[0], seen[2], seen[5]);
    fpeg_api_params_check(params + 5 * NP, err, sizeof err);
    CHECK(strstr(err, "bore") != NULL, "%s", err);
    fpeg_api_params_check(params, err, sizeof err);
    CHECK(err[0] == '\0', "%s", err);

    /* a trace: every row counted, at most cap stored, the outputs a run's */
    {
        size_t nall = 0, nsome = 0;
        double *rows = malloc(200000 * 5 * sizeof *rows), few[4 * 5];
        CHECK(fpeg_api_trace(FPEG_MODEL_OTTO, NULL, params, rows, 200000, &nall,
                             one, &st, err, sizeof err) == FPEG_OK,
              "%s", err);
        CHECK(nall > 100 && nall <= 200000, "%zu rows", nall);
        CHECK(st == st1[0] && same_double(one[FPEG_OUT_f], out1[FPEG_OUT_f]),
              "trace outputs");
        CHECK(fpeg_api_trace(FPEG_MODEL_OTTO, NULL, params, few, 4, &nsome,
                             NULL, NULL, err, sizeof err) == FPEG_OK &&
                  nsome == nall && !memcmp(few, rows, sizeof few),
              "%zu vs %zu rows", nsome, nall);
        CHECK(rows[0] == 0.0 && rows[1] > 0.0 &&
                  rows[1] < params[FPEG_PARAM_STROKE] &&
                  rows[5 * (nall - 1)] > 0.0,
              "t0 %g x0 %g", rows[0], rows[1]);
        free(rows);
    }

    /* integrator settings as doubles */
    fpeg_api_integrator_default(integ);
    CHECK(integ[0] == in.steps_per_cycle, "%g", integ[0]);
    integ[0] = 2.5;
    CHECK(fpeg_api_run(FPEG_MODEL_OTTO, integ, params, 1, 1, one, &st, err,
                       sizeof err) == FPEG_EINVAL &&
              strstr(err, "steps_per_cycle"),
          "%s", err);
    integ[0] = -3;
    CHECK(fpeg_api_run(FPEG_MODEL_OTTO, integ, params, 1, 1, one, &st, err,
                       sizeof err) == FPEG_EINVAL,
          "negative steps");
    CHECK(fpeg_api_run(FPEG_MODEL_COUNT, NULL, params, 1, 1, one, &st, err,
                       sizeof err) == FPEG_EINVAL,
          "model");
}

static void test_specs(void)
{
    char err[512], path[256];
    size_t n = 0;
    const char *tmp = getenv("FPEG_TEST_TMP");
    fpeg_opt_result *r = NULL;
    char dir[200];
    snprintf(dir, sizeof dir, "%s", tmp && tmp[0] ? tmp : "/tmp");
    if (tmp && tmp[0]) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s'", tmp);
        CHECK(system(cmd) == 0, "mkdir");
    }
    snprintf(path, sizeof path, "%s/test_api_%ld.h5", dir, (long)getpid());
    CHECK(fpeg_api_sweep(NULL,
                         "{\"model\": \"linear\", \"axes\": {\"load\": "
                         "{\"values\": [200, 395, 600]}}}",
                         path, 1, &n, err, sizeof err) == FPEG_OK,
          "%s", err);
    CHECK(n == 3, "%zu cases", n);
    CHECK(access(path, R_OK) == 0, "%s written", path);
    remove(path);
    CHECK(fpeg_api_sweep("my.yaml",
                         "model: otto\naxes:\n  strok: {values: [1]}\n", path,
                         1, NULL, err, sizeof err) == FPEG_EINVAL,
          "bad spec");
    CHECK(!strncmp(err, "my.yaml:3:3: ", 13), "%s", err);
    CHECK(fpeg_api_sweep(NULL, "model: otto\naxes: {load: {values: [1]}}\n",
                         NULL, 1, NULL, err, sizeof err) == FPEG_EINVAL,
          "no output");

    CHECK(fpeg_api_optimize(NULL,
                            "model: otto\nparameters: {eta_comb: 0.5}\n"
                            "optimize:\n  maximize: power\n  variables:\n"
                            "    load: {from: 200, to: 1200}\n"
                            "  constraints: {gap: {min: 1 mm}}\n"
                            "  starts: 2\n  max_evals: 120\n",
                            NULL, 1, &r, err, sizeof err) == FPEG_OK,
          "%s", err);
    if (r) {
        double x, outs[NO];
        int active, st;
        CHECK(fpeg_api_opt_number(r, "found") == 1.0, "found");
        CHECK(fpeg_api_opt_number(r, "evaluations") == (double)r->evals.n, "n");
        CHECK(fpeg_api_opt_number(r, "objective") == FPEG_OUT_power,
              "objective");
        CHECK(fpeg_api_opt_number(r, "sense") == 1.0, "sense");
        CHECK(isnan(fpeg_api_opt_number(r, "no_such_key")), "unknown key");
        CHECK(fpeg_api_opt_var(r, 0, &x) == FPEG_PARAM_LOAD &&
                  x == r->best_x[0],
              "var");
        CHECK(fpeg_api_opt_var(r, 1, &x) == -1, "one variable");
        CHECK(fpeg_api_opt_constraint(r, 0, &active) == FPEG_OUT_gap, "gap");
        CHECK(fpeg_api_opt_outputs(r, 0, outs, &st) == FPEG_OK &&
                  outs[FPEG_OUT_power] == r->best.v[FPEG_OUT_power] &&
                  st == FPEG_STATUS_OK,
              "best outputs");
        CHECK(!strcmp(fpeg_api_opt_text(r, "stop_reason"),
                      fpeg_opt_stop_str(r->stop)),
              "stop");
        CHECK(fpeg_api_opt_text(r, "nope") == NULL, "text key");
        int *start = malloc(r->evals.n * sizeof *start);
        double *obj = malloc(r->evals.n * sizeof *obj);
        fpeg_api_opt_evals(r, start, NULL, NULL, obj, NULL, NULL);
        size_t b = r->best_eval;
        CHECK(obj[b] == r->best.v[FPEG_OUT_power] &&
                  start[b] == r->evals.start[b],
              "history row %zu", b);
        free(start);
        free(obj);
        fpeg_opt_result_destroy(r);
    }
    r = NULL;
    CHECK(fpeg_api_optimize(NULL, "model: otto\naxes: {load: {values: [1]}}\n",
                            NULL, 1, &r, err, sizeof err) == FPEG_EINVAL &&
              r == NULL,
          "a sweep spec is no optimize spec");
}

int main(void)
{
    test_tables();
    test_parse();
    test_runs();
    test_specs();
    return fpeg_test_finish("test_api");
}
