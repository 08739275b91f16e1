/* Vector exp/log alternatives for the kernel's pressures (bench/RESULTS.md):
 * glibc libmvec exp(log(.)), libmvec pow, and a hand-written inline
 * Cody-Waite exp (degree-13 Taylor) with an atanh-series log, each over 8
 * lanes computing two (V0/V)^gamma per iteration, as one rhs does.
 *   build/bench/bench_vmath        prints ns per iteration and max ulp */
#define _DEFAULT_SOURCE

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vmath.h"

#pragma omp declare simd notinbranch
extern double pow(double, double);

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static inline uint64_t asu64(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static inline double asf64(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}

/* exp: x = k ln2 + r, |r| <= ln2/2 (Cody and Waite 1980), Taylor degree 13. */
static inline double own_exp(double x)
{
    const double log2e = 0x1.71547652b82fep0, shift = 0x1.8p52;
    const double ln2hi = 0x1.62e42fefa3800p-1, ln2lo = 0x1.ef35793c76730p-45;
    double xc = x < -708.0 ? -708.0 : (x > 709.0 ? 709.0 : x);
    double kd = xc * log2e + shift;
    uint64_t ki = asu64(kd);
    kd -= shift;
    double r = (xc - kd * ln2hi) - kd * ln2lo;
    double p = 1.0 / 6227020800.0;
    static const double c[] = {1.0 / 479001600.0,
                               1.0 / 39916800.0,
                               1.0 / 3628800.0,
                               1.0 / 362880.0,
                               1.0 / 40320.0,
                               1.0 / 5040.0,
                               1.0 / 720.0,
                               1.0 / 120.0,
                               1.0 / 24.0,
                               1.0 / 6.0,
                               0.5,
                               1.0,
                               1.0};
    for (int i = 0; i < 13; i++)
        p = p * r + c[i];
    double y = asf64(asu64(p) + (ki << 52));
    y = x > 709.78 ? INFINITY : y;
    y = x < -708.0 ? 0.0 : y;
    return x == x ? y : x;
}

/* log: x = 2^e m, m in [sqrt(1/2), sqrt(2)), log m = 2 atanh((m-1)/(m+1)). */
static inline double own_log(double x)
{
    const double ln2hi = 0x1.62e42fee00000p-1, ln2lo = 0x1.a39ef35793c76p-33;
    uint64_t b = asu64(x);
    double m = asf64((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
    double e = asf64(0x4330000000000000ull | (b >> 52)) - (0x1p52 + 1023.0);
    int big = m > 0x1.6a09e667f3bcdp0;
    m = big ? 0.5 * m : m;
    e = big ? e + 1.0 : e;
    double f = m - 1.0, s = f / (2.0 + f), z = s * s, q = 2.0 / 23.0;
    for (int k = 21; k >= 3; k -= 2)
        q = q * z + 2.0 / k;
    double y = e * ln2hi + (e * ln2lo + (2.0 * s + s * z * q));
    y = x > 0.0 ? y : (x == 0.0 ? -INFINITY : NAN);
    y = x == INFINITY ? x : y;
    return x == x ? y : x;
}

/* The same clones as the library's kernel (src/engine.c). */
#define KERNEL(NAME, EXPR)                                                     \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3",           \
                                 "default"))) static void                      \
    NAME(double *restrict a, double *restrict b, long n)                       \
    {                                                                          \
        for (long it = 0; it < n; it++) {                                      \
            _Pragma("omp simd aligned(a, b : 64)") for (int l = 0; l < 8; l++) \
            {                                                                  \
                double x = 0.035 + 0.001 * a[l], y = 0.035 - 0.001 * b[l];     \
                a[l] = (EXPR(x)) * 1e-6;                                       \
                b[l] = (EXPR(y)) * 1e-6;                                       \
            }                                                                  \
        }                                                                      \
    }
#define E_LIB(v) exp(1.3 * (log(0.035) - log(v)))
#define E_POW(v) pow(0.035 / (v), 1.3)
#define E_OWN(v) own_exp(1.3 * (own_log(0.035) - own_log(v)))
KERNEL(k_lib, E_LIB)
KERNEL(k_pow, E_POW)
KERNEL(k_own, E_OWN)

static double ulp_err(double a, double ref)
{
    double u = nextafter(fabs(ref), INFINITY) - fabs(ref);
    return fabs(a - ref) / u;
}

int main(void)
{
    _Alignas(64) double a[8], b[8];
    const long n = 5000000;
    double t[3][5];
    void (*k[3])(double *, double *, long) = {k_lib, k_pow, k_own};
    for (int rep = 0; rep < 5; rep++)
        for (int j = 0; j < 3; j++) {
            for (int l = 0; l < 8; l++)
                a[l] = b[l] = 0.1 * (l + 1);
            double t0 = now();
            k[j](a, b, n);
            t[j][rep] = (now() - t0) / (double)n * 1e9;
        }
    const char *names[3] = {"libmvec exp(gamma (log V0 - log V))",
                            "libmvec pow(V0/V, gamma)",
                            "inline Cody-Waite exp + atanh-series log"};
    printf("| 8 lanes x two (V0/V)^gamma | ns per iteration (median of 5) "
           "|\n|---|---:|\n");
    for (int j = 0; j < 3; j++) {
        double s[5];
        memcpy(s, t[j], sizeof s);
        for (int x = 0; x < 5; x++)
            for (int y = x + 1; y < 5; y++)
                if (s[y] < s[x]) {
                    double w = s[x];
                    s[x] = s[y];
                    s[y] = w;
                }
        printf("| %s | %.1f |\n", names[j], s[2]);
    }
    double me = 0.0, ml = 0.0;
    srand(1);
    for (int i = 0; i < 1000000; i++) {
        double x = -20.0 + 40.0 * rand() / RAND_MAX;
        double y = exp(-30.0 + 60.0 * rand() / RAND_MAX);
        me = fmax(me, ulp_err(own_exp(x), exp(x)));
        ml = fmax(ml, ulp_err(own_log(y), log(y)));
    }
    printf("\ninline versions against glibc's scalar exp/log: max %.2f ulp "
           "(exp), %.2f ulp (log)\n",
           me, ml);
    return 0;
}
