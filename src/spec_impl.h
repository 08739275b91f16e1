/* fpeg: private parts of the spec module (src/spec.c): the experimental
 * designs (src/design.c) and the cases-file reader (src/spec_csv.c). */
#ifndef FPEG_SPEC_IMPL_H
#define FPEG_SPEC_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include "fpeg/params.h"

/* A deterministic generator: xoshiro256** seeded through splitmix64, so a
 * seed gives the same stream on every machine and compiler. */
typedef struct {
    uint64_t s[4];
} fpeg_design_rng;

void fpeg_design_rng_seed(fpeg_design_rng *r, uint64_t seed);
uint64_t fpeg_design_rng_next(fpeg_design_rng *r);
/* Uniform on [0, 1), 53 random bits. */
double fpeg_design_rng_uniform(fpeg_design_rng *r);
/* Uniform integer in [0, n), n >= 1, without modulo bias. */
uint64_t fpeg_design_rng_below(fpeg_design_rng *r, uint64_t n);
/* splitmix64 step: advances *x and returns the next output. */
uint64_t fpeg_design_splitmix64(uint64_t *x);

/* Design kinds known to fpeg_design_fill. */
int fpeg_design_kind_known(const char *kind);

/* Fills out (n rows x d columns, row-major) with n points of a design of the
 * given kind ("lhs", "sobol", "random") over [lo[j], hi[j]].  Returns 0, or -1
 * for an unknown kind, d out of range (sobol: 1..40) or no memory. */
int fpeg_design_fill(const char *kind, size_t n, int d, const double *lo,
                     const double *hi, uint64_t seed, double *out);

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
