/* fpeg: dry-air thermodynamics (MODEL.md model 4, "realgas").
 *
 * Property functions: NASA 7-coefficient polynomials of NASA TM-4513
 * (McBride, Gordon and Reno 1993) for N2, O2 and Ar, mole-weighted into one
 * 7+7 coefficient set; the species coefficients, their source and entry
 * dates are in include/fpeg/thermo.h with the compile-time mixing, because
 * the branch-free inline versions there need them as constants.  Each
 * out-of-line function here is a call of its inline twin, so the two are
 * bit-identical.
 *
 * Solves: u(T) and s0(T) - R ln T are strictly increasing in T (their
 * slopes cv and cv/T are positive: cv/R >= 1.5 over 200-6000 K), so each
 * solve has one root in a bracket [200, 6000] K.  The root finder is the
 * safeguarded Newton-Raphson of Press et al., Numerical Recipes (3rd ed.,
 * 2007), section 9.4 ("rtsafe"): a Newton step, replaced by bisection when it
 * would leave the current bracket or would not halve the step before last,
 * the bracket shrinking around the root at every iterate.  It therefore
 * converges from any guess, and across the kink of cv at 1000 K. */
#include "fpeg/thermo.h"

#include <math.h>

/* Convergence: |dT| < FPEG_AIR_SOLVE_RTOL * T (the brief's 1e-12). */
#define FPEG_AIR_SOLVE_RTOL 1e-12
/* Bisection from 5800 K to 1e-12 of 200 K needs 45 halvings; Newton far
 * fewer.  The limit only guards against a loop that cannot end. */
#define FPEG_AIR_SOLVE_MAXIT 200

double fpeg_air_cp_R(double T)
{
    return fpeg_air_cp_R_inline(T);
}
double fpeg_air_cp(double T)
{
    return fpeg_air_cp_inline(T);
}
double fpeg_air_cv(double T)
{
    return fpeg_air_cv_inline(T);
}
double fpeg_air_gamma(double T)
{
    return fpeg_air_gamma_inline(T);
}
double fpeg_air_dcv_dT(double T)
{
    return fpeg_air_dcv_dT_inline(T);
}
double fpeg_air_h(double T)
{
    return fpeg_air_h_inline(T);
}
double fpeg_air_u(double T)
{
    return fpeg_air_u_inline(T);
}
double fpeg_air_s0(double T)
{
    return fpeg_air_s0_inline(T);
}

/* Increasing function of T to be driven to a target, with its slope. */
typedef double (*fpeg_air_monotone_fn)(double T, double *slope);

static double fpeg_air_u_slope(double T, double *slope)
{
    *slope = fpeg_air_cv_inline(T);
    return fpeg_air_u_inline(T);
}

/* s0(T) - R ln T, whose slope is (cp - R)/T = cv/T. */
static double fpeg_air_isen_slope(double T, double *slope)
{
    *slope = fpeg_air_cv_inline(T) / T;
    return fpeg_air_s0_inline(T) - FPEG_R_AIR * log(T);
}

/* Root of f(T) = target in [FPEG_AIR_T_MIN, FPEG_AIR_T_MAX], starting from
 * guess.  Returns 0 with *root set, or -1 if the root is outside the range
 * (f(T_MIN) > target or f(T_MAX) < target) or the iteration fails. */
static int fpeg_air_solve_monotone(fpeg_air_monotone_fn f, double target,
                                   double guess, double *root)
{
    double lo = FPEG_AIR_T_MIN, hi = FPEG_AIR_T_MAX;
    double slope, r_lo, r_hi, T, r, dT, dT_old;
    int it;

    if (!isfinite(target))
        return -1;
    r_lo = f(lo, &slope) - target;
    r_hi = f(hi, &slope) - target;
    if (r_lo > 0.0 || r_hi < 0.0)
        return -1;
    if (r_lo == 0.0) {
        *root = lo;
        return 0;
    }
    if (r_hi == 0.0) {
        *root = hi;
        return 0;
    }

    T = (isfinite(guess) && guess > lo && guess < hi) ? guess : 0.5 * (lo + hi);
    dT_old = hi - lo;
    dT = dT_old;
    r = f(T, &slope) - target;
    for (it = 0; it < FPEG_AIR_SOLVE_MAXIT; it++) {
        double T_new;
        /* f increasing: a negative residual puts the root above T. */
        if (r < 0.0)
            lo = T;
        else if (r > 0.0)
            hi = T;
        else {
            *root = T;
            return 0;
        }

        T_new = T - r / slope;
        if (!(T_new > lo && T_new < hi) ||
            fabs(2.0 * r) > fabs(dT_old * slope)) {
            dT_old = dT;
            T_new = 0.5 * (lo + hi);
        } else {
            dT_old = dT;
        }
        dT = T_new - T;
        T = T_new;
        if (fabs(dT) < FPEG_AIR_SOLVE_RTOL * T ||
            hi - lo < FPEG_AIR_SOLVE_RTOL * T) {
            *root = T;
            return 0;
        }
        r = f(T, &slope) - target;
    }
    return -1;
}

int fpeg_air_solve_u(double T_minus, double q_per_kg, double *T_plus)
{
    double cv, guess;
    if (!T_plus || !isfinite(T_minus) || !isfinite(q_per_kg) ||
        T_minus < FPEG_AIR_T_MIN || T_minus > FPEG_AIR_T_MAX)
        return -1;
    /* Constant-cv estimate from the start state. */
    cv = fpeg_air_cv_inline(T_minus);
    guess = T_minus + q_per_kg / cv;
    return fpeg_air_solve_monotone(
        fpeg_air_u_slope, fpeg_air_u_inline(T_minus) + q_per_kg, guess, T_plus);
}

int fpeg_air_solve_isentrope(double Ta, double Va, double V, double *T)
{
    double slope, g_a, ln_ratio, guess;
    if (!T || !isfinite(Ta) || !isfinite(Va) || !isfinite(V) || !(Va > 0.0) ||
        !(V > 0.0) || Ta < FPEG_AIR_T_MIN || Ta > FPEG_AIR_T_MAX)
        return -1;
    ln_ratio = log(V / Va);
    g_a = fpeg_air_isen_slope(Ta, &slope);
    /* Constant-cv closed form from the start state: T = Ta (Va/V)^(R/cv). */
    guess = Ta * exp(-FPEG_R_AIR * ln_ratio / fpeg_air_cv_inline(Ta));
    return fpeg_air_solve_monotone(fpeg_air_isen_slope,
                                   g_a - FPEG_R_AIR * ln_ratio, guess, T);
}
