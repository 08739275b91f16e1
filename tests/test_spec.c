/* The spec parser (include/fpeg/spec.h): good fixtures parsed into the right
 * SI values and cases, each error class with its exact FILE:LINE:COLUMN and
 * message, the designs' defining properties, and the shipped sweep files.
 *
 * Fixtures live in tests/data/spec.  Each bad_*.yaml names its expected
 * message in a first-lines comment "# expect: FILE:LINE:COL: TEXT" (FILE is
 * the spec or its CSV, TEXT must follow the location); "# mode: optimize"
 * loads it as fpeg optimize would. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "design.h"
#include "fpeg/spec.h"
#include "sha256.h"
#include "spec_impl.h"
#include "testutil.h"

#define TOL 1e-15

static char data_dir[4096];

static const char *data_path(const char *name, char *buf, size_t len)
{
    snprintf(buf, len, "%s/%s", data_dir, name);
    return buf;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) {
        buf[n] = '\0';
        *len = (size_t)n;
    }
    return buf;
}

static fpeg_spec *load(const char *name, int expect)
{
    char path[4200], err[1024];
    fpeg_spec *s = fpeg_spec_load(data_path(name, path, sizeof path), expect,
                                  err, sizeof err);
    CHECK(s != NULL, "%s: %s", name, err);
    return s;
}

static void check_sha(const fpeg_spec *s, const char *name)
{
    char path[4200], hex[65];
    size_t len = 0;
    char *text = slurp(data_path(name, path, sizeof path), &len);
    CHECK(text != NULL, "cannot read %s", name);
    if (!text)
        return;
    fpeg_sha256_hex(text, len, hex);
    CHECK(strcmp(hex, s->sha256) == 0, "%s: sha256 %s, want %s", name,
          s->sha256, hex);
    CHECK(s->text_len == len && memcmp(s->text, text, len) == 0,
          "%s: text kept", name);
    free(text);
}

static void test_grid(void)
{
    const double p[] = {1.2e5, 1.4e5, 1.6e5, 1.8e5, 2.0e5};
    const double st[] = {0.030, 0.032, 0.034, 0.036};
    const double ld[] = {200, 395, 600};
    fpeg_spec *s = load("grid.yaml", FPEG_SPEC_EXPECT_SWEEP);
    fpeg_params c;
    size_t idx[FPEG_PARAM_COUNT];
    if (!s)
        return;
    CHECK(s->kind == FPEG_SPEC_GRID, "kind %d", (int)s->kind);
    CHECK(s->model == FPEG_MODEL_OTTO, "model %d", (int)s->model);
    CHECK(s->naxes == 3, "naxes %d", s->naxes);
    CHECK(s->axes[0].param == FPEG_PARAM_P_INTAKE &&
              s->axes[1].param == FPEG_PARAM_STROKE &&
              s->axes[2].param == FPEG_PARAM_LOAD,
          "axis order %d %d %d", s->axes[0].param, s->axes[1].param,
          s->axes[2].param);
    CHECK(s->axes[0].n == 5 && s->axes[1].n == 4 && s->axes[2].n == 3,
          "axis sizes %zu %zu %zu", s->axes[0].n, s->axes[1].n, s->axes[2].n);
    for (size_t i = 0; i < 5 && s->axes[0].n == 5; i++)
        CHECK_REL(s->axes[0].values[i], p[i], TOL);
    for (size_t i = 0; i < 4 && s->axes[1].n == 4; i++)
        CHECK_REL(s->axes[1].values[i], st[i], TOL);
    for (size_t i = 0; i < 3 && s->axes[2].n == 3; i++)
        CHECK_REL(s->axes[2].values[i], ld[i], TOL);
    CHECK(!s->axes[0].log_spacing && !s->axes[1].log_spacing, "linear spacing");
    CHECK(fpeg_spec_case_count(s) == 60, "cases %zu", fpeg_spec_case_count(s));

    /* parameters: units converted, flagged fixed; the rest default. */
    CHECK_REL(s->base.mass, 5.5, TOL);
    CHECK_REL(s->base.eta_comb, 0.5, TOL);
    CHECK_REL(s->base.T_intake, 298.15, TOL);
    CHECK_REL(s->base.clearance, 0.0027, TOL);
    CHECK(s->fixed[FPEG_PARAM_MASS] && s->fixed[FPEG_PARAM_ETA_COMB] &&
              s->fixed[FPEG_PARAM_T_INTAKE] && s->fixed[FPEG_PARAM_CLEARANCE],
          "fixed flags");
    CHECK(!s->fixed[FPEG_PARAM_STROKE] && !s->fixed[FPEG_PARAM_BORE],
          "axes and defaults are not fixed");
    CHECK_REL(s->base.bore, 0.0525, TOL);
    CHECK(isnan(s->base.x0) && isnan(s->base.compression_ratio),
          "derived fields stay unresolved");

    /* integrator: defaults overridden key by key. */
    CHECK(s->integ.steps_per_cycle == 300, "steps %d",
          s->integ.steps_per_cycle);
    CHECK_REL(s->integ.rtol, 1e-9, TOL);
    CHECK(s->integ.max_cycles == 500, "max_cycles %d", s->integ.max_cycles);
    CHECK_REL(s->integ.t_max, 1.5, TOL);
    CHECK(s->integ.accelerate == 0 && s->integ.time_transform == 1,
          "bools %d %d", s->integ.accelerate, s->integ.time_transform);
    CHECK(s->output && strcmp(s->output, "grid.h5") == 0, "output");
    CHECK(s->title && strncmp(s->title, "grid fixture", 12) == 0, "title");

    /* C order, last axis fastest: case 37 = (3, 0, 1). */
    fpeg_spec_case_index(s, 37, idx);
    CHECK(idx[0] == 3 && idx[1] == 0 && idx[2] == 1, "index %zu %zu %zu",
          idx[0], idx[1], idx[2]);
    fpeg_spec_case_params(s, 37, &c);
    CHECK_REL(c.p_intake, 1.8e5, TOL);
    CHECK_REL(c.stroke, 0.030, TOL);
    CHECK_REL(c.load, 395, TOL);
    CHECK_REL(c.mass, 5.5, TOL);
    fpeg_spec_case_index(s, 59, idx);
    CHECK(idx[0] == 4 && idx[1] == 3 && idx[2] == 2, "last index");
    fpeg_spec_case_params(s, 59, &c);
    CHECK(c.stroke == s->axes[1].values[3] && c.p_intake == 2.0e5 &&
              c.load == 600,
          "last case");
    fpeg_spec_case_params(s, 60, &c); /* out of range: the base */
    CHECK(c.stroke == s->base.stroke, "out of range gives the base");
    check_sha(s, "grid.yaml");
    fpeg_spec_destroy(s);
}

static void test_log(void)
{
    fpeg_spec *s = load("log.yaml", FPEG_SPEC_EXPECT_SWEEP);
    if (!s)
        return;
    CHECK(s->model == FPEG_MODEL_LINEAR, "model");
    CHECK(s->naxes == 3 && s->axes[0].n == 4 && s->axes[0].log_spacing,
          "log axis");
    if (s->naxes == 3 && s->axes[0].n == 4) {
        CHECK(s->axes[0].values[0] == 100.0, "log from exact");
        CHECK_REL(s->axes[0].values[1], 100.0 * pow(10.0, 1.0 / 3.0), TOL);
        CHECK_REL(s->axes[0].values[2], 100.0 * pow(10.0, 2.0 / 3.0), TOL);
        CHECK(s->axes[0].values[3] == 1000.0, "log to exact");
        /* num: 1 is just `from`, whether or not to equals it. */
        CHECK(s->axes[1].n == 1 && s->axes[1].values[0] == 3.0, "num 1");
        CHECK(s->axes[2].n == 1, "num 1 with to > from");
        CHECK_REL(s->axes[2].values[0], 0.050, TOL);
    }
    CHECK(fpeg_spec_case_count(s) == 4, "cases %zu", fpeg_spec_case_count(s));
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        CHECK(!s->fixed[i], "null parameters: fixes nothing (%d)", i);
    fpeg_spec_destroy(s);
}

/* Each of n samples in its own stratum of [lo, hi), for every column. */
static void check_lhs(const fpeg_spec *s)
{
    size_t n = s->ncases;
    int *seen = calloc(n, sizeof *seen);
    for (int j = 0; j < s->nvary; j++) {
        double lo = s->range_lo[j], hi = s->range_hi[j];
        int bad = 0;
        memset(seen, 0, n * sizeof *seen);
        for (size_t i = 0; i < n; i++) {
            double x = s->vary_values[i * (size_t)s->nvary + (size_t)j];
            double k = floor((x - lo) / (hi - lo) * (double)n);
            if (!(x >= lo && x < hi) || k < 0 || k >= (double)n)
                bad++;
            else
                seen[(size_t)k]++;
        }
        CHECK(bad == 0, "column %d: %d samples outside the range", j, bad);
        for (size_t k = 0; k < n; k++)
            if (seen[k] != 1) {
                CHECK(seen[k] == 1, "column %d stratum %zu holds %d samples", j,
                      k, seen[k]);
                break;
            }
    }
    free(seen);
}

static void test_lhs(void)
{
    fpeg_spec *s = load("lhs.yaml", FPEG_SPEC_EXPECT_SWEEP), *t;
    fpeg_params c;
    if (!s)
        return;
    CHECK(s->kind == FPEG_SPEC_DESIGN && strcmp(s->design_kind, "lhs") == 0,
          "lhs design");
    CHECK(s->ncases == 97 && fpeg_spec_case_count(s) == 97, "samples");
    CHECK(s->seed == 7, "seed");
    CHECK(s->nvary == 4 && s->vary_param[0] == FPEG_PARAM_BORE &&
              s->vary_param[1] == FPEG_PARAM_STROKE &&
              s->vary_param[2] == FPEG_PARAM_MASS &&
              s->vary_param[3] == FPEG_PARAM_LOAD,
          "varied parameters in the order written");
    CHECK_REL(s->range_lo[0], 0.045, TOL);
    CHECK_REL(s->range_hi[0], 0.060, TOL);
    CHECK_REL(s->range_lo[3], 200, TOL);
    CHECK_REL(s->range_hi[3], 800, TOL);
    check_lhs(s);
    fpeg_spec_case_params(s, 13, &c);
    CHECK(c.bore == s->vary_values[13 * 4 + 0] &&
              c.load == s->vary_values[13 * 4 + 3] && c.eta_comb == 0.5,
          "case params from the row");
    /* Same spec, same design, bit for bit. */
    t = load("lhs.yaml", FPEG_SPEC_EXPECT_SWEEP);
    if (t) {
        CHECK(memcmp(s->vary_values, t->vary_values,
                     s->ncases * 4 * sizeof(double)) == 0,
              "lhs is deterministic");
        fpeg_spec_destroy(t);
    }
    fpeg_spec_destroy(s);

    /* A large LHS, parsed from text, and n = 1. */
    {
        const char *txt =
            "model: otto\n"
            "design: {kind: lhs, samples: 5000, seed: 3,\n"
            "  ranges: {p_intake: {from: 1 bar, to: 2 bar},\n"
            "           T_intake: {from: 0 degC, to: 50 degC}}}\n";
        char err[512];
        s = fpeg_spec_parse(txt, strlen(txt), "big.yaml",
                            FPEG_SPEC_EXPECT_SWEEP, err, sizeof err);
        CHECK(s != NULL, "%s", err);
        if (s) {
            check_lhs(s);
            fpeg_spec_destroy(s);
        }
        txt = "model: otto\n"
              "design: {kind: lhs, samples: 1, ranges: {mass: {from: 3, to: "
              "4}}}\n";
        s = fpeg_spec_parse(txt, strlen(txt), "one.yaml",
                            FPEG_SPEC_EXPECT_SWEEP, err, sizeof err);
        CHECK(s != NULL, "%s", err);
        if (s) {
            CHECK(s->seed == 1, "default seed 1");
            CHECK(s->ncases == 1 && s->vary_values[0] >= 3 &&
                      s->vary_values[0] < 4,
                  "one sample");
            fpeg_spec_destroy(s);
        }
    }
}

static void test_sobol(void)
{
    /* GSL's Sobol sequence skips the origin; its first five points in three
     * dimensions are dyadic fractions (Bratley & Fox, Algorithm 659). */
    static const double u[5][3] = {{0.5, 0.5, 0.5},
                                   {0.75, 0.25, 0.75},
                                   {0.25, 0.75, 0.25},
                                   {0.375, 0.375, 0.625},
                                   {0.875, 0.875, 0.125}};
    fpeg_spec *s = load("sobol.yaml", FPEG_SPEC_EXPECT_SWEEP);
    if (!s)
        return;
    CHECK(strcmp(s->design_kind, "sobol") == 0 && s->ncases == 8 &&
              s->nvary == 3,
          "sobol design");
    CHECK(s->model == FPEG_MODEL_IDEAL, "model");
    for (int i = 0; i < 5 && s->nvary == 3; i++)
        for (int j = 0; j < 3; j++)
            CHECK_REL(s->vary_values[i * 3 + j],
                      s->range_lo[j] +
                          (s->range_hi[j] - s->range_lo[j]) * u[i][j],
                      TOL);
    CHECK_REL(s->vary_values[0], 0.034, TOL);
    CHECK_REL(s->vary_values[1], 1.5e5, TOL);
    CHECK_REL(s->vary_values[2], 4.0, TOL);
    fpeg_spec_destroy(s);
}

static void test_random(void)
{
    char path[4200], err[512];
    size_t len;
    char *text = slurp(data_path("random.yaml", path, sizeof path), &len), *pos;
    fpeg_spec *s, *t, *u;
    fpeg_design_rng r;
    uint64_t x = 0;
    double mean = 0, u0, u1;
    CHECK(text != NULL, "random.yaml");
    if (!text)
        return;
    s = fpeg_spec_parse(text, len, path, FPEG_SPEC_EXPECT_SWEEP, err,
                        sizeof err);
    t = fpeg_spec_parse(text, len, path, FPEG_SPEC_EXPECT_SWEEP, err,
                        sizeof err);
    pos = strstr(text, "12345");
    if (pos)
        pos[4] = '6'; /* seed 12346 */
    u = fpeg_spec_parse(text, len, path, FPEG_SPEC_EXPECT_SWEEP, err,
                        sizeof err);
    CHECK(s && t && u && pos, "random specs: %s", err);
    if (s && t && u) {
        size_t n = s->ncases * 2;
        CHECK(s->ncases == 1000 && s->seed == 12345 && u->seed == 12346,
              "seeds");
        CHECK(memcmp(s->vary_values, t->vary_values, n * sizeof(double)) == 0,
              "same seed, same samples");
        CHECK(memcmp(s->vary_values, u->vary_values, n * sizeof(double)) != 0,
              "another seed, other samples");
        CHECK(strcmp(s->sha256, u->sha256) != 0, "digest follows the text");
        /* First row against an independent implementation of splitmix64 +
         * xoshiro256** (Python, from the authors' reference C): the first two
         * outputs for seed 12345. */
        u0 = (double)(UINT64_C(0xbe6a36374160d49b) >> 11) * 0x1.0p-53;
        u1 = (double)(UINT64_C(0x214aaa0637a688c6) >> 11) * 0x1.0p-53;
        CHECK(s->vary_values[0] == 100.0 + 200.0 * u0, "first load %.17g",
              s->vary_values[0]);
        CHECK(s->vary_values[1] ==
                  s->range_lo[1] + (s->range_hi[1] - s->range_lo[1]) * u1,
              "first stroke %.17g", s->vary_values[1]);
        /* Uniform on [100, 300]: mean 200, sd 57.7; 1000 samples put the
         * mean within 6 (3.3 standard errors). */
        for (size_t i = 0; i < s->ncases; i++) {
            double v = s->vary_values[2 * i];
            CHECK(v >= 100 && v < 300, "sample %zu = %g", i, v);
            mean += v;
        }
        mean /= (double)s->ncases;
        CHECK(fabs(mean - 200.0) < 6.0, "mean load %g", mean);
    }
    fpeg_spec_destroy(s);
    fpeg_spec_destroy(t);
    fpeg_spec_destroy(u);
    free(text);

    /* The generator itself: splitmix64's first output from 0 is the published
     * 0xe220a8397b1dcdaf; xoshiro256** seeded with 1 (Python reference). */
    CHECK(fpeg_design_splitmix64(&x) == UINT64_C(0xe220a8397b1dcdaf),
          "splitmix64(0)");
    fpeg_design_rng_seed(&r, 1);
    CHECK(fpeg_design_rng_next(&r) == UINT64_C(0xb3f2af6d0fc710c5),
          "xoshiro 1");
    CHECK(fpeg_design_rng_next(&r) == UINT64_C(0x853b559647364cea),
          "xoshiro 2");
    CHECK(fpeg_design_rng_next(&r) == UINT64_C(0x92f89756082a4514),
          "xoshiro 3");
    {
        int counts[7] = {0};
        for (int i = 0; i < 70000; i++)
            counts[fpeg_design_rng_below(&r, 7)]++;
        for (int k = 0; k < 7; k++) /* 10000 expected, sd 92.6 */
            CHECK(abs(counts[k] - 10000) < 450, "below(7): %d -> %d", k,
                  counts[k]);
    }
}

static void test_cases(void)
{
    fpeg_spec *s = load("cases.yaml", FPEG_SPEC_EXPECT_SWEEP);
    static const double want[3][3] = {
        {0.030, 200, 298.15}, {0.0325, 395, 273.15}, {0.035, 600.5, 263.15}};
    char path[4200], hex[65];
    size_t len;
    char *csv;
    fpeg_params c;
    if (!s)
        return;
    CHECK(s->kind == FPEG_SPEC_CASES && s->model == FPEG_MODEL_REALGAS, "kind");
    CHECK(s->base.gamma_model == FPEG_GAMMA_MODEL_CONSTANT,
          "gamma_model: constant");
    CHECK(s->nvary == 3 && s->vary_param[0] == FPEG_PARAM_STROKE &&
              s->vary_param[1] == FPEG_PARAM_LOAD &&
              s->vary_param[2] == FPEG_PARAM_T_INTAKE,
          "columns");
    CHECK(fpeg_spec_case_count(s) == 3, "rows %zu", fpeg_spec_case_count(s));
    for (int i = 0; i < 3 && s->ncases == 3 && s->nvary == 3; i++)
        for (int j = 0; j < 3; j++)
            CHECK_REL(s->vary_values[i * 3 + j], want[i][j], TOL);
    fpeg_spec_case_params(s, 2, &c);
    CHECK_REL(c.stroke, 0.035, TOL);
    CHECK_REL(c.T_intake, 263.15, TOL);
    CHECK_REL(c.eta_comb, 0.5, TOL);
    CHECK(strcmp(s->cases_path, data_path("cases.csv", path, sizeof path)) == 0,
          "cases path %s", s->cases_path);
    csv = slurp(path, &len);
    if (csv) {
        fpeg_sha256_hex(csv, len, hex);
        CHECK(strcmp(hex, s->cases_sha256) == 0, "cases digest");
        free(csv);
    }
    fpeg_spec_destroy(s);

    /* The CSV reader alone: a byte-order mark, CRLF line ends, quotes. */
    {
        const char *txt = "\xEF\xBB\xBF\"mass [g]\",bore\r\n5000,0.05\r\n"
                          "  # comment\r\n\r\n4500 , 5e-2\r\n";
        unsigned char taken[FPEG_PARAM_COUNT] = {0};
        int ncols, param[FPEG_PARAM_COUNT];
        size_t nrows;
        double *v;
        char err[512];
        int rc =
            fpeg_spec_csv_parse(txt, strlen(txt), "x.csv", taken, 10, &ncols,
                                param, &nrows, &v, err, sizeof err, NULL);
        CHECK(rc == 0, "%s", err);
        if (rc == 0) {
            CHECK(ncols == 2 && nrows == 2 && param[0] == FPEG_PARAM_MASS &&
                      param[1] == FPEG_PARAM_BORE,
                  "shape");
            CHECK_REL(v[0], 5.0, TOL);
            CHECK_REL(v[2], 4.5, TOL);
            CHECK_REL(v[3], 0.05, TOL);
            free(v);
        }
        rc = fpeg_spec_csv_parse(txt, strlen(txt), "x.csv", taken, 1, &ncols,
                                 param, &nrows, &v, err, sizeof err, NULL);
        CHECK(rc == -1 && strncmp(err, "x.csv:5:1: more than 1 cases", 28) == 0,
              "row limit: %s", err);
        rc = fpeg_spec_csv_parse("", 0, "e.csv", taken, 10, &ncols, param,
                                 &nrows, &v, err, sizeof err, NULL);
        CHECK(rc == -1 && strncmp(err, "e.csv:1:1: no header", 20) == 0,
              "empty file: %s", err);
    }
}

static void test_optimize(void)
{
    fpeg_spec *s = load("optimize.yaml", FPEG_SPEC_EXPECT_OPTIMIZE);
    const fpeg_spec_opt *o;
    char err[512];
    const char *txt;
    if (!s)
        return;
    o = &s->opt;
    CHECK(s->kind == FPEG_SPEC_OPTIMIZE && fpeg_spec_case_count(s) == 0,
          "optimize kind");
    CHECK(o->objective == FPEG_OUT_power && o->sense == 1, "maximize power");
    CHECK(o->nvars == 2 && o->var_param[0] == FPEG_PARAM_LOAD &&
              o->var_param[1] == FPEG_PARAM_STROKE,
          "variables");
    CHECK_REL(o->lo[0], 100, TOL);
    CHECK_REL(o->hi[0], 1500, TOL);
    CHECK(isnan(o->start[0]), "no start");
    CHECK_REL(o->lo[1], 0.025, TOL);
    CHECK_REL(o->hi[1], 0.045, TOL);
    CHECK_REL(o->start[1], 0.035, TOL);
    CHECK(o->ncons == 3 && o->con_output[0] == FPEG_OUT_gap &&
              o->con_output[1] == FPEG_OUT_p_max &&
              o->con_output[2] == FPEG_OUT_f,
          "constraints");
    CHECK_REL(o->con_min[0], 0.001, TOL);
    CHECK(isnan(o->con_max[0]) && isnan(o->con_min[1]), "absent bounds NAN");
    CHECK_REL(o->con_max[1], 8e6, TOL);
    CHECK_REL(o->con_min[2], 20, TOL);
    CHECK_REL(o->con_max[2], 40, TOL);
    CHECK(strcmp(o->algorithm, "LN_COBYLA") == 0, "algorithm %s", o->algorithm);
    CHECK(o->starts == 8 && o->max_evals == 4000 && o->seed == 99, "counts");
    CHECK_REL(o->max_time, 90, TOL);
    CHECK_REL(o->xtol_rel, 1e-5, TOL);
    CHECK_REL(o->ftol_rel, 1e-7, TOL);
    CHECK(s->fixed[FPEG_PARAM_ETA_COMB] && s->base.eta_comb == 0.5, "fixed");
    CHECK(s->output && strcmp(s->output, "opt.h5") == 0, "output");
    fpeg_spec_destroy(s);

    /* minimize, and the defaults. */
    txt = "model: realgas\n"
          "optimize:\n"
          "  minimize: T_max\n"
          "  variables: {p_intake: {from: 1 bar, to: 2 bar}}\n";
    s = fpeg_spec_parse(txt, strlen(txt), "min.yaml",
                        FPEG_SPEC_EXPECT_SWEEP | FPEG_SPEC_EXPECT_OPTIMIZE, err,
                        sizeof err);
    CHECK(s != NULL, "%s", err);
    if (s) {
        o = &s->opt;
        CHECK(o->sense == -1 && o->objective == FPEG_OUT_T_max, "minimize");
        CHECK(o->ncons == 0 && strcmp(o->algorithm, "auto") == 0 &&
                  o->starts == 1 && o->max_evals == 1000 && o->max_time == 0 &&
                  o->xtol_rel == 1e-6 && o->ftol_rel == 0 && o->seed == 1,
              "optimizer defaults");
        fpeg_spec_destroy(s);
    }
    /* Either kind when the caller takes both. */
    s = load("grid.yaml", FPEG_SPEC_EXPECT_SWEEP | FPEG_SPEC_EXPECT_OPTIMIZE);
    CHECK(s && s->kind == FPEG_SPEC_GRID, "sweep accepted by both");
    fpeg_spec_destroy(s);
}

/* The bad fixtures, each with its expected message. */
static void test_bad_fixture(const char *name)
{
    char path[4200], want[4400], err[1024];
    size_t len;
    char *text = slurp(data_path(name, path, sizeof path), &len);
    char *line, *file, *rest, *loc_end;
    int expect = FPEG_SPEC_EXPECT_SWEEP;
    fpeg_spec *s;
    CHECK(text != NULL, "missing fixture %s", name);
    if (!text)
        return;
    if (strstr(text, "# mode: optimize\n"))
        expect = FPEG_SPEC_EXPECT_OPTIMIZE;
    line = strstr(text, "# expect: ");
    CHECK(line != NULL, "%s has no '# expect:' line", name);
    if (!line) {
        free(text);
        return;
    }
    file = line + 10;
    *strchr(file, '\n') = '\0';
    /* FILE:LINE:COL: then the text */
    loc_end = strchr(file, ':');
    loc_end = loc_end ? strchr(loc_end + 1, ':') : NULL;
    loc_end = loc_end ? strchr(loc_end + 1, ':') : NULL;
    CHECK(loc_end && loc_end[1] == ' ', "%s: malformed expect line", name);
    if (!loc_end) {
        free(text);
        return;
    }
    rest = loc_end + 2;
    loc_end[1] = '\0';
    snprintf(want, sizeof want, "%s/%s ", data_dir, file);

    s = fpeg_spec_load(path, expect, err, sizeof err);
    CHECK(s == NULL, "%s: loaded, but should fail with '%s'", name, rest);
    if (!s) {
        CHECK(strncmp(err, want, strlen(want)) == 0,
              "%s:\n  got  '%s'\n  want '%s...'", name, err, want);
        CHECK(strstr(err, rest) == err + strlen(want),
              "%s:\n  got  '%s'\n  want '...%s'", name, err, rest);
    }
    fpeg_spec_destroy(s);
    free(text);
}

static void test_bad(void)
{
    static const char *const fixtures[] = {
        "bad_deep.yaml",
        "bad_syntax.yaml",
        "bad_syntax_flow.yaml",
        "bad_top_key.yaml",
        "bad_param_name.yaml",
        "bad_axis_key.yaml",
        "bad_unit.yaml",
        "bad_unit_unknown.yaml",
        "bad_not_a_number.yaml",
        "bad_type_mapping.yaml",
        "bad_type_axis.yaml",
        "bad_num_fraction.yaml",
        "bad_num_zero.yaml",
        "bad_inverted.yaml",
        "bad_empty_range.yaml",
        "bad_log.yaml",
        "bad_spacing.yaml",
        "bad_values_empty.yaml",
        "bad_values_dup.yaml",
        "bad_values_mixed.yaml",
        "bad_fixed_and_axis.yaml",
        "bad_dup_key.yaml",
        "bad_dup_axis.yaml",
        "bad_dup_top.yaml",
        "bad_missing_model.yaml",
        "bad_missing_num.yaml",
        "bad_model.yaml",
        "bad_two_sections.yaml",
        "bad_no_section.yaml",
        "bad_empty.yaml",
        "bad_two_docs.yaml",
        "bad_root_list.yaml",
        "bad_integrator_key.yaml",
        "bad_integrator_value.yaml",
        "bad_bool.yaml",
        "bad_gamma_model.yaml",
        "bad_t_max_unit.yaml",
        "bad_design_kind.yaml",
        "bad_design_samples.yaml",
        "bad_design_range.yaml",
        "bad_design_range_key.yaml",
        "bad_design_missing.yaml",
        "bad_design_fixed.yaml",
        "bad_cases_missing.yaml",
        "bad_cases_column.yaml",
        "bad_cases_number.yaml",
        "bad_cases_ragged.yaml",
        "bad_cases_short.yaml",
        "bad_cases_unit.yaml",
        "bad_cases_fixed.yaml",
        "bad_cases_dup.yaml",
        "bad_cases_norows.yaml",
        "bad_opt_output.yaml",
        "bad_opt_both.yaml",
        "bad_opt_none.yaml",
        "bad_opt_undefined.yaml",
        "bad_opt_start.yaml",
        "bad_opt_constraint_unit.yaml",
        "bad_opt_constraint_name.yaml",
        "bad_opt_constraint_inverted.yaml",
        "bad_opt_constraint_empty.yaml",
        "bad_opt_fixed.yaml",
        "bad_opt_key.yaml",
        "bad_opt_starts.yaml",
        "bad_opt_no_vars.yaml",
        "bad_opt_in_sweep.yaml",
        "bad_sweep_in_opt.yaml",
        "bad_opt_with_axes.yaml",
    };
    for (size_t i = 0; i < sizeof fixtures / sizeof fixtures[0]; i++)
        test_bad_fixture(fixtures[i]);
}

/* Errors that need no file: invalid UTF-8, the grid limit, a missing file,
 * no path, a small or absent err buffer. */
static void test_bad_inline(void)
{
    char err[512], small[24];
    const char *txt;
    fpeg_spec *s;

    txt = "model: otto\naxes:\n  load: {values: [2\xff]}\n";
    s = fpeg_spec_parse(txt, strlen(txt), "utf.yaml", FPEG_SPEC_EXPECT_SWEEP,
                        err, sizeof err);
    CHECK(s == NULL && strncmp(err, "utf.yaml:3:20: unreadable text", 30) == 0,
          "invalid UTF-8: %s", err);

    txt = "model: otto\naxes:\n"
          "  load: {from: 1, to: 2, num: 100000}\n"
          "  mass: {from: 1, to: 2, num: 100000}\n";
    s = fpeg_spec_parse(txt, strlen(txt), NULL, FPEG_SPEC_EXPECT_SWEEP, err,
                        sizeof err);
    CHECK(s == NULL && strncmp(err,
                               "<spec>:4:31: axis 'mass': the grid would have "
                               "10000000000 cases",
                               63) == 0,
          "grid limit: %s", err);

    s = fpeg_spec_load("/nonexistent/x.yaml", FPEG_SPEC_EXPECT_SWEEP, err,
                       sizeof err);
    CHECK(s == NULL &&
              strncmp(err, "/nonexistent/x.yaml: cannot read", 32) == 0,
          "missing file: %s", err);

    txt = "model: otto\naxes: {stroke: {from: 3 bar, to: 4, num: 2}}\n";
    s = fpeg_spec_parse(txt, strlen(txt), "s.yaml", FPEG_SPEC_EXPECT_SWEEP,
                        small, sizeof small);
    CHECK(s == NULL && strlen(small) == sizeof small - 1 &&
              strncmp(small, "s.yaml:2:23: stroke: ", 21) == 0,
          "truncated message: %s", small);
    s = fpeg_spec_parse(txt, strlen(txt), "s.yaml", FPEG_SPEC_EXPECT_SWEEP,
                        NULL, 0);
    CHECK(s == NULL, "no err buffer");
    /* from > to is inverted even with num: 1. */
    txt = "model: otto\naxes: {stroke: {from: 36 mm, to: 30 mm, num: 1}}\n";
    s = fpeg_spec_parse(txt, strlen(txt), "i.yaml", FPEG_SPEC_EXPECT_SWEEP, err,
                        sizeof err);
    CHECK(s == NULL && strstr(err, "i.yaml:2:34: axis 'stroke': inverted"),
          "inverted with num 1: %s", err);
    fpeg_spec_destroy(NULL);
}

/* Parses text (NULL-terminated) as a sweep spec that must fail; returns 1 if
 * the message begins with want. */
static int fails_with(const char *txt, const char *want, char *err,
                      size_t errlen)
{
    fpeg_spec *s = fpeg_spec_parse(txt, strlen(txt), "k.yaml", 0, err, errlen);
    fpeg_spec_destroy(s);
    return s == NULL && strncmp(err, want, strlen(want)) == 0;
}

/* Issue 14 item 4: names are checked before repeats, and the repeat scan
 * sorts (the message, not the time, is asserted). */
static void test_many_keys(void)
{
    enum { NKEYS = 100000 };
    char err[512];
    size_t cap = 64 + (size_t)NKEYS * 40, n;
    char *txt = malloc(cap);
    if (!txt)
        return;
    n = (size_t)snprintf(txt, cap, "model: otto\nparameters:\n");
    for (int i = 0; i < NKEYS; i++)
        n += (size_t)snprintf(txt + n, cap - n, "  k%d: 1\n", i);
    snprintf(txt + n, cap - n, "axes:\n  load: {values: [300]}\n");
    CHECK(
        fails_with(txt, "k.yaml:3:3: unknown parameter 'k0'", err, sizeof err),
        "100000 unknown keys: %s", err);
    /* 100000 keys, each of the parameter names repeated: the first repeat
     * in document order is named against its first occurrence. */
    n = (size_t)snprintf(txt, cap, "model: otto\naxes:\n");
    for (int i = 0; i < NKEYS; i++)
        n += (size_t)snprintf(txt + n, cap - n, "  %s: {values: [%d]}\n",
                              i % 2 ? "load" : "mass", i + 1);
    CHECK(fails_with(txt,
                     "k.yaml:5:3: duplicate key 'mass' in axes (first at "
                     "line 3)",
                     err, sizeof err),
          "100000 repeated keys: %s", err);
    free(txt);

    /* A wrong name after a repeat is reported first; repeats in order. */
    CHECK(fails_with("model: otto\nparameters: {mass: 1, mass: 2, strok: 3}\n"
                     "axes: {load: {values: [1]}}\n",
                     "k.yaml:2:32: unknown parameter 'strok'", err, sizeof err),
          "unknown before duplicate: %s", err);
    CHECK(fails_with("model: otto\nintegrator: {rtol: 1e-9, rtol: 1e-8, "
                     "bogus: 1}\naxes: {load: {values: [1]}}\n",
                     "k.yaml:2:38: unknown key 'bogus' in integrator", err,
                     sizeof err),
          "unknown key before duplicate: %s", err);
    CHECK(fails_with("model: otto\nparameters: {load: 1, mass: 2, mass: 3, "
                     "load: 4}\naxes: {stroke: {values: [1]}}\n",
                     "k.yaml:2:32: duplicate key 'mass' in parameters (first "
                     "at line 2)",
                     err, sizeof err),
          "earliest repeat: %s", err);
    CHECK(fails_with("model: otto\noptimize:\n  maximize: power\n"
                     "  variables: {stroke: {from: 1, to: 2}}\n"
                     "  constraints: {gap: {min: 1}, gap: {max: 2}, "
                     "powr: {min: 1}}\n",
                     "k.yaml:5:47: unknown output 'powr'", err, sizeof err),
          "unknown output before duplicate: %s", err);
}

/* The spec keeps the position of every node (fpeg_spec_where). */
static void test_positions(void)
{
    static const char txt[] =
        "model: otto  # a comment with axes: in it\n" /* line 1 */
        "title: 'positions'\n"
        "parameters: {mass: 5 kg}\n"
        "axes:\n"
        "  load:   {values: [200, 300, 400]}\n" /* line 5 */
        "  stroke:\n"
        "    from: 30 mm\n"
        "    to: 36 mm\n"
        "    num: &n 9\n"
        "integrator: {steps_per_cycle: *n}\n"; /* line 10 */
    char err[512];
    fpeg_spec_pos pos, key;
    fpeg_spec *s =
        fpeg_spec_parse(txt, sizeof txt - 1, "p.yaml", 0, err, sizeof err);
    CHECK(s != NULL, "%s", err);
    if (!s)
        return;
    CHECK(fpeg_spec_where(s, "", &pos, &key) && pos.line == 1 && pos.col == 1 &&
              key.line == 0,
          "root at %zu:%zu", pos.line, pos.col);
    CHECK(fpeg_spec_where(s, "model", &pos, &key) && pos.line == 1 &&
              pos.col == 8 && key.line == 1 && key.col == 1,
          "model at %zu:%zu key %zu:%zu", pos.line, pos.col, key.line, key.col);
    CHECK(fpeg_spec_where(s, "parameters/mass", &pos, &key) && pos.line == 3 &&
              pos.col == 20 && key.col == 14,
          "parameters/mass at %zu:%zu key %zu:%zu", pos.line, pos.col, key.line,
          key.col);
    CHECK(fpeg_spec_where(s, "axes/load/values/2", &pos, &key) &&
              pos.line == 5 && pos.col == 31 && key.line == 0,
          "values[2] at %zu:%zu", pos.line, pos.col);
    CHECK(fpeg_spec_where(s, "axes/stroke/num", &pos, NULL) && pos.line == 9 &&
              pos.col == 10,
          "num at %zu:%zu", pos.line, pos.col);
    CHECK(fpeg_spec_where(s, "axes/stroke", &pos, &key) && pos.line == 7 &&
              pos.col == 5 && key.line == 6 && key.col == 3,
          "a block mapping at %zu:%zu key %zu:%zu", pos.line, pos.col, key.line,
          key.col);
    /* An aliased node is kept once, where it is first written. */
    CHECK(!fpeg_spec_where(s, "integrator/steps_per_cycle", &pos, &key) &&
              pos.line == 0 && key.line == 0,
          "alias: %zu:%zu", pos.line, pos.col);
    CHECK(!fpeg_spec_where(s, "axes/load/values/3", &pos, NULL), "values[3]");
    CHECK(!fpeg_spec_where(s, "axes/lo", &pos, NULL), "a prefix of a key");
    CHECK(!fpeg_spec_where(s, "axes/load/values/x", &pos, NULL),
          "not an index");
    CHECK(!fpeg_spec_where(NULL, "", &pos, NULL), "no spec");
    /* Accessors. */
    CHECK(fpeg_spec_model(s) == FPEG_MODEL_OTTO &&
              strcmp(fpeg_spec_path(s), "p.yaml") == 0 &&
              strcmp(fpeg_spec_title(s), "positions") == 0 &&
              fpeg_spec_output(s) == NULL &&
              fpeg_spec_get_kind(s) == FPEG_SPEC_GRID &&
              fpeg_spec_integrator(s)->steps_per_cycle == 9 &&
              strcmp(fpeg_spec_text(s), txt) == 0 &&
              strlen(fpeg_spec_sha256(s)) == 64,
          "accessors");
    fpeg_spec_destroy(s);
}

/* The sweeps shipped in sweeps/ load and have the case counts their
 * comments promise. */
static void test_shipped(const char *src)
{
    static const struct {
        const char *file;
        fpeg_spec_kind kind;
        size_t cases;
    } shipped[] = {
        {"sweeps/fig3.yaml", FPEG_SPEC_GRID, 41 * 31},
        {"sweeps/design4d.yaml", FPEG_SPEC_GRID, 21 * 21 * 7 * 7},
        {"sweeps/lhs.yaml", FPEG_SPEC_DESIGN, 2000},
    };
    for (size_t i = 0; i < sizeof shipped / sizeof shipped[0]; i++) {
        char path[4200], err[1024];
        fpeg_spec *s;
        snprintf(path, sizeof path, "%s/%s", src, shipped[i].file);
        s = fpeg_spec_load(path, FPEG_SPEC_EXPECT_SWEEP, err, sizeof err);
        CHECK(s != NULL, "%s", err);
        if (!s)
            continue;
        CHECK(s->kind == shipped[i].kind, "%s kind", shipped[i].file);
        CHECK(fpeg_spec_case_count(s) == shipped[i].cases, "%s: %zu cases",
              shipped[i].file, fpeg_spec_case_count(s));
        CHECK(s->model == FPEG_MODEL_OTTO, "%s: otto", shipped[i].file);
        CHECK(s->kind == FPEG_SPEC_DESIGN || s->base.eta_comb == 0.5,
              "%s: eta_comb 0.5", shipped[i].file);
        CHECK(s->output != NULL, "%s names its output", shipped[i].file);
        if (s->kind == FPEG_SPEC_DESIGN)
            check_lhs(s);
        if (i == 0 && s->naxes == 2) { /* Fig. 3's axes */
            CHECK(s->axes[0].param == FPEG_PARAM_P_INTAKE &&
                      s->axes[1].param == FPEG_PARAM_STROKE,
                  "fig3 axes");
            CHECK_REL(s->axes[0].values[0], 1.2e5, TOL);
            CHECK_REL(s->axes[0].values[40], 2.0e5, TOL);
            CHECK_REL(s->axes[0].values[20], 1.6e5, 1e-14);
            CHECK_REL(s->axes[1].values[0], 0.030, TOL);
            CHECK_REL(s->axes[1].values[30], 0.036, TOL);
        }
        fpeg_spec_destroy(s);
    }
}

int main(void)
{
    const char *src = getenv("FPEG_SOURCE_DIR");
    if (!src) {
        fprintf(stderr,
                "test_spec: FPEG_SOURCE_DIR is not set (run via ctest)\n");
        return 1;
    }
    snprintf(data_dir, sizeof data_dir, "%s/tests/data/spec", src);
    test_grid();
    test_log();
    test_lhs();
    test_sobol();
    test_random();
    test_cases();
    test_optimize();
    test_bad();
    test_bad_inline();
    test_many_keys();
    test_positions();
    test_shipped(src);
    return fpeg_test_finish("test_spec");
}
