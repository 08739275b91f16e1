/* fpeg: the sweep writer's compressed chunks built elsewhere, private to the
 * library (h5out.c uses it; src/mpi/sweep_mpi.c provides one).
 *
 * What costs in writing a sweep file is the deflate of the output
 * variables' chunks (bench/RESULTS.md).  With a chunker installed,
 * fpeg_h5_write_sweep_from hands each slab's results to it and writes the
 * chunks of every output (a double) it gets back with H5Dwrite_chunk,
 * while the next slabs are being built: the chunker (the MPI ranks) shuffles
 * and deflates exactly as the datasets' filter pipeline would
 * (H5Pset_shuffle, then H5Pset_deflate at FPEG_H5U_DEFLATE), so every dataset
 * reads back the same, bit for bit.  `status` and the coordinates are
 * written through HDF5 as always.  Every HDF5 call stays on the writer's
 * thread. */
#ifndef FPEG_H5CHUNK_H
#define FPEG_H5CHUNK_H

#include <stddef.h>
#include <stdint.h>

#include "fpeg/engine.h"

/* One chunk of a slab: its cases at .. at + len - 1 of the slab's results,
 * padded with zeros to pad elements (an edge chunk's rows past the end). */
typedef struct {
    uint64_t at, len, pad;
} fpeg_h5_chunk;

typedef struct fpeg_h5_chunker fpeg_h5_chunker;
struct fpeg_h5_chunker {
    /* Slabs in flight at most (slots 0 .. depth - 1). */
    int depth;
    /* Starts building slot's chunks: for each output outs[v] (v < nvars,
     * fpeg_output_id), each chunk ch[k] (k < nch) of res[0 .. count - 1].
     * res and ch stay untouched until wait returns for the slot.  0, or an
     * fpeg_err with the message in err. */
    int (*submit)(fpeg_h5_chunker *c, int slot, const fpeg_result *res,
                  size_t count, const int *outs, int nvars,
                  const fpeg_h5_chunk *ch, size_t nch, char *err,
                  size_t errlen);
    /* Waits for slot's chunks: chunk k of output v is size[v * nch + k]
     * bytes at data + off[v * nch + k], valid until slot is submitted
     * again. */
    int (*wait)(fpeg_h5_chunker *c, int slot, const unsigned char **data,
                const uint64_t **off, const uint64_t **size, char *err,
                size_t errlen);
};

/* Installs c for the writes that follow (NULL: none, the default). */
void fpeg_h5_set_chunker(fpeg_h5_chunker *c);

#endif
