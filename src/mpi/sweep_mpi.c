/* fpeg: sweeps over MPI ranks (see sweep_mpi.h).
 *
 * The protocol, all point to point on MPI_COMM_WORLD, all bytes:
 *   0 -> k  HELLO {go, spec and cases sha256, case count}: once, first.
 *   0 -> k  WORK {first, count}: a slab of consecutive cases; count 0: stop.
 *   k -> 0  DONE {first, count, seconds, checksum, stop} + count
 *           fpeg_result: the slab's results (raw structs: the ranks of one
 *           job run one build on one architecture), refused unless the
 *           checksum matches; stop != 0: the worker stopped on that signal
 *           and sends nothing more.
 *   k -> 0  FAIL "text": the worker could not go on.
 * Rank 0 sends each worker two slabs up front and one more for each DONE,
 * so a worker always holds the next slab while its last result travels. */
#define _POSIX_C_SOURCE 200809L

#include "sweep_mpi.h"

#include <fcntl.h>
#include <mpi.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fail.h"
#include "fpeg/buildinfo.h"
#include "opt_mpi.h"

enum {
    FPEG_TAG_HELLO = 1,
    FPEG_TAG_WORK,
    FPEG_TAG_DONE,
    FPEG_TAG_FAIL
};

typedef struct {
    int32_t go, pad;
    uint64_t ncases;
    char spec_sha256[72], cases_sha256[72];
} fpeg_mpi_hello;

typedef struct {
    uint64_t first, count;
} fpeg_mpi_work;

typedef struct {
    uint64_t first, count;
    double seconds;
    uint64_t sum; /* fpeg_mpi_hash of the results */
    int32_t stop, pad;
} fpeg_mpi_done;

/* The header of a DONE message; the results follow it, aligned. */
#define FPEG_MPI_HDR sizeof(fpeg_mpi_done)
_Static_assert(sizeof(fpeg_mpi_done) % sizeof(double) == 0,
               "results after the header stay aligned");
/* The largest slab handed out (the CLI's serial cap too), so the largest
 * message. */
#define FPEG_MPI_MAX_SLAB ((size_t)1 << 16)
#define FPEG_MPI_MAX_MSG                                                       \
    (FPEG_MPI_HDR + FPEG_MPI_MAX_SLAB * sizeof(fpeg_result))

static int fpeg_mpi_hello_sent = 0;
static int fpeg_mpi_started = 0;

/* FNV-1a over 64-bit words (then bytes): tells a slab damaged on its way
 * from one it was sent as, at a few GB/s. */
static uint64_t fpeg_mpi_hash(const unsigned char *p, size_t n)
{
    uint64_t h = 14695981039346656037u, x;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        memcpy(&x, p + i, 8);
        h = (h ^ x) * 1099511628211u;
    }
    for (; i < n; i++)
        h = (h ^ p[i]) * 1099511628211u;
    return h;
}

double fpeg_mpi_clock(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Whether an MPI launcher started this process: Open MPI's mpirun, or a
 * PMI/PMIx launcher (srun, MPICH's hydra).  A plain `fpeg sweep` of the MPI
 * build then runs as the serial build does, without MPI_Init's second. */
static int fpeg_mpi_launched(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK",
                                       "PMI_RANK", "PMI_SIZE"};
    for (size_t k = 0; k < sizeof vars / sizeof vars[0]; k++)
        if (getenv(vars[k]))
            return 1;
    return 0;
}

static int fpeg_mpi_up(void)
{
    int up = 0, down = 0;
    MPI_Initialized(&up);
    MPI_Finalized(&down);
    return up && !down;
}

int fpeg_mpi_reserve(fpeg_params **p, fpeg_result **r, size_t *cap,
                            size_t m)
{
    if (m <= *cap)
        return 0;
    fpeg_params *np = realloc(*p, m * sizeof *np);
    if (np)
        *p = np;
    fpeg_result *nr = realloc(*r, m * sizeof *nr);
    if (nr)
        *r = nr;
    if (!np || !nr)
        return -1;
    *cap = m;
    return 0;
}

/* Every rank's CPU variant to rank 0, which warns when they differ: glibc's
 * vector exp/log/pow of the AVX-512, AVX2 and SSE variants differ in the
 * last bits, and the kernel that calls them in the inner loop (the
 * closed-form polytropic one, which ideal and otto use at heavy damping,
 * zeta > 0.9) gives results that differ by up to ~1e-13 from a serial run
 * on rank 0's CPU (measured: bench/compare_builds.py, the release build
 * against the clone-free ASan one, 101 of 2,400 otto cases, every one with
 * zeta > 0.9; linear and realgas bit-identical). */
static void fpeg_mpi_check_isa(void)
{
    enum { LEN = 32 };
    int size = fpeg_mpi_size(), rank = fpeg_mpi_rank();
    char mine[LEN] = {0}, *all = NULL;
    snprintf(mine, sizeof mine, "%s", fpeg_cpu_isa());
    if (rank == 0)
        all = calloc((size_t)size, LEN);
    /* a rank 0 without memory still takes part, and does not check */
    MPI_Gather(mine, LEN, MPI_CHAR, all, all ? LEN : 0, MPI_CHAR, 0,
               MPI_COMM_WORLD);
    for (int k = 1; all && k < size; k++)
        if (strncmp(all, all + (size_t)k * LEN, LEN) != 0) {
            fprintf(stderr,
                    "fpeg: warning: rank %d runs on another CPU variant (%.*s) "
                    "than rank 0 (%.*s): ideal and otto cases with zeta > 0.9 "
                    "can differ in the last bits (~1e-13) from a serial run "
                    "on rank 0's CPU\n",
                    k, LEN, all + (size_t)k * LEN, LEN, all);
            break;
        }
    free(all);
}

int fpeg_mpi_begin(void)
{
    int provided;
    if (!fpeg_mpi_up() && fpeg_mpi_launched()) {
        if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) !=
            MPI_SUCCESS)
            return -1;
        fpeg_mpi_started = 1;
    }
    if (fpeg_mpi_up() && fpeg_mpi_size() > 1)
        fpeg_mpi_check_isa();
    if (fpeg_mpi_rank() > 0) {
        int fd = open("/dev/null", O_WRONLY);
        if (fd >= 0) {
            fflush(stdout);
            fflush(stderr);
            dup2(fd, STDOUT_FILENO);
            dup2(fd, STDERR_FILENO);
            close(fd);
        }
    }
    return 0;
}

int fpeg_mpi_rank(void)
{
    int r = 0;
    if (fpeg_mpi_up())
        MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int fpeg_mpi_size(void)
{
    int n = 1;
    if (fpeg_mpi_up())
        MPI_Comm_size(MPI_COMM_WORLD, &n);
    return n;
}

static void fpeg_mpi_send_hello(const fpeg_sweep *w, int go)
{
    fpeg_mpi_hello h;
    memset(&h, 0, sizeof h);
    h.go = go;
    if (w) {
        const fpeg_spec *s = fpeg_sweep_spec(w);
        h.ncases = (uint64_t)fpeg_sweep_total(w);
        snprintf(h.spec_sha256, sizeof h.spec_sha256, "%s", s->sha256);
        snprintf(h.cases_sha256, sizeof h.cases_sha256, "%s", s->cases_sha256);
    }
    for (int k = 1; k < fpeg_mpi_size(); k++)
        MPI_Send(&h, (int)sizeof h, MPI_BYTE, k, FPEG_TAG_HELLO,
                 MPI_COMM_WORLD);
    fpeg_mpi_hello_sent = 1;
}

void fpeg_mpi_end(void)
{
    if (!fpeg_mpi_up())
        return;
    /* Whichever a worker waits for, a sweep's first word or an optimizer's
     * next batch, it hears there is none. */
    if (fpeg_mpi_rank() == 0 && !fpeg_mpi_hello_sent)
        fpeg_mpi_send_hello(NULL, 0);
    if (fpeg_mpi_rank() == 0)
        fpeg_mpi_opt_release();
    if (fpeg_mpi_started) {
        MPI_Finalize();
        fpeg_mpi_started = 0;
    }
}

/* ------------------------------------------------------------------ lead */

typedef struct {
    int outstanding; /* slabs handed out and not yet back */
    int stopped;     /* told to stop (or stopped by itself) */
    int gone;        /* sends nothing more */
    size_t chunk;    /* the last slab size handed out */
    double rate;     /* cases per second, measured */
    size_t cases;    /* cases it ran */
} fpeg_mpi_worker;

typedef struct {
    fpeg_sweep *w;
    int threads, size;
    fpeg_mpi_worker *wk;
    size_t inflight; /* cases handed out and not back */
    int stopping, signal, failed, rc;
    char *err;
    size_t errlen;
    unsigned char *buf;
    size_t bufcap;
    fpeg_mpi_progress_fn progress;
    void *user;
    /* what the lead spent on workers' slabs (FPEG_MPI_STATS=1 prints it) */
    size_t slabs;
    double bytes, t_recv, t_journal;
} fpeg_mpi_lead;

static size_t fpeg_mpi_lo(int threads)
{
    return (size_t)threads * FPEG_LANES * 8;
}

/* About `seconds` of work at the measured rate, at most 16 times the last
 * (a worker's first slabs are small and answered only between the lead's
 * own, so they must grow fast), at least a block per lane set, and no more
 * than a share of what is left
 * (guided self-scheduling: slabs shrink towards the end, so no rank is left
 * with a long one while the others idle). */
static size_t fpeg_mpi_chunk(const fpeg_mpi_lead *L, size_t last, double rate,
                             double seconds)
{
    size_t lo = fpeg_mpi_lo(L->threads), want = last;
    size_t left = fpeg_sweep_total(L->w) - fpeg_sweep_done(L->w) - L->inflight;
    if (rate > 0)
        want = (size_t)(rate * seconds);
    if (want > 16 * last)
        want = 16 * last;
    if (want > left / (2 * (size_t)L->size))
        want = left / (2 * (size_t)L->size);
    if (want < lo)
        want = lo;
    if (want > FPEG_MPI_MAX_SLAB)
        want = FPEG_MPI_MAX_SLAB;
    return want;
}

static void fpeg_mpi_give(fpeg_mpi_lead *L, int k)
{
    fpeg_mpi_worker *wk = &L->wk[k];
    fpeg_mpi_work m = {0, 0};
    if (wk->stopped || wk->gone)
        return;
    if (!L->stopping) {
        size_t first,
            c = fpeg_mpi_chunk(L, wk->chunk, wk->rate, FPEG_MPI_SLAB_SECONDS);
        size_t got = fpeg_sweep_claim(L->w, c, &first);
        wk->chunk = c;
        m.first = first;
        m.count = got;
    }
    MPI_Send(&m, (int)sizeof m, MPI_BYTE, k, FPEG_TAG_WORK, MPI_COMM_WORLD);
    if (m.count == 0) {
        wk->stopped = 1;
    } else {
        wk->outstanding++;
        L->inflight += (size_t)m.count;
    }
}

static void fpeg_mpi_fail(fpeg_mpi_lead *L, int rc)
{
    if (!L->failed) {
        L->failed = 1;
        L->rc = rc;
    }
    L->stopping = 1;
}

static int fpeg_mpi_finished(const fpeg_mpi_lead *L)
{
    for (int k = 1; k < L->size; k++)
        if (!L->wk[k].gone && !(L->wk[k].stopped && L->wk[k].outstanding == 0))
            return 0;
    return 1;
}

/* Receives the message st announces and acts on it. */
static void fpeg_mpi_handle(fpeg_mpi_lead *L, const MPI_Status *st)
{
    int src = st->MPI_SOURCE, bytes = 0;
    fpeg_mpi_worker *wk = &L->wk[src];
    MPI_Get_count(st, MPI_BYTE, &bytes);
    /* No message is longer than the buffer (slabs are at most
     * FPEG_MPI_MAX_SLAB cases); one that were would be an MPI error. */
    if ((size_t)bytes >= L->bufcap)
        bytes = (int)L->bufcap - 1;
    double t0 = fpeg_mpi_clock();
    MPI_Recv(L->buf, bytes, MPI_BYTE, src, st->MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    L->t_recv += fpeg_mpi_clock() - t0;
    L->bytes += bytes;
    if (st->MPI_TAG == FPEG_TAG_FAIL) {
        L->buf[bytes] = '\0';
        if (!L->failed)
            fpeg_failf(L->err, L->errlen, FPEG_EIO, "rank %d: %s", src,
                       (const char *)L->buf);
        fpeg_mpi_fail(L, FPEG_EIO);
        wk->gone = wk->stopped = 1;
        return;
    }
    fpeg_mpi_done h;
    memcpy(&h, L->buf, sizeof h);
    if ((size_t)bytes != FPEG_MPI_HDR + h.count * sizeof(fpeg_result) ||
        h.sum != fpeg_mpi_hash(L->buf + FPEG_MPI_HDR,
                               (size_t)bytes - FPEG_MPI_HDR)) {
        if (!L->failed)
            fpeg_failf(L->err, L->errlen, FPEG_EIO,
                       "rank %d sent a damaged slab (%d bytes for %llu "
                       "results)",
                       src, bytes, (unsigned long long)h.count);
        fpeg_mpi_fail(L, FPEG_EIO);
        wk->gone = wk->stopped = 1;
        return;
    }
    if (h.count > 0) {
        wk->outstanding--;
        wk->cases += (size_t)h.count;
        L->inflight -= (size_t)h.count;
        if (h.seconds > 0)
            wk->rate = (double)h.count / h.seconds;
        if (!L->failed) {
            t0 = fpeg_mpi_clock();
            int rc = fpeg_sweep_record(
                L->w, (size_t)h.first, (size_t)h.count,
                (const fpeg_result *)(const void *)(L->buf + FPEG_MPI_HDR),
                L->err, L->errlen);
            L->t_journal += fpeg_mpi_clock() - t0;
            L->slabs++;
            if (rc != 0)
                fpeg_mpi_fail(L, rc);
            else if (L->progress)
                L->progress(L->user, fpeg_sweep_done(L->w),
                            fpeg_sweep_total(L->w));
        }
    }
    if (h.stop) {
        wk->gone = wk->stopped = 1;
        if (!L->stopping) {
            L->stopping = 1;
            L->signal = h.stop;
        }
    } else {
        fpeg_mpi_give(L, src);
    }
}

int fpeg_mpi_sweep_lead(fpeg_sweep *w, int threads, volatile sig_atomic_t *stop,
                        fpeg_mpi_progress_fn progress, void *user, int *stopped,
                        size_t *per_rank, char *err, size_t errlen)
{
    fpeg_mpi_lead L;
    const fpeg_spec *s = fpeg_sweep_spec(w);
    size_t own = fpeg_mpi_lo(threads), cap = 0;
    fpeg_params *params = NULL;
    fpeg_result *res = NULL;
    int own_left = 1;

    memset(&L, 0, sizeof L);
    L.w = w;
    L.threads = threads;
    L.size = fpeg_mpi_size();
    L.err = err;
    L.errlen = errlen;
    L.progress = progress;
    L.user = user;
    *stopped = 0;
    L.wk = calloc((size_t)L.size, sizeof *L.wk);
    L.bufcap = FPEG_MPI_MAX_MSG + 1;
    L.buf = malloc(L.bufcap);
    if (!L.wk || !L.buf) {
        free(L.wk);
        free(L.buf);
        fpeg_mpi_send_hello(NULL, 0);
        return fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
    }
    fpeg_mpi_send_hello(w, 1);
    for (int k = 1; k < L.size; k++) {
        L.wk[k].chunk = fpeg_mpi_lo(threads);
        fpeg_mpi_give(&L, k);
        fpeg_mpi_give(&L, k);
    }
    for (;;) {
        int flag = 0;
        MPI_Status st;
        for (;;) {
            MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
            if (!flag)
                break;
            fpeg_mpi_handle(&L, &st);
        }
        if (!L.stopping && *stop) {
            L.stopping = 1;
            L.signal = (int)*stop;
        }
        if (L.stopping)
            for (int k = 1; k < L.size; k++)
                fpeg_mpi_give(&L, k); /* a stop to each one not told */
        if (fpeg_mpi_finished(&L) && (L.stopping || !own_left))
            break;
        if (!L.stopping && own_left) {
            /* A slab of the lead's own, short, so messages wait little. */
            size_t first, m = fpeg_sweep_claim(w, own, &first);
            if (m == 0) {
                own_left = 0;
                continue;
            }
            if (fpeg_mpi_reserve(&params, &res, &cap, m) != 0) {
                fpeg_failf(err, errlen, FPEG_ENOMEM,
                           "out of memory for a slab of %zu cases", m);
                fpeg_mpi_fail(&L, FPEG_ENOMEM);
                continue;
            }
            for (size_t k = 0; k < m; k++)
                fpeg_spec_case_params(s, first + k, &params[k]);
            double t0 = fpeg_mpi_clock();
            int rc =
                fpeg_run_batch(s->model, &s->integ, params, res, m, threads);
            double dt = fpeg_mpi_clock() - t0;
            if (rc != FPEG_OK) {
                fpeg_failf(err, errlen, rc,
                           "cannot run a slab of %zu cases: %s", m,
                           fpeg_strerror(rc));
                fpeg_mpi_fail(&L, rc);
                continue;
            }
            rc = fpeg_sweep_record(w, first, m, res, err, errlen);
            if (rc != 0) {
                fpeg_mpi_fail(&L, rc);
                continue;
            }
            L.wk[0].cases += m;
            if (progress)
                progress(user, fpeg_sweep_done(w), fpeg_sweep_total(w));
            own = fpeg_mpi_chunk(&L, own, dt > 0 ? (double)m / dt : 0.0,
                                 FPEG_MPI_LEAD_SECONDS);
            continue;
        }
        /* Nothing of its own to do: wait for the next message. */
        MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
        fpeg_mpi_handle(&L, &st);
    }
    if (per_rank)
        for (int k = 0; k < L.size; k++)
            per_rank[k] = L.wk[k].cases;
    if (getenv("FPEG_MPI_STATS") && L.slabs)
        fprintf(stderr,
                "fpeg: sweep: lead: %zu worker slabs, %.1f MB received; "
                "per slab %.0f cases, %.0f kB, receive %.3f ms, journal "
                "%.3f ms\n",
                L.slabs, L.bytes / 1e6,
                (double)(fpeg_sweep_done(w) - L.wk[0].cases) / (double)L.slabs,
                L.bytes / (double)L.slabs / 1e3,
                1e3 * L.t_recv / (double)L.slabs,
                1e3 * L.t_journal / (double)L.slabs);
    free(params);
    free(res);
    free(L.wk);
    free(L.buf);
    if (L.failed)
        return L.rc;
    if (L.stopping)
        *stopped = L.signal ? L.signal : SIGTERM;
    return 0;
}

/* ---------------------------------------------------------------- worker */

static int fpeg_mpi_tell_fail(int rc, const char *msg)
{
    MPI_Send(msg, (int)strlen(msg), MPI_BYTE, 0, FPEG_TAG_FAIL, MPI_COMM_WORLD);
    return rc;
}

int fpeg_mpi_sweep_work(const fpeg_spec *s, int threads,
                        volatile sig_atomic_t *stop)
{
    fpeg_mpi_hello h;
    fpeg_mpi_work cur, next;
    MPI_Request rreq = MPI_REQUEST_NULL;
    MPI_Request sreq[2] = {MPI_REQUEST_NULL, MPI_REQUEST_NULL};
    unsigned char *buf[2] = {NULL, NULL};
    size_t bufcap[2] = {0, 0}, pcap = 0;
    fpeg_params *params = NULL;
    int k = 0, rc = 0;

    MPI_Recv(&h, (int)sizeof h, MPI_BYTE, 0, FPEG_TAG_HELLO, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    if (!h.go)
        return 0; /* rank 0 failed before the run and says why */
    h.spec_sha256[sizeof h.spec_sha256 - 1] = '\0';
    h.cases_sha256[sizeof h.cases_sha256 - 1] = '\0';
    if (strcmp(h.spec_sha256, s->sha256) != 0 ||
        strcmp(h.cases_sha256, s->cases_sha256) != 0 ||
        h.ncases != (uint64_t)fpeg_spec_case_count(s)) {
        char msg[512];
        snprintf(msg, sizeof msg,
                 "reads another spec (sha256 %s vs %s): every rank must see "
                 "the same files",
                 s->sha256, h.spec_sha256);
        return fpeg_mpi_tell_fail(FPEG_EINVAL, msg);
    }
    MPI_Recv(&cur, (int)sizeof cur, MPI_BYTE, 0, FPEG_TAG_WORK, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    while (cur.count > 0) {
        size_t m = (size_t)cur.count;
        size_t bytes = FPEG_MPI_HDR + m * sizeof(fpeg_result);
        MPI_Irecv(&next, (int)sizeof next, MPI_BYTE, 0, FPEG_TAG_WORK,
                  MPI_COMM_WORLD, &rreq);
        MPI_Wait(&sreq[k], MPI_STATUS_IGNORE); /* buffer k is free again */
        if (bytes > bufcap[k]) {
            unsigned char *b = realloc(buf[k], bytes);
            if (b) {
                buf[k] = b;
                bufcap[k] = bytes;
            }
        }
        if (m > pcap) {
            fpeg_params *p = realloc(params, m * sizeof *p);
            if (p) {
                params = p;
                pcap = m;
            }
        }
        if (bytes > bufcap[k] || m > pcap) {
            MPI_Cancel(&rreq);
            MPI_Wait(&rreq, MPI_STATUS_IGNORE);
            rc = fpeg_mpi_tell_fail(FPEG_ENOMEM, "out of memory for a slab");
            break;
        }
        for (size_t i = 0; i < m; i++)
            fpeg_spec_case_params(s, (size_t)cur.first + i, &params[i]);
        fpeg_result *res = (fpeg_result *)(void *)(buf[k] + FPEG_MPI_HDR);
        double t0 = fpeg_mpi_clock();
        int brc = fpeg_run_batch(s->model, &s->integ, params, res, m, threads);
        if (brc != FPEG_OK) {
            char msg[256];
            snprintf(msg, sizeof msg, "cannot run a slab of %zu cases: %s", m,
                     fpeg_strerror(brc));
            MPI_Cancel(&rreq);
            MPI_Wait(&rreq, MPI_STATUS_IGNORE);
            rc = fpeg_mpi_tell_fail(brc, msg);
            break;
        }
        fpeg_mpi_done d = {
            cur.first,
            cur.count,
            fpeg_mpi_clock() - t0,
            fpeg_mpi_hash((const unsigned char *)res, m * sizeof *res),
            (int32_t)*stop,
            0};
        memcpy(buf[k], &d, sizeof d);
        MPI_Isend(buf[k], (int)bytes, MPI_BYTE, 0, FPEG_TAG_DONE,
                  MPI_COMM_WORLD, &sreq[k]);
        k ^= 1;
        if (d.stop) {
            MPI_Cancel(&rreq);
            MPI_Wait(&rreq, MPI_STATUS_IGNORE);
            break;
        }
        MPI_Wait(&rreq, MPI_STATUS_IGNORE);
        cur = next;
        if (cur.count > 0 && *stop) {
            /* Stopped between slabs: this one is not started; say so. */
            fpeg_mpi_done e = {cur.first,      0, 0.0, fpeg_mpi_hash(NULL, 0),
                               (int32_t)*stop, 0};
            MPI_Wait(&sreq[k], MPI_STATUS_IGNORE);
            MPI_Send(&e, (int)sizeof e, MPI_BYTE, 0, FPEG_TAG_DONE,
                     MPI_COMM_WORLD);
            break;
        }
    }
    MPI_Waitall(2, sreq, MPI_STATUSES_IGNORE);
    free(buf[0]);
    free(buf[1]);
    free(params);
    return rc;
}
