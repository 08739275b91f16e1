/* The optimizer (include/fpeg/optimize.h):
 *  - the linear model's closed form: maximising power over load alone under
 *    amplitude <= X_max gives load* = F0 / (w_n X_max) and power* =
 *    F0 w_n X_max / 2 (power = c w^2 X^2 / 2 with X = F0 / (c w) at w = w_n,
 *    decreasing in c, so the amplitude bound is active), to 1e-4;
 *  - a two-variable otto problem with an active constraint: at least as good
 *    as the best feasible cell of a 41 x 41 sweep of the same box (run
 *    through fpeg_run_batch) and meeting every constraint;
 *  - the same answer, bit for bit, on 1 and 2 threads, and through a
 *    searches runner (fpeg_opt_options.searches) that runs them one by one,
 *    each case on its own (the default evaluates the searches' cases
 *    together, a batch a round: src/opt_pool.c);
 *  - every evaluation logged, feasibility consistent, budget respected, the
 *    best the best feasible row, for each kind of algorithm;
 *  - an infeasible problem explained, interrupts and max_time honoured;
 *  - spec errors the parser leaves to the optimizer, with FILE:LINE:COLUMN. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fpeg/optimize.h"
#include "fpeg/spec.h"
#include "opt_impl.h"
#include "testutil.h"

static fpeg_spec *parse(const char *text, const char *name)
{
    char err[1024];
    fpeg_spec *s = fpeg_spec_parse(text, strlen(text), name,
                                   FPEG_SPEC_EXPECT_OPTIMIZE, err, sizeof err);
    CHECK(s != NULL, "%s: %s", name, err);
    return s;
}

/* fpeg_optimize of s on `threads` threads, its local searches through
 * runner (fpeg_opt_options.searches; NULL: the default) with user. */
static fpeg_opt_result *
run_through(const fpeg_spec *s, int threads,
            int (*runner)(void *, fpeg_opt_search *const *, int, int),
            void *user)
{
    fpeg_opt_options o;
    fpeg_opt_result *r = NULL;
    char err[1024];
    int rc;
    fpeg_opt_options_default(&o);
    o.threads = threads;
    o.searches = runner;
    o.searches_user = user;
    rc = fpeg_optimize(s, &o, &r, err, sizeof err);
    CHECK(rc == FPEG_OK && r != NULL, "fpeg_optimize: %d %s", rc, err);
    return r;
}

static fpeg_opt_result *run(const fpeg_spec *s, int threads)
{
    return run_through(s, threads, NULL, NULL);
}

/* Checks what must hold of any result: budget, log consistency, best. */
static void check_log(const fpeg_spec *s, const fpeg_opt_result *r,
                      const char *what)
{
    const fpeg_spec_opt *o = &s->opt;
    const fpeg_opt_evals *e = &r->evals;
    size_t i, best = 0, nfeas = 0, bad_feas = 0, bad_index = 0;
    double bestval = -INFINITY;
    int found = 0, j;
    long per_start[64] = {0};
    CHECK(e->n <= (size_t)o->max_evals, "%s: %zu evaluations > max_evals %ld",
          what, e->n, o->max_evals);
    for (i = 0; i < e->n; i++) {
        const double *x = e->x + i * (size_t)e->nvars;
        const double *c = e->cons + i * (size_t)e->ncons;
        int feas = e->status[i] == FPEG_STATUS_OK && isfinite(e->objective[i]);
        for (j = 0; j < o->nvars; j++)
            if (!(x[j] >= o->lo[j] && x[j] <= o->hi[j]))
                feas = -1000; /* outside the box: flagged below */
        CHECK(feas > -1, "%s: eval %zu outside the box", what, i);
        for (j = 0; j < o->ncons && feas > 0; j++) {
            if (!isnan(o->con_min[j]) && !(c[j] >= o->con_min[j]))
                feas = 0;
            if (!isnan(o->con_max[j]) && !(c[j] <= o->con_max[j]))
                feas = 0;
        }
        if ((feas > 0) != (e->feasible[i] != 0))
            bad_feas++;
        if (e->feasible[i]) {
            double v = o->sense * e->objective[i];
            nfeas++;
            if (!found || v > bestval) {
                found = 1;
                bestval = v;
                best = i;
            }
        }
        /* eval_index counts 0, 1, ... within each start */
        if (e->start[i] >= -1 && e->start[i] < 63) {
            if (e->index[i] != per_start[e->start[i] + 1])
                bad_index++;
            per_start[e->start[i] + 1]++;
        }
    }
    CHECK(bad_feas == 0, "%s: %zu rows with a wrong feasible flag", what,
          bad_feas);
    CHECK(bad_index == 0, "%s: %zu rows with a wrong eval_index", what,
          bad_index);
    CHECK(r->found == found, "%s: found %d, the log says %d", what, r->found,
          found);
    if (found && r->found) {
        CHECK(r->best_eval == best, "%s: best row %zu, the log's best %zu",
              what, r->best_eval, best);
        CHECK(r->best.status == FPEG_STATUS_OK, "%s: best status %s", what,
              fpeg_status_str(r->best.status));
        CHECK(r->best.v[o->objective] == e->objective[best],
              "%s: re-simulated best %.17g differs from the logged %.17g", what,
              r->best.v[o->objective], e->objective[best]);
        CHECK(r->refine_steps == 4 * s->integ.steps_per_cycle,
              "%s: refined at %d steps", what, r->refine_steps);
        CHECK(r->refined.status == FPEG_STATUS_OK, "%s: refined status %s",
              what, fpeg_status_str(r->refined.status));
    }
    (void)nfeas;
}

/* ------------------------------------------------------------------ linear */

static void test_linear_closed_form(void)
{
    static const char *const algs[] = {"auto", "LN_COBYLA"};
    const double xmax = 0.020;
    fpeg_params p;
    fpeg_derived d;
    char err[256], text[1024];
    double wn, load_star, power_star;
    int a;
    fpeg_params_default(&p);
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == 0, "%s", err);
    fpeg_derived_compute(&p, &d);
    wn = 2.0 * 3.14159265358979323846 * d.f_n;
    load_star = d.f0 / (wn * xmax);
    power_star = d.f0 * wn * xmax / 2.0;
    CHECK(load_star > 100 && load_star < 2000, "load* %g outside the box",
          load_star);
    for (a = 0; a < 2; a++) {
        fpeg_spec *s;
        fpeg_opt_result *r;
        snprintf(text, sizeof text,
                 "model: linear\n"
                 "optimize:\n"
                 "  maximize: power\n"
                 "  variables:\n"
                 "    load: {from: 100, to: 2000}\n"
                 "  constraints:\n"
                 "    amplitude: {max: 20 mm}\n"
                 "  algorithm: %s\n"
                 "  starts: 2\n"
                 "  max_evals: 200\n",
                 algs[a]);
        s = parse(text, "linear.yaml");
        if (!s)
            continue;
        r = run(s, 2);
        if (r) {
            check_log(s, r, algs[a]);
            CHECK(r->found, "%s: nothing feasible: %s", algs[a], r->failure);
            if (r->found) {
                CHECK_REL(r->best_x[0], load_star, 1e-4);
                CHECK_REL(r->best.v[FPEG_OUT_power], power_star, 1e-4);
                CHECK(r->best.v[FPEG_OUT_amplitude] <= xmax,
                      "%s: amplitude %.17g above the bound", algs[a],
                      r->best.v[FPEG_OUT_amplitude]);
                CHECK(fpeg_opt_active(r, 0, &r->best, 0.01) == 2,
                      "%s: the amplitude bound should be active", algs[a]);
            }
        }
        fpeg_opt_result_destroy(r);
        fpeg_spec_destroy(s);
    }

    /* Minimising with a lower bound: the smallest amplitude that still
     * gives power >= P0.  power = F0^2 / (2 c) >= P0 means c <= F0^2/(2 P0),
     * and X = F0 / (c w_n) falls with c: c* = F0^2 / (2 P0), X* = 2 P0 /
     * (F0 w_n). */
    {
        const double p0 = 1234.5;
        double c_star = d.f0 * d.f0 / (2.0 * p0),
               x_star = 2.0 * p0 / (d.f0 * wn);
        fpeg_spec *s;
        fpeg_opt_result *r;
        snprintf(text, sizeof text,
                 "model: linear\n"
                 "optimize:\n"
                 "  minimize: amplitude\n"
                 "  variables:\n"
                 "    load: {from: 100, to: 2000, start: 500}\n"
                 "  constraints:\n"
                 "    power: {min: %.17g W}\n"
                 "  starts: 2\n"
                 "  max_evals: 200\n",
                 p0);
        CHECK(c_star > 100 && c_star < 2000, "c* %g outside the box", c_star);
        s = parse(text, "linear_min.yaml");
        r = s ? run(s, 2) : NULL;
        if (r) {
            check_log(s, r, "minimize");
            CHECK(r->found, "minimize: nothing feasible: %s", r->failure);
            if (r->found) {
                CHECK_REL(r->best_x[0], c_star, 1e-4);
                CHECK_REL(r->best.v[FPEG_OUT_amplitude], x_star, 1e-4);
                CHECK(r->best.v[FPEG_OUT_power] >= p0, "power %.17g < %g",
                      r->best.v[FPEG_OUT_power], p0);
                CHECK(fpeg_opt_active(r, 0, &r->best, 0.01) == 1,
                      "the power bound should be active");
                CHECK(r->starts[0].origin == FPEG_OPT_ORIGIN_SPEC &&
                          r->starts[0].x0[0] == 500.0,
                      "start 0 should be the spec's start (origin %d, x0 %g)",
                      (int)r->starts[0].origin, r->starts[0].x0[0]);
            }
        }
        fpeg_opt_result_destroy(r);
        fpeg_spec_destroy(s);
    }
}

/* ------------------------------------------------------------- otto, 2-D */

static const char otto2[] = "model: otto\n"
                            "parameters: {eta_comb: 0.5}\n"
                            "optimize:\n"
                            "  maximize: power\n"
                            "  variables:\n"
                            "    load:   {from: 100, to: 1500}\n"
                            "    stroke: {from: 25 mm, to: 45 mm}\n"
                            "  constraints:\n"
                            "    gap: {min: 3 mm}\n"
                            "  starts: 3\n"
                            "  max_evals: 300\n"
                            "  seed: 7\n";

static void test_otto_vs_sweep(void)
{
    enum { N = 41 };
    fpeg_spec *s = parse(otto2, "otto2.yaml");
    fpeg_opt_result *r;
    fpeg_params *cases;
    fpeg_result *res;
    double best = -INFINITY, best_load = NAN, best_stroke = NAN;
    int i, j, nfeas = 0;
    if (!s)
        return;
    cases = malloc(N * N * sizeof *cases);
    res = malloc(N * N * sizeof *res);
    if (!cases || !res) {
        CHECK(0, "out of memory");
        free(cases);
        free(res);
        fpeg_spec_destroy(s);
        return;
    }
    for (i = 0; i < N; i++)
        for (j = 0; j < N; j++) {
            fpeg_params *p = &cases[i * N + j];
            *p = s->base; /* unresolved: each case resolves its own */
            p->load = 100.0 + 1400.0 * i / (N - 1);
            p->stroke = 0.025 + 0.020 * j / (N - 1);
        }
    fpeg_run_batch(s->model, &s->integ, cases, res, N * N, 2);
    for (i = 0; i < N * N; i++)
        if (res[i].status == FPEG_STATUS_OK &&
            res[i].v[FPEG_OUT_gap] >= 0.003 &&
            res[i].v[FPEG_OUT_power] > best) {
            best = res[i].v[FPEG_OUT_power];
            best_load = cases[i].load;
            best_stroke = cases[i].stroke;
            nfeas++;
        }
    CHECK(nfeas > 0, "the sweep has no feasible cell");
    r = run(s, 2);
    if (r) {
        check_log(s, r, "otto2");
        CHECK(r->found, "otto2: nothing feasible: %s", r->failure);
        if (r->found) {
            CHECK(r->best.v[FPEG_OUT_power] >= best,
                  "optimum %.10g W below the sweep's best %.10g W (load %g, "
                  "stroke %g)",
                  r->best.v[FPEG_OUT_power], best, best_load, best_stroke);
            CHECK(r->best.v[FPEG_OUT_gap] >= 0.003, "gap %.17g < 3 mm",
                  r->best.v[FPEG_OUT_gap]);
            CHECK(fpeg_opt_active(r, 0, &r->best, 0.01) == 1,
                  "the gap bound should be active (gap %g)",
                  r->best.v[FPEG_OUT_gap]);
            CHECK(fabs(r->refined.v[FPEG_OUT_power] -
                       r->best.v[FPEG_OUT_power]) <=
                      1e-3 * r->best.v[FPEG_OUT_power],
                  "refined power %g far from %g", r->refined.v[FPEG_OUT_power],
                  r->best.v[FPEG_OUT_power]);
        }
    }
    fpeg_opt_result_destroy(r);
    free(cases);
    free(res);
    fpeg_spec_destroy(s);
}

/* ---------------------------------------------------------- determinism */

/* r1 and r2 are one answer, bit for bit: every evaluation and the best. */
static void check_same(const fpeg_opt_result *r1, const fpeg_opt_result *r2,
                       int nvars, const char *what)
{
    const fpeg_opt_evals *e1 = &r1->evals, *e2 = &r2->evals;
    CHECK(r1->found && r2->found, "%s: found %d %d", what, r1->found,
          r2->found);
    CHECK(e1->n == e2->n, "%s: %zu vs %zu evaluations", what, e1->n, e2->n);
    CHECK(memcmp(r1->best_x, r2->best_x, (size_t)nvars * sizeof(double)) == 0,
          "%s: best point differs: %.17g vs %.17g", what, r1->best_x[0],
          r2->best_x[0]);
    CHECK(r1->best_eval == r2->best_eval, "%s: best row %zu vs %zu", what,
          r1->best_eval, r2->best_eval);
    if (e1->n == e2->n) {
        CHECK(memcmp(e1->x, e2->x,
                     e1->n * (size_t)e1->nvars * sizeof(double)) == 0,
              "%s: the evaluation logs differ", what);
        CHECK(memcmp(e1->start, e2->start, e1->n * sizeof *e1->start) == 0,
              "%s: the start columns differ", what);
    }
}

/* otto2 with another algorithm. */
static fpeg_spec *otto2_with(const char *alg)
{
    char text[2048];
    const char *at = strstr(otto2, "  starts:");
    snprintf(text, sizeof text, "%.*s  algorithm: %s\n%s", (int)(at - otto2),
             otto2, alg, at);
    return parse(text, "threads.yaml");
}

static void test_threads(void)
{
    static const char *const algs[] = {"auto", "LN_COBYLA", "GN_CRS2_LM"};
    int a;
    for (a = 0; a < 3; a++) {
        fpeg_spec *s = otto2_with(algs[a]);
        fpeg_opt_result *r1, *r2;
        if (!s)
            continue;
        r1 = run(s, 1);
        r2 = run(s, 2);
        if (r1 && r2)
            check_same(r1, r2, s->opt.nvars, algs[a]);
        fpeg_opt_result_destroy(r1);
        fpeg_opt_result_destroy(r2);
        fpeg_spec_destroy(s);
    }
}

/* fpeg_opt_options.searches (what the MPI build spreads over ranks): a
 * runner that takes each stage's searches last first, one after the other,
 * gives the answer of the default one; a runner that declines (returns an
 * error) leaves them to the optimizer, which runs them itself. */
typedef struct {
    int calls, searches, most, decline;
} hook_log;

static int reverse_runner(void *user, fpeg_opt_search *const *runs, int k,
                          int threads)
{
    hook_log *h = user;
    (void)threads;
    h->calls++;
    if (k > h->most)
        h->most = k;
    if (h->decline)
        return FPEG_ENOMEM;
    for (int i = k - 1; i >= 0; i--)
        fpeg_opt_search_exec(runs[i]);
    h->searches += k;
    return FPEG_OK;
}

/* A runner that sends each search over a wire, as the MPI build does: its
 * state packed, unpacked into a fresh search, run there, packed again and
 * unpacked back (fpeg_opt_run_pack/unpack).  Damaged bytes are refused. */
static int wire_runner(void *user, fpeg_opt_search *const *runs, int k,
                       int threads)
{
    hook_log *h = user;
    (void)threads;
    h->calls++;
    for (int i = 0; i < k; i++) {
        fpeg_opt_run *R = runs[i], there;
        size_t n = fpeg_opt_run_packed_size(R), bound;
        unsigned char *b = malloc(fpeg_opt_run_packed_bound(R));
        if (!b)
            return FPEG_ENOMEM; /* before any search is touched: i == 0 */
        fpeg_opt_run_pack(R, b);
        memset(&there, 0, sizeof there);
        CHECK(fpeg_opt_run_unpack(&there, R->P, b, n - 1) == FPEG_EINVAL,
              "a short state is refused");
        CHECK(fpeg_opt_run_unpack(&there, R->P, b, n) == FPEG_OK,
              "unpack search %d", R->id);
        bound = fpeg_opt_run_packed_bound(&there);
        fpeg_opt_search_exec(&there);
        n = fpeg_opt_run_packed_size(&there);
        CHECK(n <= bound, "search %d: %zu bytes after its run, bound %zu",
              there.id, n, bound);
        free(b);
        b = malloc(n);
        if (b) {
            fpeg_opt_run bad;
            fpeg_opt_run_pack(&there, b);
            memcpy(&bad, b, sizeof bad);
            bad.best_row = (long)there.log.n; /* a row it does not have */
            memcpy(b, &bad, sizeof bad);
            CHECK(fpeg_opt_run_unpack(R, R->P, b, n) == FPEG_EINVAL,
                  "a state pointing past its rows is refused");
            fpeg_opt_run_pack(&there, b);
            CHECK(fpeg_opt_run_unpack(R, R->P, b, n) == FPEG_OK,
                  "unpack search %d back", there.id);
        }
        free(b);
        fpeg_opt_evals_free(&there.log);
        h->searches++;
    }
    return FPEG_OK;
}

static void test_search_hook(void)
{
    static const char *const algs[] = {"auto", "LN_BOBYQA", "GN_CRS2_LM"};
    for (int a = 0; a < 3; a++) {
        fpeg_spec *s = otto2_with(algs[a]);
        for (int decline = 0; s && decline < 2; decline++) {
            hook_log h = {0, 0, 0, decline};
            fpeg_opt_result *r1 = run(s, 2),
                            *r2 = run_through(s, 1, reverse_runner, &h);
            char what[64];
            snprintf(what, sizeof what, "%s through the hook%s", algs[a],
                     decline ? " (declined)" : "");
            if (r1 && r2) {
                check_same(r1, r2, s->opt.nvars, what);
                if (a < 2) {
                    /* the starts go through it together; a global run is
                     * one search and does not */
                    CHECK(h.calls >= 1 && h.most == r1->nstarts,
                          "%s: %d calls,"
                          " at most %d searches, %d starts",
                          what, h.calls, h.most, r1->nstarts);
                    CHECK(decline || h.searches >= r1->nstarts,
                          "%s: %d searches through it, %d starts", what,
                          h.searches, r1->nstarts);
                } else {
                    CHECK(h.calls == 0, "%s: %d calls", what, h.calls);
                }
            }
            fpeg_opt_result_destroy(r1);
            fpeg_opt_result_destroy(r2);
        }
        fpeg_spec_destroy(s);
    }
    /* Over the wire, and more searches than a pool has threads (64), each
     * a few cases: the same answer as the default pool's.  (auto starts as
     * many searches as get 20 (n + 1) cases each.) */
    static const char *const wide[] = {"auto", "LN_COBYLA"};
    static const long wide_evals[] = {6000, 700};
    for (int a = 0; a < 2; a++) {
        char text[2048], what[64];
        const char *at = strstr(otto2, "  starts:");
        snprintf(text, sizeof text,
                 "%.*s  algorithm: %s\n  starts: 70\n  max_evals: %ld\n"
                 "  seed: 7\n",
                 (int)(at - otto2), otto2, wide[a], wide_evals[a]);
        fpeg_spec *s = parse(text, "wide.yaml");
        if (!s)
            continue;
        for (int wire = 0; wire < 2; wire++) {
            hook_log h = {0, 0, 0, 0};
            fpeg_opt_result *r1 = run(s, 1),
                            *r2 = run_through(
                                s, 2, wire ? wire_runner : reverse_runner, &h);
            snprintf(what, sizeof what, "%s, 70 starts, %s", wide[a],
                     wire ? "over the wire" : "one by one");
            if (r1 && r2) {
                check_same(r1, r2, s->opt.nvars, what);
                CHECK(r1->nstarts > 64 && h.searches >= r1->nstarts,
                      "%s: %d starts, %d searches through the runner", what,
                      r1->nstarts, h.searches);
            }
            fpeg_opt_result_destroy(r1);
            fpeg_opt_result_destroy(r2);
        }
        fpeg_spec_destroy(s);
    }
}

/* ------------------------------------------------------------- algorithms */

static void test_algorithms(void)
{
    static const char *const algs[] = {"GN_DIRECT_L",    "AUGLAG+LN_SBPLX",
                                       "LN_BOBYQA",      "GN_ISRES",
                                       "nlopt_ln_sbplx", "G_MLSL_LDS"};
    int a;
    for (a = 0; a < (int)(sizeof algs / sizeof algs[0]); a++) {
        char text[2048];
        fpeg_spec *s;
        fpeg_opt_result *r;
        const char *at = strstr(otto2, "  starts:");
        snprintf(text, sizeof text, "%.*s  algorithm: %s\n%s",
                 (int)(at - otto2), otto2, algs[a], at);
        s = parse(text, algs[a]);
        if (!s)
            continue;
        r = run(s, 2);
        if (r) {
            check_log(s, r, algs[a]);
            CHECK(r->found, "%s: nothing feasible", algs[a]);
            CHECK(r->nstarts >= 1, "%s: no starts", algs[a]);
        }
        fpeg_opt_result_destroy(r);
        fpeg_spec_destroy(s);
    }
}

/* ------------------------------------------------------- infeasible, stops */

static void test_infeasible(void)
{
    const char *text = "model: otto\n"
                       "parameters: {eta_comb: 0.5}\n"
                       "optimize:\n"
                       "  maximize: power\n"
                       "  variables:\n"
                       "    load:   {from: 100, to: 1500}\n"
                       "    stroke: {from: 25 mm, to: 45 mm}\n"
                       "  constraints:\n"
                       "    gap: {min: 50 mm}\n"
                       "  starts: 2\n"
                       "  max_evals: 120\n";
    fpeg_spec *s = parse(text, "infeasible.yaml");
    fpeg_opt_result *r;
    if (!s)
        return;
    r = run(s, 2);
    if (r) {
        check_log(s, r, "infeasible");
        CHECK(!r->found, "a design with gap >= 50 mm and stroke <= 45 mm");
        CHECK(strstr(r->failure, "gap < 50 mm") != NULL, "failure: '%s'",
              r->failure);
        CHECK(r->evals.n > 0 && r->evals.n <= 120, "%zu evaluations",
              r->evals.n);
    }
    fpeg_opt_result_destroy(r);
    fpeg_spec_destroy(s);
}

static void test_stops(void)
{
    fpeg_spec *s = parse(otto2, "stops.yaml");
    fpeg_opt_options o;
    fpeg_opt_result *r = NULL;
    volatile sig_atomic_t flag = 1;
    char err[512], text[2048];
    const char *at;
    if (!s)
        return;
    fpeg_opt_options_default(&o);
    o.interrupt = &flag;
    CHECK(fpeg_optimize(s, &o, &r, err, sizeof err) == FPEG_OK, "%s", err);
    if (r) {
        CHECK(r->stop == FPEG_OPT_STOP_INTERRUPTED, "stop %s",
              fpeg_opt_stop_str(r->stop));
        CHECK(r->evals.n == 0, "%zu evaluations after an interrupt",
              r->evals.n);
        CHECK(!r->found, "found without evaluating");
    }
    fpeg_opt_result_destroy(r);
    fpeg_spec_destroy(s);

    /* max_time: a microsecond ends the search at the first look */
    at = strstr(otto2, "  starts:");
    snprintf(text, sizeof text, "%.*s  max_time: 1 us\n%s", (int)(at - otto2),
             otto2, at);
    s = parse(text, "max_time.yaml");
    if (!s)
        return;
    r = run(s, 1);
    if (r)
        CHECK(r->stop == FPEG_OPT_STOP_MAX_TIME, "stop %s",
              fpeg_opt_stop_str(r->stop));
    fpeg_opt_result_destroy(r);
    fpeg_spec_destroy(s);
}

/* ------------------------------------------------------------------ checks */

static void expect_error(const char *text, const char *want)
{
    fpeg_spec *s = parse(text, "bad.yaml");
    char err[1024] = "";
    fpeg_opt_result sentinel, *r = &sentinel; /* must be reset to NULL */
    int rc;
    if (!s)
        return;
    rc = fpeg_opt_check(s, err, sizeof err);
    CHECK(rc == FPEG_EINVAL, "no error for '%s'", want);
    CHECK(strstr(err, want) != NULL, "message '%s', expected '%s'", err, want);
    rc = fpeg_optimize(s, NULL, &r, err, sizeof err);
    CHECK(rc == FPEG_EINVAL && r == NULL, "fpeg_optimize ran: %d", rc);
    fpeg_spec_destroy(s);
}

static void test_checks(void)
{
    static const char head[] = "model: otto\n"
                               "optimize:\n"
                               "  maximize: power\n"
                               "  variables:\n"
                               "    load: {from: 100, to: 1500}\n";
    char text[1024];
    snprintf(text, sizeof text, "%s  algorithm: LN_COBYLAA\n", head);
    expect_error(text, "bad.yaml:6:14: unknown algorithm 'LN_COBYLAA' (did you "
                       "mean 'LN_COBYLA'?)");
    snprintf(text, sizeof text, "%s  algorithm: \"LD_MMA\"\n", head);
    expect_error(text, "bad.yaml:6:14: algorithm 'LD_MMA' needs gradients");
    snprintf(text, sizeof text, "%s  algorithm: GD_STOGO\n", head);
    expect_error(text, "bad.yaml:6:14: algorithm 'GD_STOGO'");
    snprintf(text, sizeof text, "%s  algorithm: LN_COBYLA+LN_SBPLX\n", head);
    expect_error(text, "takes no sub-algorithm");
    snprintf(text, sizeof text, "%s  algorithm: AUGLAG+GN_DIRECT\n", head);
    expect_error(text, "the sub-algorithm must be a local derivative-free");
    snprintf(text, sizeof text, "%s  algorithm: LN_AUGLAG_EQ\n", head);
    expect_error(text, "equality");
    expect_error("model: linear\n"
                 "optimize:\n"
                 "  maximize: p_max\n"
                 "  variables: {load: {from: 100, to: 1500}}\n",
                 "bad.yaml:3:13: maximize: output 'p_max' is not defined for "
                 "model 'linear'");
    expect_error(
        "model: linear\n"
        "optimize:\n"
        "  minimize: power\n"
        "  variables: {load: {from: 100, to: 1500}}\n"
        "  constraints:\n"
        "    gap: {min: 1 mm}\n"
        "    p_max: {max: 80 bar}   # the linear model has no pressure\n",
        "bad.yaml:7:5: constraint 'p_max': output not defined for "
        "model 'linear'");
    /* names in any case, with NLopt's prefix */
    {
        fpeg_spec *s;
        snprintf(text, sizeof text, "%s  algorithm: nlopt_gn_direct_l\n", head);
        s = parse(text, "ok.yaml");
        if (s) {
            char err[256];
            CHECK(fpeg_opt_check(s, err, sizeof err) == 0, "%s", err);
            fpeg_spec_destroy(s);
        }
    }
}

static void test_format(void)
{
    char b[64];
    CHECK(strcmp(fpeg_opt_format(b, sizeof b, FPEG_DIM_LENGTH, 0.0035),
                 "3.5 mm") == 0,
          "'%s'", b);
    CHECK(strcmp(fpeg_opt_format(b, sizeof b, FPEG_DIM_PRESSURE, 8e6),
                 "80 bar") == 0,
          "'%s'", b);
    CHECK(strcmp(fpeg_opt_format(b, sizeof b, FPEG_DIM_NONE, 0.25), "0.25") ==
              0,
          "'%s'", b);
    CHECK(strcmp(fpeg_opt_stop_str(FPEG_OPT_STOP_MAX_EVALS), "max_evals") == 0,
          "stop name");
}

int main(void)
{
    test_format();
    test_checks();
    test_linear_closed_form();
    test_otto_vs_sweep();
    test_threads();
    test_search_hook();
    test_algorithms();
    test_infeasible();
    test_stops();
    return fpeg_test_finish("test_optimize");
}
