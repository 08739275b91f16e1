/* The realgas model (MODEL.md item 4): with cp held constant it reproduces
 * otto, the difference shrinking at fourth order; energy balances; order;
 * the temperature-range status; T_max and gamma_eff. */
#define _DEFAULT_SOURCE

#include <math.h>
#include <string.h>

#include "fpeg/engine.h"
#include "fpeg/thermo.h"
#include "testutil.h"

static const int outs[] = {FPEG_OUT_f, FPEG_OUT_amplitude, FPEG_OUT_power,
                           FPEG_OUT_efficiency};

static void base(fpeg_params *p)
{
    fpeg_params_default(p);
    p->eta_comb = 0.4617;
    p->load = 402.5;
}

static void test_constant_cp_is_otto(void)
{
    fpeg_params p;
    base(&p);
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    p.gamma_model = FPEG_GAMMA_MODEL_CONSTANT;
    double d[3][4];
    const int steps[3] = {0, 512, 1024};
    for (int s = 0; s < 3; s++) {
        fpeg_integrator a = in, b;
        if (steps[s])
            a.steps_per_cycle = steps[s];
        b = a;
        fpeg_result rg, ot;
        fpeg_run_case(FPEG_MODEL_REALGAS, &a, &p, &rg);
        fpeg_run_case(FPEG_MODEL_OTTO, &b, &p, &ot);
        CHECK(rg.status == FPEG_STATUS_OK && ot.status == FPEG_STATUS_OK,
              "statuses %s %s", fpeg_status_str(rg.status),
              fpeg_status_str(ot.status));
        for (int k = 0; k < 4; k++)
            d[s][k] = fpeg_test_rel(rg.v[outs[k]], ot.v[outs[k]]);
        if (s == 0) {
            for (int k = 0; k < 4; k++)
                CHECK(d[0][k] < 1e-7,
                      "default settings: realgas(constant cp) "
                      "%s differs from otto by %.3g",
                      fpeg_output_info_get(outs[k])->name, d[0][k]);
            CHECK(fabs(rg.v[FPEG_OUT_gamma_eff] - p.gamma) < 1e-12,
                  "constant-cp gamma_eff %.15g", rg.v[FPEG_OUT_gamma_eff]);
        }
    }
    /* fourth order: 512 -> 1024 steps shrinks the difference ~16x */
    for (int k = 0; k < 4; k++)
        CHECK(d[1][k] / d[2][k] > 11.0, "%s: difference %.3g -> %.3g",
              fpeg_output_info_get(outs[k])->name, d[1][k], d[2][k]);
}

static void test_energy(void)
{
    fpeg_params p;
    base(&p);
    p.c_visc = 17.3;
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    in.steps_per_cycle = 400;
    fpeg_result r;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &p, &r);
    CHECK(r.status == FPEG_STATUS_OK, "status %s", fpeg_status_str(r.status));
    double q = r.q_added, w = r.w_gas, u = r.u_scav;
    CHECK_REL(q, 2.0 * r.v[FPEG_OUT_q_comb], 1e-14);
    CHECK(fpeg_test_rel(w + u, q) < 1e-8,
          "heat %.12g J vs work %.12g + scavenged %.12g (rel %.3g)", q, w, u,
          fpeg_test_rel(w + u, q));
    CHECK(fpeg_test_rel(w, r.e_load + r.e_visc) < 1e-8,
          "gas work %.12g vs dissipation %.12g", w, r.e_load + r.e_visc);
    CHECK(u > 0.0 && w > 0.0, "signs");
    /* real-gas outputs */
    CHECK(r.v[FPEG_OUT_T_max] > 1500.0 && r.v[FPEG_OUT_T_max] < 3500.0,
          "T_max %g", r.v[FPEG_OUT_T_max]);
    CHECK(r.v[FPEG_OUT_gamma_eff] > fpeg_air_gamma(r.v[FPEG_OUT_T_max]) &&
              r.v[FPEG_OUT_gamma_eff] < 1.4,
          "gamma_eff %g", r.v[FPEG_OUT_gamma_eff]);
}

static void test_order(void)
{
    fpeg_params p;
    base(&p);
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    in.adapt_steps = 0;
    in.rtol = 1e-13;
    fpeg_result ref, a, b;
    in.steps_per_cycle = 6400;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &p, &ref);
    in.steps_per_cycle = 60;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &p, &a);
    in.steps_per_cycle = 120;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &p, &b);
    for (int k = 0; k < 3; k++) {
        double e1 = fabs(a.v[outs[k]] - ref.v[outs[k]]);
        double e2 = fabs(b.v[outs[k]] - ref.v[outs[k]]);
        CHECK(e1 / e2 >= 11.0, "realgas %s: error %.3g -> %.3g (ratio %.2f)",
              fpeg_output_info_get(outs[k])->name, e1, e2, e1 / e2);
    }
    /* the default is accurate to 1e-6 */
    fpeg_integrator_default(&in);
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &p, &a);
    for (int k = 0; k < 4; k++)
        CHECK(fpeg_test_rel(a.v[outs[k]], ref.v[outs[k]]) < 1e-6,
              "default %s off by %.3g", fpeg_output_info_get(outs[k])->name,
              fpeg_test_rel(a.v[outs[k]], ref.v[outs[k]]));
}

static void test_temperature_range(void)
{
    /* enormous fuelling at high intake temperature: the firing would leave
     * the polynomials' 6000 K range */
    fpeg_params p;
    fpeg_params_default(&p);
    p.q_comb = 5000.0;
    p.min_clearance = 0.0;
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    fpeg_result r;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &p, &r);
    CHECK(r.status == FPEG_STATUS_OUT_OF_RANGE, "status %s",
          fpeg_status_str(r.status));
    /* real gas gives more power than gamma = 1.3 at the same fuelling
     * (the paper's Fig. 5 comparison: higher speed and amplitude) */
    fpeg_params q;
    base(&q);
    fpeg_result rg, ot;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &q, &rg);
    fpeg_run_case(FPEG_MODEL_OTTO, &in, &q, &ot);
    CHECK(rg.v[FPEG_OUT_v_max] > ot.v[FPEG_OUT_v_max] &&
              rg.v[FPEG_OUT_amplitude] > ot.v[FPEG_OUT_amplitude],
          "realgas v_max %g amp %g vs otto %g %g", rg.v[FPEG_OUT_v_max],
          rg.v[FPEG_OUT_amplitude], ot.v[FPEG_OUT_v_max],
          ot.v[FPEG_OUT_amplitude]);
}

static void test_batch_identity(void)
{
    enum { N = 19 };
    fpeg_params c[N];
    fpeg_result a[N], b[N];
    for (int i = 0; i < N; i++) {
        base(&c[i]);
        c[i].eta_comb = 0.2 + 0.03 * i;
    }
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    CHECK(fpeg_test_batch_1v2(FPEG_MODEL_REALGAS, &in, c, a, b, N),
          "realgas: 1 vs 2 threads differ");
    fpeg_result s;
    fpeg_run_case(FPEG_MODEL_REALGAS, &in, &c[7], &s);
    CHECK(!memcmp(s.v, a[7].v, sizeof s.v), "single run differs from batch");
}

int main(void)
{
    test_constant_cp_is_otto();
    test_energy();
    test_order();
    test_temperature_range();
    test_batch_identity();
    return fpeg_test_finish("test_realgas");
}
