/* fpeg: HDF5 helpers for netCDF-4-compatible files (see h5util.h).
 * References: HDF5 1.10 reference manual (H5P creation order, H5Z filters,
 * H5DS dimension scales); netCDF-4 format spec ("NetCDF-4 Format", Unidata)
 * for what a netCDF reader expects of a plain HDF5 file. */
#define _GNU_SOURCE /* fallocate */

#include "h5util.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5_hl.h>

#include "fault.h"
#include "fpeg/buildinfo.h"

void fpeg_h5u_begin(fpeg_h5u *u, const char *file, char *err, size_t errlen)
{
    u->file = file ? file : "(null)";
    u->err = err;
    u->errlen = err ? errlen : 0;
    u->failed = 0;
    u->code = FPEG_OK;
    u->saved_fn = NULL;
    u->saved_data = NULL;
    if (u->errlen > 0)
        u->err[0] = '\0';
    /* Failures are reported through err, not printed by HDF5. */
    H5Eget_auto2(H5E_DEFAULT, &u->saved_fn, &u->saved_data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

void fpeg_h5u_end(fpeg_h5u *u)
{
    H5Eset_auto2(H5E_DEFAULT, u->saved_fn, u->saved_data);
}

typedef struct {
    char text[256];
    int found;
} fpeg_h5u_detail;

/* H5E_WALK_UPWARD visits the innermost (most specific) error first. */
static herr_t fpeg_h5u_walk(unsigned n, const H5E_error2_t *e, void *data)
{
    fpeg_h5u_detail *d = data;
    (void)n;
    if (!d->found && e->desc && e->desc[0]) {
        snprintf(d->text, sizeof d->text, "%s (in %s)", e->desc,
                 e->func_name ? e->func_name : "?");
        d->found = 1;
    }
    return 0;
}

int fpeg_h5u_fail(fpeg_h5u *u, const char *call, const char *object)
{
    fpeg_h5u_detail d;
    if (u->failed)
        return FPEG_EIO;
    u->failed = 1;
    u->code = FPEG_EIO;
    d.text[0] = '\0';
    d.found = 0;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, fpeg_h5u_walk, &d);
    if (u->errlen == 0)
        return FPEG_EIO;
    if (object)
        snprintf(u->err, u->errlen, "%s: %s '%s' failed%s%s", u->file, call,
                 object, d.found ? ": " : "", d.text);
    else
        snprintf(u->err, u->errlen, "%s: %s failed%s%s", u->file, call,
                 d.found ? ": " : "", d.text);
    return FPEG_EIO;
}

int fpeg_h5u_failf(fpeg_h5u *u, int code, const char *fmt, ...)
{
    va_list ap;
    size_t n;
    if (u->failed)
        return code;
    u->failed = 1;
    u->code = code;
    if (u->errlen == 0)
        return code;
    snprintf(u->err, u->errlen, "%s: ", u->file);
    n = strlen(u->err);
    if (n < u->errlen) {
        va_start(ap, fmt);
        vsnprintf(u->err + n, u->errlen - n, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* A failure of the file-I/O module: its message is already in err. */
static int fpeg_h5u_fileio_failed(fpeg_h5u *u, int code)
{
    if (!u->failed) {
        u->failed = 1;
        u->code = code;
    }
    return code;
}

/* HDF5 1.10 must never see a failing write: when a write of its own driver
 * fails (a full disk), H5Dclose/H5Fclose fail after freeing the object but
 * leave its id registered, and the library's atexit shutdown
 * (H5_term_library -> H5F__close_cb) then dereferences freed memory: the
 * exit-139 crash of issue 14.  So a file is built in memory (HDF5's core
 * driver, no backing store) and written out by fpeg_h5u_commit through the
 * file-I/O module, at the price of the compressed file held in memory while
 * it is built.  A file that may be larger than FPEG_H5U_CORE_MAX (a sweep
 * larger than memory, issue 12) is built by HDF5 on the temporary file
 * instead, after the disk space for its upper bound has been reserved
 * (fallocate, keeping the size), so the writes that follow cannot run out
 * of space; the reservation beyond the end is released at commit. */
#define FPEG_H5U_CORE_INCREMENT ((size_t)4 << 20)

/* Reserves n bytes of disk for t's file: FPEG_OK, or a message. */
static int fpeg_h5u_reserve(fpeg_h5u *u, fpeg_fileio_tmp *t, size_t n)
{
    int e = 0;
    if (fpeg_fault_space())
        e = ENOSPC;
    else if (fallocate(t->fd, FALLOC_FL_KEEP_SIZE, 0, (off_t)n) != 0)
        e = errno;
    if (e == 0 || e == EOPNOTSUPP || e == ENOSYS)
        return FPEG_OK; /* where it cannot be reserved: best effort */
    return fpeg_h5u_failf(u, FPEG_EIO,
                          "cannot reserve %.0f MB of disk for '%s': %s",
                          (double)n / 1e6, t->tmp, strerror(e));
}

hid_t fpeg_h5u_create(fpeg_h5u *u, fpeg_fileio_tmp *t, const char *path,
                      size_t bound)
{
    hid_t fcpl, fapl, file;
    const unsigned order = H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED;
    /* The temporary file first, so an unwritable place is reported before
     * the file is built; commit fills it. */
    int rc = fpeg_fileio_tmp_open(t, path, u->err, u->errlen);
    if (rc != FPEG_OK)
        return fpeg_h5u_fileio_failed(u, rc);
    u->on_disk = bound > FPEG_H5U_CORE_MAX;
    if (u->on_disk && fpeg_h5u_reserve(u, t, bound) != FPEG_OK) {
        fpeg_fileio_tmp_discard(t);
        return -1;
    }
    fcpl = H5Pcreate(H5P_FILE_CREATE);
    fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fcpl < 0 || fapl < 0 || H5Pset_link_creation_order(fcpl, order) < 0 ||
        H5Pset_attr_creation_order(fcpl, order) < 0 ||
        (u->on_disk ? H5Pset_fapl_sec2(fapl)
                    : H5Pset_fapl_core(fapl, FPEG_H5U_CORE_INCREMENT, 0)) < 0 ||
        /* 1.8 file format: creation order and dense (large) attributes,
         * readable by netCDF-C built on HDF5 1.8 or later. */
        H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18) < 0) {
        fpeg_h5u_fail(u, "H5Pcreate/H5Pset (file properties)", NULL);
        if (fcpl >= 0)
            H5Pclose(fcpl);
        if (fapl >= 0)
            H5Pclose(fapl);
        fpeg_fileio_tmp_discard(t);
        return -1;
    }
    /* In memory under the temporary name (no backing store: not opened),
     * or on the temporary file, which must be the one we created */
    file = fpeg_fault_hdf5() ? -1 : H5Fcreate(t->tmp, H5F_ACC_TRUNC, fcpl, fapl);
    if (file < 0)
        fpeg_h5u_fail(u, "H5Fcreate", t->tmp);
    if (file >= 0 && u->on_disk) {
        void *h = NULL;
        if (H5Fget_vfd_handle(file, H5P_DEFAULT, &h) < 0 || !h ||
            !fpeg_fileio_tmp_same(t, *(int *)h)) {
            fpeg_h5u_failf(u, FPEG_EIO,
                           "'%s' was replaced while it was being written",
                           t->tmp);
            H5Fclose(file);
            file = -1;
        }
    }
    H5Pclose(fcpl);
    H5Pclose(fapl);
    if (file < 0)
        fpeg_fileio_tmp_discard(t);
    return file;
}

/* Closes an on-disk file and releases the reserved space beyond its end. */
static int fpeg_h5u_commit_disk(fpeg_h5u *u, hid_t file, fpeg_fileio_tmp *t)
{
    struct stat st;
    int rc;
    if (fpeg_fault_hdf5() || H5Fclose(file) < 0) {
        rc = fpeg_h5u_fail(u, "H5Fclose", t->tmp);
        fpeg_fileio_tmp_discard(t);
        return rc;
    }
    /* the reservation kept the size HDF5 wrote; blocks past it go back */
    if (fstat(t->fd, &st) != 0 || ftruncate(t->fd, st.st_size) != 0) {
        rc = fpeg_h5u_failf(u, FPEG_EIO, "cannot truncate '%s': %s", t->tmp,
                            strerror(errno));
        fpeg_fileio_tmp_discard(t);
        return rc;
    }
    rc = fpeg_fileio_tmp_commit(t, u->err, u->errlen);
    return rc ? fpeg_h5u_fileio_failed(u, rc) : FPEG_OK;
}

int fpeg_h5u_commit(fpeg_h5u *u, hid_t file, fpeg_fileio_tmp *t)
{
    ssize_t size;
    void *handle = NULL;
    int rc;
    if (u->on_disk)
        return fpeg_h5u_commit_disk(u, file, t);
    /* Everything flushed into the in-memory image.  The image is the core
     * driver's own buffer (its file handle), of the file's size (what
     * H5Fget_file_image gives without a buffer): no copy of it is made.
     * H5Fget_file_image's copy is not used: HDF5 1.10.8 clears the status
     * flags of a version-2 superblock in it without updating the checksum,
     * so the copy cannot be opened. */
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
        rc = fpeg_h5u_fail(u, "H5Fflush", t->tmp);
        fpeg_h5u_discard(u, file, t);
        return rc;
    }
    size = H5Fget_file_image(file, NULL, 0);
    if (size <= 0 || H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 ||
        !handle || !*(unsigned char **)handle) {
        rc = fpeg_h5u_fail(u, "H5Fget_file_image/H5Fget_vfd_handle", t->tmp);
        fpeg_h5u_discard(u, file, t);
        return rc;
    }
    if (fpeg_fileio_pwrite_all(t->fd, *(unsigned char **)handle,
                               (size_t)size, 0) != 0) {
        rc = fpeg_h5u_failf(u, FPEG_EIO, "cannot write '%s': %s", t->tmp,
                            strerror(errno));
        fpeg_h5u_discard(u, file, t);
        return rc;
    }
    if (H5Fclose(file) < 0) { /* in memory: nothing to write */
        rc = fpeg_h5u_fail(u, "H5Fclose", t->tmp);
        fpeg_fileio_tmp_discard(t);
        return rc;
    }
    /* The data must be on disk before the name points at them. */
    rc = fpeg_fileio_tmp_commit(t, u->err, u->errlen);
    return rc ? fpeg_h5u_fileio_failed(u, rc) : FPEG_OK;
}

void fpeg_h5u_discard(fpeg_h5u *u, hid_t file, fpeg_fileio_tmp *t)
{
    (void)u;
    if (file >= 0)
        H5Fclose(file); /* in memory, or within the reserved space */
    fpeg_fileio_tmp_discard(t);
}

int fpeg_h5u_attr_str(fpeg_h5u *u, hid_t obj, const char *name,
                      const char *value)
{
    hid_t type = -1, space = -1, attr = -1;
    size_t n = strlen(value) + 1;
    char small[2] = {0, 0};
    const char *buf = value;
    int rc = -1;
    /* Size 1 would read back as a bare byte in h5py/h5netcdf. */
    if (n < 2) {
        n = 2;
        buf = small;
    }
    type = H5Tcopy(H5T_C_S1);
    if (type < 0 || H5Tset_size(type, n) < 0 ||
        H5Tset_strpad(type, H5T_STR_NULLTERM) < 0 ||
        H5Tset_cset(type, H5T_CSET_ASCII) < 0) {
        fpeg_h5u_fail(u, "H5Tcopy/H5Tset_size (string type)", name);
        goto done;
    }
    space = H5Screate(H5S_SCALAR);
    if (space < 0) {
        fpeg_h5u_fail(u, "H5Screate", name);
        goto done;
    }
    attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    if (attr < 0) {
        fpeg_h5u_fail(u, "H5Acreate2", name);
        goto done;
    }
    if (H5Awrite(attr, type, buf) < 0) {
        fpeg_h5u_fail(u, "H5Awrite", name);
        goto done;
    }
    rc = 0;
done:
    if (attr >= 0 && H5Aclose(attr) < 0 && rc == 0)
        rc = fpeg_h5u_fail(u, "H5Aclose", name);
    if (space >= 0)
        H5Sclose(space);
    if (type >= 0)
        H5Tclose(type);
    return rc;
}

/* Creates attribute name over space and writes v; closes space. */
static int fpeg_h5u_attr_write(fpeg_h5u *u, hid_t obj, const char *name,
                               hid_t space, hid_t filetype, hid_t memtype,
                               const void *v)
{
    int rc = 0;
    hid_t attr =
        H5Acreate2(obj, name, filetype, space, H5P_DEFAULT, H5P_DEFAULT);
    if (attr < 0)
        rc = fpeg_h5u_fail(u, "H5Acreate2", name);
    else if (H5Awrite(attr, memtype, v) < 0)
        rc = fpeg_h5u_fail(u, "H5Awrite", name);
    if (attr >= 0 && H5Aclose(attr) < 0 && rc == 0)
        rc = fpeg_h5u_fail(u, "H5Aclose", name);
    H5Sclose(space);
    return rc;
}

static int fpeg_h5u_attr_scalar(fpeg_h5u *u, hid_t obj, const char *name,
                                hid_t filetype, hid_t memtype, const void *v)
{
    hid_t space = H5Screate(H5S_SCALAR);
    if (space < 0)
        return fpeg_h5u_fail(u, "H5Screate", name);
    return fpeg_h5u_attr_write(u, obj, name, space, filetype, memtype, v);
}

int fpeg_h5u_attr_double(fpeg_h5u *u, hid_t obj, const char *name, double v)
{
    return fpeg_h5u_attr_scalar(u, obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                &v);
}

int fpeg_h5u_attr_int(fpeg_h5u *u, hid_t obj, const char *name, int v)
{
    return fpeg_h5u_attr_scalar(u, obj, name, H5T_STD_I32LE, H5T_NATIVE_INT,
                                &v);
}

int fpeg_h5u_provenance(fpeg_h5u *u, hid_t f, const fpeg_h5_meta *m,
                        const char *kind, fpeg_model model,
                        const char *default_title)
{
    char source[256];
    int rc = 0;
    snprintf(source, sizeof source, "fpeg %s (%s)", fpeg_version(),
             fpeg_git_describe());
    rc |= fpeg_h5u_attr_str(u, f, "Conventions", "CF-1.8");
    rc |= fpeg_h5u_attr_str(u, f, "title",
                            m && m->title ? m->title : default_title);
    rc |= fpeg_h5u_attr_str(u, f, "source", source);
    if (m && m->history)
        rc |= fpeg_h5u_attr_str(u, f, "history", m->history);
    rc |= fpeg_h5u_attr_str(u, f, "kind", kind);
    rc |= fpeg_h5u_attr_str(u, f, "model", fpeg_model_str(model));
    if (m && m->spec_text)
        rc |= fpeg_h5u_attr_str(u, f, "spec", m->spec_text);
    if (m && m->spec_sha256)
        rc |= fpeg_h5u_attr_str(u, f, "spec_sha256", m->spec_sha256);
    if (m && m->spec_path)
        rc |= fpeg_h5u_attr_str(u, f, "spec_path", m->spec_path);
    if (m && m->integ)
        rc |= fpeg_h5u_attr_integrator(u, f, m->integ);
    if (m)
        rc |= fpeg_h5u_attr_int(u, f, "threads", m->threads);
    if (m && m->ranks > 0)
        rc |= fpeg_h5u_attr_int(u, f, "mpi_ranks", m->ranks);
    if (m && m->start_time)
        rc |= fpeg_h5u_attr_str(u, f, "start_time", m->start_time);
    if (m && m->end_time)
        rc |= fpeg_h5u_attr_str(u, f, "end_time", m->end_time);
    rc |= fpeg_h5u_attr_str(u, f, "fpeg_version", fpeg_version());
    fpeg_buildinfo bi; /* host, cpu_isa, compiler, library versions */
    fpeg_buildinfo_get(&bi);
#define FPEG_X(field, meaning) rc |= fpeg_h5u_attr_str(u, f, #field, bi.field);
    FPEG_BUILDINFO_LIST(FPEG_X)
#undef FPEG_X
    return rc ? FPEG_EIO : 0;
}

int fpeg_h5u_attr_integrator(fpeg_h5u *u, hid_t obj, const fpeg_integrator *in)
{
    int rc = 0;
#define FPEG_H5U_ATTR_INT    fpeg_h5u_attr_int
#define FPEG_H5U_ATTR_DOUBLE fpeg_h5u_attr_double
#define FPEG_X(type, field)                                                    \
    rc |= FPEG_H5U_ATTR_##type(u, obj, "integrator_" #field, in->field);
    FPEG_INTEGRATOR_LIST(FPEG_X)
#undef FPEG_X
#undef FPEG_H5U_ATTR_INT
#undef FPEG_H5U_ATTR_DOUBLE
    return rc;
}

int fpeg_h5u_attr_array(fpeg_h5u *u, hid_t obj, const char *name,
                        hid_t filetype, hid_t memtype, size_t n, const void *v)
{
    hsize_t dim = n;
    hid_t space;
    if (n == 0)
        return fpeg_h5u_failf(u, FPEG_EINVAL, "attribute '%s' has no values",
                              name);
    space = H5Screate_simple(1, &dim, NULL);
    if (space < 0)
        return fpeg_h5u_fail(u, "H5Screate_simple", name);
    return fpeg_h5u_attr_write(u, obj, name, space, filetype, memtype, v);
}

/* Whole last axes while they fit the byte budget, then as much of the next
 * axis as fits, spread evenly over the chunks that axis needs (100 rows in
 * chunks of 81 would store 162), and 1 before it. */
static void fpeg_h5u_chunk_shape(int rank, const hsize_t *dims, size_t elsize,
                                 hsize_t *chunk)
{
    hsize_t budget = FPEG_H5U_CHUNK_BYTES / (elsize ? elsize : 1);
    hsize_t inner = 1;
    int k;
    if (budget == 0)
        budget = 1;
    for (k = 0; k < rank; k++)
        chunk[k] = 1;
    for (k = rank - 1; k >= 0; k--) {
        if (dims[k] <= budget / inner) {
            chunk[k] = dims[k];
            inner *= dims[k];
        } else {
            hsize_t c = budget / inner, nchunks;
            if (c == 0)
                c = 1;
            nchunks = (dims[k] + c - 1) / c;
            chunk[k] = (dims[k] + nchunks - 1) / nchunks;
            break;
        }
    }
}

hid_t fpeg_h5u_dataset(fpeg_h5u *u, hid_t loc, const char *name, hid_t filetype,
                       int rank, const hsize_t *dims, const char *units,
                       const char *long_name)
{
    hid_t space = -1, dcpl = -1, ds = -1;
    hsize_t chunk[H5S_MAX_RANK];
    const unsigned order = H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED;
    int k, empty = 0;
    size_t elsize;
    if (rank < 1 || rank > H5S_MAX_RANK) {
        fpeg_h5u_failf(u, FPEG_EINVAL,
                       "dataset '%s': rank %d out of range 1..%d", name, rank,
                       H5S_MAX_RANK);
        return -1;
    }
    for (k = 0; k < rank; k++)
        if (dims[k] == 0)
            empty = 1;
    elsize = H5Tget_size(filetype);
    if (elsize == 0) {
        fpeg_h5u_fail(u, "H5Tget_size", name);
        return -1;
    }
    space = H5Screate_simple(rank, dims, NULL);
    if (space < 0) {
        fpeg_h5u_fail(u, "H5Screate_simple", name);
        goto fail;
    }
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (dcpl < 0 || H5Pset_attr_creation_order(dcpl, order) < 0 ||
        H5Pset_obj_track_times(dcpl, 0) < 0) {
        fpeg_h5u_fail(u, "H5Pcreate/H5Pset_attr_creation_order", name);
        goto fail;
    }
    if (!empty) {
        fpeg_h5u_chunk_shape(rank, dims, elsize, chunk);
        if (H5Pset_chunk(dcpl, rank, chunk) < 0 || H5Pset_shuffle(dcpl) < 0 ||
            H5Pset_deflate(dcpl, FPEG_H5U_DEFLATE) < 0) {
            fpeg_h5u_fail(u, "H5Pset_chunk/H5Pset_shuffle/H5Pset_deflate",
                          name);
            goto fail;
        }
    }
    ds = H5Dcreate2(loc, name, filetype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds < 0) {
        fpeg_h5u_fail(u, "H5Dcreate2", name);
        goto fail;
    }
    H5Pclose(dcpl);
    H5Sclose(space);
    dcpl = space = -1;
    if ((units && fpeg_h5u_attr_str(u, ds, "units", units) < 0) ||
        (long_name && fpeg_h5u_attr_str(u, ds, "long_name", long_name) < 0))
        goto fail;
    return ds;
fail:
    if (ds >= 0)
        H5Dclose(ds);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (space >= 0)
        H5Sclose(space);
    return -1;
}

int fpeg_h5u_write(fpeg_h5u *u, hid_t ds, hid_t memtype, const void *buf,
                   const char *name)
{
    if (fpeg_fault_hdf5() ||
        H5Dwrite(ds, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
        return fpeg_h5u_fail(u, "H5Dwrite", name);
    return 0;
}

int fpeg_h5u_slabs_init(fpeg_h5u *u, fpeg_h5u_slabs *it, hid_t ds, size_t maxel,
                        const char *name)
{
    hsize_t chunk[H5S_MAX_RANK];
    hid_t space, dcpl = -1;
    int k, rc = FPEG_EIO;
    memset(it, 0, sizeof *it);
    space = H5Dget_space(ds);
    if (space < 0)
        return fpeg_h5u_fail(u, "H5Dget_space", name);
    it->rank = H5Sget_simple_extent_dims(space, it->dims, NULL);
    if (it->rank < 1) {
        fpeg_h5u_fail(u, "H5Sget_simple_extent_dims", name);
        goto done;
    }
    if (maxel == 0) {
        fpeg_h5u_failf(u, FPEG_EINVAL, "dataset '%s': slab buffer too small",
                       name);
        goto done;
    }
    it->total = 1;
    for (k = 0; k < it->rank; k++) {
        it->total *= it->dims[k];
        chunk[k] = 1;
    }
    dcpl = H5Dget_create_plist(ds);
    if (dcpl < 0) {
        fpeg_h5u_fail(u, "H5Dget_create_plist", name);
        goto done;
    }
    if (H5Pget_layout(dcpl) == H5D_CHUNKED &&
        H5Pget_chunk(dcpl, it->rank, chunk) < 0) {
        fpeg_h5u_fail(u, "H5Pget_chunk", name);
        goto done;
    }
    /* A slab: axes after s whole, a run of axis s (a multiple of its chunk
     * extent where that fits), one index of each axis before s.  In C order
     * such a slab is a contiguous run of flat indices. */
    int s = it->rank - 1;
    hsize_t inner = 1, per, step;
    while (s > 0 && it->dims[s] <= (hsize_t)maxel / inner) {
        inner *= it->dims[s];
        s--;
    }
    per = (hsize_t)maxel / inner;
    step = chunk[s] > 0 ? chunk[s] : 1;
    if (per >= step)
        per = per / step * step;
    if (per > it->dims[s])
        per = it->dims[s];
    it->s = s;
    it->inner = inner;
    it->per = per;
    for (k = 0; k < it->rank; k++) {
        it->start[k] = 0;
        it->count[k] = k > s ? it->dims[k] : 1;
    }
    rc = 0;
done:
    if (dcpl >= 0)
        H5Pclose(dcpl);
    H5Sclose(space);
    return rc;
}

int fpeg_h5u_slabs_next(fpeg_h5u_slabs *it, size_t *first, size_t *count)
{
    int s = it->s, k;
    if (it->done >= it->total)
        return 0;
    if (it->started) {
        it->start[s] += it->count[s];
        /* Odometer over the axes before s. */
        for (k = s; k > 0 && it->start[k] == it->dims[k]; k--) {
            it->start[k] = 0;
            it->start[k - 1]++;
        }
    }
    it->started = 1;
    it->count[s] = it->dims[s] - it->start[s] < it->per
                       ? it->dims[s] - it->start[s]
                       : it->per;
    *first = (size_t)it->done;
    *count = (size_t)(it->count[s] * it->inner);
    it->done += it->count[s] * it->inner;
    return 1;
}

int fpeg_h5u_write_slab(fpeg_h5u *u, hid_t ds, hid_t memtype,
                        const fpeg_h5u_slabs *it, const void *buf,
                        const char *name)
{
    hsize_t nel = it->count[it->s] * it->inner;
    hid_t space = -1, mem = -1;
    int rc = FPEG_EIO;
    space = H5Dget_space(ds);
    if (space < 0)
        return fpeg_h5u_fail(u, "H5Dget_space", name);
    mem = H5Screate_simple(1, &nel, NULL);
    if (mem < 0) {
        fpeg_h5u_fail(u, "H5Screate_simple", name);
        goto done;
    }
    if (H5Sselect_hyperslab(space, H5S_SELECT_SET, it->start, NULL, it->count,
                            NULL) < 0) {
        fpeg_h5u_fail(u, "H5Sselect_hyperslab", name);
        goto done;
    }
    if (fpeg_fault_hdf5() ||
        H5Dwrite(ds, memtype, mem, space, H5P_DEFAULT, buf) < 0) {
        fpeg_h5u_fail(u, "H5Dwrite", name);
        goto done;
    }
    rc = 0;
done:
    if (mem >= 0)
        H5Sclose(mem);
    H5Sclose(space);
    return rc;
}

int fpeg_h5u_write_slabs(fpeg_h5u *u, hid_t ds, hid_t memtype,
                         fpeg_h5u_fill_fn fill, void *user, void *buf,
                         size_t bufbytes, const char *name)
{
    fpeg_h5u_slabs it;
    size_t elsize = H5Tget_size(memtype), first, count;
    int rc;
    if (elsize == 0 || bufbytes < elsize)
        return fpeg_h5u_failf(u, FPEG_EINVAL,
                              "dataset '%s': slab buffer too small", name);
    if ((rc = fpeg_h5u_slabs_init(u, &it, ds, bufbytes / elsize, name)) < 0)
        return rc;
    while (fpeg_h5u_slabs_next(&it, &first, &count)) {
        fill(user, first, count, buf);
        if ((rc = fpeg_h5u_write_slab(u, ds, memtype, &it, buf, name)) < 0)
            return rc;
    }
    return 0;
}

int fpeg_h5u_set_scale(fpeg_h5u *u, hid_t ds, const char *name)
{
    if (H5DSset_scale(ds, name) < 0)
        return fpeg_h5u_fail(u, "H5DSset_scale", name);
    return 0;
}

int fpeg_h5u_attach(fpeg_h5u *u, hid_t ds, hid_t scale, unsigned idx,
                    const char *dsname, const char *scalename)
{
    char what[256];
    if (H5DSattach_scale(ds, scale, idx) < 0) {
        snprintf(what, sizeof what, "%s to %s dimension %u", scalename, dsname,
                 idx);
        return fpeg_h5u_fail(u, "H5DSattach_scale", what);
    }
    return 0;
}

hid_t fpeg_h5u_coord(fpeg_h5u *u, hid_t loc, const char *name, hid_t filetype,
                     hid_t memtype, size_t n, const void *values,
                     const char *units, const char *long_name)
{
    hsize_t dim = n;
    hid_t ds =
        fpeg_h5u_dataset(u, loc, name, filetype, 1, &dim, units, long_name);
    if (ds < 0)
        return -1;
    if ((n > 0 && fpeg_h5u_write(u, ds, memtype, values, name) < 0) ||
        fpeg_h5u_set_scale(u, ds, name) < 0) {
        H5Dclose(ds);
        return -1;
    }
    return ds;
}

/* CF flag attributes of `status`, from the one status list. */
#define FPEG_X(id, num, name) " " name
static const char fpeg_h5u_flag_meanings[] = FPEG_STATUS_LIST(FPEG_X);
#undef FPEG_X
#define FPEG_X(id, num, name) num,
static const signed char fpeg_h5u_flag_values[] = {FPEG_STATUS_LIST(FPEG_X)};
#undef FPEG_X

_Static_assert(FPEG_STATUS_COUNT <= 127, "status must fit int8");
_Static_assert(sizeof fpeg_h5u_flag_values == FPEG_STATUS_COUNT,
               "one flag value per status");

int fpeg_h5u_choice_flags(fpeg_h5u *u, hid_t ds, int param)
{
    int n;
    const char *const *names = fpeg_param_choices((fpeg_param_id)param, &n);
    signed char values[16];
    char meanings[256] = "";
    if (!names || n > (int)sizeof values)
        return FPEG_EINVAL;
    for (int i = 0; i < n; i++) {
        size_t used = strlen(meanings);
        values[i] = (signed char)i;
        snprintf(meanings + used, sizeof meanings - used, "%s%s", i ? " " : "",
                 names[i]);
    }
    if (fpeg_h5u_attr_array(u, ds, "flag_values", H5T_STD_I8LE,
                            H5T_NATIVE_SCHAR, (size_t)n, values) < 0)
        return FPEG_EIO;
    return fpeg_h5u_attr_str(u, ds, "flag_meanings", meanings);
}

int fpeg_h5u_status_flags(fpeg_h5u *u, hid_t ds)
{
    if (fpeg_h5u_attr_array(u, ds, "flag_values", H5T_STD_I8LE,
                            H5T_NATIVE_SCHAR, FPEG_STATUS_COUNT,
                            fpeg_h5u_flag_values) < 0)
        return FPEG_EIO;
    /* " ok invalid ...": the list's leading blank dropped */
    return fpeg_h5u_attr_str(u, ds, "flag_meanings",
                             fpeg_h5u_flag_meanings + 1);
}
