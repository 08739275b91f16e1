/* fpeg: the optimize section of a spec (fpeg_spec_opt): objective,
 * variables, constraints, algorithm and stopping rules; what the optimizer
 * itself must judge (the algorithm's name, outputs it can use) is checked by
 * fpeg_opt_check, with the positions kept here. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "spec_impl.h"

/* ---------------------------------------------------------------- optimize */

static int fpeg_spec_variables(fpeg_spec_ctx *c, yaml_node_t *key,
                               yaml_node_t *v)
{
    static const char *const keys[] = {"from", "to", "start"};
    fpeg_spec_opt *o = &c->s->opt;
    yaml_node_pair_t *p;
    if (fpeg_sy_check_keys(c, v, "variables", NULL, 0, fpeg_sy_param_key))
        return -1;
    if (fpeg_sy_mapping_size(v) == 0)
        return fpeg_sy_fail(c, key,
                            "variables: at least one variable is needed, "
                            "e.g. stroke: {from: 25 mm, to: 45 mm}");
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *val = fpeg_sy_node(c, p->value), *vstart;
        int j = o->nvars;
        int id = fpeg_sy_param_range(c, p, "variable", "a variable",
                                     "{from: A, to: B, start: X}", keys, 3,
                                     &o->lo[j], &o->hi[j]);
        const char *name;
        if (id < 0)
            return -1;
        name = fpeg_param_info_get((fpeg_param_id)id)->name;
        vstart = fpeg_sy_find(c, val, "start", NULL);
        o->start[j] = NAN;
        if (vstart) {
            fpeg_dim dim = fpeg_param_info_get((fpeg_param_id)id)->dim;
            if (fpeg_sy_quantity(c, vstart, dim, name, &o->start[j]))
                return -1;
            if (o->start[j] < o->lo[j] || o->start[j] > o->hi[j])
                return fpeg_sy_fail(
                    c, vstart,
                    "variable '%s': start '%s' lies outside [from '%s', to "
                    "'%s']",
                    name, fpeg_sy_text(vstart),
                    fpeg_sy_text(fpeg_sy_find(c, val, "from", NULL)),
                    fpeg_sy_text(fpeg_sy_find(c, val, "to", NULL)));
        }
        o->var_param[o->nvars++] = id;
    }
    return 0;
}

static int fpeg_spec_constraints(fpeg_spec_ctx *c, yaml_node_t *v)
{
    static const char *const keys[] = {"min", "max"};
    fpeg_spec_opt *o = &c->s->opt;
    yaml_node_pair_t *p;
    if (fpeg_sy_is_null(v))
        return 0;
    if (fpeg_sy_check_keys(c, v, "constraints", NULL, 0, fpeg_sy_output_key))
        return -1;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_sy_node(c, p->key),
                    *val = fpeg_sy_node(c, p->value);
        yaml_node_t *vmin, *vmax;
        int id = fpeg_sy_output(c, k, "constraint"), j = o->ncons;
        const fpeg_output_info *info;
        char where[96];
        if (id < 0)
            return -1;
        info = fpeg_output_info_get((fpeg_output_id)id);
        snprintf(where, sizeof where, "constraint '%s'", info->name);
        if (fpeg_sy_check_mapping(c, val, where, keys, 2))
            return -1;
        vmin = fpeg_sy_find(c, val, "min", NULL);
        vmax = fpeg_sy_find(c, val, "max", NULL);
        if (!vmin && !vmax)
            return fpeg_sy_fail(c, k,
                                "constraint '%s': give min, max or both, "
                                "e.g. {min: 1 mm}",
                                info->name);
        o->con_min[j] = NAN;
        o->con_max[j] = NAN;
        if (vmin &&
            fpeg_sy_quantity(c, vmin, info->dim, info->name, &o->con_min[j]))
            return -1;
        if (vmax &&
            fpeg_sy_quantity(c, vmax, info->dim, info->name, &o->con_max[j]))
            return -1;
        if (vmin && vmax &&
            fpeg_sy_check_order(c, vmin, vmax, o->con_min[j], o->con_max[j],
                                where, "min", "max", 1))
            return -1;
        o->con_output[o->ncons++] = id;
    }
    return 0;
}

int fpeg_spec_sec_optimize(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v)
{
    static const char *const keys[] = {"maximize",    "minimize",  "variables",
                                       "constraints", "algorithm", "starts",
                                       "max_evals",   "max_time",  "xtol_rel",
                                       "ftol_rel",    "seed"};
    fpeg_spec_opt *o = &c->s->opt;
    yaml_node_t *kmax, *kmin, *vmax, *vmin, *kvars, *vvars, *x;
    long l;
    if (fpeg_sy_check_mapping(c, v, "optimize", keys,
                              (int)(sizeof keys / sizeof keys[0])))
        return -1;
    c->s->kind = FPEG_SPEC_OPTIMIZE;
    vmax = fpeg_sy_find(c, v, "maximize", &kmax);
    vmin = fpeg_sy_find(c, v, "minimize", &kmin);
    if (vmax && vmin) {
        yaml_node_t *later =
            kmin->start_mark.index > kmax->start_mark.index ? kmin : kmax;
        return fpeg_sy_fail(c, later,
                            "optimize: give maximize or minimize, not both");
    }
    if (!vmax && !vmin)
        return fpeg_sy_fail(c, key,
                            "optimize: missing key 'maximize' or "
                            "'minimize' (the output to optimise, e.g. "
                            "maximize: power)");
    o->sense = vmax ? 1 : -1;
    o->objective =
        fpeg_sy_output(c, vmax ? vmax : vmin, vmax ? "maximize" : "minimize");
    if (o->objective < 0)
        return -1;
    vvars = fpeg_sy_find(c, v, "variables", &kvars);
    if (!vvars)
        return fpeg_sy_fail(c, key,
                            "optimize: missing key 'variables' (the inputs "
                            "to vary, e.g. stroke: {from: 25 mm, to: 45 mm})");
    if (fpeg_spec_variables(c, kvars, vvars))
        return -1;
    if ((x = fpeg_sy_find(c, v, "constraints", NULL)) &&
        fpeg_spec_constraints(c, x))
        return -1;
    if ((x = fpeg_sy_find(c, v, "algorithm", NULL))) {
        const char *t = fpeg_sy_scalar(c, x, "algorithm");
        if (!t)
            return -1;
        if (t[0] == '\0' || fpeg_sy_is_null(x))
            return fpeg_sy_fail(c, x,
                                "algorithm: a name is needed (auto, "
                                "or an NLopt algorithm)");
        if (strlen(t) >= sizeof o->algorithm)
            return fpeg_sy_fail(c, x,
                                "algorithm: name longer than %zu "
                                "characters",
                                sizeof o->algorithm - 1);
        snprintf(o->algorithm, sizeof o->algorithm, "%s", t);
    }
    if ((x = fpeg_sy_find(c, v, "starts", NULL))) {
        if (fpeg_sy_integer(c, x, "starts", 1, FPEG_OPT_MAX_STARTS, &l))
            return -1;
        o->starts = (int)l;
    }
    if ((x = fpeg_sy_find(c, v, "max_evals", NULL))) {
        if (fpeg_sy_integer(c, x, "max_evals", 1, FPEG_OPT_MAX_EVALS, &l))
            return -1;
        o->max_evals = l;
    }
    if ((x = fpeg_sy_find(c, v, "max_time", NULL))) {
        if (fpeg_sy_quantity(c, x, FPEG_DIM_TIME, "max_time", &o->max_time))
            return -1;
        if (o->max_time < 0)
            return fpeg_sy_fail(c, x,
                                "max_time: must be >= 0 (0: no "
                                "limit), found '%s'",
                                fpeg_sy_text(x));
    }
    if ((x = fpeg_sy_find(c, v, "xtol_rel", NULL))) {
        if (fpeg_sy_quantity(c, x, FPEG_DIM_NONE, "xtol_rel", &o->xtol_rel))
            return -1;
        if (o->xtol_rel < 0)
            return fpeg_sy_fail(c, x,
                                "xtol_rel: must be >= 0 (0: off), "
                                "found '%s'",
                                fpeg_sy_text(x));
    }
    if ((x = fpeg_sy_find(c, v, "ftol_rel", NULL))) {
        if (fpeg_sy_quantity(c, x, FPEG_DIM_NONE, "ftol_rel", &o->ftol_rel))
            return -1;
        if (o->ftol_rel < 0)
            return fpeg_sy_fail(c, x,
                                "ftol_rel: must be >= 0 (0: off), "
                                "found '%s'",
                                fpeg_sy_text(x));
    }
    if ((x = fpeg_sy_find(c, v, "seed", NULL)) &&
        fpeg_sy_seed(c, x, "seed", &o->seed))
        return -1;
    return 0;
}
