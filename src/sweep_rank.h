/* fpeg: a sweep's per-rank journals (the MPI driver, src/mpi/), private to
 * the library.
 *
 * Under MPI each rank K > 0 journals the slabs it runs to its own
 * "<OUT>.partial.r<K>" (journal.h's format and header, created atomically,
 * locked while written) and tells rank 0 only where: rank 0 keeps the done
 * set and its own slabs in "<OUT>.partial".  fpeg_sweep_resume reads the
 * main journal and then every per-rank journal of OUT there is (of any rank
 * count, serial or MPI); fpeg_sweep_finish reads the results from all of
 * them and removes them all; fpeg_sweep_begin removes stale ones.  A
 * per-rank journal must be of this build, as the main one, but may name
 * another engine variant (fpeg_cpu_isa) than this process's: the ranks of
 * one job may run on different CPUs. */
#ifndef FPEG_SWEEP_RANK_H
#define FPEG_SWEEP_RANK_H

#include <stddef.h>
#include <stdint.h>

#include "fpeg/sweep.h"
#include "journal.h"

/* "<out>.partial.r<rank>", malloc'ed (NULL when out of memory). */
char *fpeg_sweep_rank_journal_path(const char *out, int rank);
/* The ranks K of the per-rank journals "<out>.partial.r<K>" in out's
 * directory, ascending, into *ranks (malloc'ed, *n of them; K has 1 to 9
 * digits, so "<out>.partial.r1.tmp.<pid>.0" is none).  FPEG_OK, FPEG_ENOMEM
 * or FPEG_EIO (the directory cannot be read), with err. */
int fpeg_sweep_rank_list(const char *out, int **ranks, size_t *n, char *err,
                         size_t errlen);
/* Removes every per-rank journal of out (a fresh start's stale ones, or the
 * finished sweep's). */
int fpeg_sweep_rank_remove_all(const char *out, char *err, size_t errlen);

/* Rank's journal of the sweep of s into out, open for appending: created
 * (fpeg_journal_create_new) when there is none, else opened, checked to be
 * of this sweep (FPEG_EBADFILE) and read to its last good record.  NULL
 * with *rc and err on failure. */
fpeg_journal *fpeg_sweep_rank_journal(const fpeg_spec *s, const char *out,
                                      int rank, int *rc, char *err,
                                      size_t errlen);

/* Rank 0: cases first .. first + count - 1 are done, journaled by rank in
 * its journal from byte off on (consecutive records), status_count[k] of
 * them (FPEG_STATUS_COUNT entries) with status k.  FPEG_ESTATE for a case
 * already done, FPEG_EINVAL when the counts do not add up. */
int fpeg_sweep_record_rank(fpeg_sweep *w, int rank, size_t first, size_t count,
                           uint64_t off, const uint64_t *status_count,
                           char *err, size_t errlen);

#endif
