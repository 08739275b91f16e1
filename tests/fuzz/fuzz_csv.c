/* Fuzz target: the cases CSV reader (fpeg_spec_csv_parse). */
#include "fuzz.h"

#include <stdlib.h>
#include <string.h>

#include "fpeg/spec.h"
#include "spec_impl.h"

int fpeg_fuzz_one(const unsigned char *data, size_t len)
{
    unsigned char taken[FPEG_PARAM_COUNT] = {0};
    int param[FPEG_PARAM_COUNT], ncols;
    size_t nrows;
    double *values;
    char err[512];
    fpeg_spec warn; /* collects the implausible-number warnings */
    int rc;
    memset(&warn, 0, sizeof warn);
    taken[FPEG_PARAM_MASS] = 1; /* as if `parameters:` fixed it */
    rc = fpeg_spec_csv_parse((const char *)data, len, "<fuzz>", taken,
                             FPEG_SPEC_MAX_ROWS, &ncols, param, &nrows, &values,
                             err, sizeof err, &warn);
    if (warn.warnings && strstr(warn.warnings, ": warning: ") == NULL)
        __builtin_trap(); /* every warning is FILE:LINE:COL: warning: */
    free(warn.warnings);
    if (rc != 0) {
        if (err[0] == '\0')
            __builtin_trap();
        return 0;
    }
    if (nrows == 0 || ncols <= 0)
        __builtin_trap(); /* success means at least one row */
    free(values);
    return 0;
}
