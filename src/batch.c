/* The batch driver: cases spread over OpenMP threads, each thread keeping
 * one lane set busy.  A thread takes a block of case indices at a time from
 * a shared counter (dynamic scheduling without a barrier per block) and
 * refills a lane the moment its case finishes, so uneven cases leave no lane
 * idle until the very end.  Per-case results do not depend on the thread or
 * the lane: every lane runs the same instructions on its own data. */
#include <math.h>
#include <omp.h>
#include <stdint.h>

#include "fpeg/engine.h"

/* Cases handed to a thread at a time: small enough to balance the tail,
 * large enough that the shared counter is touched rarely. */
#define FPEG_BATCH_BLOCK 32

void fpeg_run_batch(fpeg_model model, const fpeg_integrator *in,
                    const fpeg_params *cases, fpeg_result *results, size_t n,
                    int threads)
{
    size_t next = 0;
    /* Cases no lane reached (only if lane sets could not be allocated)
     * read as invalid, never as stale memory. */
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < FPEG_OUT_COUNT; k++)
            results[i].v[k] = NAN;
        results[i].status = FPEG_STATUS_INVALID;
        results[i].w_gas = results[i].e_load = results[i].e_visc = NAN;
        results[i].q_added = results[i].u_scav = NAN;
    }
    if (threads <= 0)
        threads = omp_get_max_threads();
    if ((size_t)threads > (n + FPEG_BATCH_BLOCK - 1) / FPEG_BATCH_BLOCK)
        threads = (int)((n + FPEG_BATCH_BLOCK - 1) / FPEG_BATCH_BLOCK);
    if (threads < 1)
        threads = 1;
#pragma omp parallel num_threads(threads) shared(next)
    {
        fpeg_lanes *L = fpeg_lanes_create(model, in);
        size_t mine = 0, end = 0;
        int out_of_cases = 0;
        if (L) {
            for (;;) {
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
                        end = got + FPEG_BATCH_BLOCK < n
                                  ? got + FPEG_BATCH_BLOCK
                                  : n;
                    }
                    fpeg_lanes_load(L, &cases[mine], (int64_t)mine);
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
    }
}
