/* Private: the loss sub-models of the temperature-state gas (MODEL.md
 * "Losses and the generator circuit"): combustion instant | wiebe, wall
 * heat none | hohenberg | constant, Coulomb friction, generator damper |
 * circuit.  With any of them on, each cylinder's charge obeys
 *
 *   m_g cv(T) dT/dt = Qdot_comb - Qdot_wall - p dV/dt,  p = m_g R T / V,
 *
 * with cv constant (otto) or cv(T) (realgas).
 *
 * A model composes them at compile time: FPEG_LOSS_KERNELS(prefix, CV)
 * instantiates one vectorised step per combination of the switches that
 * change the code (wiebe or not, hohenberg or not, a coil current or not:
 * FPEG_LOSS_NVARIANTS), each the one right-hand side FPEG_LOSS_RHS built
 * from the small pure functions of sub_wiebe.h, sub_heat.h,
 * sub_friction.h and sub_circuit.h.  The switches that cost nothing are
 * run-time coefficients of the lane: friction (f_coulomb = 0 adds -0 to the
 * force), heat none vs constant (h = 0), the circuit without inductance
 * (the damper c_mag = k_e^2 / R, shared out in the outputs).  The hooks
 * (losses.c) do the events and bookkeeping.
 *
 * Rows: TGAS_BGAS, TGAS_CVC (tgas.h), then LOSS_QB (Wiebe rate prefactor
 * per unit mass, its sign the burning side: > 0 right), LOSS_WS, LOSS_WM
 * (Wiebe time scale and m), LOSS_HT, LOSS_TW, LOSS_RB (wall coefficient,
 * temperature, half the bore), LOSS_FC (Coulomb force), LOSS_A1, LOSS_A2
 * (coil).  State rows: Y_gl, Y_gr temperatures, Y_gm int gamma dt, Y_u0
 * wall heat [J], Y_u1 Coulomb friction work [J], Y_u2 q = k_e i [N], Y_u3
 * int q^2 dt, Y_u4 the burn clock tau [s].  (Every coefficient is a row:
 * a read from the lane's parameters would be a gather that stops the
 * vectoriser.) */
#ifndef FPEG_MODELS_LOSSES_H
#define FPEG_MODELS_LOSSES_H

#include "engine/kernel.h"
#include "models/sub_circuit.h"
#include "models/sub_friction.h"
#include "models/sub_heat.h"
#include "models/sub_wiebe.h"
#include "models/tgas.h"

enum {
    LOSS_QB = TGAS_NROWS,
    LOSS_WS,
    LOSS_WM,
    LOSS_HT,
    LOSS_TW,
    LOSS_RB,
    LOSS_FC,
    LOSS_A1,
    LOSS_A2,
    LOSS_NROWS
};
_Static_assert(LOSS_NROWS <= FPEG_MP_MAX, "loss rows exceed FPEG_MP_MAX");

/* Lane scalars after the gas's: the burning side (+1, -1, 0 none), the
 * step outside burns, turning points since the last spark. */
enum { LOSS_BSIDE = TGAS_NMD, LOSS_HBASE, LOSS_NOSPARK, LOSS_NMD };
/* Turning points in a row without a spark that mean the engine has stopped
 * firing (both cylinders misfire): stalled, even where a hot wall keeps
 * the rod swinging. */
#define FPEG_LOSS_MISFIRE_STALL 3
/* Steps at least per burn duration, per step of the cycle (3/16: 48 at the
 * default 256 steps per cycle): a burn shorter than the cycle's step would
 * be sampled, not integrated (its heat then is not Q).  Scaled with the
 * cycle's steps so that the method's order shows in a step study. */
#define FPEG_LOSS_BURN_STEPS 0.1875
_Static_assert(LOSS_NMD <= FPEG_MD_MAX, "loss scalars exceed FPEG_MD_MAX");

/* Kernel variants per cv form: bit 2 wiebe, bit 1 hohenberg, bit 0 coil. */
#define FPEG_LOSS_NVARIANTS 8

#define FPEG_LOSS_STATE(X)                                                     \
    FPEG_ROD_STATE(X) X(gm) X(gl) X(gr) X(u0) X(u1) X(u2) X(u3) X(u4)
FPEG_STATE(fpeg_loss_st, FPEG_LOSS_STATE)

/* cv forms: of the polynomials, or the lane's constant. */
#define FPEG_LOSS_CV_NASA(T)     fpeg_air_cv_inline(T)
#define FPEG_LOSS_CV_CONSTANT(T) ((void)(T), L->mp[TGAS_CVC][l])

/* The right-hand side for cv form CV and the switches WIEBE, HOH, COIL
 * (0 or 1, compile-time constants). */
#define FPEG_LOSS_RHS(NAME, CV, WIEBE, HOH, COIL)                              \
    FPEG_INLINE fpeg_loss_st NAME(const fpeg_lanes *L, int l, fpeg_loss_st y)  \
    {                                                                          \
        double x = y.x, v = y.v;                                               \
        double g = fpeg_time_g(L, l, x);                                       \
        double lenl = L->ls[l] + x, lenr = L->ls[l] - x;                       \
        double il = 1.0 / lenl, ir = 1.0 / lenr;                               \
        double tl = y.gl, tr = y.gr;                                           \
        double cvl = CV(tl), cvr = CV(tr);                                     \
        double bg = L->mp[TGAS_BGAS][l];                                       \
        double f = L->area[l] * (bg * tl * il - bg * tr * ir);                 \
        double ql = 0.0, qr = 0.0, wl, wr;                                     \
        if (WIEBE) {                                                           \
            double qb =                                                        \
                L->mp[LOSS_QB][l] *                                            \
                fpeg_wiebe_shape(L->mp[LOSS_WS][l], L->mp[LOSS_WM][l], y.u4);  \
            qr = qb > 0.0 ? qb : 0.0;                                          \
            ql = qb < 0.0 ? -qb : 0.0;                                         \
        }                                                                      \
        double rb = L->mp[LOSS_RB][l], tw = L->mp[LOSS_TW][l];                 \
        double ht = L->mp[LOSS_HT][l];                                         \
        if (HOH) {                                                             \
            double lnw = fpeg_heat_speed_log(v);                               \
            wl = fpeg_heat_hohenberg(ht, rb, tw, lenl, tl, lnw);               \
            wr = fpeg_heat_hohenberg(ht, rb, tw, lenr, tr, lnw);               \
        } else {                                                               \
            wl = fpeg_heat_constant(ht, rb, tw, lenl, tl);                     \
            wr = fpeg_heat_constant(ht, rb, tw, lenr, tr);                     \
        }                                                                      \
        double dir = L->dirv[l], fc = L->mp[LOSS_FC][l];                       \
        double fx = fpeg_friction_force(fc, dir);                              \
        if (COIL)                                                              \
            fx -= y.u2;                                                        \
        fpeg_loss_st d;                                                        \
        FPEG_ROD_RHS_X(d, L, l, y, f, fx, g);                                  \
        d.gm = g * (1.0 + 0.5 * FPEG_R_AIR * (1.0 / cvl + 1.0 / cvr));         \
        d.gl = g * ((ql - wl) - FPEG_R_AIR * tl * v * il) / cvl;               \
        d.gr = g * ((qr - wr) + FPEG_R_AIR * tr * v * ir) / cvr;               \
        d.u0 = g * (bg * L->area[l] / FPEG_R_AIR) * (wl + wr);                 \
        d.u1 = g * fpeg_friction_power(fc, dir, v);                            \
        d.u2 = COIL ? g * fpeg_circuit_rate(L->mp[LOSS_A1][l],                 \
                                            L->mp[LOSS_A2][l], v, y.u2)        \
                    : 0.0;                                                     \
        d.u3 = COIL ? g * y.u2 * y.u2 : 0.0;                                   \
        d.u4 = WIEBE ? g : 0.0;                                                \
        return d;                                                              \
    }

#define FPEG_LOSS_KERNEL_(NAME, CV, WIEBE, HOH, COIL)                          \
    FPEG_LOSS_RHS(NAME##_rhs, CV, WIEBE, HOH, COIL)                            \
    FPEG_KERNEL(NAME, fpeg_loss_st, FPEG_LOSS_STATE, NAME##_rhs)

/* The FPEG_LOSS_NVARIANTS kernels of cv form CV, named P_<bits>. */
#define FPEG_LOSS_KERNELS(P, CV)                                               \
    FPEG_LOSS_KERNEL_(P##_0, CV, 0, 0, 0)                                      \
    FPEG_LOSS_KERNEL_(P##_1, CV, 0, 0, 1)                                      \
    FPEG_LOSS_KERNEL_(P##_2, CV, 0, 1, 0)                                      \
    FPEG_LOSS_KERNEL_(P##_3, CV, 0, 1, 1)                                      \
    FPEG_LOSS_KERNEL_(P##_4, CV, 1, 0, 0)                                      \
    FPEG_LOSS_KERNEL_(P##_5, CV, 1, 0, 1)                                      \
    FPEG_LOSS_KERNEL_(P##_6, CV, 1, 1, 0)                                      \
    FPEG_LOSS_KERNEL_(P##_7, CV, 1, 1, 1)

/* Their fpeg_kernel entries, in variant order (the state at a turning
 * point is not a function of x alone: no return map). */
#define FPEG_LOSS_ENTRY_(NAME)                                                 \
    FPEG_KERNEL_ENTRY_F(NAME, FPEG_MT_NO_RETURN_MAP, 1.0)
#define FPEG_LOSS_ENTRIES(P)                                                   \
    FPEG_LOSS_ENTRY_(P##_0), FPEG_LOSS_ENTRY_(P##_1), FPEG_LOSS_ENTRY_(P##_2), \
        FPEG_LOSS_ENTRY_(P##_3), FPEG_LOSS_ENTRY_(P##_4),                      \
        FPEG_LOSS_ENTRY_(P##_5), FPEG_LOSS_ENTRY_(P##_6),                      \
        FPEG_LOSS_ENTRY_(P##_7)

/* losses.c: the hooks a model with loss kernels forwards to. */

/* Whether any sub-model is on (else the model runs its own kernel). */
int fpeg_losses_on(const fpeg_params *p);
/* The case's kernel among FPEG_LOSS_KERNELS (0 .. FPEG_LOSS_NVARIANTS-1),
 * or -1 when every sub-model is off. */
int fpeg_losses_variant(const fpeg_params *p);
/* Checks of a resolved case beyond fpeg_params_resolve. */
int fpeg_losses_check(const fpeg_params *p, char *err, size_t errlen);
/* The check of a model without sub-models (linear, ideal): -1 when one is
 * on, so such a case ends invalid in a batch too. */
int fpeg_losses_refuse(const fpeg_params *p, char *err, size_t errlen);
/* Lane l's rows for its case; call after fpeg_tgas_load. */
fpeg_status fpeg_losses_load(fpeg_lanes *L, int l);
/* After fpeg_tgas_start: no current, the first burn in the right
 * cylinder from t = 0 (wiebe). */
fpeg_status fpeg_losses_start(fpeg_lanes *L, int l, double *y);
/* A turning point toward `side`: an instant firing, or a burn cut off at
 * its BDC, a late spark, a misfire (wiebe); the other cylinder is
 * scavenged; the rod sticks when the gas cannot beat friction. */
fpeg_status fpeg_losses_fire(fpeg_lanes *L, int l, double *y, int side);
/* The armed event: a spark (position) or the end of a burn (time). */
fpeg_status fpeg_losses_event(fpeg_lanes *L, int l, double *y);
/* The loss outputs of the cycle that ended in y (after
 * fpeg_energy_outputs). */
void fpeg_losses_outputs(const fpeg_lanes *L, int l, const double *y,
                         double period, fpeg_result *r);
/* The energy outputs every gas model reports, from r's energy bookkeeping
 * (w_gas, e_visc, q_added, u_scav) over a cycle of length period and heat
 * q per firing: p_indicated, p_exhaust (internal energy removed at
 * scavenging plus the heat never released), p_friction, eta_indicated,
 * burn_fraction; p_wall and p_copper 0, the current NAN. */
void fpeg_energy_outputs(fpeg_result *r, double period, double q);

#endif
