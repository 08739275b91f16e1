/* fpeg: the sweep journal "<OUT>.partial", private to the library.
 *
 * An append-only binary file: a header naming the sweep (spec sha256, case
 * count, model, integrator), then one fixed-size record per finished case
 * {case index, result}, each closed by an FNV-1a checksum, so a torn or
 * damaged tail is detected and ignored.  Everything is written in the
 * machine's byte order; the header holds a byte-order mark and the record
 * layout, so a journal from another build or machine is refused rather than
 * misread.  The open file carries an exclusive flock(2): two sweeps cannot
 * write one journal. */
#ifndef FPEG_JOURNAL_H
#define FPEG_JOURNAL_H

#include <stddef.h>
#include <stdint.h>

#include "fpeg/engine.h"
#include "fpeg/error.h"

/* 2: integrator in FPEG_INTEGRATOR_LIST order; 3: no test-only integrator
 * switches; 4: the build's identity */
#define FPEG_JOURNAL_VERSION 4
#define FPEG_JOURNAL_TIME_LEN 32 /* "2024-05-01T12:00:00Z" and the NUL */
#define FPEG_JOURNAL_NOTE_MAX 4096
#define FPEG_JOURNAL_BUILD_FLAGS_LEN 192

/* The build that wrote a journal: results of two builds are not mixed
 * (issue 14: a build that only changed a default took over another's
 * journal).  fpeg_journal_build fills it for this build. */
typedef struct {
    char version[32];                             /* fpeg_version() */
    char git[64];                                 /* fpeg_git_describe() */
    char flags[FPEG_JOURNAL_BUILD_FLAGS_LEN];     /* compiler, numerics flags */
    char defaults_sha256[65]; /* every parameter and integrator default */
} fpeg_journal_build;

/* What a journal was written for. */
typedef struct {
    char spec_sha256[65];
    char cases_sha256[65]; /* "" unless the spec reads a CSV */
    uint64_t ncases;
    int model; /* fpeg_model */
    fpeg_integrator integ;
    fpeg_journal_build build;
    char start_time[FPEG_JOURNAL_TIME_LEN]; /* ISO 8601 UTC of the first run */
    char note[FPEG_JOURNAL_NOTE_MAX];       /* the caller's text (history) */
} fpeg_journal_info;

typedef struct fpeg_journal fpeg_journal;

/* Return codes (fpeg/error.h): FPEG_OK; FPEG_EIO for a failing system call
 * (message names the file and the call); FPEG_ENOMEM; FPEG_EBADFILE for a
 * file that is not a journal this build can read, or not a regular file (a
 * symbolic link is never followed); FPEG_EBUSY for a journal another process
 * holds. */

/* Creates path (replacing a journal that is there once the lock is held;
 * anything but a regular file there is refused, never truncated), writes
 * and syncs the header and the directory entry.  *rc gets the return code. */
fpeg_journal *fpeg_journal_create(const char *path,
                                  const fpeg_journal_info *info, int *rc,
                                  char *err, size_t errlen);
/* Creates path as fpeg_journal_create does, but atomically and only for a
 * name that holds no journal: the header is written and synced under a
 * fresh temporary name (O_EXCL | O_NOFOLLOW), locked, then renamed to path,
 * so a process killed meanwhile leaves no journal with a torn header (a
 * per-rank journal of an MPI sweep, created while other ranks run). */
fpeg_journal *fpeg_journal_create_new(const char *path,
                                      const fpeg_journal_info *info, int *rc,
                                      char *err, size_t errlen);
/* Opens an existing journal for resuming: checks and reads the header into
 * *info; records are then read with fpeg_journal_next. */
fpeg_journal *fpeg_journal_open(const char *path, fpeg_journal_info *info,
                                int *rc, char *err, size_t errlen);
/* The next good record: 1 with *index and *r filled, 0 at the end (a clean
 * end, a short record or a bad checksum: everything from there on is
 * dropped, and the next append overwrites it), or FPEG_EIO. */
int fpeg_journal_next(fpeg_journal *j, uint64_t *index, fpeg_result *r,
                      char *err, size_t errlen);
/* Bytes after the last good record that fpeg_journal_next gave up on. */
uint64_t fpeg_journal_dropped_bytes(const fpeg_journal *j);
/* Offset of the next record fpeg_journal_next reads, or, once reading is
 * over, of the next record fpeg_journal_append writes: a record's offset is
 * the tell before the call that reads or writes it (records of one append
 * follow each other, fpeg_journal_record_size bytes apart). */
uint64_t fpeg_journal_tell(const fpeg_journal *j);
/* Reads n whole records starting at byte offset (one read a few hundred
 * records), checksums verified: FPEG_EBADFILE for a damaged or missing
 * one.  Used to read results back after they were written. */
int fpeg_journal_read_at(fpeg_journal *j, uint64_t offset, size_t n,
                         uint64_t *index, fpeg_result *results, char *err,
                         size_t errlen);
/* Appends n records (results[k] of case index[k]), then fsyncs. */
int fpeg_journal_append(fpeg_journal *j, const size_t *index,
                        const fpeg_result *results, size_t n, char *err,
                        size_t errlen);
/* Closes (and unlocks) the file; the journal stays on disk.  NULL: no-op. */
void fpeg_journal_close(fpeg_journal *j);
/* Removes path and syncs its directory.  A missing file is not an error. */
int fpeg_journal_remove(const char *path, char *err, size_t errlen);

/* This build's identity: version, git describe, the compiler and the
 * predefined macros that change floating-point results (optimisation,
 * fast-math, FMA and vector ISA) with the engine variant this CPU runs
 * (fpeg_cpu_isa), and the sha256 of every default of
 * FPEG_PARAM_LIST and fpeg_integrator_default as text. */
void fpeg_journal_build_this(fpeg_journal_build *b);
/* 0 when a and b are the same build; otherwise 1 with the fields that
 * differ named in what ("defaults" / "build flags" / ...; what may be
 * NULL). */
int fpeg_journal_build_differs(const fpeg_journal_build *a,
                               const fpeg_journal_build *b, char *what,
                               size_t whatlen);

/* Size in bytes of one record on disk. */
size_t fpeg_journal_record_size(void);

#endif
