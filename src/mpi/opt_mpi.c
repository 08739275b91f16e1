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

#include <omp.h>
#include <pthread.h>

#include "clock.h"
#include "mpi_wait.h"
#include "opt_impl.h"
#include "sweep_mpi.h"

enum { FPEG_TAG_OPT_CMD = 16, FPEG_TAG_OPT_DATA, FPEG_TAG_OPT_REPLY };

enum { FPEG_MPI_OPT_STOP, FPEG_MPI_OPT_BATCH, FPEG_MPI_OPT_SEARCH };

typedef struct {
    int32_t kind, model; /* a worker runs on its own threads */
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
/* seconds the search stages took */
static double fpeg_mpi_t_stages = 0.0;

static void fpeg_mpi_opt_send(const void *buf, size_t bytes, int to, int tag)
{
    MPI_Send(buf, (int)bytes, MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

static void fpeg_mpi_opt_recv(void *buf, size_t bytes, int from, int tag)
{
    MPI_Recv(buf, (int)bytes, MPI_BYTE, from, tag, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
}

/* Receives what src sends with tag, sleeping while it waits (mpi_wait.h). */
static void fpeg_mpi_poll_recv(void *buf, size_t bytes, int src, int tag)
{
    fpeg_mpi_poll(NULL, 0, src, tag, MPI_STATUS_IGNORE);
    fpeg_mpi_opt_recv(buf, bytes, src, tag);
}

/* Rank 0 says once per rank that a worker could not take its share (rank 0
 * then runs it: the answer is the same, only slower).  A worker's stderr
 * goes nowhere, so rank 0 speaks for it. */
static void fpeg_mpi_refused(int rank, int rc)
{
    static char *told = NULL;
    if (!told)
        told = calloc((size_t)fpeg_mpi_size(), 1);
    if (told && told[rank])
        return;
    if (told)
        told[rank] = 1;
    fprintf(stderr,
            "fpeg: optimize: warning: rank %d could not take its share (%s): "
            "rank 0 runs it\n",
            rank,
            rc == FPEG_EINVAL ? "it read another spec than rank 0: every rank "
                                "must see the same files"
                              : fpeg_strerror(rc));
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
        c.integ = *in;
        fpeg_mpi_opt_send(&c, sizeof c, k, FPEG_TAG_OPT_CMD);
    }
    for (int k = 1; k < size; k++) {
        fpeg_mpi_poll_recv(&ready[k], sizeof ready[k], k, FPEG_TAG_OPT_REPLY);
        if (ready[k] != FPEG_OK)
            fpeg_mpi_refused(k, ready[k]);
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
        fpeg_mpi_poll_recv(&r, sizeof r, k, FPEG_TAG_OPT_REPLY);
        if (r.rc == FPEG_OK) {
            fpeg_mpi_opt_recv(results + first, count * sizeof *results, k,
                              FPEG_TAG_OPT_REPLY);
        } else {
            /* it could not run it: here, then */
            fpeg_mpi_refused(k, r.rc);
            if (rc == FPEG_OK)
                rc = fpeg_run_batch(model, in, cases + first, results + first,
                                    count, threads);
            if (per) {
                per[k] -= count;
                per[0] += count;
            }
        }
    }
    free(ready);
    return rc;
}

/* A worker's batch share: c announced it. */
static int fpeg_mpi_serve_batch(const fpeg_mpi_opt_cmd *c, int threads,
                                fpeg_params **cases, fpeg_result **res,
                                size_t *cap)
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
                          threads);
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

/* Bytes of sel[0..m-1], packed: now, or (bound) at most once they ran. */
static size_t fpeg_mpi_packed(fpeg_opt_run *const *sel, int m, int bound)
{
    size_t b = 0;
    for (int i = 0; i < m; i++)
        b += sizeof(uint64_t) +
             fpeg_mpi_pad8(bound ? fpeg_opt_run_packed_bound(sel[i])
                                 : fpeg_opt_run_packed_size(sel[i]));
    return b;
}

static void fpeg_mpi_pack(fpeg_opt_run *const *sel, int m, unsigned char *buf)
{
    for (int i = 0; i < m; i++) {
        uint64_t len = (uint64_t)fpeg_opt_run_packed_size(sel[i]);
        memcpy(buf, &len, sizeof len);
        buf += sizeof len;
        memset(buf, 0, fpeg_mpi_pad8((size_t)len));
        fpeg_opt_run_pack(sel[i], buf);
        buf += fpeg_mpi_pad8((size_t)len);
    }
}

/* Unpacks sel[0..m-1] from bytes of fpeg_mpi_pack: FPEG_OK, or the first
 * failure, with *got (may be NULL) the number unpacked (the rest keep
 * their state). */
static int fpeg_mpi_unpack(fpeg_opt_run *const *sel, int m,
                           const fpeg_opt_problem *P, const unsigned char *buf,
                           size_t bytes, int *got)
{
    size_t at = 0;
    int rc = FPEG_OK, i;
    for (i = 0; i < m && rc == FPEG_OK; i++) {
        uint64_t len;
        if (bytes - at < sizeof len)
            break;
        memcpy(&len, buf + at, sizeof len);
        at += sizeof len;
        if (len > bytes - at || fpeg_mpi_pad8((size_t)len) > bytes - at)
            break;
        rc = fpeg_opt_run_unpack(sel[i], P, buf + at, (size_t)len);
        at += fpeg_mpi_pad8((size_t)len);
    }
    if (got)
        *got = rc == FPEG_OK ? i : i - 1;
    if (rc == FPEG_OK && (i < m || at != bytes))
        rc = FPEG_EINVAL;
    return rc;
}

/* The searches of one stage: a shared queue (next) that the lead (rank 0's
 * main thread) takes bundles of a rank's share from for the workers, one
 * bundle in flight per worker (the next when it comes back, while any is
 * left), and rank 0's own pool (opt_pool.c, on a thread of its own) takes
 * searches from one at a time once the workers have theirs. */
typedef struct {
    const fpeg_opt_problem *P;
    const fpeg_spec *s;
    fpeg_opt_run *const *runs;
    int k, size, threads, next;
    /* per worker: its bundle in flight (nb searches at bundle[w * cap]),
     * and the room for it going out and coming back */
    int cap, *nb;
    fpeg_opt_run **bundle;
    unsigned char *buf, *back;
    size_t backcap;
    size_t *per;
} fpeg_mpi_stage;

/* The next search of the queue, or -1. */
static int fpeg_mpi_take(fpeg_mpi_stage *S)
{
    int i;
#pragma omp atomic capture
    i = S->next++;
    return i < S->k ? i : -1;
}

/* One more search run by rank 0 (its threads count at once). */
static void fpeg_mpi_count_here(fpeg_mpi_stage *S)
{
    if (S->per) {
#pragma omp atomic
        S->per[0]++;
    }
}

/* Runs bundle w here (a worker could not take it or send it back): the
 * searches it did send back are finished, the rest run on this thread. */
static void fpeg_mpi_take_back(fpeg_mpi_stage *S, int w, int from)
{
    for (int i = from; i < S->nb[w]; i++) {
        fpeg_opt_search_exec(S->bundle[w * S->cap + i]);
        fpeg_mpi_count_here(S);
    }
    S->nb[w] = 0;
}

/* Hands worker w its next bundle from the queue, if any is left. */
static void fpeg_mpi_give_bundle(fpeg_mpi_stage *S, int w)
{
    fpeg_opt_run **b = &S->bundle[w * S->cap];
    fpeg_mpi_opt_cmd c;
    int32_t ready = FPEG_OK;
    int m = 0, i;
    while (m < S->cap && (i = fpeg_mpi_take(S)) >= 0)
        b[m++] = S->runs[i];
    S->nb[w] = m;
    if (m == 0)
        return;
    memset(&c, 0, sizeof c);
    c.kind = FPEG_MPI_OPT_SEARCH;
    c.count = (uint64_t)m;
    c.bytes = fpeg_mpi_packed(b, m, 0);
    /* what is left now: a bundle handed out late gets less */
    c.seconds_left =
        isfinite(S->P->deadline) ? S->P->deadline - fpeg_clock() : INFINITY;
    snprintf(c.spec_sha256, sizeof c.spec_sha256, "%s", S->s->sha256);
    /* Room for the bundle both ways, so an answer is never refused for want
     * of memory: else it runs here. */
    size_t need = fpeg_mpi_packed(b, m, 1);
    if (need > S->backcap || !S->buf) {
        unsigned char *nbuf = need <= INT_MAX ? realloc(S->buf, need) : NULL;
        unsigned char *nback = nbuf ? realloc(S->back, need) : NULL;
        if (nbuf)
            S->buf = nbuf;
        if (nback) {
            S->back = nback;
            S->backcap = need;
        }
        if (!nbuf || !nback) {
            fpeg_mpi_take_back(S, w, 0);
            return;
        }
    }
    fpeg_mpi_opt_send(&c, sizeof c, w, FPEG_TAG_OPT_CMD);
    fpeg_mpi_poll_recv(&ready, sizeof ready, w, FPEG_TAG_OPT_REPLY);
    if (ready != FPEG_OK) {
        fpeg_mpi_refused(w, ready);
        fpeg_mpi_take_back(S, w, 0);
        return;
    }
    fpeg_mpi_pack(b, m, S->buf);
    fpeg_mpi_opt_send(S->buf, (size_t)c.bytes, w, FPEG_TAG_OPT_DATA);
}

/* Takes back worker w's finished bundle (its reply is waiting). */
static void fpeg_mpi_collect_bundle(fpeg_mpi_stage *S, int w)
{
    fpeg_mpi_opt_reply r;
    int got = 0, m = S->nb[w];
    fpeg_mpi_opt_recv(&r, sizeof r, w, FPEG_TAG_OPT_REPLY);
    if (r.rc != FPEG_OK)
        fpeg_mpi_refused(w, r.rc);
    if (r.rc == FPEG_OK && r.bytes <= S->backcap) {
        fpeg_mpi_opt_recv(S->back, (size_t)r.bytes, w, FPEG_TAG_OPT_REPLY);
        fpeg_mpi_unpack(&S->bundle[w * S->cap], m, S->P, S->back,
                        (size_t)r.bytes, &got);
    } else if (r.rc == FPEG_OK) {
        /* larger than its bound cannot be; take the message all the same */
        unsigned char *tmp = malloc((size_t)r.bytes);
        if (tmp)
            fpeg_mpi_opt_recv(tmp, (size_t)r.bytes, w, FPEG_TAG_OPT_REPLY);
        free(tmp);
    }
    if (S->per)
        S->per[w] += (size_t)got;
    fpeg_mpi_take_back(S, w, got);
}

/* Rank 0's own searches: its pool takes them from the queue. */
static int fpeg_mpi_pool_take(void *user)
{
    fpeg_mpi_stage *S = user;
    int i = fpeg_mpi_take(S);
    if (i >= 0)
        fpeg_mpi_count_here(S);
    return i;
}

static void *fpeg_mpi_pool_main(void *user)
{
    fpeg_mpi_stage *S = user;
    fpeg_opt_problem Q = *S->P;
    Q.op.searches = NULL; /* here, not through the hook again */
    if (fpeg_opt_pool_run(&Q, S->runs, S->k, fpeg_mpi_pool_take, S,
                          S->threads) != FPEG_OK) {
        /* no pool (no thread or memory): this thread runs rank 0's share,
         * one search after the other (it makes no MPI call) */
        for (int i; (i = fpeg_mpi_pool_take(S)) >= 0;)
            fpeg_opt_search_exec(S->runs[i]);
    }
    return NULL;
}

/* Rank 0's lead (its main thread: every MPI call is its, as
 * MPI_THREAD_FUNNELED wants): bundles out to the workers, then rank 0's
 * pool started on a thread of its own, then bundles back (and out again
 * while any is left) until none is in flight.  Without a thread for the
 * pool it runs searches itself between looks. */
static void fpeg_mpi_lead_stage(fpeg_mpi_stage *S)
{
    pthread_t pool;
    for (int w = 1; w < S->size; w++)
        fpeg_mpi_give_bundle(S, w);
    int alone = pthread_create(&pool, NULL, fpeg_mpi_pool_main, S) != 0;
    for (;;) {
        int flag = 0, busy = 0, i;
        MPI_Status st;
        for (int w = 1; w < S->size; w++)
            busy += S->nb[w] > 0;
        if (!busy)
            break;
        if (alone) {
            /* no pool: a search of its own between looks */
            MPI_Iprobe(MPI_ANY_SOURCE, FPEG_TAG_OPT_REPLY, MPI_COMM_WORLD,
                       &flag, &st);
            if (!flag && (i = fpeg_mpi_take(S)) >= 0) {
                fpeg_opt_search_exec(S->runs[i]);
                fpeg_mpi_count_here(S);
                continue;
            }
        }
        if (!flag)
            fpeg_mpi_poll(NULL, 0, MPI_ANY_SOURCE, FPEG_TAG_OPT_REPLY, &st);
        fpeg_mpi_collect_bundle(S, st.MPI_SOURCE);
        fpeg_mpi_give_bundle(S, st.MPI_SOURCE);
    }
    for (int i; alone && (i = fpeg_mpi_take(S)) >= 0;) {
        fpeg_opt_search_exec(S->runs[i]);
        fpeg_mpi_count_here(S);
    }
    if (!alone)
        pthread_join(pool, NULL);
}

int fpeg_mpi_searches(void *user, fpeg_opt_search *const *runs, int k,
                      int threads)
{
    fpeg_mpi_stage S;
    memset(&S, 0, sizeof S);
    S.P = runs[0]->P;
    S.s = user;
    S.runs = runs;
    S.k = k;
    S.size = fpeg_mpi_size();
    S.threads = threads > 0 ? threads : omp_get_max_threads();
    S.per = fpeg_mpi_counts(&fpeg_mpi_stage_searches);
    /* a rank's share: its pool runs them together (opt_pool.c) */
    S.cap = (k + S.size - 1) / S.size;
    S.nb = calloc((size_t)S.size, sizeof *S.nb);
    S.bundle = malloc((size_t)S.size * (size_t)S.cap * sizeof *S.bundle);
    if (!S.nb || !S.bundle) {
        free(S.nb);
        free(S.bundle);
        return FPEG_ENOMEM; /* nothing sent: they all run here */
    }
    fpeg_mpi_stages++;
    double t0 = fpeg_clock();
    fpeg_mpi_lead_stage(&S);
    fpeg_mpi_t_stages += fpeg_clock() - t0;
    free(S.nb);
    free(S.bundle);
    free(S.buf);
    free(S.back);
    return FPEG_OK;
}

/* A worker's searches: c announced them. */
static int fpeg_mpi_serve_searches(const fpeg_mpi_opt_cmd *c, int threads,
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
    P->deadline =
        isfinite(c->seconds_left) ? fpeg_clock() + c->seconds_left : INFINITY;
    for (int i = 0; i < k; i++)
        sel[i] = &runs[i];
    rc = fpeg_mpi_unpack(sel, k, P, in, (size_t)c->bytes, NULL);
    if (rc == FPEG_OK) {
        fpeg_opt_exec(P, sel, k, threads);
        r.bytes = fpeg_mpi_packed(sel, k, 0);
        out = r.bytes <= INT_MAX ? malloc((size_t)r.bytes) : NULL;
        if (out)
            fpeg_mpi_pack(sel, k, out);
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

static void fpeg_mpi_print_counts(const char *what, size_t n, const size_t *per)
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
        if (fpeg_mpi_stage_searches) {
            fpeg_mpi_print_counts("search stages; searches", fpeg_mpi_stages,
                                  fpeg_mpi_stage_searches);
            fprintf(stderr, "fpeg: optimize: search stages took %.3f s\n",
                    fpeg_mpi_t_stages);
        }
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
    /* its own threads (-T on this rank, or its cores), not rank 0's */
    int threads = op->threads > 0 ? op->threads : omp_get_max_threads();
    o.batch = NULL;
    o.searches = NULL; /* a worker runs what it is given here */
    fpeg_opt_problem_init(&P, s, &o, fpeg_clock());
    fpeg_opt_algo_parse(s->opt.algorithm, &P.algo, NULL, 0);
    for (;;) {
        fpeg_mpi_opt_cmd c;
        fpeg_mpi_poll_recv(&c, sizeof c, 0, FPEG_TAG_OPT_CMD);
        /* A share it cannot run, rank 0 runs (and says so): the job's
         * answer does not depend on it, so neither does this rank's exit
         * status. */
        if (c.kind == FPEG_MPI_OPT_BATCH)
            (void)fpeg_mpi_serve_batch(&c, threads, &cases, &res, &cap);
        else if (c.kind == FPEG_MPI_OPT_SEARCH)
            (void)fpeg_mpi_serve_searches(&c, threads, s, &P);
        else
            break;
    }
    free(cases);
    free(res);
    return FPEG_OK;
}
