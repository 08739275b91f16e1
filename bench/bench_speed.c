/* Speed benchmarks of the lane engine (bench/README.md, bench/RESULTS.md).
 *
 *   bench_speed [--only kernel|converged|threads|floor|million|all]
 *               [--reps N] [--cases N] [--gsl-cases N] [--million N]
 *               [--cases-per-second N]
 *
 * Every figure is the median of --reps repetitions (default 5); ratios are
 * between medians measured in the same run.  Output is Markdown.
 *
 * The comparison integrators (GSL rk4 fixed step, GSL rkf45 adaptive with
 * event location) use a scalar C version of the otto right-hand side with
 * the engine's formula: p = exp(gamma (ln Ls - ln(Ls +- x))) (p0 + c), the
 * firing coefficient c = (gamma - 1) Q Lt^(gamma-1) / (A Ls^gamma) set at
 * each turning point (Lt the fired cylinder's length there). */
#define _POSIX_C_SOURCE 200809L

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fpeg/engine.h"
#include "vmath.h"

/* ------------------------------------------------------------ helpers */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_dbl);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Case i of the design4d spread (sweeps/design4d.yaml: p_intake 1-2 bar x
 * stroke 30-40 mm x mass 3-8 kg x load 200-800, 21 x 21 x 7 x 7, otto,
 * eta_comb 0.5), repeated cyclically for i >= 21609; the grid is walked
 * with a stride coprime to its size so any prefix samples all of it. */
#define GRID_N 21609
static void design_case(size_t i, fpeg_params *p)
{
    size_t g = (i * 7919u) % GRID_N;
    size_t il = g % 7, im = (g / 7) % 7, is = (g / 49) % 21, ip = g / 1029;
    fpeg_params_default(p);
    p->eta_comb = 0.5;
    p->p_intake = 1e5 + 1e5 * (double)ip / 20.0;
    p->stroke = 0.030 + 0.010 * (double)is / 20.0;
    p->mass = 3.0 + 5.0 * (double)im / 6.0;
    p->load = 200.0 + 600.0 * (double)il / 6.0;
}

static fpeg_params *make_cases(size_t n)
{
    fpeg_params *c = malloc(n * sizeof *c);
    if (!c) {
        fprintf(stderr, "bench_speed: out of memory for %zu cases\n", n);
        exit(1);
    }
    for (size_t i = 0; i < n; i++)
        design_case(i, &c[i]);
    return c;
}

/* n cases of the spread whose fpeg run (default settings) is status ok. */
static fpeg_params *make_ok_cases(size_t n)
{
    fpeg_params *c = malloc(n * sizeof *c);
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    size_t k = 0;
    for (size_t i = 0; k < n; i++) {
        fpeg_result r;
        design_case(i, &c[k]);
        if (fpeg_run_case(FPEG_MODEL_OTTO, &in, &c[k], &r) == FPEG_STATUS_OK)
            k++;
    }
    return c;
}

/* ------------------------------------------- scalar otto right-hand side */

typedef struct {
    double ls, lnls, area, inv_m, cmag, cvis, p0, gam, q, cl, cr, ils2, x0;
} otto_sys;

static void otto_setup(const fpeg_params *pin, otto_sys *o)
{
    fpeg_params p = *pin;
    char err[256];
    fpeg_derived d;
    if (fpeg_params_resolve(&p, err, sizeof err) != 0) {
        fprintf(stderr, "bench_speed: %s\n", err);
        exit(1);
    }
    fpeg_derived_compute(&p, &d);
    o->ls = p.stroke;
    o->lnls = log(p.stroke);
    o->area = d.area;
    o->inv_m = 1.0 / p.mass;
    o->cmag = p.load;
    o->cvis = p.c_visc;
    o->p0 = p.p_intake;
    o->gam = p.gamma;
    o->q = p.q_comb;
    o->cl = o->cr = 0.0;
    o->ils2 = 1.0 / (p.stroke * p.stroke);
    o->x0 = p.x0;
}

/* Coefficient of the cylinder that fires at rod position x (side +1 right). */
static void otto_fire(otto_sys *o, double x, int side)
{
    double lt = side > 0 ? o->ls - x : o->ls + x;
    double coef = (o->gam - 1.0) * o->q * pow(lt, o->gam - 1.0) /
                  (o->area * pow(o->ls, o->gam));
    if (side > 0) {
        o->cr = coef;
        o->cl = 0.0;
    } else {
        o->cl = coef;
        o->cr = 0.0;
    }
}

/* The engine's transformed system dy/ds, y = (x, v, t, e_load, e_visc, w_gas)
 * (the engine's three further components are identically zero for otto). */
static int otto_rhs_s(double s, const double y[], double dy[], void *par)
{
    const otto_sys *o = par;
    double x = y[0], v = y[1];
    double g = 1.0 - o->ils2 * x * x;
    double pl = exp(o->gam * (o->lnls - log(o->ls + x))) * (o->p0 + o->cl);
    double pr = exp(o->gam * (o->lnls - log(o->ls - x))) * (o->p0 + o->cr);
    double f = o->area * (pl - pr);
    double a = (f - (o->cmag + o->cvis) * v) * o->inv_m;
    (void)s;
    dy[0] = g * v;
    dy[1] = g * a;
    dy[2] = g;
    dy[3] = g * o->cmag * v * v;
    dy[4] = g * o->cvis * v * v;
    dy[5] = g * f * v;
    return GSL_SUCCESS;
}

/* Physical time, y = (x, v, e_load), for the adaptive integrator. */
static int otto_rhs_t(double t, const double y[], double dy[], void *par)
{
    const otto_sys *o = par;
    double x = y[0], v = y[1];
    double pl = exp(o->gam * (o->lnls - log(o->ls + x))) * (o->p0 + o->cl);
    double pr = exp(o->gam * (o->lnls - log(o->ls - x))) * (o->p0 + o->cr);
    double f = o->area * (pl - pr);
    (void)t;
    dy[0] = v;
    dy[1] = (f - (o->cmag + o->cvis) * v) * o->inv_m;
    dy[2] = o->cmag * v * v;
    return GSL_SUCCESS;
}

/* ------------------------------------------------ 1. kernel case-steps */

/* All n cases through one lane set, refilling lanes as they finish;
 * returns busy-lane steps (a lane counts while its case runs). */
static double lanes_run(const fpeg_integrator *in, const fpeg_params *c,
                        size_t n, fpeg_result *res)
{
    fpeg_lanes *L = fpeg_lanes_create(FPEG_MODEL_OTTO, in);
    size_t next = 0;
    double steps = 0.0;
    for (;;) {
        while (next < n && fpeg_lanes_busy(L) < FPEG_LANES) {
            fpeg_lanes_load(L, &c[next], (int64_t)next);
            next++;
        }
        int busy = fpeg_lanes_busy(L);
        if (busy == 0)
            break;
        steps += busy;
        fpeg_lanes_step(L);
        int64_t tag;
        fpeg_result r;
        while (fpeg_lanes_harvest(L, &tag, &r) >= 0)
            if (res)
                res[tag] = r;
    }
    fpeg_lanes_destroy(L);
    return steps;
}

/* Steps of one case alone in a lane set (what fpeg_run_case does). */
static double one_case_steps(const fpeg_integrator *in, const fpeg_params *p)
{
    return lanes_run(in, p, 1, NULL);
}

/* Fixed h GSL rk4 steps on the frozen-firing system of case p. */
static double gsl_rk4_steps(const fpeg_params *p, long nsteps, double *sink)
{
    otto_sys o;
    otto_setup(p, &o);
    otto_fire(&o, o.x0, +1);
    gsl_odeiv2_system sys = {otto_rhs_s, NULL, 6, &o};
    gsl_odeiv2_step *st = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk4, 6);
    fpeg_derived d;
    fpeg_params q = *p;
    char err[256];
    fpeg_params_resolve(&q, err, sizeof err);
    fpeg_derived_compute(&q, &d);
    double h = 1.0 / (d.f_n * 256.0);
    double y[6] = {o.x0, 0, 0, 0, 0, 0}, yerr[6], s = 0.0;
    double t0 = now();
    for (long i = 0; i < nsteps; i++) {
        gsl_odeiv2_step_apply(st, s, h, y, yerr, NULL, NULL, &sys);
        s += h;
    }
    double dt = now() - t0;
    *sink += y[0];
    gsl_odeiv2_step_free(st);
    return dt;
}

/* The same fixed steps with a plain scalar C RK4 (no GSL): what the lane
 * engine's SIMD buys over a scalar loop of the same arithmetic. */
static double scalar_rk4_steps(const fpeg_params *p, long nsteps, double *sink)
{
    otto_sys o;
    otto_setup(p, &o);
    otto_fire(&o, o.x0, +1);
    fpeg_derived d;
    fpeg_params q = *p;
    char err[256];
    fpeg_params_resolve(&q, err, sizeof err);
    fpeg_derived_compute(&q, &d);
    double h = 1.0 / (d.f_n * 256.0);
    double y[6] = {o.x0, 0, 0, 0, 0, 0}, k1[6], k2[6], k3[6], k4[6], yt[6];
    double t0 = now();
    otto_rhs_s(0, y, k1, &o);
    for (long i = 0; i < nsteps; i++) {
        for (int j = 0; j < 6; j++)
            yt[j] = y[j] + 0.5 * h * k1[j];
        otto_rhs_s(0, yt, k2, &o);
        for (int j = 0; j < 6; j++)
            yt[j] = y[j] + 0.5 * h * k2[j];
        otto_rhs_s(0, yt, k3, &o);
        for (int j = 0; j < 6; j++)
            yt[j] = y[j] + h * k3[j];
        otto_rhs_s(0, yt, k4, &o);
        for (int j = 0; j < 6; j++)
            y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        otto_rhs_s(0, y, k1, &o);
    }
    double dt = now() - t0;
    *sink += y[0];
    return dt;
}

static double g_kernel_ns_per_lane_step = 0.0;

static void bench_kernel(int reps, size_t ncases)
{
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_params *c = make_cases(ncases);
    double *ta = malloc((size_t)reps * sizeof *ta);
    double *tb = malloc((size_t)reps * sizeof *tb);
    double *tc = malloc((size_t)reps * sizeof *tc);
    double *td = malloc((size_t)reps * sizeof *td);
    double steps = 0.0, steps1 = 0.0, sink = 0.0;
    long ngsl = 400000;
    for (size_t i = 0; i < ncases; i++)
        steps1 += one_case_steps(&in, &c[i]);
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        steps = lanes_run(&in, c, ncases, NULL);
        ta[r] = steps / (now() - t0);
        t0 = now();
        for (size_t i = 0; i < ncases; i++) {
            fpeg_result res;
            fpeg_run_case(FPEG_MODEL_OTTO, &in, &c[i], &res);
        }
        tb[r] = steps1 / (now() - t0);
        double tg = 0.0, ts = 0.0;
        for (int k = 0; k < 4; k++) {
            tg += gsl_rk4_steps(&c[k], ngsl / 4, &sink);
            ts += scalar_rk4_steps(&c[k], ngsl / 4, &sink);
        }
        tc[r] = (double)ngsl / tg;
        td[r] = (double)ngsl / ts;
    }
    double a = median(ta, reps), b = median(tb, reps), g = median(tc, reps),
           s = median(td, reps);
    g_kernel_ns_per_lane_step = 1e9 / a;
    printf("\n### 1. Kernel case-steps per second, 1 thread (%zu otto cases, "
           "%d reps, medians)\n\n",
           ncases, reps);
    printf("| path | case-steps/s | ns per case-step | lane engine / this |\n");
    printf("|---|---:|---:|---:|\n");
    printf("| (a) lane engine, 8 lanes refilled (fpeg_lanes_step) | %.3g | "
           "%.1f | 1 |\n",
           a, 1e9 / a);
    printf("| (b) fpeg_run_case per case (1 busy lane of 8) | %.3g | %.1f | "
           "%.2f |\n",
           b, 1e9 / b, a / b);
    printf("| (c) GSL gsl_odeiv2_step_rk4, fixed h, same rhs | %.3g | %.1f | "
           "%.2f |\n",
           g, 1e9 / g, a / g);
    printf(
        "| (d) plain scalar C RK4, same rhs (extra) | %.3g | %.1f | %.2f |\n",
        s, 1e9 / s, a / s);
    printf("\nSteps of (a) %.0f, of (b) summed case by case %.0f (equal: the "
           "same cases, bit for bit).  (a) and (b) include event location, "
           "firing and convergence logic; (c) and (d) are raw steps with the "
           "firing state frozen (h = 1/(256 f_n), %ld steps over 4 cases).  "
           "GSL's rk4 apply always estimates its error by step doubling "
           "(one full + two half steps, 11-12 rhs calls per step against 4 "
           "in the engine).  [sink %g]\n",
           steps, steps1, ngsl, sink);
    free(ta);
    free(tb);
    free(tc);
    free(td);
    free(c);
}

/* ------------------------------------ 2. converged cases, GSL rkf45 */

typedef struct {
    double f, power, xr, xl;
    int cycles, ok;
    long steps;
} gsl_answer;

/* Finds theta in (0, 1] where v of the sub-step of length theta*h from
 * (t0, y0) vanishes (regula falsi, Illinois variant); y gets that state. */
static void gsl_locate(gsl_odeiv2_step *st, const gsl_odeiv2_system *sys,
                       double t0, const double *y0, double h, double v0,
                       double v1, double *y, double *tt)
{
    double a = 0.0, b = 1.0, fa = v0, fb = v1, th = 1.0, yerr[3];
    int side = 0;
    double vscale = fabs(v0) + fabs(v1);
    for (int it = 0; it < 60; it++) {
        th = (a * fb - b * fa) / (fb - fa);
        memcpy(y, y0, 3 * sizeof *y);
        gsl_odeiv2_step_reset(st);
        gsl_odeiv2_step_apply(st, t0, th * h, y, yerr, NULL, NULL, sys);
        double fv = y[1];
        if (fabs(fv) < 1e-15 * vscale || b - a < 1e-15)
            break;
        if ((fv > 0) == (fb > 0)) {
            b = th;
            fb = fv;
            if (side == -1)
                fa *= 0.5;
            side = -1;
        } else {
            a = th;
            fa = fv;
            if (side == +1)
                fb *= 0.5;
            side = +1;
        }
    }
    *tt = t0 + th * h;
    gsl_odeiv2_step_reset(st);
}

/* One case with GSL's adaptive rkf45 and the engine's stopping rule. */
static gsl_answer gsl_case(const fpeg_params *p, double eps, double rtol,
                           int max_cycles)
{
    gsl_answer ans = {NAN, NAN, NAN, NAN, 0, 0, 0};
    otto_sys o;
    otto_setup(p, &o);
    gsl_odeiv2_system sys = {otto_rhs_t, NULL, 3, &o};
    gsl_odeiv2_step *st = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rkf45, 3);
    gsl_odeiv2_control *ct = gsl_odeiv2_control_y_new(eps * o.ls, eps);
    gsl_odeiv2_evolve *ev = gsl_odeiv2_evolve_alloc(3);
    fpeg_derived d;
    fpeg_params q = *p;
    char err[256];
    fpeg_params_resolve(&q, err, sizeof err);
    fpeg_derived_compute(&q, &d);
    double y[3] = {o.x0, 0.0, 0.0}, t = 0.0, h = 1.0 / (d.f_n * 256.0);
    double tend = 2000.0 / d.f_n;
    otto_fire(&o, o.x0, +1);
    double dy[3];
    otto_rhs_t(0, y, dy, &o);
    int dir = dy[1] < 0 ? -1 : +1;
    double t_start = 0.0, el_start = 0.0, xl = NAN;
    double prev_period = 0, prev_xr = 0, prev_xl = 0;
    int segment = 0, stable = 0;
    while (t < tend && ans.cycles < max_cycles) {
        double y0[3], t0 = t;
        memcpy(y0, y, sizeof y0);
        if (gsl_odeiv2_evolve_apply(ev, ct, st, &sys, &t, tend, &h, y) !=
            GSL_SUCCESS)
            break;
        ans.steps++;
        if (!(fabs(y[0]) < o.ls))
            break;
        if (dir * y[1] > 0.0)
            continue;
        double ttp;
        gsl_locate(st, &sys, t0, y0, t - t0, y0[1], y[1], y, &ttp);
        t = ttp;
        y[1] = 0.0;
        gsl_odeiv2_evolve_reset(ev);
        int side = dir;
        if (side < 0) {
            xl = y[0];
        } else {
            double xr = y[0], period = ttp - t_start;
            ans.cycles++;
            segment++;
            if (segment >= 2 && fabs(period - prev_period) <= rtol * period &&
                fabs(xr - prev_xr) <= rtol * o.ls &&
                fabs(xl - prev_xl) <= rtol * o.ls)
                stable++;
            else
                stable = 0;
            prev_period = period;
            prev_xr = xr;
            prev_xl = xl;
            if (stable >= 2) {
                ans.f = 1.0 / period;
                ans.power = (y[2] - el_start) / period;
                ans.xr = xr;
                ans.xl = xl;
                ans.ok = 1;
                break;
            }
            t_start = ttp;
            el_start = y[2];
        }
        otto_fire(&o, y[0], side);
        dir = -side;
    }
    gsl_odeiv2_evolve_free(ev);
    gsl_odeiv2_control_free(ct);
    gsl_odeiv2_step_free(st);
    return ans;
}

static double relerr(double a, double b)
{
    return fabs(a - b) / fabs(b);
}

static double g_fpeg_cases_per_s = 0.0;

static void bench_converged(int reps, size_t ncases, size_t ngsl)
{
    fpeg_integrator in, in_na, in_ref;
    fpeg_integrator_default(&in);
    in_na = in;
    in_na.accelerate = 0;
    in_ref = in;
    in_ref.steps_per_cycle = 4096;
    if (ngsl > ncases)
        ngsl = ncases;
    fpeg_params *c = make_ok_cases(ncases);
    fpeg_result *r = malloc(ncases * sizeof *r);
    fpeg_result *rna = malloc(ncases * sizeof *rna);
    fpeg_result *rref = malloc(ngsl * sizeof *rref);
    fpeg_run_batch(FPEG_MODEL_OTTO, &in_ref, c, rref, ngsl, 1);

    /* Loosest GSL tolerance whose f and power agree with the fine fpeg
     * reference to 1e-6 on every case of the subset. */
    static const double epss[] = {1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12};
    double eps = 0.0, worst = 0.0;
    gsl_answer *ga = malloc(ngsl * sizeof *ga);
    for (size_t e = 0; e < sizeof epss / sizeof epss[0]; e++) {
        worst = 0.0;
        for (size_t i = 0; i < ngsl; i++) {
            ga[i] = gsl_case(&c[i], epss[e], in.rtol, in.max_cycles);
            double ef = ga[i].ok ? relerr(ga[i].f, rref[i].v[FPEG_OUT_f]) : 1;
            double ep =
                ga[i].ok ? relerr(ga[i].power, rref[i].v[FPEG_OUT_power]) : 1;
            worst = fmax(worst, fmax(ef, ep));
        }
        fprintf(stderr, "gsl rkf45 eps %g: worst rel. difference %.2e\n",
                epss[e], worst);
        if (worst <= 1e-6) {
            eps = epss[e];
            break;
        }
    }

    double *tf = malloc((size_t)reps * sizeof *tf);
    double *tn = malloc((size_t)reps * sizeof *tn);
    double *tg = malloc((size_t)reps * sizeof *tg);
    for (int k = 0; k < reps; k++) {
        double t0 = now();
        fpeg_run_batch(FPEG_MODEL_OTTO, &in, c, r, ncases, 1);
        tf[k] = (double)ncases / (now() - t0);
        t0 = now();
        fpeg_run_batch(FPEG_MODEL_OTTO, &in_na, c, rna, ncases, 1);
        tn[k] = (double)ncases / (now() - t0);
        t0 = now();
        if (eps > 0.0)
            for (size_t i = 0; i < ngsl; i++)
                ga[i] = gsl_case(&c[i], eps, in.rtol, in.max_cycles);
        tg[k] = (double)ngsl / (now() - t0);
    }
    double wf = 0, wg = 0, wn = 0, cyc = 0, cycna = 0, cycg = 0, gsteps = 0;
    int gok = 0;
    for (size_t i = 0; i < ngsl; i++) {
        double f0 = rref[i].v[FPEG_OUT_f], p0 = rref[i].v[FPEG_OUT_power];
        wf = fmax(wf, fmax(relerr(r[i].v[FPEG_OUT_f], f0),
                           relerr(r[i].v[FPEG_OUT_power], p0)));
        wn = fmax(wn, fmax(relerr(rna[i].v[FPEG_OUT_f], f0),
                           relerr(rna[i].v[FPEG_OUT_power], p0)));
        wg = fmax(wg, fmax(relerr(ga[i].f, r[i].v[FPEG_OUT_f]),
                           relerr(ga[i].power, r[i].v[FPEG_OUT_power])));
        cycg += ga[i].cycles;
        gsteps += (double)ga[i].steps;
        gok += ga[i].ok;
    }
    for (size_t i = 0; i < ncases; i++) {
        cyc += r[i].v[FPEG_OUT_cycles];
        cycna += rna[i].v[FPEG_OUT_cycles];
    }
    double mf = median(tf, reps), mn = median(tn, reps), mg = median(tg, reps);
    g_fpeg_cases_per_s = mf;
    printf(
        "\n### 2. Converged cases per second, 1 thread (%d reps, medians)\n\n",
        reps);
    printf(
        "| integrator | cases | cases/s | mean cycles | fpeg default / this |"
        " worst rel. diff. f, power vs ref |\n");
    printf("|---|---:|---:|---:|---:|---:|\n");
    printf("| fpeg default (256 steps/cycle, Steffensen) | %zu | %.4g | %.1f |"
           " 1 | %.1e |\n",
           ncases, mf, cyc / (double)ncases, wf);
    printf("| fpeg --no-accelerate | %zu | %.4g | %.1f | %.2f | %.1e |\n",
           ncases, mn, cycna / (double)ncases, mf / mn, wn);
    if (eps > 0.0)
        printf("| GSL rkf45 adaptive, eps_abs %.0e*Ls, eps_rel %.0e | %zu | "
               "%.4g | %.1f | %.1f | %.1e |\n",
               eps, eps, ngsl, mg, cycg / (double)ngsl, mf / mg, worst);
    else
        printf("| GSL rkf45: no tolerance down to 1e-12 met 1e-6 (worst %.1e)"
               " | %zu | - | - | - | - |\n",
               worst, ngsl);
    printf("\nReference: fpeg with 4096 steps/cycle on the first %zu cases. "
           "All cases are status ok under fpeg defaults (first ok cases of "
           "the design4d spread).  Stopping rule for GSL as fpeg: turning "
           "points at v = 0 located by regula falsi on rkf45 sub-steps from "
           "the step start, firing switched there, rtol %.0e on period and "
           "both turning points over 2 consecutive cycles; %d of %zu GSL "
           "cases converged, mean %.0f accepted steps per case.  GSL vs fpeg "
           "default answers: worst rel. difference in f and power %.1e (%s "
           "1e-6).\n",
           ngsl, in.rtol, gok, ngsl, gsteps / (double)ngsl, wg,
           wg <= 1e-6 ? "within" : "NOT within");
    free(tf);
    free(tn);
    free(tg);
    free(ga);
    free(c);
    free(r);
    free(rna);
    free(rref);
}

/* ------------------------------------------------- 4. thread speed-up */

static void bench_threads(int reps, size_t n)
{
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_params *c = make_cases(n);
    fpeg_result *r = malloc(n * sizeof *r);
    double *t1 = malloc((size_t)reps * sizeof *t1);
    double *t2 = malloc((size_t)reps * sizeof *t2);
    double *ra = malloc((size_t)reps * sizeof *ra);
    for (int k = 0; k < reps; k++) {
        double t0 = now();
        fpeg_run_batch(FPEG_MODEL_OTTO, &in, c, r, n, 1);
        t1[k] = now() - t0;
        t0 = now();
        fpeg_run_batch(FPEG_MODEL_OTTO, &in, c, r, n, 2);
        t2[k] = now() - t0;
        ra[k] = t1[k] / t2[k];
    }
    size_t ok = 0;
    for (size_t i = 0; i < n; i++)
        ok += r[i].status == FPEG_STATUS_OK;
    double m1 = median(t1, reps), m2 = median(t2, reps), mr = median(ra, reps);
    printf("\n### 4. Thread speed-up, fpeg_run_batch on %zu otto cases "
           "(design4d spread, %zu ok), %d reps, medians\n\n",
           n, ok, reps);
    printf("| threads | time [s] | cases/s |\n|---|---:|---:|\n");
    printf("| 1 | %.3f | %.4g |\n| 2 | %.3f | %.4g |\n", m1, (double)n / m1, m2,
           (double)n / m2);
    printf("\nSpeed-up 2/1 threads: %.2f (ratio of medians), median of "
           "per-rep ratios %.2f.\n",
           m1 / m2, mr);
    free(t1);
    free(t2);
    free(ra);
    free(c);
    free(r);
}

/* --------------------------------------------- 5. transcendental floor */

/* Exactly the vector calls of one RK4 step per lane, over 8 lanes, in the
 * kernel's clone set.  The kernel evaluates the rhs 4 times per step (k2,
 * k3, k4 and the step end, which is the next step's k1), each with 2 log +
 * 2 exp: 8 log + 8 exp (objdump: 16 _ZGVeN8v_ calls in step_gas's
 * AVX-512 clone).  FLOOR_EVALS = 5 gives the 10 + 10 of a non-FSAL count. */
#ifndef FLOOR_EVALS
#define FLOOR_EVALS 4
#endif
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&         \
    !defined(__SANITIZE_ADDRESS__)
#define BENCH_CLONES                                                           \
    __attribute__((                                                            \
        target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define BENCH_CLONES
#endif

BENCH_CLONES static void floor_loop(double *restrict x, double *restrict acc,
                                    long iters)
{
    for (long it = 0; it < iters; it++) {
#pragma omp simd
        for (int l = 0; l < FPEG_LANES; l++) {
            double xl = x[l], a = acc[l];
            for (int e = 0; e < FLOOR_EVALS; e++) {
                double u = log(1.0 + xl) + log(1.0 - xl);
                a += exp(1.3 * u) + exp(-1.3 * u);
                xl = 0.5 * xl + 1e-3 * a * 1e-9;
            }
            x[l] = xl;
            acc[l] = a;
        }
    }
}

static void bench_floor(int reps)
{
    double x[FPEG_LANES], acc[FPEG_LANES],
        *tt = malloc((size_t)reps * sizeof *tt);
    long iters = 2000000;
    for (int k = 0; k < reps; k++) {
        for (int l = 0; l < FPEG_LANES; l++) {
            x[l] = 0.1 + 0.05 * l;
            acc[l] = 0.0;
        }
        double t0 = now();
        floor_loop(x, acc, iters);
        tt[k] = (now() - t0) / ((double)iters * FPEG_LANES);
    }
    double fl = median(tt, reps) * 1e9;
    if (g_kernel_ns_per_lane_step <= 0.0) {
        /* kernel time per lane-step, as in measurement 1 (a) */
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        size_t n = 400;
        fpeg_params *c = make_cases(n);
        double *ka = malloc((size_t)reps * sizeof *ka);
        for (int k = 0; k < reps; k++) {
            double t0 = now();
            double st = lanes_run(&in, c, n, NULL);
            ka[k] = (now() - t0) / st * 1e9;
        }
        g_kernel_ns_per_lane_step = median(ka, reps);
        free(ka);
        free(c);
    }
    double kn = g_kernel_ns_per_lane_step;
    printf("\n### 5. Transcendental floor (%d reps, medians; sink %g)\n\n",
           reps, acc[0]);
    printf("| quantity | ns per lane-step |\n|---|---:|\n");
    printf("| %d log + %d exp (%d rhs evaluations), omp simd over 8 lanes "
           "(libmvec) | %.2f |\n",
           2 * FLOOR_EVALS, 2 * FLOOR_EVALS, FLOOR_EVALS, fl);
    printf("| lane engine, all-in (measurement 1 a) | %.2f |\n", kn);
    printf("\nFloor fraction of the kernel's time: %.0f%%.\n", 100.0 * fl / kn);
    free(tt);
}

/* --------------------------------------------------- 6. million cases */

static void bench_million(int reps, size_t n)
{
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_params *c = make_cases(n);
    fpeg_result *r = malloc(n * sizeof *r);
    if (!r) {
        fprintf(stderr, "bench_speed: out of memory\n");
        exit(1);
    }
    double *tt = malloc((size_t)reps * sizeof *tt);
    for (int k = 0; k < reps; k++) {
        double t0 = now();
        fpeg_run_batch(FPEG_MODEL_OTTO, &in, c, r, n, 2);
        tt[k] = now() - t0;
        fprintf(stderr, "million rep %d: %.2f s\n", k, tt[k]);
    }
    size_t ok = 0;
    for (size_t i = 0; i < n; i++)
        ok += r[i].status == FPEG_STATUS_OK;
    double m = median(tt, reps);
    printf("\n### 6. %zu otto cases (design4d spread, %zu ok), 2 threads, "
           "%d rep(s)\n\n",
           n, ok, reps);
    printf("| cases | threads | time [s] (median) | cases/s "
           "|\n|---:|---:|---:|---:|\n");
    printf("| %zu | 2 | %.2f | %.4g |\n", n, m, (double)n / m);
    free(tt);
    free(c);
    free(r);
}

/* ---------------------------------------------------------------- main */

int main(int argc, char **argv)
{
    const char *only = "all";
    int reps = 5, million_reps = 1;
    size_t ncases = 400, ngsl = 40, nconv = 1000, nthreads = 20000,
           nmillion = 1000000;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--cases-per-second")) {
            /* fpeg's converged rate for bench_scipy.py, one line */
            fpeg_integrator in;
            fpeg_integrator_default(&in);
            size_t n = v ? (size_t)atol(v) : 1000;
            fpeg_params *c = make_ok_cases(n);
            fpeg_result *r = malloc(n * sizeof *r);
            double *t = malloc((size_t)reps * sizeof *t);
            for (int k = 0; k < reps; k++) {
                double t0 = now();
                fpeg_run_batch(FPEG_MODEL_OTTO, &in, c, r, n, 1);
                t[k] = (double)n / (now() - t0);
            }
            printf("%.6g\n", median(t, reps));
            return 0;
        }
        if (!v) {
            fprintf(stderr, "bench_speed: %s needs a value\n", a);
            return 2;
        }
        if (!strcmp(a, "--only"))
            only = v;
        else if (!strcmp(a, "--reps"))
            reps = atoi(v);
        else if (!strcmp(a, "--cases"))
            ncases = (size_t)atol(v);
        else if (!strcmp(a, "--conv-cases"))
            nconv = (size_t)atol(v);
        else if (!strcmp(a, "--gsl-cases"))
            ngsl = (size_t)atol(v);
        else if (!strcmp(a, "--thread-cases"))
            nthreads = (size_t)atol(v);
        else if (!strcmp(a, "--million"))
            nmillion = (size_t)atol(v);
        else if (!strcmp(a, "--million-reps"))
            million_reps = atoi(v);
        else {
            fprintf(stderr, "bench_speed: unknown option '%s'\n", a);
            return 2;
        }
        i++;
    }
    if (reps < 1)
        reps = 1;
    /* for its own gsl_odeiv2 comparison; the library needs no set-up */
    gsl_set_error_handler_off();
    printf("## bench_speed (fpeg %s, %s)\n", fpeg_version(),
           fpeg_git_describe());
    int all = !strcmp(only, "all");
    if (all || !strcmp(only, "kernel"))
        bench_kernel(reps, ncases);
    if (all || !strcmp(only, "converged"))
        bench_converged(reps, nconv, ngsl);
    if (all || !strcmp(only, "threads"))
        bench_threads(reps, nthreads);
    if (all || !strcmp(only, "floor"))
        bench_floor(reps);
    if (all || !strcmp(only, "million"))
        bench_million(million_reps, nmillion);
    return 0;
}
