/* The otto model (MODEL.md "Models" 3, energy-consistent): the heat Q of
 * each firing is released at constant volume at the actual TDC volume V_t
 * of that cycle,
 *
 *   p = p0 (V0/V)^gamma + s (gamma - 1) Q V_t^(gamma-1) / V^gamma,
 *
 * so every firing adds exactly Q and the limit cycle is self-limiting.  It
 * equals ideal when V_t = Vc. */
#include <math.h>

#include "models/polytropic.h"

/* (gamma - 1) Q V_t^(gamma-1) / V^gamma = (V0/V)^gamma coef with
 * coef = (gamma - 1) Q L_t^(gamma-1) / (A Ls^gamma), L_t the fired
 * cylinder's length. */
static fpeg_status otto_fire(fpeg_lanes *L, int l, double *y, int side,
                             int burn)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double x = y[Y_x], ls = L->ls[l];
    double lt = side > 0 ? ls - x : ls + x;
    double q = c->p.q_comb, gam = c->p.gamma;
    double coef =
        (gam - 1.0) * q * pow(lt, gam - 1.0) / (L->area[l] * pow(ls, gam));
    c->q_added += q;
    fpeg_poly_burn(L, l, y, burn, coef);
    return FPEG_STATUS_OK;
}

const fpeg_model_type fpeg_model_otto = {
    .name = "otto",
    .nkernels = FPEG_POLY_NKERNELS,
    .kernels = fpeg_poly_kernels,
    .variant = fpeg_poly_variant,
    .load = fpeg_poly_load,
    .fire = otto_fire,
    .pressures = fpeg_poly_pressures,
};
