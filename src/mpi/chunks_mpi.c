/* fpeg: the final write's chunks over MPI ranks (see sweep_mpi.h), private
 * to the MPI sweep driver.
 *
 * The protocol, point to point on MPI_COMM_WORLD, tag FPEG_TAG_CHUNKS:
 *   0 -> k  fpeg_mpi_chunk_hdr, the slab's chunk list and its results: a
 *           slab to build (stop: no more, the worker leaves its serve loop);
 *   k -> 0  fpeg_mpi_chunk_ans, then every chunk's compressed bytes: the
 *           output variables' chunks, zero-padded at the edges, through
 *           HDF5's shuffle and deflate, byte for byte what HDF5 stores. */
#define _POSIX_C_SOURCE 200809L

#include "chunks_mpi.h"

#include <mpi.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <zlib.h>

#include "clock.h"
#include "fail.h"
#include "h5chunk.h"
#include "h5util.h"
#include "mpi_wait.h"
#include "sweep_mpi.h"

/* After sweep_mpi.c's tags (1-4), before opt_mpi.c's (16-18). */
enum { FPEG_TAG_CHUNKS = 5 };

/* Rank 0: the workers wait for chunk work (fpeg_mpi_chunks_expect). */
static int fpeg_mpi_chunks_serving = 0;

void fpeg_mpi_chunks_expect(void)
{
    fpeg_mpi_chunks_serving = 1;
}

/* Slabs of the final write in flight at most (each holds ~10 MB of results
 * on rank 0): rank 0's own share of the write (reading the journals, status,
 * H5Dwrite_chunk) is ~1/3 of a slab's cost, so a few workers keep it busy. */
#define FPEG_MPI_CHUNK_DEPTH 8

/* 0 -> k: a slab to build, then its chunks and its results; stop: none
 * (the workers leave their serve loop). */
typedef struct {
    uint64_t count, nch;
    int32_t nvars, stop;
    int32_t outs[FPEG_OUT_COUNT];
} fpeg_mpi_chunk_hdr;

/* k -> 0: rc, then n = nvars * nch sizes and the bytes. */
typedef struct {
    int32_t rc, pad;
    uint64_t n;
} fpeg_mpi_chunk_ans;

typedef struct {
    fpeg_mpi_chunk_hdr h;
    MPI_Request req[3];
    int worker, busy;
    unsigned char *ans; /* the answer as received */
    size_t anscap;
    uint64_t *off; /* offset of each chunk's bytes in ans */
    size_t offcap;
} fpeg_mpi_chunk_slot;

typedef struct {
    fpeg_h5_chunker base;
    fpeg_mpi_chunk_slot slot[FPEG_MPI_CHUNK_DEPTH];
    /* FPEG_MPI_STATS: slabs, chunks and their bytes, seconds from begin */
    size_t slabs, chunks;
    double bytes, t0, t_wait;
} fpeg_mpi_chunker;

static fpeg_mpi_chunker fpeg_mpi_chunks;

static int fpeg_mpi_chunk_submit(fpeg_h5_chunker *base, int k,
                                 const fpeg_result *res, size_t count,
                                 const int *outs, int nvars,
                                 const fpeg_h5_chunk *ch, size_t nch, char *err,
                                 size_t errlen)
{
    fpeg_mpi_chunk_slot *s = &((fpeg_mpi_chunker *)(void *)base)->slot[k];
    memset(&s->h, 0, sizeof s->h);
    s->h.count = count;
    s->h.nch = nch;
    s->h.nvars = nvars;
    for (int v = 0; v < nvars && v < FPEG_OUT_COUNT; v++)
        s->h.outs[v] = outs[v];
    if (count > (size_t)INT32_MAX / sizeof *res ||
        nch > (size_t)INT32_MAX / sizeof *ch)
        return fpeg_failf(err, errlen, FPEG_EINVAL, "slab too large");
    /* slot k goes to worker 1 + k mod (N - 1): each has its slabs' answers
     * in order */
    s->worker = 1 + k % (fpeg_mpi_size() - 1);
    MPI_Isend(&s->h, (int)sizeof s->h, MPI_BYTE, s->worker, FPEG_TAG_CHUNKS,
              MPI_COMM_WORLD, &s->req[0]);
    MPI_Isend(ch, (int)(nch * sizeof *ch), MPI_BYTE, s->worker, FPEG_TAG_CHUNKS,
              MPI_COMM_WORLD, &s->req[1]);
    MPI_Isend(res, (int)(count * sizeof *res), MPI_BYTE, s->worker,
              FPEG_TAG_CHUNKS, MPI_COMM_WORLD, &s->req[2]);
    s->busy = 1;
    return 0;
}

static int fpeg_mpi_chunk_wait(fpeg_h5_chunker *base, int k,
                               const unsigned char **data, const uint64_t **off,
                               const uint64_t **size, char *err, size_t errlen)
{
    fpeg_mpi_chunk_slot *s = &((fpeg_mpi_chunker *)(void *)base)->slot[k];
    MPI_Status st;
    int bytes = 0;
    fpeg_mpi_chunk_ans a;
    if (!s->busy)
        return fpeg_failf(err, errlen, FPEG_ESTATE, "no slab in slot %d", k);
    s->busy = 0;
    double t0 = fpeg_clock();
    fpeg_mpi_poll(s->req, 3, s->worker, FPEG_TAG_CHUNKS, &st);
    fpeg_mpi_chunks.t_wait += fpeg_clock() - t0;
    MPI_Get_count(&st, MPI_BYTE, &bytes);
    if ((size_t)bytes > s->anscap) {
        unsigned char *b = realloc(s->ans, (size_t)bytes);
        if (!b) {
            /* (an MPI error, ending the job: the answer cannot wait) */
            MPI_Recv(NULL, 0, MPI_BYTE, s->worker, FPEG_TAG_CHUNKS,
                     MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            return fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
        }
        s->ans = b;
        s->anscap = (size_t)bytes;
    }
    MPI_Recv(s->ans, bytes, MPI_BYTE, s->worker, FPEG_TAG_CHUNKS,
             MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    memcpy(&a, s->ans, sizeof a);
    if (a.rc != FPEG_OK)
        return fpeg_failf(err, errlen, a.rc, "rank %d: %s", s->worker,
                          fpeg_strerror(a.rc));
    size_t n = (size_t)a.n, head = sizeof a + n * sizeof(uint64_t);
    if ((size_t)bytes < head || n != (size_t)s->h.nvars * (size_t)s->h.nch)
        return fpeg_failf(err, errlen, FPEG_EIO,
                          "rank %d sent a damaged answer (%d bytes)", s->worker,
                          bytes);
    if (n > s->offcap) {
        uint64_t *o = realloc(s->off, n * sizeof *o);
        if (!o)
            return fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
        s->off = o;
        s->offcap = n;
    }
    const uint64_t *sz = (const uint64_t *)(void *)(s->ans + sizeof a);
    uint64_t at = 0;
    for (size_t i = 0; i < n; i++) {
        s->off[i] = head + at;
        at += sz[i];
    }
    if (head + at != (size_t)bytes)
        return fpeg_failf(err, errlen, FPEG_EIO,
                          "rank %d sent a damaged answer (%d bytes)", s->worker,
                          bytes);
    *data = s->ans;
    *off = s->off;
    *size = sz;
    fpeg_mpi_chunks.slabs++;
    fpeg_mpi_chunks.chunks += n;
    fpeg_mpi_chunks.bytes += (double)at;
    return 0;
}

void fpeg_mpi_chunks_begin(void)
{
    int workers = fpeg_mpi_size() - 1;
    if (!fpeg_mpi_chunks_serving || workers < 1)
        return;
    fpeg_mpi_chunks.base.depth =
        2 * workers < FPEG_MPI_CHUNK_DEPTH ? 2 * workers : FPEG_MPI_CHUNK_DEPTH;
    fpeg_mpi_chunks.t0 = fpeg_clock();
    fpeg_mpi_chunks.base.submit = fpeg_mpi_chunk_submit;
    fpeg_mpi_chunks.base.wait = fpeg_mpi_chunk_wait;
    fpeg_h5_set_chunker(&fpeg_mpi_chunks.base);
}

void fpeg_mpi_chunks_end(void)
{
    fpeg_mpi_chunk_hdr h;
    fpeg_h5_set_chunker(NULL);
    if (getenv("FPEG_MPI_STATS") && fpeg_mpi_chunks.slabs)
        fprintf(stderr,
                "fpeg: sweep: final write: %zu slabs, %zu chunks (%.1f MB) "
                "deflated by the workers, %.3f s, of which rank 0 waited "
                "%.3f s for them\n",
                fpeg_mpi_chunks.slabs, fpeg_mpi_chunks.chunks,
                fpeg_mpi_chunks.bytes / 1e6, fpeg_clock() - fpeg_mpi_chunks.t0,
                fpeg_mpi_chunks.t_wait);
    for (int k = 0; k < FPEG_MPI_CHUNK_DEPTH; k++) {
        free(fpeg_mpi_chunks.slot[k].ans);
        free(fpeg_mpi_chunks.slot[k].off);
    }
    memset(&fpeg_mpi_chunks, 0, sizeof fpeg_mpi_chunks);
    if (!fpeg_mpi_chunks_serving)
        return;
    memset(&h, 0, sizeof h);
    h.stop = 1;
    for (int k = 1; k < fpeg_mpi_size(); k++)
        MPI_Send(&h, (int)sizeof h, MPI_BYTE, k, FPEG_TAG_CHUNKS,
                 MPI_COMM_WORLD);
    fpeg_mpi_chunks_serving = 0;
}

/* Grows *p to n bytes; 0, or -1. */
static int fpeg_mpi_grow(unsigned char **p, size_t *cap, size_t n)
{
    if (n <= *cap)
        return 0;
    unsigned char *b = realloc(*p, n);
    if (!b)
        return -1;
    *p = b;
    *cap = n;
    return 0;
}

/* Chunk c of output `out` of results r: the doubles, zeros to its full
 * size, HDF5's shuffle, deflate into dst (room for cap bytes: *size gets
 * the bytes).  plain and shuf: room for the chunk each.  0, or FPEG_EIO. */
static int fpeg_mpi_pack_chunk(const fpeg_result *r, int out,
                               const fpeg_h5_chunk *c, unsigned char *plain,
                               unsigned char *shuf, unsigned char *dst,
                               size_t cap, uint64_t *size)
{
    size_t pad = (size_t)c->pad, len = (size_t)c->len;
    size_t bytes = pad * sizeof(double);
    uLongf n = (uLongf)cap;
    double *d = (double *)(void *)plain;
    for (size_t i = 0; i < len; i++)
        d[i] = r[c->at + i].v[out];
    memset(d + len, 0, (pad - len) * sizeof *d);
    for (size_t i = 0; i < pad; i++)
        for (size_t b = 0; b < sizeof(double); b++)
            shuf[b * pad + i] = plain[i * sizeof(double) + b];
    if (compress2(dst, &n, shuf, (uLong)bytes, FPEG_H5U_DEFLATE) != Z_OK)
        return FPEG_EIO;
    *size = (uint64_t)n;
    return 0;
}

/* Ranks > 0, after the sweep: builds the final write's chunks rank 0 sends
 * until it says stop, on `threads` OpenMP threads (a chunk each at a time).
 * Each chunk: the output's doubles of its cases, zeros to its full size,
 * then HDF5's shuffle filter (byte k of element i to k * n + i) and its
 * deflate filter (compress2 at FPEG_H5U_DEFLATE), so rank 0 writes the
 * bytes HDF5 would have stored. */
int fpeg_mpi_chunks_serve(int threads)
{
    unsigned char *res = NULL, *chs = NULL, *work = NULL, *ans = NULL;
    size_t rescap = 0, chscap = 0, workcap = 0, anscap = 0;
    int rc = FPEG_OK;
    if (threads < 1)
        threads = 1;
    for (;;) {
        fpeg_mpi_chunk_hdr h;
        fpeg_mpi_chunk_ans a = {FPEG_OK, 0, 0};
        MPI_Status st;
        fpeg_mpi_poll(NULL, 0, 0, FPEG_TAG_CHUNKS, &st);
        MPI_Recv(&h, (int)sizeof h, MPI_BYTE, 0, FPEG_TAG_CHUNKS,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (h.stop)
            break;
        size_t count = (size_t)h.count, nch = (size_t)h.nch;
        size_t nv =
            h.nvars > 0 && h.nvars <= FPEG_OUT_COUNT ? (size_t)h.nvars : 0;
        size_t n = nv * nch, need = sizeof a + n * sizeof(uint64_t);
        int ok =
            fpeg_mpi_grow(&chs, &chscap, nch * sizeof(fpeg_h5_chunk)) == 0 &&
            fpeg_mpi_grow(&res, &rescap, count * sizeof(fpeg_result)) == 0;
        /* (a message larger than the buffer, after a failed growth, is an
         * MPI error: the job ends) */
        MPI_Recv(ok ? chs : NULL, ok ? (int)(nch * sizeof(fpeg_h5_chunk)) : 0,
                 MPI_BYTE, 0, FPEG_TAG_CHUNKS, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        MPI_Recv(ok ? res : NULL, ok ? (int)(count * sizeof(fpeg_result)) : 0,
                 MPI_BYTE, 0, FPEG_TAG_CHUNKS, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        const fpeg_h5_chunk *ch = (const fpeg_h5_chunk *)(void *)chs;
        const fpeg_result *r = (const fpeg_result *)(void *)res;
        /* Every chunk gets room for its worst case (compressBound) in ans;
         * the answers are moved together after. */
        size_t big = 0, room = 0;
        a.rc = ok && nv == (size_t)h.nvars ? FPEG_OK : FPEG_ENOMEM;
        for (size_t k = 0; a.rc == FPEG_OK && k < nch; k++) {
            if (ch[k].len > ch[k].pad || ch[k].at + ch[k].len > count)
                a.rc = FPEG_EINVAL;
            else if ((size_t)ch[k].pad * sizeof(double) > big)
                big = (size_t)ch[k].pad * sizeof(double);
        }
        room = compressBound((uLong)big);
        if (a.rc == FPEG_OK &&
            (fpeg_mpi_grow(&work, &workcap, 2 * big * (size_t)threads) != 0 ||
             fpeg_mpi_grow(&ans, &anscap, need + n * room) != 0))
            a.rc = FPEG_ENOMEM;
        if (a.rc == FPEG_OK) {
            uint64_t *size = (uint64_t *)(void *)(ans + sizeof a);
            int bad = 0;
#pragma omp parallel for schedule(dynamic) num_threads(threads)                \
    reduction(|                                                                \
              : bad)
            for (size_t i = 0; i < n; i++) {
                unsigned char *w =
                    work + 2 * big * (size_t)omp_get_thread_num();
                bad |= fpeg_mpi_pack_chunk(r, h.outs[i / nch], &ch[i % nch], w,
                                           w + big, ans + need + i * room, room,
                                           &size[i]) != 0;
            }
            if (bad)
                a.rc = FPEG_EIO;
            size_t at = need;
            for (size_t i = 0; a.rc == FPEG_OK && i < n; i++) {
                memmove(ans + at, ans + need + i * room, (size_t)size[i]);
                at += (size_t)size[i];
            }
            if (a.rc == FPEG_OK) {
                a.n = n;
                memcpy(ans, &a, sizeof a);
                MPI_Send(ans, (int)at, MPI_BYTE, 0, FPEG_TAG_CHUNKS,
                         MPI_COMM_WORLD);
                continue;
            }
        }
        MPI_Send(&a, (int)sizeof a, MPI_BYTE, 0, FPEG_TAG_CHUNKS,
                 MPI_COMM_WORLD);
        rc = a.rc;
    }
    free(res);
    free(chs);
    free(work);
    free(ans);
    return rc;
}
