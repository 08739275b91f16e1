/* The model x property matrix of the core engine: closed forms, energy
 * balance, convergence order (with and without the turning-point split),
 * the firing rule, the statuses, small-amplitude agreement with the linear
 * theory, and the paper's prototype figures. */
#define _DEFAULT_SOURCE

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fpeg/engine.h"
#include "testutil.h"

static void proto(fpeg_params *p)
{
    fpeg_params_default(p);
}

static fpeg_result run(fpeg_model m, const fpeg_params *p, int steps)
{
    fpeg_integrator in;
    fpeg_result r;
    fpeg_integrator_default(&in);
    if (steps > 0)
        in.steps_per_cycle = steps;
    fpeg_run_case(m, &in, p, &r);
    return r;
}

/* ---------------------------------------------------------------- linear */

typedef struct {
    double t_last_peak, x_last_peak, t_prev;
    double xmax_late, t_from;
} peak_rec;

static int rec_peaks(void *user, const double row[5])
{
    peak_rec *pr = user;
    /* turning points are step ends with v exactly 0 */
    if (row[2] == 0.0 && row[1] > 0.0) {
        pr->t_last_peak = row[0];
        pr->x_last_peak = row[1];
    }
    if (row[0] > pr->t_from && row[1] > pr->xmax_late)
        pr->xmax_late = row[1];
    return 0;
}

static void test_linear_integrated(void)
{
    /* High-entropy case, off resonance so the phase is not pi/2. */
    fpeg_params p;
    fpeg_derived d;
    proto(&p);
    p.load = 287.3;
    p.f_drive = 14.385;
    p.eta_comb = 0.6;
    fpeg_params_resolve(&p, NULL, 0);
    fpeg_derived_compute(&p, &d);
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    in.steps_per_cycle = 400;
    in.rtol = 1e-12;
    peak_rec pr = {0};
    pr.t_from = 1e30;
    fpeg_result r;
    fpeg_run_case_traced(FPEG_MODEL_LINEAR, &in, &p, &r, rec_peaks, &pr);
    CHECK(r.status == FPEG_STATUS_OK, "linear status %s",
          fpeg_status_str(r.status));
    /* closed-form outputs */
    CHECK_REL(r.v[FPEG_OUT_amplitude], d.x_lin, 1e-15);
    CHECK_REL(r.v[FPEG_OUT_f], 14.385, 1e-15);
    /* the integrated steady state: the last turning point is at +X ... */
    CHECK_REL(pr.x_last_peak, d.x_lin, 1e-8);
    /* ... at the phase of X sin(w t - phi): w t - phi = pi/2 mod 2 pi */
    double w = 2.0 * M_PI * d.f_drive;
    double ph = fmod(w * pr.t_last_peak - d.phase_lin - M_PI / 2, 2 * M_PI);
    if (ph > M_PI)
        ph -= 2 * M_PI;
    CHECK(fabs(ph) < 1e-7, "phase error %.3g rad (phi = %.6f)", ph,
          d.phase_lin);
    CHECK(r.v[FPEG_OUT_cycles] >= 3, "cycles %g", r.v[FPEG_OUT_cycles]);
    CHECK(isnan(r.v[FPEG_OUT_p_max]), "linear p_max must be NaN");
    /* power = c_mag w^2 X^2 / 2 */
    CHECK_REL(r.v[FPEG_OUT_power], 0.5 * p.load * w * w * d.x_lin * d.x_lin,
              1e-14);
}

static void test_linear_prototype(void)
{
    fpeg_params p;
    proto(&p);
    fpeg_result r = run(FPEG_MODEL_LINEAR, &p, 0);
    CHECK(r.status == FPEG_STATUS_OK, "status %s", fpeg_status_str(r.status));
    CHECK(fabs(r.v[FPEG_OUT_f_n] - 16.83) < 0.005, "f_n %g", r.v[FPEG_OUT_f_n]);
    CHECK(fabs(r.v[FPEG_OUT_f_air] - 9.09) < 0.005, "f_air %g",
          r.v[FPEG_OUT_f_air]);
    CHECK(fabs(r.v[FPEG_OUT_f_d] - 15.61) < 0.005, "f_d %g", r.v[FPEG_OUT_f_d]);
    CHECK(fabs(r.v[FPEG_OUT_amplitude] - 0.0325) < 0.00005, "X %g",
          r.v[FPEG_OUT_amplitude]);
    CHECK(fabs(r.v[FPEG_OUT_dp_comb] - 13.8e6) < 0.05e6, "dp %g",
          r.v[FPEG_OUT_dp_comb]);
    CHECK(fabs(r.v[FPEG_OUT_q_comb] - 268.5) < 0.05, "Q %g",
          r.v[FPEG_OUT_q_comb]);
    CHECK_REL(r.v[FPEG_OUT_gap], 0.035 - r.v[FPEG_OUT_amplitude], 1e-15);

    /* the closed form decides the status: an amplitude past the collision
     * limit is a collision, and the numbers stay the closed form's */
    p.load = 150.0;
    r = run(FPEG_MODEL_LINEAR, &p, 0);
    CHECK(r.status == FPEG_STATUS_COLLISION && r.v[FPEG_OUT_gap] < 0.0005,
          "linear light load: status %s gap %g", fpeg_status_str(r.status),
          r.v[FPEG_OUT_gap]);
    fpeg_derived d;
    fpeg_params q = p;
    fpeg_params_resolve(&q, NULL, 0);
    fpeg_derived_compute(&q, &d);
    CHECK_REL(r.v[FPEG_OUT_amplitude], d.x_lin, 1e-15);
}

/* ---------------------------------------------------------- energy balance */

static void test_energy_balance(fpeg_model m)
{
    fpeg_params p;
    proto(&p);
    p.eta_comb = 0.4385;
    p.c_visc = 23.7;
    p.load = 412.5;
    /* The balance holds to the integration error and falls at fourth order:
     * 512 steps per cycle put it below 1e-8 (256, the default, ~1e-7 with
     * the pressures integrated as states). */
    fpeg_result r = run(m, &p, 512), r2 = run(m, &p, 256);
    CHECK(r.status == FPEG_STATUS_OK && r2.status == FPEG_STATUS_OK,
          "%s status %s", fpeg_model_str(m), fpeg_status_str(r.status));
    double diss = r.e_load + r.e_visc;
    CHECK(r.w_gas > 0.0, "%s: net gas work must be positive (%g)",
          fpeg_model_str(m), r.w_gas);
    CHECK(fpeg_test_rel(r.w_gas, diss) < 1e-8,
          "%s: energy balance: gas work %.12g J vs dissipation %.12g J (rel "
          "%.2e)",
          fpeg_model_str(m), r.w_gas, diss, fpeg_test_rel(r.w_gas, diss));
    double e2 = fpeg_test_rel(r2.w_gas, r2.e_load + r2.e_visc);
    CHECK(e2 > 10.0 * fpeg_test_rel(r.w_gas, diss),
          "%s: energy balance error must fall at fourth order (%.3g at 256 "
          "steps, %.3g at 512)",
          fpeg_model_str(m), e2, fpeg_test_rel(r.w_gas, diss));
    /* the load's share and the reported power agree */
    CHECK_REL(r.v[FPEG_OUT_power], r.e_load * r.v[FPEG_OUT_f], 1e-12);
    /* heat: two firings of Q per cycle */
    CHECK_REL(r.q_added, 2.0 * r.v[FPEG_OUT_q_comb], 1e-14);
    CHECK(r.w_gas < r.q_added, "%s: work %g exceeds heat %g", fpeg_model_str(m),
          r.w_gas, r.q_added);
}

/* ------------------------------------------------------- convergence order */

static double max_err(const fpeg_result *a, const fpeg_result *ref)
{
    static const int outs[] = {FPEG_OUT_f, FPEG_OUT_amplitude, FPEG_OUT_power};
    double e = 0.0;
    for (int i = 0; i < 3; i++) {
        double d = fpeg_test_rel(a->v[outs[i]], ref->v[outs[i]]);
        if (!(d <= e))
            e = d;
    }
    return e;
}

static void test_order(fpeg_model m, double eta, int time_transform)
{
    fpeg_params p;
    proto(&p);
    p.eta_comb = eta;
    p.load = 377.7;
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    in.time_transform = time_transform;
    in.adapt_steps = 0; /* the integrator's order, not the step policy's */
    in.rtol = 1e-13;
    fpeg_result ref, r1, r2;
    in.steps_per_cycle = 6400;
    fpeg_run_case(m, &in, &p, &ref);
    in.steps_per_cycle = 60;
    fpeg_run_case(m, &in, &p, &r1);
    in.steps_per_cycle = 120;
    fpeg_run_case(m, &in, &p, &r2);
    CHECK(ref.status == FPEG_STATUS_OK && r1.status == FPEG_STATUS_OK &&
              r2.status == FPEG_STATUS_OK,
          "statuses");
    static const int outs[] = {FPEG_OUT_f, FPEG_OUT_amplitude, FPEG_OUT_power};
    static const char *names[] = {"f", "amplitude", "power"};
    for (int i = 0; i < 3; i++) {
        double e1 = fabs(r1.v[outs[i]] - ref.v[outs[i]]);
        double e2 = fabs(r2.v[outs[i]] - ref.v[outs[i]]);
        CHECK(e1 / e2 >= 11.0,
              "%s tt=%d: halving the step reduced the error of %s only by %.2f "
              "(%.3g -> %.3g)",
              fpeg_model_str(m), time_transform, names[i], e1 / e2, e1, e2);
    }

    /* Without the turning-point split, a plain fixed step switches the
     * firing at the step end: the order collapses and the error stays
     * orders of magnitude above the split version's. */
    fpeg_integrator ns = in;
    const unsigned nosplit = FPEG_DIAG_NO_SPLIT;
    ns.accelerate = 0;
    ns.rtol = 1e-3;
    fpeg_result n1, n2, n3;
    ns.steps_per_cycle = 240;
    fpeg_run_case_diag(m, &ns, nosplit, &p, &n1, NULL, NULL);
    ns.steps_per_cycle = 480;
    fpeg_run_case_diag(m, &ns, nosplit, &p, &n2, NULL, NULL);
    ns.steps_per_cycle = 960;
    fpeg_run_case_diag(m, &ns, nosplit, &p, &n3, NULL, NULL);
    /* the split version at half the steps of each no-split run */
    fpeg_result s1 = r2, s2, s3;
    in.steps_per_cycle = 240;
    fpeg_run_case(m, &in, &p, &s2);
    in.steps_per_cycle = 480;
    fpeg_run_case(m, &in, &p, &s3);
    double e1 = max_err(&n1, &ref), e2 = max_err(&n2, &ref),
           e3 = max_err(&n3, &ref);
    CHECK(n1.status == FPEG_STATUS_OK && n2.status == FPEG_STATUS_OK &&
              n3.status == FPEG_STATUS_OK,
          "no-split statuses %s %s %s", fpeg_status_str(n1.status),
          fpeg_status_str(n2.status), fpeg_status_str(n3.status));
    CHECK(e1 > 100.0 * max_err(&s1, &ref) && e2 > 100.0 * max_err(&s2, &ref) &&
              e3 > 100.0 * max_err(&s3, &ref),
          "no split (N=240/480/960: %.3g %.3g %.3g) must stay 100x above the "
          "split at half the steps (%.3g %.3g %.3g)",
          e1, e2, e3, max_err(&s1, &ref), max_err(&s2, &ref),
          max_err(&s3, &ref));
    CHECK(e1 / e3 < 100.0,
          "no split: error fell %.3g -> %.3g over two halvings: order >= 3.3",
          e1, e3);
}

/* The default settings meet 1e-6 in f, amplitude, power and efficiency
 * across achieved compression ratios 1.5 to 25 (bench/RESULTS.md). */
static void test_default_accuracy(void)
{
    static const struct {
        double cr, eta;
    } cases[] = {{1.5, 0.1089}, {6, 0.4946}, {13, 0.6443}, {25, 0.7441}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        fpeg_params p;
        proto(&p);
        p.compression_ratio = cases[i].cr;
        p.eta_comb = cases[i].eta;
        p.min_clearance = 0.0;
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        fpeg_result r, ref;
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &r);
        in.steps_per_cycle = 8192;
        in.rtol = 1e-13;
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &ref);
        static const int outs[] = {FPEG_OUT_f, FPEG_OUT_amplitude,
                                   FPEG_OUT_power, FPEG_OUT_efficiency};
        CHECK(fabs(ref.v[FPEG_OUT_cr_eff] - cases[i].cr) < 0.05 * cases[i].cr,
              "cr_eff %g, wanted about %g", ref.v[FPEG_OUT_cr_eff],
              cases[i].cr);
        for (int k = 0; k < 4; k++)
            CHECK(fpeg_test_rel(r.v[outs[k]], ref.v[outs[k]]) < 1e-6,
                  "cr_eff %g: %s off by %.3g at default settings", cases[i].cr,
                  fpeg_output_info_get(outs[k])->name,
                  fpeg_test_rel(r.v[outs[k]], ref.v[outs[k]]));
    }
}

/* Heavy damping (zeta > 1): most of a cycle is a slow creep into the
 * turning point; the default still meets 1e-6 (and the engine has a real
 * limit cycle there when started low enough, found by an independent
 * implementation of MODEL.md). */
static void test_heavy_damping_accuracy(void)
{
    static const struct {
        double load, x0;
    } cases[] = {{1200.0, NAN}, {1500.0, 0.0237}};
    for (size_t i = 0; i < 2; i++) {
        fpeg_params p;
        proto(&p);
        p.load = cases[i].load;
        p.x0 = cases[i].x0;
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        fpeg_result r, ref;
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &r);
        in.steps_per_cycle = 8192;
        in.rtol = 1e-12;
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &ref);
        CHECK(r.status == FPEG_STATUS_OK && ref.status == FPEG_STATUS_OK &&
                  r.v[FPEG_OUT_zeta] > 1.0,
              "load %g: status %s, zeta %g", cases[i].load,
              fpeg_status_str(r.status), r.v[FPEG_OUT_zeta]);
        static const int outs[] = {FPEG_OUT_f, FPEG_OUT_amplitude,
                                   FPEG_OUT_power, FPEG_OUT_efficiency,
                                   FPEG_OUT_v_max};
        for (int k = 0; k < 5; k++)
            CHECK(fpeg_test_rel(r.v[outs[k]], ref.v[outs[k]]) < 1e-6,
                  "zeta %.3f: %s off by %.3g at default settings",
                  r.v[FPEG_OUT_zeta], fpeg_output_info_get(outs[k])->name,
                  fpeg_test_rel(r.v[outs[k]], ref.v[outs[k]]));
    }
}

/* ------------------------------------------------------------ firing rule */

static void test_firing_rule(void)
{
    fpeg_params p;
    proto(&p);
    p.eta_comb = 0.5;
    fpeg_result r = run(FPEG_MODEL_IDEAL, &p, 0);
    CHECK(r.status == FPEG_STATUS_OK && r.w_gas > 0.0,
          "expanding-cylinder firing: status %s, net work %g",
          fpeg_status_str(r.status), r.w_gas);
    CHECK(r.v[FPEG_OUT_power] > 100.0, "power %g", r.v[FPEG_OUT_power]);

    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_result rp;
    fpeg_run_case_diag(FPEG_MODEL_IDEAL, &in, FPEG_DIAG_PAPER_SIGN, &p, &rp,
                       NULL, NULL);
    CHECK(rp.status == FPEG_STATUS_STALLED,
          "paper's Eq. 4-5 sign: status %s, expected stalled",
          fpeg_status_str(rp.status));
    CHECK(rp.v[FPEG_OUT_cycles] < 5, "paper sign lasted %g cycles",
          rp.v[FPEG_OUT_cycles]);
}

/* --------------------------------------------------- prototype statuses */

static void test_prototype_otto(void)
{
    fpeg_params p;
    proto(&p);
    fpeg_result r = run(FPEG_MODEL_OTTO, &p, 0);
    CHECK(r.status == FPEG_STATUS_COLLISION, "full fuelling: %s",
          fpeg_status_str(r.status));
    p.min_clearance = 0.0;
    r = run(FPEG_MODEL_OTTO, &p, 0);
    CHECK(r.status == FPEG_STATUS_OK && r.v[FPEG_OUT_gap] < 0.0002 &&
              r.v[FPEG_OUT_gap] > 0.0,
          "full fuelling without the limit: status %s, gap %g (within 0.2 mm)",
          fpeg_status_str(r.status), r.v[FPEG_OUT_gap]);

    proto(&p);
    p.load = 1500.0;
    r = run(FPEG_MODEL_OTTO, &p, 0);
    CHECK(r.status == FPEG_STATUS_STALLED, "heavy load: %s",
          fpeg_status_str(r.status));
    CHECK(isnan(r.v[FPEG_OUT_power]), "stalled power must be NaN");
    CHECK(isfinite(r.v[FPEG_OUT_f_n]), "closed forms are kept");

    proto(&p);
    p.eta_comb = 0.5;
    r = run(FPEG_MODEL_OTTO, &p, 0);
    CHECK(r.status == FPEG_STATUS_OK, "half fuelling: %s",
          fpeg_status_str(r.status));
    CHECK(fabs(r.v[FPEG_OUT_f] - 21.4) < 0.05, "half fuelling f = %g Hz",
          r.v[FPEG_OUT_f]);
    CHECK(fabs(r.v[FPEG_OUT_amplitude] - 0.0293) < 0.00005,
          "half fuelling amplitude = %g m", r.v[FPEG_OUT_amplitude]);
    /* symmetric limit cycle */
    CHECK_REL(r.v[FPEG_OUT_x_tdc_r], -r.v[FPEG_OUT_x_tdc_l], 1e-9);
    CHECK_REL(r.v[FPEG_OUT_cr_eff], 0.035 / (0.035 - r.v[FPEG_OUT_x_tdc_r]),
              1e-15);
    CHECK_REL(r.v[FPEG_OUT_efficiency],
              r.v[FPEG_OUT_power] /
                  (2 * r.v[FPEG_OUT_f] * r.v[FPEG_OUT_q_comb]),
              1e-15);
    /* p_max: the fired cylinder at the turning point, closed form */
    double lt = 0.035 - r.v[FPEG_OUT_x_tdc_r], ls = 0.035, g = 1.3;
    double area = M_PI * 0.0525 * 0.0525 / 4.0;
    double pm = 101325.0 * pow(ls / lt, g) +
                (g - 1.0) * r.v[FPEG_OUT_q_comb] / (area * lt);
    CHECK_REL(r.v[FPEG_OUT_p_max], pm, 1e-9);
}

/* v_max: the peak speed located inside the step agrees with a fine run. */
static void test_vmax(void)
{
    fpeg_params p;
    proto(&p);
    p.eta_comb = 0.45;
    fpeg_result a = run(FPEG_MODEL_OTTO, &p, 200);
    fpeg_result b = run(FPEG_MODEL_OTTO, &p, 3200);
    CHECK_REL(a.v[FPEG_OUT_v_max], b.v[FPEG_OUT_v_max], 1e-6);
}

/* --------------------------------------------- small amplitude, light load */

static void test_small_amplitude(void)
{
    fpeg_params p;
    proto(&p);
    p.eta_comb = 0.002;
    p.load = 60.0;
    fpeg_result r = run(FPEG_MODEL_IDEAL, &p, 0);
    fpeg_result lin = run(FPEG_MODEL_LINEAR, &p, 0);
    CHECK(r.status == FPEG_STATUS_OK, "status %s", fpeg_status_str(r.status));
    CHECK(fpeg_test_rel(r.v[FPEG_OUT_f], r.v[FPEG_OUT_f_d]) < 1e-3,
          "f = %g vs f_d = %g", r.v[FPEG_OUT_f], r.v[FPEG_OUT_f_d]);
    CHECK(fpeg_test_rel(r.v[FPEG_OUT_f], r.v[FPEG_OUT_f_n]) > 3e-3,
          "f = %g should differ from f_n = %g", r.v[FPEG_OUT_f],
          r.v[FPEG_OUT_f_n]);
    CHECK(fpeg_test_rel(r.v[FPEG_OUT_amplitude], lin.v[FPEG_OUT_amplitude]) <
              1e-2,
          "amplitude %g vs linear X %g", r.v[FPEG_OUT_amplitude],
          lin.v[FPEG_OUT_amplitude]);
    CHECK(fabs(r.v[FPEG_OUT_amplitude] - 0.0008) < 0.0001, "about 0.8 mm: %g",
          r.v[FPEG_OUT_amplitude]);
}

/* ------------------------------------------------ acceleration agreement */

static void test_acceleration(fpeg_model m, double eta, double load)
{
    fpeg_params p;
    proto(&p);
    p.eta_comb = eta;
    p.load = load;
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_result a, b;
    fpeg_run_case(m, &in, &p, &a);
    in.accelerate = 0;
    in.max_cycles = 5000;
    fpeg_run_case(m, &in, &p, &b);
    CHECK(a.status == FPEG_STATUS_OK && b.status == FPEG_STATUS_OK, "statuses");
    static const int outs[] = {
        FPEG_OUT_f,     FPEG_OUT_amplitude, FPEG_OUT_power, FPEG_OUT_efficiency,
        FPEG_OUT_p_max, FPEG_OUT_v_max,     FPEG_OUT_gap};
    for (size_t i = 0; i < sizeof outs / sizeof *outs; i++)
        CHECK(fpeg_test_rel(a.v[outs[i]], b.v[outs[i]]) < 1e-9,
              "%s: accelerated %s = %.15g vs transient %.15g",
              fpeg_model_str(m), fpeg_output_info_get(outs[i])->name,
              a.v[outs[i]], b.v[outs[i]]);
    CHECK(a.v[FPEG_OUT_cycles] < b.v[FPEG_OUT_cycles],
          "%s: accelerated %g cycles vs %g", fpeg_model_str(m),
          a.v[FPEG_OUT_cycles], b.v[FPEG_OUT_cycles]);
    printf("%s: limit cycle in %g cycles accelerated, %g waiting for the "
           "transient\n",
           fpeg_model_str(m), a.v[FPEG_OUT_cycles], b.v[FPEG_OUT_cycles]);
}

/* The secant on the return map, its one-cycle convergence test and the
 * interpolation of the last two cycles: the default answer equals the one
 * iterated to rtol 1e-13 (where neither shortcut applies before the defect
 * is at rounding level), within 1e-9 in every smooth output and the peaks,
 * across models and a high compression; it takes at most 6 cycles here; and
 * a case that cannot converge in the cycles allowed still says so. */
static void test_limit_cycle_secant(void)
{
    static const struct {
        fpeg_model m;
        double eta, load, p0, stroke, mass;
    } cases[] = {{FPEG_MODEL_OTTO, 0.5, 395.0, 101325.0, 0.035, 5.0},
                 /* cr_eff 40: a gap of 1 mm */
                 {FPEG_MODEL_OTTO, 0.5, 300.0, 185000.0, 0.040, 3.8333},
                 {FPEG_MODEL_IDEAL, 0.4385, 412.5, 101325.0, 0.035, 5.0},
                 {FPEG_MODEL_REALGAS, 0.5, 395.0, 101325.0, 0.035, 5.0},
                 {FPEG_MODEL_REALGAS, 0.7, 512.3, 143000.0, 0.0373, 4.2}};
    static const int outs[] = {FPEG_OUT_f,      FPEG_OUT_amplitude,
                               FPEG_OUT_x_tdc_l, FPEG_OUT_power,
                               FPEG_OUT_efficiency, FPEG_OUT_p_max,
                               FPEG_OUT_v_max,  FPEG_OUT_gap};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        fpeg_params p;
        proto(&p);
        p.eta_comb = cases[i].eta;
        p.load = cases[i].load;
        p.p_intake = cases[i].p0;
        p.stroke = cases[i].stroke;
        p.mass = cases[i].mass;
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        fpeg_result a, b;
        fpeg_run_case(cases[i].m, &in, &p, &a);
        in.rtol = 1e-13;
        fpeg_run_case(cases[i].m, &in, &p, &b);
        CHECK(a.status == FPEG_STATUS_OK && b.status == FPEG_STATUS_OK,
              "case %zu: statuses %s %s", i, fpeg_status_str(a.status),
              fpeg_status_str(b.status));
        for (size_t k = 0; k < sizeof outs / sizeof *outs; k++)
            CHECK(fpeg_test_rel(a.v[outs[k]], b.v[outs[k]]) < 1e-9,
                  "case %zu %s: %s = %.15g at rtol 1e-10, %.15g at 1e-13", i,
                  fpeg_model_str(cases[i].m),
                  fpeg_output_info_get(outs[k])->name, a.v[outs[k]],
                  b.v[outs[k]]);
        CHECK(fpeg_test_rel(a.w_gas, a.e_load + a.e_visc) < 1e-6,
              "case %zu: energy balance %.3g", i,
              fpeg_test_rel(a.w_gas, a.e_load + a.e_visc));
        CHECK(a.v[FPEG_OUT_cycles] <= 6 &&
                  a.v[FPEG_OUT_cycles] <= b.v[FPEG_OUT_cycles],
              "case %zu: %g cycles (rtol 1e-13: %g)", i, a.v[FPEG_OUT_cycles],
              b.v[FPEG_OUT_cycles]);
        in.rtol = 1e-10;
        in.max_cycles = 3;
        fpeg_run_case(cases[i].m, &in, &p, &a);
        CHECK(a.status == FPEG_STATUS_NOT_CONVERGED,
              "case %zu: 3 cycles allowed: status %s", i,
              fpeg_status_str(a.status));
    }
}

/* Found by an independent review: a start that first swings right, a step
 * through the head, a steady but collapsed amplitude, and the convergence
 * test of a lightly damped or small engine at a loose tolerance. */
static void test_limit_cycle_edges(void)
{
    fpeg_params p;
    fpeg_integrator in;
    fpeg_result a, b;
    fpeg_integrator_default(&in);
    /* x0 left of centre: the first turning point is a right one, before
     * any left one; the limit cycle is the prototype's */
    proto(&p);
    p.eta_comb = 0.5;
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &a);
    p.x0 = -0.025;
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &b);
    CHECK(a.status == FPEG_STATUS_OK && b.status == FPEG_STATUS_OK,
          "x0 -25 mm: status %s", fpeg_status_str(b.status));
    CHECK(fpeg_test_rel(a.v[FPEG_OUT_f], b.v[FPEG_OUT_f]) < 1e-8 &&
              fpeg_test_rel(a.v[FPEG_OUT_power], b.v[FPEG_OUT_power]) < 1e-8,
          "x0 -25 mm: f %.12g vs %.12g", b.v[FPEG_OUT_f], a.v[FPEG_OUT_f]);
    /* 8 steps per cycle: a step through the head ends the case with a
     * status and no made-up numbers */
    proto(&p);
    p.eta_comb = 0.5;
    in.steps_per_cycle = 8;
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &a);
    CHECK((a.status == FPEG_STATUS_COLLISION ||
           a.status == FPEG_STATUS_NONFINITE) &&
              !(a.v[FPEG_OUT_gap] < 0.0) && a.v[FPEG_OUT_t_conv] >= 0.0,
          "8 steps: status %s gap %g t_conv %g", fpeg_status_str(a.status),
          a.v[FPEG_OUT_gap], a.v[FPEG_OUT_t_conv]);
    fpeg_integrator_default(&in);
    /* a cycle of 11 nm (dp_comb 1 Pa) is steady, but stalled */
    proto(&p);
    p.dp_comb = 1.0;
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &a);
    CHECK(a.status == FPEG_STATUS_STALLED, "dp_comb 1 Pa: status %s",
          fpeg_status_str(a.status));
    /* zeta 0.016, amplitude 1.7 mm, rtol 1e-6: the power still within
     * 1e-5 of the converged one (it was 9e-3 off when the test ignored the
     * amplitude and the contraction) */
    proto(&p);
    p.eta_comb = 0.0003;
    p.load = 9.0;
    in.rtol = 1e-6;
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &a);
    in.rtol = 1e-13;
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &b);
    CHECK(a.status == FPEG_STATUS_OK &&
              fpeg_test_rel(a.v[FPEG_OUT_power], b.v[FPEG_OUT_power]) < 1e-5,
          "light damping, rtol 1e-6: power %.12g vs %.12g",
          a.v[FPEG_OUT_power], b.v[FPEG_OUT_power]);
}

/* ------------------------------------------------ robustness: no crashes */

static void test_statuses_never_crash(void)
{
    /* A spread of hard cases must all return a status. */
    static const double etas[] = {0.0, 1e-6, 0.05, 0.7, 1.0};
    static const double loads[] = {0.0, 1.0, 395.0, 5000.0};
    static const double crs[] = {1.2, 13.0, 60.0};
    for (int m = FPEG_MODEL_LINEAR; m <= FPEG_MODEL_OTTO; m++)
        for (size_t a = 0; a < 5; a++)
            for (size_t b = 0; b < 4; b++)
                for (size_t c = 0; c < 3; c++) {
                    fpeg_params p;
                    proto(&p);
                    p.eta_comb = etas[a];
                    p.load = loads[b];
                    p.compression_ratio = crs[c];
                    fpeg_result r = run((fpeg_model)m, &p, 0);
                    CHECK(r.status >= FPEG_STATUS_OK &&
                              r.status < FPEG_STATUS_COUNT,
                          "status out of range");
                    if (r.status == FPEG_STATUS_OK && m != FPEG_MODEL_LINEAR)
                        CHECK(r.v[FPEG_OUT_gap] >= p.min_clearance,
                              "ok case with gap %g", r.v[FPEG_OUT_gap]);
                }
    /* extreme fuelling and damping: the rod slams into the head (time
     * would freeze in s), the step blows up, or the motion creeps: each
     * ends with a status (the run is bounded by the step guards) */
    static const struct {
        fpeg_model m;
        double q, cvis, mass;
        fpeg_status want;
    } hard[] = {{FPEG_MODEL_IDEAL, 1e30, 0, 5, FPEG_STATUS_COLLISION},
                {FPEG_MODEL_OTTO, 1e12, 0, 5, FPEG_STATUS_COLLISION},
                {FPEG_MODEL_REALGAS, 1e9, 0, 5, FPEG_STATUS_OUT_OF_RANGE},
                {FPEG_MODEL_OTTO, NAN, 3e5, 5, FPEG_STATUS_STALLED},
                {FPEG_MODEL_OTTO, NAN, 1e12, 5, FPEG_STATUS_STALLED},
                {FPEG_MODEL_REALGAS, NAN, 1e7, 5, FPEG_STATUS_STALLED},
                {FPEG_MODEL_OTTO, NAN, 0, 1e-9, FPEG_STATUS_STALLED}};
    for (size_t i = 0; i < sizeof hard / sizeof *hard; i++) {
        fpeg_params p;
        proto(&p);
        p.q_comb = hard[i].q;
        p.c_visc = hard[i].cvis;
        p.mass = hard[i].mass;
        fpeg_result r = run(hard[i].m, &p, 0);
        CHECK(r.status == hard[i].want,
              "hard case %zu (%s): status %s, expected %s", i,
              fpeg_model_str(hard[i].m), fpeg_status_str(r.status),
              fpeg_status_str(hard[i].want));
        CHECK(!(r.v[FPEG_OUT_t_conv] < 0.0), "hard case %zu: t_conv %g", i,
              r.v[FPEG_OUT_t_conv]);
    }
    fpeg_params bad;
    proto(&bad);
    bad.clearance = 0.04;
    fpeg_result r = run(FPEG_MODEL_OTTO, &bad, 0);
    CHECK(r.status == FPEG_STATUS_INVALID, "invalid input status %s",
          fpeg_status_str(r.status));
}

/* -------------------------------------- lanes: identical bits in any lane */

static void test_lane_independence(void)
{
    enum { N = 29 };
    fpeg_params cases[N];
    fpeg_result r1[N], r2[N], single;
    for (int i = 0; i < N; i++) {
        proto(&cases[i]);
        cases[i].eta_comb = 0.2 + 0.6 * i / (N - 1.0);
        cases[i].load = 250.0 + 17.0 * i;
        cases[i].mass = 4.0 + 0.1 * (i % 7);
    }
    cases[5].clearance = 0.1; /* invalid, mixed in */
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_run_batch(FPEG_MODEL_OTTO, &in, cases, r1, N, 1);
    fpeg_run_batch(FPEG_MODEL_OTTO, &in, cases, r2, N, 2);
    int same = 1;
    for (int i = 0; i < N; i++)
        same &= memcmp(r1[i].v, r2[i].v, sizeof r1[i].v) == 0 &&
                r1[i].status == r2[i].status;
    CHECK(same, "1 thread and 2 threads differ");
    for (int i = 0; i < N; i += 4) {
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &cases[i], &single);
        CHECK(memcmp(single.v, r1[i].v, sizeof single.v) == 0 &&
                  single.status == r1[i].status,
              "case %d alone differs from the batch", i);
    }
    CHECK(r1[5].status == FPEG_STATUS_INVALID, "invalid case status");
}

/* A lane's next case owes nothing to its previous one: cases that end while
 * they are loaded (x0 past the collision limit, a numerical breakdown at
 * once) and cases that run, loaded into a used lane, give exactly what they
 * give alone, every output and status (issue 14: t_conv once came from the
 * lane's previous case). */
static void test_lane_reuse(void)
{
    fpeg_params run, ends[3];
    proto(&run);
    run.eta_comb = 0.437;
    for (int k = 0; k < 3; k++)
        proto(&ends[k]);
    ends[0].x0 = 0.0349;          /* past stroke - min_clearance */
    ends[1].clearance = 0.0001;   /* clearance below min_clearance */
    ends[1].x0 = 0.0;
    ends[2].mass = 1e-30;         /* h = 1/(f_n N) underflows to 0 */
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    for (int model = FPEG_MODEL_IDEAL; model < FPEG_MODEL_COUNT; model++) {
        fpeg_lanes *L = fpeg_lanes_create((fpeg_model)model, &in);
        for (int k = 0; k < 3; k++) {
            fpeg_result a, b, alone;
            int64_t tag;
            /* run a case to its end in lane 0, then reuse the lane */
            fpeg_lanes_load(L, &run, 1);
            while (fpeg_lanes_step(L) == 0)
                ;
            fpeg_lanes_harvest(L, &tag, &a);
            fpeg_lanes_load(L, &ends[k], 2);
            while (fpeg_lanes_busy(L) && fpeg_lanes_step(L) == 0)
                ;
            fpeg_lanes_harvest(L, &tag, &b);
            fpeg_run_case((fpeg_model)model, &in, &ends[k], &alone);
            CHECK(memcmp(b.v, alone.v, sizeof b.v) == 0 &&
                      b.status == alone.status,
                  "%s case %d after a run: t_conv %g vs %g alone, status %s "
                  "vs %s",
                  fpeg_model_str((fpeg_model)model), k, b.v[FPEG_OUT_t_conv],
                  alone.v[FPEG_OUT_t_conv], fpeg_status_str(b.status),
                  fpeg_status_str(alone.status));
            /* and the running case after it */
            fpeg_lanes_load(L, &run, 3);
            while (fpeg_lanes_step(L) == 0)
                ;
            fpeg_lanes_harvest(L, &tag, &b);
            CHECK(memcmp(a.v, b.v, sizeof a.v) == 0 && a.status == b.status,
                  "%s: the running case differs after case %d",
                  fpeg_model_str((fpeg_model)model), k);
        }
        fpeg_lanes_destroy(L);
    }
}

int main(void)
{
    test_linear_prototype();
    test_linear_integrated();
    test_energy_balance(FPEG_MODEL_IDEAL);
    test_energy_balance(FPEG_MODEL_OTTO);
    test_order(FPEG_MODEL_IDEAL, 0.5, 1);
    test_order(FPEG_MODEL_OTTO, 0.5, 1);
    test_order(FPEG_MODEL_OTTO, 0.62, 0);
    test_default_accuracy();
    test_heavy_damping_accuracy();
    test_firing_rule();
    test_prototype_otto();
    test_vmax();
    test_small_amplitude();
    test_acceleration(FPEG_MODEL_IDEAL, 0.3, 300.0);
    test_acceleration(FPEG_MODEL_OTTO, 0.3817, 250.0);
    test_limit_cycle_secant();
    test_limit_cycle_edges();
    test_statuses_never_crash();
    test_lane_independence();
    test_lane_reuse();
    return fpeg_test_finish("test_models");
}
