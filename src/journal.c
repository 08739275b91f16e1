/* fpeg: the sweep journal (see journal.h).  Records are checksummed with
 * 64-bit FNV-1a (Fowler, Noll, Vo; IETF draft-eastlake-fnv), which is enough
 * to tell a torn or garbled record from a whole one; it is not meant to
 * resist deliberate tampering. */
#define _DEFAULT_SOURCE

#include "journal.h"

#include "fail.h"
#include "fpeg/buildinfo.h"
#include "fpeg/params.h"
#include "sha256.h"
#include "fileio.h"
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#define fpeg_journal_fail fpeg_failf

#define FPEG_JOURNAL_MAGIC "FPEGJRNL"
#define FPEG_JOURNAL_BOM   0x01020304u
/* Bytes of the integrator settings on disk (FPEG_INTEGRATOR_LIST: 32-bit
 * integers, 64-bit doubles). */
#define FPEG_JSIZE_INT    4u
#define FPEG_JSIZE_DOUBLE 8u
#define FPEG_JSIZE_X(type, field) +FPEG_JSIZE_##type
#define FPEG_JOURNAL_INTEG_BYTES (0u FPEG_INTEGRATOR_LIST(FPEG_JSIZE_X))
/* Bytes of the build's identity (fpeg_journal_build on disk). */
#define FPEG_JOURNAL_BUILD_BYTES (32u + 64u + FPEG_JOURNAL_BUILD_FLAGS_LEN + 64u)
/* Fixed part of the header, up to and including the note length: 204
 * bytes besides the integrator settings and the build's identity. */
#define FPEG_JOURNAL_FIXED                                                     \
    (204u + FPEG_JOURNAL_INTEG_BYTES + FPEG_JOURNAL_BUILD_BYTES)
/* Records read or written per system call. */
#define FPEG_JOURNAL_CHUNK 256u

/* A record: index, status, a zero word, the outputs, the five energy terms,
 * the checksum of all of that. */
#define FPEG_JOURNAL_REC_DATA (8u + 4u + 4u + 8u * FPEG_OUT_COUNT + 8u * 5u)
#define FPEG_JOURNAL_REC      (FPEG_JOURNAL_REC_DATA + 8u)

struct fpeg_journal {
    int fd;
    char *path;
    uint64_t end;       /* offset just past the last good record */
    uint64_t read_pos;  /* next record to read */
    uint64_t dropped;   /* bytes after `end` found bad */
    int reading;        /* 1 until fpeg_journal_next reaches the end */
    unsigned char *buf; /* FPEG_JOURNAL_CHUNK records */
    /* fpeg_journal_next reads ahead: ra_len bytes of the file from ra_off
     * (FPEG_JOURNAL_CHUNK records at most; allocated on first use) */
    unsigned char *ra;
    uint64_t ra_off;
    size_t ra_len;
};

static uint64_t fpeg_fnv1a(const unsigned char *p, size_t n)
{
    uint64_t h = 14695981039346656037u;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211u;
    }
    return h;
}

/* Cursor over a byte buffer, native byte order. */
typedef struct {
    unsigned char *p;
    size_t at;
} fpeg_jbuf;

static void fpeg_put(fpeg_jbuf *b, const void *v, size_t n)
{
    memcpy(b->p + b->at, v, n);
    b->at += n;
}

static void fpeg_put_u32(fpeg_jbuf *b, uint32_t v)
{
    fpeg_put(b, &v, 4);
}
static void fpeg_put_i32(fpeg_jbuf *b, int v)
{
    int32_t w = (int32_t)v;
    fpeg_put(b, &w, 4);
}
static void fpeg_put_u64(fpeg_jbuf *b, uint64_t v)
{
    fpeg_put(b, &v, 8);
}
static void fpeg_put_f64(fpeg_jbuf *b, double v)
{
    fpeg_put(b, &v, 8);
}

static void fpeg_get(fpeg_jbuf *b, void *v, size_t n)
{
    memcpy(v, b->p + b->at, n);
    b->at += n;
}

static uint32_t fpeg_get_u32(fpeg_jbuf *b)
{
    uint32_t v;
    fpeg_get(b, &v, 4);
    return v;
}
static int fpeg_get_i32(fpeg_jbuf *b)
{
    int32_t v;
    fpeg_get(b, &v, 4);
    return (int)v;
}
static uint64_t fpeg_get_u64(fpeg_jbuf *b)
{
    uint64_t v;
    fpeg_get(b, &v, 8);
    return v;
}
static double fpeg_get_f64(fpeg_jbuf *b)
{
    double v;
    fpeg_get(b, &v, 8);
    return v;
}

/* The integrator settings' types (FPEG_INTEGRATOR_LIST) on disk. */
#define FPEG_JPUT_INT    fpeg_put_i32
#define FPEG_JPUT_DOUBLE fpeg_put_f64
#define FPEG_JGET_INT    fpeg_get_i32
#define FPEG_JGET_DOUBLE fpeg_get_f64

size_t fpeg_journal_record_size(void)
{
    return FPEG_JOURNAL_REC;
}

static void fpeg_put_text(fpeg_jbuf *b, const char *s, size_t field)
{
    size_t n = strnlen(s, field);
    memset(b->p + b->at, 0, field);
    memcpy(b->p + b->at, s, n);
    b->at += field;
}

static void fpeg_get_text(fpeg_jbuf *b, char *s, size_t field, size_t cap)
{
    size_t n = field < cap - 1 ? field : cap - 1;
    memcpy(s, b->p + b->at, n);
    s[n] = '\0';
    b->at += field;
}

/* The predefined macros that change what the engine computes. */
static const char fpeg_journal_flags[] =
#if defined(__clang__)
    "clang " __clang_version__
#elif defined(__GNUC__)
    "gcc " __VERSION__
#else
    "cc"
#endif
#ifdef __OPTIMIZE__
    " -O"
#endif
#ifdef __FAST_MATH__
    " fast-math"
#endif
#ifdef __NO_MATH_ERRNO__
    " no-math-errno"
#endif
#ifdef __FP_FAST_FMA
    " fast-fma"
#endif
#ifdef __FMA__
    " fma"
#endif
#ifdef __AVX512F__
    " avx512f"
#endif
#ifdef __AVX2__
    " avx2"
#endif
#ifdef __AVX__
    " avx"
#endif
#ifdef __SSE2__
    " sse2"
#endif
#ifdef __aarch64__
    " aarch64"
#endif
#ifdef NDEBUG
    " NDEBUG"
#endif
    "";

void fpeg_journal_build_this(fpeg_journal_build *b)
{
    fpeg_sha256_ctx c;
    unsigned char digest[FPEG_SHA256_DIGEST_LEN];
    fpeg_params p;
    fpeg_integrator in;
    char line[128];
    memset(b, 0, sizeof *b);
    snprintf(b->version, sizeof b->version, "%s", fpeg_version());
    snprintf(b->git, sizeof b->git, "%s", fpeg_git_describe());
    /* The engine variant this CPU dispatches to computes the results too. */
    snprintf(b->flags, sizeof b->flags, "%s; engine %s", fpeg_journal_flags,
             fpeg_cpu_isa());
    fpeg_params_default(&p);
    fpeg_integrator_default(&in);
    fpeg_sha256_init(&c);
    for (int i = 0; i < FPEG_PARAM_COUNT; i++) {
        const fpeg_param_info *info = fpeg_param_info_get((fpeg_param_id)i);
        int n = snprintf(line, sizeof line, "%s=%.17g\n", info->name,
                         fpeg_param_value(&p, (fpeg_param_id)i));
        fpeg_sha256_update(&c, line, (size_t)n);
    }
#define FPEG_JNUM_INT(v)    (double)(v)
#define FPEG_JNUM_DOUBLE(v) (v)
#define FPEG_X(type, field)                                                    \
    fpeg_sha256_update(&c, line,                                               \
                       (size_t)snprintf(line, sizeof line, "%s=%.17g\n",       \
                                        #field, FPEG_JNUM_##type(in.field)));
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
    fpeg_sha256_final(&c, digest);
    fpeg_sha256_to_hex(digest, b->defaults_sha256);
}

int fpeg_journal_build_differs(const fpeg_journal_build *a,
                               const fpeg_journal_build *b, char *what,
                               size_t whatlen)
{
    const char *names[4] = {"fpeg version", "git describe", "build flags",
                            "parameter defaults"};
    const char *x[4] = {a->version, a->git, a->flags, a->defaults_sha256};
    const char *y[4] = {b->version, b->git, b->flags, b->defaults_sha256};
    size_t at = 0;
    int differs = 0;
    if (what && whatlen)
        what[0] = '\0';
    for (int k = 0; k < 4; k++) {
        if (strcmp(x[k], y[k]) == 0)
            continue;
        differs = 1;
        if (what && at < whatlen)
            at += (size_t)snprintf(what + at, whatlen - at,
                                   "%s%s '%s' in the journal, '%s' in this build",
                                   at ? "; " : "", names[k], x[k], y[k]);
    }
    return differs;
}

/* Serialises the header into buf (at least FPEG_JOURNAL_FIXED + note + 8
 * bytes); returns its length. */
static size_t fpeg_journal_header(const fpeg_journal_info *in,
                                  unsigned char *buf)
{
    fpeg_jbuf b = {buf, 0};
    size_t note_len = strnlen(in->note, FPEG_JOURNAL_NOTE_MAX - 1);
    fpeg_put(&b, FPEG_JOURNAL_MAGIC, 8);
    fpeg_put_u32(&b, FPEG_JOURNAL_VERSION);
    fpeg_put_u32(&b, FPEG_JOURNAL_BOM);
    fpeg_put_u32(&b, (uint32_t)(FPEG_JOURNAL_FIXED + note_len + 8u));
    fpeg_put_u32(&b, FPEG_JOURNAL_REC);
    fpeg_put_u32(&b, FPEG_OUT_COUNT);
    fpeg_put_i32(&b, in->model);
    fpeg_put_u64(&b, in->ncases);
    fpeg_put_text(&b, in->spec_sha256, 64);
    fpeg_put_text(&b, in->cases_sha256, 64);
    /* every integrator setting, in FPEG_INTEGRATOR_LIST order */
#define FPEG_X(type, field) FPEG_JPUT_##type(&b, in->integ.field);
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
    fpeg_put_text(&b, in->build.version, sizeof in->build.version);
    fpeg_put_text(&b, in->build.git, sizeof in->build.git);
    fpeg_put_text(&b, in->build.flags, sizeof in->build.flags);
    fpeg_put_text(&b, in->build.defaults_sha256, 64);
    fpeg_put_text(&b, in->start_time, FPEG_JOURNAL_TIME_LEN);
    fpeg_put_u32(&b, (uint32_t)note_len);
    /* b.at == FPEG_JOURNAL_FIXED here */
    fpeg_put(&b, in->note, note_len);
    fpeg_put_u64(&b, fpeg_fnv1a(buf, b.at));
    return b.at;
}

static fpeg_journal *fpeg_journal_alloc(const char *path)
{
    fpeg_journal *j = calloc(1, sizeof *j);
    if (!j)
        return NULL;
    j->fd = -1;
    j->path = strdup(path);
    j->buf = malloc((size_t)FPEG_JOURNAL_CHUNK * FPEG_JOURNAL_REC);
    if (!j->path || !j->buf) {
        free(j->path);
        free(j->buf);
        free(j);
        return NULL;
    }
    return j;
}

void fpeg_journal_close(fpeg_journal *j)
{
    if (!j)
        return;
    if (j->fd >= 0)
        close(j->fd); /* releases the flock */
    free(j->path);
    free(j->buf);
    free(j->ra);
    free(j);
}

static int fpeg_journal_lock(fpeg_journal *j, char *err, size_t errlen)
{
    while (flock(j->fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EINTR)
            continue;
        if (errno == EWOULDBLOCK)
            return fpeg_journal_fail(err, errlen, FPEG_EBUSY,
                                     "journal '%s' is in use by another fpeg "
                                     "sweep",
                                     j->path);
        return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                 "cannot lock journal '%s': %s", j->path,
                                 strerror(errno));
    }
    return 0;
}

/* A journal just created, its header n bytes: appends go after it. */
static fpeg_journal *fpeg_journal_created(fpeg_journal *j, size_t n, int *rc)
{
    j->end = j->read_pos = n;
    j->reading = 0;
    if (rc)
        *rc = 0;
    return j;
}

fpeg_journal *fpeg_journal_create(const char *path,
                                  const fpeg_journal_info *info, int *rc,
                                  char *err, size_t errlen)
{
    unsigned char hdr[FPEG_JOURNAL_FIXED + FPEG_JOURNAL_NOTE_MAX + 8];
    fpeg_journal *j = fpeg_journal_alloc(path);
    int r = FPEG_EIO;
    if (!j) {
        r = FPEG_ENOMEM;
        fpeg_journal_fail(err, errlen, r, "out of memory");
        goto fail;
    }
    /* No O_TRUNC: a journal another sweep holds must survive our attempt;
     * no symbolic link or other non-regular file is opened or truncated. */
    r = fpeg_fileio_open_regular(path, O_RDWR | O_CREAT, "journal", &j->fd, err,
                                 errlen);
    if (r != FPEG_OK)
        goto fail;
    if ((r = fpeg_journal_lock(j, err, errlen)) != 0)
        goto fail;
    r = FPEG_EIO;
    size_t n = fpeg_journal_header(info, hdr);
    if (ftruncate(j->fd, 0) != 0 ||
        fpeg_fileio_pwrite_all(j->fd, hdr, n, 0) != 0) {
        fpeg_journal_fail(err, errlen, r, "cannot write journal '%s': %s", path,
                          strerror(errno));
        /* Ours (locked, truncated): a header cut short would only make the
         * next --resume refuse it. */
        unlink(path);
        goto fail;
    }
    if ((r = fpeg_fileio_sync(j->fd, path, err, errlen)) != FPEG_OK ||
        (r = fpeg_fileio_sync_dir(path, err, errlen)) != FPEG_OK)
        goto fail;
    return fpeg_journal_created(j, n, rc);
fail:
    fpeg_journal_close(j);
    if (rc)
        *rc = r;
    return NULL;
}

fpeg_journal *fpeg_journal_create_new(const char *path,
                                      const fpeg_journal_info *info, int *rc,
                                      char *err, size_t errlen)
{
    unsigned char hdr[FPEG_JOURNAL_FIXED + FPEG_JOURNAL_NOTE_MAX + 8];
    fpeg_journal *j = fpeg_journal_alloc(path);
    fpeg_fileio_tmp t;
    int r;
    if (!j) {
        r = fpeg_journal_fail(err, errlen, FPEG_ENOMEM, "out of memory");
        goto fail;
    }
    /* A fresh name (O_EXCL | O_NOFOLLOW), locked, its header written and
     * synced before rename(2) gives it the journal's name: a kill at any
     * point leaves either no journal or a whole header. */
    if ((r = fpeg_fileio_tmp_open(&t, path, err, errlen)) != FPEG_OK)
        goto fail;
    j->fd = t.fd;
    if ((r = fpeg_journal_lock(j, err, errlen)) != 0)
        goto discard;
    size_t n = fpeg_journal_header(info, hdr);
    if (fpeg_fileio_pwrite_all(j->fd, hdr, n, 0) != 0) {
        r = fpeg_journal_fail(err, errlen, FPEG_EIO,
                              "cannot write journal '%s': %s", t.tmp,
                              strerror(errno));
        goto discard;
    }
    if ((r = fpeg_fileio_sync(j->fd, t.tmp, err, errlen)) != FPEG_OK)
        goto discard;
    if (rename(t.tmp, path) != 0) {
        r = fpeg_journal_fail(err, errlen, FPEG_EIO,
                              "cannot rename '%s' to '%s': %s", t.tmp, path,
                              strerror(errno));
        goto discard;
    }
    free(t.tmp);
    free(t.path);
    if ((r = fpeg_fileio_sync_dir(path, err, errlen)) != FPEG_OK)
        goto fail;
    return fpeg_journal_created(j, n, rc);
discard:
    j->fd = -1; /* t's to close, and its name to remove */
    fpeg_fileio_tmp_discard(&t);
fail:
    fpeg_journal_close(j);
    if (rc)
        *rc = r;
    return NULL;
}

fpeg_journal *fpeg_journal_open(const char *path, fpeg_journal_info *info,
                                int *rc, char *err, size_t errlen)
{
    unsigned char hdr[FPEG_JOURNAL_FIXED + FPEG_JOURNAL_NOTE_MAX + 8];
    fpeg_journal *j = fpeg_journal_alloc(path);
    int r = FPEG_EIO;
    if (!j) {
        r = FPEG_ENOMEM;
        fpeg_journal_fail(err, errlen, r, "out of memory");
        goto fail;
    }
    r = fpeg_fileio_open_regular(path, O_RDWR, "journal", &j->fd, err, errlen);
    if (r != FPEG_OK)
        goto fail;
    if ((r = fpeg_journal_lock(j, err, errlen)) != 0)
        goto fail;
    ssize_t got = fpeg_fileio_pread_all(j->fd, hdr, FPEG_JOURNAL_FIXED, 0);
    if (got < 0) {
        r = FPEG_EIO;
        fpeg_journal_fail(err, errlen, r, "cannot read journal '%s': %s", path,
                          strerror(errno));
        goto fail;
    }
    r = FPEG_EBADFILE;
    fpeg_jbuf b = {hdr, 0};
    if ((size_t)got < FPEG_JOURNAL_FIXED ||
        memcmp(hdr, FPEG_JOURNAL_MAGIC, 8) != 0) {
        fpeg_journal_fail(err, errlen, r,
                          "'%s' is not an fpeg sweep journal (or its header "
                          "is cut short)",
                          path);
        goto fail;
    }
    b.at = 8;
    uint32_t version = fpeg_get_u32(&b), bom = fpeg_get_u32(&b);
    uint32_t hsize = fpeg_get_u32(&b), rsize = fpeg_get_u32(&b);
    uint32_t nout = fpeg_get_u32(&b);
    if (bom != FPEG_JOURNAL_BOM) {
        fpeg_journal_fail(err, errlen, r,
                          "journal '%s' was written on a machine of another "
                          "byte order",
                          path);
        goto fail;
    }
    if (version != FPEG_JOURNAL_VERSION || rsize != FPEG_JOURNAL_REC ||
        nout != FPEG_OUT_COUNT) {
        fpeg_journal_fail(err, errlen, r,
                          "journal '%s' has format version %u with %u outputs "
                          "per record; this fpeg writes version %u with %u",
                          path, (unsigned)version, (unsigned)nout,
                          (unsigned)FPEG_JOURNAL_VERSION,
                          (unsigned)FPEG_OUT_COUNT);
        goto fail;
    }
    if (hsize < FPEG_JOURNAL_FIXED + 8 || hsize > sizeof hdr) {
        fpeg_journal_fail(err, errlen, r, "journal '%s': damaged header", path);
        goto fail;
    }
    got = fpeg_fileio_pread_all(j->fd, hdr + FPEG_JOURNAL_FIXED,
                                hsize - FPEG_JOURNAL_FIXED, FPEG_JOURNAL_FIXED);
    uint64_t sum;
    if (got != (ssize_t)(hsize - FPEG_JOURNAL_FIXED) ||
        (memcpy(&sum, hdr + hsize - 8, 8), sum != fpeg_fnv1a(hdr, hsize - 8))) {
        fpeg_journal_fail(err, errlen, r, "journal '%s': damaged header", path);
        goto fail;
    }
    memset(info, 0, sizeof *info);
    info->model = fpeg_get_i32(&b);
    info->ncases = fpeg_get_u64(&b);
    fpeg_get_text(&b, info->spec_sha256, 64, sizeof info->spec_sha256);
    fpeg_get_text(&b, info->cases_sha256, 64, sizeof info->cases_sha256);
#define FPEG_X(type, field) info->integ.field = FPEG_JGET_##type(&b);
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
    fpeg_get_text(&b, info->build.version, sizeof info->build.version,
                  sizeof info->build.version);
    fpeg_get_text(&b, info->build.git, sizeof info->build.git,
                  sizeof info->build.git);
    fpeg_get_text(&b, info->build.flags, sizeof info->build.flags,
                  sizeof info->build.flags);
    fpeg_get_text(&b, info->build.defaults_sha256, 64,
                  sizeof info->build.defaults_sha256);
    fpeg_get_text(&b, info->start_time, FPEG_JOURNAL_TIME_LEN,
                  sizeof info->start_time);
    uint32_t note_len = fpeg_get_u32(&b);
    if (note_len != hsize - FPEG_JOURNAL_FIXED - 8) {
        fpeg_journal_fail(err, errlen, r, "journal '%s': damaged header", path);
        goto fail;
    }
    fpeg_get_text(&b, info->note, note_len, sizeof info->note);
    j->end = j->read_pos = hsize;
    j->reading = 1;
    if (rc)
        *rc = 0;
    return j;
fail:
    fpeg_journal_close(j);
    if (rc)
        *rc = r;
    return NULL;
}

static void fpeg_journal_encode(unsigned char *rec, uint64_t index,
                                const fpeg_result *r)
{
    fpeg_jbuf b = {rec, 0};
    fpeg_put_u64(&b, index);
    fpeg_put_i32(&b, (int)r->status);
    fpeg_put_u32(&b, 0);
    for (int k = 0; k < FPEG_OUT_COUNT; k++)
        fpeg_put_f64(&b, r->v[k]);
    fpeg_put_f64(&b, r->w_gas);
    fpeg_put_f64(&b, r->e_load);
    fpeg_put_f64(&b, r->e_visc);
    fpeg_put_f64(&b, r->q_added);
    fpeg_put_f64(&b, r->u_scav);
    fpeg_put_u64(&b, fpeg_fnv1a(rec, FPEG_JOURNAL_REC_DATA));
}

/* 1 for a whole record with a good checksum and a known status. */
static int fpeg_journal_decode(unsigned char *rec, uint64_t *index,
                               fpeg_result *r)
{
    fpeg_jbuf b = {rec, 0};
    uint64_t sum;
    memcpy(&sum, rec + FPEG_JOURNAL_REC_DATA, 8);
    if (sum != fpeg_fnv1a(rec, FPEG_JOURNAL_REC_DATA))
        return 0;
    *index = fpeg_get_u64(&b);
    int st = fpeg_get_i32(&b);
    if (st < 0 || st >= FPEG_STATUS_COUNT || fpeg_get_u32(&b) != 0)
        return 0;
    r->status = (fpeg_status)st;
    for (int k = 0; k < FPEG_OUT_COUNT; k++)
        r->v[k] = fpeg_get_f64(&b);
    r->w_gas = fpeg_get_f64(&b);
    r->e_load = fpeg_get_f64(&b);
    r->e_visc = fpeg_get_f64(&b);
    r->q_added = fpeg_get_f64(&b);
    r->u_scav = fpeg_get_f64(&b);
    return 1;
}

int fpeg_journal_next(fpeg_journal *j, uint64_t *index, fpeg_result *r,
                      char *err, size_t errlen)
{
    if (!j->reading)
        return 0;
    /* One read a chunk of records, not one a record (a resume reads every
     * journal of a sweep through here). */
    if (j->read_pos < j->ra_off ||
        j->read_pos + FPEG_JOURNAL_REC > j->ra_off + j->ra_len) {
        size_t cap = (size_t)FPEG_JOURNAL_CHUNK * FPEG_JOURNAL_REC;
        if (!j->ra && !(j->ra = malloc(cap)))
            return fpeg_journal_fail(err, errlen, FPEG_ENOMEM,
                                     "out of memory");
        ssize_t got = fpeg_fileio_pread_all(j->fd, j->ra, cap, j->read_pos);
        if (got < 0)
            return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                     "cannot read journal '%s': %s", j->path,
                                     strerror(errno));
        j->ra_off = j->read_pos;
        j->ra_len = (size_t)got;
    }
    size_t at = (size_t)(j->read_pos - j->ra_off);
    if (j->ra_len - at >= FPEG_JOURNAL_REC &&
        fpeg_journal_decode(j->ra + at, index, r)) {
        j->read_pos += FPEG_JOURNAL_REC;
        j->end = j->read_pos;
        return 1;
    }
    /* The end, clean or not: what follows the last good record is dropped. */
    j->reading = 0;
    struct stat st;
    if (fstat(j->fd, &st) != 0)
        return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                 "cannot stat journal '%s': %s", j->path,
                                 strerror(errno));
    j->dropped =
        (uint64_t)st.st_size > j->end ? (uint64_t)st.st_size - j->end : 0;
    return 0;
}

uint64_t fpeg_journal_dropped_bytes(const fpeg_journal *j)
{
    return j->dropped;
}

uint64_t fpeg_journal_tell(const fpeg_journal *j)
{
    return j->reading ? j->read_pos : j->end;
}

int fpeg_journal_read_at(fpeg_journal *j, uint64_t offset, size_t n,
                         uint64_t *index, fpeg_result *results, char *err,
                         size_t errlen)
{
    size_t done = 0;
    while (done < n) {
        size_t m =
            n - done < FPEG_JOURNAL_CHUNK ? n - done : FPEG_JOURNAL_CHUNK;
        size_t bytes = m * FPEG_JOURNAL_REC;
        uint64_t at = offset + (uint64_t)done * FPEG_JOURNAL_REC;
        ssize_t got = fpeg_fileio_pread_all(j->fd, j->buf, bytes, at);
        if (got < 0)
            return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                     "cannot read journal '%s': %s", j->path,
                                     strerror(errno));
        for (size_t k = 0; k < m; k++)
            if ((size_t)got < (k + 1) * FPEG_JOURNAL_REC ||
                !fpeg_journal_decode(j->buf + k * FPEG_JOURNAL_REC,
                                     &index[done + k], &results[done + k]))
                return fpeg_journal_fail(
                    err, errlen, FPEG_EBADFILE,
                    "journal '%s': record at byte %llu is damaged or missing",
                    j->path,
                    (unsigned long long)(at + (uint64_t)k * FPEG_JOURNAL_REC));
        done += m;
    }
    return 0;
}

int fpeg_journal_append(fpeg_journal *j, const size_t *index,
                        const fpeg_result *results, size_t n, char *err,
                        size_t errlen)
{
    if (j->reading)
        return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                 "journal '%s': append before its records "
                                 "were read",
                                 j->path);
    if (j->dropped) {
        /* A torn tail: cut it off so the new records follow the good ones. */
        if (ftruncate(j->fd, (off_t)j->end) != 0)
            return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                     "cannot truncate journal '%s': %s",
                                     j->path, strerror(errno));
        j->dropped = 0;
    }
    size_t done = 0;
    while (done < n) {
        size_t m =
            n - done < FPEG_JOURNAL_CHUNK ? n - done : FPEG_JOURNAL_CHUNK;
        for (size_t k = 0; k < m; k++)
            fpeg_journal_encode(j->buf + k * FPEG_JOURNAL_REC,
                                (uint64_t)index[done + k], &results[done + k]);
        if (fpeg_fileio_pwrite_all(j->fd, j->buf, m * FPEG_JOURNAL_REC,
                                   j->end) != 0)
            return fpeg_journal_fail(err, errlen, FPEG_EIO,
                                     "cannot write journal '%s': %s", j->path,
                                     strerror(errno));
        j->end += m * FPEG_JOURNAL_REC;
        done += m;
    }
    return fpeg_fileio_sync(j->fd, j->path, err, errlen);
}

int fpeg_journal_remove(const char *path, char *err, size_t errlen)
{
    return fpeg_fileio_remove(path, "journal", err, errlen);
}
