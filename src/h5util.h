/* fpeg: small HDF5 helpers for netCDF-4-compatible files (used by h5out.c and
 * the optimizer's writer).  What netCDF-4 and xarray need from a plain HDF5
 * file: link and attribute creation order tracked, strings as fixed-length
 * null-terminated C strings on a scalar dataspace, coordinates as dimension
 * scales (H5DSset_scale / H5DSattach_scale, the documented API only).
 *
 * Errors: every helper takes a fpeg_h5u context and, on failure, records the
 * first message ("<file>: <call> '<object>' failed: <HDF5's innermost
 * description>") and returns its fpeg_err (FPEG_EIO for a failing HDF5 or
 * system call; or a negative hid_t); u->code keeps the first one, which the
 * public writers return.  fpeg_h5u_begin turns
 * HDF5's automatic error printing off and fpeg_h5u_end restores it; the error
 * stack is read into the message instead.
 *
 * Threads: HDF5 (serial build) and the H5DS high-level library are not
 * thread-safe; use these from one thread only. */
#ifndef FPEG_H5UTIL_H
#define FPEG_H5UTIL_H

#include <stddef.h>

#include <hdf5.h>

#include "fileio.h"
#include "fpeg/engine.h"
#include "fpeg/error.h"
#include "fpeg/h5out.h"

/* Chunk size target and slab buffer size (bytes). */
#define FPEG_H5U_CHUNK_BYTES ((size_t)64 * 1024)
#define FPEG_H5U_SLAB_BYTES  ((size_t)1024 * 1024)
/* Compression: shuffle + deflate at this level. */
#define FPEG_H5U_DEFLATE 4

typedef struct {
    const char *file; /* named in messages: the path the user gave */
    char *err;
    size_t errlen;
    int failed; /* set by the first failure; later ones keep its text */
    int code;   /* the first failure's fpeg_err, FPEG_OK before */
    H5E_auto2_t saved_fn;
    void *saved_data;
    int on_disk; /* the file being built is HDF5's own (sec2), not in memory */
} fpeg_h5u;

void fpeg_h5u_begin(fpeg_h5u *u, const char *file, char *err, size_t errlen);
void fpeg_h5u_end(fpeg_h5u *u);
/* Records "<file>: <call> '<object>' failed: <HDF5 detail>" (object may be
 * NULL) and returns FPEG_EIO. */
int fpeg_h5u_fail(fpeg_h5u *u, const char *call, const char *object);
/* Records "<file>: <formatted text>" and returns code. */
int fpeg_h5u_failf(fpeg_h5u *u, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* CF flag attributes of a sub-model choice coordinate (param's value names,
 * fpeg_param_choices): flag_values 0..n-1 as int8, flag_meanings. */
int fpeg_h5u_choice_flags(fpeg_h5u *u, hid_t ds, int param);
/* CF flag_values and flag_meanings of a `status` variable (int8), from the
 * one status list (FPEG_STATUS_LIST). */
int fpeg_h5u_status_flags(fpeg_h5u *u, hid_t ds);

/* Atomic files, through the file-I/O module (fileio.h).  fpeg_h5u_create
 * creates a fresh temporary file for path (never through a symbolic link)
 * and the HDF5 file, with creation-order tracking on links and attributes;
 * bound is an upper bound of the file's size [bytes].  A file up to
 * FPEG_H5U_CORE_MAX is built in memory (HDF5's core driver: HDF5 itself
 * never writes to disk); a larger one (a sweep larger than memory) on the
 * temporary file itself, after the disk space for bound is reserved, so a
 * full disk is found before HDF5 writes (see h5util.c).  Negative on
 * failure, t released.  fpeg_h5u_commit writes out or closes the file,
 * syncs it, renames it over path; on failure it removes the temporary file
 * and path is untouched.  fpeg_h5u_discard closes file (if valid) and
 * removes the temporary file, for error paths. */
#define FPEG_H5U_CORE_MAX ((size_t)64 << 20)
hid_t fpeg_h5u_create(fpeg_h5u *u, fpeg_fileio_tmp *t, const char *path,
                      size_t bound);
int fpeg_h5u_commit(fpeg_h5u *u, hid_t file, fpeg_fileio_tmp *t);
void fpeg_h5u_discard(fpeg_h5u *u, hid_t file, fpeg_fileio_tmp *t);

/* Attributes on a file, group or dataset.  Strings: fixed length
 * (strlen + 1, at least 2 so no reader takes them for a single char),
 * H5T_C_S1, null-terminated, scalar dataspace: netCDF reads them as text.
 * Integers are written as 32-bit (netCDF int). */
int fpeg_h5u_attr_str(fpeg_h5u *u, hid_t obj, const char *name,
                      const char *value);
int fpeg_h5u_attr_double(fpeg_h5u *u, hid_t obj, const char *name, double v);
int fpeg_h5u_attr_int(fpeg_h5u *u, hid_t obj, const char *name, int v);
/* The root attributes every fpeg file carries: Conventions, title, source,
 * history, kind, model, spec, spec_sha256, spec_path, the integrator
 * settings, threads, start/end time, fpeg_version.  m may be NULL. */
int fpeg_h5u_provenance(fpeg_h5u *u, hid_t f, const fpeg_h5_meta *m,
                        const char *kind, fpeg_model model,
                        const char *default_title);
/* Every integrator setting as an attribute "integrator_<field>". */
int fpeg_h5u_attr_integrator(fpeg_h5u *u, hid_t obj, const fpeg_integrator *in);
/* A 1-D numeric attribute of n values: filetype on disk, memtype in v. */
int fpeg_h5u_attr_array(fpeg_h5u *u, hid_t obj, const char *name,
                        hid_t filetype, hid_t memtype, size_t n, const void *v);

/* Creates an N-D dataset (rank >= 1) of filetype with attribute creation
 * order tracked, no timestamps, chunked (whole last axes, about
 * FPEG_H5U_CHUNK_BYTES a chunk) with shuffle + deflate, and `units` and
 * `long_name` attributes (either may be NULL to leave it out).  A dataset
 * with a zero-length axis is contiguous.  Returns the dataset or -1. */
hid_t fpeg_h5u_dataset(fpeg_h5u *u, hid_t loc, const char *name, hid_t filetype,
                       int rank, const hsize_t *dims, const char *units,
                       const char *long_name);
/* Writes the whole dataset from buf (memtype). */
int fpeg_h5u_write(fpeg_h5u *u, hid_t ds, hid_t memtype, const void *buf,
                   const char *name);

/* Fills buf with elements [first, first + count) of the dataset in C order
 * (flat index), as memtype. */
typedef void (*fpeg_h5u_fill_fn)(void *user, size_t first, size_t count,
                                 void *buf);
/* Writes the whole dataset in hyperslabs that fit buf (bufbytes), aligned to
 * its chunks where the shape allows, asking fill for each slab's elements. */
int fpeg_h5u_write_slabs(fpeg_h5u *u, hid_t ds, hid_t memtype,
                         fpeg_h5u_fill_fn fill, void *user, void *buf,
                         size_t bufbytes, const char *name);

/* The slabs fpeg_h5u_write_slabs writes, for a writer that fills several
 * datasets of one shape slab by slab: each a hyperslab of at most maxel
 * elements that is a contiguous run [first, first + count) of flat (C order)
 * indices, aligned to the dataset's chunks where the shape allows; together
 * they cover the dataset once, in increasing order. */
typedef struct {
    int rank, s, started;
    hsize_t dims[H5S_MAX_RANK], start[H5S_MAX_RANK], count[H5S_MAX_RANK];
    hsize_t inner, per, total, done;
} fpeg_h5u_slabs;
int fpeg_h5u_slabs_init(fpeg_h5u *u, fpeg_h5u_slabs *it, hid_t ds, size_t maxel,
                        const char *name);
/* 1 with the next slab's flat range, 0 when all are given. */
int fpeg_h5u_slabs_next(fpeg_h5u_slabs *it, size_t *first, size_t *count);
/* Writes the current slab of it (count elements of memtype in buf) to ds,
 * a dataset of the shape it was made for. */
int fpeg_h5u_write_slab(fpeg_h5u *u, hid_t ds, hid_t memtype,
                        const fpeg_h5u_slabs *it, const void *buf,
                        const char *name);

/* A 1-D coordinate variable of n values (filetype on disk, memtype in
 * values), with units and long_name, made a dimension scale named name.
 * Returns the dataset (the caller closes it after attaching) or -1. */
hid_t fpeg_h5u_coord(fpeg_h5u *u, hid_t loc, const char *name, hid_t filetype,
                     hid_t memtype, size_t n, const void *values,
                     const char *units, const char *long_name);
/* Makes ds a dimension scale of that name. */
int fpeg_h5u_set_scale(fpeg_h5u *u, hid_t ds, const char *name);
/* Attaches scale to dimension idx of ds (names are for messages). */
int fpeg_h5u_attach(fpeg_h5u *u, hid_t ds, hid_t scale, unsigned idx,
                    const char *dsname, const char *scalename);

#endif
