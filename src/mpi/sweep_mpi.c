/* fpeg: sweeps over MPI ranks (see sweep_mpi.h).
 *
 * The protocol, all point to point on MPI_COMM_WORLD, all bytes:
 *   0 -> k  HELLO {go, spec and cases sha256, case count, path length}:
 *           once, first (small: it is sent eagerly, also to the ranks of an
 *           optimizer run, which never receive it); when go, the output
 *           path's bytes follow in a second HELLO.
 *   0 -> k  WORK {first, count}: a slab of consecutive cases; count 0: stop.
 *   k -> 0  DONE {first, count, seconds (run, journal), offset, status
 *           counts, stop}: the
 *           slab is journaled (and fsynced) in rank k's journal
 *           "<OUT>.partial.r<k>", its records from byte offset on; stop != 0:
 *           the worker stopped on that signal and sends nothing more.
 *   k -> 0  FAIL "text": the worker could not go on.
 * Rank 0 sends each worker two slabs up front and one more for each DONE,
 * so a worker always holds the next slab while it tells of the last.  Once
 * every worker is told to stop (or has stopped), all ranks meet in a
 * barrier after the workers have closed their journals: then rank 0 may
 * read them. */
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

#include "chunks_mpi.h"
#include "clock.h"
#include "fail.h"
#include "fpeg/buildinfo.h"
#include "mpi_wait.h"
#include "opt_mpi.h"
#include "sweep_rank.h"

enum {
    FPEG_TAG_HELLO = 1,
    FPEG_TAG_WORK,
    FPEG_TAG_DONE,
    FPEG_TAG_FAIL /* 5: the final write's chunks (chunks_mpi.c) */
};

/* The longest output path a sweep over ranks takes. */
#define FPEG_MPI_PATH_MAX 4096

typedef struct {
    int32_t go;
    uint32_t outlen; /* bytes of the output path, sent next */
    uint64_t ncases;
    char spec_sha256[72], cases_sha256[72];
} fpeg_mpi_hello;

typedef struct {
    uint64_t first, count;
} fpeg_mpi_work;

typedef struct {
    uint64_t first, count;
    double seconds, journal_seconds; /* running the slab; journaling it */
    uint64_t off; /* byte offset of case first's record in k's journal */
    uint64_t status[FPEG_STATUS_COUNT]; /* cases of each status */
    int32_t stop, pad;
} fpeg_mpi_done;

/* The largest slab handed out (the CLI's serial cap too). */
#define FPEG_MPI_MAX_SLAB ((size_t)1 << 16)
/* The longest FAIL text, so (with a DONE) the largest message to rank 0. */
#define FPEG_MPI_MAX_MSG 4096
_Static_assert(sizeof(fpeg_mpi_done) <= FPEG_MPI_MAX_MSG, "DONE fits");

static int fpeg_mpi_hello_sent = 0;
static int fpeg_mpi_started = 0;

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

int fpeg_mpi_reserve(fpeg_params **p, fpeg_result **r, size_t *cap, size_t m)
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

/* The output path the workers get: rank 0's, made absolute, so a rank
 * started in another directory (srun --chdir) finds the same journals.
 * 0, or -1 when it does not fit in len bytes. */
static int fpeg_mpi_out_path(const fpeg_sweep *w, char *buf, size_t len)
{
    const char *out = fpeg_sweep_output(w);
    char cwd[FPEG_MPI_PATH_MAX];
    int n;
    if (out[0] == '/' || !getcwd(cwd, sizeof cwd))
        n = snprintf(buf, len, "%s", out);
    else
        n = snprintf(buf, len, "%s/%s", cwd, out);
    return n < 0 || (size_t)n >= len ? -1 : 0;
}

/* go: out is the output path (fpeg_mpi_out_path) sent after HELLO. */
static void fpeg_mpi_send_hello(const fpeg_sweep *w, int go, const char *out)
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
    if (go)
        h.outlen = (uint32_t)strlen(out);
    for (int k = 1; k < fpeg_mpi_size(); k++) {
        MPI_Send(&h, (int)sizeof h, MPI_BYTE, k, FPEG_TAG_HELLO,
                 MPI_COMM_WORLD);
        if (go)
            MPI_Send(out, (int)h.outlen, MPI_BYTE, k, FPEG_TAG_HELLO,
                     MPI_COMM_WORLD);
    }
    fpeg_mpi_hello_sent = 1;
}

void fpeg_mpi_end(void)
{
    if (!fpeg_mpi_up())
        return;
    /* Whichever a worker waits for, a sweep's first word or an optimizer's
     * next batch, it hears there is none. */
    if (fpeg_mpi_rank() == 0 && !fpeg_mpi_hello_sent)
        fpeg_mpi_send_hello(NULL, 0, NULL);
    if (fpeg_mpi_rank() == 0)
        fpeg_mpi_chunks_end(); /* workers waiting for chunks hear none */
    if (fpeg_mpi_rank() == 0)
        fpeg_mpi_opt_release();
    if (fpeg_mpi_started) {
        MPI_Finalize();
        fpeg_mpi_started = 0;
    }
}

void fpeg_mpi_poll(MPI_Request *req, int n, int src, int tag, MPI_Status *st)
{
    long ns = 1000;
    int sent = n == 0, flag = 0;
    for (;;) {
        if (!sent)
            MPI_Testall(n, req, &sent, MPI_STATUSES_IGNORE);
        if (sent) {
            MPI_Iprobe(src, tag, MPI_COMM_WORLD, &flag, st);
            if (flag)
                return;
        }
        struct timespec ts = {0, ns};
        nanosleep(&ts, NULL);
        if (ns < 1000000)
            ns *= 2;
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
    double bytes, t_recv, t_record, t_wjournal;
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
    /* No message is longer than the buffer (a DONE, or a FAIL text of at
     * most FPEG_MPI_MAX_MSG bytes); one that were would be an MPI error. */
    if ((size_t)bytes >= L->bufcap)
        bytes = (int)L->bufcap - 1;
    double t0 = fpeg_clock();
    MPI_Recv(L->buf, bytes, MPI_BYTE, src, st->MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    L->t_recv += fpeg_clock() - t0;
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
    if ((size_t)bytes != sizeof h) {
        if (!L->failed)
            fpeg_failf(L->err, L->errlen, FPEG_EIO,
                       "rank %d sent a damaged notice (%d bytes)", src, bytes);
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
        L->t_wjournal += h.journal_seconds;
        if (!L->failed) {
            t0 = fpeg_clock();
            int rc = fpeg_sweep_record_rank(L->w, src, (size_t)h.first,
                                            (size_t)h.count, h.off, h.status,
                                            L->err, L->errlen);
            L->t_record += fpeg_clock() - t0;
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
    char out[FPEG_MPI_PATH_MAX];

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
        fpeg_mpi_send_hello(NULL, 0, NULL);
        return fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
    }
    if (fpeg_mpi_out_path(w, out, sizeof out) != 0) {
        free(L.wk);
        free(L.buf);
        fpeg_mpi_send_hello(NULL, 0, NULL);
        return fpeg_failf(err, errlen, FPEG_EINVAL,
                          "'%s': the output's absolute path is longer than %d "
                          "bytes",
                          fpeg_sweep_output(w), FPEG_MPI_PATH_MAX - 1);
    }
    fpeg_mpi_send_hello(w, 1, out);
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
            double t0 = fpeg_clock();
            int rc =
                fpeg_run_batch(s->model, &s->integ, params, res, m, threads);
            double dt = fpeg_clock() - t0;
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
    /* Every worker is told to stop or has stopped: once they have closed
     * their journals, rank 0 may read them.  Then they build the final
     * write's chunks until fpeg_mpi_chunks_end. */
    MPI_Barrier(MPI_COMM_WORLD);
    fpeg_mpi_chunks_expect();
    if (per_rank)
        for (int k = 0; k < L.size; k++)
            per_rank[k] = L.wk[k].cases;
    if (getenv("FPEG_MPI_STATS") && L.slabs)
        fprintf(stderr,
                "fpeg: sweep: lead: %zu worker slabs, %.1f kB received; "
                "per slab %.0f cases, %.0f bytes, receive %.3f ms, record "
                "%.3f ms; the worker's journal (encode, write, fsync) %.3f "
                "ms\n",
                L.slabs, L.bytes / 1e3,
                (double)(fpeg_sweep_done(w) - L.wk[0].cases) / (double)L.slabs,
                L.bytes / (double)L.slabs, 1e3 * L.t_recv / (double)L.slabs,
                1e3 * L.t_record / (double)L.slabs,
                1e3 * L.t_wjournal / (double)L.slabs);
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
    size_t n = strnlen(msg, FPEG_MPI_MAX_MSG);
    MPI_Send(msg, (int)n, MPI_BYTE, 0, FPEG_TAG_FAIL, MPI_COMM_WORLD);
    return rc;
}

/* Runs slab cur (cases, results: room for it) and journals it to *j, opened
 * on the first slab; fills d for rank 0.  0, or an fpeg_err with the
 * message in err. */
static int fpeg_mpi_run_slab(const fpeg_spec *s, const char *out, int threads,
                             const fpeg_mpi_work *cur, fpeg_params *params,
                             fpeg_result *res, size_t *idx, fpeg_journal **j,
                             fpeg_mpi_done *d, char *err, size_t errlen)
{
    size_t m = (size_t)cur->count;
    int rc;
    for (size_t i = 0; i < m; i++) {
        idx[i] = (size_t)cur->first + i;
        fpeg_spec_case_params(s, idx[i], &params[i]);
    }
    double t0 = fpeg_clock();
    rc = fpeg_run_batch(s->model, &s->integ, params, res, m, threads);
    if (rc != FPEG_OK)
        return fpeg_failf(err, errlen, rc, "cannot run a slab of %zu cases: %s",
                          m, fpeg_strerror(rc));
    d->seconds = fpeg_clock() - t0;
    if (!*j && !(*j = fpeg_sweep_rank_journal(s, out, fpeg_mpi_rank(), &rc, err,
                                              errlen)))
        return rc;
    d->first = cur->first;
    d->count = cur->count;
    d->off = fpeg_journal_tell(*j);
    memset(d->status, 0, sizeof d->status);
    for (size_t i = 0; i < m; i++)
        if ((int)res[i].status >= 0 && res[i].status < FPEG_STATUS_COUNT)
            d->status[res[i].status]++;
    t0 = fpeg_clock();
    rc = fpeg_journal_append(*j, idx, res, m, err, errlen);
    d->journal_seconds = fpeg_clock() - t0;
    return rc;
}

int fpeg_mpi_sweep_work(const fpeg_spec *s, int threads,
                        volatile sig_atomic_t *stop)
{
    fpeg_mpi_hello h;
    fpeg_mpi_work cur, next;
    char out[FPEG_MPI_PATH_MAX];
    MPI_Request rreq = MPI_REQUEST_NULL;
    fpeg_params *params = NULL;
    fpeg_result *res = NULL;
    size_t *idx = NULL, cap = 0, icap = 0;
    fpeg_journal *j = NULL;
    char err[2048];
    int rc = 0;

    MPI_Recv(&h, (int)sizeof h, MPI_BYTE, 0, FPEG_TAG_HELLO, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    if (!h.go)
        return 0; /* rank 0 failed before the run and says why */
    /* rank 0 sends no path of FPEG_MPI_PATH_MAX bytes or more */
    MPI_Recv(out, (int)sizeof out - 1, MPI_BYTE, 0, FPEG_TAG_HELLO,
             MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    out[h.outlen < sizeof out ? h.outlen : sizeof out - 1] = '\0';
    h.spec_sha256[sizeof h.spec_sha256 - 1] = '\0';
    h.cases_sha256[sizeof h.cases_sha256 - 1] = '\0';
    if (strcmp(h.spec_sha256, s->sha256) != 0 ||
        strcmp(h.cases_sha256, s->cases_sha256) != 0 ||
        h.ncases != (uint64_t)fpeg_spec_case_count(s)) {
        snprintf(err, sizeof err,
                 "reads another spec (sha256 %s vs %s): every rank must see "
                 "the same files",
                 s->sha256, h.spec_sha256);
        rc = fpeg_mpi_tell_fail(FPEG_EINVAL, err);
        goto done;
    }
    MPI_Recv(&cur, (int)sizeof cur, MPI_BYTE, 0, FPEG_TAG_WORK, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    while (cur.count > 0) {
        size_t m = (size_t)cur.count;
        fpeg_mpi_done d;
        memset(&d, 0, sizeof d);
        MPI_Irecv(&next, (int)sizeof next, MPI_BYTE, 0, FPEG_TAG_WORK,
                  MPI_COMM_WORLD, &rreq);
        if (m > icap) {
            size_t *ni = realloc(idx, m * sizeof *ni);
            if (ni) {
                idx = ni;
                icap = m;
            }
        }
        if (fpeg_mpi_reserve(&params, &res, &cap, m) != 0 || m > icap) {
            rc = FPEG_ENOMEM;
            snprintf(err, sizeof err, "out of memory for a slab of %zu cases",
                     m);
        } else {
            rc = fpeg_mpi_run_slab(s, out, threads, &cur, params, res, idx, &j,
                                   &d, err, sizeof err);
        }
        if (rc != 0) {
            MPI_Cancel(&rreq);
            MPI_Wait(&rreq, MPI_STATUS_IGNORE);
            fpeg_mpi_tell_fail(rc, err);
            break;
        }
        d.stop = (int32_t)*stop;
        MPI_Send(&d, (int)sizeof d, MPI_BYTE, 0, FPEG_TAG_DONE, MPI_COMM_WORLD);
        if (d.stop) {
            MPI_Cancel(&rreq);
            MPI_Wait(&rreq, MPI_STATUS_IGNORE);
            break;
        }
        MPI_Wait(&rreq, MPI_STATUS_IGNORE);
        cur = next;
        if (cur.count > 0 && *stop) {
            /* Stopped between slabs: this one is not started; say so. */
            memset(&d, 0, sizeof d);
            d.first = cur.first;
            d.stop = (int32_t)*stop;
            MPI_Send(&d, (int)sizeof d, MPI_BYTE, 0, FPEG_TAG_DONE,
                     MPI_COMM_WORLD);
            break;
        }
    }
done:
    /* Closed before the barrier: rank 0 reads it after. */
    fpeg_journal_close(j);
    free(params);
    free(res);
    free(idx);
    MPI_Barrier(MPI_COMM_WORLD);
    int crc = fpeg_mpi_chunks_serve(threads);
    return rc != 0 ? rc : crc;
}
