/* The constant-gamma gas shared by ideal and otto (polytropic.h). */
#include <math.h>

#include "engine/kernel.h"
#include "models/polytropic.h"
#include "vmath.h"

/* Coefficient rows: intake pressure, gamma; for the closed form also
 * log(stroke) and the combustion terms of the left and right cylinders. */
enum { POLY_P0, POLY_GAM, POLY_LNLS, POLY_CL, POLY_CR };

/* Rows: the rod, and each cylinder's pressure (Y_gl, Y_gr).  Between
 * turning points each cylinder follows its polytrope, dp/dt = -gamma p
 * (dV/dt) / V: a rational right-hand side (no exp or log in the inner
 * loop; issue "Speed").  At a turning point both pressures are set from the
 * closed form, so the state there is still a function of x alone. */
#define POLY_STATE(X) FPEG_ROD_STATE(X) X(gl) X(gr)
FPEG_STATE(poly_st, POLY_STATE)

FPEG_INLINE poly_st poly_rhs(const fpeg_lanes *L, int l, poly_st y)
{
    double x = y.x, v = y.v;
    double g = fpeg_time_g(L, l, x);
    double il = 1.0 / (L->ls[l] + x), ir = 1.0 / (L->ls[l] - x);
    double gam = L->mp[POLY_GAM][l];
    double f = L->area[l] * (y.gl - y.gr);
    poly_st d;
    FPEG_ROD_RHS(d, L, l, y, f, g);
    d.gl = g * (-gam * y.gl * v * il);
    d.gr = g * (gam * y.gr * v * ir);
    return d;
}

FPEG_KERNEL(poly, poly_st, POLY_STATE, poly_rhs)

/* In physical time (time_transform off, a diagnostic setting) a fixed step
 * resolves the pressure spike at TDC poorly and the integrated pressures
 * lose accuracy there, while the closed form p(x) is exact given x; the
 * same holds for heavily damped engines (below).  That variant evaluates
 * p = (V0/V)^gamma (p0 + c) with exp and log. */
#define POLYC_STATE(X) FPEG_ROD_STATE(X)
FPEG_STATE(polyc_st, POLYC_STATE)

FPEG_INLINE polyc_st polyc_rhs(const fpeg_lanes *L, int l, polyc_st y)
{
    double x = y.x;
    double g = fpeg_time_g(L, l, x);
    double pl = exp(L->mp[POLY_GAM][l] *
                    (L->mp[POLY_LNLS][l] - log(L->ls[l] + x))) *
                (L->mp[POLY_P0][l] + L->mp[POLY_CL][l]);
    double pr = exp(L->mp[POLY_GAM][l] *
                    (L->mp[POLY_LNLS][l] - log(L->ls[l] - x))) *
                (L->mp[POLY_P0][l] + L->mp[POLY_CR][l]);
    double f = L->area[l] * (pl - pr);
    polyc_st d;
    FPEG_ROD_RHS(d, L, l, y, f, g);
    return d;
}

FPEG_KERNEL(polyc, polyc_st, POLYC_STATE, polyc_rhs)

enum { POLY_V_STATE, POLY_V_CLOSED };

const fpeg_kernel fpeg_poly_kernels[FPEG_POLY_NKERNELS] = {
    /* 1.25x the steps: the integrated pressures have a larger error
     * constant than the closed form at heavy damping and high compression
     * (bench/RESULTS.md, "Speed"); the step is 3x cheaper. */
    [POLY_V_STATE] = FPEG_KERNEL_ENTRY_F(poly, 0, 1.25),
    [POLY_V_CLOSED] = FPEG_KERNEL_ENTRY(polyc),
};

/* Above this damping ratio most of a cycle is a slow creep into the
 * turning point, where the integrated pressures carry their error into the
 * turning point itself (7.5e-5 in power at zeta 1.17 against 8e-6 with the
 * closed form, bench/RESULTS.md): such engines keep the closed form. */
#define POLY_STATE_MAX_ZETA 0.9

int fpeg_poly_variant(const fpeg_params *p, const fpeg_derived *d,
                      const fpeg_integrator *in)
{
    (void)p;
    if (!in->time_transform)
        return POLY_V_CLOSED;
    return d->zeta > POLY_STATE_MAX_ZETA ? POLY_V_CLOSED : POLY_V_STATE;
}

fpeg_status fpeg_poly_load(fpeg_lanes *L, int l)
{
    const fpeg_params *p = &L->ctl[l].p;
    L->mp[POLY_P0][l] = p->p_intake;
    L->mp[POLY_GAM][l] = p->gamma;
    L->mp[POLY_LNLS][l] = log(p->stroke);
    L->mp[POLY_CL][l] = L->mp[POLY_CR][l] = 0.0;
    return FPEG_STATUS_OK;
}

void fpeg_poly_pressures(const fpeg_lanes *L, int l, const double *y,
                         double *pl, double *pr)
{
    if (L->variant == POLY_V_STATE) {
        *pl = y[Y_gl];
        *pr = y[Y_gr];
        return;
    }
    double x = y[Y_x], ls = L->ls[l], gam = L->mp[POLY_GAM][l];
    *pl = pow(ls / (ls + x), gam) * (L->mp[POLY_P0][l] + L->mp[POLY_CL][l]);
    *pr = pow(ls / (ls - x), gam) * (L->mp[POLY_P0][l] + L->mp[POLY_CR][l]);
}

void fpeg_poly_burn(fpeg_lanes *L, int l, double *y, int burn, double coef)
{
    double x = y[Y_x], ls = L->ls[l], gam = L->mp[POLY_GAM][l];
    double p0 = L->mp[POLY_P0][l];
    double cl = burn > 0 ? 0.0 : coef, cr = burn > 0 ? coef : 0.0;
    L->mp[POLY_CL][l] = cl;
    L->mp[POLY_CR][l] = cr;
    y[Y_gl] = pow(ls / (ls + x), gam) * (p0 + cl);
    y[Y_gr] = pow(ls / (ls - x), gam) * (p0 + cr);
}
