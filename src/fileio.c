/* fpeg: file-system services (see fileio.h). */
#define _DEFAULT_SOURCE

#include "fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fail.h"
#include "fpeg/error.h"

/* Room for ".tmp.<pid>.<try>" and the NUL; names tried before giving up. */
#define FPEG_FILEIO_TAG   48
#define FPEG_FILEIO_TRIES 1000u

int fpeg_fileio_pwrite_all(int fd, const void *buf, size_t n, uint64_t off)
{
    const unsigned char *p = buf;
    while (n > 0) {
        ssize_t w = pwrite(fd, p, n, (off_t)off);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        p += w;
        n -= (size_t)w;
        off += (uint64_t)w;
    }
    return 0;
}

ssize_t fpeg_fileio_pread_all(int fd, void *buf, size_t n, uint64_t off)
{
    unsigned char *p = buf;
    size_t got = 0;
    while (got < n) {
        ssize_t r = pread(fd, p + got, n - got, (off_t)(off + got));
        if (r < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        if (r == 0)
            break;
        got += (size_t)r;
    }
    return (ssize_t)got;
}

int fpeg_fileio_sync(int fd, const char *path, char *err, size_t errlen)
{
    while (fsync(fd) != 0) {
        if (errno == EINTR)
            continue;
        return fpeg_failf(err, errlen, FPEG_EIO, "cannot sync '%s': %s", path,
                          strerror(errno));
    }
    return FPEG_OK;
}

int fpeg_fileio_sync_dir(const char *path, char *err, size_t errlen)
{
    const char *slash = strrchr(path, '/');
    size_t n = !slash ? 1 : slash == path ? 1 : (size_t)(slash - path);
    char *dir = malloc(n + 1);
    int fd, rc = FPEG_OK;
    if (!dir)
        return fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
    if (!slash)
        memcpy(dir, ".", 2);
    else {
        memcpy(dir, path, n);
        dir[n] = '\0';
    }
    fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        rc = fpeg_failf(err, errlen, FPEG_EIO,
                        "cannot open the directory of '%s': %s", path,
                        strerror(errno));
    else {
        /* Some file systems cannot sync a directory; not a failure of
         * ours. */
        if (fsync(fd) != 0 && errno != EINVAL && errno != EBADF)
            rc = fpeg_failf(err, errlen, FPEG_EIO,
                            "cannot sync the directory of '%s': %s", path,
                            strerror(errno));
        close(fd);
    }
    free(dir);
    return rc;
}

int fpeg_fileio_tmp_open(fpeg_fileio_tmp *t, const char *path, char *err,
                         size_t errlen)
{
    size_t n = strlen(path), cap = n + FPEG_FILEIO_TAG;
    struct stat st;
    int e = 0;
    t->fd = -1;
    t->tmp = malloc(cap);
    t->path = malloc(n + 1);
    if (!t->tmp || !t->path) {
        fpeg_fileio_tmp_discard(t);
        return fpeg_failf(err, errlen, FPEG_ENOMEM, "out of memory");
    }
    memcpy(t->path, path, n + 1);
    /* O_EXCL never opens an existing name, a symbolic link included; a name
     * someone else holds is skipped.  Mode 0666 under the umask, as
     * fopen and H5Fcreate give. */
    for (unsigned k = 0; k < FPEG_FILEIO_TRIES && t->fd < 0; k++) {
        snprintf(t->tmp, cap, "%s.tmp.%ld.%u", path, (long)getpid(), k);
        t->fd = open(t->tmp, O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                     0666);
        e = errno;
        if (t->fd < 0 && e != EEXIST)
            break;
    }
    if (t->fd < 0) {
        fpeg_failf(err, errlen, FPEG_EIO, "cannot create '%s': %s", t->tmp,
                   strerror(e));
        free(t->tmp);
        t->tmp = NULL;
        fpeg_fileio_tmp_discard(t);
        return FPEG_EIO;
    }
    if (fstat(t->fd, &st) != 0) {
        e = errno;
        fpeg_failf(err, errlen, FPEG_EIO, "cannot stat '%s': %s", t->tmp,
                   strerror(e));
        fpeg_fileio_tmp_discard(t);
        return FPEG_EIO;
    }
    t->dev = st.st_dev;
    t->ino = st.st_ino;
    return FPEG_OK;
}

int fpeg_fileio_tmp_same(const fpeg_fileio_tmp *t, int fd)
{
    struct stat st;
    return fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_dev == t->dev &&
           st.st_ino == t->ino;
}

int fpeg_fileio_tmp_commit(fpeg_fileio_tmp *t, char *err, size_t errlen)
{
    int rc = fpeg_fileio_sync(t->fd, t->tmp, err, errlen);
    if (rc == FPEG_OK && close(t->fd) != 0)
        rc = fpeg_failf(err, errlen, FPEG_EIO, "cannot close '%s': %s", t->tmp,
                        strerror(errno));
    t->fd = -1;
    if (rc == FPEG_OK && rename(t->tmp, t->path) != 0)
        rc = fpeg_failf(err, errlen, FPEG_EIO, "cannot rename '%s' to '%s': %s",
                        t->tmp, t->path, strerror(errno));
    if (rc != FPEG_OK) {
        fpeg_fileio_tmp_discard(t);
        return rc;
    }
    free(t->tmp);
    t->tmp = NULL;
    rc = fpeg_fileio_sync_dir(t->path, err, errlen);
    fpeg_fileio_tmp_discard(t);
    return rc;
}

void fpeg_fileio_tmp_discard(fpeg_fileio_tmp *t)
{
    if (t->fd >= 0)
        close(t->fd);
    t->fd = -1;
    if (t->tmp)
        unlink(t->tmp);
    free(t->tmp);
    free(t->path);
    t->tmp = NULL;
    t->path = NULL;
}

int fpeg_fileio_open_regular(const char *path, int flags, const char *what,
                             int *fd, char *err, size_t errlen)
{
    struct stat st;
    int f;
    *fd = -1;
    flags &= ~O_TRUNC;
    /* O_NONBLOCK: a FIFO in the file's place must not block the open. */
    f = open(path, flags | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
    if (f < 0) {
        if (errno == ELOOP)
            return fpeg_failf(err, errlen, FPEG_EBADFILE,
                              "%s '%s' is a symbolic link; refusing to "
                              "write through it (remove it)",
                              what, path);
        return fpeg_failf(err, errlen, FPEG_EIO, "cannot open %s '%s': %s",
                          what, path, strerror(errno));
    }
    if (fstat(f, &st) != 0) {
        int e = errno;
        close(f);
        return fpeg_failf(err, errlen, FPEG_EIO, "cannot stat %s '%s': %s",
                          what, path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(f);
        return fpeg_failf(err, errlen, FPEG_EBADFILE,
                          "%s '%s' is not a regular file (remove it)", what,
                          path);
    }
    if (fcntl(f, F_SETFL, fcntl(f, F_GETFL) & ~O_NONBLOCK) != 0) {
        int e = errno;
        close(f);
        return fpeg_failf(err, errlen, FPEG_EIO, "cannot open %s '%s': %s",
                          what, path, strerror(e));
    }
    *fd = f;
    return FPEG_OK;
}

int fpeg_fileio_remove(const char *path, const char *what, char *err,
                       size_t errlen)
{
    if (unlink(path) != 0) {
        if (errno == ENOENT)
            return FPEG_OK;
        return fpeg_failf(err, errlen, FPEG_EIO, "cannot remove %s '%s': %s",
                          what, path, strerror(errno));
    }
    return fpeg_fileio_sync_dir(path, err, errlen);
}
