/* The loss sub-models' hooks (losses.h; MODEL.md "Losses and the generator
 * circuit"): coefficients at load, the Wiebe burn's events (a spark when a
 * piston comes within ignition_gap of its head, the end of the burn after
 * burn_duration; a burn still running at its cylinder's BDC is cut off
 * there), instant firings and scavenging at turning points, Coulomb
 * sticking, and the energy bookkeeping of a cycle:
 *
 *   2 f Q = p_indicated + p_wall + p_exhaust,
 *   p_indicated = power + p_copper + p_friction.
 *
 * Heat is booked when a burn ends (exactly Q: the Wiebe function is
 * normalised) or is cut off (Q_b(tau)), in the cycle in which that
 * happens; at a converged (periodic) cycle this is the heat of one cycle.
 * Fuel never released leaves with the exhaust. */
#include <math.h>
#include <stdio.h>

#include "engine/lanes.h"
#include "fail.h"
#include "models/losses.h"

#define loss_fail(err, errlen, ...) fpeg_failf(err, errlen, -1, __VA_ARGS__)

static int loss_wiebe(const fpeg_params *p)
{
    return p->combustion == FPEG_COMBUSTION_WIEBE;
}

static int loss_coil(const fpeg_params *p)
{
    return p->generator == FPEG_GENERATOR_CIRCUIT && p->l_coil > 0.0;
}

int fpeg_losses_on(const fpeg_params *p)
{
    return p->combustion != FPEG_COMBUSTION_INSTANT ||
           p->heat_transfer != FPEG_HEAT_TRANSFER_NONE ||
           p->generator != FPEG_GENERATOR_DAMPER || p->f_coulomb != 0.0;
}

int fpeg_losses_variant(const fpeg_params *p)
{
    if (!fpeg_losses_on(p))
        return -1;
    return (loss_wiebe(p) << 2) |
           ((p->heat_transfer == FPEG_HEAT_TRANSFER_HOHENBERG) << 1) |
           loss_coil(p);
}

int fpeg_losses_check(const fpeg_params *p, char *err, size_t errlen)
{
    if (loss_wiebe(p)) {
        /* A burn must end before the other cylinder's spark, about half a
         * cycle later; half a cycle at the linearised natural frequency is
         * the bound (the limit cycle runs near f_d <= f_n at small
         * amplitude, faster at high compression, where a burn near the
         * bound is cut off at BDC: burn_fraction < 1). */
        fpeg_derived d;
        fpeg_derived_compute(p, &d);
        double half = 0.5 / d.f_n;
        if (!(p->burn_duration <= half))
            return loss_fail(err, errlen,
                             "burn_duration = %g s is longer than half a "
                             "cycle at the natural frequency (1/(2 f_n) = %g "
                             "s): the burn would run into the other "
                             "cylinder's spark",
                             p->burn_duration, half);
    }
    return 0;
}

int fpeg_losses_refuse(const fpeg_params *p, char *err, size_t errlen)
{
    if (!fpeg_losses_on(p))
        return 0;
    return loss_fail(err, errlen,
                     "the loss sub-models (combustion, heat_transfer, "
                     "f_coulomb, generator) apply to models otto and realgas "
                     "only");
}

fpeg_status fpeg_losses_load(fpeg_lanes *L, int l)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    const fpeg_params *p = &c->p;
    double mg = c->md[TGAS_MG], bg = L->mp[TGAS_BGAS][l];
    L->mp[LOSS_QB][l] = 0.0;
    L->mp[LOSS_WS][l] = 1.0;
    L->mp[LOSS_WM][l] = 0.0;
    if (loss_wiebe(p)) {
        L->mp[LOSS_WS][l] =
            fpeg_wiebe_ws(p->wiebe_a, p->wiebe_m, p->burn_duration);
        L->mp[LOSS_WM][l] = p->wiebe_m;
    }
    L->mp[LOSS_TW][l] = p->T_wall;
    L->mp[LOSS_RB][l] = 0.5 * p->bore;
    L->mp[LOSS_FC][l] = p->f_coulomb;
    switch ((int)p->heat_transfer) {
    case FPEG_HEAT_TRANSFER_HOHENBERG:
        L->mp[LOSS_HT][l] =
            fpeg_heat_hohenberg_coef(p->ht_scale, c->d.area, p->bore, bg, mg);
        break;
    case FPEG_HEAT_TRANSFER_CONSTANT:
        L->mp[LOSS_HT][l] = fpeg_heat_constant_coef(p->h_wall, p->bore, mg);
        break;
    default:
        L->mp[LOSS_HT][l] = 0.0;
    }
    L->mp[LOSS_A1][l] = L->mp[LOSS_A2][l] = 0.0;
    if (loss_coil(p)) {
        /* the coil's force replaces the damper */
        L->cmag[l] = 0.0;
        L->mp[LOSS_A1][l] = p->k_e * p->k_e / p->l_coil;
        L->mp[LOSS_A2][l] = (p->r_coil + p->r_load) / p->l_coil;
        /* The current relaxes at the rate R / l_coil: the engine's damping
         * cap (h <= mass / load, fpeg_lane_damping_cap, which reads the
         * lane's copy of the parameters) must also keep h R / l_coil <= 1,
         * inside RK4's stability region.  The lane's load is the circuit's
         * l = 0 equivalent (fpeg_params_resolve), used for nothing else. */
        c->p.load = fmax(c->p.load, c->p.mass * L->mp[LOSS_A2][l]);
    }
    c->md[LOSS_BSIDE] = 0.0;
    return FPEG_STATUS_OK;
}

/* ------------------------------------------------------------ the burn */

static void arm_spark(fpeg_lanes *L, int l, int side)
{
    /* sigma = side x - (stroke - ignition_gap) >= 0: the piston on `side`
     * within ignition_gap of its head */
    L->ev_x[l] = side;
    L->ev_t[l] = 0.0;
    L->ev_c[l] = L->ls[l] - L->ctl[l].p.ignition_gap;
}

/* The step while a burn runs: at least FPEG_LOSS_BURN_STEPS x
 * steps_per_cycle steps per burn duration (in s: dt = g ds, g at the spark; g
 * only falls toward the head). The lane's own step, the engine's, is kept in
 * LOSS_HBASE. */
static void burn_step(fpeg_lanes *L, int l, const double *y)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double g = fpeg_time_g(L, l, y[Y_x]);
    double nb = FPEG_LOSS_BURN_STEPS * L->in.steps_per_cycle;
    double hb = c->p.burn_duration / (nb * g);
    if (c->h_fixed > 0.0)
        c->md[LOSS_HBASE] = c->h_fixed;
    L->h[l] = fmin(c->md[LOSS_HBASE], hb);
}

/* Back to the lane's step (the engine's fixed one once it has set it). */
static void base_step(fpeg_lanes *L, int l)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    L->h[l] = c->h_fixed > 0.0 ? c->h_fixed : c->md[LOSS_HBASE];
}

static void ignite(fpeg_lanes *L, int l, double *y, int side)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    const fpeg_params *p = &c->p;
    double rate =
        p->q_comb *
        fpeg_wiebe_rate_scale(p->wiebe_a, p->wiebe_m, p->burn_duration) /
        c->md[TGAS_MG];
    L->mp[LOSS_QB][l] = side * rate;
    y[Y_u4] = 0.0;
    c->md[LOSS_BSIDE] = side;
    c->md[LOSS_NOSPARK] = 0.0;
    /* the end of the burn: t >= t_ign + D */
    L->ev_x[l] = 0.0;
    L->ev_t[l] = 1.0;
    L->ev_c[l] = y[Y_t] + p->burn_duration;
    burn_step(L, l, y);
}

/* The running burn stops having released `share` of Q. */
static void burn_stop(fpeg_lanes *L, int l, const double *y, double share)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    double pl, pr;
    int side = (int)c->md[LOSS_BSIDE];
    c->q_added += share * c->p.q_comb;
    L->mp[LOSS_QB][l] = 0.0;
    c->md[LOSS_BSIDE] = 0.0;
    fpeg_lane_disarm(L, l);
    base_step(L, l);
    /* the burning cylinder's pressure and temperature here are samples of
     * its peaks (the engine samples them at turning points) */
    fpeg_tgas_pressures(L, l, y, &pl, &pr);
    double pb = side > 0 ? pr : pl, tb = side > 0 ? y[Y_gr] : y[Y_gl];
    if (pb > c->pmax)
        c->pmax = pb;
    if (tb > c->tmax)
        c->tmax = tb;
}

fpeg_status fpeg_losses_event(fpeg_lanes *L, int l, double *y)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    if (L->ev_t[l] != 0.0) {
        int next = (int)c->md[LOSS_BSIDE] > 0 ? -1 : +1;
        burn_stop(L, l, y, 1.0);
        /* The other piston passed its spark position while this burn held
         * the event: the burn is longer than this cycle's half period can
         * hold (one burn at a time; the check at load only knows f_n). */
        if (next * y[Y_x] >= L->ls[l] - c->p.ignition_gap)
            return FPEG_STATUS_INVALID;
        arm_spark(L, l, next);
    } else {
        ignite(L, l, y, L->ev_x[l] > 0.0 ? +1 : -1);
    }
    return FPEG_STATUS_OK;
}

fpeg_status fpeg_losses_start(fpeg_lanes *L, int l, double *y)
{
    y[Y_u2] = 0.0;
    y[Y_u4] = 0.0;
    L->mp[LOSS_QB][l] = 0.0;
    L->ctl[l].md[LOSS_BSIDE] = 0.0;
    L->ctl[l].md[LOSS_NOSPARK] = 0.0;
    L->ctl[l].md[LOSS_HBASE] = L->h[l];
    fpeg_lane_disarm(L, l);
    if (loss_wiebe(&L->ctl[l].p))
        ignite(L, l, y, +1);
    return FPEG_STATUS_OK;
}

/* ------------------------------------------------------- turning points */

fpeg_status fpeg_losses_fire(fpeg_lanes *L, int l, double *y, int side)
{
    fpeg_lane_ctl *c = &L->ctl[l];
    const fpeg_params *p = &c->p;
    double x = y[Y_x], ls = L->ls[l], mg = c->md[TGAS_MG];
    double lo = side > 0 ? ls + x : ls - x; /* the other one, at its BDC */
    double *ts = side > 0 ? &y[Y_gr] : &y[Y_gl];
    double *to = side > 0 ? &y[Y_gl] : &y[Y_gr];
    if (loss_wiebe(p)) {
        if ((int)c->md[LOSS_BSIDE] == -side) {
            /* the burn on the other side reaches its BDC: cut off, unless
             * it held the event past this piston's spark position (too
             * long for this cycle, as at the end of a burn) */
            if (side * x >= ls - p->ignition_gap)
                return FPEG_STATUS_INVALID;
            burn_stop(L, l, y,
                      fpeg_wiebe_fraction(p->wiebe_a, p->wiebe_m,
                                          p->burn_duration, y[Y_u4]));
        }
        /* a cylinder that did not come within ignition_gap has not sparked:
         * a misfire */
        c->md[LOSS_NOSPARK] += 1.0;
        if (c->md[LOSS_NOSPARK] >= FPEG_LOSS_MISFIRE_STALL)
            return FPEG_STATUS_STALLED;
        if ((int)c->md[LOSS_BSIDE] == 0)
            arm_spark(L, l, -side);
        else
            burn_step(L, l, y); /* the engine may have just fixed its step */
    } else {
        double tp;
        if (fpeg_tgas_heat(L, l, *ts, p->q_comb, mg, &tp))
            return FPEG_STATUS_OUT_OF_RANGE;
        *ts = tp;
        c->q_added += p->q_comb;
    }
    /* scavenging: back to the fresh-charge isentrope */
    double tf;
    if (fpeg_tgas_isentrope(L, l, lo, &tf))
        return FPEG_STATUS_OUT_OF_RANGE;
    c->u_scav += mg * (fpeg_tgas_u(L, l, *to) - fpeg_tgas_u(L, l, tf));
    *to = tf;
    if (*ts > c->tmax)
        c->tmax = *ts;
    /* The next half cycle's direction, so that the k1 the engine computes
     * here carries its friction sign. */
    L->dirv[l] = -side;
    if (p->f_coulomb > 0.0) {
        double pl, pr;
        fpeg_tgas_pressures(L, l, y, &pl, &pr);
        if (fabs(L->area[l] * (pl - pr)) <= p->f_coulomb)
            return FPEG_STATUS_STALLED;
    }
    return FPEG_STATUS_OK;
}

/* -------------------------------------------------------------- outputs */

void fpeg_energy_outputs(fpeg_result *r, double period, double q)
{
    double fuel = 2.0 * q / period;
    r->v[FPEG_OUT_p_indicated] = r->w_gas / period;
    r->v[FPEG_OUT_p_wall] = 0.0;
    r->v[FPEG_OUT_p_exhaust] = (r->u_scav + 2.0 * q - r->q_added) / period;
    r->v[FPEG_OUT_p_friction] = r->e_visc / period;
    r->v[FPEG_OUT_p_copper] = 0.0;
    r->v[FPEG_OUT_i_rms] = NAN;
    r->v[FPEG_OUT_i_peak] = NAN;
    r->v[FPEG_OUT_eta_indicated] = r->v[FPEG_OUT_p_indicated] / fuel;
    r->v[FPEG_OUT_burn_fraction] = r->q_added / (2.0 * q);
}

void fpeg_losses_outputs(const fpeg_lanes *L, int l, const double *y,
                         double period, fpeg_result *r)
{
    const fpeg_lane_ctl *c = &L->ctl[l];
    const fpeg_params *p = &c->p;
    const double *y1 = c->y_start;
    double fuel = 2.0 * p->q_comb / period;
    r->v[FPEG_OUT_p_wall] = (y[Y_u0] - y1[Y_u0]) / period;
    r->v[FPEG_OUT_p_friction] = (r->e_visc + (y[Y_u1] - y1[Y_u1])) / period;
    if (p->generator != FPEG_GENERATOR_CIRCUIT)
        return;
    double rt = p->r_coil + p->r_load, i2; /* int i^2 dt over the cycle */
    if (loss_coil(p))
        i2 = p->k_e > 0.0 ? (y[Y_u3] - y1[Y_u3]) / (p->k_e * p->k_e) : 0.0;
    else
        i2 = r->e_load / rt; /* c_mag v^2 = R i^2 */
    r->e_load = p->r_load * i2;
    r->v[FPEG_OUT_power] = r->e_load / period;
    r->v[FPEG_OUT_efficiency] = r->v[FPEG_OUT_power] / fuel;
    r->v[FPEG_OUT_p_copper] = p->r_coil * i2 / period;
    r->v[FPEG_OUT_i_rms] = sqrt(i2 / period);
    /* exact without inductance (i = k_e v / R); with it the current, a
     * low-pass of k_e v / R, stays below this bound */
    r->v[FPEG_OUT_i_peak] = p->k_e * r->v[FPEG_OUT_v_max] / rt;
}

/* ------------------------------------------------------ the model check */

int fpeg_model_check(fpeg_model m, const fpeg_params *pin, char *err,
                     size_t errlen)
{
    const fpeg_model_type *t = fpeg_model_type_get(m);
    if (!t)
        return loss_fail(err, errlen, "unknown model %d", (int)m);
    fpeg_params p = *pin;
    if (fpeg_params_resolve(&p, err, errlen))
        return -1;
    if (fpeg_losses_on(&p)) {
        /* A model takes the sub-models when it has kernels for them: its
         * variant for this case differs from the one with all of them off. */
        fpeg_params off = p;
        fpeg_integrator in;
        fpeg_integrator_default(&in);
        off.combustion = FPEG_COMBUSTION_INSTANT;
        off.heat_transfer = FPEG_HEAT_TRANSFER_NONE;
        off.generator = FPEG_GENERATOR_DAMPER;
        off.f_coulomb = 0.0;
        fpeg_derived d;
        fpeg_derived_compute(&p, &d);
        if (fpeg_model_variant(t, &p, &d, &in) ==
            fpeg_model_variant(t, &off, &d, &in)) {
            fpeg_param_id id =
                p.combustion != FPEG_COMBUSTION_INSTANT ? FPEG_PARAM_COMBUSTION
                : p.heat_transfer != FPEG_HEAT_TRANSFER_NONE
                    ? FPEG_PARAM_HEAT_TRANSFER
                : p.generator != FPEG_GENERATOR_DAMPER ? FPEG_PARAM_GENERATOR
                                                       : FPEG_PARAM_F_COULOMB;
            const char *name = fpeg_param_info_get(id)->name;
            const char *val =
                fpeg_param_choice_str(id, fpeg_param_value(&p, id));
            char num[32];
            if (!val) {
                snprintf(num, sizeof num, "%g N", p.f_coulomb);
                val = num;
            }
            return loss_fail(err, errlen,
                             "%s = %s: the loss sub-models apply to models "
                             "otto and realgas; model %s has none",
                             name, val, fpeg_model_str(m));
        }
    }
    if (p.gamma_model != FPEG_GAMMA_MODEL_NASA) {
        /* a model takes the choice when its kernel depends on it */
        fpeg_params nasa = p;
        fpeg_integrator in;
        fpeg_derived d;
        fpeg_integrator_default(&in);
        nasa.gamma_model = FPEG_GAMMA_MODEL_NASA;
        fpeg_derived_compute(&p, &d);
        if (fpeg_model_variant(t, &p, &d, &in) ==
            fpeg_model_variant(t, &nasa, &d, &in))
            return loss_fail(err, errlen,
                             "gamma_model = %s applies to model realgas; "
                             "model %s has a constant gamma",
                             fpeg_param_choice_str(FPEG_PARAM_GAMMA_MODEL,
                                                   p.gamma_model),
                             fpeg_model_str(m));
    }
    if (t->check)
        return t->check(&p, err, errlen);
    return 0;
}
