/* Private: wall heat transfer (MODEL.md "Losses", 2),
 * Qdot_wall = h A_w (T - T_wall), A_w = 2 A + pi D len = pi D (len + D/2),
 * per unit charge mass in the kernel:
 *
 * - hohenberg (G. F. Hohenberg, SAE 790825, 1979):
 *   h = ht_scale 130 V^-0.06 (p / 1e5 Pa)^0.8 T^-0.4 (|v| + 1.4)^0.8, with
 *   V = A len and p = m_g R T / V, so h = C len^-0.86 T^0.4 (|v| + 1.4)^0.8
 *   where C (row HT) holds the case's constants;
 * - constant: h = h_wall (row HT = h_wall pi D / m_g), and none (HT = 0)
 *   runs the same code: 0 (T - T_wall) is exactly 0. */
#ifndef FPEG_MODELS_SUB_HEAT_H
#define FPEG_MODELS_SUB_HEAT_H

#include "engine/kernel.h"

#include <math.h>

#include "vmath.h"

/* Hohenberg's correlation: coefficient [SI] and exponents. */
#define FPEG_HOH_C     130.0
#define FPEG_HOH_EXP_V (-0.06)
#define FPEG_HOH_EXP_P 0.8
#define FPEG_HOH_EXP_T (-0.4)
#define FPEG_HOH_EXP_W 0.8
#define FPEG_HOH_W0    1.4 /* m/s added to the piston speed */
#define FPEG_HOH_PREF  1e5 /* Pa */
#define FPEG_PI_       3.14159265358979323846

/* Row HT for a case: charge mass mg, piston area, bore, m_g R / A (bgas). */
static inline double fpeg_heat_hohenberg_coef(double scale, double area,
                                              double bore, double bgas,
                                              double mg)
{
    return scale * FPEG_HOH_C * pow(area, FPEG_HOH_EXP_V) *
           pow(bgas / FPEG_HOH_PREF, FPEG_HOH_EXP_P) * FPEG_PI_ * bore / mg;
}

static inline double fpeg_heat_constant_coef(double h, double bore, double mg)
{
    return h * FPEG_PI_ * bore / mg;
}

/* Loss rate per unit charge mass [W/kg] of a cylinder of length len at
 * temperature T, rod speed v; rb = bore / 2, tw = T_wall. */
FPEG_INLINE double fpeg_heat_hohenberg(double ht, double rb, double tw,
                                       double len, double T, double lnw)
{
    double e = (FPEG_HOH_EXP_P + FPEG_HOH_EXP_T) * log(T) +
               (FPEG_HOH_EXP_V - FPEG_HOH_EXP_P) * log(len) + lnw;
    return ht * exp(e) * (len + rb) * (T - tw);
}

/* The speed term's logarithm, shared by both cylinders. */
FPEG_INLINE double fpeg_heat_speed_log(double v)
{
    return FPEG_HOH_EXP_W * log(fabs(v) + FPEG_HOH_W0);
}

FPEG_INLINE double fpeg_heat_constant(double ht, double rb, double tw,
                                      double len, double T)
{
    return ht * (len + rb) * (T - tw);
}

#endif
