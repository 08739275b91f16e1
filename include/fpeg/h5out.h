/* fpeg: the HDF5 sweep writer.  One file per sweep that netCDF-4 readers
 * (ncdump, xarray with the netcdf4 or h5netcdf engine) open as a labelled
 * grid: every output a float64 variable over the sweep axes, each axis a
 * coordinate variable (an HDF5 dimension scale), units and long_name on every
 * variable, `status` an int8 CF flag variable, provenance in root attributes.
 *
 * Threads: HDF5 (Debian's serial build) and its high-level dimension-scale
 * library are not thread-safe.  Call fpeg_h5_write_sweep from one thread at a
 * time, never while another thread uses HDF5.  While it runs it turns off
 * HDF5's automatic error printing (process-wide) and restores it on return. */
#ifndef FPEG_H5OUT_H
#define FPEG_H5OUT_H

#include <stddef.h>

#include "fpeg/engine.h"
#include "fpeg/error.h"
#include "fpeg/params.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One axis (GRID) or one varied parameter (CASES).  values are SI, n of them
 * (CASES: n must equal ncases).  long_name NULL: the name is used. */
typedef struct {
    const char *name;
    fpeg_dim dim;
    const char *long_name;
    size_t n;
    const double *values;
} fpeg_h5_coord;

typedef enum { FPEG_H5_GRID, FPEG_H5_CASES } fpeg_h5_kind;

typedef struct {
    fpeg_h5_kind kind;
    /* GRID: the axes in spec order; results in C order, last axis fastest. */
    int ndims;
    const fpeg_h5_coord *dims;
    /* CASES: one `case` dimension of ncases; each varied parameter a variable
     * over it. */
    size_t ncases;
    int nvars;
    const fpeg_h5_coord *vars;
    /* Decides which outputs exist (fpeg_output_defined). */
    fpeg_model model;
} fpeg_h5_layout;

/* Provenance.  Any string may be NULL: its attribute is left out (title
 * defaults to "fpeg sweep"); integ NULL leaves out the integrator_* attributes.
 * Times are ISO 8601 UTC. */
typedef struct {
    const char *title, *history, *spec_text, *spec_sha256, *spec_path;
    const fpeg_integrator *integ;
    int threads;
    const char *start_time, *end_time;
    /* MPI ranks of the run (attribute "mpi_ranks"); 0: not an MPI run, the
     * attribute is left out. */
    int ranks;
} fpeg_h5_meta;

/* Writes the sweep to path atomically: to a fresh temporary file beside it
 * ("<path>.tmp.<pid>.<n>", created exclusively, never through a symbolic
 * link), closed and synced, then rename(2) over path; on failure the tmp
 * file is removed and an existing file at path is untouched.  results has one
 * entry per case (GRID: the product of the axis lengths, C order).  An output
 * whose name equals an axis or varied parameter (a sweep over dp_comb or
 * q_comb) is not written again: the coordinate holds it.  Data go out in slabs
 * of at most 1 MiB, so no second copy of the results is made (all variables
 * are filled in one pass, a slab of cases at a time); the (compressed) file
 * is built in memory and written with write/fsync/rename, so a full disk or
 * an I/O error is a message, never a crash inside HDF5.  meta may be NULL.
 * Returns FPEG_OK, or an fpeg_err (FPEG_EIO for a failing HDF5 or system
 * call, FPEG_ENOMEM, FPEG_EINVAL for a bad layout) with a message naming the
 * file and the failing call in err (errlen bytes; err may be NULL). */
int fpeg_h5_write_sweep(const char *path, const fpeg_h5_layout *lay,
                        const fpeg_result *results, const fpeg_h5_meta *meta,
                        char *err, size_t errlen);

/* Supplies the results of cases [first, first + count) in case order into
 * out (count is at most 32768); 0, or nonzero with a message in err. */
typedef int (*fpeg_h5_read_fn)(void *user, size_t first, size_t count,
                               fpeg_result *out, char *err, size_t errlen);

/* fpeg_h5_write_sweep with the results read through read, slab by slab:
 * each case is asked for once, in increasing order, so the results never
 * need to be in memory at once (a sweep reads them back from its journal).
 * The file is the same as fpeg_h5_write_sweep's. */
int fpeg_h5_write_sweep_from(const char *path, const fpeg_h5_layout *lay,
                             fpeg_h5_read_fn read, void *user,
                             const fpeg_h5_meta *meta, char *err,
                             size_t errlen);

/* Reads the root string attribute `name` of an fpeg file into buf (len
 * bytes, NUL-terminated, cut to fit).  Returns FPEG_OK, or an fpeg_err
 * (FPEG_EIO when path is not an HDF5 file or has no such attribute) with a
 * message in err. */
int fpeg_h5_read_root_attr(const char *path, const char *name, char *buf,
                           size_t len, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
