/* fpeg: space-filling designs (src/design.h) for `design:` sweeps and the
 * optimizer's global stage.
 *
 * Random numbers: xoshiro256** (Blackman & Vigna, "Scrambled linear
 * pseudorandom number generators", ACM TOMS 47 (2021) 36), its state filled
 * by splitmix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
 * generators", OOPSLA 2014), both as in the authors' reference code.  Only
 * integer arithmetic and exact scalings, so a seed gives the same design on
 * every machine.
 *
 * Latin hypercube: McKay, Beckman & Conover, Technometrics 21 (1979) 239:
 * each variable's range cut into n equal strata, one point per stratum,
 * uniformly placed inside it, strata permuted independently per variable
 * (Fisher-Yates, Knuth TAOCP 2, Algorithm 3.4.2P).
 *
 * Sobol: Sobol', USSR Comput. Math. Math. Phys. 7 (1967) 86, through GSL's
 * gsl_qrng_sobol (Bratley & Fox, ACM TOMS 14 (1988) 88, Algorithm 659), which
 * skips the origin: its first point is (1/2, ..., 1/2). */
#include "design.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_qrng.h>

#include "fpeg/error.h"

uint64_t fpeg_design_splitmix64(uint64_t *x)
{
    uint64_t z = (*x += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

void fpeg_design_rng_seed(fpeg_design_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++)
        r->s[i] = fpeg_design_splitmix64(&x);
}

static uint64_t fpeg_rotl64(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t fpeg_design_rng_next(fpeg_design_rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = fpeg_rotl64(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = fpeg_rotl64(s[3], 45);
    return result;
}

double fpeg_design_rng_uniform(fpeg_design_rng *r)
{
    return (double)(fpeg_design_rng_next(r) >> 11) * 0x1.0p-53;
}

uint64_t fpeg_design_rng_below(fpeg_design_rng *r, uint64_t n)
{
    /* Reject the lowest 2^64 mod n outputs so every residue is equally
     * likely. */
    uint64_t threshold = (0 - n) % n;
    for (;;) {
        uint64_t x = fpeg_design_rng_next(r);
        if (x >= threshold)
            return x % n;
    }
}

int fpeg_design_kind_known(const char *kind)
{
    return kind && (strcmp(kind, "lhs") == 0 || strcmp(kind, "sobol") == 0 ||
                    strcmp(kind, "random") == 0);
}

static void fpeg_design_random(size_t n, int d, const double *lo,
                               const double *hi, fpeg_design_rng *r,
                               double *out)
{
    for (size_t i = 0; i < n; i++)
        for (int j = 0; j < d; j++)
            out[i * (size_t)d + (size_t)j] =
                lo[j] + (hi[j] - lo[j]) * fpeg_design_rng_uniform(r);
}

static int fpeg_design_lhs(size_t n, int d, const double *lo, const double *hi,
                           fpeg_design_rng *r, double *out)
{
    size_t *perm = malloc(n * sizeof *perm);
    if (!perm)
        return FPEG_ENOMEM;
    for (int j = 0; j < d; j++) {
        double w = hi[j] - lo[j];
        for (size_t i = 0; i < n; i++)
            perm[i] = i;
        for (size_t i = n - 1; i > 0; i--) {
            size_t k = (size_t)fpeg_design_rng_below(r, (uint64_t)i + 1);
            size_t tmp = perm[i];
            perm[i] = perm[k];
            perm[k] = tmp;
        }
        for (size_t i = 0; i < n; i++) {
            size_t k = perm[i];
            double s_lo = lo[j] + w * ((double)k / (double)n);
            double s_hi = lo[j] + w * ((double)(k + 1) / (double)n);
            double x = lo[j] + w * (((double)k + fpeg_design_rng_uniform(r)) /
                                    (double)n);
            /* Rounding must not push a point into the next stratum. */
            if (x < s_lo)
                x = s_lo;
            if (x >= s_hi)
                x = nextafter(s_hi, s_lo);
            out[i * (size_t)d + (size_t)j] = x;
        }
    }
    free(perm);
    return 0;
}

static int fpeg_design_sobol(size_t n, int d, const double *lo,
                             const double *hi, double *out)
{
    double u[FPEG_DESIGN_SOBOL_MAX_DIM];
    gsl_error_handler_t *old;
    gsl_qrng *q;
    int rc = FPEG_OK;
    /* gsl_qrng_alloc calls GSL's handler for a bad dimension (checked here)
     * and for no memory (cannot be checked before): the handler is off while
     * GSL runs, the caller's restored after, so GSL can never abort. */
    if (d < 1 || d > FPEG_DESIGN_SOBOL_MAX_DIM)
        return FPEG_EINVAL;
    old = gsl_set_error_handler_off();
    q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)d);
    if (!q)
        rc = FPEG_ENOMEM;
    /* n <= FPEG_SPEC_MAX_ROWS < 2^30, the sequence's length: get cannot
     * fail. */
    for (size_t i = 0; q && i < n; i++) {
        gsl_qrng_get(q, u);
        for (int j = 0; j < d; j++)
            out[i * (size_t)d + (size_t)j] = lo[j] + (hi[j] - lo[j]) * u[j];
    }
    gsl_qrng_free(q);
    gsl_set_error_handler(old);
    return rc;
}

int fpeg_design_fill(const char *kind, size_t n, int d, const double *lo,
                     const double *hi, uint64_t seed, double *out)
{
    fpeg_design_rng r;
    if (n == 0 || d < 1)
        return FPEG_EINVAL;
    fpeg_design_rng_seed(&r, seed);
    if (strcmp(kind, "random") == 0) {
        fpeg_design_random(n, d, lo, hi, &r, out);
        return 0;
    }
    if (strcmp(kind, "lhs") == 0)
        return fpeg_design_lhs(n, d, lo, hi, &r, out);
    if (strcmp(kind, "sobol") == 0)
        return fpeg_design_sobol(n, d, lo, hi, out);
    return FPEG_EINVAL;
}

int fpeg_design_sobol_shifted(size_t n, int d, uint64_t seed, double *u)
{
    double lo[FPEG_DESIGN_SOBOL_MAX_DIM], hi[FPEG_DESIGN_SOBOL_MAX_DIM];
    double shift[FPEG_DESIGN_SOBOL_MAX_DIM];
    fpeg_design_rng rng;
    int rc;
    if (d < 1 || d > FPEG_DESIGN_SOBOL_MAX_DIM)
        return FPEG_EINVAL;
    for (int j = 0; j < d; j++) {
        lo[j] = 0.0;
        hi[j] = 1.0;
    }
    if ((rc = fpeg_design_fill("sobol", n, d, lo, hi, seed, u)) != FPEG_OK)
        return rc;
    fpeg_design_rng_seed(&rng, seed);
    for (int j = 0; j < d; j++)
        shift[j] = fpeg_design_rng_uniform(&rng);
    for (size_t i = 0; i < n; i++)
        for (int j = 0; j < d; j++) {
            double v = u[i * (size_t)d + (size_t)j] + shift[j];
            u[i * (size_t)d + (size_t)j] = v >= 1.0 ? v - 1.0 : v;
        }
    return FPEG_OK;
}
