/* fpeg: the optimizer's HDF5 file (fpeg_opt_write_h5 in
 * include/fpeg/optimize.h).  Same conventions as the sweep files (h5out.c):
 * the netCDF-4 data model on plain HDF5 (Unidata, "NetCDF-4 Format"), CF 1.8
 * attributes (units, long_name, flag_values / flag_meanings), creation order
 * tracked, provenance in root attributes.  One dimension, `eval`, a
 * dimension scale over every evaluation in order; groups `best` and
 * `best_refined` hold the best design as attributes. */
#include "fpeg/optimize.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "h5util.h"

static const signed char fpeg_opt_h5_feas_values[] = {0, 1};

static const char *fpeg_opt_h5_var_name(const fpeg_opt_result *r, int j)
{
    return fpeg_param_info_get((fpeg_param_id)r->opt.var_param[j])->name;
}

static int fpeg_opt_h5_root(fpeg_h5u *u, hid_t f, const fpeg_opt_result *r,
                            const fpeg_h5_meta *m)
{
    const fpeg_spec_opt *o = &r->opt;
    char vars[FPEG_PARAM_COUNT * 24], seed[32];
    size_t used = 0;
    int rc = 0, j;
    vars[0] = '\0';
    for (j = 0; j < o->nvars && used < sizeof vars; j++) {
        int k = snprintf(vars + used, sizeof vars - used, "%s%s", j ? " " : "",
                         fpeg_opt_h5_var_name(r, j));
        if (k > 0)
            used += (size_t)k;
    }
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)o->seed);
    rc |= fpeg_h5u_provenance(u, f, m, "optimize", r->model, "fpeg optimize");
    rc |= fpeg_h5u_attr_str(u, f, "objective",
                            fpeg_opt_output_info(o->objective)->name);
    rc |= fpeg_h5u_attr_str(u, f, "sense",
                            o->sense > 0 ? "maximize" : "minimize");
    rc |= fpeg_h5u_attr_str(u, f, "variables", vars);
    rc |= fpeg_h5u_attr_str(u, f, "algorithm", o->algorithm);
    rc |= fpeg_h5u_attr_str(u, f, "plan", r->plan);
    rc |= r->evals.n <= (size_t)INT_MAX
              ? fpeg_h5u_attr_int(u, f, "evaluations", (int)r->evals.n)
              : fpeg_h5u_attr_double(u, f, "evaluations", (double)r->evals.n);
    rc |= fpeg_h5u_attr_str(u, f, "stop_reason", fpeg_opt_stop_str(r->stop));
    rc |= fpeg_h5u_attr_int(u, f, "feasible", r->found);
    rc |= o->max_evals <= INT_MAX
              ? fpeg_h5u_attr_int(u, f, "max_evals", (int)o->max_evals)
              : fpeg_h5u_attr_double(u, f, "max_evals", (double)o->max_evals);
    /* starts: the local searches that ran (what the program prints, and the
     * distinct non-negative values of `start`); starts_requested: the
     * spec's `starts:` (auto adds the spec's start point, and a small
     * budget may allow fewer). */
    rc |= fpeg_h5u_attr_int(u, f, "starts", r->nstarts);
    rc |= fpeg_h5u_attr_int(u, f, "starts_requested", o->starts);
    rc |= fpeg_h5u_attr_str(u, f, "seed", seed);
    rc |= fpeg_h5u_attr_double(u, f, "xtol_rel", o->xtol_rel);
    rc |= fpeg_h5u_attr_double(u, f, "ftol_rel", o->ftol_rel);
    rc |= fpeg_h5u_attr_double(u, f, "max_time", o->max_time);
    if (!r->found)
        rc |= fpeg_h5u_attr_str(u, f, "failure", r->failure);
    return rc ? FPEG_EIO : 0;
}

/* Attaches `eval` to ds and closes it. */
static int fpeg_opt_h5_finish(fpeg_h5u *u, hid_t ds, hid_t scale,
                              const char *name)
{
    int rc = fpeg_h5u_attach(u, ds, scale, 0, name, "eval");
    if (H5Dclose(ds) < 0 && rc == 0)
        rc = fpeg_h5u_fail(u, "H5Dclose", name);
    return rc;
}

/* A variable over eval from buf (memtype), with units/long_name, then any
 * extra attributes the caller adds through *out (when out is not NULL the
 * dataset stays open and the caller finishes it). */
static int fpeg_opt_h5_var(fpeg_h5u *u, hid_t f, hid_t scale, const char *name,
                           hid_t filetype, hid_t memtype, size_t n,
                           const void *buf, const char *units,
                           const char *long_name, hid_t *out)
{
    hsize_t dim = n;
    hid_t ds =
        fpeg_h5u_dataset(u, f, name, filetype, 1, &dim, units, long_name);
    if (ds < 0)
        return -1;
    if (n > 0 && fpeg_h5u_write(u, ds, memtype, buf, name) < 0) {
        H5Dclose(ds);
        return -1;
    }
    if (out) {
        *out = ds;
        return 0;
    }
    return fpeg_opt_h5_finish(u, ds, scale, name);
}

static int fpeg_opt_h5_body(fpeg_h5u *u, hid_t f, const fpeg_opt_result *r)
{
    const fpeg_opt_evals *e = &r->evals;
    const fpeg_spec_opt *o = &r->opt;
    const fpeg_output_info *oi = fpeg_opt_output_info(o->objective);
    size_t n = e->n, i;
    int64_t *idx = malloc((n ? n : 1) * sizeof *idx);
    double *col = malloc((n ? n : 1) * sizeof *col);
    hid_t scale = -1, ds;
    char name[96], lname[192];
    int rc = -1, j;

    if (!idx || !col) {
        fpeg_h5u_failf(u, FPEG_ENOMEM, "out of memory");
        goto done;
    }
    for (i = 0; i < n; i++)
        idx[i] = (int64_t)i;
    scale = fpeg_h5u_coord(u, f, "eval", H5T_STD_I64LE, H5T_NATIVE_INT64, n,
                           idx, "1", "evaluation, in the order made");
    if (scale < 0)
        goto done;
    if (fpeg_opt_h5_var(u, f, scale, "start", H5T_STD_I32LE, H5T_NATIVE_INT32,
                        n, e->start, "1",
                        "start that made the evaluation (-1: the global "
                        "sample)",
                        NULL) < 0 ||
        fpeg_opt_h5_var(u, f, scale, "eval_index", H5T_STD_I32LE,
                        H5T_NATIVE_INT32, n, e->index, "1",
                        "evaluation number within its start", NULL) < 0)
        goto done;
    for (j = 0; j < o->nvars; j++) {
        const fpeg_param_info *pi =
            fpeg_param_info_get((fpeg_param_id)o->var_param[j]);
        for (i = 0; i < n; i++)
            col[i] = e->x[i * (size_t)e->nvars + (size_t)j];
        if (fpeg_opt_h5_var(u, f, scale, pi->name, H5T_IEEE_F64LE,
                            H5T_NATIVE_DOUBLE, n, col,
                            fpeg_dim_si_unit(pi->dim), pi->long_name, &ds) < 0)
            goto done;
        if (fpeg_h5u_attr_double(u, ds, "search_min", o->lo[j]) < 0 ||
            fpeg_h5u_attr_double(u, ds, "search_max", o->hi[j]) < 0 ||
            fpeg_opt_h5_finish(u, ds, scale, pi->name) < 0)
            goto done;
    }
    snprintf(lname, sizeof lname, "objective: %s (%s)", oi->long_name,
             o->sense > 0 ? "maximized" : "minimized");
    if (fpeg_opt_h5_var(u, f, scale, "objective", H5T_IEEE_F64LE,
                        H5T_NATIVE_DOUBLE, n, e->objective,
                        fpeg_dim_si_unit(oi->dim), lname, &ds) < 0)
        goto done;
    if (fpeg_h5u_attr_str(u, ds, "output", oi->name) < 0 ||
        fpeg_h5u_attr_str(u, ds, "sense",
                          o->sense > 0 ? "maximize" : "minimize") < 0 ||
        fpeg_opt_h5_finish(u, ds, scale, "objective") < 0)
        goto done;
    if (fpeg_opt_h5_var(u, f, scale, "feasible", H5T_STD_I8LE, H5T_NATIVE_SCHAR,
                        n, e->feasible, NULL,
                        "status ok and every constraint met", &ds) < 0)
        goto done;
    if (fpeg_h5u_attr_array(u, ds, "flag_values", H5T_STD_I8LE,
                            H5T_NATIVE_SCHAR, 2, fpeg_opt_h5_feas_values) < 0 ||
        fpeg_h5u_attr_str(u, ds, "flag_meanings", "infeasible feasible") < 0 ||
        fpeg_opt_h5_finish(u, ds, scale, "feasible") < 0)
        goto done;
    if (fpeg_opt_h5_var(u, f, scale, "status", H5T_STD_I8LE, H5T_NATIVE_SCHAR,
                        n, e->status, NULL, "case status", &ds) < 0)
        goto done;
    if (fpeg_h5u_status_flags(u, ds) < 0 ||
        fpeg_opt_h5_finish(u, ds, scale, "status") < 0)
        goto done;
    for (j = 0; j < o->ncons; j++) {
        const fpeg_output_info *ci =
            fpeg_output_info_get((fpeg_output_id)o->con_output[j]);
        for (i = 0; i < n; i++)
            col[i] = e->cons[i * (size_t)e->ncons + (size_t)j];
        int fit = fpeg_opt_is_fit_entry(o, j);
        snprintf(name, sizeof name, "%s_%s", fit ? "fit" : "constraint",
                 ci->name);
        snprintf(lname, sizeof lname, "%s: %s",
                 fit ? "fitted output" : "constrained output", ci->long_name);
        if (fpeg_opt_h5_var(u, f, scale, name, H5T_IEEE_F64LE,
                            H5T_NATIVE_DOUBLE, n, col,
                            fpeg_dim_si_unit(ci->dim), lname, &ds) < 0)
            goto done;
        if ((!isnan(o->con_min[j]) &&
             fpeg_h5u_attr_double(u, ds, "constraint_min", o->con_min[j]) <
                 0) ||
            (!isnan(o->con_max[j]) &&
             fpeg_h5u_attr_double(u, ds, "constraint_max", o->con_max[j]) <
                 0) ||
            (fit && (fpeg_h5u_attr_double(
                         u, ds, "fit_target",
                         o->fit_target[j - (o->ncons - o->nfit)]) < 0 ||
                     fpeg_h5u_attr_double(
                         u, ds, "fit_weight",
                         o->fit_weight[j - (o->ncons - o->nfit)]) < 0)) ||
            fpeg_h5u_attr_str(u, ds, "output", ci->name) < 0 ||
            fpeg_opt_h5_finish(u, ds, scale, name) < 0)
            goto done;
    }
    rc = 0;
done:
    if (scale >= 0 && H5Dclose(scale) < 0 && rc == 0)
        rc = fpeg_h5u_fail(u, "H5Dclose", "eval");
    free(idx);
    free(col);
    return rc;
}

/* A group whose attributes are the design's variables and outputs (SI). */
static int fpeg_opt_h5_design(fpeg_h5u *u, hid_t f, const char *gname,
                              const fpeg_opt_result *r, const fpeg_result *res,
                              int steps)
{
    const unsigned order = H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED;
    const fpeg_spec_opt *o = &r->opt;
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE), g = -1;
    int rc = 0, j, i;
    if (gcpl < 0 || H5Pset_link_creation_order(gcpl, order) < 0 ||
        H5Pset_attr_creation_order(gcpl, order) < 0) {
        if (gcpl >= 0)
            H5Pclose(gcpl);
        return fpeg_h5u_fail(u, "H5Pcreate/H5Pset_link_creation_order", gname);
    }
    g = H5Gcreate2(f, gname, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    if (g < 0)
        return fpeg_h5u_fail(u, "H5Gcreate2", gname);
    for (j = 0; j < o->nvars; j++)
        rc |= fpeg_h5u_attr_double(u, g, fpeg_opt_h5_var_name(r, j),
                                   r->best_x[j]);
    for (i = 0; i < FPEG_OUT_COUNT; i++) {
        const char *name = fpeg_output_info_get((fpeg_output_id)i)->name;
        int taken = 0;
        if (!fpeg_output_defined(r->model, (fpeg_output_id)i))
            continue;
        for (j = 0; j < o->nvars; j++)
            if (strcmp(name, fpeg_opt_h5_var_name(r, j)) == 0)
                taken = 1; /* dp_comb, q_comb as variables */
        if (!taken)
            rc |= fpeg_h5u_attr_double(u, g, name, res->v[i]);
    }
    rc |= fpeg_h5u_attr_str(u, g, "status", fpeg_status_str(res->status));
    rc |= fpeg_h5u_attr_int(u, g, "steps_per_cycle", steps);
    rc |= fpeg_h5u_attr_int(u, g, "start", (int)r->evals.start[r->best_eval]);
    rc |= fpeg_h5u_attr_int(u, g, "eval", (int)r->best_eval);
    if (H5Gclose(g) < 0 && rc == 0)
        rc = fpeg_h5u_fail(u, "H5Gclose", gname);
    return rc ? FPEG_EIO : 0;
}

int fpeg_opt_write_h5(const char *path, const fpeg_opt_result *r,
                      const fpeg_h5_meta *meta, char *err, size_t errlen)
{
    fpeg_h5u u;
    fpeg_fileio_tmp tmp;
    hid_t f = -1;
    fpeg_h5u_begin(&u, path, err, errlen);
    if (!path || !path[0] || !r) {
        fpeg_h5u_failf(&u, FPEG_EINVAL, "no output path or result given");
        goto done;
    }
    /* upper bound: each evaluation's variables, constraints and outputs as
     * doubles, and the metadata (see fpeg_h5u_create) */
    size_t bound = r->evals.n * 8u *
                       (size_t)(r->evals.nvars + r->evals.ncons + 8) +
                   ((size_t)4 << 20);
    f = fpeg_h5u_create(&u, &tmp, path, bound);
    if (f < 0)
        goto done;
    if (fpeg_opt_h5_root(&u, f, r, meta) < 0 ||
        fpeg_opt_h5_body(&u, f, r) < 0 ||
        (r->found &&
         (fpeg_opt_h5_design(&u, f, "best", r, &r->best, r->best_steps) < 0 ||
          fpeg_opt_h5_design(&u, f, "best_refined", r, &r->refined,
                             r->refine_steps) < 0))) {
        fpeg_h5u_discard(&u, f, &tmp);
        goto done;
    }
    fpeg_h5u_commit(&u, f, &tmp);
done:
    fpeg_h5u_end(&u);
    return u.code;
}
