/* Private: fault injection for the tests (SQLite's habit), compiled in only
 * with FPEG_FAULT_INJECTION (the tests' tests/fpeg_fault binary, or the
 * CMake option of that name; never in a release build).
 *
 * The environment variable FPEG_FAULT="KIND:N" makes the Nth call of that
 * kind, and every later one, fail as a full or broken disk would:
 *   malloc   malloc/calloc/realloc in fpeg's own code give NULL (ENOMEM)
 *   write    write/pwrite give -1 with ENOSPC
 *   fsync    fsync gives -1 with EIO
 *   rename   rename gives -1 with EIO
 *   hdf5     fpeg's HDF5 file creation and dataset writes (fpeg_fault_hdf5()
 *            at those calls) fail
 * and "term:N" raises SIGTERM at the Nth HDF5 call (a signal during the
 * final write) without failing it.
 * Several may be given, separated by commas ("write:3,fsync:1").  With
 * FPEG_FAULT_REPORT set, the number of calls of each kind is printed to
 * stderr at exit ("fpeg-fault: malloc 123 write 45 ..."), so a test can loop
 * N over every call.
 *
 * Built with FPEG_FAULT_INJECTION, this header is force-included first into
 * every fpeg source (-include), so the calls are redirected without touching
 * them.  It declares the wrappers with the types glibc's headers give the
 * originals on LP64 Linux and includes no system header, so each file's own
 * feature-test macros still take effect. */
#ifndef FPEG_FAULT_H
#define FPEG_FAULT_H

#ifdef FPEG_FAULT_INJECTION

#include <stddef.h>

typedef enum {
    FPEG_FAULT_MALLOC,
    FPEG_FAULT_WRITE,
    FPEG_FAULT_FSYNC,
    FPEG_FAULT_RENAME,
    FPEG_FAULT_HDF5,
    FPEG_FAULT_KINDS
} fpeg_fault_kind;

/* Counts a call of kind k: 1 when it is to fail. */
int fpeg_fault_hit(fpeg_fault_kind k);

void *fpeg_fault_malloc(size_t n);
void *fpeg_fault_calloc(size_t n, size_t size);
void *fpeg_fault_realloc(void *p, size_t n);
long fpeg_fault_write(int fd, const void *buf, size_t n);
long fpeg_fault_pwrite(int fd, const void *buf, size_t n, long off);
int fpeg_fault_fsync(int fd);
int fpeg_fault_rename(const char *from, const char *to);

#define malloc(n)                 fpeg_fault_malloc(n)
#define calloc(n, size)           fpeg_fault_calloc(n, size)
#define realloc(p, n)             fpeg_fault_realloc(p, n)
#define write(fd, buf, n)         fpeg_fault_write(fd, buf, n)
#define pwrite(fd, buf, n, off)   fpeg_fault_pwrite(fd, buf, n, off)
#define fsync(fd)                 fpeg_fault_fsync(fd)
#define rename(from, to)          fpeg_fault_rename(from, to)

/* At fpeg's own HDF5 calls: nonzero when the call is to fail. */
#define fpeg_fault_hdf5() fpeg_fault_hit(FPEG_FAULT_HDF5)
/* At a reservation of disk space (counted as a write). */
#define fpeg_fault_space() fpeg_fault_hit(FPEG_FAULT_WRITE)

#else

#define fpeg_fault_hdf5()  0
#define fpeg_fault_space() 0

#endif
#endif
