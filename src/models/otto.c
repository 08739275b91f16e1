/* The otto model (MODEL.md "Models" 3, energy-consistent): the heat Q of
 * each firing is released at constant volume at the actual TDC volume V_t
 * of that cycle,
 *
 *   p = p0 (V0/V)^gamma + s (gamma - 1) Q V_t^(gamma-1) / V^gamma,
 *
 * so every firing adds exactly Q and the limit cycle is self-limiting.  It
 * equals ideal when V_t = Vc.  With a loss sub-model on (losses.h) the
 * case runs the constant-cv gas with temperature as state instead
 * (cv = R / (gamma - 1)), through one of the loss kernels. */
#include <math.h>

#include "models/losses.h"
#include "models/polytropic.h"

/* (gamma - 1) Q V_t^(gamma-1) / V^gamma = (V0/V)^gamma coef with
 * coef = (gamma - 1) Q L_t^(gamma-1) / (A Ls^gamma), L_t the fired
 * cylinder's length. */
static int otto_losses(const fpeg_lanes *L)
{
    return L->variant >= FPEG_POLY_NKERNELS;
}

static int otto_variant(const fpeg_params *p, const fpeg_derived *d,
                        const fpeg_integrator *in)
{
    int lv = fpeg_losses_variant(p);
    return lv < 0 ? fpeg_poly_variant(p, d, in) : FPEG_POLY_NKERNELS + lv;
}

static fpeg_status otto_load(fpeg_lanes *L, int l)
{
    if (!otto_losses(L))
        return fpeg_poly_load(L, l);
    fpeg_tgas_load(L, l, FPEG_R_AIR / (L->ctl[l].p.gamma - 1.0));
    return fpeg_losses_load(L, l);
}

static fpeg_status otto_start(fpeg_lanes *L, int l, double *y)
{
    if (!otto_losses(L))
        return FPEG_STATUS_OK;
    fpeg_status st = fpeg_tgas_start(L, l, y);
    return st != FPEG_STATUS_OK ? st : fpeg_losses_start(L, l, y);
}

static void otto_pressures(const fpeg_lanes *L, int l, const double *y,
                           double *pl, double *pr)
{
    if (otto_losses(L))
        fpeg_tgas_pressures(L, l, y, pl, pr);
    else
        fpeg_poly_pressures(L, l, y, pl, pr);
}

/* The polytropic gas books no internal energy: a cycle's heat not turned
 * into work leaves with the exhaust (first law, exact for the adiabats). */
static void otto_cycle_outputs(const fpeg_lanes *L, int l, const double *y,
                               double period, fpeg_result *r)
{
    if (!otto_losses(L))
        r->u_scav = r->q_added - r->w_gas;
    fpeg_energy_outputs(r, period, L->ctl[l].p.q_comb);
    if (otto_losses(L))
        fpeg_losses_outputs(L, l, y, period, r);
}

static fpeg_status otto_fire(fpeg_lanes *L, int l, double *y, int side,
                             int burn)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    if (otto_losses(L))
        return fpeg_losses_fire(L, l, y, side);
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
    .nkernels = FPEG_POLY_NKERNELS_LOSSES,
    .kernels = fpeg_poly_kernels,
    .variant = otto_variant,
    .check = fpeg_losses_check,
    .load = otto_load,
    .start = otto_start,
    .fire = otto_fire,
    .event = fpeg_losses_event,
    .pressures = otto_pressures,
    .cycle_outputs = otto_cycle_outputs,
};
