/* fpeg: thermodynamics of dry air for the realgas model (MODEL.md, model 4).
 *
 * Ideal gas with temperature-dependent cp from the NASA 7-coefficient
 * polynomials of B. J. McBride, S. Gordon and M. A. Reno, "Coefficients for
 * Calculating Thermodynamic and Transport Properties of Individual Species",
 * NASA TM-4513, October 1993.  Per species, with a1..a7 for each of two
 * ranges, 200-1000 K and 1000-6000 K:
 *
 *     cp/R  = a1 + a2 T + a3 T^2 + a4 T^3 + a5 T^4
 *     h/R   = a1 T + a2 T^2/2 + a3 T^3/3 + a4 T^4/4 + a5 T^5/5 + a6
 *     s0/R  = a1 ln T + a2 T + a3 T^2/2 + a4 T^3/3 + a5 T^4/4 + a7
 *
 * Dry air is N2 0.78112, O2 0.20954, Ar 0.00934 by mole.  The mixture's
 * dimensionless coefficients are the mole-weighted sums of the species' ones
 * (an ideal mixture: cp/R, h/R, s0/R are all linear in the a_k; the
 * entropy of mixing is a constant and is left out of s0), and every
 * property is that times R = FPEG_R_AIR = 287.05 J/(kg K), the same R that
 * gives the trapped mass.  cv = cp - R.  Below 1000 K the low set is used,
 * from 1000 K on the high set.
 *
 * Source of the numbers below: the TM-4513 entries as reproduced in
 * Cantera's data/nasa_gas.yaml (Cantera 2.5.0a3, file dated 11 Dec 2019,
 * whose header cites TM-4513; stored copy at commit 0b950018976e), cross-
 * checked against the same coefficients in CHEMKIN-format TM-4513 listings:
 *   N2  "Ref-Elm. Gurvich,1978 pt1 p280 pt2 p207" (TPIS 1978; the NASA
 *       thermo.inp date code is tpis78), the CHEMKIN copy consulted reads
 *       "N2  TM4513 N 2 G 200.000 6000.000 1000.00";
 *   O2  "Ref-Elm. Gurvich,1989 pt1 p94 pt2 p9", CHEMKIN date code TPIS89,
 *       200.000-6000.000 K;
 *   Ar  monatomic, cp/R = 5/2 exactly; a6 = -745.375 (h = 0 at 298.15 K),
 *       a7 = 4.37967491 (no date code seen in the copies consulted).
 * This is NOT the GRI-Mech 3.0 set (N2 "121286", 300-1000-5000 K, and O2
 * high range 3.28253784...): that set misses MODEL.md's gamma targets
 * (gamma(300 K) = 1.40071).  With these coefficients gamma = 1.39996 at
 * 300 K, 1.35379 at 800 K, 1.31156 at 1500 K and 1.28951 at 2500 K, i.e.
 * MODEL.md's 1.4000, 1.3538, 1.3116, 1.2895.
 *
 * Outside 200-6000 K every function still returns its polynomial's value;
 * callers check the range, and the two solves return -1 when the answer
 * leaves it. */
#ifndef FPEG_THERMO_H
#define FPEG_THERMO_H

#include <math.h>

#include "fpeg/params.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FPEG_AIR_T_MIN 200.0
#define FPEG_AIR_T_MAX 6000.0
#define FPEG_AIR_T_MID 1000.0 /* range switch of the NASA polynomials [K] */

/* Mole fractions of dry air (sum 1). */
#define FPEG_AIR_X_N2 0.78112
#define FPEG_AIR_X_O2 0.20954
#define FPEG_AIR_X_AR 0.00934

/* One mixture coefficient from the three species' ones (compile time). */
#define FPEG_AIR_MIX(n2, o2, ar)                                               \
    (FPEG_AIR_X_N2 * (n2) + FPEG_AIR_X_O2 * (o2) + FPEG_AIR_X_AR * (ar))

/* Mixture a1..a7, 200-1000 K.  Arguments: the TM-4513 coefficients of
 *                                  N2               O2               Ar  */
#define FPEG_AIR_LO_A1 FPEG_AIR_MIX(3.53100528e+00, 3.78245636e+00, 2.5)
#define FPEG_AIR_LO_A2 FPEG_AIR_MIX(-1.23660987e-04, -2.99673415e-03, 0.0)
#define FPEG_AIR_LO_A3 FPEG_AIR_MIX(-5.02999437e-07, 9.84730200e-06, 0.0)
#define FPEG_AIR_LO_A4 FPEG_AIR_MIX(2.43530612e-09, -9.68129508e-09, 0.0)
#define FPEG_AIR_LO_A5 FPEG_AIR_MIX(-1.40881235e-12, 3.24372836e-12, 0.0)
#define FPEG_AIR_LO_A6 FPEG_AIR_MIX(-1.04697628e+03, -1.06394356e+03, -745.375)
#define FPEG_AIR_LO_A7                                                         \
    FPEG_AIR_MIX(2.96747468e+00, 3.65767573e+00, 4.37967491e+00)

/* Mixture a1..a7, 1000-6000 K (a6, a7 as published; see below). */
#define FPEG_AIR_HI_A1 FPEG_AIR_MIX(2.95257626e+00, 3.66096083e+00, 2.5)
#define FPEG_AIR_HI_A2 FPEG_AIR_MIX(1.39690057e-03, 6.56365523e-04, 0.0)
#define FPEG_AIR_HI_A3 FPEG_AIR_MIX(-4.92631691e-07, -1.41149485e-07, 0.0)
#define FPEG_AIR_HI_A4 FPEG_AIR_MIX(7.86010367e-11, 2.05797658e-11, 0.0)
#define FPEG_AIR_HI_A5 FPEG_AIR_MIX(-4.60755321e-15, -1.29913248e-15, 0.0)
#define FPEG_AIR_HI_A6_NASA                                                    \
    FPEG_AIR_MIX(-9.23948645e+02, -1.21597725e+03, -745.375)
#define FPEG_AIR_HI_A7_NASA                                                    \
    FPEG_AIR_MIX(5.87189252e+00, 3.41536184e+00, 4.37967491e+00)

/* The published 8-9 digit constants leave the mixture's h and s0 with small
 * jumps at 1000 K: 5.2e-4 J/kg in h (7.0e-10 relative) and 1.8e-6 J/(kg K)
 * in s0 (2.2e-10 relative), i.e. within the rounding of the species' a6, a7
 * times their mole fractions.  Small, but the s0 jump moves the isentrope
 * by 2e-9 in T against the integral of cv dT = -(R T/V) dV, and an energy
 * that jumps is not the integral of cv.  So the high set's a6 and a7 are
 * shifted (by +1.8e-6 and -6.2e-9) to make h and s0 continuous at 1000 K;
 * cp keeps the data's own jump there (9.3e-11 relative).  These are the
 * polynomial parts of h/R and s0/R at 1000 K without the constants. */
#define FPEG_AIR_LN_T_MID 6.907755278982137 /* ln 1000 */
#define FPEG_AIR_H_POLY_MID(p)                                                 \
    (1000.0 *                                                                  \
     (p##_A1 +                                                                 \
      1000.0 * (p##_A2 / 2.0 +                                                 \
                1000.0 * (p##_A3 / 3.0 +                                       \
                          1000.0 * (p##_A4 / 4.0 + 1000.0 * p##_A5 / 5.0)))))
#define FPEG_AIR_S_POLY_MID(p)                                                 \
    (p##_A1 * FPEG_AIR_LN_T_MID +                                              \
     1000.0 * (p##_A2 +                                                        \
               1000.0 * (p##_A3 / 2.0 +                                        \
                         1000.0 * (p##_A4 / 3.0 + 1000.0 * p##_A5 / 4.0))))
#define FPEG_AIR_HI_A6                                                         \
    (FPEG_AIR_HI_A6_NASA +                                                     \
     ((FPEG_AIR_H_POLY_MID(FPEG_AIR_LO) + FPEG_AIR_LO_A6) -                    \
      (FPEG_AIR_H_POLY_MID(FPEG_AIR_HI) + FPEG_AIR_HI_A6_NASA)))
#define FPEG_AIR_HI_A7                                                         \
    (FPEG_AIR_HI_A7_NASA +                                                     \
     ((FPEG_AIR_S_POLY_MID(FPEG_AIR_LO) + FPEG_AIR_LO_A7) -                    \
      (FPEG_AIR_S_POLY_MID(FPEG_AIR_HI) + FPEG_AIR_HI_A7_NASA)))

/* Coefficient k of the range that T falls in, from the range weight
 * w = (T < 1000) as 0.0 or 1.0: w lo + (1 - w) hi is exactly lo or hi
 * (the other term is a signed zero), with no branch.  _MUL and _DIV scale
 * both constants first (at compile time). */
#define FPEG_AIR_COEF(w, k)                                                    \
    ((w)*FPEG_AIR_LO_A##k + (1.0 - (w)) * FPEG_AIR_HI_A##k)
#define FPEG_AIR_COEF_MUL(w, k, m)                                             \
    ((w) * ((m)*FPEG_AIR_LO_A##k) + (1.0 - (w)) * ((m)*FPEG_AIR_HI_A##k))
#define FPEG_AIR_COEF_DIV(w, k, d)                                             \
    ((w) * (FPEG_AIR_LO_A##k / (d)) + (1.0 - (w)) * (FPEG_AIR_HI_A##k / (d)))

/* Out-of-line API.  All per unit mass, SI, R = FPEG_R_AIR. */
double fpeg_air_cp_R(double T);   /* mixture cp/R (dimensionless) */
double fpeg_air_cp(double T);     /* J/(kg K) */
double fpeg_air_cv(double T);     /* cp - R, J/(kg K) */
double fpeg_air_gamma(double T);  /* cp / cv */
double fpeg_air_dcv_dT(double T); /* = dcp/dT, J/(kg K^2) */
double fpeg_air_h(double T);      /* J/kg, R T (a1 + a2 T/2 + ... + a6/T) */
double fpeg_air_u(double T);      /* h - R T, J/kg */
double fpeg_air_s0(double T);     /* J/(kg K), R (a1 ln T + a2 T + ... + a7) */

/* Constant-volume heat addition: *T_plus with u(*T_plus) = u(T_minus) +
 * q_per_kg (q may be negative).  Safeguarded Newton (Newton with bisection
 * fallback inside a bracket in 200-6000 K), converged to |dT| < 1e-12 T.
 * Returns 0, or -1 (*T_plus untouched) if T_minus or the answer is outside
 * 200-6000 K or an input is not finite. */
int fpeg_air_solve_u(double T_minus, double q_per_kg, double *T_plus);

/* Reversible adiabat of an ideal gas with variable cp and fixed mass,
 *     cv(T) dT = -(R T / V) dV
 * <=> s0(T) - R ln T = s0(Ta) - R ln Ta - R ln(V / Va),
 * since d(s0 - R ln T)/dT = (cp - R)/T = cv/T.  (The issue once wrote
 * s0(T) = s0(Ta) - R ln(V/Va); that holds only for an entropy built from cv.
 * With the standard-state s0, built from cp, the isentrope carries the
 * - R ln T term, as here.)  Given (Ta, Va) and V, finds *T by the same
 * safeguarded Newton.  Returns 0, or -1 (*T untouched) if Ta or the answer
 * is outside 200-6000 K, a volume is not positive, or an input is not
 * finite. */
int fpeg_air_solve_isentrope(double Ta, double Va, double V, double *T);

/* Branch-free versions for vectorised kernels: `#pragma omp simd` loops
 * inline and vectorise them.  The range is chosen by the arithmetic blend
 * FPEG_AIR_COEF, not by `T < 1000 ? lo : hi` ternaries: GCC 12 merges the
 * ternaries of two such functions inlined in one loop (u and cv, say) into
 * one real branch holding floating-point work, and under the default
 * -ftrapping-math it then refuses to if-convert and vectorise the loop.
 * The blend vectorises to a compare and masks.  The out-of-line functions
 * above call these, so both give bit-identical results. */

#define FPEG_AIR_WEIGHT(T) ((double)((T) < FPEG_AIR_T_MID))

static inline double fpeg_air_cp_R_inline(double T)
{
    const double w = FPEG_AIR_WEIGHT(T);
    return FPEG_AIR_COEF(w, 1) +
           T * (FPEG_AIR_COEF(w, 2) +
                T * (FPEG_AIR_COEF(w, 3) +
                     T * (FPEG_AIR_COEF(w, 4) + T * FPEG_AIR_COEF(w, 5))));
}

static inline double fpeg_air_cp_inline(double T)
{
    return FPEG_R_AIR * fpeg_air_cp_R_inline(T);
}

static inline double fpeg_air_cv_inline(double T)
{
    return FPEG_R_AIR * (fpeg_air_cp_R_inline(T) - 1.0);
}

static inline double fpeg_air_gamma_inline(double T)
{
    const double c = fpeg_air_cp_R_inline(T);
    return c / (c - 1.0);
}

/* d(cp)/dT = R (a2 + 2 a3 T + 3 a4 T^2 + 4 a5 T^3); cv has the same slope. */
static inline double fpeg_air_dcv_dT_inline(double T)
{
    const double w = FPEG_AIR_WEIGHT(T);
    return FPEG_R_AIR *
           (FPEG_AIR_COEF(w, 2) + T * (FPEG_AIR_COEF_MUL(w, 3, 2.0) +
                                       T * (FPEG_AIR_COEF_MUL(w, 4, 3.0) +
                                            T * FPEG_AIR_COEF_MUL(w, 5, 4.0))));
}

/* h/R = T (a1 + T (a2/2 + T (a3/3 + T (a4/4 + T a5/5)))) + a6. */
static inline double fpeg_air_h_inline(double T)
{
    const double w = FPEG_AIR_WEIGHT(T);
    const double p = FPEG_AIR_COEF(w, 1) +
                     T * (FPEG_AIR_COEF_DIV(w, 2, 2.0) +
                          T * (FPEG_AIR_COEF_DIV(w, 3, 3.0) +
                               T * (FPEG_AIR_COEF_DIV(w, 4, 4.0) +
                                    T * FPEG_AIR_COEF_DIV(w, 5, 5.0))));
    return FPEG_R_AIR * (T * p + FPEG_AIR_COEF(w, 6));
}

static inline double fpeg_air_u_inline(double T)
{
    return fpeg_air_h_inline(T) - FPEG_R_AIR * T;
}

/* s0/R = a1 ln T + T (a2 + T (a3/2 + T (a4/3 + T a5/4))) + a7. */
static inline double fpeg_air_s0_inline(double T)
{
    const double w = FPEG_AIR_WEIGHT(T);
    const double p =
        FPEG_AIR_COEF(w, 2) + T * (FPEG_AIR_COEF_DIV(w, 3, 2.0) +
                                   T * (FPEG_AIR_COEF_DIV(w, 4, 3.0) +
                                        T * FPEG_AIR_COEF_DIV(w, 5, 4.0)));
    return FPEG_R_AIR *
           (FPEG_AIR_COEF(w, 1) * log(T) + T * p + FPEG_AIR_COEF(w, 7));
}

#ifdef __cplusplus
}
#endif
#endif
