/* fpeg: the library's one result-code space.  Every public function that can
 * fail returns an fpeg_err (0 success, < 0 an error) and writes a message
 * naming the thing the user wrote into the caller's buffer (err, errlen); the
 * code says what kind of failure it was, so a caller can decide (the CLI maps
 * FPEG_EINVAL to exit 2, the rest to exit 1).  Codes and their strings come
 * from one list so they cannot drift (SUNDIALS' habit).  A failed *case* is
 * not an error: it is a status in its result (fpeg_status, engine.h). */
#ifndef FPEG_ERROR_H
#define FPEG_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

/* Columns: id, number, short description. */
#define FPEG_ERROR_LIST(X)                                                     \
    X(OK, 0, "success")                                                        \
    X(EINVAL, -1, "invalid input")                                             \
    X(ENOMEM, -2, "out of memory")                                             \
    X(EIO, -3, "a system or HDF5 call failed")                                 \
    X(EBUSY, -4, "held by another process")                                    \
    X(EBADFILE, -5, "a file that is damaged or was written for another run")   \
    X(ESTATE, -6, "called in the wrong state")                                 \
    X(EINTR, -7, "interrupted")                                                \
    X(ENOTFOUND, -8, "nothing feasible or nothing to do")

typedef enum {
#define FPEG_X(id, num, text) FPEG_##id = num,
    FPEG_ERROR_LIST(FPEG_X)
#undef FPEG_X
} fpeg_err;

/* "FPEG_EINVAL" etc.; "FPEG_E?" for a number not in the list. */
const char *fpeg_err_name(int code);
/* The short description of a code ("invalid input"). */
const char *fpeg_strerror(int code);

#ifdef __cplusplus
}
#endif
#endif
