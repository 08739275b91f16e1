/* Library-level tests of the sweep driver and its journal:
 *  - journal round trip (header fields, records bit for bit), a torn last
 *    record and a damaged record detected and dropped, new records appended
 *    after a torn tail, foreign / damaged / other-version files refused, a
 *    journal held by another open refused;
 *  - a small grid run in slabs equals fpeg_run_case per case bit for bit,
 *    for several slab sizes and thread counts;
 *  - an interrupted sweep (destroyed after a few slabs) resumes to the same
 *    results; a changed spec is refused; finish writes the file and removes
 *    the journal; finish before the end is refused;
 *  - per-rank journals (the MPI driver's, written here without MPI): rank 0
 *    records cases other ranks journaled; a serial resume takes over every
 *    one there is (a case rank 0 never heard of, one in two journals, a torn
 *    tail), finish reads from all and removes them, begin removes stale
 *    ones, another sweep's is refused, one of a rank on another CPU
 *    variant of this build is taken, one of other build flags is not;
 *  - count_invalid / any_valid / estimate on a grid with invalid cases.
 * Scratch files go to $FPEG_TEST_TMP (default /tmp/fpeg_test_sweep). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fpeg/engine.h"
#include "fpeg/spec.h"
#include "fpeg/sweep.h"
#include "journal.h"
#include "sweep_rank.h"
#include "testutil.h"

static char scratch[1024];

static void path_in(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", scratch, name);
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

/* Bitwise equality of two results (NaN payloads included). */
static int same_result(const fpeg_result *a, const fpeg_result *b)
{
    return a->status == b->status && !memcmp(a->v, b->v, sizeof a->v) &&
           !memcmp(&a->w_gas, &b->w_gas, sizeof a->w_gas) &&
           !memcmp(&a->e_load, &b->e_load, sizeof a->e_load) &&
           !memcmp(&a->e_visc, &b->e_visc, sizeof a->e_visc) &&
           !memcmp(&a->q_added, &b->q_added, sizeof a->q_added) &&
           !memcmp(&a->u_scav, &b->u_scav, sizeof a->u_scav);
}

/* High-entropy synthetic results with NaN holes and every status. */
static void synth(fpeg_result *r, size_t i)
{
    for (int k = 0; k < FPEG_OUT_COUNT; k++)
        r->v[k] = ((i * 3 + (size_t)k) % 7 == 0)
                      ? NAN
                      : ((double)i + 1.0) * 2.385 - (double)k * 0.173;
    r->status = (fpeg_status)(i % FPEG_STATUS_COUNT);
    r->w_gas = 1.0 / ((double)i + 3.0);
    r->e_load = -(double)i * 0.731;
    r->e_visc = 0.0;
    r->q_added = 1e-300 * (double)i;
    r->u_scav = NAN;
}

static void make_info(fpeg_journal_info *in)
{
    memset(in, 0, sizeof *in);
    snprintf(in->spec_sha256, sizeof in->spec_sha256, "%064d", 7);
    in->spec_sha256[0] = 'a';
    snprintf(in->cases_sha256, sizeof in->cases_sha256, "%s", "");
    in->ncases = 1000003;
    in->model = FPEG_MODEL_REALGAS;
    fpeg_integrator_default(&in->integ);
    in->integ.steps_per_cycle = 317;
    in->integ.rtol = 2.385e-9;
    in->integ.t_max = 1.25;
    in->integ.adapt_steps = 0;
    snprintf(in->start_time, sizeof in->start_time, "2024-05-01T12:34:56Z");
    snprintf(in->note, sizeof in->note,
             "2024-05-01T12:34:56Z fpeg sweep x.yaml "
             "'with space'");
}

static void write_records(fpeg_journal *j, size_t first, size_t n)
{
    size_t idx[16];
    fpeg_result r[16];
    char err[256];
    for (size_t k = 0; k < n; k++) {
        idx[k] = 1000 + 13 * (first + k);
        synth(&r[k], first + k);
    }
    CHECK(fpeg_journal_append(j, idx, r, n, err, sizeof err) == 0, "%s", err);
}

/* Reads all records; checks they are records first.. of write_records. */
static size_t read_records(fpeg_journal *j, size_t expect)
{
    size_t got = 0;
    uint64_t i;
    fpeg_result r, want;
    char err[256];
    int rc;
    while ((rc = fpeg_journal_next(j, &i, &r, err, sizeof err)) == 1) {
        synth(&want, got);
        CHECK(i == 1000 + 13 * got, "record %zu has index %llu", got,
              (unsigned long long)i);
        CHECK(same_result(&r, &want), "record %zu differs", got);
        got++;
    }
    CHECK(rc == 0, "next failed: %s", err);
    CHECK(got == expect, "read %zu records, expected %zu", got, expect);
    return got;
}

static void flip_byte(const char *path, long off)
{
    int fd = open(path, O_RDWR);
    unsigned char c;
    CHECK(fd >= 0, "open %s", path);
    if (fd < 0)
        return;
    CHECK(pread(fd, &c, 1, off) == 1, "pread");
    c ^= 0x5a;
    CHECK(pwrite(fd, &c, 1, off) == 1, "pwrite");
    close(fd);
}

static void test_journal(void)
{
    char path[1100], err[512];
    fpeg_journal_info in, out;
    int rc;
    const long rec = (long)fpeg_journal_record_size();
    path_in(path, sizeof path, "j.partial");
    make_info(&in);

    fpeg_journal *j = fpeg_journal_create(path, &in, &rc, err, sizeof err);
    CHECK(j && rc == 0, "create: %s", err);
    if (!j)
        return;
    long hsize = file_size(path);
    CHECK(hsize > 252, "header of %ld bytes", hsize);
    write_records(j, 0, 3);
    write_records(j, 3, 2);
    CHECK(file_size(path) == hsize + 5 * rec, "size %ld", file_size(path));

    /* A second open of a held journal is refused (flock per open file). */
    fpeg_journal *j2 = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(!j2 && rc == FPEG_EBUSY && strstr(err, "in use"),
          "second open: rc %d '%s'", rc, err);
    fpeg_journal_close(j2);
    fpeg_journal_close(j);

    /* Round trip. */
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(j && rc == 0, "open: %s", err);
    if (!j)
        return;
    CHECK(!strcmp(out.spec_sha256, in.spec_sha256), "sha %s", out.spec_sha256);
    CHECK(!strcmp(out.cases_sha256, ""), "cases sha '%s'", out.cases_sha256);
    CHECK(out.ncases == 1000003, "ncases %llu", (unsigned long long)out.ncases);
    CHECK(out.model == FPEG_MODEL_REALGAS, "model %d", out.model);
    CHECK(out.integ.steps_per_cycle == 317 && out.integ.rtol == 2.385e-9 &&
              out.integ.t_max == 1.25 && out.integ.adapt_steps == 0 &&
              out.integ.max_cycles == in.integ.max_cycles &&
              out.integ.accelerate == in.integ.accelerate &&
              out.integ.time_transform == in.integ.time_transform,
          "integrator differs");
    CHECK(!strcmp(out.start_time, in.start_time), "start '%s'", out.start_time);
    CHECK(!strcmp(out.note, in.note), "note '%s'", out.note);
    read_records(j, 5);
    CHECK(fpeg_journal_dropped_bytes(j) == 0, "dropped %llu",
          (unsigned long long)fpeg_journal_dropped_bytes(j));
    fpeg_journal_close(j);

    /* A torn last record (kill -9 inside a write) is dropped ... */
    CHECK(truncate(path, hsize + 5 * rec - 10) == 0, "truncate");
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(j != NULL, "open torn: %s", err);
    if (!j)
        return;
    read_records(j, 4);
    CHECK((long)fpeg_journal_dropped_bytes(j) == rec - 10, "dropped %llu",
          (unsigned long long)fpeg_journal_dropped_bytes(j));
    /* ... and new records go where it was. */
    write_records(j, 4, 2);
    fpeg_journal_close(j);
    CHECK(file_size(path) == hsize + 6 * rec, "size after append %ld",
          file_size(path));
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(j != NULL, "reopen: %s", err);
    if (!j)
        return;
    read_records(j, 6);
    fpeg_journal_close(j);

    /* A damaged record in the middle: it and everything after are dropped. */
    flip_byte(path, hsize + 2 * rec + 40);
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(j != NULL, "open damaged: %s", err);
    if (!j)
        return;
    read_records(j, 2);
    CHECK((long)fpeg_journal_dropped_bytes(j) == 4 * rec, "dropped %llu",
          (unsigned long long)fpeg_journal_dropped_bytes(j));
    fpeg_journal_close(j);

    /* A damaged header (a byte of the note) is refused. */
    flip_byte(path, hsize - 12);
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(!j && rc == FPEG_EBADFILE && strstr(err, "damaged header"),
          "damaged header: rc %d '%s'", rc, err);
    fpeg_journal_close(j);

    /* Another format version is refused with both versions named. */
    flip_byte(path, hsize - 12);
    flip_byte(path, 8);
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(!j && rc == FPEG_EBADFILE && strstr(err, "format version"),
          "version: rc %d '%s'", rc, err);
    fpeg_journal_close(j);

    /* Not a journal at all. */
    FILE *f = fopen(path, "w");
    CHECK(f != NULL, "fopen");
    if (f) {
        fputs("model: otto\n", f);
        fclose(f);
    }
    j = fpeg_journal_open(path, &out, &rc, err, sizeof err);
    CHECK(!j && rc == FPEG_EBADFILE && strstr(err, "not an fpeg"),
          "foreign: rc %d '%s'", rc, err);
    fpeg_journal_close(j);
    j = fpeg_journal_open("/nonexistent/dir/x.partial", &out, &rc, err,
                          sizeof err);
    CHECK(!j && rc == FPEG_EIO && strstr(err, "x.partial"),
          "missing: rc %d '%s'", rc, err);

    CHECK(fpeg_journal_remove(path, err, sizeof err) == 0, "remove: %s", err);
    CHECK(!exists(path), "journal still there");
    CHECK(fpeg_journal_remove(path, err, sizeof err) == 0,
          "removing a missing journal: %s", err);
}

/* 4 x 3 otto grid; the eta_comb = 1.5 row is invalid (cases 6..8 of 12). */
static const char grid_text[] =
    "model: otto\n"
    "parameters: {mass: 4.4 kg}\n"
    "axes:\n"
    "  eta_comb: {values: [0.45, 0.6, 1.5, 0.8]}\n"
    "  stroke: {from: 31 mm, to: 36 mm, num: 3}\n"
    "integrator: {steps_per_cycle: 96, rtol: 1e-8}\n";

static fpeg_spec *grid_spec(const char *text)
{
    char err[512];
    fpeg_spec *s = fpeg_spec_parse(text, strlen(text), "grid.yaml",
                                   FPEG_SPEC_EXPECT_SWEEP, err, sizeof err);
    CHECK(s != NULL, "spec: %s", err);
    return s;
}

/* Runs the whole sweep in slabs of `slab` on `threads`; NULL on failure. */
static fpeg_sweep *run_all(const fpeg_spec *s, const char *out, size_t slab,
                           int threads)
{
    char err[512];
    fpeg_sweep *w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(w != NULL, "create: %s", err);
    if (!w)
        return NULL;
    CHECK(fpeg_sweep_begin(w, "note", err, sizeof err) == 0, "begin: %s", err);
    size_t steps = 0, ran;
    while (fpeg_sweep_done(w) < fpeg_sweep_total(w) && steps < 1000) {
        CHECK(fpeg_sweep_step(w, slab, threads, &ran, err, sizeof err) == 0,
              "step: %s", err);
        CHECK(ran > 0 && ran <= slab, "ran %zu of a slab of %zu", ran, slab);
        steps++;
    }
    size_t n = fpeg_sweep_total(w);
    CHECK(steps == (n + slab - 1) / slab, "%zu steps for %zu cases / %zu",
          steps, n, slab);
    CHECK(fpeg_sweep_step(w, slab, threads, &ran, err, sizeof err) == 0 &&
              ran == 0,
          "a step after the end ran %zu", ran);
    return w;
}

static void test_sweep_runs(void)
{
    char out[1100], err[512];
    fpeg_spec *s = grid_spec(grid_text);
    if (!s)
        return;
    size_t n = fpeg_spec_case_count(s);
    CHECK(n == 12, "n = %zu", n);
    path_in(out, sizeof out, "grid.h5");
    remove(out);

    /* Reference: one case at a time through fpeg_run_case. */
    fpeg_result ref[12];
    for (size_t i = 0; i < n; i++) {
        fpeg_params p;
        fpeg_spec_case_params(s, i, &p);
        fpeg_run_case(s->model, &s->integ, &p, &ref[i]);
    }
    for (size_t i = 0; i < n; i++)
        CHECK((ref[i].status == FPEG_STATUS_INVALID) == (i >= 6 && i < 9),
              "case %zu: status %s", i, fpeg_status_str(ref[i].status));
    CHECK(ref[0].status == FPEG_STATUS_OK, "case 0 is %s",
          fpeg_status_str(ref[0].status));

    static const size_t slabs[] = {1, 5, 12, 100};
    for (int t = 1; t <= 2; t++)
        for (size_t k = 0; k < sizeof slabs / sizeof slabs[0]; k++) {
            fpeg_sweep *w = run_all(s, out, slabs[k], t);
            if (!w)
                continue;
            fpeg_result r[12];
            CHECK(fpeg_sweep_read(w, 0, n, r, err, sizeof err) == 0, "read: %s",
                  err);
            for (size_t i = 0; i < n; i++)
                CHECK(same_result(&r[i], &ref[i]),
                      "slab %zu, %d threads: case %zu differs from "
                      "fpeg_run_case",
                      slabs[k], t, i);
            CHECK(exists(fpeg_sweep_journal_path(w)), "no journal");
            fpeg_sweep_destroy(w);
        }

    /* Interrupted after two slabs of 5 (10 done), then resumed. */
    fpeg_sweep *w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(w != NULL, "%s", err);
    if (!w)
        goto done;
    size_t ran;
    CHECK(fpeg_sweep_finish(w, NULL, err, sizeof err) == FPEG_ESTATE,
          "finish before begin");
    CHECK(fpeg_sweep_step(w, 5, 1, &ran, err, sizeof err) == FPEG_ESTATE,
          "step before begin");
    CHECK(fpeg_sweep_begin(w, "first run", err, sizeof err) == 0, "%s", err);
    /* A second sweep into the same output is refused while this one runs. */
    fpeg_sweep *busy = fpeg_sweep_create(s, out, err, sizeof err);
    if (busy) {
        int rc = fpeg_sweep_begin(busy, NULL, err, sizeof err);
        CHECK(rc == FPEG_EBUSY && strstr(err, "in use"),
              "second begin: rc %d '%s'", rc, err);
        rc = fpeg_sweep_resume(busy, err, sizeof err);
        CHECK(rc == FPEG_EBUSY, "second resume: rc %d '%s'", rc, err);
        fpeg_sweep_destroy(busy);
    }
    char start[40];
    snprintf(start, sizeof start, "%s", fpeg_sweep_start_time(w));
    CHECK(strlen(start) == 20 && start[10] == 'T' && start[19] == 'Z',
          "start time '%s'", start);
    CHECK(fpeg_sweep_step(w, 5, 2, &ran, err, sizeof err) == 0 && ran == 5,
          "%s", err);
    CHECK(fpeg_sweep_step(w, 5, 2, &ran, err, sizeof err) == 0 && ran == 5,
          "%s", err);
    CHECK(fpeg_sweep_finish(w, NULL, err, sizeof err) == FPEG_ESTATE &&
              strstr(err, "10 of 12"),
          "finish with 10 of 12 done: '%s'", err);
    fpeg_sweep_destroy(w);
    CHECK(!exists(out), "an output after an interruption");

    /* A changed spec (one comment more) does not take over the journal. */
    char changed[sizeof grid_text + 32];
    snprintf(changed, sizeof changed, "%s# edited\n", grid_text);
    fpeg_spec *s2 = grid_spec(changed);
    if (s2) {
        fpeg_sweep *w2 = fpeg_sweep_create(s2, out, err, sizeof err);
        CHECK(w2 != NULL, "%s", err);
        if (w2) {
            int rc = fpeg_sweep_resume(w2, err, sizeof err);
            CHECK(rc == FPEG_EBADFILE &&
                      strstr(err, "spec changed since the interrupted run") &&
                      strstr(err, s->sha256) && strstr(err, s2->sha256),
                  "changed spec: rc %d '%s'", rc, err);
            CHECK(fpeg_sweep_done(w2) == 0, "took %zu cases",
                  fpeg_sweep_done(w2));
            fpeg_sweep_destroy(w2);
        }
        fpeg_spec_destroy(s2);
    }

    w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(w != NULL, "%s", err);
    if (!w)
        goto done;
    CHECK(fpeg_sweep_resume(w, err, sizeof err) == 0, "resume: %s", err);
    CHECK(fpeg_sweep_done(w) == 10 && fpeg_sweep_resumed(w) == 10,
          "resumed %zu", fpeg_sweep_done(w));
    CHECK(!strcmp(fpeg_sweep_start_time(w), start), "start time %s vs %s",
          fpeg_sweep_start_time(w), start);
    CHECK(!strcmp(fpeg_sweep_note(w), "first run"), "note '%s'",
          fpeg_sweep_note(w));
    CHECK(fpeg_sweep_step(w, 100, 1, &ran, err, sizeof err) == 0 && ran == 2,
          "the rest: ran %zu: %s", ran, err);
    fpeg_result r[12];
    CHECK(fpeg_sweep_read(w, 0, n, r, err, sizeof err) == 0, "read: %s", err);
    for (size_t i = 0; i < n; i++)
        CHECK(same_result(&r[i], &ref[i]), "resumed: case %zu differs", i);
    CHECK(fpeg_sweep_finish(w, NULL, err, sizeof err) == 0, "finish: %s", err);
    CHECK(exists(out), "no output");
    CHECK(!exists(fpeg_sweep_journal_path(w)), "journal left behind");
    fpeg_sweep_destroy(w);

    /* Resuming with no journal is an error that names it. */
    w = fpeg_sweep_create(s, out, err, sizeof err);
    if (w) {
        int rc = fpeg_sweep_resume(w, err, sizeof err);
        CHECK(rc == FPEG_EIO && strstr(err, ".partial"),
              "no journal: rc %d '%s'", rc, err);
        fpeg_sweep_destroy(w);
    }
done:
    fpeg_spec_destroy(s);
}

/* Cases run elsewhere (as MPI ranks do): claimed in runs, recorded out of
 * order, read back from the journal, resumed with a hole, finished. */
/* Every case of s run alone (ref) and the cases of each status (want). */
static void reference(const fpeg_spec *s, fpeg_result *ref, size_t *want)
{
    memset(want, 0, FPEG_STATUS_COUNT * sizeof *want);
    for (size_t i = 0; i < fpeg_spec_case_count(s); i++) {
        fpeg_params p;
        fpeg_spec_case_params(s, i, &p);
        fpeg_run_case(s->model, &s->integ, &p, &ref[i]);
        want[ref[i].status]++;
    }
}

/* A resumed sweep w of n cases holds ref (read back bit for bit), want[k]
 * of them with status k. */
static void check_resumed(fpeg_sweep *w, const fpeg_result *ref, size_t n,
                          const size_t *want)
{
    fpeg_result got[16];
    char err[512];
    CHECK(n <= 16 && fpeg_sweep_read(w, 0, n, got, err, sizeof err) == 0,
          "%s", err);
    for (size_t i = 0; i < n && i < 16; i++)
        CHECK(same_result(&got[i], &ref[i]), "resumed: case %zu", i);
    for (int k = 0; k < FPEG_STATUS_COUNT; k++)
        CHECK(fpeg_sweep_status_count(w, (fpeg_status)k) == want[k],
              "status %d: %zu, want %zu", k,
              fpeg_sweep_status_count(w, (fpeg_status)k), want[k]);
}

static void test_sweep_out_of_order(void)
{
    char out[1100], err[512];
    fpeg_spec *s = grid_spec(grid_text);
    if (!s)
        return;
    size_t n = fpeg_spec_case_count(s), first[4], count[4];
    fpeg_result ref[12], got[12];
    size_t want[FPEG_STATUS_COUNT];
    reference(s, ref, want);
    path_in(out, sizeof out, "ooo.h5");
    remove(out);
    fpeg_sweep *w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(w != NULL, "%s", err);
    if (!w)
        goto done;
    CHECK(fpeg_sweep_record(w, 0, 1, ref, err, sizeof err) == FPEG_ESTATE,
          "record before begin");
    CHECK(fpeg_sweep_begin(w, NULL, err, sizeof err) == 0, "%s", err);
    static const size_t ask[4] = {5, 4, 100, 7};
    for (int k = 0; k < 4; k++)
        count[k] = fpeg_sweep_claim(w, ask[k], &first[k]);
    CHECK(first[0] == 0 && count[0] == 5 && first[1] == 5 && count[1] == 4 &&
              first[2] == 9 && count[2] == 3 && count[3] == 0,
          "claims %zu+%zu %zu+%zu %zu+%zu %zu", first[0], count[0], first[1],
          count[1], first[2], count[2], count[3]);
    /* The last run back first, then the first; the middle one is lost. */
    CHECK(fpeg_sweep_record(w, 9, 3, ref + 9, err, sizeof err) == 0, "%s",
          err);
    CHECK(fpeg_sweep_record(w, 0, 5, ref, err, sizeof err) == 0, "%s", err);
    CHECK(fpeg_sweep_record(w, 4, 2, ref + 4, err, sizeof err) == FPEG_ESTATE,
          "case 4 recorded twice: %s", err);
    CHECK(fpeg_sweep_record(w, 11, 2, ref + 11, err, sizeof err) ==
              FPEG_EINVAL,
          "case 12 of 12 recorded");
    CHECK(fpeg_sweep_done(w) == 8, "done %zu", fpeg_sweep_done(w));
    CHECK(fpeg_sweep_read(w, 9, 3, got + 9, err, sizeof err) == 0 &&
              fpeg_sweep_read(w, 0, 5, got, err, sizeof err) == 0,
          "read: %s", err);
    for (size_t i = 0; i < n; i++)
        if (i < 5 || i >= 9)
            CHECK(same_result(&got[i], &ref[i]), "case %zu read back", i);
    CHECK(fpeg_sweep_read(w, 3, 3, got, err, sizeof err) == FPEG_ESTATE &&
              strstr(err, "case 5 "),
          "reading a case not done: '%s'", err);
    CHECK(fpeg_sweep_finish(w, NULL, err, sizeof err) == FPEG_ESTATE,
          "finish with a hole");
    fpeg_sweep_destroy(w);

    /* Resumed: the hole is what is left; the records come back in place. */
    w = fpeg_sweep_create(s, out, err, sizeof err);
    if (!w)
        goto done;
    CHECK(fpeg_sweep_resume(w, err, sizeof err) == 0, "resume: %s", err);
    CHECK(fpeg_sweep_resumed(w) == 8, "resumed %zu", fpeg_sweep_resumed(w));
    count[0] = fpeg_sweep_claim(w, 100, &first[0]);
    CHECK(first[0] == 5 && count[0] == 4, "claim after resume: %zu+%zu",
          first[0], count[0]);
    CHECK(fpeg_sweep_record(w, 5, 4, ref + 5, err, sizeof err) == 0, "%s",
          err);
    check_resumed(w, ref, n, want);
    CHECK(fpeg_sweep_finish(w, NULL, err, sizeof err) == 0, "finish: %s",
          err);
    CHECK(exists(out) && !exists(fpeg_sweep_journal_path(w)),
          "output and journal after finish");
    fpeg_sweep_destroy(w);
done:
    remove(out);
    fpeg_spec_destroy(s);
}

/* Rank k's journal of s into out holds ref[first .. first + n - 1] (written
 * as an MPI worker does); returns the byte offset of the first record. */
static uint64_t rank_append(const fpeg_spec *s, const char *out, int rank,
                            const fpeg_result *ref, size_t first, size_t n)
{
    char err[512];
    int rc;
    size_t idx[12];
    uint64_t off = 0;
    fpeg_journal *j = fpeg_sweep_rank_journal(s, out, rank, &rc, err,
                                              sizeof err);
    CHECK(j != NULL, "rank %d journal: %s", rank, err);
    if (!j)
        return 0;
    for (size_t k = 0; k < n; k++)
        idx[k] = first + k;
    off = fpeg_journal_tell(j);
    CHECK(fpeg_journal_append(j, idx, ref + first, n, err, sizeof err) == 0,
          "rank %d append: %s", rank, err);
    fpeg_journal_close(j);
    return off;
}

/* Rank's journal of s into out, created afresh with this build's identity
 * but the engine part of its flags replaced by tail (NULL: as it is),
 * holding ref[first .. first + n - 1].  1 when written. */
static int build_journal(const fpeg_spec *s, const char *out, int rank,
                         const char *tail, const fpeg_result *ref,
                         size_t first, size_t n)
{
    fpeg_journal_info in;
    char err[512], *path = fpeg_sweep_rank_journal_path(out, rank);
    size_t idx[12];
    int rc, ok = 0;
    if (!path)
        return 0;
    memset(&in, 0, sizeof in);
    snprintf(in.spec_sha256, sizeof in.spec_sha256, "%s", s->sha256);
    snprintf(in.cases_sha256, sizeof in.cases_sha256, "%s", s->cases_sha256);
    in.ncases = fpeg_spec_case_count(s);
    in.model = (int)s->model;
    in.integ = s->integ;
    fpeg_journal_build_this(&in.build);
    char *at = strstr(in.build.flags, "; engine ");
    if (tail && at)
        snprintf(at, sizeof in.build.flags - (size_t)(at - in.build.flags),
                 "%s", tail);
    remove(path);
    fpeg_journal *j = fpeg_journal_create_new(path, &in, &rc, err, sizeof err);
    CHECK(j != NULL, "%s", err);
    for (size_t k = 0; k < n; k++)
        idx[k] = first + k;
    if (j)
        ok = fpeg_journal_append(j, idx, ref + first, n, err, sizeof err) == 0;
    fpeg_journal_close(j);
    free(path);
    return ok;
}

static void count_status(const fpeg_result *r, size_t n, uint64_t *count)
{
    memset(count, 0, FPEG_STATUS_COUNT * sizeof *count);
    for (size_t k = 0; k < n; k++)
        count[r[k].status]++;
}

/* Per-rank journals (the MPI driver's, driven here without MPI): rank 0
 * records what ranks journaled elsewhere; a serial resume takes over every
 * per-rank journal there is, with a case a rank journaled but rank 0 never
 * heard of, a case in two journals, a torn tail in one; finish reads from
 * all and removes them; begin removes stale ones; a per-rank journal of
 * another sweep is refused. */
static void test_sweep_rank_journals(void)
{
    char out[1100], err[512], r1[1200], r2[1200], r3[1200], r9[1200];
    fpeg_spec *s = grid_spec(grid_text);
    if (!s)
        return;
    size_t n = fpeg_spec_case_count(s), first, got_n;
    fpeg_result ref[12], got[12];
    uint64_t st[FPEG_STATUS_COUNT];
    size_t want[FPEG_STATUS_COUNT];
    reference(s, ref, want);
    path_in(out, sizeof out, "ranks.h5");
    snprintf(r1, sizeof r1, "%s.partial.r1", out);
    snprintf(r2, sizeof r2, "%s.partial.r2", out);
    snprintf(r3, sizeof r3, "%s.partial.r3", out);
    snprintf(r9, sizeof r9, "%s.partial.r9", out);
    remove(out);
    /* A stale per-rank journal of an earlier run, and a file of that name
     * that is not one: begin removes both. */
    {
        FILE *f = fopen(r9, "w");
        if (f) {
            fputs("not a journal", f);
            fclose(f);
        }
    }
    fpeg_sweep *w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(w != NULL, "%s", err);
    if (!w)
        goto done;
    CHECK(fpeg_sweep_begin(w, "ranks", err, sizeof err) == 0, "%s", err);
    fpeg_sweep_destroy(w);
    rank_append(s, out, 3, ref, 0, 2);
    w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(fpeg_sweep_begin(w, "ranks", err, sizeof err) == 0, "%s", err);
    CHECK(!exists(r9) && !exists(r3), "stale per-rank journals after begin");

    /* Rank 1 ran 0..4 and said so; rank 2 ran 9..11 and was killed before
     * it could; rank 0 ran 5..6; rank 3 journaled case 0 again. */
    CHECK(fpeg_sweep_claim(w, 5, &first) == 5 && first == 0, "claim");
    uint64_t off = rank_append(s, out, 1, ref, 0, 5);
    count_status(ref, 5, st);
    st[0]++;
    CHECK(fpeg_sweep_record_rank(w, 1, 0, 5, off, st, err, sizeof err) ==
              FPEG_EINVAL,
          "statuses that do not add up: %s", err);
    st[0]--;
    CHECK(fpeg_sweep_record_rank(w, 1, 0, 5, off, st, err, sizeof err) == 0,
          "%s", err);
    count_status(ref + 4, 1, st);
    CHECK(fpeg_sweep_record_rank(w, 1, 4, 1, off, st, err, sizeof err) ==
              FPEG_ESTATE,
          "case 4 recorded twice: %s", err);
    CHECK(fpeg_sweep_record(w, 5, 2, ref + 5, err, sizeof err) == 0, "%s",
          err);
    rank_append(s, out, 2, ref, 9, 3);
    rank_append(s, out, 3, ref, 0, 1);
    CHECK(fpeg_sweep_done(w) == 7, "done %zu", fpeg_sweep_done(w));
    CHECK(fpeg_sweep_read(w, 0, 7, got, err, sizeof err) == 0, "read: %s",
          err);
    for (size_t i = 0; i < 7; i++)
        CHECK(same_result(&got[i], &ref[i]), "case %zu read back", i);
    fpeg_sweep_destroy(w); /* killed */

    /* A torn tail in rank 2's journal: half of a record more. */
    {
        FILE *f = fopen(r2, "ab");
        char junk[100];
        memset(junk, 0x5a, sizeof junk);
        if (f) {
            fwrite(junk, 1, sizeof junk, f);
            fclose(f);
        }
    }
    w = fpeg_sweep_create(s, out, err, sizeof err);
    if (!w)
        goto done;
    CHECK(fpeg_sweep_resume(w, err, sizeof err) == 0, "resume: %s", err);
    CHECK(fpeg_sweep_resumed(w) == 10, "resumed %zu of 10",
          fpeg_sweep_resumed(w));
    CHECK(fpeg_sweep_dropped_bytes(w) == 100, "dropped %llu",
          fpeg_sweep_dropped_bytes(w));
    got_n = fpeg_sweep_claim(w, 100, &first);
    CHECK(first == 7 && got_n == 2, "claim after resume: %zu+%zu", first,
          got_n);
    /* Rank 2 of the resumed run appends after its torn tail. */
    off = rank_append(s, out, 2, ref, 7, 2);
    CHECK(off == (uint64_t)file_size(r2) - 2 * fpeg_journal_record_size(),
          "rank 2 appended at %llu, file %ld", (unsigned long long)off,
          file_size(r2));
    count_status(ref + 7, 2, st);
    CHECK(fpeg_sweep_record_rank(w, 2, 7, 2, off, st, err, sizeof err) == 0,
          "%s", err);
    check_resumed(w, ref, n, want);
    CHECK(fpeg_sweep_finish(w, NULL, err, sizeof err) == 0, "finish: %s",
          err);
    CHECK(exists(out) && !exists(fpeg_sweep_journal_path(w)) && !exists(r1) &&
              !exists(r2) && !exists(r3),
          "output and journals after finish");
    fpeg_sweep_destroy(w);

    /* A per-rank journal of another sweep is refused on resume. */
    remove(out);
    w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(fpeg_sweep_begin(w, NULL, err, sizeof err) == 0, "%s", err);
    fpeg_sweep_destroy(w);
    {
        char changed[sizeof grid_text + 32];
        snprintf(changed, sizeof changed, "%s# edited\n", grid_text);
        fpeg_spec *s2 = grid_spec(changed);
        if (s2) {
            rank_append(s2, out, 4, ref, 0, 1);
            fpeg_spec_destroy(s2);
        }
    }
    w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(fpeg_sweep_resume(w, err, sizeof err) == FPEG_EBADFILE &&
              strstr(err, "spec changed"),
          "another sweep's per-rank journal: '%s'", err);
    CHECK(fpeg_sweep_begin(w, NULL, err, sizeof err) == 0, "%s", err);
    snprintf(r9, sizeof r9, "%s.partial.r4", out);
    CHECK(!exists(r9), "begin after a refused resume keeps '%s'", r9);
    fpeg_sweep_destroy(w);

    /* A rank on another CPU variant of this build (a mixed cluster): its
     * journal is taken; one of other build flags is refused. */
    CHECK(build_journal(s, out, 5, "; engine other-isa", ref, 0, 3) &&
              build_journal(s, out, 6, NULL, ref, 3, 9),
          "journals of another engine");
    w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(fpeg_sweep_resume(w, err, sizeof err) == 0 &&
              fpeg_sweep_resumed(w) == n,
          "a rank of another CPU variant: resumed %zu: %s",
          fpeg_sweep_resumed(w), err);
    check_resumed(w, ref, n, want);
    fpeg_sweep_destroy(w);
    CHECK(build_journal(s, out, 5, " -ffast-math; engine other-isa", ref, 0,
                        3),
          "journal of other flags");
    w = fpeg_sweep_create(s, out, err, sizeof err);
    CHECK(fpeg_sweep_resume(w, err, sizeof err) == FPEG_EBADFILE &&
              strstr(err, "build flags"),
          "a rank of other build flags: '%s'", err);
    CHECK(fpeg_sweep_begin(w, NULL, err, sizeof err) == 0, "%s", err);
    fpeg_sweep_destroy(w);
done:
    {
        char jp[1200];
        snprintf(jp, sizeof jp, "%s.partial", out);
        remove(jp);
    }
    remove(out);
    fpeg_spec_destroy(s);
}

static void test_planning(void)
{
    fpeg_spec *s = grid_spec(grid_text);
    char msg[512] = "";
    size_t first = 99;
    if (!s)
        return;
    CHECK(fpeg_sweep_count_invalid(s, &first, msg, sizeof msg) == 3,
          "invalid count");
    CHECK(first == 6 && strstr(msg, "eta_comb"), "first %zu '%s'", first, msg);
    CHECK(fpeg_sweep_any_valid(s, msg, sizeof msg) == 1, "any valid");
    size_t used = 0;
    double per = fpeg_sweep_estimate(s, 64, &used);
    CHECK(used == 12 && isfinite(per) && per > 0 && per < 1.0,
          "estimate %g s per case on %zu", per, used);
    per = fpeg_sweep_estimate(s, 3, &used);
    CHECK(used == 3 && isfinite(per) && per > 0, "estimate %g on %zu", per,
          used);
    CHECK(fpeg_sweep_threads(3) == 3 && fpeg_sweep_threads(0) >= 1, "threads");
    {
        /* The measured throughput: every case of a small spec, on the
         * threads asked for; a cap on the cases; at least one batch even
         * with no time to spend. */
        fpeg_sweep_rate rate;
        CHECK(fpeg_sweep_measure(s, 2, 2048, 1.0, &rate) == FPEG_OK &&
                  rate.cases == 12 && rate.threads == 2 && rate.seconds > 0 &&
                  rate.rate > 0 &&
                  fabs(rate.rate * rate.seconds - 12.0) < 1e-9 * 12.0,
              "measure: %zu cases in %g s on %d threads", rate.cases,
              rate.seconds, rate.threads);
        CHECK(fpeg_sweep_measure(s, 1, 5, 0.0, &rate) == FPEG_OK &&
                  rate.cases == 5 && rate.threads == 1 && rate.rate > 0,
              "measure, 5 cases: %zu on %d", rate.cases, rate.threads);
    }
    fpeg_spec_destroy(s);

    static const char all_bad[] = "model: otto\n"
                                  "axes:\n"
                                  "  eta_comb: {values: [1.25, 2.5]}\n";
    s = grid_spec(all_bad);
    if (!s)
        return;
    msg[0] = '\0';
    CHECK(fpeg_sweep_any_valid(s, msg, sizeof msg) == 0 &&
              strstr(msg, "eta_comb") && strstr(msg, "1.25"),
          "all invalid: '%s'", msg);
    CHECK(fpeg_sweep_count_invalid(s, NULL, NULL, 0) == 2, "count");
    fpeg_spec_destroy(s);
}

int main(void)
{
    const char *env = getenv("FPEG_TEST_TMP");
    snprintf(scratch, sizeof scratch, "%s",
             env && env[0] ? env : "/tmp/fpeg_test_sweep");
    if (mkdir(scratch, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "cannot create %s: %s\n", scratch, strerror(errno));
        return 1;
    }
    test_journal();
    test_sweep_runs();
    test_sweep_out_of_order();
    test_sweep_rank_journals();
    test_planning();
    return fpeg_test_finish("test_sweep");
}
