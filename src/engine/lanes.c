/* The lane engine: FPEG_LANES cases side by side in structure-of-arrays
 * layout, stepped by the model's vectorised RK4 kernel (kernel.h), with the
 * events the kernel flags handled one lane at a time in scalar code that
 * never stalls the others: a finished lane is frozen (h = 0) until the
 * caller harvests it and loads the next case.
 *
 * This file: lane set-up, loading, stepping, harvesting, and the reaction
 * to the kernel's event flags (collisions, stalls, time limits, breakdowns).
 * Method: docs/numerics.md. */
#define _DEFAULT_SOURCE

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "engine/kernel.h"
#include "engine/lanes.h"

/* ------------------------------------------------------------ lane state */

double fpeg_lane_damping_cap(const fpeg_params *p, double h)
{
    double c_tot = p->load + p->c_visc;
    return c_tot > 0.0 ? fmin(h, FPEG_DAMPING_STEP * p->mass / c_tot) : h;
}

void fpeg_lane_get(const fpeg_lanes *L, int l, double *y, double *k)
{
    for (int j = 0; j < NY; j++) {
        y[j] = L->y[j][l];
        if (k)
            k[j] = L->k1[j][l];
    }
}

void fpeg_lane_get_old(const fpeg_lanes *L, int l, double *y0, double *k0)
{
    for (int j = 0; j < NY; j++) {
        y0[j] = L->y_old[j][l];
        k0[j] = L->k1_old[j][l];
    }
}

void fpeg_lane_put(fpeg_lanes *L, int l, const double *y)
{
    double k[NY];
    for (int j = 0; j < NY; j++)
        L->y[j][l] = y[j];
    L->kern->rhs(L, l, y, k);
    for (int j = 0; j < NY; j++)
        L->k1[j][l] = k[j];
}

void fpeg_lane_finish(fpeg_lanes *L, int l, fpeg_status st)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    int closed = fpeg_lanes_closed_form(L);
    /* A closed-form model's answer is its closed form, status included
     * (set at load); an integrated transient changes nothing. */
    if (closed && st != FPEG_STATUS_INVALID)
        st = c->closed_status;
    if (!c->finished)
        L->nwait++;
    c->finished = 1;
    L->active[l] = 0.0;
    c->status = st;
    c->res.status = st;
    if (!closed && st != FPEG_STATUS_OK && st != FPEG_STATUS_INVALID) {
        c->res.v[FPEG_OUT_cycles] = c->cycles;
        /* the last state that was still finite (the step start) */
        double t = L->y[Y_t][l];
        c->res.v[FPEG_OUT_t_conv] =
            isfinite(t) && t >= L->y_old[Y_t][l] ? t : L->y_old[Y_t][l];
    }
    L->h[l] = 0.0; /* frozen until harvested */
    L->flag[l] = 0.0;
}

/* ----------------------------------------------------------------- events */

/* The step went non-finite, or past a head (a volume at or below zero: a
 * step too long for the motion, never a state to go on from): find whether
 * the rod reached the collision limit before the numbers broke down
 * (bisect for the longest sub-step that stays finite and inside the
 * cylinder). */
static void breakdown(fpeg_lanes *L, int l)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double y[NY], y0[NY], k0[NY], lo = 0.0, hi = 1.0;
    int hit = 0;
    fpeg_lane_get_old(L, l, y0, k0);
    for (int it = 0; it < 40; it++) {
        double mid = 0.5 * (lo + hi);
        L->kern->sub(L, l, y0, k0, mid * L->h[l], y);
        int fin = isfinite(y[Y_x]) && isfinite(y[Y_v]) &&
                  (fpeg_lanes_closed_form(L) || fabs(y[Y_x]) < L->ls[l]);
        /* a finite state past the limit but still inside the cylinder is a
         * collision; past the head it is a blown-up step */
        if (fin && fabs(y[Y_x]) >= L->xlim[l]) {
            hit = 1;
            break;
        }
        if (fin)
            lo = mid;
        else
            hi = mid;
    }
    if (!hit && !fpeg_lanes_closed_form(L) &&
        fabs(y0[Y_x]) + fabs(y0[Y_v]) * L->h[l] >= L->xlim[l])
        hit = 1;
    fpeg_lane_finish(L, l,
                     (hit || c->colliding) ? FPEG_STATUS_COLLISION
                                           : FPEG_STATUS_NONFINITE);
}

/* The model's switching event inside the last step: cut the step there,
 * let the model switch, restart the grid. */
static void switch_event(fpeg_lanes *L, int l)
{
    double y[NY];
    double th = fpeg_event_switch(L, l, y);
    if (!(isfinite(y[Y_x]) && isfinite(y[Y_v]))) {
        fpeg_lane_finish(L, l, FPEG_STATUS_NONFINITE);
        return;
    }
    L->s[l] -= (1.0 - th) * L->h[l];
    fpeg_status st = L->type->event(L, l, y);
    fpeg_lane_put(L, l, y);
    if (st != FPEG_STATUS_OK)
        fpeg_lane_finish(L, l, st);
}

static void handle_flags(fpeg_lanes *L, int l, int fl)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    if (fl & FPEG_F_NAN) {
        breakdown(L, l);
        return;
    }
    if ((fl & FPEG_F_EVENT) && L->type->event) {
        /* The model's switch comes first unless a turning point is earlier
         * in the step; what lies after it is stepped again. */
        double ts = fpeg_event_switch_theta(L, l);
        if (!(fl & FPEG_F_TP) || fpeg_event_turning_theta(L, l) > ts) {
            /* a speed peak before the switch is in the part of the step
             * that stands */
            if ((fl & FPEG_F_PEAK) && fpeg_event_peak_theta(L, l) < ts)
                fpeg_event_speed_peak(L, l);
            switch_event(L, l);
            return;
        }
    }
    if (fl & FPEG_F_PEAK)
        fpeg_event_speed_peak(L, l);
    if (fl & FPEG_F_TP) {
        double y[NY], xtp, ttp;
        double th = fpeg_event_turning_point(L, l, y, &xtp, &ttp);
        if (!(isfinite(y[Y_x]) && isfinite(y[Y_v]))) {
            fpeg_lane_finish(L, l, FPEG_STATUS_NONFINITE);
            return;
        }
        if (fpeg_lanes_split(L))
            L->s[l] -= (1.0 - th) * L->h[l];
        fpeg_cycle_turning_point(L, l, y, xtp, ttp);
        return;
    }
    if ((fl & FPEG_F_COLL) && !fpeg_lanes_closed_form(L)) {
        if (fabs(L->y[Y_x][l]) >= L->ls[l]) {
            /* through the head in one step */
            breakdown(L, l);
            return;
        }
        /* Past the collision limit between turning points: the case has
         * collided, but integrate on to the turning point (while the volume
         * stays positive) so the reported gap is the closest approach. */
        if (c->colliding) {
            fpeg_lane_finish(L, l, FPEG_STATUS_COLLISION);
            return;
        }
        c->colliding = 1;
        L->xlim[l] = L->ls[l];
        /* a rod that reaches the head still moving approaches it only
         * asymptotically in s (dt/ds -> 0): at g < 1e-9 it is there */
        if (L->ils2[l] > 0.0)
            L->ghead[l] = 1e-9;
        return;
    }
    if (fl & FPEG_F_STALL) {
        fpeg_lane_finish(L, l, FPEG_STATUS_STALLED);
        return;
    }
    if (fl & FPEG_F_TIME) {
        fpeg_lane_finish(L, l, FPEG_STATUS_NOT_CONVERGED);
        return;
    }
}

/* ------------------------------------------------------------ public API */

/* An idle lane holds a harmless frozen state. */
static void lane_idle(fpeg_lanes *L, int l)
{
    L->ls[l] = 1.0;
    L->area[l] = 1.0;
    L->inv_m[l] = 1.0;
    L->xlim[l] = 0.5;
    L->tstall[l] = INFINITY;
    L->tmaxv[l] = INFINITY;
    L->dirv[l] = 1.0;
    L->active[l] = 0.0;
    L->nhalf[l] = 0.0;
    L->nhalf_max[l] = INFINITY;
    L->ghead[l] = -INFINITY;
    fpeg_lane_disarm(L, l);
    for (int k = 0; k < FPEG_MP_MAX; k++)
        L->mp[k][l] = 1.0;
    if (L->type->idle)
        L->type->idle(L, l);
}

fpeg_lanes *fpeg_lanes_create(fpeg_model model, const fpeg_integrator *in)
{
    const fpeg_model_type *type = fpeg_model_type_get(model);
    if (!type)
        return NULL;
    fpeg_lanes *L = aligned_alloc(64, (sizeof *L + 63) / 64 * 64);
    if (!L)
        return NULL;
    memset(L, 0, sizeof *L);
    L->type = type;
    L->kern = &type->kernels[0];
    L->variant = -1;
    if (in)
        L->in = *in;
    else
        fpeg_integrator_default(&L->in);
    for (int l = 0; l < W; l++)
        lane_idle(L, l);
    return L;
}

void fpeg_lanes_destroy(fpeg_lanes *L)
{
    free(L);
}

int fpeg_lanes_busy(const fpeg_lanes *L)
{
    return L->nbusy;
}

int fpeg_lanes_variant(const fpeg_lanes *L, const fpeg_params *p)
{
    return fpeg_model_variant_raw(L->type, p, &L->in);
}

/* Sets up lane l for the resolved case in its control block (c->p, c->d):
 * the common coefficients, then the model's.  Returns 0 when the case is to be
 * integrated, 1 when it finished at load. */
static int lane_setup(fpeg_lanes *L, int l)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    const fpeg_params *p = &c->p;
    fpeg_derived *d = &c->d;
    int closed = fpeg_lanes_closed_form(L);
    c->res.v[FPEG_OUT_f_n] = d->f_n;
    c->res.v[FPEG_OUT_f_air] = d->f_air;
    c->res.v[FPEG_OUT_f_d] = d->f_d;
    c->res.v[FPEG_OUT_zeta] = d->zeta;
    c->res.v[FPEG_OUT_dp_comb] = p->dp_comb;
    c->res.v[FPEG_OUT_q_comb] = p->q_comb;

    L->ls[l] = p->stroke;
    L->area[l] = d->area;
    L->inv_m[l] = 1.0 / p->mass;
    L->cmag[l] = p->load;
    L->cvis[l] = p->c_visc;
    fpeg_status st = L->type->load(L, l);
    if (st != FPEG_STATUS_OK) {
        fpeg_lane_finish(L, l, st);
        return 1;
    }
    L->ils2[l] = (L->in.time_transform && !closed)
                     ? 1.0 / (p->stroke * p->stroke)
                     : 0.0;
    L->xlim[l] = closed ? INFINITY : p->stroke - p->min_clearance;
    double fref = closed ? d->f_drive : d->f_n;
    /* No turning point for this long after the last one: stalled.  Heavily
     * damped engines can still have slow limit cycles (half periods near
     * 1.6 / f_n were seen at zeta 1.4), so the window is generous. */
    double tst = 4.0 / d->f_n;
    if (d->zeta < 1.0 && isfinite(d->f_d))
        tst = fmax(tst, 4.0 / d->f_d);
    L->tstall[l] = closed ? INFINITY : tst;
    L->tmaxv[l] = L->in.t_max > 0.0 ? L->in.t_max : 2000.0 / fref;
    L->s[l] = 0.0;
    L->h[l] = 1.0 / (fref * fpeg_lanes_steps(L));
    L->h[l] = fpeg_lane_damping_cap(p, L->h[l]);
    c->h_fixed = 0.0;
    if (!(isfinite(L->h[l]) && L->h[l] > 0.0)) {
        fpeg_lane_finish(L, l, FPEG_STATUS_NONFINITE);
        return 1;
    }

    double y[NY] = {0};
    if (closed) {
        c->t_start = 0.0;
        c->closed_status = L->type->closed_form(L, l, &c->res);
        if (!L->trace) {
            fpeg_lane_finish(L, l, c->closed_status);
            return 1;
        }
        fpeg_lane_put(L, l, y);
        memcpy(c->y_start, y, sizeof y);
        c->dir = +1;
        L->dirv[l] = 1.0;
        L->tlast[l] = 0.0;
        return 0;
    }
    fpeg_lane_put(L, l, y);
    if (fabs(p->x0) >= L->xlim[l]) {
        c->res.v[FPEG_OUT_gap] = p->stroke - fabs(p->x0);
        fpeg_lane_finish(L, l, FPEG_STATUS_COLLISION);
        return 1;
    }
    st = fpeg_cycle_restart(L, l, p->x0);
    if (st != FPEG_STATUS_OK) {
        fpeg_lane_finish(L, l, st);
        return 1;
    }
    return 0;
}

int fpeg_lanes_load(fpeg_lanes *L, const fpeg_params *pin, int64_t tag)
{
    int l;
    for (l = 0; l < W; l++)
        if (!L->ctl[l].busy)
            break;
    if (l == W)
        return -1;
    /* Resolve first: the kernel variant depends on the resolved case.  All
     * lanes of a set run one kernel: the first case of an empty set picks
     * the variant, a case of another variant waits for its own set (a case
     * that does not resolve ends at load, in any set). */
    fpeg_params q = *pin;
    fpeg_derived d;
    char err[256];
    int valid = fpeg_params_resolve(&q, err, sizeof err) == 0 &&
                !(L->type->check && L->type->check(&q, err, sizeof err) != 0);
    int v = L->variant >= 0 ? L->variant : 0;
    if (valid) {
        fpeg_derived_compute(&q, &d);
        v = fpeg_model_variant(L->type, &q, &d, &L->in);
    }
    if (L->nbusy == 0) {
        L->variant = v;
        L->kern = &L->type->kernels[v];
    } else if (v != L->variant) {
        return -2;
    }
    fpeg_lane_ctl *c = &L->ctl[l];
    memset(c, 0, sizeof *c);
    c->busy = 1;
    L->nbusy++;
    L->active[l] = 1.0;
    L->nhalf[l] = 0.0;
    L->nhalf_max[l] = FPEG_MAX_HALF_STEPS * (double)L->in.steps_per_cycle;
    L->ghead[l] = -INFINITY;
    c->tag = tag;
    c->p = valid ? q : *pin;
    if (valid)
        c->d = d;
    fpeg_result_clear(&c->res);
    /* Nothing of the lane's previous case may reach this one's outputs. */
    for (int j = 0; j < NY; j++)
        L->y[j][l] = L->k1[j][l] = L->y_old[j][l] = L->k1_old[j][l] = 0.0;
    L->tlast[l] = 0.0;
    L->dirv[l] = 1.0;
    fpeg_lane_disarm(L, l);
    if (!valid) {
        fpeg_lane_finish(L, l, FPEG_STATUS_INVALID);
        return l;
    }
    lane_setup(L, l);
    return l;
}

int fpeg_lanes_step(fpeg_lanes *L)
{
    L->kern->step(L);
    /* The kernel raised every per-step condition as a flag (and none for
     * lanes without a running case): most steps touch no lane here. */
    for (int l = 0; l < W; l++) {
        if (L->flag[l] == 0.0)
            continue;
        fpeg_lane_ctl *c = &L->ctl[l];
        int fl = (int)L->flag[l];
        if (fl & FPEG_F_HEAD) {
            c->res.v[FPEG_OUT_gap] = L->ls[l] - fabs(L->y[Y_x][l]);
            fpeg_lane_finish(L, l, FPEG_STATUS_COLLISION);
        } else if (fl & FPEG_F_GUARD) {
            /* No turning point for far longer than any cycle takes: the
             * motion has stopped resolving (time frozen near a head, or a
             * creep toward rest).  A guard, so no case can spin forever. */
            fpeg_lane_finish(L, l,
                             c->colliding ? FPEG_STATUS_COLLISION
                                          : FPEG_STATUS_STALLED);
        } else {
            handle_flags(L, l, fl);
        }
    }
    return L->nwait;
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
            L->nbusy--;
            L->nwait--;
            L->h[l] = 0.0;
            return l;
        }
    }
    return -1;
}

void fpeg_lanes_probe(const fpeg_lanes *L, int lane, double out[5])
{
    double y[NY];
    fpeg_lane_get(L, lane, y, NULL);
    out[0] = y[Y_t];
    out[1] = y[Y_x];
    out[2] = y[Y_v];
    L->type->pressures(L, lane, y, &out[3], &out[4]);
}

void fpeg_lanes_set_trace(fpeg_lanes *L, int on)
{
    L->trace = on != 0;
}

void fpeg_lanes_set_diagnostics(fpeg_lanes *L, unsigned flags)
{
    L->diag = flags;
}
