/* Private: vector variants of libm for `#pragma omp simd` loops.
 *
 * glibc declares its libmvec variants only under -ffast-math, which would
 * also break the NaN and collision checks of the kernel.  We declare the
 * same variants for exp and log ourselves (glibc ships them for SSE4, AVX2
 * and AVX-512: _ZGVbN2v_exp, _ZGVdN4v_exp, _ZGVeN8v_exp, ...), keep IEEE
 * semantics, and build with -fno-math-errno so the calls vectorise. */
#ifndef FPEG_VMATH_H
#define FPEG_VMATH_H

#include <math.h>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__FAST_MATH__)
#pragma omp declare simd notinbranch
extern double exp(double);
#pragma omp declare simd notinbranch
extern double log(double);
#pragma omp declare simd notinbranch
extern double sin(double);
#endif

#endif
