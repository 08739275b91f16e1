/* The realgas model (MODEL.md "Models" 4): a fixed trapped mass m_g per
 * cylinder with its temperature as a state, reversible adiabatic
 * compression and expansion cv(T) dT = -(R T / V) dV, p = m_g R T / V, cp(T)
 * of dry air from the NASA TM-4513 polynomials (src/thermo_air.c).  A firing
 * adds Q at constant volume (u(T+) = u(T-) + Q/m_g); scavenging at BDC
 * returns a cylinder to the fresh-charge isentrope through (p0, T0, V0),
 * s0(T) - R ln T + R ln V = const.
 *
 * Two variants, one kernel each: cv(T) (the model), and constant
 * cv = R / (gamma - 1) (`gamma_model: constant`), which must reproduce otto.
 * The rhs is rational in T apart from the cv(T) polynomial: no
 * transcendental call in the inner loop. */
#include <math.h>

#include "engine/kernel.h"
#include "fpeg/thermo.h"

/* Coefficient rows: m_g R / A, and the constant cv (0 for cv(T)). */
enum { RG_BGAS, RG_CVC };
/* Lane scalars: the trapped mass per cylinder [kg], the scavenging energy
 * booked at the start of the current cycle [J]. */
enum { RG_MG, RG_DU_START };
enum { RG_NASA, RG_CONSTANT };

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
        double pl = L->mp[RG_BGAS][l] * tl * il;                               \
        double pr = L->mp[RG_BGAS][l] * tr * ir;                               \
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

#define RG_CV_NASA(T)     fpeg_air_cv_inline(T)
#define RG_CV_CONSTANT(T) ((void)(T), L->mp[RG_CVC][l])
RG_RHS(rg_rhs_nasa, RG_CV_NASA)
RG_RHS(rg_rhs_constant, RG_CV_CONSTANT)

FPEG_KERNEL(rg_nasa, rg_st, RG_STATE, rg_rhs_nasa)
FPEG_KERNEL(rg_constant, rg_st, RG_STATE, rg_rhs_constant)

static const fpeg_kernel rg_kernels[] = {
    [RG_NASA] = FPEG_KERNEL_ENTRY(rg_nasa),
    [RG_CONSTANT] = FPEG_KERNEL_ENTRY(rg_constant),
};

static int rg_variant(const fpeg_params *p, const fpeg_derived *d,
                      const fpeg_integrator *in)
{
    (void)p, (void)d;
    return in->gamma_constant ? RG_CONSTANT : RG_NASA;
}

static fpeg_status rg_load(fpeg_lanes *L, int l)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    c->md[RG_MG] = c->d.m_air;
    L->mp[RG_BGAS][l] = c->md[RG_MG] * FPEG_R_AIR / c->d.area;
    L->mp[RG_CVC][l] = L->variant == RG_CONSTANT
                           ? FPEG_R_AIR / (c->p.gamma - 1.0)
                           : 0.0;
    return FPEG_STATUS_OK;
}

static void rg_idle(fpeg_lanes *L, int l)
{
    L->y[Y_gl][l] = L->y[Y_gr][l] = 300.0;
}

static int constant_cv(const fpeg_lanes *L, int l)
{
    return L->mp[RG_CVC][l] > 0.0;
}

/* Temperature of the fresh charge compressed isentropically to length len. */
static int isentrope_temp(const fpeg_lanes *L, int l, double len, double *T)
{
    double t0 = L->ctl[l].p.T_intake, ls = L->ls[l];
    if (constant_cv(L, l)) {
        *T = t0 * pow(ls / len, FPEG_R_AIR / L->mp[RG_CVC][l]);
        return 0;
    }
    return fpeg_air_solve_isentrope(t0, ls, len, T);
}

static double air_u(const fpeg_lanes *L, int l, double T)
{
    return constant_cv(L, l) ? L->mp[RG_CVC][l] * T : fpeg_air_u(T);
}

static fpeg_status rg_start(fpeg_lanes *L, int l, double *y)
{
    double x = y[Y_x];
    if (isentrope_temp(L, l, L->ls[l] + x, &y[Y_gl]) ||
        isentrope_temp(L, l, L->ls[l] - x, &y[Y_gr]))
        return FPEG_STATUS_OUT_OF_RANGE;
    return FPEG_STATUS_OK;
}

/* At a turning point in state y, the cylinder on `side` fires: tb is its
 * temperature on the fresh-charge isentrope (it is there up to integration
 * error), tf the other cylinder's after scavenging, and *du the internal
 * energy the scavenging removes plus the (integration-error sized) change
 * of the fired one's when it is set back onto the exact isentrope. */
static int rg_scavenge(const fpeg_lanes *L, int l, const double *y, int side,
                       double *tb, double *tf, double *du)
{
    double x = y[Y_x], ls = L->ls[l], mg = L->ctl[l].md[RG_MG];
    double lt = side > 0 ? ls - x : ls + x; /* fired cylinder's length */
    double lo = side > 0 ? ls + x : ls - x; /* the other one's */
    if (isentrope_temp(L, l, lt, tb) || isentrope_temp(L, l, lo, tf))
        return -1;
    double to = side > 0 ? y[Y_gl] : y[Y_gr];
    double tnow = side > 0 ? y[Y_gr] : y[Y_gl];
    *du = mg * (air_u(L, l, to) - air_u(L, l, *tf)) +
          mg * (air_u(L, l, tnow) - air_u(L, l, *tb));
    return 0;
}

static fpeg_status rg_fire(fpeg_lanes *L, int l, double *y, int side,
                           int burn)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double mg = c->md[RG_MG], q = c->p.q_comb;
    double tb, tf, du;
    (void)burn;
    if (rg_scavenge(L, l, y, side, &tb, &tf, &du))
        return FPEG_STATUS_OUT_OF_RANGE;
    double tp;
    if (constant_cv(L, l))
        tp = tb + q / (mg * L->mp[RG_CVC][l]);
    else if (fpeg_air_solve_u(tb, q / mg, &tp))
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

static void rg_pressures(const fpeg_lanes *L, int l, const double *y,
                         double *pl, double *pr)
{
    double x = y[Y_x], ls = L->ls[l];
    *pl = L->mp[RG_BGAS][l] * y[Y_gl] / (ls + x);
    *pr = L->mp[RG_BGAS][l] * y[Y_gr] / (ls - x);
}

/* A cycle's scavenging energy counts the left cylinder's exhaust at the
 * turning point that ends it (the gas of this cycle), not at the one that
 * started it: so a cycle started from a restart (Steffensen/secant), whose
 * cylinders were set onto the isentrope, books its own exhaust too. */
static void rg_cycle_outputs(const fpeg_lanes *L, int l, const double *y,
                             double period, fpeg_result *r)
{
    const fpeg_lane_ctl *c = &L->ctl[l];
    double tb, tf, du;
    if (rg_scavenge(L, l, y, +1, &tb, &tf, &du) == 0)
        r->u_scav += du - c->md[RG_DU_START];
    r->v[FPEG_OUT_T_max] = c->tmax;
    r->v[FPEG_OUT_gamma_eff] = (y[Y_gm] - c->y_start[Y_gm]) / period;
}

static const int rg_outputs[] = {FPEG_OUT_T_max, FPEG_OUT_gamma_eff, -1};

const fpeg_model_type fpeg_model_realgas = {
    .name = "realgas",
    .own_outputs = rg_outputs,
    .nkernels = 2,
    .kernels = rg_kernels,
    .variant = rg_variant,
    .load = rg_load,
    .idle = rg_idle,
    .start = rg_start,
    .fire = rg_fire,
    .pressures = rg_pressures,
    .cycle_outputs = rg_cycle_outputs,
};
