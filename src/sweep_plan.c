/* fpeg: a sweep's checks and estimates before it runs (see
 * include/fpeg/sweep.h): the thread count, the cases whose inputs are
 * invalid, and the run time measured on a sample (`fpeg sweep check`).
 * They run cases but hold no sweep handle, journal or file. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/sweep.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"

int fpeg_sweep_threads(int requested)
{
    return requested > 0 ? requested : omp_get_max_threads();
}

size_t fpeg_sweep_count_invalid(const fpeg_spec *s, size_t *first, char *msg,
                                size_t msglen)
{
    size_t n = fpeg_spec_case_count(s), bad = 0;
    char e[512];
    for (size_t i = 0; i < n; i++) {
        fpeg_params p;
        fpeg_spec_case_params(s, i, &p);
        if (fpeg_params_resolve(&p, e, sizeof e) == 0)
            continue;
        if (bad++ == 0) {
            if (first)
                *first = i;
            if (msg && msglen)
                snprintf(msg, msglen, "%s", e);
        }
    }
    return bad;
}

int fpeg_sweep_any_valid(const fpeg_spec *s, char *msg, size_t msglen)
{
    size_t n = fpeg_spec_case_count(s);
    char e[512];
    for (size_t i = 0; i < n; i++) {
        fpeg_params p;
        fpeg_spec_case_params(s, i, &p);
        if (fpeg_params_resolve(&p, e, sizeof e) == 0)
            return 1;
        if (i == 0 && msg && msglen)
            snprintf(msg, msglen, "%s", e);
    }
    if (n == 0 && msg && msglen)
        snprintf(msg, msglen, "no cases");
    return 0;
}

double fpeg_sweep_estimate(const fpeg_spec *s, size_t nsample, size_t *used)
{
    size_t n = fpeg_spec_case_count(s);
    size_t m = nsample < n ? nsample : n;
    if (used)
        *used = m;
    if (m == 0)
        return 0.0;
    fpeg_params *p = malloc(m * sizeof *p);
    fpeg_result *r = malloc(m * sizeof *r);
    double dt = NAN;
    if (p && r) {
        /* Evenly spread, first and last included: i_k = k (n-1) / (m-1). */
        for (size_t k = 0; k < m; k++) {
            size_t i =
                m > 1 ? (size_t)((double)k * (double)(n - 1) / (double)(m - 1))
                      : 0;
            fpeg_spec_case_params(s, i, &p[k]);
        }
        double t0 = fpeg_clock();
        fpeg_run_batch(s->model, &s->integ, p, r, m, 1);
        dt = (fpeg_clock() - t0) / (double)m;
    }
    free(p);
    free(r);
    return dt;
}

/* Case k of the measuring sample: a golden-ratio sequence over [0, n), so
 * that every prefix of the sample is spread over the whole case list (the
 * cheap corner of a grid is not the whole of it). */
static size_t fpeg_sweep_sample_case(size_t k, size_t n)
{
    const double phi = 0.61803398874989484820; /* (sqrt(5) - 1) / 2 */
    double u = fmod(0.5 + (double)k * phi, 1.0);
    size_t i = (size_t)(u * (double)n);
    return i < n ? i : n - 1;
}

int fpeg_sweep_measure(const fpeg_spec *s, int threads, size_t max_cases,
                       double max_seconds, fpeg_sweep_rate *out)
{
    size_t n = fpeg_spec_case_count(s), m, warm, done = 0, batch;
    fpeg_params *p;
    fpeg_result *r;
    double spent = 0.0;
    int rc = FPEG_OK;
    memset(out, 0, sizeof *out);
    threads = fpeg_sweep_threads(threads);
    out->threads = threads;
    m = n < max_cases ? n : max_cases;
    if (m == 0)
        return FPEG_OK;
    p = malloc(m * sizeof *p);
    r = malloc(m * sizeof *r);
    if (!p || !r) {
        free(p);
        free(r);
        return FPEG_ENOMEM;
    }
    if (m == n)
        for (size_t k = 0; k < m; k++)
            fpeg_spec_case_params(s, k, &p[k]);
    else
        for (size_t k = 0; k < m; k++)
            fpeg_spec_case_params(s, fpeg_sweep_sample_case(k, n), &p[k]);
    /* Thread start-up and first touches of the lane sets are not the
     * sweep's steady rate: a small batch first, not timed, when the sample
     * is large enough to spare it. */
    warm = (size_t)threads * FPEG_LANES;
    if (m >= 4 * warm) {
        rc = fpeg_run_batch(s->model, &s->integ, p, r, warm, threads);
        done = warm;
    }
    /* Then batches of at least two lane sets per thread, doubling, until
     * the sample or the time is used up (at least one batch is timed). */
    batch = 2 * (size_t)threads * FPEG_LANES;
    while (rc == FPEG_OK && done < m &&
           (out->cases == 0 || spent < max_seconds)) {
        size_t b = batch < m - done ? batch : m - done;
        double t0 = fpeg_clock();
        rc =
            fpeg_run_batch(s->model, &s->integ, p + done, r + done, b, threads);
        spent += fpeg_clock() - t0;
        out->cases += b;
        done += b;
        batch *= 2;
    }
    out->seconds = spent;
    out->rate = spent > 0 ? (double)out->cases / spent : NAN;
    free(p);
    free(r);
    return rc;
}
