/* fpeg fuzz harnesses: one target per program (fuzz_spec.c, fuzz_csv.c),
 * driven by fuzz_main.c.  The target must not leak, crash or read outside
 * data[0, len) for any input; its return value is ignored. */
#ifndef FPEG_FUZZ_H
#define FPEG_FUZZ_H

#include <stddef.h>

int fpeg_fuzz_one(const unsigned char *data, size_t len);

#endif
