/* Private: the one way library code reports an error into a caller's
 * buffer.  Writes the message (truncated to errlen; err may be NULL) and
 * returns rc, so a failure reads
 * `return fpeg_failf(err, n, FPEG_EINVAL, "...", x);`.  The _at forms put
 * "FILE:LINE:COLUMN: " (1-based) in front, for messages about a spec or a
 * cases file; line 0 (position unknown) gives "FILE: " alone. */
#ifndef FPEG_FAIL_H
#define FPEG_FAIL_H

#include <stdarg.h>
#include <stddef.h>

#if defined(__GNUC__)
#define FPEG_FAIL_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define FPEG_FAIL_PRINTF(f, a)
/* A double as the shortest "%.Ng" text (N <= 17) that reads back as the
 * same value, for messages: 1.0000001 stays 1.0000001, not "%g"'s 1.  The
 * text lives until the end of the full expression that called it:
 *   fpeg_failf(err, n, -1, "must be in [0, 1] (got %s)", fpeg_num(v).s); */
typedef struct {
    char s[32];
} fpeg_num_text;
fpeg_num_text fpeg_num(double v);

#endif

int fpeg_failf(char *err, size_t errlen, int rc, const char *fmt, ...)
    FPEG_FAIL_PRINTF(4, 5);
int fpeg_vfailf(char *err, size_t errlen, int rc, const char *fmt, va_list ap)
    FPEG_FAIL_PRINTF(4, 0);
int fpeg_failf_at(char *err, size_t errlen, int rc, const char *file,
                  size_t line, size_t col, const char *fmt, ...)
    FPEG_FAIL_PRINTF(7, 8);
int fpeg_vfailf_at(char *err, size_t errlen, int rc, const char *file,
                   size_t line, size_t col, const char *fmt, va_list ap)
    FPEG_FAIL_PRINTF(7, 0);

/* A double as the shortest "%.Ng" text (N <= 17) that reads back as the
 * same value, for messages: 1.0000001 stays 1.0000001, not "%g"'s 1.  The
 * text lives until the end of the full expression that called it:
 *   fpeg_failf(err, n, -1, "must be in [0, 1] (got %s)", fpeg_num(v).s); */
typedef struct {
    char s[32];
} fpeg_num_text;
fpeg_num_text fpeg_num(double v);

#endif
