/* The batch driver: cases spread over OpenMP threads, each thread keeping
 * one lane set busy.  A thread takes a block of case indices at a time from
 * a shared counter (dynamic scheduling without a barrier per block) and
 * refills a lane the moment its case finishes, so uneven cases leave no lane
 * idle until the very end.  Per-case results do not depend on the thread or
 * the lane: every lane runs the same instructions on its own data.
 *
 * All lanes of a set share one compiled right-hand side (a model's kernel
 * variant, e.g. a sub-model choice), so cases are taken in an order grouped
 * by variant; a thread whose set still holds cases of the previous variant
 * lets it drain before it loads the next one. */
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>

#include "engine/model.h"
#include "fpeg/engine.h"
#include "fpeg/error.h"

/* Cases handed to a thread at a time: small enough to balance the tail,
 * large enough that the shared counter is touched rarely. */
#define FPEG_BATCH_BLOCK 32

/* Case indices grouped by kernel variant (stable), or NULL when every case
 * needs the same one (*err set on allocation failure). */
static size_t *variant_order(const fpeg_model_type *t,
                             const fpeg_integrator *in,
                             const fpeg_params *cases, size_t n, int *err)
{
    *err = 0;
    if (t->nkernels <= 1 || n == 0)
        return NULL;
    int *var = malloc(n * sizeof *var);
    size_t *count = calloc((size_t)t->nkernels + 1, sizeof *count);
    size_t *order = malloc(n * sizeof *order);
    int mixed = 0;
    if (!var || !count || !order) {
        *err = 1;
        goto out;
    }
    for (size_t i = 0; i < n; i++) {
        var[i] = fpeg_model_variant_raw(t, &cases[i], in);
        count[var[i] + 1]++;
        mixed |= var[i] != var[0];
    }
    if (!mixed)
        goto out;
    for (int v = 0; v < t->nkernels; v++)
        count[v + 1] += count[v];
    for (size_t i = 0; i < n; i++)
        order[count[var[i]]++] = i;
    free(var);
    free(count);
    return order;
out:
    free(var);
    free(count);
    free(order);
    return NULL;
}

int fpeg_run_batch(fpeg_model model, const fpeg_integrator *in,
                   const fpeg_params *cases, fpeg_result *results, size_t n,
                   int threads)
{
    const fpeg_model_type *type = fpeg_model_type_get(model);
    fpeg_integrator defaults;
    size_t next = 0;
    int failed = 0;
    /* Cases no lane reached (only if lane sets could not be allocated)
     * read as invalid, never as stale memory. */
    for (size_t i = 0; i < n; i++)
        fpeg_result_clear(&results[i]);
    if (!type)
        return FPEG_EINVAL;
    if (!in) {
        fpeg_integrator_default(&defaults);
        in = &defaults;
    }
    int oom;
    size_t *order = variant_order(type, in, cases, n, &oom);
    if (oom)
        return FPEG_ENOMEM;
    if (threads <= 0)
        threads = omp_get_max_threads();
    if ((size_t)threads > (n + FPEG_BATCH_BLOCK - 1) / FPEG_BATCH_BLOCK)
        threads = (int)((n + FPEG_BATCH_BLOCK - 1) / FPEG_BATCH_BLOCK);
    if (threads < 1)
        threads = 1;
#pragma omp parallel num_threads(threads) shared(next, failed)
    {
        fpeg_lanes *L = fpeg_lanes_create(model, in);
        size_t mine = 0, end = 0;
        int out_of_cases = 0;
        if (!L) {
#pragma omp atomic write
            failed = 1;
        }
        while (L) {
            /* fill free lanes */
            while (!out_of_cases && fpeg_lanes_busy(L) < FPEG_LANES) {
                if (mine == end) {
                    size_t got;
#pragma omp atomic capture
                    {
                        got = next;
                        next += FPEG_BATCH_BLOCK;
                    }
                    if (got >= n) {
                        out_of_cases = 1;
                        break;
                    }
                    mine = got;
                    end = got + FPEG_BATCH_BLOCK < n ? got + FPEG_BATCH_BLOCK
                                                     : n;
                }
                size_t i = order ? order[mine] : mine;
                if (fpeg_lanes_load(L, &cases[i], (int64_t)i) == -2)
                    break; /* another variant: let the set drain first */
                mine++;
            }
            if (fpeg_lanes_busy(L) == 0)
                break;
            int fin = fpeg_lanes_step(L);
            while (fin-- > 0) {
                int64_t tag;
                fpeg_result r;
                if (fpeg_lanes_harvest(L, &tag, &r) < 0)
                    break;
                results[tag] = r;
            }
        }
        fpeg_lanes_destroy(L);
    }
    free(order);
    return failed ? FPEG_ENOMEM : FPEG_OK;
}
