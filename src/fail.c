/* Error messages into the caller's buffer (see fail.h). */
#include "fail.h"

#include <stdio.h>
#include <stdlib.h>

int fpeg_vfailf(char *err, size_t errlen, int rc, const char *fmt, va_list ap)
{
    if (err && errlen > 0)
        vsnprintf(err, errlen, fmt, ap);
    return rc;
}

int fpeg_failf(char *err, size_t errlen, int rc, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    rc = fpeg_vfailf(err, errlen, rc, fmt, ap);
    va_end(ap);
    return rc;
}

int fpeg_vfailf_at(char *err, size_t errlen, int rc, const char *file,
                   size_t line, size_t col, const char *fmt, va_list ap)
{
    int used;
    if (!err || errlen == 0)
        return rc;
    if (line)
        used = snprintf(err, errlen, "%s:%zu:%zu: ", file, line, col);
    else
        used = snprintf(err, errlen, "%s: ", file);
    if (used < 0 || (size_t)used >= errlen)
        return rc;
    vsnprintf(err + used, errlen - (size_t)used, fmt, ap);
    return rc;
}

int fpeg_failf_at(char *err, size_t errlen, int rc, const char *file,
                  size_t line, size_t col, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    rc = fpeg_vfailf_at(err, errlen, rc, file, line, col, fmt, ap);
    va_end(ap);
    return rc;
}

fpeg_num_text fpeg_num(double v)
{
    fpeg_num_text t;
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(t.s, sizeof t.s, "%.*g", prec, v);
        if (strtod(t.s, NULL) == v)
            break; /* NaN never compares equal: it ends at 17 as "nan" */
    }
    return t;
}
