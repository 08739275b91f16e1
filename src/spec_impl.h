/* fpeg: private parts of the spec module (src/spec*.c). */
#ifndef FPEG_SPEC_IMPL_H
#define FPEG_SPEC_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include "fpeg/params.h"

/* A cases table read from CSV text.  `path` names the file in messages
 * ("path:LINE:COL: ..."); a column naming a parameter with taken[id] set is an
 * error (it is fixed or varied elsewhere in the spec).  On success returns 0
 * and a malloc'ed table in *values (nrows x ncols, SI) that the caller frees;
 * -1 with a message in err otherwise. */
int fpeg_spec_csv_parse(const char *text, size_t len, const char *path,
                        const unsigned char taken[FPEG_PARAM_COUNT],
                        size_t max_rows, int *ncols,
                        int param[FPEG_PARAM_COUNT], size_t *nrows,
                        double **values, char *err, size_t errlen);

#endif
