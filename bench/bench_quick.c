/* Quick throughput probe: N otto cases (design4d-like spread) through
 * fpeg_run_batch; prints cases/s for 1 and 2 threads at a steps setting.
 *   bench_quick N STEPS */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "fpeg/engine.h"

int main(int argc, char **argv)
{
    size_t n = argc > 1 ? (size_t)atol(argv[1]) : 20000;
    int steps = argc > 2 ? atoi(argv[2]) : 200;
    fpeg_params *c = malloc(n * sizeof *c);
    fpeg_result *r = malloc(n * sizeof *r);
    for (size_t i = 0; i < n; i++) {
        fpeg_params_default(&c[i]);
        c[i].eta_comb = 0.5;
        c[i].p_intake = 1e5 + 1e5 * (double)(i % 21) / 20.0;
        c[i].stroke = 0.030 + 0.010 * (double)((i / 21) % 21) / 20.0;
        c[i].mass = 3.0 + 5.0 * (double)((i / 441) % 7) / 6.0;
        c[i].load = 200.0 + 600.0 * (double)((i / 3087) % 7) / 6.0;
    }
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    in.steps_per_cycle = steps;
    for (int t = 1; t <= 2; t++) {
        double t0 = omp_get_wtime();
        fpeg_run_batch(FPEG_MODEL_OTTO, &in, c, r, n, t);
        double dt = omp_get_wtime() - t0;
        size_t ok = 0;
        double cyc = 0;
        for (size_t i = 0; i < n; i++) {
            ok += r[i].status == FPEG_STATUS_OK;
            cyc += r[i].v[FPEG_OUT_cycles];
        }
        printf("threads %d steps %d: %zu cases in %.3f s = %.0f cases/s (ok "
               "%zu, mean cycles %.1f)\n",
               t, steps, n, dt, n / dt, ok, cyc / n);
    }
    return 0;
}
