/* fpeg: the sweep driver (see include/fpeg/sweep.h).
 *
 * Why a journal and not the HDF5 file itself: HDF5 1.10 (Debian's) keeps
 * metadata in its cache while a file is open for writing, and a process
 * killed then leaves a file that cannot be opened at all (the single-writer
 * / multiple-reader mode of 1.10 does not make a writer crash-safe either).
 * So after each slab a sweep appends its results to an append-only journal
 * "<OUT>.partial" (journal.c: checksummed records, fsync'ed), which survives
 * a kill -9 or a power cut minus the slab in flight, and keeps no results in
 * memory.  Only when every case is done is the HDF5 file written, by
 * fpeg_h5_write_sweep_from reading the results back from the journal a slab
 * at a time in case order, to "<OUT>.tmp" and renamed over OUT; then the
 * journal is removed.  No run leaves a half-written OUT.
 *
 * Under MPI (src/mpi/) the worker ranks journal their slabs to journals of
 * their own, "<OUT>.partial.r<K>" (sweep_rank.h), and rank 0's handle only
 * hears where (fpeg_sweep_record_rank): a run of records then names its
 * journal.  Resume reads the main journal and then every per-rank one
 * there is; the final write reads from all of them; begin and finish
 * remove them.
 *
 * Memory is O(slab) plus one bit per case (which cases are done) and one
 * small entry per run of journal records that are consecutive both in case
 * order and on disk (one run for a serial sweep; one per slab at most when
 * slabs finish out of order, as under MPI).  The journal needs
 * fpeg_journal_record_size() bytes per case on disk (296 with 29 outputs).
 *
 * The checks and estimates before a run (threads, invalid cases, `sweep
 * check`'s measured rate) are in sweep_plan.c.
 *
 * Case inputs are generated per slab from the spec (fpeg_spec_case_params),
 * never for the whole sweep at once.  HDF5 is only ever called from the
 * calling thread, outside fpeg_run_batch's OpenMP region: Debian's HDF5 and
 * its high-level library are not thread-safe. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/sweep.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <errno.h>
#include <sys/stat.h>

#include "clock.h"
#include "fail.h"
#include "journal.h"
#include "sweep_rank.h"

#define fpeg_sweep_fail fpeg_failf

/* Journal records of cases first .. first + count - 1, at byte off on, in
 * journal src (0: the main one; k: side[k - 1], a per-rank journal). */
typedef struct {
    uint64_t first, count, off;
    uint64_t src;
} fpeg_sweep_run;

/* A per-rank journal "<OUT>.partial.r<rank>" that holds done cases: open
 * only while the final write reads it (other ranks write it before). */
typedef struct {
    int rank;
    char *path;
    fpeg_journal *j;
} fpeg_sweep_side;

struct fpeg_sweep {
    const fpeg_spec *spec;
    char *out;
    char *journal_path;
    size_t n;
    uint64_t *done; /* one bit per case */
    size_t ndone;
    size_t status_count[FPEG_STATUS_COUNT];
    fpeg_sweep_run *runs; /* disjoint; sorted by first unless unsorted */
    size_t nruns, runs_cap;
    int unsorted;
    size_t resumed;
    unsigned long long dropped;
    size_t cursor; /* no case below this is still to do */
    fpeg_journal *journal;
    fpeg_journal_info info;
    fpeg_sweep_side *side;
    size_t nside, side_cap;
    /* slab workspace, grown to the largest slab asked for */
    size_t cap;
    size_t *idx;
    fpeg_params *params;
    fpeg_result *slab;
};

void fpeg_sweep_utc_now(char *buf, size_t len)
{
    time_t t = time(NULL);
    struct tm tm;
    if (!len)
        return;
    if (!gmtime_r(&t, &tm) || !strftime(buf, len, "%Y-%m-%dT%H:%M:%SZ", &tm))
        buf[0] = '\0';
}

static char *fpeg_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static int fpeg_sweep_is_done(const fpeg_sweep *w, size_t i)
{
    return (int)((w->done[i / 64] >> (i % 64)) & 1u);
}

static void fpeg_sweep_drop_sides(fpeg_sweep *w)
{
    for (size_t k = 0; k < w->nside; k++) {
        fpeg_journal_close(w->side[k].j);
        free(w->side[k].path);
    }
    w->nside = 0;
}

static void fpeg_sweep_forget(fpeg_sweep *w)
{
    fpeg_sweep_drop_sides(w);
    memset(w->done, 0, (w->n + 63) / 64 * sizeof *w->done);
    memset(w->status_count, 0, sizeof w->status_count);
    w->ndone = 0;
    w->nruns = 0;
    w->unsorted = 0;
    w->cursor = 0;
}

/* What a journal of spec's sweep says in its header (start time and note
 * left empty). */
static void fpeg_sweep_info(const fpeg_spec *spec, fpeg_journal_info *in)
{
    memset(in, 0, sizeof *in);
    snprintf(in->spec_sha256, sizeof in->spec_sha256, "%s", spec->sha256);
    snprintf(in->cases_sha256, sizeof in->cases_sha256, "%s",
             spec->cases_sha256);
    in->ncases = (uint64_t)fpeg_spec_case_count(spec);
    in->model = (int)spec->model;
    in->integ = spec->integ;
    fpeg_journal_build_this(&in->build);
}

fpeg_sweep *fpeg_sweep_create(const fpeg_spec *spec, const char *out_path,
                              char *err, size_t errlen)
{
    if (!spec || spec->kind == FPEG_SPEC_OPTIMIZE) {
        fpeg_sweep_fail(err, errlen, FPEG_EINVAL,
                        "not a sweep spec (an optimize spec runs with 'fpeg "
                        "optimize')");
        return NULL;
    }
    if (!out_path || !out_path[0]) {
        fpeg_sweep_fail(err, errlen, FPEG_EINVAL, "no output path given");
        return NULL;
    }
    size_t n = fpeg_spec_case_count(spec);
    if (n == 0) {
        fpeg_sweep_fail(err, errlen, FPEG_EINVAL, "'%s' has no cases",
                        spec->path ? spec->path : "<spec>");
        return NULL;
    }
    fpeg_sweep *w = calloc(1, sizeof *w);
    if (!w)
        goto oom;
    w->spec = spec;
    w->n = n;
    w->out = fpeg_strdup(out_path);
    w->journal_path = malloc(strlen(out_path) + sizeof ".partial");
    w->done = calloc((n + 63) / 64, sizeof *w->done);
    if (!w->out || !w->journal_path || !w->done)
        goto oom;
    strcpy(w->journal_path, out_path);
    strcat(w->journal_path, ".partial");
    fpeg_sweep_info(spec, &w->info);
    return w;
oom:
    fpeg_sweep_destroy(w);
    fpeg_sweep_fail(err, errlen, FPEG_ENOMEM,
                    "out of memory for a sweep of %zu cases", n);
    return NULL;
}

void fpeg_sweep_destroy(fpeg_sweep *w)
{
    if (!w)
        return;
    fpeg_journal_close(w->journal);
    fpeg_sweep_drop_sides(w);
    free(w->side);
    free(w->out);
    free(w->journal_path);
    free(w->done);
    free(w->runs);
    free(w->idx);
    free(w->params);
    free(w->slab);
    free(w);
}

const char *fpeg_sweep_output(const fpeg_sweep *w)
{
    return w->out;
}
const fpeg_spec *fpeg_sweep_spec(const fpeg_sweep *w)
{
    return w->spec;
}
const char *fpeg_sweep_journal_path(const fpeg_sweep *w)
{
    return w->journal_path;
}
size_t fpeg_sweep_total(const fpeg_sweep *w)
{
    return w->n;
}
size_t fpeg_sweep_done(const fpeg_sweep *w)
{
    return w->ndone;
}
size_t fpeg_sweep_resumed(const fpeg_sweep *w)
{
    return w->resumed;
}
unsigned long long fpeg_sweep_dropped_bytes(const fpeg_sweep *w)
{
    return w->dropped;
}
const char *fpeg_sweep_start_time(const fpeg_sweep *w)
{
    return w->info.start_time;
}
const char *fpeg_sweep_note(const fpeg_sweep *w)
{
    return w->info.note;
}
size_t fpeg_sweep_status_count(const fpeg_sweep *w, fpeg_status status)
{
    return (int)status >= 0 && status < FPEG_STATUS_COUNT
               ? w->status_count[status]
               : 0;
}

/* Case i, journaled at byte off of journal src with status st, is done
 * (st FPEG_STATUS_COUNT: the caller counts its status). */
static int fpeg_sweep_mark(fpeg_sweep *w, size_t i, uint64_t src, uint64_t off,
                           fpeg_status st)
{
    fpeg_sweep_run *last = w->nruns ? &w->runs[w->nruns - 1] : NULL;
    if (last && last->src == src && last->first + last->count == i &&
        last->off + last->count * fpeg_journal_record_size() == off) {
        last->count++;
    } else {
        if (w->nruns == w->runs_cap) {
            size_t cap = w->runs_cap ? 2 * w->runs_cap : 16;
            fpeg_sweep_run *r = realloc(w->runs, cap * sizeof *r);
            if (!r)
                return -1;
            w->runs = r;
            w->runs_cap = cap;
        }
        if (last && i < last->first)
            w->unsorted = 1;
        w->runs[w->nruns++] = (fpeg_sweep_run){i, 1, off, src};
    }
    w->done[i / 64] |= (uint64_t)1 << (i % 64);
    w->ndone++;
    if ((int)st >= 0 && st < FPEG_STATUS_COUNT)
        w->status_count[st]++;
    return 0;
}

/* ------------------------------------------------- per-rank journals */

/* The journal index (fpeg_sweep_run.src) of rank's journal, added if new;
 * 0 when out of memory. */
static uint64_t fpeg_sweep_side_of(fpeg_sweep *w, int rank)
{
    for (size_t k = 0; k < w->nside; k++)
        if (w->side[k].rank == rank)
            return k + 1;
    if (w->nside == w->side_cap) {
        size_t cap = w->side_cap ? 2 * w->side_cap : 8;
        fpeg_sweep_side *sd = realloc(w->side, cap * sizeof *sd);
        if (!sd)
            return 0;
        w->side = sd;
        w->side_cap = cap;
    }
    char *p = fpeg_sweep_rank_journal_path(w->out, rank);
    if (!p)
        return 0;
    w->side[w->nside++] = (fpeg_sweep_side){rank, p, NULL};
    return w->nside;
}

/* --------------------------------------------------------- begin, resume */

int fpeg_sweep_begin(fpeg_sweep *w, const char *note, char *err, size_t errlen)
{
    int rc;
    if (w->journal)
        return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                               "sweep into '%s' already begun", w->out);
    fpeg_sweep_utc_now(w->info.start_time, sizeof w->info.start_time);
    snprintf(w->info.note, sizeof w->info.note, "%s", note ? note : "");
    w->journal =
        fpeg_journal_create(w->journal_path, &w->info, &rc, err, errlen);
    if (!w->journal)
        return rc;
    /* The main journal's lock is held: per-rank journals of an earlier run
     * (not of a live one: its rank 0 holds that lock) are stale. */
    if ((rc = fpeg_sweep_rank_remove_all(w->out, err, errlen)) != 0) {
        fpeg_journal_close(w->journal);
        w->journal = NULL;
    }
    return rc;
}

/* The separator of the engine variant in fpeg_journal_build.flags. */
#define FPEG_SWEEP_ENGINE "; engine "

/* Why journal jp (header j) does not belong to the sweep of s whose journals
 * say want, or 0.  any_engine: a per-rank journal, whose rank may have run
 * another CPU variant of this build than this process (a job's ranks may:
 * sweep_mpi.c warns); everything else about the build must match. */
static int fpeg_sweep_match(const fpeg_spec *s, const fpeg_journal_info *want,
                            const fpeg_journal_info *j, const char *jp,
                            int any_engine, char *err, size_t errlen)
{
    fpeg_journal_build mine = want->build;
    const char *theirs = strstr(j->build.flags, FPEG_SWEEP_ENGINE);
    char *at = strstr(mine.flags, FPEG_SWEEP_ENGINE);
    if (any_engine && theirs && at)
        snprintf(at, sizeof mine.flags - (size_t)(at - mine.flags), "%s",
                 theirs);
    if (strcmp(j->spec_sha256, want->spec_sha256) != 0)
        return fpeg_sweep_fail(err, errlen, FPEG_EBADFILE,
                               "spec changed since the interrupted run "
                               "(sha256 %s vs %s)",
                               want->spec_sha256, j->spec_sha256);
    if (strcmp(j->cases_sha256, want->cases_sha256) != 0)
        return fpeg_sweep_fail(err, errlen, FPEG_EBADFILE,
                               "cases file '%s' changed since the interrupted "
                               "run (sha256 %s vs %s)",
                               s->cases_path ? s->cases_path : "?",
                               want->cases_sha256, j->cases_sha256);
    if (j->ncases != want->ncases || j->model != want->model)
        return fpeg_sweep_fail(err, errlen, FPEG_EBADFILE,
                               "journal '%s' is of a sweep of %llu %s cases; "
                               "this one has %llu %s cases",
                               jp, (unsigned long long)j->ncases,
                               fpeg_model_str((fpeg_model)j->model),
                               (unsigned long long)want->ncases,
                               fpeg_model_str(s->model));
    char what[1024];
    if (fpeg_journal_build_differs(&j->build, &mine, what, sizeof what))
        return fpeg_sweep_fail(err, errlen, FPEG_EBADFILE,
                               "journal '%s' was written by another build of "
                               "fpeg (%s), whose results cannot be mixed with "
                               "this one's",
                               jp, what);
    const fpeg_integrator *a = &j->integ, *b = &want->integ;
    int same = 1;
#define FPEG_X(type, field)                                                    \
    same &= memcmp(&a->field, &b->field, sizeof a->field) == 0;
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
    if (!same)
        return fpeg_sweep_fail(err, errlen, FPEG_EBADFILE,
                               "journal '%s' was run with other integrator "
                               "settings (steps_per_cycle %d, rtol %g, "
                               "max_cycles %d)",
                               jp, a->steps_per_cycle, a->rtol, a->max_cycles);
    return 0;
}

/* Opens journal path and checks it is one of s's (info: its header;
 * any_engine: fpeg_sweep_match's). */
static fpeg_journal *fpeg_sweep_open(const fpeg_spec *s,
                                     const fpeg_journal_info *want,
                                     const char *path, int any_engine,
                                     fpeg_journal_info *info, int *rc,
                                     char *err, size_t errlen)
{
    fpeg_journal *j = fpeg_journal_open(path, info, rc, err, errlen);
    if (j && (*rc = fpeg_sweep_match(s, want, info, path, any_engine, err,
                                     errlen)) != 0) {
        fpeg_journal_close(j);
        j = NULL;
    }
    return j;
}

/* Takes over the records of journal j (path, journal index src): every
 * case not done yet.  A case journaled twice, in one journal or two, has
 * the same result bit for bit (the build is checked); the first record
 * read stands. */
static int fpeg_sweep_take(fpeg_sweep *w, fpeg_journal *j, const char *path,
                           uint64_t src, char *err, size_t errlen)
{
    for (;;) {
        uint64_t i, off = fpeg_journal_tell(j);
        fpeg_result r;
        int got = fpeg_journal_next(j, &i, &r, err, errlen);
        if (got < 0)
            return got;
        if (got == 0)
            break;
        if (i >= w->n)
            /* A whole record of a case that does not exist: the file is not
             * what it claims. */
            return fpeg_sweep_fail(err, errlen, FPEG_EBADFILE,
                                   "journal '%s' names case %llu of a sweep of "
                                   "%zu cases",
                                   path, (unsigned long long)i, w->n);
        if (!fpeg_sweep_is_done(w, (size_t)i) &&
            fpeg_sweep_mark(w, (size_t)i, src, off, r.status) != 0)
            return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
    }
    w->dropped += fpeg_journal_dropped_bytes(j);
    return 0;
}

int fpeg_sweep_resume(fpeg_sweep *w, char *err, size_t errlen)
{
    fpeg_journal_info *ji;
    int rc, *ranks = NULL;
    size_t nranks = 0;
    if (w->journal)
        return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                               "sweep into '%s' already begun", w->out);
    ji = malloc(sizeof *ji);
    if (!ji)
        return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
    fpeg_journal *j = fpeg_sweep_open(w->spec, &w->info, w->journal_path, 0, ji,
                                      &rc, err, errlen);
    if (!j) {
        free(ji);
        return rc;
    }
    w->dropped = 0;
    if ((rc = fpeg_sweep_take(w, j, w->journal_path, 0, err, errlen)) != 0)
        goto fail;
    memcpy(w->info.start_time, ji->start_time, sizeof w->info.start_time);
    memcpy(w->info.note, ji->note, sizeof w->info.note);
    /* Then every per-rank journal there is, of any rank count: read, then
     * closed again, so that the ranks of this run can append to theirs. */
    if ((rc = fpeg_sweep_rank_list(w->out, &ranks, &nranks, err, errlen)) != 0)
        goto fail;
    for (size_t k = 0; k < nranks; k++) {
        uint64_t src = fpeg_sweep_side_of(w, ranks[k]);
        if (src == 0) {
            rc = fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
            goto fail;
        }
        fpeg_journal_info *si = malloc(sizeof *si);
        const char *sp = w->side[src - 1].path;
        fpeg_journal *sj =
            si ? fpeg_sweep_open(w->spec, &w->info, sp, 1, si, &rc, err, errlen)
               : NULL;
        if (!si)
            rc = fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
        free(si);
        if (!sj)
            goto fail;
        rc = fpeg_sweep_take(w, sj, sp, src, err, errlen);
        fpeg_journal_close(sj);
        if (rc != 0)
            goto fail;
    }
    free(ranks);
    w->resumed = w->ndone;
    w->journal = j;
    free(ji);
    return 0;
fail:
    free(ranks);
    fpeg_journal_close(j);
    free(ji);
    fpeg_sweep_forget(w);
    return rc;
}

static int fpeg_sweep_reserve(fpeg_sweep *w, size_t m)
{
    if (m <= w->cap)
        return 0;
    size_t *idx = realloc(w->idx, m * sizeof *idx);
    if (idx)
        w->idx = idx;
    fpeg_params *p = realloc(w->params, m * sizeof *p);
    if (p)
        w->params = p;
    fpeg_result *r = realloc(w->slab, m * sizeof *r);
    if (r)
        w->slab = r;
    if (!idx || !p || !r)
        return FPEG_ENOMEM;
    w->cap = m;
    return 0;
}

size_t fpeg_sweep_claim(fpeg_sweep *w, size_t max_cases, size_t *first)
{
    size_t i = w->cursor, m = 0;
    while (i < w->n && fpeg_sweep_is_done(w, i)) {
        if (i % 64 == 0 && w->done[i / 64] == UINT64_MAX)
            i += 64;
        else
            i++;
    }
    if (i > w->n)
        i = w->n;
    *first = i;
    while (m < max_cases && i + m < w->n && !fpeg_sweep_is_done(w, i + m))
        m++;
    w->cursor = i + m;
    return m;
}

/* Journals results[k] of case idx[k] (k < m) and marks them done. */
static int fpeg_sweep_commit(fpeg_sweep *w, const size_t *idx,
                             const fpeg_result *results, size_t m, char *err,
                             size_t errlen)
{
    uint64_t off = fpeg_journal_tell(w->journal);
    size_t rs = fpeg_journal_record_size();
    int rc = fpeg_journal_append(w->journal, idx, results, m, err, errlen);
    if (rc != 0)
        return rc;
    for (size_t k = 0; k < m; k++)
        if (fpeg_sweep_mark(w, idx[k], 0, off + k * rs, results[k].status) != 0)
            return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
    return 0;
}

/* A begun sweep, and cases first .. first + count - 1 in it. */
static int fpeg_sweep_check_range(const fpeg_sweep *w, size_t first,
                                  size_t count, char *err, size_t errlen)
{
    if (!w->journal)
        return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                               "sweep into '%s' not begun", w->out);
    if (first > w->n || count > w->n - first)
        return fpeg_sweep_fail(err, errlen, FPEG_EINVAL,
                               "cases %zu..%zu: the sweep has %zu", first,
                               first + count - 1, w->n);
    return 0;
}

int fpeg_sweep_record(fpeg_sweep *w, size_t first, size_t count,
                      const fpeg_result *results, char *err, size_t errlen)
{
    int rc = fpeg_sweep_check_range(w, first, count, err, errlen);
    if (rc != 0)
        return rc;
    for (size_t k = 0; k < count; k++)
        if (fpeg_sweep_is_done(w, first + k))
            return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                                   "case %zu recorded twice", first + k);
    if (fpeg_sweep_reserve(w, count) != 0)
        return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM,
                               "out of memory for a slab of %zu cases", count);
    for (size_t k = 0; k < count; k++)
        w->idx[k] = first + k;
    return fpeg_sweep_commit(w, w->idx, results, count, err, errlen);
}

int fpeg_sweep_record_rank(fpeg_sweep *w, int rank, size_t first, size_t count,
                           uint64_t off, const uint64_t *status_count,
                           char *err, size_t errlen)
{
    size_t rs = fpeg_journal_record_size(), sum = 0;
    int rc = fpeg_sweep_check_range(w, first, count, err, errlen);
    if (rc != 0)
        return rc;
    for (int k = 0; k < FPEG_STATUS_COUNT; k++)
        sum += (size_t)status_count[k];
    if (sum != count)
        return fpeg_sweep_fail(err, errlen, FPEG_EINVAL,
                               "rank %d: %zu statuses for %zu cases", rank, sum,
                               count);
    for (size_t k = 0; k < count; k++)
        if (fpeg_sweep_is_done(w, first + k))
            return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                                   "case %zu recorded twice", first + k);
    uint64_t src = fpeg_sweep_side_of(w, rank);
    if (src == 0)
        return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
    for (size_t k = 0; k < count; k++)
        if (fpeg_sweep_mark(w, first + k, src, off + k * rs,
                            FPEG_STATUS_COUNT) != 0)
            return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
    for (int k = 0; k < FPEG_STATUS_COUNT; k++)
        w->status_count[k] += (size_t)status_count[k];
    return 0;
}

fpeg_journal *fpeg_sweep_rank_journal(const fpeg_spec *s, const char *out,
                                      int rank, int *rc, char *err,
                                      size_t errlen)
{
    fpeg_journal_info *want = malloc(sizeof *want), *got = malloc(sizeof *got);
    char *path = fpeg_sweep_rank_journal_path(out, rank);
    fpeg_journal *j = NULL;
    struct stat st;
    *rc = FPEG_ENOMEM;
    if (!want || !got || !path) {
        fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
        goto done;
    }
    fpeg_sweep_info(s, want);
    if (lstat(path, &st) != 0 && errno == ENOENT) {
        fpeg_sweep_utc_now(want->start_time, sizeof want->start_time);
        snprintf(want->note, sizeof want->note, "rank %d", rank);
        j = fpeg_journal_create_new(path, want, rc, err, errlen);
        goto done;
    }
    /* A resumed run's: rank 0 has read it; its records are read again to
     * find where the next one goes (a torn tail is cut off there). */
    if (!(j = fpeg_sweep_open(s, want, path, 1, got, rc, err, errlen)))
        goto done;
    for (;;) {
        uint64_t i;
        fpeg_result r;
        int n = fpeg_journal_next(j, &i, &r, err, errlen);
        if (n == 0)
            break;
        if (n < 0) {
            *rc = n;
            fpeg_journal_close(j);
            j = NULL;
            break;
        }
    }
done:
    free(want);
    free(got);
    free(path);
    return j;
}

int fpeg_sweep_step(fpeg_sweep *w, size_t max_cases, int threads, size_t *ran,
                    char *err, size_t errlen)
{
    size_t m = 0;
    if (ran)
        *ran = 0;
    if (!w->journal)
        return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                               "sweep into '%s' not begun", w->out);
    if (max_cases == 0)
        return 0;
    if (max_cases > w->n - w->ndone)
        max_cases = w->n - w->ndone;
    if (fpeg_sweep_reserve(w, max_cases) != 0)
        return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM,
                               "out of memory for a slab of %zu cases",
                               max_cases);
    while (m < max_cases) {
        size_t first, got = fpeg_sweep_claim(w, max_cases - m, &first);
        if (got == 0)
            break;
        for (size_t k = 0; k < got; k++, m++) {
            w->idx[m] = first + k;
            fpeg_spec_case_params(w->spec, first + k, &w->params[m]);
        }
    }
    if (m == 0)
        return 0;
    int rc = fpeg_run_batch(w->spec->model, &w->spec->integ, w->params, w->slab,
                            m, threads);
    if (rc != FPEG_OK) /* nothing journaled: a resume runs these again */
        return fpeg_sweep_fail(err, errlen, rc,
                               "cannot run a slab of %zu cases: %s", m,
                               fpeg_strerror(rc));
    rc = fpeg_sweep_commit(w, w->idx, w->slab, m, err, errlen);
    if (rc != 0)
        return rc;
    if (ran)
        *ran = m;
    return 0;
}

static int fpeg_sweep_run_cmp(const void *a, const void *b)
{
    const fpeg_sweep_run *x = a, *y = b;
    return x->first < y->first ? -1 : x->first > y->first;
}

/* Journal src, a per-rank one opened (and checked) on first use. */
static fpeg_journal *fpeg_sweep_journal_of(fpeg_sweep *w, uint64_t src, int *rc,
                                           char *err, size_t errlen)
{
    if (src == 0)
        return w->journal;
    fpeg_sweep_side *sd = &w->side[src - 1];
    if (!sd->j) {
        fpeg_journal_info *info = malloc(sizeof *info);
        if (!info) {
            *rc = fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
            return NULL;
        }
        sd->j = fpeg_sweep_open(w->spec, &w->info, sd->path, 1, info, rc, err,
                                errlen);
        free(info);
    }
    return sd->j;
}

int fpeg_sweep_read(fpeg_sweep *w, size_t first, size_t count, fpeg_result *out,
                    char *err, size_t errlen)
{
    uint64_t idx[256];
    size_t rs = fpeg_journal_record_size();
    int rc = fpeg_sweep_check_range(w, first, count, err, errlen);
    if (rc != 0)
        return rc;
    if (w->unsorted) {
        qsort(w->runs, w->nruns, sizeof *w->runs, fpeg_sweep_run_cmp);
        w->unsorted = 0;
    }
    /* The run holding `first`: the last one starting at or before it. */
    size_t lo = 0, hi = w->nruns;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (w->runs[mid].first <= first)
            lo = mid;
        else
            hi = mid;
    }
    while (count > 0) {
        const fpeg_sweep_run *r = lo < w->nruns ? &w->runs[lo] : NULL;
        if (!r || r->first > first || first - r->first >= r->count)
            return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                                   "case %zu of '%s' is not done", first,
                                   w->out);
        size_t m = (size_t)(r->first + r->count - first);
        if (m > count)
            m = count;
        if (m > sizeof idx / sizeof idx[0])
            m = sizeof idx / sizeof idx[0];
        fpeg_journal *j = fpeg_sweep_journal_of(w, r->src, &rc, err, errlen);
        if (!j)
            return rc;
        rc = fpeg_journal_read_at(j, r->off + (first - r->first) * rs, m, idx,
                                  out, err, errlen);
        if (rc != 0)
            return rc;
        for (size_t k = 0; k < m; k++)
            if (idx[k] != first + k)
                return fpeg_sweep_fail(
                    err, errlen, FPEG_EBADFILE,
                    "journal '%s' holds case %llu where case %zu was written",
                    r->src ? w->side[r->src - 1].path : w->journal_path,
                    (unsigned long long)idx[k], first + k);
        first += m;
        count -= m;
        out += m;
        if (first - r->first == r->count)
            lo++;
    }
    return 0;
}

static int fpeg_sweep_read_fn(void *user, size_t first, size_t count,
                              fpeg_result *out, char *err, size_t errlen)
{
    return fpeg_sweep_read(user, first, count, out, err, errlen);
}

/* The file layout of the spec: its axes, or its varied parameters over
 * `case` (columns copied out of the row-major case table into cols). */
static int fpeg_sweep_layout(const fpeg_spec *s, fpeg_h5_layout *lay,
                             fpeg_h5_coord *c, double **cols)
{
    memset(lay, 0, sizeof *lay);
    lay->model = s->model;
    *cols = NULL;
    if (s->kind == FPEG_SPEC_GRID) {
        lay->kind = FPEG_H5_GRID;
        lay->ndims = s->naxes;
        for (int k = 0; k < s->naxes; k++) {
            const fpeg_param_info *pi =
                fpeg_param_info_get((fpeg_param_id)s->axes[k].param);
            c[k].name = pi->name;
            c[k].dim = pi->dim;
            c[k].long_name = pi->long_name;
            c[k].n = s->axes[k].n;
            c[k].values = s->axes[k].values;
        }
        lay->dims = c;
        return 0;
    }
    size_t n = s->ncases, nv = (size_t)s->nvary;
    lay->kind = FPEG_H5_CASES;
    lay->ncases = n;
    lay->nvars = s->nvary;
    if (nv) {
        *cols = malloc(n * nv * sizeof **cols);
        if (!*cols)
            return FPEG_ENOMEM;
    }
    for (size_t k = 0; k < nv; k++) {
        const fpeg_param_info *pi =
            fpeg_param_info_get((fpeg_param_id)s->vary_param[k]);
        double *col = *cols + k * n;
        for (size_t i = 0; i < n; i++)
            col[i] = s->vary_values[i * nv + k];
        c[k].name = pi->name;
        c[k].dim = pi->dim;
        c[k].long_name = pi->long_name;
        c[k].n = n;
        c[k].values = col;
    }
    lay->vars = c;
    return 0;
}

int fpeg_sweep_finish(fpeg_sweep *w, const fpeg_h5_meta *meta, char *err,
                      size_t errlen)
{
    const fpeg_spec *s = w->spec;
    fpeg_h5_meta m;
    fpeg_h5_layout lay;
    fpeg_h5_coord coords[FPEG_PARAM_COUNT];
    double *cols = NULL;
    char title[512], end[FPEG_JOURNAL_TIME_LEN];
    int rc;

    if (!w->journal)
        return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                               "sweep into '%s' not begun", w->out);
    if (w->ndone != w->n)
        return fpeg_sweep_fail(err, errlen, FPEG_ESTATE,
                               "sweep into '%s' has %zu of %zu cases done",
                               w->out, w->ndone, w->n);
    if (meta)
        m = *meta;
    else
        memset(&m, 0, sizeof m);
    if (!m.title) {
        snprintf(title, sizeof title, "fpeg sweep of %s",
                 s->path ? s->path : "<spec>");
        m.title = s->title ? s->title : title;
    }
    if (!m.spec_text)
        m.spec_text = s->text;
    if (!m.spec_sha256)
        m.spec_sha256 = s->sha256;
    if (!m.spec_path)
        m.spec_path = s->path;
    if (!m.integ)
        m.integ = &s->integ;
    if (!m.start_time)
        m.start_time = w->info.start_time;
    if (!m.end_time) {
        fpeg_sweep_utc_now(end, sizeof end);
        m.end_time = end;
    }
    if (fpeg_sweep_layout(s, &lay, coords, &cols) != 0)
        return fpeg_sweep_fail(err, errlen, FPEG_ENOMEM, "out of memory");
    rc = fpeg_h5_write_sweep_from(w->out, &lay, fpeg_sweep_read_fn, w, &m, err,
                                  errlen);
    free(cols);
    if (rc != 0)
        return rc;
    /* The file is in place: the journals have served.  The per-rank ones
     * first (after a kill between, --resume runs their cases again and
     * writes the same file), then the main one, unlinked while holding its
     * lock. */
    rc = fpeg_sweep_rank_remove_all(w->out, err, errlen);
    fpeg_sweep_drop_sides(w);
    if (rc == 0)
        rc = fpeg_journal_remove(w->journal_path, err, errlen);
    fpeg_journal_close(w->journal);
    w->journal = NULL;
    return rc;
}
