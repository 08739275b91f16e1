/* Cost of realgas relative to otto per converged case (issue 5):
 * the same 4000 cases (design4d spread, eta_comb 0.5) through fpeg_run_batch
 * on 1 thread, 5 repetitions, medians.   build/bench/bench_realgas */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fpeg/engine.h"

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(void)
{
    enum { N = 4000, REPS = 5 };
    fpeg_params *c = malloc(N * sizeof *c);
    fpeg_result *r = malloc(N * sizeof *r);
    for (size_t i = 0; i < N; i++) {
        size_t j = (i * 7919) % 21609;
        fpeg_params_default(&c[i]);
        c[i].eta_comb = 0.5;
        c[i].p_intake = 1e5 + 1e5 * (double)(j % 21) / 20.0;
        c[i].stroke = 0.030 + 0.010 * (double)((j / 21) % 21) / 20.0;
        c[i].mass = 3.0 + 5.0 * (double)((j / 441) % 7) / 6.0;
        c[i].load = 200.0 + 600.0 * (double)((j / 3087) % 7) / 6.0;
    }
    fpeg_integrator in;
    fpeg_integrator_default(&in);
    const fpeg_model models[3] = {FPEG_MODEL_OTTO, FPEG_MODEL_REALGAS,
                                  FPEG_MODEL_IDEAL};
    double med[3], cyc[3];
    size_t ok[3];
    for (int m = 0; m < 3; m++) {
        double t[REPS];
        for (int k = 0; k < REPS; k++) {
            double t0 = omp_get_wtime();
            fpeg_run_batch(models[m], &in, c, r, N, 1);
            t[k] = omp_get_wtime() - t0;
        }
        qsort(t, REPS, sizeof *t, cmp);
        med[m] = t[REPS / 2];
        ok[m] = 0;
        cyc[m] = 0.0;
        for (size_t i = 0; i < N; i++)
            if (r[i].status == FPEG_STATUS_OK) {
                ok[m]++;
                cyc[m] += r[i].v[FPEG_OUT_cycles];
            }
        cyc[m] /= (double)(ok[m] ? ok[m] : 1);
    }
    printf("| model | cases/s (1 thread) | ok cases | mean cycles (ok) | time "
           "/ otto |\n"
           "|---|---:|---:|---:|---:|\n");
    for (int m = 0; m < 3; m++)
        printf("| %s | %.0f | %zu | %.1f | %.2f |\n", fpeg_model_str(models[m]),
               N / med[m], ok[m], cyc[m], med[m] / med[0]);
    free(c);
    free(r);
    return 0;
}
