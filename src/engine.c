/* The lane engine: fixed-step classical RK4 (Kutta 1901) over FPEG_LANES
 * cases side by side in structure-of-arrays layout, with the firing events
 * located inside the step so the method keeps its fourth order.
 *
 * Method (see docs/numerics.md):
 * - The state is y = (x, v, t, quadratures..., gas temperatures) and is
 *   integrated in a transformed time s with dt/ds = g(x) = 1 - (x/Ls)^2
 *   (Sundman-type transformation): a fixed step in s is short where a piston
 *   is near its head and the pressure peaks.  g = 1 for the linear model or
 *   when the transformation is off.
 * - The right-hand side is discontinuous at a turning point (v = 0), where a
 *   cylinder fires.  A step whose end velocity has left the direction of
 *   travel contains one; its position is found by a Newton iteration on the
 *   velocity of an RK4 sub-step of length theta*h from the step start (first
 *   guess from the cubic Hermite interpolant), the state is set to that
 *   sub-step, the firing state switched, and the step grid restarts there.
 * - Every turning point determines the whole state (gas models), so the
 *   limit cycle is the fixed point of a one-dimensional return map on the
 *   right turning point; Steffensen's method (Aitken's delta-squared applied
 *   to successive iterates) converges to it quadratically.
 *
 * The vector loop (rk4_lanes) is the only code that knows the layout; the
 * scalar event code handles one lane at a time and never stalls the others:
 * finished lanes are frozen (h = 0) until the caller refills them. */
#define _DEFAULT_SOURCE

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine_impl.h"
#include "fail.h"
#include "fpeg/thermo.h"
#include "vmath.h"

enum {
    F_TP = 1,    /* velocity left the direction of travel: a turning point */
    F_PEAK = 2,  /* acceleration changed sign: a speed maximum */
    F_COLL = 4,  /* beyond the collision limit (or not finite) */
    F_STALL = 8, /* no turning point for too long */
    F_TIME = 16, /* time limit */
    F_NAN = 32
};

/* Number of consecutive agreeing cycles that declare the limit cycle. */
#define FPEG_STABLE_CYCLES 2
/* Below this many steps per half cycle the motion is no longer an
 * oscillation the step can resolve (chattering toward rest): stalled. */
#define FPEG_MIN_HALF_STEPS 3
/* Step-count scaling with the achieved compression ratio cr:
 * steps = steps_per_cycle * clamp(sqrt(cr / FPEG_ADAPT_CR), 1, FPEG_ADAPT_MAX),
 * at least 1 + FPEG_ADAPT_ZETA_SLOPE (zeta - FPEG_ADAPT_ZETA) when heavily
 * damped; both fitted to the accuracy study (bench/RESULTS.md). */
#define FPEG_ADAPT_CR         6.0
#define FPEG_ADAPT_ZETA       0.9
#define FPEG_ADAPT_ZETA_SLOPE 7.0
#define FPEG_ADAPT_MAX        6.0
/* Steps without a turning point, in units of steps_per_cycle, after which a
 * case is ended (stalled, or collision when it passed the limit). */
#define FPEG_MAX_HALF_STEPS 64
/* RK4's real stability limit is h lambda = 2.78; the step is kept below
 * this fraction of m / c so that heavy damping cannot blow up. */
#define FPEG_DAMPING_STEP 1.0
/* Amplitude below this fraction of the stroke: stalled. */
#define FPEG_MIN_AMPLITUDE 1e-6

/* ---------------------------------------------------------------- physics */

/* The right-hand side dy/ds of lane l.  M is a compile-time constant after
 * inlining, so each model gets its own branch-free vector loop. */
#if defined(__GNUC__)
#define FPEG_INLINE static inline __attribute__((always_inline))
#else
#define FPEG_INLINE static inline
#endif

/* The state as named scalars, passed by value, so the vectoriser keeps it
 * in registers (local arrays in a simd loop become scatter stores). */
typedef struct {
    double x, v, t, el, ev, wg, gm, tl, tr;
} fpeg_st;

FPEG_INLINE fpeg_st st_from(const double *y)
{
    fpeg_st s = {y[Y_X],  y[Y_V],  y[Y_T],  y[Y_EL], y[Y_EV],
                 y[Y_WG], y[Y_GM], y[Y_TL], y[Y_TR]};
    return s;
}

FPEG_INLINE void st_to(fpeg_st s, double *y)
{
    y[Y_X] = s.x;
    y[Y_V] = s.v;
    y[Y_T] = s.t;
    y[Y_EL] = s.el;
    y[Y_EV] = s.ev;
    y[Y_WG] = s.wg;
    y[Y_GM] = s.gm;
    y[Y_TL] = s.tl;
    y[Y_TR] = s.tr;
}

/* y + a k */
FPEG_INLINE fpeg_st st_axpy(fpeg_st y, double a, fpeg_st k)
{
    fpeg_st r = {y.x + a * k.x,   y.v + a * k.v,   y.t + a * k.t,
                 y.el + a * k.el, y.ev + a * k.ev, y.wg + a * k.wg,
                 y.gm + a * k.gm, y.tl + a * k.tl, y.tr + a * k.tr};
    return r;
}

/* The right-hand side dy/ds of lane l.  M is a compile-time constant after
 * inlining, so each model gets its own branch-free vector loop. */
FPEG_INLINE fpeg_st rhs(const fpeg_model M, const fpeg_lanes *L, int l,
                        fpeg_st y)
{
    double x = y.x, v = y.v;
    double g = 1.0 - L->ils2[l] * x * x;
    double f, gm = 0.0, dtl = 0.0, dtr = 0.0;
    if (M == FPEG_MODEL_LINEAR) {
        f = L->f0[l] * sin(L->wdrv[l] * y.t) - L->klin[l] * x;
    } else if (M == FPEG_MODEL_REALGAS) {
        double il = 1.0 / (L->ls[l] + x), ir = 1.0 / (L->ls[l] - x);
        double tl = y.tl, tr = y.tr;
        /* constant cv (test switch) or cv(T), blended without a branch */
        double wc = (double)(L->cvc[l] > 0.0);
        double cvl = wc * L->cvc[l] + (1.0 - wc) * fpeg_air_cv_inline(tl);
        double cvr = wc * L->cvc[l] + (1.0 - wc) * fpeg_air_cv_inline(tr);
        double pl = L->bgas[l] * tl * il, pr = L->bgas[l] * tr * ir;
        f = L->area[l] * (pl - pr);
        dtl = -FPEG_R_AIR * tl * v * il / cvl;
        dtr = FPEG_R_AIR * tr * v * ir / cvr;
        gm = 1.0 + 0.5 * FPEG_R_AIR * (1.0 / cvl + 1.0 / cvr);
    } else {
        /* ideal and otto: p = (V0/V)^gamma (p0 + c), c set at each firing */
        double pl = exp(L->gam[l] * (L->lnls[l] - log(L->ls[l] + x))) *
                    (L->p0[l] + L->cl[l]);
        double pr = exp(L->gam[l] * (L->lnls[l] - log(L->ls[l] - x))) *
                    (L->p0[l] + L->cr[l]);
        f = L->area[l] * (pl - pr);
    }
    double a = (f - (L->cmag[l] + L->cvis[l]) * v) * L->inv_m[l];
    fpeg_st d = {g * v,
                 g * a,
                 g,
                 g * L->cmag[l] * v * v,
                 g * L->cvis[l] * v * v,
                 g * f * v,
                 g * gm,
                 g * dtl,
                 g * dtr};
    return d;
}

/* One classical RK4 step of length h from y with k1 = f(y). */
FPEG_INLINE fpeg_st rk4_step(const fpeg_model M, const fpeg_lanes *L, int l,
                             fpeg_st y, fpeg_st k1, double h)
{
    fpeg_st k2 = rhs(M, L, l, st_axpy(y, 0.5 * h, k1));
    fpeg_st k3 = rhs(M, L, l, st_axpy(y, 0.5 * h, k2));
    fpeg_st k4 = rhs(M, L, l, st_axpy(y, h, k3));
    double h6 = h / 6.0;
    fpeg_st r = {y.x + h6 * (k1.x + 2.0 * (k2.x + k3.x) + k4.x),
                 y.v + h6 * (k1.v + 2.0 * (k2.v + k3.v) + k4.v),
                 y.t + h6 * (k1.t + 2.0 * (k2.t + k3.t) + k4.t),
                 y.el + h6 * (k1.el + 2.0 * (k2.el + k3.el) + k4.el),
                 y.ev + h6 * (k1.ev + 2.0 * (k2.ev + k3.ev) + k4.ev),
                 y.wg + h6 * (k1.wg + 2.0 * (k2.wg + k3.wg) + k4.wg),
                 y.gm + h6 * (k1.gm + 2.0 * (k2.gm + k3.gm) + k4.gm),
                 y.tl + h6 * (k1.tl + 2.0 * (k2.tl + k3.tl) + k4.tl),
                 y.tr + h6 * (k1.tr + 2.0 * (k2.tr + k3.tr) + k4.tr)};
    return r;
}

/* Cylinder pressures of lane l at state y (NAN for the linear model). */
static void pressures(const fpeg_lanes *L, int l, const double *y, double *pl,
                      double *pr)
{
    double x = y[Y_X], ls = L->ls[l];
    switch (L->model) {
    case FPEG_MODEL_LINEAR:
        *pl = *pr = NAN;
        break;
    case FPEG_MODEL_REALGAS:
        *pl = L->bgas[l] * y[Y_TL] / (ls + x);
        *pr = L->bgas[l] * y[Y_TR] / (ls - x);
        break;
    default:
        *pl = pow(ls / (ls + x), L->gam[l]) * (L->p0[l] + L->cl[l]);
        *pr = pow(ls / (ls - x), L->gam[l]) * (L->p0[l] + L->cr[l]);
        break;
    }
}

static void rhs_scalar(const fpeg_lanes *L, int l, const double *y, double *d)
{
    fpeg_st s = st_from(y), r;
    switch (L->model) {
    case FPEG_MODEL_LINEAR:
        r = rhs(FPEG_MODEL_LINEAR, L, l, s);
        break;
    case FPEG_MODEL_REALGAS:
        r = rhs(FPEG_MODEL_REALGAS, L, l, s);
        break;
    default:
        r = rhs(FPEG_MODEL_OTTO, L, l, s);
        break;
    }
    st_to(r, d);
}

/* One RK4 step of length hh from y0 (with k1 = f(y0)) for lane l, scalar:
 * the sub-steps of the event location. */
static void rk4_sub(const fpeg_lanes *L, int l, const double *y0,
                    const double *k1, double hh, double *out)
{
    fpeg_st y = st_from(y0), k = st_from(k1), r;
    switch (L->model) {
    case FPEG_MODEL_LINEAR:
        r = rk4_step(FPEG_MODEL_LINEAR, L, l, y, k, hh);
        break;
    case FPEG_MODEL_REALGAS:
        r = rk4_step(FPEG_MODEL_REALGAS, L, l, y, k, hh);
        break;
    default:
        r = rk4_step(FPEG_MODEL_OTTO, L, l, y, k, hh);
        break;
    }
    st_to(r, out);
}

/* --------------------------------------------------------- vector kernel */

#define ST_LOAD(A, l)                                                          \
    {                                                                          \
        (A)[Y_X][l], (A)[Y_V][l], (A)[Y_T][l], (A)[Y_EL][l], (A)[Y_EV][l],     \
            (A)[Y_WG][l], (A)[Y_GM][l], (A)[Y_TL][l], (A)[Y_TR][l]             \
    }
#define ST_STORE(A, l, s)                                                      \
    do {                                                                       \
        (A)[Y_X][l] = (s).x;                                                   \
        (A)[Y_V][l] = (s).v;                                                   \
        (A)[Y_T][l] = (s).t;                                                   \
        (A)[Y_EL][l] = (s).el;                                                 \
        (A)[Y_EV][l] = (s).ev;                                                 \
        (A)[Y_WG][l] = (s).wg;                                                 \
        (A)[Y_GM][l] = (s).gm;                                                 \
        (A)[Y_TL][l] = (s).tl;                                                 \
        (A)[Y_TR][l] = (s).tr;                                                 \
    } while (0)

FPEG_INLINE void rk4_lanes(fpeg_lanes *L, const fpeg_model M)
{
#pragma omp simd
    for (int l = 0; l < W; l++) {
        fpeg_st y0 = ST_LOAD(L->y, l);
        fpeg_st k1 = ST_LOAD(L->k1, l);
        ST_STORE(L->y_old, l, y0);
        ST_STORE(L->k1_old, l, k1);
        fpeg_st yn = rk4_step(M, L, l, y0, k1, L->h[l]);
        fpeg_st kn = rhs(M, L, l, yn);
        ST_STORE(L->y, l, yn);
        ST_STORE(L->k1, l, kn);
        L->s[l] += L->h[l];

        /* Flags as doubles: mixing int and double lanes defeats the
         * vectoriser on SSE/AVX2. */
        double dir = L->dirv[l];
        double fl = 0.0;
        fl += (dir * yn.v <= 0.0) ? (double)F_TP : 0.0;
        fl += ((dir * k1.v > 0.0) & (dir * kn.v <= 0.0)) ? (double)F_PEAK : 0.0;
        fl += (fabs(yn.x) < L->xlim[l]) ? 0.0 : (double)F_COLL;
        fl += (isfinite(yn.v) & isfinite(kn.v) & isfinite(yn.x))
                  ? 0.0
                  : (double)F_NAN;
        fl += (yn.t - L->tlast[l] > L->tstall[l]) ? (double)F_STALL : 0.0;
        fl += (yn.t > L->tmaxv[l]) ? (double)F_TIME : 0.0;
        L->flag[l] = fl;
    }
}

/* Each model's step is its own function so the vectoriser sees a constant
 * model; target_clones gives AVX-512, AVX2 and SSE variants in one binary. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&         \
    !defined(__SANITIZE_ADDRESS__)
#define FPEG_CLONES                                                            \
    __attribute__((                                                            \
        target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define FPEG_CLONES
#endif

FPEG_CLONES static void step_linear(fpeg_lanes *L)
{
    rk4_lanes(L, FPEG_MODEL_LINEAR);
}
FPEG_CLONES static void step_gas(fpeg_lanes *L)
{
    rk4_lanes(L, FPEG_MODEL_OTTO);
}
FPEG_CLONES static void step_realgas(fpeg_lanes *L)
{
    rk4_lanes(L, FPEG_MODEL_REALGAS);
}

/* ----------------------------------------------------------- lane set-up */

/* Stiff damping: keep h c / m within RK4's real stability region. */
static double damping_cap(const fpeg_params *p, double h)
{
    double c_tot = p->load + p->c_visc;
    return c_tot > 0.0 ? fmin(h, FPEG_DAMPING_STEP * p->mass / c_tot) : h;
}

static void lane_get(const fpeg_lanes *L, int l, double *y, double *k)
{
    for (int j = 0; j < NY; j++) {
        y[j] = L->y[j][l];
        if (k)
            k[j] = L->k1[j][l];
    }
}

static void lane_put(fpeg_lanes *L, int l, const double *y)
{
    double k[NY];
    for (int j = 0; j < NY; j++)
        L->y[j][l] = y[j];
    rhs_scalar(L, l, y, k);
    for (int j = 0; j < NY; j++)
        L->k1[j][l] = k[j];
}

static void result_nan(fpeg_result *r)
{
    for (int i = 0; i < FPEG_OUT_COUNT; i++)
        r->v[i] = NAN;
    r->w_gas = r->e_load = r->e_visc = r->q_added = r->u_scav = NAN;
}

/* Ends the case in lane l with status st; keeps the closed-form outputs. */
static void lane_finish(fpeg_lanes *L, int l, fpeg_status st)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    int linear = L->model == FPEG_MODEL_LINEAR;
    /* The linear model's answer is its closed form, status included
     * (loaded with the case); an integrated transient changes nothing. */
    if (linear && st != FPEG_STATUS_INVALID)
        st = c->lin_status;
    c->finished = 1;
    c->status = st;
    c->res.status = st;
    if (!linear && st != FPEG_STATUS_OK && st != FPEG_STATUS_INVALID) {
        c->res.v[FPEG_OUT_cycles] = c->cycles;
        /* the last state that was still finite (the step start) */
        double t = L->y[Y_T][l];
        c->res.v[FPEG_OUT_t_conv] =
            isfinite(t) && t >= L->y_old[Y_T][l] ? t : L->y_old[Y_T][l];
    }
    L->h[l] = 0.0; /* frozen until harvested */
    L->flag[l] = 0.0;
}

/* Temperature of the fresh charge compressed isentropically to length
 * ls +- x (realgas). */
static int isentrope_temp(const fpeg_lanes *L, int l, double len, double *T)
{
    const fpeg_lane_ctl *c = &L->ctl[l];
    double t0 = c->p.T_intake, ls = L->ls[l];
    if (L->cvc[l] > 0.0) {
        *T = t0 * pow(ls / len, FPEG_R_AIR / L->cvc[l]);
        return 0;
    }
    return fpeg_air_solve_isentrope(t0, ls, len, T);
}

static double air_u(const fpeg_lanes *L, int l, double T)
{
    return L->cvc[l] > 0.0 ? L->cvc[l] * T : fpeg_air_u(T);
}

/* Fires the cylinder on `side` (+1 right, -1 left) at the turning point in
 * state y and scavenges the other one.  Returns 0 or a failing status. */
static fpeg_status fire(fpeg_lanes *L, int l, double *y, int side)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double x = y[Y_X], ls = L->ls[l];
    double lt = side > 0 ? ls - x : ls + x; /* fired cylinder's length */
    double lo = side > 0 ? ls + x : ls - x; /* the other one's */
    double q = c->p.q_comb, gam = c->p.gamma;
    double coef = 0.0, pfired;
    switch (L->model) {
    case FPEG_MODEL_LINEAR:
        return FPEG_STATUS_OK;
    case FPEG_MODEL_IDEAL:
        coef = L->ctl[l].p.dp_comb * pow(c->p.clearance / ls, gam);
        break;
    case FPEG_MODEL_OTTO:
        coef =
            (gam - 1.0) * q * pow(lt, gam - 1.0) / (L->area[l] * pow(ls, gam));
        break;
    case FPEG_MODEL_REALGAS: {
        double tf, tb, to = side > 0 ? y[Y_TL] : y[Y_TR];
        /* The compressed cylinder is on the fresh-charge isentrope. */
        if (isentrope_temp(L, l, lt, &tb) || isentrope_temp(L, l, lo, &tf))
            return FPEG_STATUS_OUT_OF_RANGE;
        double tp;
        if (L->cvc[l] > 0.0)
            tp = tb + q / (c->mg * L->cvc[l]);
        else if (fpeg_air_solve_u(tb, q / c->mg, &tp))
            return FPEG_STATUS_OUT_OF_RANGE;
        /* energy released at scavenging of the other cylinder, and the
         * (integration-error sized) change of the fired one's energy when
         * it is set back onto the exact isentrope */
        double tnow = side > 0 ? y[Y_TR] : y[Y_TL];
        c->u_scav += c->mg * (air_u(L, l, to) - air_u(L, l, tf)) +
                     c->mg * (air_u(L, l, tnow) - air_u(L, l, tb));
        c->q_added += q;
        if (side > 0) {
            y[Y_TR] = tp;
            y[Y_TL] = tf;
        } else {
            y[Y_TL] = tp;
            y[Y_TR] = tf;
        }
        if (tp > c->tmax)
            c->tmax = tp;
        break;
    }
    default:
        break;
    }
    if (L->model != FPEG_MODEL_REALGAS)
        c->q_added += q;
    if (L->in.paper_sign) {
        /* The paper's Eq. 4-5: combustion in the compressing cylinder, i.e.
         * the one that fires is the far one.  Test-only. */
        side = -side;
    }
    if (L->model != FPEG_MODEL_REALGAS) {
        if (side > 0) {
            L->cr[l] = coef;
            L->cl[l] = 0.0;
        } else {
            L->cl[l] = coef;
            L->cr[l] = 0.0;
        }
    }
    double pl, pr;
    pressures(L, l, y, &pl, &pr);
    pfired = side > 0 ? pr : pl;
    if (pfired > c->pmax)
        c->pmax = pfired;
    return FPEG_STATUS_OK;
}

/* Sets lane l to rest at x with the right cylinder firing (the start of a
 * case, and the restart of the Steffensen iteration). */
static fpeg_status restart_right(fpeg_lanes *L, int l, double x)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double y[NY];
    lane_get(L, l, y, NULL);
    y[Y_X] = x;
    y[Y_V] = 0.0;
    if (L->model == FPEG_MODEL_REALGAS) {
        double len_l = L->ls[l] + x, len_r = L->ls[l] - x;
        if (isentrope_temp(L, l, len_l, &y[Y_TL]) ||
            isentrope_temp(L, l, len_r, &y[Y_TR]))
            return FPEG_STATUS_OUT_OF_RANGE;
    }
    fpeg_status st = fire(L, l, y, +1);
    if (st != FPEG_STATUS_OK)
        return st;
    lane_put(L, l, y);
    memcpy(c->y_start, y, sizeof y);
    c->s_start = L->s[l];
    c->t_start = y[Y_T];
    c->segment = 0;
    c->stable = 0;
    c->steps_half = 0;
    c->vmax = 0.0;
    L->tlast[l] = y[Y_T];
    double a = L->k1[Y_V][l];
    c->dir = a < 0.0 ? -1 : +1;
    L->dirv[l] = c->dir;
    if (a == 0.0)
        return FPEG_STATUS_STALLED;
    return FPEG_STATUS_OK;
}

/* ----------------------------------------------------------------- events */

/* Cubic Hermite interpolant of the velocity over the step, and the root
 * theta in (0, 1] of v(theta) = 0 (or of dv/dtheta = 0 when deriv != 0). */
static double hermite_root(double v0, double d0, double v1, double d1,
                           int deriv)
{
    /* v(t) = a + b t + c t^2 + e t^3 on [0, 1] */
    double a = v0, b = d0;
    double c = 3.0 * (v1 - v0) - 2.0 * d0 - d1;
    double e = 2.0 * (v0 - v1) + d0 + d1;
    double t = deriv ? 0.5 : (v0 != v1 ? v0 / (v0 - v1) : 1.0);
    for (int it = 0; it < 30; it++) {
        double f, df;
        if (deriv) {
            f = b + t * (2.0 * c + 3.0 * e * t);
            df = 2.0 * c + 6.0 * e * t;
        } else {
            f = a + t * (b + t * (c + e * t));
            df = b + t * (2.0 * c + 3.0 * e * t);
        }
        if (df == 0.0)
            break;
        double dt = f / df;
        t -= dt;
        if (t < 0.0)
            t = 0.0;
        if (t > 1.0)
            t = 1.0;
        if (fabs(dt) < 1e-15)
            break;
    }
    return t;
}

/* Locates the turning point inside the last step of lane l: sets y to the
 * RK4 sub-step that ends where v = 0 and returns the step fraction theta.
 * In the test-only no-split mode y is the step end (the firing switches
 * there, as a plain fixed step would) and *xtp, *ttp the turning point
 * interpolated by cubic Hermite, for the measurements. */
static double locate_turning_point(const fpeg_lanes *L, int l, double *y,
                                   double *xtp, double *ttp)
{
    double y0[NY], k0[NY], k[NY];
    double h = L->h[l];
    for (int j = 0; j < NY; j++) {
        y0[j] = L->y_old[j][l];
        k0[j] = L->k1_old[j][l];
    }
    double th =
        hermite_root(y0[Y_V], h * k0[Y_V], L->y[Y_V][l], h * L->k1[Y_V][l], 0);
    if (!L->in.split) {
        double t2 = th * th, t3 = t2 * th;
        double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + th;
        double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
        lane_get(L, l, y, NULL);
        *xtp = h00 * y0[Y_X] + h10 * h * k0[Y_X] + h01 * y[Y_X] +
               h11 * h * L->k1[Y_X][l];
        *ttp = h00 * y0[Y_T] + h10 * h * k0[Y_T] + h01 * y[Y_T] +
               h11 * h * L->k1[Y_T][l];
        return 1.0;
    }
    double vscale = fabs(y0[Y_V]) + fabs(h * k0[Y_V]) + DBL_MIN;
    for (int it = 0; it < 8; it++) {
        rk4_sub(L, l, y0, k0, th * h, y);
        rhs_scalar(L, l, y, k);
        if (k[Y_V] == 0.0)
            break;
        double dth = y[Y_V] / (h * k[Y_V]);
        double nt = th - dth;
        if (nt < 0.0)
            nt = 0.5 * th;
        if (nt > 1.0)
            nt = 0.5 * (th + 1.0);
        th = nt;
        if (fabs(dth) < 4.0 * DBL_EPSILON || fabs(y[Y_V]) < 1e-15 * vscale)
            break;
    }
    rk4_sub(L, l, y0, k0, th * h, y);
    *xtp = y[Y_X];
    *ttp = y[Y_T];
    return th;
}

/* The speed maximum inside the last step (acceleration crosses zero): the
 * Hermite estimate of where, then the RK4 sub-step's velocity there. */
static void speed_peak(fpeg_lanes *L, int l)
{
    double y0[NY], k0[NY], ys[NY];
    double h = L->h[l];
    for (int j = 0; j < NY; j++) {
        y0[j] = L->y_old[j][l];
        k0[j] = L->k1_old[j][l];
    }
    /* dv/ds at both ends; the Hermite cubic's derivative root */
    double a0 = h * k0[Y_V], a1 = h * L->k1[Y_V][l];
    double th = hermite_root(y0[Y_V], a0, L->y[Y_V][l], a1, 1);
    rk4_sub(L, l, y0, k0, th * h, ys);
    double sp = fabs(ys[Y_V]);
    if (sp > L->ctl[l].vmax)
        L->ctl[l].vmax = sp;
}

/* Outputs of the cycle that just ended at a right turning point (state y). */
static void cycle_outputs(fpeg_lanes *L, int l, const double *y, double xr,
                          double ttp, fpeg_result *r)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    const double *y1 = c->y_start;
    double period = ttp - c->t_start;
    double ls = L->ls[l];
    double xl = c->x_left;
    double f = 1.0 / period;
    r->v[FPEG_OUT_f] = f;
    r->v[FPEG_OUT_x_tdc_r] = xr;
    r->v[FPEG_OUT_x_tdc_l] = xl;
    r->v[FPEG_OUT_amplitude] = 0.5 * (xr - xl);
    r->v[FPEG_OUT_cr_eff] = ls / (ls - xr);
    r->v[FPEG_OUT_gap] = ls - fmax(xr, -xl);
    r->v[FPEG_OUT_p_max] = c->pmax;
    r->v[FPEG_OUT_v_max] = c->vmax;
    r->e_load = y[Y_EL] - y1[Y_EL];
    r->e_visc = y[Y_EV] - y1[Y_EV];
    r->w_gas = y[Y_WG] - y1[Y_WG];
    r->q_added = c->q_added;
    r->u_scav = c->u_scav;
    r->v[FPEG_OUT_power] = r->e_load / period;
    r->v[FPEG_OUT_efficiency] = r->v[FPEG_OUT_power] / (2.0 * f * c->p.q_comb);
    r->v[FPEG_OUT_cycles] = c->cycles;
    r->v[FPEG_OUT_t_conv] = ttp;
    if (L->model == FPEG_MODEL_REALGAS) {
        r->v[FPEG_OUT_T_max] = c->tmax;
        r->v[FPEG_OUT_gamma_eff] = (y[Y_GM] - y1[Y_GM]) / period;
    }
}

/* Linear model: the closed-form steady state (MODEL.md), and cycles/t_conv
 * from the integrated transient. */
static void linear_outputs(fpeg_lanes *L, int l, const double *y, double ttp,
                           fpeg_result *r)
{
    fpeg_lane_ctl *c = &L->ctl[l];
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
    r->v[FPEG_OUT_cycles] = c->cycles;
    r->v[FPEG_OUT_t_conv] = ttp;
    double period = ttp - c->t_start;
    r->e_load = 0.5 * c->p.load * w * w * X * X * period;
    r->e_visc = 0.5 * c->p.c_visc * w * w * X * X * period;
    r->w_gas = y[Y_WG] - c->y_start[Y_WG];
    r->q_added = r->u_scav = NAN;
}

static int rel_close(double a, double b, double scale, double tol)
{
    return fabs(a - b) <= tol * scale;
}

/* A turning point at position xtp and time ttp has been reached; y is the
 * state where the firing switches (the turning point itself, v = 0, unless
 * the test-only no-split mode switches at the step end). */
static void turning_point(fpeg_lanes *L, int l, double *y, double xtp,
                          double ttp)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    int side = c->dir; /* moving right: the right turning point */
    double ls = L->ls[l];
    if (L->in.split)
        y[Y_V] = 0.0;
    if (c->steps_half < FPEG_MIN_HALF_STEPS && c->cycles > 0) {
        lane_put(L, l, y);
        lane_finish(L, l, FPEG_STATUS_STALLED);
        return;
    }
    if (L->model != FPEG_MODEL_LINEAR) {
        double gap = ls - side * xtp;
        if (gap < c->p.min_clearance || c->colliding) {
            lane_put(L, l, y);
            c->res.v[FPEG_OUT_gap] = gap;
            c->res.v[FPEG_OUT_x_tdc_r] = side > 0 ? xtp : NAN;
            c->res.v[FPEG_OUT_x_tdc_l] = side < 0 ? xtp : NAN;
            lane_finish(L, l, FPEG_STATUS_COLLISION);
            return;
        }
    }
    if (side < 0) {
        c->x_left = xtp;
        fpeg_status st = fire(L, l, y, -1);
        lane_put(L, l, y);
        if (st != FPEG_STATUS_OK) {
            lane_finish(L, l, st);
            return;
        }
    } else {
        /* A cycle has ended: measure it, test convergence, accelerate. */
        double xr = xtp;
        c->cycles++;
        c->segment++;
        fpeg_result r = c->res;
        if (L->model == FPEG_MODEL_LINEAR)
            linear_outputs(L, l, y, ttp, &r);
        else
            cycle_outputs(L, l, y, xr, ttp, &r);
        double period = ttp - c->t_start;
        double s_cycle = L->s[l] - c->s_start;
        double xl = c->x_left;
        double tol = L->in.rtol;
        double amp = 0.5 * (xr - xl);
        if (c->segment >= 2 && rel_close(period, c->prev_period, period, tol) &&
            rel_close(xr, c->prev_xr, ls, tol) &&
            rel_close(xl, c->prev_xl, ls, tol))
            c->stable++;
        else
            c->stable = 0;
        c->prev_period = period;
        c->prev_xr = xr;
        c->prev_xl = xl;
        if (c->stable >= FPEG_STABLE_CYCLES) {
            lane_put(L, l, y);
            if (L->model != FPEG_MODEL_LINEAR)
                c->res = r;
            lane_finish(L, l, FPEG_STATUS_OK);
            return;
        }
        if (!(amp > FPEG_MIN_AMPLITUDE * ls)) {
            lane_put(L, l, y);
            lane_finish(L, l, FPEG_STATUS_STALLED);
            return;
        }
        if (c->cycles >= L->in.max_cycles) {
            lane_put(L, l, y);
            lane_finish(L, l, FPEG_STATUS_NOT_CONVERGED);
            return;
        }
        if (c->h_fixed == 0.0) {
            /* The first cycle sets the step for the rest of the case, so
             * the return map stays one map. */
            double mult = 1.0;
            if (L->in.adapt_steps && L->model != FPEG_MODEL_LINEAR) {
                /* The error at a fixed step count grows with the achieved
                 * compression (bench/RESULTS.md, accuracy study): more
                 * steps for a sharper pressure peak. */
                double cr = ls / (ls - fmax(xr, -xl));
                mult = fmax(1.0, sqrt(cr / FPEG_ADAPT_CR));
                /* and with heavy damping, where most of a cycle is a slow
                 * creep into the turning point (error x50 past zeta 1) */
                if (c->d.zeta > FPEG_ADAPT_ZETA)
                    mult = fmax(mult, 1.0 + FPEG_ADAPT_ZETA_SLOPE *
                                                (c->d.zeta - FPEG_ADAPT_ZETA));
                mult = fmin(FPEG_ADAPT_MAX, mult);
            }
            c->h_fixed =
                damping_cap(&c->p, s_cycle / (L->in.steps_per_cycle * mult));
            L->h[l] = c->h_fixed;
            c->nz = 0;
        }
        /* the next cycle's peaks and energy bookkeeping start afresh */
        c->pmax = 0.0;
        c->tmax = 0.0;
        c->q_added = c->u_scav = 0.0;
        /* Steffensen on the return map x_r -> x_r'. */
        int restarted = 0;
        if (L->in.accelerate && L->in.split && L->model != FPEG_MODEL_LINEAR &&
            c->segment >= 1) {
            if (c->nz == 4) {
                memmove(c->z, c->z + 1, 3 * sizeof c->z[0]);
                c->nz = 3;
            }
            c->z[c->nz++] = xr;
            if (c->nz == 4) {
                /* Aitken's extrapolation is safe only once the iteration
                 * converges geometrically: two successive contraction
                 * ratios must agree (far from the cycle the map is strongly
                 * nonlinear and a jump could land anywhere). */
                double z1 = c->z[1], z2 = c->z[2], z3 = c->z[3];
                double d10 = z1 - c->z[0], d21 = z2 - z1, d32 = z3 - z2;
                double r1 = d10 != 0.0 ? d21 / d10 : 0.0;
                double r2 = d21 != 0.0 ? d32 / d21 : 0.0;
                double den = d32 - d21;
                if (den != 0.0 && fabs(d32) > 10.0 * tol * ls &&
                    fabs(r2) < 0.95 && fabs(r1 - r2) <= 0.1 * fabs(r2)) {
                    double zs = z3 - d32 * d32 / den;
                    if (isfinite(zs) && zs < ls - c->p.min_clearance &&
                        zs > -ls && zs > xl) {
                        fpeg_status st;
                        lane_put(L, l, y);
                        st = restart_right(L, l, zs);
                        if (st != FPEG_STATUS_OK) {
                            lane_finish(L, l, st);
                            return;
                        }
                        c->z[0] = zs;
                        c->nz = 1;
                        restarted = 1;
                    }
                }
            }
        }
        if (!restarted) {
            c->s_start = L->s[l];
            c->t_start = ttp;
            fpeg_status st = fire(L, l, y, +1);
            lane_put(L, l, y);
            memcpy(c->y_start, y, sizeof c->y_start);
            if (st != FPEG_STATUS_OK) {
                lane_finish(L, l, st);
                return;
            }
        }
        c->vmax = 0.0;
    }
    c->dir = -side;
    L->dirv[l] = c->dir;
    c->steps_half = 0;
    L->tlast[l] = L->y[Y_T][l];
}

static void handle_flags(fpeg_lanes *L, int l, int fl)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double y[NY];
    if (fl & F_NAN) {
        /* Find whether the rod reached the collision limit before the
         * numbers broke down: bisect for the longest finite sub-step. */
        double y0[NY], k0[NY], lo = 0.0, hi = 1.0;
        int hit = 0;
        for (int j = 0; j < NY; j++) {
            y0[j] = L->y_old[j][l];
            k0[j] = L->k1_old[j][l];
        }
        for (int it = 0; it < 40; it++) {
            double mid = 0.5 * (lo + hi);
            rk4_sub(L, l, y0, k0, mid * L->h[l], y);
            int fin = isfinite(y[Y_X]) && isfinite(y[Y_V]);
            /* a finite state past the limit but still inside the cylinder
             * is a collision; past the head it is a blown-up step */
            if (fin && fabs(y[Y_X]) >= L->xlim[l] && fabs(y[Y_X]) < L->ls[l]) {
                hit = 1;
                break;
            }
            if (fin)
                lo = mid;
            else
                hi = mid;
        }
        if (!hit && L->model != FPEG_MODEL_LINEAR &&
            fabs(y0[Y_X]) + fabs(y0[Y_V]) * L->h[l] >= L->xlim[l])
            hit = 1;
        lane_finish(L, l,
                    (hit || c->colliding) ? FPEG_STATUS_COLLISION
                                          : FPEG_STATUS_NONFINITE);
        return;
    }
    if (fl & F_PEAK)
        speed_peak(L, l);
    if (fl & F_TP) {
        double xtp, ttp;
        double th = locate_turning_point(L, l, y, &xtp, &ttp);
        if (!(isfinite(y[Y_X]) && isfinite(y[Y_V]))) {
            lane_finish(L, l, FPEG_STATUS_NONFINITE);
            return;
        }
        if (L->in.split)
            L->s[l] -= (1.0 - th) * L->h[l];
        turning_point(L, l, y, xtp, ttp);
        return;
    }
    if ((fl & F_COLL) && L->model != FPEG_MODEL_LINEAR) {
        /* Past the collision limit between turning points: the case has
         * collided, but integrate on to the turning point (while the volume
         * stays positive) so the reported gap is the closest approach. */
        if (c->colliding) {
            lane_finish(L, l, FPEG_STATUS_COLLISION);
            return;
        }
        c->colliding = 1;
        L->xlim[l] = L->ls[l];
        return;
    }
    if (fl & F_STALL) {
        lane_finish(L, l, FPEG_STATUS_STALLED);
        return;
    }
    if (fl & F_TIME) {
        lane_finish(L, l, FPEG_STATUS_NOT_CONVERGED);
        return;
    }
}

/* ------------------------------------------------------------ public API */

void fpeg_integrator_default(fpeg_integrator *in)
{
    in->steps_per_cycle = 256;
    in->rtol = 1e-10;
    in->max_cycles = 1000;
    in->t_max = 0.0;
    in->accelerate = 1;
    in->split = 1;
    in->time_transform = 1;
    in->adapt_steps = 1;
    in->paper_sign = 0;
    in->gamma_constant = 0;
}

int fpeg_integrator_check(const fpeg_integrator *in, char *err, size_t errlen)
{
    if (in->steps_per_cycle < 8 || in->steps_per_cycle > 10000000) {
        snprintf(err, errlen,
                 "steps_per_cycle must be between 8 and 10000000 (got %d)",
                 in->steps_per_cycle);
        return -1;
    }
    if (!(in->rtol > 0.0 && in->rtol < 1e-2)) {
        snprintf(err, errlen, "rtol must be in (0, 0.01) (got %s)",
                 fpeg_num(in->rtol).s);
        return -1;
    }
    if (in->max_cycles < 3) {
        snprintf(err, errlen, "max_cycles must be at least 3 (got %d)",
                 in->max_cycles);
        return -1;
    }
    if (!(in->t_max >= 0.0) || isinf(in->t_max)) {
        snprintf(err, errlen, "t_max must be finite and >= 0 (got %s)",
                 fpeg_num(in->t_max).s);
        return -1;
    }
    return 0;
}

fpeg_lanes *fpeg_lanes_create(fpeg_model model, const fpeg_integrator *in)
{
    if ((int)model < 0 || model >= FPEG_MODEL_COUNT)
        return NULL;
    fpeg_lanes *L = aligned_alloc(64, (sizeof *L + 63) / 64 * 64);
    if (!L)
        return NULL;
    memset(L, 0, sizeof *L);
    L->model = model;
    if (in)
        L->in = *in;
    else
        fpeg_integrator_default(&L->in);
    /* Idle lanes hold a harmless frozen state. */
    for (int l = 0; l < W; l++) {
        L->ls[l] = 1.0;
        L->area[l] = 1.0;
        L->inv_m[l] = 1.0;
        L->p0[l] = 1.0;
        L->gam[l] = 1.4;
        L->bgas[l] = 1.0;
        L->xlim[l] = 0.5;
        L->tstall[l] = INFINITY;
        L->tmaxv[l] = INFINITY;
        L->y[Y_TL][l] = L->y[Y_TR][l] = 300.0;
        L->dirv[l] = 1.0;
    }
    return L;
}

void fpeg_lanes_destroy(fpeg_lanes *L)
{
    free(L);
}

int fpeg_lanes_busy(const fpeg_lanes *L)
{
    int n = 0;
    for (int l = 0; l < W; l++)
        n += L->ctl[l].busy;
    return n;
}

int fpeg_lanes_load(fpeg_lanes *L, const fpeg_params *pin, int64_t tag)
{
    int l;
    for (l = 0; l < W; l++)
        if (!L->ctl[l].busy)
            break;
    if (l == W)
        return -1;
    fpeg_lane_ctl *c = &L->ctl[l];
    memset(c, 0, sizeof *c);
    c->busy = 1;
    c->tag = tag;
    c->p = *pin;
    result_nan(&c->res);
    for (int j = 0; j < NY; j++)
        L->y[j][l] = 0.0;
    char err[256];
    if (fpeg_params_resolve(&c->p, err, sizeof err) != 0) {
        lane_finish(L, l, FPEG_STATUS_INVALID);
        return l;
    }
    const fpeg_params *p = &c->p;
    fpeg_derived *d = &c->d;
    fpeg_derived_compute(p, d);
    c->res.v[FPEG_OUT_f_n] = d->f_n;
    c->res.v[FPEG_OUT_f_air] = d->f_air;
    c->res.v[FPEG_OUT_f_d] = d->f_d;
    c->res.v[FPEG_OUT_zeta] = d->zeta;
    c->res.v[FPEG_OUT_dp_comb] = p->dp_comb;
    c->res.v[FPEG_OUT_q_comb] = p->q_comb;

    L->ls[l] = p->stroke;
    L->lnls[l] = log(p->stroke);
    L->area[l] = d->area;
    L->inv_m[l] = 1.0 / p->mass;
    L->cmag[l] = p->load;
    L->cvis[l] = p->c_visc;
    L->p0[l] = p->p_intake;
    L->gam[l] = p->gamma;
    L->cl[l] = L->cr[l] = 0.0;
    L->klin[l] = d->k;
    L->f0[l] = d->f0;
    L->wdrv[l] = 2.0 * M_PI * d->f_drive;
    c->mg = d->m_air;
    L->bgas[l] = c->mg * FPEG_R_AIR / d->area;
    L->cvc[l] = L->in.gamma_constant ? FPEG_R_AIR / (p->gamma - 1.0) : 0.0;
    int linear = L->model == FPEG_MODEL_LINEAR;
    L->ils2[l] =
        (L->in.time_transform && !linear) ? 1.0 / (p->stroke * p->stroke) : 0.0;
    L->xlim[l] = linear ? INFINITY : p->stroke - p->min_clearance;
    double fref = linear ? d->f_drive : d->f_n;
    /* No turning point for this long after the last one: stalled.  Heavily
     * damped engines can still have slow limit cycles (half periods near
     * 1.6 / f_n were seen at zeta 1.4), so the window is generous. */
    double tst = 4.0 / d->f_n;
    if (d->zeta < 1.0 && isfinite(d->f_d))
        tst = fmax(tst, 4.0 / d->f_d);
    L->tstall[l] = linear ? INFINITY : tst;
    L->tmaxv[l] = L->in.t_max > 0.0 ? L->in.t_max : 2000.0 / fref;
    L->s[l] = 0.0;
    L->h[l] = 1.0 / (fref * L->in.steps_per_cycle);
    L->h[l] = damping_cap(p, L->h[l]);
    c->h_fixed = 0.0;
    if (!(isfinite(L->h[l]) && L->h[l] > 0.0)) {
        lane_finish(L, l, FPEG_STATUS_NONFINITE);
        return l;
    }

    double y[NY] = {0};
    if (linear) {
        /* Closed form (MODEL.md).  The transient from rest starts at an
         * amplitude of order X and decays as exp(-zeta w_n t): it is below
         * rtol X after t_conv = ln(1/rtol) / (zeta w_n). */
        c->t_start = 0.0;
        linear_outputs(L, l, y, NAN, &c->res);
        double wn = 2.0 * M_PI * d->f_n;
        double tc = log(1.0 / L->in.rtol) / (d->zeta * wn);
        c->res.v[FPEG_OUT_t_conv] = tc;
        c->res.v[FPEG_OUT_cycles] = ceil(tc * d->f_drive);
        c->lin_status = FPEG_STATUS_OK;
        if (!(c->res.v[FPEG_OUT_gap] >= p->min_clearance))
            c->lin_status = FPEG_STATUS_COLLISION;
        if (!L->integrate_linear) {
            lane_finish(L, l, c->lin_status);
            return l;
        }
        lane_put(L, l, y);
        memcpy(c->y_start, y, sizeof y);
        c->dir = +1;
        L->dirv[l] = 1.0;
        L->tlast[l] = 0.0;
        return l;
    }
    y[Y_TL] = y[Y_TR] = p->T_intake;
    lane_put(L, l, y);
    if (fabs(p->x0) >= L->xlim[l]) {
        c->res.v[FPEG_OUT_gap] = p->stroke - fabs(p->x0);
        lane_finish(L, l, FPEG_STATUS_COLLISION);
        return l;
    }
    fpeg_status st = restart_right(L, l, p->x0);
    if (st != FPEG_STATUS_OK)
        lane_finish(L, l, st);
    return l;
}

int fpeg_lanes_step(fpeg_lanes *L)
{
    switch (L->model) {
    case FPEG_MODEL_LINEAR:
        step_linear(L);
        break;
    case FPEG_MODEL_REALGAS:
        step_realgas(L);
        break;
    default:
        step_gas(L);
        break;
    }
    int nfin = 0;
    for (int l = 0; l < W; l++) {
        fpeg_lane_ctl *c = &L->ctl[l];
        if (!c->busy || c->finished) {
            nfin += c->busy && c->finished;
            continue;
        }
        c->steps_half++;
        if (c->colliding) {
            /* A rod that reaches the head still moving approaches it only
             * asymptotically in s (dt/ds -> 0): at g < 1e-9 it is there. */
            double x = L->y[Y_X][l], ls = L->ls[l];
            if (L->ils2[l] > 0.0 && 1.0 - L->ils2[l] * x * x < 1e-9) {
                c->res.v[FPEG_OUT_gap] = ls - fabs(x);
                lane_finish(L, l, FPEG_STATUS_COLLISION);
                nfin++;
                continue;
            }
        }
        if (c->steps_half > FPEG_MAX_HALF_STEPS * L->in.steps_per_cycle) {
            /* No turning point for far longer than any cycle takes: the
             * motion has stopped resolving (time frozen near a head, or a
             * creep toward rest).  A guard, so no case can spin forever. */
            lane_finish(L, l,
                        c->colliding ? FPEG_STATUS_COLLISION
                                     : FPEG_STATUS_STALLED);
            nfin++;
            continue;
        }
        if (L->flag[l] != 0.0)
            handle_flags(L, l, (int)L->flag[l]);
        nfin += c->finished;
    }
    return nfin;
}

int fpeg_lanes_harvest(fpeg_lanes *L, int64_t *tag, fpeg_result *r)
{
    for (int l = 0; l < W; l++) {
        fpeg_lane_ctl *c = &L->ctl[l];
        if (c->busy && c->finished) {
            if (tag)
                *tag = c->tag;
            if (r)
                *r = c->res;
            c->busy = 0;
            c->finished = 0;
            L->h[l] = 0.0;
            return l;
        }
    }
    return -1;
}

void fpeg_lanes_probe(const fpeg_lanes *L, int lane, double out[5])
{
    double y[NY];
    lane_get(L, lane, y, NULL);
    out[0] = y[Y_T];
    out[1] = y[Y_X];
    out[2] = y[Y_V];
    pressures(L, lane, y, &out[3], &out[4]);
}

fpeg_status fpeg_run_case_traced(fpeg_model model, const fpeg_integrator *in,
                                 const fpeg_params *p, fpeg_result *r,
                                 fpeg_trace_fn fn, void *user)
{
    fpeg_lanes *L = fpeg_lanes_create(model, in);
    if (!L) {
        result_nan(r);
        r->status = FPEG_STATUS_INVALID;
        return r->status;
    }
    /* The linear model's outputs are closed forms; its transient is only
     * integrated when someone watches it (the paper's Fig. 4). */
    L->integrate_linear = fn != NULL;
    int l = fpeg_lanes_load(L, p, 0);
    double row[5];
    if (fn && !L->ctl[l].finished) {
        fpeg_lanes_probe(L, l, row);
        fn(user, row);
    }
    while (!L->ctl[l].finished) {
        fpeg_lanes_step(L);
        if (fn) {
            fpeg_lanes_probe(L, l, row);
            if (fn(user, row) != 0)
                break;
        }
    }
    if (!L->ctl[l].finished)
        lane_finish(L, l, FPEG_STATUS_NOT_CONVERGED);
    fpeg_lanes_harvest(L, NULL, r);
    fpeg_lanes_destroy(L);
    return r->status;
}

fpeg_status fpeg_run_case(fpeg_model model, const fpeg_integrator *in,
                          const fpeg_params *p, fpeg_result *r)
{
    return fpeg_run_case_traced(model, in, p, r, NULL, NULL);
}
