/* The linear model (MODEL.md "Models" 1; the paper's Eq. 7-9): the rod as a
 * linear oscillator m x'' + c x' + k x = F0 sin(w t), the Taylor expansion
 * of both cylinders' pressures about x = 0 and the first Fourier harmonic of
 * the firing wave.  Its answer is the harmonic-balance steady state in closed
 * form; the transient from rest is integrated only for traces (Fig. 4). */
#define _DEFAULT_SOURCE

#include <math.h>

#include "engine/kernel.h"
#include "vmath.h"

/* Coefficient rows: stiffness, forcing amplitude, forcing frequency. */
enum { LIN_K, LIN_F0, LIN_W };

#define LINEAR_STATE(X) FPEG_ROD_STATE(X)
FPEG_STATE(linear_st, LINEAR_STATE)

FPEG_INLINE linear_st linear_rhs(const fpeg_lanes *L, int l, linear_st y)
{
    double g = fpeg_time_g(L, l, y.x);
    double f = L->mp[LIN_F0][l] * sin(L->mp[LIN_W][l] * y.t) -
               L->mp[LIN_K][l] * y.x;
    linear_st d;
    FPEG_ROD_RHS(d, L, l, y, f, g);
    return d;
}

FPEG_KERNEL(linear, linear_st, LINEAR_STATE, linear_rhs)
static const fpeg_kernel linear_kernel = FPEG_KERNEL_ENTRY(linear);

static fpeg_status linear_load(fpeg_lanes *L, int l)
{
    const fpeg_derived *d = &L->ctl[l].d;
    L->mp[LIN_K][l] = d->k;
    L->mp[LIN_F0][l] = d->f0;
    L->mp[LIN_W][l] = 2.0 * M_PI * d->f_drive;
    return FPEG_STATUS_OK;
}

static void linear_pressures(const fpeg_lanes *L, int l, const double *y,
                             double *pl, double *pr)
{
    (void)L, (void)l, (void)y;
    *pl = *pr = NAN;
}

/* The closed-form steady state (MODEL.md).  The transient from rest starts
 * at an amplitude of order X and decays as exp(-zeta w_n t): it is below
 * rtol X after t_conv = ln(1/rtol) / (zeta w_n). */
static fpeg_status linear_closed_form(const fpeg_lanes *L, int l,
                                      fpeg_result *r)
{
    const fpeg_lane_ctl *c = &L->ctl[l];
    const fpeg_derived *d = &c->d;
    double X = d->x_lin, w = 2.0 * M_PI * d->f_drive, ls = c->p.stroke;
    r->v[FPEG_OUT_f] = d->f_drive;
    r->v[FPEG_OUT_x_tdc_r] = X;
    r->v[FPEG_OUT_x_tdc_l] = -X;
    r->v[FPEG_OUT_amplitude] = X;
    r->v[FPEG_OUT_cr_eff] = ls / (ls - X);
    r->v[FPEG_OUT_gap] = ls - X;
    r->v[FPEG_OUT_p_max] = NAN;
    r->v[FPEG_OUT_v_max] = w * X;
    r->v[FPEG_OUT_power] = 0.5 * c->p.load * w * w * X * X;
    r->v[FPEG_OUT_efficiency] =
        r->v[FPEG_OUT_power] / (2.0 * d->f_drive * c->p.q_comb);
    r->w_gas = 0.0;
    r->e_load = r->e_visc = NAN;
    r->q_added = r->u_scav = NAN;
    double wn = 2.0 * M_PI * d->f_n;
    double tc = log(1.0 / L->in.rtol) / (d->zeta * wn);
    r->v[FPEG_OUT_t_conv] = tc;
    r->v[FPEG_OUT_cycles] = ceil(tc * d->f_drive);
    return r->v[FPEG_OUT_gap] >= c->p.min_clearance ? FPEG_STATUS_OK
                                                     : FPEG_STATUS_COLLISION;
}

const fpeg_model_type fpeg_model_linear = {
    .name = "linear",
    .flags = FPEG_MT_CLOSED_FORM,
    .own_outputs = NULL,
    .nkernels = 1,
    .kernels = &linear_kernel,
    .load = linear_load,
    .pressures = linear_pressures,
    .closed_form = linear_closed_form,
};
