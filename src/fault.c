/* Fault injection for the tests (see fault.h).  Without
 * FPEG_FAULT_INJECTION this file compiles to nothing. */
#ifdef FPEG_FAULT_INJECTION
#define _POSIX_C_SOURCE 200809L

#include "fault.h"

/* The originals, here only (fault.h is force-included before this file). */
#undef malloc
#undef calloc
#undef realloc
#undef write
#undef pwrite
#undef fsync
#undef rename

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const fpeg_fault_names[FPEG_FAULT_KINDS] = {
    "malloc", "write", "fsync", "rename", "hdf5"};

static atomic_long fpeg_fault_calls[FPEG_FAULT_KINDS];
static long fpeg_fault_at[FPEG_FAULT_KINDS]; /* 0: never */
static long fpeg_fault_term_at;              /* "term:N"; 0: never */
static atomic_int fpeg_fault_state;          /* 0 unread, 1 reading, 2 read */

static void fpeg_fault_report(void)
{
    fprintf(stderr, "fpeg-fault:");
    for (int k = 0; k < FPEG_FAULT_KINDS; k++)
        fprintf(stderr, " %s %ld", fpeg_fault_names[k],
                atomic_load(&fpeg_fault_calls[k]));
    fprintf(stderr, "\n");
}

/* Reads FPEG_FAULT once (the first caller; others wait for it). */
static void fpeg_fault_init(void)
{
    int expect = 0;
    const char *env;
    if (atomic_load(&fpeg_fault_state) == 2)
        return;
    if (!atomic_compare_exchange_strong(&fpeg_fault_state, &expect, 1)) {
        while (atomic_load(&fpeg_fault_state) != 2)
            ;
        return;
    }
    env = getenv("FPEG_FAULT");
    while (env && *env) {
        size_t len = strcspn(env, ":");
        for (int k = 0; k < FPEG_FAULT_KINDS; k++)
            if (strlen(fpeg_fault_names[k]) == len &&
                strncmp(env, fpeg_fault_names[k], len) == 0 &&
                env[len] == ':')
                fpeg_fault_at[k] = strtol(env + len + 1, NULL, 10);
        if (len == 4 && strncmp(env, "term", 4) == 0 && env[len] == ':')
            fpeg_fault_term_at = strtol(env + len + 1, NULL, 10);
        env = strchr(env, ',');
        if (env)
            env++;
    }
    if (getenv("FPEG_FAULT_REPORT"))
        atexit(fpeg_fault_report);
    atomic_store(&fpeg_fault_state, 2);
}

int fpeg_fault_hit(fpeg_fault_kind k)
{
    long n;
    fpeg_fault_init();
    n = atomic_fetch_add(&fpeg_fault_calls[k], 1) + 1;
    if (k == FPEG_FAULT_HDF5 && n == fpeg_fault_term_at)
        raise(SIGTERM); /* as if a signal came during the final write */
    return fpeg_fault_at[k] > 0 && n >= fpeg_fault_at[k];
}

void *fpeg_fault_malloc(size_t n)
{
    if (fpeg_fault_hit(FPEG_FAULT_MALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return malloc(n);
}

void *fpeg_fault_calloc(size_t n, size_t size)
{
    if (fpeg_fault_hit(FPEG_FAULT_MALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return calloc(n, size);
}

void *fpeg_fault_realloc(void *p, size_t n)
{
    if (fpeg_fault_hit(FPEG_FAULT_MALLOC)) {
        errno = ENOMEM;
        return NULL;
    }
    return realloc(p, n);
}

long fpeg_fault_write(int fd, const void *buf, size_t n)
{
    if (fpeg_fault_hit(FPEG_FAULT_WRITE)) {
        errno = ENOSPC;
        return -1;
    }
    return (long)write(fd, buf, n);
}

long fpeg_fault_pwrite(int fd, const void *buf, size_t n, long off)
{
    if (fpeg_fault_hit(FPEG_FAULT_WRITE)) {
        errno = ENOSPC;
        return -1;
    }
    return (long)pwrite(fd, buf, n, (off_t)off);
}

int fpeg_fault_fsync(int fd)
{
    if (fpeg_fault_hit(FPEG_FAULT_FSYNC)) {
        errno = EIO;
        return -1;
    }
    return fsync(fd);
}

int fpeg_fault_rename(const char *from, const char *to)
{
    if (fpeg_fault_hit(FPEG_FAULT_RENAME)) {
        errno = EIO;
        return -1;
    }
    return rename(from, to);
}

#else
typedef int fpeg_fault_unused; /* ISO C: a translation unit is not empty */
#endif
