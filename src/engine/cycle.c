/* Turning points and the limit cycle.
 *
 * At a turning point the model fires one cylinder and scavenges the other
 * (its fire hook); at a right turning point a cycle ends: its outputs are
 * measured, convergence tested, the step size fixed after the first cycle,
 * and the limit cycle accelerated.  For the gas models the state at a right
 * turning point is determined by x alone (v = 0, the right cylinder fires,
 * the left is scavenged), so the limit cycle is the fixed point of a
 * one-dimensional return map P: x_r -> x_r', found by the secant method on
 * P(z) - z (with plain iterates it is Steffensen's method, Aitken's
 * delta-squared process; Henrici, Elements of Numerical Analysis, 1964,
 * section 4.5). */
#define _DEFAULT_SOURCE

#include <math.h>
#include <string.h>

#include "engine/lanes.h"

/* Fires the cylinder on `side` at the turning point in state y (the model's
 * hook) and books its peak pressure. */
static fpeg_status fire(fpeg_lanes *L, int l, double *y, int side)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    if (!L->type->fire)
        return FPEG_STATUS_OK;
    /* The paper's Eq. 4-5 (test only): combustion in the compressing
     * cylinder, i.e. the one whose term switches on is the far one. */
    int burn = (L->diag & FPEG_DIAG_PAPER_SIGN) ? -side : side;
    fpeg_status st = L->type->fire(L, l, y, side, burn);
    if (st != FPEG_STATUS_OK)
        return st;
    double pl, pr;
    L->type->pressures(L, l, y, &pl, &pr);
    double pfired = burn > 0 ? pr : pl;
    if (pfired > c->pmax)
        c->pmax = pfired;
    if (pfired > c->pk[burn > 0])
        c->pk[burn > 0] = pfired;
    return FPEG_STATUS_OK;
}

fpeg_status fpeg_cycle_restart(fpeg_lanes *L, int l, double x)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double y[NY];
    fpeg_lane_get(L, l, y, NULL);
    y[Y_x] = x;
    y[Y_v] = 0.0;
    if (L->type->start) {
        fpeg_status st = L->type->start(L, l, y);
        if (st != FPEG_STATUS_OK)
            return st;
    }
    fpeg_status st = fire(L, l, y, +1);
    if (st != FPEG_STATUS_OK)
        return st;
    fpeg_lane_put(L, l, y);
    memcpy(c->y_start, y, sizeof y);
    c->s_start = L->s[l];
    c->t_start = y[Y_t];
    c->segment = 0;
    c->stable = 0;
    L->nhalf[l] = 0.0;
    c->vmax = 0.0;
    c->vk[0] = c->vk[1] = 0.0;
    c->seen_left = 0;
    L->tlast[l] = y[Y_t];
    double a = L->k1[Y_v][l];
    c->dir = a < 0.0 ? -1 : +1;
    L->dirv[l] = c->dir;
    if (a == 0.0)
        return FPEG_STATUS_STALLED;
    return FPEG_STATUS_OK;
}

/* The outputs that follow from a cycle's primitives (f, the turning points,
 * the energies): one place, for measured and interpolated cycles alike. */
static void derive_outputs(fpeg_result *r, double ls, double q_comb,
                           double period)
{
    double f = r->v[FPEG_OUT_f];
    double xr = r->v[FPEG_OUT_x_tdc_r], xl = r->v[FPEG_OUT_x_tdc_l];
    r->v[FPEG_OUT_amplitude] = 0.5 * (xr - xl);
    r->v[FPEG_OUT_cr_eff] = ls / (ls - xr);
    r->v[FPEG_OUT_gap] = ls - fmax(xr, -xl);
    r->v[FPEG_OUT_power] = r->e_load / period;
    r->v[FPEG_OUT_efficiency] = r->v[FPEG_OUT_power] / (2.0 * f * q_comb);
}

/* The common outputs of the cycle that just ended at a right turning point
 * (state y), then the model's own. */
static void cycle_outputs(fpeg_lanes *L, int l, const double *y, double xr,
                          double ttp, fpeg_result *r)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    const double *y1 = c->y_start;
    double period = ttp - c->t_start;
    r->v[FPEG_OUT_f] = 1.0 / period;
    r->v[FPEG_OUT_x_tdc_r] = xr;
    r->v[FPEG_OUT_x_tdc_l] = c->x_left;
    r->v[FPEG_OUT_p_max] = c->pmax;
    r->v[FPEG_OUT_v_max] = c->vmax;
    r->e_load = y[Y_el] - y1[Y_el];
    r->e_visc = y[Y_ev] - y1[Y_ev];
    r->w_gas = y[Y_wg] - y1[Y_wg];
    r->q_added = c->q_added;
    r->u_scav = c->u_scav;
    derive_outputs(r, L->ls[l], c->p.q_comb, period);
    r->v[FPEG_OUT_cycles] = c->cycles;
    r->v[FPEG_OUT_t_conv] = ttp;
    if (L->type->cycle_outputs)
        L->type->cycle_outputs(L, l, y, period, r);
}

static int rel_close(double a, double b, double scale, double tol)
{
    return fabs(a - b) <= tol * scale;
}

/* The step for the rest of the case, from the first cycle's s-length. */
static void fix_step(fpeg_lanes *L, int l, double xr, double xl,
                     double s_cycle)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double ls = L->ls[l];
    double mult = 1.0;
    if (L->in.adapt_steps && !fpeg_lanes_closed_form(L)) {
        /* The error at a fixed step count grows with the achieved
         * compression (bench/RESULTS.md, accuracy study): more steps for a
         * sharper pressure peak. */
        double cr = ls / (ls - fmax(xr, -xl));
        mult = fmax(1.0, sqrt(cr / FPEG_ADAPT_CR));
        /* and with heavy damping, where most of a cycle is a slow creep
         * into the turning point (error x50 past zeta 1) */
        if (c->d.zeta > FPEG_ADAPT_ZETA)
            mult = fmax(mult, 1.0 + FPEG_ADAPT_ZETA_SLOPE *
                                        (c->d.zeta - FPEG_ADAPT_ZETA));
        mult = fmin(FPEG_ADAPT_MAX, mult);
    }
    c->h_fixed =
        fpeg_lane_damping_cap(&c->p, s_cycle / (fpeg_lanes_steps(L) * mult));
    L->h[l] = c->h_fixed;
}

/* The limit cycle of a one-dimensional return map P: x_r -> x_r' is the
 * root of F(z) = P(z) - z.  Every cycle that starts at z samples F(z); the
 * secant through the last two samples (superlinear, order 1.618; with three
 * iterates of a plain iteration it is Aitken's delta-squared, i.e.
 * Steffensen's method) gives the next start.  The secant's slope estimates
 * the map's contraction r = P'(z) = 1 + F'(z); the jump is taken only for a
 * contraction (|r| < FPEG_SECANT_MAX_R: an unstable fixed point is never
 * sought) that lands inside the cylinder, else the iteration continues
 * plainly from P(z).  Returns 1 when it restarted the lane (*st: a status
 * that ends the case, or OK). */
#define FPEG_SECANT_MAX_R 0.95
/* The first jump (one sample, slope from the damping ratio) is taken only
 * for a defect below this fraction of the turning point. */
#define FPEG_SECANT_FIRST 0.1

/* The contraction over one period of a linear oscillator with damping ratio
 * zeta (the return map's slope before two samples give it); 0 past zeta 1. */
static double damping_contraction(double zeta)
{
    return zeta < 1.0 ? exp(-2.0 * M_PI * zeta / sqrt(1.0 - zeta * zeta)) : 0.0;
}

static int secant(fpeg_lanes *L, int l, double *y, double z, double fz,
                  double xl, fpeg_status *st)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double ls = L->ls[l];
    double zp = c->zp, fp = c->fp;
    int have = c->have_sample;
    *st = FPEG_STATUS_OK;
    c->zp = z;
    c->fp = fz;
    c->have_sample = 1;
    double r;
    if (!have) {
        /* One sample: the contraction of a linear oscillator with this
         * damping ratio over one period stands in for the slope, once the
         * defect is small (far out, a transient is no linear decay). */
        if (!(c->d.zeta < 1.0) || !(fabs(fz) <= FPEG_SECANT_FIRST * fabs(z)))
            return 0;
        r = damping_contraction(c->d.zeta);
    } else if (z == zp || fz == fp) {
        return 0;
    } else {
        r = 1.0 + (fz - fp) / (z - zp);
    }
    double slope = r - 1.0;
    if (!(fabs(r) < FPEG_SECANT_MAX_R))
        return 0;
    double zs = z - fz / slope, pz = z + fz;
    /* inside the cylinder, and within a factor 2 of the natural iterate
     * (a trust region: the secant of a strongly curved map can overshoot
     * into a collapse) */
    if (!(isfinite(zs) && zs < ls - c->p.min_clearance && zs > -ls && zs > xl &&
          zs > 0.5 * pz && zs < 2.0 * pz))
        return 0;
    fpeg_lane_put(L, l, y);
    *st = fpeg_cycle_restart(L, l, zs);
    return 1;
}

/* The contraction r = P'(z) of the return map: from the last two samples,
 * else that of a linear oscillator with the engine's damping ratio; |r| is
 * capped at FPEG_SECANT_MAX_R. */
static double map_contraction(const fpeg_lane_ctl *c, double z, double fz)
{
    double r = damping_contraction(c->d.zeta);
    if (c->have_sample && z != c->zp && fz != c->fp)
        r = 1.0 + (fz - c->fp) / (z - c->zp);
    if (!(fabs(r) <= FPEG_SECANT_MAX_R))
        r = FPEG_SECANT_MAX_R;
    return r;
}

/* The limit cycle's outputs from the last two cycles, when both ran on the
 * final step: every output is a smooth function of the cycle's start z, so
 * the secant's root z* = z - F(z) / slope carries them by linear
 * interpolation, with an error of the order of |F(z) F(zp)| (the product
 * of the two defects) times the outputs' curvature in z.  The outputs vary
 * on the scale of the amplitude, or of the gap near a head (scale), so the
 * product is held below rtol scale^2 (1 - |r|), for a contracting map.  1
 * when *r was replaced. */
static int interpolate(const fpeg_lane_ctl *c, double z, double fz,
                       double scale, double contr, double tol, fpeg_result *r)
{
    if (!(c->have_sample && c->prev_fixed) || z == c->zp || fz == c->fp)
        return 0;
    double slope = (fz - c->fp) / (z - c->zp);
    if (!(fabs(1.0 + slope) < FPEG_SECANT_MAX_R))
        return 0;
    if (!(fabs(fz * c->fp) <= tol * scale * scale * contr))
        return 0;
    double ls = c->p.stroke;
    /* z* = z + w (z - zp).  Only outputs smooth in z are carried: p_max and
     * v_max are maxima of the two halves of a nearly symmetric cycle, with a
     * kink where the larger half changes side, so each half's peak is
     * carried and the larger taken; the gap, power and efficiency follow
     * from the carried turning points and energies. */
    double w = -fz / slope / (z - c->zp);
    const fpeg_result *p = &c->res_p;
    double pk[2], vk[2];
    for (int s = 0; s < 2; s++) {
        pk[s] = c->pk[s] + w * (c->pk[s] - c->pk_p[s]);
        vk[s] = c->vk[s] + w * (c->vk[s] - c->vk_p[s]);
    }
    r->v[FPEG_OUT_p_max] = fmax(pk[0], pk[1]);
    r->v[FPEG_OUT_v_max] = fmax(vk[0], vk[1]);
    for (int k = 0; k < FPEG_OUT_COUNT; k++) {
        /* every output is carried (the energy outputs too) but the counts,
         * the peaks (maxima over the two halves: the per-half ones above;
         * T_max and i_peak keep the last cycle's) and those derive_outputs
         * computes from the carried primitives below */
        if (k == FPEG_OUT_cycles || k == FPEG_OUT_t_conv ||
            k == FPEG_OUT_p_max || k == FPEG_OUT_v_max ||
            k == FPEG_OUT_T_max || k == FPEG_OUT_i_peak)
            continue;
        r->v[k] += w * (r->v[k] - p->v[k]);
    }
    r->w_gas += w * (r->w_gas - p->w_gas);
    r->e_load += w * (r->e_load - p->e_load);
    r->e_visc += w * (r->e_visc - p->e_visc);
    r->q_added += w * (r->q_added - p->q_added);
    r->u_scav += w * (r->u_scav - p->u_scav);
    derive_outputs(r, ls, c->p.q_comb, 1.0 / r->v[FPEG_OUT_f]);
    return 1;
}

/* A cycle begins at the right turning point in state y (time ttp): the
 * right cylinder fires. */
static void begin_cycle(fpeg_lanes *L, int l, double *y, double ttp,
                        fpeg_status *st)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    c->s_start = L->s[l];
    c->t_start = ttp;
    c->seen_left = 0;
    *st = fire(L, l, y, +1);
    fpeg_lane_put(L, l, y);
    memcpy(c->y_start, y, sizeof c->y_start);
}

/* A right turning point: the cycle has ended.  Measure it, test
 * convergence, fix the step, accelerate, fire. */
static void cycle_end(fpeg_lanes *L, int l, double *y, double xr, double ttp)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    int closed = fpeg_lanes_closed_form(L);
    double ls = L->ls[l];
    c->cycles++;
    c->segment++;
    fpeg_result r = c->res;
    if (!closed)
        cycle_outputs(L, l, y, xr, ttp, &r);
    double period = ttp - c->t_start;
    double s_cycle = L->s[l] - c->s_start;
    double xl = c->x_left;
    double tol = L->in.rtol;
    double amp = 0.5 * (xr - xl);
    /* With the return map accelerated, a cycle on the final step whose end
     * repeats its start within rtol is the limit cycle (the state at a right
     * turning point is a function of x alone, so period and left turning
     * point repeat too).  Otherwise (no acceleration, or no such map) the
     * period and both turning points must agree over consecutive cycles. */
    int use_map = L->in.accelerate && fpeg_lanes_split(L) && !closed &&
                  !(fpeg_lanes_flags(L) & FPEG_MT_NO_RETURN_MAP);
    double z = c->y_start[Y_x], fz = xr - z;
    if (!(amp > FPEG_MIN_AMPLITUDE * ls)) {
        /* an amplitude that has collapsed is no limit cycle, however
         * steady (docs/numerics.md, statuses) */
        fpeg_lane_put(L, l, y);
        fpeg_lane_finish(L, l, FPEG_STATUS_STALLED);
        return;
    }
    if (use_map) {
        /* The defect F(z) of a cycle on the final step is held against the
         * scale the outputs vary on (the amplitude, or the gap near a head)
         * times 1 - |r|: the distance to the fixed point is |F| / (1 - r),
         * and a lightly damped cycle's power is sensitive to its closure in
         * proportion. */
        double scale = fmin(fmin(amp, r.v[FPEG_OUT_gap]), ls);
        double contr = 1.0 - fabs(map_contraction(c, z, fz));
        if (c->fixed_cycle &&
            (fabs(fz) <= tol * scale * contr ||
             interpolate(c, z, fz, scale, contr, tol, &r)))
            c->stable = FPEG_STABLE_CYCLES;
    } else if (c->segment >= 2 &&
               rel_close(period, c->prev_period, period, tol) &&
               rel_close(xr, c->prev_xr, ls, tol) &&
               rel_close(xl, c->prev_xl, ls, tol)) {
        c->stable++;
    } else {
        c->stable = 0;
    }
    c->prev_period = period;
    c->prev_xr = xr;
    c->prev_xl = xl;
    if (c->stable >= FPEG_STABLE_CYCLES) {
        fpeg_lane_put(L, l, y);
        if (!closed)
            c->res = r;
        fpeg_lane_finish(L, l, FPEG_STATUS_OK);
        return;
    }
    if (c->cycles >= L->in.max_cycles) {
        fpeg_lane_put(L, l, y);
        fpeg_lane_finish(L, l, FPEG_STATUS_NOT_CONVERGED);
        return;
    }
    /* The first cycle sets the step for the rest of the case, so the
     * return map stays one map. */
    if (c->h_fixed == 0.0)
        fix_step(L, l, xr, xl, s_cycle);
    /* the next cycle's peaks and energy bookkeeping start afresh */
    c->pmax = 0.0;
    c->tmax = 0.0;
    c->q_added = c->u_scav = 0.0;
    fpeg_status st = FPEG_STATUS_OK;
    c->prev_fixed = c->fixed_cycle;
    c->res_p = r;
    for (int s = 0; s < 2; s++) {
        c->pk_p[s] = c->pk[s];
        c->vk_p[s] = c->vk[s];
        c->pk[s] = c->vk[s] = 0.0;
    }
    c->fixed_cycle = 1;
    int restarted = use_map && secant(L, l, y, z, fz, xl, &st);
    if (!restarted)
        begin_cycle(L, l, y, ttp, &st);
    if (st != FPEG_STATUS_OK) {
        fpeg_lane_finish(L, l, st);
        return;
    }
    c->vmax = 0.0;
}

void fpeg_cycle_turning_point(fpeg_lanes *L, int l, double *y, double xtp,
                              double ttp)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    int side = c->dir; /* moving right: the right turning point */
    double ls = L->ls[l];
    if (fpeg_lanes_split(L))
        y[Y_v] = 0.0;
    if (L->nhalf[l] < FPEG_MIN_HALF_STEPS && c->cycles > 0) {
        fpeg_lane_put(L, l, y);
        fpeg_lane_finish(L, l, FPEG_STATUS_STALLED);
        return;
    }
    if (!fpeg_lanes_closed_form(L)) {
        double gap = ls - side * xtp;
        if (gap < c->p.min_clearance || c->colliding) {
            fpeg_lane_put(L, l, y);
            c->res.v[FPEG_OUT_gap] = gap;
            c->res.v[FPEG_OUT_x_tdc_r] = side > 0 ? xtp : NAN;
            c->res.v[FPEG_OUT_x_tdc_l] = side < 0 ? xtp : NAN;
            fpeg_lane_finish(L, l, FPEG_STATUS_COLLISION);
            return;
        }
    }
    if (side > 0 && !c->seen_left && !fpeg_lanes_closed_form(L)) {
        /* A start that first swings right (x0 left of its equilibrium)
         * reaches a right turning point before any left one: that half
         * swing is no cycle, the first one begins here. */
        fpeg_status st;
        c->pmax = c->tmax = 0.0;
        c->pk[0] = c->pk[1] = 0.0;
        c->q_added = c->u_scav = 0.0;
        begin_cycle(L, l, y, ttp, &st);
        if (st != FPEG_STATUS_OK) {
            fpeg_lane_finish(L, l, st);
            return;
        }
        c->vmax = 0.0;
        c->vk[0] = c->vk[1] = 0.0;
    } else if (side < 0) {
        c->x_left = xtp;
        c->seen_left = 1;
        fpeg_status st = fire(L, l, y, -1);
        fpeg_lane_put(L, l, y);
        if (st != FPEG_STATUS_OK) {
            fpeg_lane_finish(L, l, st);
            return;
        }
    } else {
        cycle_end(L, l, y, xtp, ttp);
        if (c->finished)
            return;
    }
    c->dir = -side;
    L->dirv[l] = c->dir;
    L->nhalf[l] = 0.0;
    L->tlast[l] = L->y[Y_t][l];
}
