/* The loss sub-models (MODEL.md "Losses and the generator circuit"): both
 * energy balances for every sub-model alone and all together, at fourth
 * order; the circuit without inductance is the damper; limits (a short
 * burn, a vanishing heat-transfer scale, no friction); losses lower the
 * efficiency as they should; batch identity; the choice parameters and
 * the model checks.  Run on realgas in both cv forms (cv(T) and constant,
 * the otto gas). */
#define _DEFAULT_SOURCE

#include <math.h>
#include <string.h>

#include "fpeg/engine.h"
#include "testutil.h"

static void base(fpeg_params *p)
{
    fpeg_params_default(p);
    p->eta_comb = 0.5;
    p->ignition_gap = 0.006;
}

typedef struct {
    const char *name;
    void (*set)(fpeg_params *p);
} sub_case;

static void set_hohenberg(fpeg_params *p)
{
    p->heat_transfer = FPEG_HEAT_TRANSFER_HOHENBERG;
}
static void set_constant(fpeg_params *p)
{
    p->heat_transfer = FPEG_HEAT_TRANSFER_CONSTANT;
    p->h_wall = 173.0;
}
static void set_wiebe(fpeg_params *p)
{
    p->combustion = FPEG_COMBUSTION_WIEBE;
}
static void set_friction(fpeg_params *p)
{
    p->f_coulomb = 73.5;
}
static void set_circuit(fpeg_params *p)
{
    p->generator = FPEG_GENERATOR_CIRCUIT;
}
static void set_coil(fpeg_params *p)
{
    p->generator = FPEG_GENERATOR_CIRCUIT;
    p->l_coil = 0.0123;
}
static void set_all(fpeg_params *p)
{
    set_wiebe(p);
    set_hohenberg(p);
    set_friction(p);
    set_coil(p);
    p->eta_comb = 0.8;
}

static const sub_case subs[] = {
    {"hohenberg", set_hohenberg},
    {"constant", set_constant},
    {"wiebe", set_wiebe},
    {"friction", set_friction},
    {"circuit", set_circuit},
    {"coil", set_coil},
    {"all", set_all},
};
#define NSUBS ((int)(sizeof subs / sizeof subs[0]))

/* The two balances' residuals relative to the fuel heat rate 2 f Q. */
static void balances(const fpeg_result *r, double *gas, double *rod)
{
    const double *v = r->v;
    double fuel = 2.0 * v[FPEG_OUT_f] * v[FPEG_OUT_q_comb];
    *gas = fabs(v[FPEG_OUT_p_indicated] + v[FPEG_OUT_p_wall] +
                v[FPEG_OUT_p_exhaust] - fuel) /
           fuel;
    *rod = fabs(v[FPEG_OUT_p_indicated] - v[FPEG_OUT_power] -
                v[FPEG_OUT_p_copper] - v[FPEG_OUT_p_friction]) /
           fuel;
}

static fpeg_status run(const fpeg_params *p, int constant_cv, int steps,
                       fpeg_result *r)
{
    fpeg_integrator in;
    fpeg_params q = *p;
    fpeg_integrator_default(&in);
    q.gamma_model = constant_cv ? FPEG_GAMMA_MODEL_CONSTANT : FPEG_GAMMA_MODEL_NASA;
    if (steps) {
        in.steps_per_cycle = steps;
        in.adapt_steps = 0;
    }
    return fpeg_run_case(FPEG_MODEL_REALGAS, &in, &q, r);
}

static void test_balances(void)
{
    for (int cv = 0; cv < 2; cv++)
        for (int k = 0; k < NSUBS; k++) {
            fpeg_params p;
            base(&p);
            subs[k].set(&p);
            fpeg_result r, a, b;
            double g, d, g1, d1, g2, d2;
            run(&p, cv, 0, &r);
            CHECK(r.status == FPEG_STATUS_OK, "%s cv%d: status %s",
                  subs[k].name, cv, fpeg_status_str(r.status));
            balances(&r, &g, &d);
            CHECK(g < 1e-6 && d < 1e-6,
                  "%s cv%d: balances gas %.3g rod %.3g of 2 f Q", subs[k].name,
                  cv, g, d);
            /* fourth order: halving the step divides them by ~16 (the
             * constant-cv gas; cv(T) of the NASA polynomials has a kink at
             * 1000 K, which a burn crosses with the temperature rising
             * fast: there the order drops, bench/RESULTS.md; and its
             * isentrope and energy solves leave a 1e-9 floor) */
            double want = cv ? 10.0 : 1.2, floor = cv ? 1e-11 : 2e-9;
            run(&p, cv, 200, &a);
            run(&p, cv, 400, &b);
            balances(&a, &g1, &d1);
            balances(&b, &g2, &d2);
            CHECK(a.status == FPEG_STATUS_OK && b.status == FPEG_STATUS_OK,
                  "%s cv%d: statuses", subs[k].name, cv);
            CHECK(g1 / g2 > want || g2 < floor, "%s cv%d: gas %.3g -> %.3g",
                  subs[k].name, cv, g1, g2);
            CHECK(d1 / d2 > want || d2 < floor, "%s cv%d: rod %.3g -> %.3g",
                  subs[k].name, cv, d1, d2);
        }
}

/* circuit with l_coil = 0 is the damper c_mag = k_e^2 / R; the load gets
 * the share r_load / R of its dissipation.  Like for like (both through
 * the loss kernels: a loss-free gas there is heat_transfer constant with
 * h_wall = 0, or with Hohenberg's heat loss) to 1e-9; against the
 * loss-free model's own kernel to its integration error (1e-8). */
static void test_circuit_is_damper(void)
{
    for (int form = 0; form < 3; form++) {
        fpeg_params c, d;
        base(&c);
        c.k_e = 87.3;
        c.r_coil = 2.35;
        c.r_load = 17.9;
        if (form == 1) {
            c.heat_transfer = FPEG_HEAT_TRANSFER_CONSTANT;
            c.h_wall = 0.0;
        } else if (form == 2) {
            set_hohenberg(&c);
        }
        d = c;
        c.generator = FPEG_GENERATOR_CIRCUIT;
        d.load = c.k_e * c.k_e / (c.r_coil + c.r_load);
        double tol = form == 0 ? 1e-8 : 1e-9;
        fpeg_result rc, rd;
        run(&c, 0, 0, &rc);
        run(&d, 0, 0, &rd);
        CHECK(rc.status == FPEG_STATUS_OK && rd.status == FPEG_STATUS_OK,
              "statuses");
        CHECK_REL(rc.v[FPEG_OUT_f], rd.v[FPEG_OUT_f], tol);
        CHECK_REL(rc.v[FPEG_OUT_amplitude], rd.v[FPEG_OUT_amplitude], tol);
        double share = c.r_load / (c.r_coil + c.r_load);
        CHECK_REL(rc.v[FPEG_OUT_power], share * rd.v[FPEG_OUT_power], tol);
        CHECK_REL(rc.v[FPEG_OUT_p_copper], (1.0 - share) * rd.v[FPEG_OUT_power],
                  tol);
        /* i = k_e v / R: the rms current from the dissipation, the peak
         * from the peak speed */
        double rt = c.r_coil + c.r_load;
        CHECK_REL(rc.v[FPEG_OUT_i_rms], sqrt(rd.v[FPEG_OUT_power] / rt), tol);
        CHECK_REL(rc.v[FPEG_OUT_i_peak], c.k_e * rd.v[FPEG_OUT_v_max] / rt,
                  tol);
        CHECK(isnan(rd.v[FPEG_OUT_i_rms]) && rd.v[FPEG_OUT_p_copper] == 0.0,
              "damper: no current, no copper loss");
    }
    /* the coil's inductance: l_coil -> 0 tends to the resistive circuit
     * (f: the difference falls at second order, the first-order lag
     * cancels between the half cycles) */
    fpeg_params c;
    base(&c);
    c.generator = FPEG_GENERATOR_CIRCUIT;
    fpeg_result r0, r;
    run(&c, 0, 0, &r0);
    double prev = 0.0;
    for (int k = 0; k < 4; k++) {
        c.l_coil = 0.016 / pow(2.0, k);
        run(&c, 0, 0, &r);
        double diff = fpeg_test_rel(r.v[FPEG_OUT_f], r0.v[FPEG_OUT_f]);
        CHECK(r.status == FPEG_STATUS_OK, "l_coil %g: %s", c.l_coil,
              fpeg_status_str(r.status));
        if (k > 0)
            CHECK(prev / diff > 2.5 && prev / diff < 6.0,
                  "l_coil %g: f difference %.3g -> %.3g", c.l_coil, prev, diff);
        prev = diff;
        CHECK(r.v[FPEG_OUT_i_rms] > 0.0 &&
                  r.v[FPEG_OUT_i_rms] <= r.v[FPEG_OUT_i_peak],
              "l_coil %g: i_rms %g i_peak %g", c.l_coil, r.v[FPEG_OUT_i_rms],
              r.v[FPEG_OUT_i_peak]);
    }
    /* a stiff coil (R / l_coil = 2e5 /s) stays stable: the step is capped */
    c.l_coil = 1e-4;
    run(&c, 0, 0, &r);
    CHECK(r.status == FPEG_STATUS_OK &&
              fpeg_test_rel(r.v[FPEG_OUT_power], r0.v[FPEG_OUT_power]) < 1e-2,
          "l_coil 0.1 mH: %s power %g vs %g", fpeg_status_str(r.status),
          r.v[FPEG_OUT_power], r0.v[FPEG_OUT_power]);
}

/* A burn of vanishing duration: the results converge (the release
 * becomes instantaneous at the spark), at first order in the duration;
 * all of Q is released. */
static void test_short_burn(void)
{
    fpeg_params p;
    base(&p);
    set_wiebe(&p);
    fpeg_result r[4];
    for (int k = 0; k < 4; k++) {
        p.burn_duration = 0.4e-3 / pow(2.0, k);
        run(&p, 1, 0, &r[k]);
        CHECK(r[k].status == FPEG_STATUS_OK, "D %g: %s", p.burn_duration,
              fpeg_status_str(r[k].status));
        CHECK_REL(r[k].v[FPEG_OUT_burn_fraction], 1.0, 1e-12);
    }
    /* f and gap converge at first order in the duration (power has its
     * maximum near here, so its differences are no clean sequence) */
    const int outs[] = {FPEG_OUT_f, FPEG_OUT_gap};
    for (int j = 0; j < 2; j++) {
        double d1 = fabs(r[1].v[outs[j]] - r[0].v[outs[j]]);
        double d2 = fabs(r[2].v[outs[j]] - r[1].v[outs[j]]);
        double d3 = fabs(r[3].v[outs[j]] - r[2].v[outs[j]]);
        CHECK(d1 / d2 > 1.6 && d2 / d3 > 1.6 && d1 / d2 < 2.6 && d2 / d3 < 2.6,
              "%s: differences %.3g %.3g %.3g",
              fpeg_output_info_get(outs[j])->name, d1, d2, d3);
    }
    /* the release is at the spark, 6 mm before the head: the turning point
     * lies just beyond it */
    CHECK(r[3].v[FPEG_OUT_gap] < p.ignition_gap &&
              r[3].v[FPEG_OUT_gap] > 0.95 * p.ignition_gap,
          "gap %g", r[3].v[FPEG_OUT_gap]);
}

/* ht_scale -> 0 tends to no heat transfer, p_wall in proportion */
static void test_vanishing_heat(void)
{
    fpeg_params p;
    base(&p);
    fpeg_result r0, r;
    run(&p, 0, 0, &r0);
    set_hohenberg(&p);
    double prev = 0.0, pw = 0.0;
    for (int k = 0; k < 3; k++) {
        p.ht_scale = 0.1 / pow(10.0, k);
        run(&p, 0, 0, &r);
        double d = fpeg_test_rel(r.v[FPEG_OUT_f], r0.v[FPEG_OUT_f]);
        if (k > 0) {
            CHECK(prev / d > 7.0, "ht_scale %g: f difference %.3g -> %.3g",
                  p.ht_scale, prev, d);
            CHECK(fabs(pw / r.v[FPEG_OUT_p_wall] - 10.0) < 1.0,
                  "ht_scale %g: p_wall %.4g -> %.4g", p.ht_scale, pw,
                  r.v[FPEG_OUT_p_wall]);
        }
        prev = d;
        pw = r.v[FPEG_OUT_p_wall];
    }
}

/* f_coulomb = 0 is no friction, bit for bit; friction lowers the power
 * by about f_coulomb mean|v| */
static void test_friction(void)
{
    fpeg_params p, q;
    base(&p);
    set_hohenberg(&p);
    q = p;
    q.f_coulomb = 0.0;
    fpeg_result a, b;
    run(&p, 0, 0, &a);
    run(&q, 0, 0, &b);
    CHECK(!memcmp(a.v, b.v, sizeof a.v), "f_coulomb = 0 differs");
    CHECK(b.v[FPEG_OUT_p_friction] == 0.0, "p_friction %g",
          b.v[FPEG_OUT_p_friction]);
    base(&q);
    q.f_coulomb = 0.0;
    base(&p);
    run(&p, 0, 0, &a);
    run(&q, 0, 0, &b);
    CHECK(!memcmp(a.v, b.v, sizeof a.v), "f_coulomb = 0 differs (no losses)");
    /* 60-100 N: MODEL.md's published range */
    base(&p);
    fpeg_result r0, r;
    run(&p, 0, 0, &r0);
    p.f_coulomb = 80.0;
    run(&p, 0, 0, &r);
    double pf = r.v[FPEG_OUT_p_friction];
    double dp = r0.v[FPEG_OUT_power] - r.v[FPEG_OUT_power];
    CHECK(r.status == FPEG_STATUS_OK && pf > 0.0, "status %s p_friction %g",
          fpeg_status_str(r.status), pf);
    /* The power falls by more than the friction's own dissipation: the
     * amplitude and so the compression drop too (about 3x at the
     * prototype; bench/RESULTS.md), while the rod balance holds. */
    CHECK(dp > pf && dp < 5.0 * pf, "power falls by %.4g W, friction %.4g W",
          dp, pf);
    /* p_friction = f_c mean|v| = f_c 4 amplitude f (two strokes a cycle) */
    CHECK_REL(pf, 80.0 * 4.0 * r.v[FPEG_OUT_amplitude] * r.v[FPEG_OUT_f], 1e-8);
    /* a rod that cannot beat friction at a turning point sticks */
    p.f_coulomb = 5e4;
    run(&p, 0, 0, &r);
    CHECK(r.status == FPEG_STATUS_STALLED, "f_coulomb 50 kN: %s",
          fpeg_status_str(r.status));
}

/* wall heat loses energy and efficiency; each loss lowers the
 * efficiency below the loss-free model's */
static void test_losses_cost(void)
{
    fpeg_params p;
    base(&p);
    fpeg_result r0, r;
    run(&p, 0, 0, &r0);
    for (int k = 0; k < NSUBS; k++) {
        if (!strcmp(subs[k].name, "wiebe") || !strcmp(subs[k].name, "all"))
            continue; /* a burn before TDC changes the cycle itself */
        base(&p);
        subs[k].set(&p);
        run(&p, 0, 0, &r);
        CHECK(r.v[FPEG_OUT_efficiency] < r0.v[FPEG_OUT_efficiency],
              "%s: efficiency %.4g not below %.4g", subs[k].name,
              r.v[FPEG_OUT_efficiency], r0.v[FPEG_OUT_efficiency]);
    }
    base(&p);
    set_hohenberg(&p);
    run(&p, 0, 0, &r);
    CHECK(r.v[FPEG_OUT_p_wall] > 0.05 * r.v[FPEG_OUT_p_indicated],
          "hohenberg: p_wall %g", r.v[FPEG_OUT_p_wall]);
    CHECK(r0.v[FPEG_OUT_p_wall] == 0.0 && r0.v[FPEG_OUT_burn_fraction] == 1.0,
          "loss-free: p_wall %g burn_fraction %g", r0.v[FPEG_OUT_p_wall],
          r0.v[FPEG_OUT_burn_fraction]);
}

/* wiebe: a burn longer than the cycle's half period can hold (the other
 * piston passes its spark position while it runs) ends the case as
 * invalid; a spark position the piston never reaches misfires and the case
 * stalls */
static void test_burn_limits(void)
{
    fpeg_params p;
    base(&p);
    set_wiebe(&p);
    p.eta_comb = 0.9;
    p.ignition_gap = 0.010;
    p.burn_duration = 0.015;
    fpeg_result r;
    run(&p, 1, 0, &r);
    CHECK(r.status == FPEG_STATUS_OK && r.v[FPEG_OUT_burn_fraction] == 1.0,
          "15 ms burn: %s burn_fraction %g", fpeg_status_str(r.status),
          r.v[FPEG_OUT_burn_fraction]);
    double g, d;
    balances(&r, &g, &d);
    CHECK(g < 1e-6 && d < 1e-6, "15 ms burn: balances %.3g %.3g", g, d);
    p.burn_duration = 0.030;
    run(&p, 1, 0, &r);
    CHECK(r.status == FPEG_STATUS_INVALID, "30 ms burn: %s",
          fpeg_status_str(r.status));
    base(&p);
    set_wiebe(&p);
    p.ignition_gap = 0.5e-3;
    run(&p, 1, 0, &r);
    CHECK(r.status == FPEG_STATUS_STALLED, "misfire: %s",
          fpeg_status_str(r.status));
}

/* mixed sub-models in one batch: 1 vs 2 threads and single runs agree
 * bit for bit */
static void test_batch_identity(void)
{
    enum { N = 21 };
    fpeg_params c[N];
    fpeg_result a[N], b[N];
    for (int i = 0; i < N; i++) {
        base(&c[i]);
        if (i % 3)
            subs[i % NSUBS].set(&c[i]);
        c[i].eta_comb += 0.01 * (i % 4);
    }
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    CHECK(fpeg_test_batch_1v2(FPEG_MODEL_REALGAS, &in, c, a, b, N),
          "1 vs 2 threads differ");
    for (int i = 0; i < N; i += 4) {
        fpeg_result s;
        fpeg_run_case(FPEG_MODEL_REALGAS, &in, &c[i], &s);
        CHECK(!memcmp(s.v, a[i].v, sizeof s.v), "case %d: single run differs",
              i);
        CHECK(a[i].status == FPEG_STATUS_OK, "case %d: %s", i,
              fpeg_status_str(a[i].status));
    }
}

/* choices by name, suggestions, and the model-level refusals */
static void test_inputs(void)
{
    double v = -1.0;
    char err[256];
    CHECK(fpeg_param_parse_value(FPEG_PARAM_COMBUSTION, "wiebe", &v, err,
                                 sizeof err) == 0 &&
              v == FPEG_COMBUSTION_WIEBE,
          "wiebe: %g", v);
    CHECK(fpeg_param_parse_value(FPEG_PARAM_HEAT_TRANSFER, "hohenburg", &v, err,
                                 sizeof err) == -1 &&
              strstr(err, "did you mean 'hohenberg'"),
          "suggestion: %s", err);
    CHECK(fpeg_param_parse_value(FPEG_PARAM_GENERATOR, "alternator", &v, err,
                                 sizeof err) == -1 &&
              strstr(err, "damper | circuit"),
          "list: %s", err);
    CHECK(fpeg_param_parse_value(FPEG_PARAM_R_COIL, "2.5 ohm", &v, err,
                                 sizeof err) == 0 &&
              v == 2.5,
          "2.5 ohm: %g", v);
    CHECK(fpeg_param_parse_value(FPEG_PARAM_L_COIL, "12 mH", &v, err,
                                 sizeof err) == 0 &&
              fabs(v - 0.012) < 1e-15,
          "12 mH: %g", v);
    CHECK(fpeg_param_parse_value(FPEG_PARAM_H_WALL, "0.5 kW/(m^2 K)", &v, err,
                                 sizeof err) == 0 &&
              v == 500.0,
          "h_wall: %g", v);
    CHECK(!strcmp(fpeg_param_choice_str(FPEG_PARAM_HEAT_TRANSFER, 2),
                  "constant") &&
              fpeg_param_choice_str(FPEG_PARAM_HEAT_TRANSFER, 3) == NULL &&
              fpeg_param_choice_str(FPEG_PARAM_BORE, 0) == NULL,
          "choice names");
    int n;
    CHECK(fpeg_param_choices(FPEG_PARAM_COMBUSTION, &n) && n == 2 &&
              fpeg_param_choices(FPEG_PARAM_MASS, &n) == NULL && n == 0,
          "choice lists");

    fpeg_params p;
    base(&p);
    set_wiebe(&p);
    CHECK(fpeg_model_check(FPEG_MODEL_LINEAR, &p, err, sizeof err) == -1 &&
              strstr(err, "combustion = wiebe") && strstr(err, "linear"),
          "linear: %s", err);
    CHECK(fpeg_model_check(FPEG_MODEL_IDEAL, &p, err, sizeof err) == -1 &&
              strstr(err, "ideal"),
          "ideal: %s", err);
    CHECK(fpeg_model_check(FPEG_MODEL_REALGAS, &p, err, sizeof err) == 0,
          "realgas: %s", err);
    base(&p);
    p.f_coulomb = 60.0;
    CHECK(fpeg_model_check(FPEG_MODEL_LINEAR, &p, err, sizeof err) == -1 &&
              strstr(err, "f_coulomb = 60 N"),
          "linear friction: %s", err);
    base(&p);
    set_wiebe(&p);
    p.burn_duration = 0.05;
    CHECK(fpeg_model_check(FPEG_MODEL_REALGAS, &p, err, sizeof err) == -1 &&
              strstr(err, "burn_duration"),
          "long burn: %s", err);
    base(&p);
    p.r_coil = -1.0;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == -1 &&
              strstr(err, "r_coil must not be negative"),
          "negative resistance: %s", err);
    base(&p);
    p.generator = FPEG_GENERATOR_CIRCUIT;
    p.r_coil = p.r_load = 0.0;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == -1 &&
              strstr(err, "r_coil + r_load"),
          "no resistance: %s", err);
    base(&p);
    p.combustion = 2.0;
    CHECK(fpeg_params_resolve(&p, err, sizeof err) == -1 &&
              strstr(err, "combustion"),
          "choice index: %s", err);
    /* a sub-model on linear or ideal in a batch ends invalid */
    base(&p);
    set_hohenberg(&p);
    const fpeg_model refuse[] = {FPEG_MODEL_LINEAR, FPEG_MODEL_IDEAL};
    for (int m = 0; m < 2; m++) {
        fpeg_result rr;
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        fpeg_run_batch(refuse[m], &in, &p, &rr, 1, 1);
        CHECK(rr.status == FPEG_STATUS_INVALID, "%s with hohenberg: %s",
              fpeg_model_str(refuse[m]), fpeg_status_str(rr.status));
    }
    /* an invalid case in a batch reads as invalid */
    fpeg_result r;
    base(&p);
    set_wiebe(&p);
    p.burn_duration = 0.05;
    run(&p, 0, 0, &r);
    CHECK(r.status == FPEG_STATUS_INVALID, "long burn runs: %s",
          fpeg_status_str(r.status));
}

/* otto's sub-models are the constant-cv gas of realgas: the same kernels
 * and hooks, so the same numbers bit for bit; every sub-model balances on
 * otto too; loss-free otto reports the energy outputs. */
static void test_otto(void)
{
    for (int k = 0; k < NSUBS; k++) {
        fpeg_params p;
        base(&p);
        subs[k].set(&p);
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        fpeg_result ro, rr;
        fpeg_run_case(FPEG_MODEL_OTTO, &in, &p, &ro);
        run(&p, 1, 0, &rr);
        CHECK(ro.status == FPEG_STATUS_OK, "otto %s: %s", subs[k].name,
              fpeg_status_str(ro.status));
        int same = 1;
        for (int i = 0; i < FPEG_OUT_COUNT; i++)
            if (i != FPEG_OUT_T_max && i != FPEG_OUT_gamma_eff &&
                memcmp(&ro.v[i], &rr.v[i], sizeof ro.v[i]))
                same = 0;
        CHECK(same, "otto %s differs from realgas constant cv", subs[k].name);
        double g, d;
        balances(&ro, &g, &d);
        CHECK(g < 1e-6 && d < 1e-6, "otto %s: balances %.3g %.3g", subs[k].name,
              g, d);
    }
    fpeg_params p;
    base(&p);
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    /* the polytropic gas's exhaust is 2 f Q - p_indicated by construction;
     * the engine's secant interpolation of the last two cycles then moves
     * f (and w_gas) by ~rtol after the model's outputs were taken */
    const fpeg_model models[] = {FPEG_MODEL_OTTO, FPEG_MODEL_IDEAL};
    for (int m = 0; m < 2; m++) {
        fpeg_result r;
        fpeg_run_case(models[m], &in, &p, &r);
        double g, d;
        balances(&r, &g, &d);
        CHECK(r.status == FPEG_STATUS_OK && g < 1e-9 && d < 1e-6 &&
                  r.v[FPEG_OUT_p_wall] == 0.0 &&
                  r.v[FPEG_OUT_p_copper] == 0.0 &&
                  r.v[FPEG_OUT_burn_fraction] == 1.0 &&
                  isnan(r.v[FPEG_OUT_i_rms]),
              "%s loss-free: balances %.3g %.3g", fpeg_model_str(models[m]), g,
              d);
    }
    fpeg_result r;
    fpeg_run_case(FPEG_MODEL_LINEAR, &in, &p, &r);
    CHECK_REL(r.v[FPEG_OUT_p_indicated],
              r.v[FPEG_OUT_power] + r.v[FPEG_OUT_p_friction], 1e-15);
    CHECK(isnan(r.v[FPEG_OUT_p_exhaust]) && isnan(r.v[FPEG_OUT_burn_fraction]),
          "linear: no gas");
}

int main(void)
{
    test_otto();
    test_balances();
    test_circuit_is_damper();
    test_short_burn();
    test_vanishing_heat();
    test_friction();
    test_losses_cost();
    test_burn_limits();
    test_batch_identity();
    test_inputs();
    return fpeg_test_finish("test_losses");
}
