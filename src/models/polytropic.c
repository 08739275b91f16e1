/* The constant-gamma gas shared by ideal and otto (polytropic.h). */
#include <math.h>

#include "engine/kernel.h"
#include "models/polytropic.h"
#include "vmath.h"

/* Coefficient rows: log(stroke), intake pressure, gamma, combustion terms of
 * the left and right cylinders. */
enum { POLY_LNLS, POLY_P0, POLY_GAM, POLY_CL, POLY_CR };

#define POLY_STATE(X) FPEG_ROD_STATE(X)
FPEG_STATE(poly_st, POLY_STATE)

FPEG_INLINE poly_st poly_rhs(const fpeg_lanes *L, int l, poly_st y)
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
    poly_st d;
    FPEG_ROD_RHS(d, L, l, y, f, g);
    return d;
}

FPEG_KERNEL(poly, poly_st, POLY_STATE, poly_rhs)

const fpeg_kernel fpeg_poly_kernel = FPEG_KERNEL_ENTRY(poly);

fpeg_status fpeg_poly_load(fpeg_lanes *L, int l)
{
    const fpeg_params *p = &L->ctl[l].p;
    L->mp[POLY_LNLS][l] = log(p->stroke);
    L->mp[POLY_P0][l] = p->p_intake;
    L->mp[POLY_GAM][l] = p->gamma;
    L->mp[POLY_CL][l] = L->mp[POLY_CR][l] = 0.0;
    return FPEG_STATUS_OK;
}

void fpeg_poly_pressures(const fpeg_lanes *L, int l, const double *y,
                         double *pl, double *pr)
{
    double x = y[Y_x], ls = L->ls[l], gam = L->mp[POLY_GAM][l];
    *pl = pow(ls / (ls + x), gam) * (L->mp[POLY_P0][l] + L->mp[POLY_CL][l]);
    *pr = pow(ls / (ls - x), gam) * (L->mp[POLY_P0][l] + L->mp[POLY_CR][l]);
}

void fpeg_poly_burn(fpeg_lanes *L, int l, int burn, double coef)
{
    L->mp[burn > 0 ? POLY_CR : POLY_CL][l] = coef;
    L->mp[burn > 0 ? POLY_CL : POLY_CR][l] = 0.0;
}
