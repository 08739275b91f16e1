/* fpeg: `fpeg optimize` over MPI ranks (see opt_mpi.h).
 *
 * The protocol, all point to point on MPI_COMM_WORLD, all bytes:
 *   0 -> k  CMD  fpeg_mpi_opt_cmd: a batch share, a set of searches, or stop.
 *   k -> 0  REPLY int32: FPEG_OK when it can take it (the buffers fit), else
 *           the fpeg_err (rank 0 then runs the share itself and sends no
 *           DATA).
 *   0 -> k  DATA the share: count fpeg_params, or the packed searches.
 *   k -> 0  REPLY fpeg_mpi_opt_reply {rc, bytes}, then (rc FPEG_OK) REPLY
 *           the results: count fpeg_result, or the packed searches.
 * Packed searches: for each, a uint64 length, then fpeg_opt_run_pack's
 * bytes padded to 8 (the doubles of the next one stay aligned). */
#define _POSIX_C_SOURCE 200809L

#include "opt_mpi.h"

#include <limits.h>
#include <math.h>
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "opt_impl.h"
#include "sweep_mpi.h"

enum { FPEG_TAG_OPT_CMD = 16, FPEG_TAG_OPT_DATA, FPEG_TAG_OPT_REPLY };

enum { FPEG_MPI_OPT_STOP, FPEG_MPI_OPT_BATCH, FPEG_MPI_OPT_SEARCH };

typedef struct {
    int32_t kind, model, threads, pad;
    uint64_t count;      /* cases of the batch share, or searches */
    uint64_t bytes;      /* the packed searches' bytes */
    double seconds_left; /* searches: until max_time (INFINITY: none) */
    fpeg_integrator integ;
    char spec_sha256[72]; /* searches: the spec rank 0 read */
} fpeg_mpi_opt_cmd;

typedef struct {
    int32_t rc, pad;
    uint64_t bytes;
} fpeg_mpi_opt_reply;

static int fpeg_mpi_opt_released = 0;
/* what each rank ran (FPEG_MPI_STATS) */
static size_t fpeg_mpi_batches = 0, *fpeg_mpi_batch_cases = NULL;
static size_t fpeg_mpi_stages = 0, *fpeg_mpi_stage_searches = NULL;

static void fpeg_mpi_opt_send(const void *buf, size_t bytes, int to, int tag)
{
    MPI_Send(buf, (int)bytes, MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

static void fpeg_mpi_opt_recv(void *buf, size_t bytes, int from, int tag)
{
    MPI_Recv(buf, (int)bytes, MPI_BYTE, from, tag, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
}

/* The per-rank counters, allocated on first use; NULL without memory. */
static size_t *fpeg_mpi_counts(size_t **c)
{
    if (!*c)
        *c = calloc((size_t)fpeg_mpi_size(), sizeof **c);
    return *c;
}

/* ------------------------------------------------------------- batches */

/* Share k of n cases over size ranks: contiguous, sizes differing by one. */
static void fpeg_mpi_share(size_t n, int size, int k, size_t *first,
                           size_t *count)
{
    size_t base = n / (size_t)size, extra = n % (size_t)size, kk = (size_t)k;
    *first = kk * base + (kk < extra ? kk : extra);
    *count = base + (kk < extra ? 1 : 0);
}

int fpeg_mpi_batch(void *user, fpeg_model model, const fpeg_integrator *in,
                   const fpeg_params *cases, fpeg_result *results, size_t n,
                   int threads)
{
    int size = fpeg_mpi_size(), rc = FPEG_OK;
    size_t first, count, *per = fpeg_mpi_counts(&fpeg_mpi_batch_cases);
    int32_t *ready = calloc((size_t)size, sizeof *ready);
    (void)user;
    if (!ready)
        return FPEG_ENOMEM;
    /* Each worker hears its share's size and says whether it can take it;
     * the share of one that cannot is run here. */
    for (int k = 1; k < size; k++) {
        fpeg_mpi_opt_cmd c;
        memset(&c, 0, sizeof c);
        fpeg_mpi_share(n, size, k, &first, &count);
        c.kind = FPEG_MPI_OPT_BATCH;
        c.count = count;
        c.model = (int32_t)model;
        c.threads = threads;
        c.integ = *in;
        fpeg_mpi_opt_send(&c, sizeof c, k, FPEG_TAG_OPT_CMD);
    }
    for (int k = 1; k < size; k++) {
        fpeg_mpi_opt_recv(&ready[k], sizeof ready[k], k, FPEG_TAG_OPT_REPLY);
        fpeg_mpi_share(n, size, k, &first, &count);
        if (ready[k] == FPEG_OK && count)
            fpeg_mpi_opt_send(cases + first, count * sizeof *cases, k,
                              FPEG_TAG_OPT_DATA);
    }
    fpeg_mpi_batches++;
    for (int k = 0; k < size && rc == FPEG_OK; k++) {
        fpeg_mpi_share(n, size, k, &first, &count);
        if ((k == 0 || ready[k] != FPEG_OK) && count)
            rc = fpeg_run_batch(model, in, cases + first, results + first,
                                count, threads);
        if (per)
            per[ready[k] == FPEG_OK ? k : 0] += count;
    }
    for (int k = 1; k < size; k++) {
        fpeg_mpi_opt_reply r;
        fpeg_mpi_share(n, size, k, &first, &count);
        if (ready[k] != FPEG_OK || !count)
            continue;
        fpeg_mpi_opt_recv(&r, sizeof r, k, FPEG_TAG_OPT_REPLY);
        if (r.rc == FPEG_OK)
            fpeg_mpi_opt_recv(results + first, count * sizeof *results, k,
                              FPEG_TAG_OPT_REPLY);
        else if (rc == FPEG_OK)
            rc = (int)r.rc;
    }
    free(ready);
    return rc;
}

/* A worker's batch share: c announced it. */
static int fpeg_mpi_serve_batch(const fpeg_mpi_opt_cmd *c, fpeg_params **cases,
                                fpeg_result **res, size_t *cap)
{
    size_t m = (size_t)c->count;
    int32_t ready = FPEG_OK;
    fpeg_mpi_opt_reply r = {FPEG_OK, 0, 0};
    if (fpeg_mpi_reserve(cases, res, cap, m) != 0)
        ready = FPEG_ENOMEM; /* rank 0 runs this share itself */
    fpeg_mpi_opt_send(&ready, sizeof ready, 0, FPEG_TAG_OPT_REPLY);
    if (ready != FPEG_OK || m == 0)
        return ready;
    fpeg_mpi_opt_recv(*cases, m * sizeof **cases, 0, FPEG_TAG_OPT_DATA);
    r.rc = fpeg_run_batch((fpeg_model)c->model, &c->integ, *cases, *res, m,
                          c->threads);
    r.bytes = r.rc == FPEG_OK ? m * sizeof **res : 0;
    fpeg_mpi_opt_send(&r, sizeof r, 0, FPEG_TAG_OPT_REPLY);
    if (r.rc == FPEG_OK)
        fpeg_mpi_opt_send(*res, r.bytes, 0, FPEG_TAG_OPT_REPLY);
    return r.rc;
}

/* ------------------------------------------------------------ searches */

static size_t fpeg_mpi_pad8(size_t n)
{
    return (n + 7) & ~(size_t)7;
}

/* Bytes of runs[i] for i = first, first + step, ... < k, packed (now, or
 * at most once they have run: bound). */
static size_t fpeg_mpi_packed(fpeg_opt_run *const *runs, int k, int first,
                              int step, int bound)
{
    size_t b = 0;
    for (int i = first; i < k; i += step)
        b += sizeof(uint64_t) +
             fpeg_mpi_pad8(bound ? fpeg_opt_run_packed_bound(runs[i])
                                 : fpeg_opt_run_packed_size(runs[i]));
    return b;
}

static void fpeg_mpi_pack(fpeg_opt_run *const *runs, int k, int first,
                          int step, unsigned char *buf)
{
    for (int i = first; i < k; i += step) {
        uint64_t len = (uint64_t)fpeg_opt_run_packed_size(runs[i]);
        memcpy(buf, &len, sizeof len);
        buf += sizeof len;
        memset(buf, 0, fpeg_mpi_pad8((size_t)len));
        fpeg_opt_run_pack(runs[i], buf);
        buf += fpeg_mpi_pad8((size_t)len);
    }
}

/* Unpacks into runs[first], runs[first + step], ... from bytes of
 * fpeg_mpi_pack; done[i] set for each one unpacked.  FPEG_OK, or the first
 * failure (those not unpacked keep their state). */
static int fpeg_mpi_unpack(fpeg_opt_run *const *runs, int k, int first,
                           int step, const fpeg_opt_problem *P,
                           const unsigned char *buf, size_t bytes, char *done)
{
    size_t at = 0;
    for (int i = first; i < k; i += step) {
        uint64_t len;
        if (bytes - at < sizeof len)
            return FPEG_EINVAL;
        memcpy(&len, buf + at, sizeof len);
        at += sizeof len;
        if (len > bytes - at || fpeg_mpi_pad8((size_t)len) > bytes - at)
            return FPEG_EINVAL;
        int rc = fpeg_opt_run_unpack(runs[i], P, buf + at, (size_t)len);
        if (rc != FPEG_OK)
            return rc;
        if (done)
            done[i] = 1;
        at += fpeg_mpi_pad8((size_t)len);
    }
    return at == bytes ? FPEG_OK : FPEG_EINVAL;
}

/* Runs runs[first], runs[first + step], ... here, on `threads` threads. */
static void fpeg_mpi_run_here(const fpeg_opt_problem *P,
                              fpeg_opt_run *const *runs, int k, int first,
                              int step, const char *skip, int threads)
{
    int m = 0;
    fpeg_opt_run **sel = malloc((size_t)k * sizeof *sel);
    for (int i = first; i < k; i += step)
        if (!skip || !skip[i]) {
            if (sel)
                sel[m++] = runs[i];
            else
                fpeg_opt_search_exec(runs[i]);
        }
    if (sel) {
        fpeg_opt_problem Q = *P;
        Q.searches = NULL; /* here, not through the hook again */
        fpeg_opt_exec(&Q, sel, m, threads);
    }
    free(sel);
}

int fpeg_mpi_searches(void *user, fpeg_opt_search *const *runs, int k,
                      int threads)
{
    const fpeg_spec *s = user;
    const fpeg_opt_problem *P = runs[0]->P;
    int size = fpeg_mpi_size();
    int32_t *ready = calloc((size_t)size, sizeof *ready);
    size_t *bytes = calloc((size_t)size, sizeof *bytes), most = 0;
    char *done = calloc((size_t)k, 1);
    size_t *per = fpeg_mpi_counts(&fpeg_mpi_stage_searches);
    unsigned char *buf = NULL, *back = NULL;
    double left = isfinite(P->deadline) ? P->deadline - fpeg_opt_now()
                                        : INFINITY;
    size_t most_back = 0;
    for (int w = 1; ready && bytes && w < size; w++) {
        size_t b = fpeg_mpi_packed(runs, k, w, size, 1);
        bytes[w] = fpeg_mpi_packed(runs, k, w, size, 0);
        if (bytes[w] > most)
            most = bytes[w];
        if (b > most_back)
            most_back = b;
    }
    /* Room for the largest share sent and for the largest coming back, so
     * no answer is ever refused for want of memory. */
    if (most_back <= INT_MAX) {
        buf = malloc(most ? most : 1);
        back = malloc(most_back ? most_back : 1);
    }
    if (!ready || !bytes || !done || !buf || !back) {
        free(ready);
        free(bytes);
        free(done);
        free(buf);
        free(back);
        return FPEG_ENOMEM; /* nothing sent: they all run here */
    }
    /* Search i goes to rank i mod size: every rank, rank 0 too, gets its
     * share; the workers first, so they run while rank 0 runs its own. */
    for (int w = 1; w < size; w++) {
        fpeg_mpi_opt_cmd c;
        memset(&c, 0, sizeof c);
        c.kind = FPEG_MPI_OPT_SEARCH;
        c.count = (uint64_t)(w < k ? (k - w + size - 1) / size : 0);
        c.bytes = bytes[w];
        c.threads = threads;
        c.seconds_left = left;
        snprintf(c.spec_sha256, sizeof c.spec_sha256, "%s", s->sha256);
        fpeg_mpi_opt_send(&c, sizeof c, w, FPEG_TAG_OPT_CMD);
    }
    for (int w = 1; w < size; w++) {
        fpeg_mpi_opt_recv(&ready[w], sizeof ready[w], w, FPEG_TAG_OPT_REPLY);
        if (ready[w] == FPEG_OK && bytes[w]) {
            fpeg_mpi_pack(runs, k, w, size, buf);
            fpeg_mpi_opt_send(buf, bytes[w], w, FPEG_TAG_OPT_DATA);
        }
    }
    fpeg_mpi_stages++;
    fpeg_mpi_run_here(P, runs, k, 0, size, NULL, threads);
    if (per)
        per[0] += (size_t)((k + size - 1) / size);
    for (int w = 1; w < size; w++) {
        fpeg_mpi_opt_reply r = {FPEG_OK, 0, 0};
        int urc = ready[w];
        if (ready[w] == FPEG_OK && bytes[w]) {
            fpeg_mpi_opt_recv(&r, sizeof r, w, FPEG_TAG_OPT_REPLY);
            urc = r.rc;
            if (r.rc == FPEG_OK && r.bytes > most_back) {
                urc = FPEG_EINVAL; /* cannot be: the worker says how much */
            } else if (r.rc == FPEG_OK) {
                fpeg_mpi_opt_recv(back, (size_t)r.bytes, w,
                                  FPEG_TAG_OPT_REPLY);
                urc = fpeg_mpi_unpack(runs, k, w, size, P, back,
                                      (size_t)r.bytes, done);
            }
        }
        if (urc != FPEG_OK) {
            /* what it could not run or send back runs here */
            fpeg_mpi_run_here(P, runs, k, w, size, done, threads);
            if (per)
                for (int i = w; i < k; i += size)
                    per[0] += !done[i];
        }
        if (per)
            for (int i = w; i < k; i += size)
                per[w] += done[i] != 0;
    }
    free(ready);
    free(bytes);
    free(done);
    free(buf);
    free(back);
    return FPEG_OK;
}

/* A worker's searches: c announced them. */
static int fpeg_mpi_serve_searches(const fpeg_mpi_opt_cmd *c,
                                   const fpeg_spec *s, fpeg_opt_problem *P)
{
    int k = (int)c->count, rc = FPEG_OK;
    int32_t ready = FPEG_OK;
    fpeg_mpi_opt_reply r = {FPEG_OK, 0, 0};
    unsigned char *in = NULL, *out = NULL;
    fpeg_opt_run *runs = NULL, **sel = NULL;
    char sha[sizeof c->spec_sha256];
    memcpy(sha, c->spec_sha256, sizeof sha);
    sha[sizeof sha - 1] = '\0';
    if (strcmp(sha, s->sha256) != 0)
        ready = FPEG_EINVAL; /* another spec than rank 0's: it runs them */
    else if (k > 0) {
        in = malloc((size_t)c->bytes);
        runs = calloc((size_t)k, sizeof *runs);
        sel = malloc((size_t)k * sizeof *sel);
        if (!in || !runs || !sel)
            ready = FPEG_ENOMEM;
    }
    fpeg_mpi_opt_send(&ready, sizeof ready, 0, FPEG_TAG_OPT_REPLY);
    if (ready != FPEG_OK || k == 0 || c->bytes == 0) {
        free(in);
        free(runs);
        free(sel);
        return ready;
    }
    fpeg_mpi_opt_recv(in, (size_t)c->bytes, 0, FPEG_TAG_OPT_DATA);
    P->deadline = isfinite(c->seconds_left) ? fpeg_opt_now() + c->seconds_left
                                            : INFINITY;
    for (int i = 0; i < k; i++)
        sel[i] = &runs[i];
    rc = fpeg_mpi_unpack(sel, k, 0, 1, P, in, (size_t)c->bytes, NULL);
    if (rc == FPEG_OK) {
        fpeg_opt_exec(P, sel, k, c->threads);
        r.bytes = fpeg_mpi_packed(sel, k, 0, 1, 0);
        out = r.bytes <= INT_MAX ? malloc((size_t)r.bytes) : NULL;
        if (out)
            fpeg_mpi_pack(sel, k, 0, 1, out);
        else
            rc = FPEG_ENOMEM;
    }
    r.rc = rc;
    if (rc != FPEG_OK)
        r.bytes = 0;
    fpeg_mpi_opt_send(&r, sizeof r, 0, FPEG_TAG_OPT_REPLY);
    if (rc == FPEG_OK)
        fpeg_mpi_opt_send(out, (size_t)r.bytes, 0, FPEG_TAG_OPT_REPLY);
    for (int i = 0; i < k; i++)
        fpeg_opt_evals_free(&runs[i].log);
    free(in);
    free(out);
    free(runs);
    free(sel);
    return rc;
}

/* ---------------------------------------------------------- the loop */

static void fpeg_mpi_print_counts(const char *what, size_t n,
                                  const size_t *per)
{
    fprintf(stderr, "fpeg: optimize: %zu %s run by rank:", n, what);
    for (int k = 0; k < fpeg_mpi_size(); k++)
        fprintf(stderr, "%s %zu", k ? "," : "", per[k]);
    fputc('\n', stderr);
}

void fpeg_mpi_opt_release(void)
{
    fpeg_mpi_opt_cmd c;
    if (fpeg_mpi_opt_released)
        return;
    if (getenv("FPEG_MPI_STATS")) {
        /* "N sample batches; cases run by rank: a, b" */
        if (fpeg_mpi_batch_cases)
            fpeg_mpi_print_counts("sample batches; cases", fpeg_mpi_batches,
                                  fpeg_mpi_batch_cases);
        if (fpeg_mpi_stage_searches)
            fpeg_mpi_print_counts("search stages; searches",
                                  fpeg_mpi_stages, fpeg_mpi_stage_searches);
    }
    free(fpeg_mpi_batch_cases);
    free(fpeg_mpi_stage_searches);
    fpeg_mpi_batch_cases = fpeg_mpi_stage_searches = NULL;
    memset(&c, 0, sizeof c);
    c.kind = FPEG_MPI_OPT_STOP;
    for (int k = 1; k < fpeg_mpi_size(); k++)
        fpeg_mpi_opt_send(&c, sizeof c, k, FPEG_TAG_OPT_CMD);
    fpeg_mpi_opt_released = 1;
}

int fpeg_mpi_opt_serve(const fpeg_spec *s, const fpeg_opt_options *op)
{
    fpeg_params *cases = NULL;
    fpeg_result *res = NULL;
    fpeg_opt_problem P;
    fpeg_opt_options o = *op;
    size_t cap = 0;
    int rc = FPEG_OK;
    o.batch = NULL;
    o.searches = NULL; /* a worker runs what it is given here */
    fpeg_opt_problem_init(&P, s, &o, fpeg_opt_now());
    fpeg_opt_algo_parse(s->opt.algorithm, &P.algo, NULL, 0);
    for (;;) {
        fpeg_mpi_opt_cmd c;
        int crc = FPEG_OK;
        fpeg_mpi_opt_recv(&c, sizeof c, 0, FPEG_TAG_OPT_CMD);
        if (c.kind == FPEG_MPI_OPT_BATCH)
            crc = fpeg_mpi_serve_batch(&c, &cases, &res, &cap);
        else if (c.kind == FPEG_MPI_OPT_SEARCH)
            crc = fpeg_mpi_serve_searches(&c, s, &P);
        else
            break;
        if (crc != FPEG_OK && rc == FPEG_OK)
            rc = crc;
    }
    free(cases);
    free(res);
    return rc;
}
