/* fpeg: the one monotonic clock that the library, the MPI drivers and the
 * command line time with (include after defining _POSIX_C_SOURCE). */
#ifndef FPEG_CLOCK_H
#define FPEG_CLOCK_H

#include <time.h>

/* Seconds on CLOCK_MONOTONIC: only differences mean anything. */
static inline double fpeg_clock(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
