/* fpeg: experimental designs (src/design.c), private to the library: the
 * samplers behind a sweep's `design:` section and the optimizer's global
 * stage.  A seed gives the same points on every machine and compiler.
 *
 * GSL: only gsl_qrng_sobol is used.  Its arguments are checked here before
 * the call, and GSL's error handler is switched off for the duration of the
 * calls and restored afterwards, so a GSL error (an allocation failure)
 * comes back as FPEG_ENOMEM and can never abort the caller's process.  The
 * samplers run on the calling thread only. */
#ifndef FPEG_DESIGN_H
#define FPEG_DESIGN_H

#include <stddef.h>
#include <stdint.h>

#define FPEG_DESIGN_SOBOL_MAX_DIM 40 /* gsl_qrng_sobol's table */

/* A deterministic generator: xoshiro256** seeded through splitmix64. */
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

/* Design kinds known to fpeg_design_fill ("lhs", "sobol", "random"). */
int fpeg_design_kind_known(const char *kind);

/* Fills out (n rows x d columns, row-major) with n points of a design of the
 * given kind over [lo[j], hi[j]].  Returns FPEG_OK, FPEG_EINVAL for an
 * unknown kind, n == 0 or d out of range (sobol: 1..40), or FPEG_ENOMEM. */
int fpeg_design_fill(const char *kind, size_t n, int d, const double *lo,
                     const double *hi, uint64_t seed, double *out);

/* n points of the Sobol sequence in [0, 1)^d under a Cranley-Patterson
 * rotation drawn from seed (one uniform shift per dimension, u = frac(s +
 * shift)): the optimizer's global sample.  Codes as fpeg_design_fill. */
int fpeg_design_sobol_shifted(size_t n, int d, uint64_t seed, double *u);

#endif
