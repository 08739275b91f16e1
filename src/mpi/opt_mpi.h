/* fpeg: `fpeg optimize` over MPI ranks (the MPI build only, FPEG_HAVE_MPI),
 * private to the library and the fpeg program.
 *
 * Rank 0 runs fpeg_optimize and leads; ranks 1 .. N-1 serve
 * (fpeg_mpi_opt_serve) until rank 0 releases them.  Two stages go over the
 * ranks, through fpeg_opt_options' two hooks:
 *
 *   the global sample (fpeg_mpi_batch, the `batch` hook): each batch is cut
 *   into one contiguous share per rank; every rank runs its share on its
 *   threads and rank 0 gathers the results;
 *
 *   the local searches (fpeg_mpi_searches, the `searches` hook): the starts,
 *   then each continuation round.  Each worker gets a share (ceil(k / N) of
 *   a stage's k) with the searches' whole state as bytes (fpeg_opt_run_pack:
 *   start point, budget, step, the evaluations so far), rank 0's pool takes
 *   the rest from the queue, and a worker that sends its share back gets
 *   more while any is left.  Every rank runs its share as a pool
 *   (opt_pool.c: the searches' cases evaluated together, a batch a round).
 *   A search is a deterministic function of its state (NLopt is seeded from
 *   the search's id), so the answer is the serial one, bit for bit, on any
 *   number of ranks and threads.
 *
 * Waiting ranks poll and sleep (at most 1 ms late) instead of spinning in
 * MPI, so a worker between stages leaves its core to the ranks computing.
 *
 * A rank that cannot take or run its share (out of memory, another spec
 * than rank 0's) says so and rank 0 runs it and warns; one that dies takes
 * the job with it (mpirun, srun).  max_time is rank 0's: each share tells
 * its worker the seconds left when it is handed out.  SIGINT or SIGTERM to
 * every rank (scancel, a SLURM time limit; mpirun itself SIGKILLs its ranks
 * a second after passing a SIGTERM on) stops every search cleanly at its
 * next evaluation, as in the serial run; a signal to rank 0 alone stops
 * rank 0's searches, and the workers' shares run to their end.  Every MPI call
 * is made from the main thread of its rank, outside OpenMP regions
 * (MPI_THREAD_FUNNELED). */
#ifndef FPEG_OPT_MPI_H
#define FPEG_OPT_MPI_H

#include <stddef.h>

#include "fpeg/optimize.h"
#include "fpeg/spec.h"

/* Rank 0: the fpeg_opt_options.batch hook (the global sample). */
int fpeg_mpi_batch(void *user, fpeg_model model, const fpeg_integrator *in,
                   const fpeg_params *cases, fpeg_result *results, size_t n,
                   int threads);
/* Rank 0: the fpeg_opt_options.searches hook; user: the spec (its sha256
 * is checked on each worker against the spec it loaded). */
int fpeg_mpi_searches(void *user, fpeg_opt_search *const *runs, int k,
                      int threads);
/* Rank 0: tells the workers there is nothing more (once; fpeg_mpi_end
 * calls it if the program has not).  FPEG_MPI_STATS=1 prints what each rank
 * ran. */
void fpeg_mpi_opt_release(void);
/* Ranks > 0: serves rank 0's batches and searches for the optimize spec s
 * with the options op (its threads, the interrupt flag) until released.
 * A share it cannot take or run (another spec than rank 0's, no memory) it
 * tells rank 0, which runs it and warns; so it returns FPEG_OK. */
int fpeg_mpi_opt_serve(const fpeg_spec *s, const fpeg_opt_options *op);

#endif
