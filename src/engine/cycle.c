/* Turning points and the limit cycle.
 *
 * At a turning point the model fires one cylinder and scavenges the other
 * (its fire hook); at a right turning point a cycle ends: its outputs are
 * measured, convergence tested, the step size fixed after the first cycle,
 * and the limit cycle accelerated.  For the gas models the state at a right
 * turning point is determined by x alone (v = 0, the right cylinder fires,
 * the left is scavenged), so the limit cycle is the fixed point of a
 * one-dimensional return map P: x_r -> x_r'.  Steffensen's method (Aitken's
 * delta-squared process on successive iterates; Henrici, Elements of
 * Numerical Analysis, 1964, section 4.5) converges to it quadratically. */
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
    int burn = L->in.paper_sign ? -side : side;
    fpeg_status st = L->type->fire(L, l, y, side, burn);
    if (st != FPEG_STATUS_OK)
        return st;
    double pl, pr;
    L->type->pressures(L, l, y, &pl, &pr);
    double pfired = burn > 0 ? pr : pl;
    if (pfired > c->pmax)
        c->pmax = pfired;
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
    c->steps_half = 0;
    c->vmax = 0.0;
    L->tlast[l] = y[Y_t];
    double a = L->k1[Y_v][l];
    c->dir = a < 0.0 ? -1 : +1;
    L->dirv[l] = c->dir;
    if (a == 0.0)
        return FPEG_STATUS_STALLED;
    return FPEG_STATUS_OK;
}

/* The common outputs of the cycle that just ended at a right turning point
 * (state y), then the model's own. */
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
    r->e_load = y[Y_el] - y1[Y_el];
    r->e_visc = y[Y_ev] - y1[Y_ev];
    r->w_gas = y[Y_wg] - y1[Y_wg];
    r->q_added = c->q_added;
    r->u_scav = c->u_scav;
    r->v[FPEG_OUT_power] = r->e_load / period;
    r->v[FPEG_OUT_efficiency] = r->v[FPEG_OUT_power] / (2.0 * f * c->p.q_comb);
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
    c->nz = 0;
}

/* Steffensen on the return map: records the iterate xr and, once the
 * iteration converges geometrically, restarts the lane at Aitken's
 * extrapolation.  Returns 1 when it restarted (or ended the case: *st). */
static int accelerate(fpeg_lanes *L, int l, double *y, double xr, double xl,
                      fpeg_status *st)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double ls = L->ls[l], tol = L->in.rtol;
    *st = FPEG_STATUS_OK;
    if (c->nz == 4) {
        memmove(c->z, c->z + 1, 3 * sizeof c->z[0]);
        c->nz = 3;
    }
    c->z[c->nz++] = xr;
    if (c->nz < 4)
        return 0;
    /* Aitken's extrapolation is safe only once the iteration converges
     * geometrically: two successive contraction ratios must agree (far from
     * the cycle the map is strongly curved and a jump could land
     * anywhere). */
    double z1 = c->z[1], z2 = c->z[2], z3 = c->z[3];
    double d10 = z1 - c->z[0], d21 = z2 - z1, d32 = z3 - z2;
    double r1 = d10 != 0.0 ? d21 / d10 : 0.0;
    double r2 = d21 != 0.0 ? d32 / d21 : 0.0;
    double den = d32 - d21;
    if (!(den != 0.0 && fabs(d32) > 10.0 * tol * ls && fabs(r2) < 0.95 &&
          fabs(r1 - r2) <= 0.1 * fabs(r2)))
        return 0;
    double zs = z3 - d32 * d32 / den;
    if (!(isfinite(zs) && zs < ls - c->p.min_clearance && zs > -ls && zs > xl))
        return 0;
    fpeg_lane_put(L, l, y);
    *st = fpeg_cycle_restart(L, l, zs);
    c->z[0] = zs;
    c->nz = 1;
    return 1;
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
        fpeg_lane_put(L, l, y);
        if (!closed)
            c->res = r;
        fpeg_lane_finish(L, l, FPEG_STATUS_OK);
        return;
    }
    if (!(amp > FPEG_MIN_AMPLITUDE * ls)) {
        fpeg_lane_put(L, l, y);
        fpeg_lane_finish(L, l, FPEG_STATUS_STALLED);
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
    int restarted = 0;
    if (L->in.accelerate && L->in.split && !closed && c->segment >= 1 &&
        !(fpeg_lanes_flags(L) & FPEG_MT_NO_RETURN_MAP))
        restarted = accelerate(L, l, y, xr, xl, &st);
    if (!restarted) {
        c->s_start = L->s[l];
        c->t_start = ttp;
        st = fire(L, l, y, +1);
        fpeg_lane_put(L, l, y);
        memcpy(c->y_start, y, sizeof c->y_start);
    }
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
    if (L->in.split)
        y[Y_v] = 0.0;
    if (c->steps_half < FPEG_MIN_HALF_STEPS && c->cycles > 0) {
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
    if (side < 0) {
        c->x_left = xtp;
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
    c->steps_half = 0;
    L->tlast[l] = L->y[Y_t][l];
}
