/* Accuracy study: relative error of f, amplitude, power and efficiency
 * against steps per cycle, across compression ratios, for the otto and
 * ideal models, with and without the turning-point split and the time
 * transformation.  The reference is the same code at 25600 steps/cycle.
 *
 *   build/bench/bench_accuracy [model]
 * prints one Markdown table per configuration. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fpeg/engine.h"

static const double crs[] = {1.5, 3, 6, 10, 13, 18, 25};
static const int steps[] = {50, 100, 200, 400, 800};

/* The fuelling that makes the achieved compression ratio cr_eff equal cr
 * (bisection on eta_comb), with the nominal clearance stroke/cr. */
static double pick_eta(fpeg_model m, double cr)
{
    double lo = 1e-4, hi = 1.0;
    for (int it = 0; it < 40; it++) {
        double mid = sqrt(lo * hi);
        fpeg_params p;
        fpeg_integrator in;
        fpeg_result r;
        fpeg_params_default(&p);
        fpeg_integrator_default(&in);
        in.steps_per_cycle = 400;
        p.compression_ratio = cr;
        p.eta_comb = mid;
        p.min_clearance = 0.0;
        fpeg_run_case(m, &in, &p, &r);
        if (r.status == FPEG_STATUS_OK && r.v[FPEG_OUT_cr_eff] < cr)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

static double err_of(const fpeg_result *a, const fpeg_result *ref)
{
    static const int outs[] = {FPEG_OUT_f, FPEG_OUT_amplitude, FPEG_OUT_power,
                               FPEG_OUT_efficiency};
    double e = 0.0;
    for (int i = 0; i < 4; i++) {
        double d =
            fabs(a->v[outs[i]] - ref->v[outs[i]]) / fabs(ref->v[outs[i]]);
        if (!(d <= e))
            e = d; /* NaN propagates */
    }
    return e;
}

int main(int argc, char **argv)
{
    fpeg_model m =
        argc > 1 ? (fpeg_model)fpeg_model_find(argv[1]) : FPEG_MODEL_OTTO;
    if ((int)m < 0)
        return 2;
    const struct {
        const char *name;
        int split, tt, adapt;
    } cfg[] = {{"split + time transform + adaptive steps (default)", 1, 1, 1},
               {"split + time transform, fixed steps", 1, 1, 0},
               {"split, physical time, fixed steps", 1, 0, 0},
               {"no split, time transform, fixed steps", 0, 1, 0},
               {"no split, physical time, fixed steps", 0, 0, 0}};
    printf("Model %s: max relative error of f, amplitude, power, efficiency\n"
           "against the same configuration at 25600 steps/cycle.\n\n",
           fpeg_model_str(m));
    double eta[sizeof crs / sizeof *crs];
    for (size_t c = 0; c < sizeof crs / sizeof *crs; c++)
        eta[c] = pick_eta(m, crs[c]);
    for (size_t k = 0; k < sizeof cfg / sizeof *cfg; k++) {
        printf("### %s\n\n| cr_eff | eta_comb |", cfg[k].name);
        for (size_t s = 0; s < sizeof steps / sizeof *steps; s++)
            printf(" N=%d |", steps[s]);
        printf(" order (last pair) |\n|---|---|");
        for (size_t s = 0; s <= sizeof steps / sizeof *steps; s++)
            printf("---|");
        printf("\n");
        for (size_t c = 0; c < sizeof crs / sizeof *crs; c++) {
            fpeg_params p;
            fpeg_integrator in;
            fpeg_result ref, r;
            fpeg_params_default(&p);
            p.compression_ratio = crs[c];
            p.eta_comb = eta[c];
            p.min_clearance = 0.0;
            fpeg_integrator_default(&in);
            unsigned diag = cfg[k].split ? 0u : FPEG_DIAG_NO_SPLIT;
            in.time_transform = cfg[k].tt;
            in.adapt_steps = cfg[k].adapt;
            in.rtol = 1e-13;
            in.steps_per_cycle = 25600;
            fpeg_run_case_diag(m, &in, diag, &p, &ref, NULL, NULL);
            printf("| %g | %.4g |", crs[c], eta[c]);
            double prev = NAN, last = NAN;
            for (size_t s = 0; s < sizeof steps / sizeof *steps; s++) {
                in.steps_per_cycle = steps[s];
                fpeg_run_case_diag(m, &in, diag, &p, &r, NULL, NULL);
                double e = r.status == FPEG_STATUS_OK ? err_of(&r, &ref) : NAN;
                prev = last;
                last = e;
                printf(" %.2e |", e);
            }
            printf(" %.2f |\n", log2(prev / last));
        }
        printf("\n");
    }
    return 0;
}
