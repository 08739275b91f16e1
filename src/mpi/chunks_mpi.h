/* fpeg: the final write's chunks over MPI ranks (chunks_mpi.c), private to
 * the MPI sweep driver; fpeg_mpi_chunks_begin/end are in sweep_mpi.h. */
#ifndef FPEG_CHUNKS_MPI_H
#define FPEG_CHUNKS_MPI_H

/* Rank 0, after the run: the workers now wait in fpeg_mpi_chunks_serve, so
 * fpeg_mpi_chunks_begin hands them the write and fpeg_mpi_chunks_end
 * releases them. */
void fpeg_mpi_chunks_expect(void);
/* Ranks > 0: builds the final write's chunks rank 0 sends until it says
 * stop, on `threads` threads.  FPEG_OK or an fpeg_err (told to rank 0). */
int fpeg_mpi_chunks_serve(int threads);

#endif
