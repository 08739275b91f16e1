/* The realgas model (MODEL.md "Models" 4): a fixed trapped mass m_g per
 * cylinder with its temperature as a state, reversible adiabatic
 * compression and expansion cv(T) dT = -(R T / V) dV, p = m_g R T / V, cp(T)
 * of dry air from the NASA TM-4513 polynomials (src/thermo_air.c).  A firing
 * adds Q at constant volume (u(T+) = u(T-) + Q/m_g); scavenging at BDC
 * returns a cylinder to the fresh-charge isentrope through (p0, T0, V0),
 * s0(T) - R ln T + R ln V = const.  The gas itself is tgas.h.
 *
 * Two variants, one kernel each: cv(T) (the model), and constant
 * cv = R / (gamma - 1) (`gamma_model: constant`), which must reproduce otto.
 * The rhs is rational in T apart from the cv(T) polynomial: no
 * transcendental call in the inner loop.  With a loss sub-model on
 * (losses.h) the case runs one of the loss kernels of its cv form instead. */
#include <math.h>

#include "engine/kernel.h"
#include "fpeg/thermo.h"
#include "models/losses.h"
#include "models/tgas.h"

/* Lane scalars after the gas's: the scavenging energy booked at the start
 * of the current cycle [J] (loss-free variants). */
enum { RG_DU_START = TGAS_NMD };
_Static_assert(RG_DU_START < FPEG_MD_MAX, "realgas scalars");

enum {
    RG_NASA,
    RG_CONSTANT,
    RG_LOSS_NASA,                                          /* + loss variant */
    RG_LOSS_CONSTANT = RG_LOSS_NASA + FPEG_LOSS_NVARIANTS, /* + loss variant */
    RG_NVARIANTS = RG_LOSS_CONSTANT + FPEG_LOSS_NVARIANTS
};

#define RG_STATE(X) FPEG_ROD_STATE(X) X(gm) X(gl) X(gr)
FPEG_STATE(rg_st, RG_STATE)

/* cv of each cylinder: from the polynomials or the constant. */
#define RG_RHS(NAME, CV)                                                       \
    FPEG_INLINE rg_st NAME(const fpeg_lanes *L, int l, rg_st y)                \
    {                                                                          \
        double x = y.x, v = y.v;                                               \
        double g = fpeg_time_g(L, l, x);                                       \
        double il = 1.0 / (L->ls[l] + x), ir = 1.0 / (L->ls[l] - x);           \
        double tl = y.gl, tr = y.gr;                                           \
        double cvl = CV(tl), cvr = CV(tr);                                     \
        double pl = L->mp[TGAS_BGAS][l] * tl * il;                             \
        double pr = L->mp[TGAS_BGAS][l] * tr * ir;                             \
        double f = L->area[l] * (pl - pr);                                     \
        double dtl = -FPEG_R_AIR * tl * v * il / cvl;                          \
        double dtr = FPEG_R_AIR * tr * v * ir / cvr;                           \
        double gm = 1.0 + 0.5 * FPEG_R_AIR * (1.0 / cvl + 1.0 / cvr);          \
        rg_st d;                                                               \
        FPEG_ROD_RHS(d, L, l, y, f, g);                                        \
        d.gm = g * gm;                                                         \
        d.gl = g * dtl;                                                        \
        d.gr = g * dtr;                                                        \
        return d;                                                              \
    }

RG_RHS(rg_rhs_nasa, FPEG_LOSS_CV_NASA)
RG_RHS(rg_rhs_constant, FPEG_LOSS_CV_CONSTANT)

FPEG_KERNEL(rg_nasa, rg_st, RG_STATE, rg_rhs_nasa)
FPEG_KERNEL(rg_constant, rg_st, RG_STATE, rg_rhs_constant)
FPEG_LOSS_KERNELS(rg_loss_nasa, FPEG_LOSS_CV_NASA)
FPEG_LOSS_KERNELS(rg_loss_constant, FPEG_LOSS_CV_CONSTANT)

static const fpeg_kernel rg_kernels[RG_NVARIANTS] = {
    [RG_NASA] = FPEG_KERNEL_ENTRY(rg_nasa),
    [RG_CONSTANT] = FPEG_KERNEL_ENTRY(rg_constant),
    FPEG_LOSS_ENTRIES(rg_loss_nasa),
    FPEG_LOSS_ENTRIES(rg_loss_constant),
};

static int rg_variant(const fpeg_params *p, const fpeg_derived *d,
                      const fpeg_integrator *in)
{
    (void)d, (void)in;
    int lv = fpeg_losses_variant(p);
    int cst = p->gamma_model == FPEG_GAMMA_MODEL_CONSTANT;
    if (lv < 0)
        return cst ? RG_CONSTANT : RG_NASA;
    return (cst ? RG_LOSS_CONSTANT : RG_LOSS_NASA) + lv;
}

static int rg_losses(const fpeg_lanes *L)
{
    return L->variant >= RG_LOSS_NASA;
}

static fpeg_status rg_load(fpeg_lanes *L, int l)
{
    int constant = L->variant == RG_CONSTANT || L->variant >= RG_LOSS_CONSTANT;
    fpeg_tgas_load(L, l,
                   constant ? FPEG_R_AIR / (L->ctl[l].p.gamma - 1.0) : 0.0);
    return rg_losses(L) ? fpeg_losses_load(L, l) : FPEG_STATUS_OK;
}

static void rg_idle(fpeg_lanes *L, int l)
{
    L->y[Y_gl][l] = L->y[Y_gr][l] = 300.0;
}

static fpeg_status rg_start(fpeg_lanes *L, int l, double *y)
{
    fpeg_status st = fpeg_tgas_start(L, l, y);
    if (st == FPEG_STATUS_OK && rg_losses(L))
        st = fpeg_losses_start(L, l, y);
    return st;
}

/* At a turning point in state y, the cylinder on `side` fires: tb is its
 * temperature on the fresh-charge isentrope (it is there up to integration
 * error), tf the other cylinder's after scavenging, and *du the internal
 * energy the scavenging removes plus the (integration-error sized) change
 * of the fired one's when it is set back onto the exact isentrope. */
static int rg_scavenge(const fpeg_lanes *L, int l, const double *y, int side,
                       double *tb, double *tf, double *du)
{
    double x = y[Y_x], ls = L->ls[l], mg = L->ctl[l].md[TGAS_MG];
    double lt = side > 0 ? ls - x : ls + x; /* fired cylinder's length */
    double lo = side > 0 ? ls + x : ls - x; /* the other one's */
    if (fpeg_tgas_isentrope(L, l, lt, tb) || fpeg_tgas_isentrope(L, l, lo, tf))
        return -1;
    double to = side > 0 ? y[Y_gl] : y[Y_gr];
    double tnow = side > 0 ? y[Y_gr] : y[Y_gl];
    *du = mg * (fpeg_tgas_u(L, l, to) - fpeg_tgas_u(L, l, *tf)) +
          mg * (fpeg_tgas_u(L, l, tnow) - fpeg_tgas_u(L, l, *tb));
    return 0;
}

static fpeg_status rg_fire(fpeg_lanes *L, int l, double *y, int side,
                           int burn)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    (void)burn;
    if (rg_losses(L))
        return fpeg_losses_fire(L, l, y, side);
    double mg = c->md[TGAS_MG], q = c->p.q_comb;
    double tb, tf, du;
    if (rg_scavenge(L, l, y, side, &tb, &tf, &du))
        return FPEG_STATUS_OUT_OF_RANGE;
    double tp;
    if (fpeg_tgas_heat(L, l, tb, q, mg, &tp))
        return FPEG_STATUS_OUT_OF_RANGE;
    c->u_scav += du;
    if (side > 0)
        c->md[RG_DU_START] = du; /* booked at the start of a cycle */
    c->q_added += q;
    if (side > 0) {
        y[Y_gr] = tp;
        y[Y_gl] = tf;
    } else {
        y[Y_gl] = tp;
        y[Y_gr] = tf;
    }
    if (tp > c->tmax)
        c->tmax = tp;
    return FPEG_STATUS_OK;
}

/* A cycle's scavenging energy counts the left cylinder's exhaust at the
 * turning point that ends it (the gas of this cycle), not at the one that
 * started it: so a cycle started from a restart (Steffensen/secant), whose
 * cylinders were set onto the isentrope, books its own exhaust too.  (The
 * loss variants never restart: they book at the start, which at a
 * converged cycle is the same.) */
static void rg_cycle_outputs(const fpeg_lanes *L, int l, const double *y,
                             double period, fpeg_result *r)
{
    const fpeg_lane_ctl *c = &L->ctl[l];
    double tb, tf, du;
    if (!rg_losses(L) && rg_scavenge(L, l, y, +1, &tb, &tf, &du) == 0)
        r->u_scav += du - c->md[RG_DU_START];
    r->v[FPEG_OUT_T_max] = c->tmax;
    r->v[FPEG_OUT_gamma_eff] = (y[Y_gm] - c->y_start[Y_gm]) / period;
    fpeg_energy_outputs(r, period, c->p.q_comb);
    if (rg_losses(L))
        fpeg_losses_outputs(L, l, y, period, r);
}

static const int rg_outputs[] = {FPEG_OUT_T_max, FPEG_OUT_gamma_eff, -1};

const fpeg_model_type fpeg_model_realgas = {
    .name = "realgas",
    .own_outputs = rg_outputs,
    .nkernels = RG_NVARIANTS,
    .kernels = rg_kernels,
    .variant = rg_variant,
    .check = fpeg_losses_check,
    .load = rg_load,
    .idle = rg_idle,
    .start = rg_start,
    .fire = rg_fire,
    .event = fpeg_losses_event,
    .pressures = fpeg_tgas_pressures,
    .cycle_outputs = rg_cycle_outputs,
};
