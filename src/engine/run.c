/* One case through the lane engine (the same code path as a sweep, bit for
 * bit), the integrator settings, and result blanking. */
#include <math.h>
#include <stdio.h>

#include "engine/lanes.h"
#include "fail.h"

void fpeg_result_clear(fpeg_result *r)
{
    for (int i = 0; i < FPEG_OUT_COUNT; i++)
        r->v[i] = NAN;
    r->status = FPEG_STATUS_INVALID;
    r->w_gas = r->e_load = r->e_visc = r->q_added = r->u_scav = NAN;
}

void fpeg_integrator_default(fpeg_integrator *in)
{
    in->steps_per_cycle = 256;
    in->rtol = 1e-10;
    in->max_cycles = 1000;
    in->t_max = 0.0;
    in->accelerate = 1;
    in->time_transform = 1;
    in->adapt_steps = 1;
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

fpeg_status fpeg_run_case_diag(fpeg_model model, const fpeg_integrator *in,
                               unsigned diag, const fpeg_params *p,
                               fpeg_result *r, fpeg_trace_fn fn, void *user)
{
    fpeg_lanes *L = fpeg_lanes_create(model, in);
    if (!L) {
        fpeg_result_clear(r);
        return r->status;
    }
    fpeg_lanes_set_diagnostics(L, diag);
    /* A closed-form model's outputs need no integration; its transient is
     * only integrated when someone watches it (the paper's Fig. 4). */
    fpeg_lanes_set_trace(L, fn != NULL);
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
        fpeg_lane_finish(L, l, FPEG_STATUS_NOT_CONVERGED);
    fpeg_lanes_harvest(L, NULL, r);
    fpeg_lanes_destroy(L);
    return r->status;
}

fpeg_status fpeg_run_case_traced(fpeg_model model, const fpeg_integrator *in,
                                 const fpeg_params *p, fpeg_result *r,
                                 fpeg_trace_fn fn, void *user)
{
    return fpeg_run_case_diag(model, in, 0, p, r, fn, user);
}

fpeg_status fpeg_run_case(fpeg_model model, const fpeg_integrator *in,
                          const fpeg_params *p, fpeg_result *r)
{
    return fpeg_run_case_traced(model, in, p, r, NULL, NULL);
}
