/* Private: the gas with temperature as its state, one closed charge m_g per
 * cylinder (MODEL.md "Models" 4 and "Losses and the generator circuit"):
 * p = m_g R T / V, cv from the NASA TM-4513 polynomials (cv(T)) or constant
 * cv = R / (gamma - 1) (row TGAS_CVC > 0).  Shared by realgas (both cv
 * forms) and the loss sub-models of otto and realgas (losses.h); the state
 * rows are Y_gl, Y_gr (the temperatures). */
#ifndef FPEG_MODELS_TGAS_H
#define FPEG_MODELS_TGAS_H

#include <math.h>

#include "engine/model.h"
#include "fpeg/thermo.h"

/* Coefficient rows (L->mp): m_g R / A, and the constant cv (0 for cv(T)).
 * A model composing this gas numbers its own rows from TGAS_NROWS. */
enum { TGAS_BGAS, TGAS_CVC, TGAS_NROWS };
/* Lane scalars (ctl->md): the trapped mass per cylinder [kg]. */
enum { TGAS_MG, TGAS_NMD };

/* Rows and scalars of lane l for the charge of its case; cv_const = 0 for
 * cv(T). */
static inline void fpeg_tgas_load(fpeg_lanes *L, int l, double cv_const)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    c->md[TGAS_MG] = c->d.m_air;
    L->mp[TGAS_BGAS][l] = c->md[TGAS_MG] * FPEG_R_AIR / c->d.area;
    L->mp[TGAS_CVC][l] = cv_const;
}

static inline int fpeg_tgas_constant_cv(const fpeg_lanes *L, int l)
{
    return L->mp[TGAS_CVC][l] > 0.0;
}

/* Temperature of the fresh charge compressed isentropically to length len
 * (s0(T) - R ln T + R ln V = const through (p0, T0, V0)). */
static inline int fpeg_tgas_isentrope(const fpeg_lanes *L, int l, double len,
                                      double *T)
{
    double t0 = L->ctl[l].p.T_intake, ls = L->ls[l];
    if (fpeg_tgas_constant_cv(L, l)) {
        *T = t0 * pow(ls / len, FPEG_R_AIR / L->mp[TGAS_CVC][l]);
        return 0;
    }
    return fpeg_air_solve_isentrope(t0, ls, len, T);
}

/* Specific internal energy [J/kg]. */
static inline double fpeg_tgas_u(const fpeg_lanes *L, int l, double T)
{
    return fpeg_tgas_constant_cv(L, l) ? L->mp[TGAS_CVC][l] * T : fpeg_air_u(T);
}

/* The temperature after heat q [J] is added to a charge mg at constant
 * volume. */
static inline int fpeg_tgas_heat(const fpeg_lanes *L, int l, double T, double q,
                                 double mg, double *tp)
{
    if (fpeg_tgas_constant_cv(L, l)) {
        *tp = T + q / (mg * L->mp[TGAS_CVC][l]);
        return 0;
    }
    return fpeg_air_solve_u(T, q / mg, tp);
}

/* Both cylinders on the fresh-charge isentrope: a rod at rest at y[Y_x]. */
static inline fpeg_status fpeg_tgas_start(fpeg_lanes *L, int l, double *y)
{
    double x = y[Y_x];
    if (fpeg_tgas_isentrope(L, l, L->ls[l] + x, &y[Y_gl]) ||
        fpeg_tgas_isentrope(L, l, L->ls[l] - x, &y[Y_gr]))
        return FPEG_STATUS_OUT_OF_RANGE;
    return FPEG_STATUS_OK;
}

static inline void fpeg_tgas_pressures(const fpeg_lanes *L, int l,
                                       const double *y, double *pl, double *pr)
{
    double x = y[Y_x], ls = L->ls[l];
    *pl = L->mp[TGAS_BGAS][l] * y[Y_gl] / (ls + x);
    *pr = L->mp[TGAS_BGAS][l] * y[Y_gr] / (ls - x);
}

#endif
