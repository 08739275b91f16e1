/* Private: the Wiebe burn (MODEL.md "Losses", 1): heat released over the
 * burn duration D as Q_b(tau) = Q (1 - exp(-a (tau/D)^(m+1))) / (1 - exp(-a)),
 * normalised so that exactly Q is released (I. I. Vibe, Brennverlauf und
 * Kreisprozess von Verbrennungsmotoren, 1970; Heywood, Internal Combustion
 * Engine Fundamentals, 1988, section 9.2.1).
 *
 * With y = a^(1/(m+1)) tau / D the rate is
 *   dQ_b/dtau = Q (m+1) a^(1/(m+1)) / (D (1 - exp(-a))) y^m exp(-y^(m+1)),
 * one log and two exps per call in the kernel. */
#ifndef FPEG_MODELS_SUB_WIEBE_H
#define FPEG_MODELS_SUB_WIEBE_H

#include "engine/kernel.h"

#include <float.h>
#include <math.h>

#include "vmath.h"

/* The rate's time scale ws = a^(1/(m+1)) / D [1/s]. */
static inline double fpeg_wiebe_ws(double a, double m, double dur)
{
    return pow(a, 1.0 / (m + 1.0)) / dur;
}

/* The rate's prefactor per unit of q (q ws (m+1) / (1 - exp(-a))) [1/s]. */
static inline double fpeg_wiebe_rate_scale(double a, double m, double dur)
{
    return fpeg_wiebe_ws(a, m, dur) * (m + 1.0) / -expm1(-a);
}

/* The shape y^m exp(-y^(m+1)) at y = ws tau (tau >= 0; y is kept above
 * DBL_MIN so that log stays finite and the shape is 0 at tau = 0 for m > 0). */
FPEG_INLINE double fpeg_wiebe_shape(double ws, double wm, double tau)
{
    double y = ws * tau;
    double ly =
        log(y > DBL_MIN ? y : DBL_MIN); /* fmax defeats the vectoriser */
    return exp(wm * ly - exp((wm + 1.0) * ly));
}

/* Share of the heat released after tau, Q_b(tau) / Q, in [0, 1]. */
static inline double fpeg_wiebe_fraction(double a, double m, double dur,
                                         double tau)
{
    if (!(tau > 0.0))
        return 0.0;
    if (tau >= dur)
        return 1.0;
    return expm1(-a * pow(tau / dur, m + 1.0)) / expm1(-a);
}

#endif
