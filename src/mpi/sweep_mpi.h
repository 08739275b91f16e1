/* fpeg: sweeps over MPI ranks (the MPI build only, FPEG_HAVE_MPI), private
 * to the library and the fpeg program.
 *
 * Rank 0 leads: it owns the fpeg_sweep handle (the done set, the resume,
 * the HDF5 file), hands out work in slabs of consecutive cases and runs
 * slabs of its own between messages, journaled to "<OUT>.partial".  Ranks
 * 1 .. N-1 work: they load the same spec, run the slabs they are given
 * through fpeg_run_batch on their OpenMP threads, append the results to
 * their own journal "<OUT>.partial.r<K>" beside the output (journal.h's
 * format, fsynced a slab at a time; sweep_rank.h) and send rank 0 only a
 * notice of ~100 bytes: which cases, at which offset of that journal, how
 * many of each status.  Slabs are sized per worker from its measured rate
 * (about FPEG_MPI_SLAB_SECONDS of work each, smaller towards the end), and
 * every worker holds two, so it never waits for the next.
 *
 * Why journals per rank and not parallel HDF5 during the run: the results
 * must reach a journal anyway (HDF5 1.10 cannot be resumed after a kill);
 * a journal per rank spreads that cost (encoding, writing and an fsync a
 * slab: ~1 us a case) over the ranks and the shared file system, where one
 * lead receiving and journaling every result bounded the job at about
 * 30 ranks of otto cases (bench/RESULTS.md).  Rank 0 now spends a few
 * microseconds a slab.  The file is still written once at the end by rank
 * 0, the only rank that makes HDF5 calls (the dimension scales of the H5DS
 * library are not parallel-safe), reading the results back from every
 * journal a slab at a time; but the workers build and deflate the output
 * variables' chunks (fpeg_mpi_chunks_begin, h5chunk.h: HDF5's shuffle and
 * deflate, byte for byte), which rank 0 writes with H5Dwrite_chunk, so its
 * share is ~0.8 us a case instead of ~4 (mostly deflate).  The output is
 * the serial writer's, bit for bit.  Every MPI and HDF5 call is made from
 * the main thread of its rank, outside OpenMP regions
 * (MPI_THREAD_FUNNELED).
 *
 * Faults: a rank that dies takes the job with it (mpirun, srun); the
 * journals hold every slab any rank finished (a slab a worker journaled
 * but rank 0 never heard of included), and the same command with --resume
 * continues from all of them, on any rank count or serially (serial and
 * MPI journals are one format, so either may resume the other).  A stop
 * request (SIGTERM or SIGINT on any rank, *stop nonzero) ends the job
 * after the slabs in flight. */
#ifndef FPEG_SWEEP_MPI_H
#define FPEG_SWEEP_MPI_H

#include <signal.h>
#include <stddef.h>

#include "fpeg/spec.h"
#include "fpeg/sweep.h"

/* Seconds of work per worker slab. */
#define FPEG_MPI_SLAB_SECONDS 1.0
/* Seconds of work per slab of the lead's own, between its messages. */
#define FPEG_MPI_LEAD_SECONDS 0.25

/* MPI_Init_thread (FUNNELED) when an MPI launcher started the process
 * (mpirun/mpiexec, srun: OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK or
 * PMI_SIZE is set) and MPI is not up already; otherwise nothing, and the
 * process is one rank of one.  Ranks other than 0 get stdout and stderr
 * sent to /dev/null: rank 0 speaks for the job.  Returns 0, or -1 when MPI
 * cannot start. */
int fpeg_mpi_begin(void);
/* Tells workers still waiting that there is no run (when rank 0 failed
 * before one began), then MPI_Finalize (if fpeg_mpi_begin started MPI). */
void fpeg_mpi_end(void);
int fpeg_mpi_rank(void);
int fpeg_mpi_size(void);

/* Called back by the lead after each slab it journals or hears of. */
typedef void (*fpeg_mpi_progress_fn)(void *user, size_t done, size_t total);

/* Rank 0: runs the rest of a begun or resumed sweep over all ranks.
 * Returns 0 when every case is done; 0 with *stopped set to the signal
 * number when a stop request (*stop, or a worker's) ended it first (the
 * journals hold every finished slab); an fpeg_err (FPEG_EIO for a worker
 * that failed, e.g. could not write its journal, or sent a damaged notice,
 * FPEG_ENOMEM, or the code of the failing sweep call) with a message in
 * err.  Returns once every worker has closed its journal, so that
 * fpeg_sweep_finish may read them.  per_rank (NULL, or one entry
 * per rank) gets the cases each rank ran. */
int fpeg_mpi_sweep_lead(fpeg_sweep *w, int threads, volatile sig_atomic_t *stop,
                        fpeg_mpi_progress_fn progress, void *user, int *stopped,
                        size_t *per_rank, char *err, size_t errlen);

/* Ranks > 0: runs what rank 0 hands out until it says stop (or *stop is
 * set: then after the slab in flight), journaling each slab to this rank's
 * journal of rank 0's output (created, or opened and appended to when a
 * resumed run left one).  Returns 0, or an fpeg_err (FPEG_EINVAL: another
 * spec than rank 0's; FPEG_ENOMEM; FPEG_EIO, FPEG_EBADFILE, FPEG_EBUSY: its
 * journal; the engine's), also told to rank 0, which reports it. */
int fpeg_mpi_sweep_work(const fpeg_spec *s, int threads,
                        volatile sig_atomic_t *stop);

/* Shared by the MPI drivers (sweep_mpi.c, opt_mpi.c): grows a slab's cases
 * and results to m (0, or -1 with both still valid). */
int fpeg_mpi_reserve(fpeg_params **p, fpeg_result **r, size_t *cap, size_t m);

/* The final write over the ranks: after fpeg_mpi_sweep_lead, rank 0 calls
 * fpeg_mpi_chunks_begin before fpeg_sweep_finish, so that the workers
 * (still in fpeg_mpi_sweep_work) build and deflate the output's chunks
 * (h5chunk.h), and fpeg_mpi_chunks_end after it (fpeg_mpi_end does, if it
 * has not), which lets the workers return.  Without a lead run, or on one
 * rank, both do nothing but the latter's uninstalling. */
void fpeg_mpi_chunks_begin(void);
void fpeg_mpi_chunks_end(void);

#endif
