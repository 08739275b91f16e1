/* fpeg: the MPI drivers' waiting (sweep_mpi.c, opt_mpi.c), private. */
#ifndef FPEG_MPI_WAIT_H
#define FPEG_MPI_WAIT_H

#include <mpi.h>

/* Waits, sleeping between looks (at most 1 ms late) instead of spinning in
 * MPI as a blocking call does, until n requests (req; n may be 0) are
 * complete and a message from src with tag is there (*st, or
 * MPI_STATUS_IGNORE); on a machine whose cores the ranks share with each
 * other or other jobs, the waiting rank then leaves the CPU to the working
 * one. */
void fpeg_mpi_poll(MPI_Request *req, int n, int src, int tag, MPI_Status *st);

#endif
