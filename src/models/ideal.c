/* The ideal model (MODEL.md "Models" 2; the paper's Eq. 6, corrected): each
 * cylinder's pressure is p0 (V0/V)^gamma + s dp (Vc/V)^gamma, s = 1 while
 * its combustion term is on.  The energy of a firing grows without bound as
 * the TDC volume shrinks, so above a fuelling threshold the rod runs into
 * the head (a collision status, never numbers). */
#include <math.h>

#include "models/polytropic.h"

/* s dp (Vc/V)^gamma = (V0/V)^gamma dp (Lc/Ls)^gamma */
static fpeg_status ideal_fire(fpeg_lanes *L, int l, double *y, int side,
                              int burn)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    (void)side;
    double coef = c->p.dp_comb * pow(c->p.clearance / L->ls[l], c->p.gamma);
    c->q_added += c->p.q_comb;
    fpeg_poly_burn(L, l, y, burn, coef);
    return FPEG_STATUS_OK;
}

const fpeg_model_type fpeg_model_ideal = {
    .name = "ideal",
    .nkernels = FPEG_POLY_NKERNELS,
    .kernels = fpeg_poly_kernels,
    .variant = fpeg_poly_variant,
    .load = fpeg_poly_load,
    .fire = ideal_fire,
    .pressures = fpeg_poly_pressures,
};
