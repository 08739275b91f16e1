/* fpeg: sweeps over MPI ranks (the MPI build only, FPEG_HAVE_MPI), private
 * to the library and the fpeg program.
 *
 * Rank 0 leads: it owns the fpeg_sweep handle (the journal, the resume, the
 * HDF5 file), hands out work in slabs of consecutive cases, runs slabs of
 * its own between messages and journals every slab a worker sends back.
 * Ranks 1 .. N-1 work: they load the same spec, run the slabs they are
 * given through fpeg_run_batch on their OpenMP threads and send the results
 * back; they touch no file.  Slabs are sized per worker from its measured
 * rate (about FPEG_MPI_SLAB_SECONDS of work each, smaller towards the end),
 * and every worker holds two, so it never waits for the next.
 *
 * Why rank 0 writes and not parallel HDF5: the results must reach a journal
 * anyway (HDF5 1.10 cannot be resumed after a kill), the file is written
 * from the journal once at the end (the dimension scales of the H5DS
 * library are not parallel-safe), and the traffic is small: a result is
 * 224 bytes against tens of microseconds of compute or more.  The output is
 * then the serial writer's, bit for bit.  The price: rank 0 receives and
 * journals every result (about 1 us a case plus an fsync a slab), which
 * bounds the job at roughly 500,000 cases a second (bench/RESULTS.md).  Every
 * MPI and HDF5 call is made from the main thread of its rank, outside OpenMP
 * regions (MPI_THREAD_FUNNELED).
 *
 * Faults: a rank that dies takes the job with it (mpirun, srun); the
 * journal on rank 0 holds every slab received, and the same command with
 * --resume continues from it (serial and MPI journals are one format, so
 * either may resume the other).  A stop request (SIGTERM or SIGINT on any
 * rank, *stop nonzero) ends the job after the slabs in flight. */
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

/* Called back by the lead after each slab it journals. */
typedef void (*fpeg_mpi_progress_fn)(void *user, size_t done, size_t total);

/* Rank 0: runs the rest of a begun or resumed sweep over all ranks.
 * Returns 0 when every case is done; 0 with *stopped set to the signal
 * number when a stop request (*stop, or a worker's) ended it first (the
 * journal holds every finished slab); an fpeg_err (FPEG_EIO for a worker
 * that failed or sent a damaged slab, FPEG_ENOMEM, or the code of the
 * failing sweep call) with a message in err.  per_rank (NULL, or one entry
 * per rank) gets the cases each rank ran. */
int fpeg_mpi_sweep_lead(fpeg_sweep *w, int threads, volatile sig_atomic_t *stop,
                        fpeg_mpi_progress_fn progress, void *user, int *stopped,
                        size_t *per_rank, char *err, size_t errlen);

/* Ranks > 0: runs what rank 0 hands out until it says stop (or *stop is
 * set: then after the slab in flight).  Returns 0, or an fpeg_err
 * (FPEG_EINVAL: another spec than rank 0's; FPEG_ENOMEM; the engine's), also
 * told to rank 0, which reports it. */
int fpeg_mpi_sweep_work(const fpeg_spec *s, int threads,
                        volatile sig_atomic_t *stop);

/* Shared by the MPI drivers (sweep_mpi.c, opt_mpi.c): a monotonic clock in
 * seconds, and growing a slab's cases and results to m (0, or -1 with both
 * still valid). */
double fpeg_mpi_clock(void);
int fpeg_mpi_reserve(fpeg_params **p, fpeg_result **r, size_t *cap, size_t m);

#endif
