/* fpeg: the library's file-system services (SQLite's os_unix.c habit): every
 * write, fsync, rename and directory sync of the files fpeg writes goes
 * through here, so there is one place that gets them right.
 *
 * Safety: no file is ever opened through a symbolic link.  A temporary file
 * is a fresh name created with O_CREAT | O_EXCL | O_NOFOLLOW in the
 * target's directory ("<path>.tmp.<pid>.<n>", the first n not taken), so a
 * symlink or another file of that name is never followed, truncated or renamed;
 * an existing file is opened with O_NOFOLLOW and must be a regular file.  The
 * final name is replaced only by rename(2) at the end, after the data are on
 * disk.
 *
 * Every function returns FPEG_OK or an fpeg_err (FPEG_EIO for a failing
 * system call, FPEG_EBADFILE for a file that is not a regular file or is a
 * symbolic link, FPEG_ENOMEM) with a message naming the file and the call in
 * err (errlen bytes; err may be NULL).  Private to the library and its CLI. */
#ifndef FPEG_FILEIO_H
#define FPEG_FILEIO_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

/* A file being written under a temporary name, to become `path`. */
typedef struct {
    int fd;     /* open for reading and writing; -1 once closed */
    char *tmp;  /* "<path>.tmp.<pid>.<n>", created by us, path's directory */
    char *path; /* the final name */
    dev_t dev;  /* the temporary file's identity (fpeg_fileio_tmp_same) */
    ino_t ino;
} fpeg_fileio_tmp;

/* Creates a fresh temporary file for path (mode 0666 under the umask,
 * as fopen and H5Fcreate give). */
int fpeg_fileio_tmp_open(fpeg_fileio_tmp *t, const char *path, char *err,
                         size_t errlen);
/* 1 if fd (e.g. what HDF5 opened by t->tmp's name) is the file t created. */
int fpeg_fileio_tmp_same(const fpeg_fileio_tmp *t, int fd);
/* Syncs the data, closes, renames the temporary name over t->path and syncs
 * the directory.  On failure the temporary file is removed; t is released
 * either way. */
int fpeg_fileio_tmp_commit(fpeg_fileio_tmp *t, char *err, size_t errlen);
/* Closes and removes the temporary file and releases t.  Safe on a t that
 * failed to open or was committed. */
void fpeg_fileio_tmp_discard(fpeg_fileio_tmp *t);

/* Opens an existing path (flags: O_RDONLY or O_RDWR; O_CREAT allowed, never
 * O_TRUNC) without following a symbolic link, and refuses anything but a
 * regular file (FPEG_EBADFILE).  what names the file in messages
 * ("journal"). */
int fpeg_fileio_open_regular(const char *path, int flags, const char *what,
                             int *fd, char *err, size_t errlen);

/* All of buf at offset off, riding out short writes and EINTR: 0, or -1 with
 * errno set. */
int fpeg_fileio_pwrite_all(int fd, const void *buf, size_t n, uint64_t off);
/* Up to n bytes at off (short only at the end of the file); -1 on error. */
ssize_t fpeg_fileio_pread_all(int fd, void *buf, size_t n, uint64_t off);

/* fsync of fd; what names the file. */
int fpeg_fileio_sync(int fd, const char *path, char *err, size_t errlen);
/* fsync of the directory holding path (a file system that cannot sync a
 * directory is not a failure). */
int fpeg_fileio_sync_dir(const char *path, char *err, size_t errlen);
/* Removes path (never what a link points at) and syncs its directory; a
 * missing file is not an error.  what names the file ("journal"). */
int fpeg_fileio_remove(const char *path, const char *what, char *err,
                       size_t errlen);

#endif
