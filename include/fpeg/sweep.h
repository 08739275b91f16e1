/* fpeg: the sweep driver.  Runs every case of a sweep spec through the lane
 * engine in slabs, journals each slab to "<OUT>.partial" so an interrupted
 * run can be resumed, and writes the HDF5 map when all cases are done.
 *
 * The caller owns the loop (as with GSL's ODE drivers), so progress,
 * cancellation and slab sizing need no callbacks:
 *
 *   fpeg_sweep *w = fpeg_sweep_create(spec, "fig3.h5", err, sizeof err);
 *   fpeg_sweep_begin(w, history, err, sizeof err);  // or fpeg_sweep_resume
 *   size_t ran;
 *   while (fpeg_sweep_done(w) < fpeg_sweep_total(w) && !interrupted)
 *       if (fpeg_sweep_step(w, 4096, threads, &ran, err, sizeof err)) ...;
 *   fpeg_sweep_finish(w, &meta, err, sizeof err);   // writes, drops journal
 *   fpeg_sweep_destroy(w);
 *
 * Results are bit-identical whatever the slab size, the thread count or the
 * number of interruptions: each case runs the same code as fpeg_run_case.
 * A handle is used from one thread; fpeg_sweep_step runs OpenMP threads
 * inside, while all file I/O (journal, HDF5) stays on the calling thread. */
#ifndef FPEG_SWEEP_H
#define FPEG_SWEEP_H

#include <stddef.h>

#include "fpeg/engine.h"
#include "fpeg/error.h"
#include "fpeg/h5out.h"
#include "fpeg/spec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes (fpeg/error.h): FPEG_OK; FPEG_EIO (a failing system or HDF5
 * call); FPEG_ENOMEM; FPEG_EINVAL (a spec or path that cannot be swept);
 * FPEG_EBADFILE (a journal of another sweep, one this build cannot read, or
 * one that is not a regular file); FPEG_EBUSY (a journal another process,
 * another sweep, holds); FPEG_ESTATE (begin twice, step or finish before
 * begin, finish before all cases are done). */

typedef struct fpeg_sweep fpeg_sweep;

/* A sweep of spec (a grid, design or cases spec; it must outlive the handle)
 * into out_path.  Holds no results: they live in the journal, and memory is
 * one bit per case plus the slab workspace.  Touches no file.  NULL on error
 * (message in err). */
fpeg_sweep *fpeg_sweep_create(const fpeg_spec *spec, const char *out_path,
                              char *err, size_t errlen);
/* Closes the journal, leaving it on disk unless finish removed it.  NULL is a
 * no-op. */
void fpeg_sweep_destroy(fpeg_sweep *w);

const char *fpeg_sweep_output(const fpeg_sweep *w);
const fpeg_spec *fpeg_sweep_spec(const fpeg_sweep *w);
/* "<out_path>.partial" */
const char *fpeg_sweep_journal_path(const fpeg_sweep *w);
size_t fpeg_sweep_total(const fpeg_sweep *w);
size_t fpeg_sweep_done(const fpeg_sweep *w);
/* Cases taken over from the journal by fpeg_sweep_resume. */
size_t fpeg_sweep_resumed(const fpeg_sweep *w);
/* Bytes of a torn or damaged journal tail that resume ignored. */
unsigned long long fpeg_sweep_dropped_bytes(const fpeg_sweep *w);
/* ISO 8601 UTC time the sweep first began (kept across resumes). */
const char *fpeg_sweep_start_time(const fpeg_sweep *w);
/* The note given to fpeg_sweep_begin (kept across resumes). */
const char *fpeg_sweep_note(const fpeg_sweep *w);
/* Finished cases (run or resumed) with this status. */
size_t fpeg_sweep_status_count(const fpeg_sweep *w, fpeg_status status);
/* Reads the results of cases [first, first + count), all done, back from
 * the journal into out (while the sweep is begun and not finished).
 * FPEG_ESTATE for a case not done, FPEG_EBADFILE for a damaged record. */
int fpeg_sweep_read(fpeg_sweep *w, size_t first, size_t count, fpeg_result *out,
                    char *err, size_t errlen);

/* Starts a fresh journal at fpeg_sweep_journal_path, replacing any there,
 * and removes the per-rank journals "<out_path>.partial.r<K>" an earlier
 * MPI run left.  note (may be NULL; at most 4095 bytes are kept) is stored
 * in the journal, e.g. the history line of the command. */
int fpeg_sweep_begin(fpeg_sweep *w, const char *note, char *err, size_t errlen);
/* Opens the journal of an interrupted run, checks it belongs to this sweep
 * (same spec sha256, CSV sha256, case count, model and integrator: otherwise
 * FPEG_EBADFILE, e.g. "spec changed since the interrupted run (sha256 A
 * vs B)"), takes over its results and drops a torn last record; then the
 * same for every per-rank journal "<out_path>.partial.r<K>" of an MPI run
 * there is, whatever the rank count (a case in two journals: the first
 * read stands, the results are the same). */
int fpeg_sweep_resume(fpeg_sweep *w, char *err, size_t errlen);

/* Runs up to max_cases of the cases not yet done, in case order, through
 * fpeg_run_batch on `threads` threads (<= 0: the OpenMP default), then
 * appends their results to the journal and fsyncs it.  *ran gets the number
 * run (0 once all are done). */
int fpeg_sweep_step(fpeg_sweep *w, size_t max_cases, int threads, size_t *ran,
                    char *err, size_t errlen);

/* For a driver that runs cases elsewhere (other MPI ranks): claims the next
 * run of at most max_cases consecutive cases that are neither done nor
 * claimed, from the first such case on; *first gets its first case and the
 * count is returned (0 once none is left).  A claimed run that is never
 * recorded stays to do, for a resume. */
size_t fpeg_sweep_claim(fpeg_sweep *w, size_t max_cases, size_t *first);
/* Journals (and fsyncs) the results of cases first .. first + count - 1,
 * results[k] for case first + k, as fpeg_sweep_step does for the cases it
 * runs.  A case already done is FPEG_ESTATE. */
int fpeg_sweep_record(fpeg_sweep *w, size_t first, size_t count,
                      const fpeg_result *results, char *err, size_t errlen);

/* When all cases are done: writes the HDF5 file (fpeg_h5_write_sweep_from,
 * atomically, reading the results back from the journals in slabs) and
 * removes the journal and every per-rank journal.  Fields of meta left NULL (or meta
 * NULL) are filled from the spec: title ("fpeg sweep of <spec>"), spec
 * text, sha256 and path, the integrator, the start time (from the journal)
 * and the end time (now). */
int fpeg_sweep_finish(fpeg_sweep *w, const fpeg_h5_meta *meta, char *err,
                      size_t errlen);

/* Planning helpers (no handle needed). */

/* The thread count a request gives: requested if > 0, else OpenMP's. */
int fpeg_sweep_threads(int requested);
/* Number of cases failing fpeg_params_resolve (they get status invalid);
 * the first one's index and message go to *first and msg when there is one. */
size_t fpeg_sweep_count_invalid(const fpeg_spec *s, size_t *first, char *msg,
                                size_t msglen);
/* 1 if at least one case resolves; else 0 with the first case's message. */
int fpeg_sweep_any_valid(const fpeg_spec *s, char *msg, size_t msglen);
/* Wall seconds per case on one thread, timed on nsample cases spread evenly
 * over the case list (all of them if fewer); *used gets the sample size. */
double fpeg_sweep_estimate(const fpeg_spec *s, size_t nsample, size_t *used);
/* What fpeg_sweep_measure measured. */
typedef struct {
    size_t cases;   /* cases timed */
    double seconds; /* wall time they took */
    int threads;    /* on this many threads */
    double rate;    /* cases / seconds (NAN when nothing was timed) */
} fpeg_sweep_rate;
/* The parallel throughput a run of s would have: cases spread over the
 * whole case list (all of them when there are at most max_cases) run
 * through fpeg_run_batch on `threads` threads (<= 0: the OpenMP default) in
 * doubling batches, after an untimed warm-up batch, until max_cases have
 * run or max_seconds of timed work have passed, whichever comes first.
 * FPEG_OK, FPEG_ENOMEM, or what fpeg_run_batch returned. */
int fpeg_sweep_measure(const fpeg_spec *s, int threads, size_t max_cases,
                       double max_seconds, fpeg_sweep_rate *out);
/* ISO 8601 UTC ("2024-05-01T12:00:00Z") of the current time into buf
 * (at least 32 bytes). */
void fpeg_sweep_utc_now(char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
