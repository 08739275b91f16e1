/* fpeg run: why a case did not reach a limit cycle, in one line with the
 * numbers its result holds, and what to try (issue 13, 2.1). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "fpeg/thermo.h"

/* "0.425 mm", "3.31", through the display units of the table. */
static const char *show(char *buf, size_t len, fpeg_dim dim, const char *name,
                        double si)
{
    return fpeg_display_format(buf, len, dim, name, si);
}

/* "--set NAME=VALUE" with VALUE in display units: a value the user can paste.
 */
static const char *suggest(char *buf, size_t len, fpeg_param_id id, double si)
{
    const fpeg_param_info *p = fpeg_param_info_get(id);
    double sc, off;
    const char *u = fpeg_display_unit(p->dim, p->name, &sc, &off);
    if (!u)
        u = p->dim == FPEG_DIM_NONE ? "" : fpeg_dim_si_unit(p->dim);
    /* A unit with a space ("N s/m") would need quoting: SI is bare. */
    if (strchr(u, ' ')) {
        snprintf(buf, len, "--set %s=%.3g", p->name, si);
        return buf;
    }
    snprintf(buf, len, "--set %s=%.3g%s", p->name, si * sc + off, u);
    return buf;
}

const char *fpeg_cli_explain(char *buf, size_t len, fpeg_model m,
                             const fpeg_integrator *in, const fpeg_params *p,
                             const fpeg_result *r)
{
    char a[64], b[64], s1[96], s2[96];
    const double *v = r->v;
    if (!buf || len == 0)
        return buf;
    buf[0] = '\0';
    switch (r->status) {
    case FPEG_STATUS_OK:
        break;
    case FPEG_STATUS_COLLISION: {
        double xr = v[FPEG_OUT_x_tdc_r], xl = v[FPEG_OUT_x_tdc_l];
        const char *head =
            isfinite(xl) && (!isfinite(xr) || -xl > xr) ? "left" : "right";
        suggest(s1, sizeof s1, FPEG_PARAM_ETA_COMB, 0.5 * p->eta_comb);
        double def_load = fpeg_param_info_get(FPEG_PARAM_LOAD)->def;
        suggest(s2, sizeof s2, FPEG_PARAM_LOAD,
                2.0 * p->load > def_load ? 2.0 * p->load : def_load);
        if (m == FPEG_MODEL_LINEAR) {
            snprintf(buf, len,
                     "the steady amplitude reaches the heads: gap %s < "
                     "min_clearance %s; more load (%s) or a longer stroke",
                     show(a, sizeof a, FPEG_DIM_LENGTH, NULL, v[FPEG_OUT_gap]),
                     show(b, sizeof b, FPEG_DIM_LENGTH, NULL, p->min_clearance),
                     s2);
        } else if (isfinite(v[FPEG_OUT_gap])) {
            snprintf(buf, len,
                     "the rod reached the %s head: gap %s < min_clearance "
                     "%s; less fuel (%s) or more load (%s)",
                     head,
                     show(a, sizeof a, FPEG_DIM_LENGTH, NULL, v[FPEG_OUT_gap]),
                     show(b, sizeof b, FPEG_DIM_LENGTH, NULL, p->min_clearance),
                     s1, s2);
        } else {
            snprintf(buf, len,
                     "the rod reached a head (a cylinder volume fell to zero); "
                     "less fuel (%s) or more load (%s)",
                     s1, s2);
        }
        break;
    }
    case FPEG_STATUS_STALLED:
        suggest(s1, sizeof s1, FPEG_PARAM_LOAD, 0.5 * p->load);
        snprintf(buf, len,
                 "the rod stopped swinging after %s (damping ratio zeta = "
                 "%.3g%s): the firings do not make up for the load%s; less "
                 "load (%s) or more fuel (eta_comb, afr)",
                 show(a, sizeof a, FPEG_DIM_TIME, NULL, v[FPEG_OUT_t_conv]),
                 v[FPEG_OUT_zeta],
                 v[FPEG_OUT_zeta] >= 1.0 ? ", overdamped" : "",
                 p->c_visc > 0 ? " and losses" : "", s1);
        break;
    case FPEG_STATUS_NOT_CONVERGED:
        snprintf(
            buf, len,
            "no limit cycle to rtol %.3g within %.0f cycles (%s "
            "simulated; limits --max-cycles %d, --t-max %s); try "
            "--max-cycles %d or --rtol %.3g",
            in->rtol, isfinite(v[FPEG_OUT_cycles]) ? v[FPEG_OUT_cycles] : 0.0,
            show(a, sizeof a, FPEG_DIM_TIME, NULL, v[FPEG_OUT_t_conv]),
            in->max_cycles,
            in->t_max > 0 ? show(b, sizeof b, FPEG_DIM_TIME, NULL, in->t_max)
                          : "2000/f_n",
            in->max_cycles * 10, in->rtol * 100);
        break;
    case FPEG_STATUS_NONFINITE:
        snprintf(buf, len,
                 "the state became NaN or infinite after %s: the parameters "
                 "are far outside the model's range, or the step is too "
                 "coarse; check the values, or try --steps-per-cycle %d",
                 show(a, sizeof a, FPEG_DIM_TIME, NULL, v[FPEG_OUT_t_conv]),
                 in->steps_per_cycle * 4);
        break;
    case FPEG_STATUS_OUT_OF_RANGE:
        if (p->T_intake < FPEG_AIR_T_MIN) {
            snprintf(buf, len,
                     "the gas temperature left the range of the NASA air "
                     "polynomials (%g-%g K): T_intake = %g K is below it; a "
                     "warmer intake, or --gamma-model constant",
                     FPEG_AIR_T_MIN, FPEG_AIR_T_MAX, p->T_intake);
            break;
        }
        suggest(s1, sizeof s1, FPEG_PARAM_ETA_COMB, 0.5 * p->eta_comb);
        snprintf(buf, len,
                 "the gas temperature left the range of the NASA air "
                 "polynomials (%g-%g K) at t = %s: q_comb = %s per firing "
                 "heats the charge beyond it; less fuel (%s, or a larger "
                 "afr), or --gamma-model constant",
                 FPEG_AIR_T_MIN, FPEG_AIR_T_MAX,
                 show(a, sizeof a, FPEG_DIM_TIME, NULL, v[FPEG_OUT_t_conv]),
                 show(b, sizeof b, FPEG_DIM_ENERGY, NULL, v[FPEG_OUT_q_comb]),
                 s1);
        break;
    case FPEG_STATUS_INVALID:
    default:
        snprintf(buf, len,
                 "the case failed parameter validation and was not run");
        break;
    }
    return buf;
}
