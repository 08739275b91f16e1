/* fpeg: the plan of a sweep spec, as `fpeg sweep check` prints it
 * (fpeg_spec_print_plan, fpeg_spec_print_integrator in spec.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fpeg/params.h"
#include "fpeg/spec.h"

/* How engineers read a quantity: mm, bar, degC, MJ/kg, %.  NULL unit: the
 * SI unit is already the display unit. */
typedef struct {
    const char *unit;
    double scale, offset; /* display = SI * scale + offset */
} display_unit;

static display_unit display_for(fpeg_dim dim, const char *name)
{
    display_unit d;
    d.unit = fpeg_display_unit(dim, name, &d.scale, &d.offset);
    return d;
}

/* "  p_intake      41  120000 .. 200000 Pa  (1.2 .. 2 bar)  linear" */
static void print_dimension(FILE *f, int param, size_t n, const double *v,
                            size_t stride, const char *note)
{
    const fpeg_param_info *pi = fpeg_param_info_get((fpeg_param_id)param);
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        double x = v[i * stride];
        if (x < lo)
            lo = x;
        if (x > hi)
            hi = x;
    }
    const char *si = pi->dim == FPEG_DIM_NONE ? "" : fpeg_dim_si_unit(pi->dim);
    char range[160], disp[160] = "";
    if (pi->dim == FPEG_DIM_CHOICE) { /* the names, in the axis order */
        range[0] = '\0';
        for (size_t i = 0; i < n && i < 8; i++) {
            const char *name =
                fpeg_param_choice_str((fpeg_param_id)param, v[i * stride]);
            size_t used = strlen(range);
            snprintf(range + used, sizeof range - used, "%s%s", i ? ", " : "",
                     name ? name : "?");
        }
    } else if (n == 1)
        snprintf(range, sizeof range, "%.6g %s", lo, si);
    else
        snprintf(range, sizeof range, "%.6g .. %.6g %s", lo, hi, si);
    display_unit d = display_for(pi->dim, pi->name);
    if (d.unit) {
        if (n == 1)
            snprintf(disp, sizeof disp, "(%.6g %s)", lo * d.scale + d.offset,
                     d.unit);
        else
            snprintf(disp, sizeof disp, "(%.6g .. %.6g %s)",
                     lo * d.scale + d.offset, hi * d.scale + d.offset, d.unit);
    }
    char line[512];
    snprintf(line, sizeof line, "  %-16s %8zu  %-28s %-22s %s", pi->name, n,
             range, disp, note ? note : "");
    size_t len = strlen(line);
    while (len > 0 && line[len - 1] == ' ')
        line[--len] = '\0';
    fprintf(f, "%s\n", line);
}

void fpeg_spec_print_integrator(const fpeg_spec *s, FILE *f)
{
    const fpeg_integrator *in = &s->integ;
    char tmax[48];
    if (in->t_max > 0)
        snprintf(tmax, sizeof tmax, "%g s", in->t_max);
    else
        snprintf(tmax, sizeof tmax, "2000/f_n");
    fprintf(f,
            "integrator  steps_per_cycle %d, rtol %g, max_cycles %d, t_max %s, "
            "accelerate %s, time_transform %s",
            in->steps_per_cycle, in->rtol, in->max_cycles, tmax,
            in->accelerate ? "yes" : "no", in->time_transform ? "yes" : "no");
    if (s->model == FPEG_MODEL_REALGAS)
        fprintf(f, ", gamma_model %s",
                s->base.gamma_model == FPEG_GAMMA_MODEL_CONSTANT ? "constant"
                                                                 : "nasa");
    fputc('\n', f);
}

void fpeg_spec_print_plan(const fpeg_spec *s, FILE *f)
{
    fprintf(f, "spec        %s\n", s->path);
    fprintf(f, "sha256      %s\n", s->sha256);
    if (s->title)
        fprintf(f, "title       %s\n", s->title);
    fprintf(f, "model       %s\n", fpeg_model_str(s->model));
    if (s->kind == FPEG_SPEC_GRID) {
        fprintf(
            f,
            "kind        grid, %d dimension%s (C order, the last fastest):\n",
            s->naxes, s->naxes == 1 ? "" : "s");
        for (int k = 0; k < s->naxes; k++) {
            const fpeg_spec_axis *a = &s->axes[k];
            print_dimension(f, a->param, a->n, a->values, 1,
                            a->log_spacing ? "log spacing" : "");
        }
    } else {
        if (s->kind == FPEG_SPEC_DESIGN)
            fprintf(f,
                    "kind        design %s, %zu samples, seed %llu, dimension "
                    "'case' over %d parameter%s:\n",
                    s->design_kind, s->ncases, (unsigned long long)s->seed,
                    s->nvary, s->nvary == 1 ? "" : "s");
        else
            fprintf(f,
                    "kind        cases from %s (sha256 %s), dimension 'case' "
                    "over %d parameter%s:\n",
                    s->cases_path ? s->cases_path : "?", s->cases_sha256,
                    s->nvary, s->nvary == 1 ? "" : "s");
        for (int k = 0; k < s->nvary; k++)
            print_dimension(f, s->vary_param[k], s->ncases, s->vary_values + k,
                            (size_t)s->nvary, NULL);
    }
    int nfixed = 0;
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        if (s->fixed[i]) {
            const fpeg_param_info *pi = fpeg_param_info_get((fpeg_param_id)i);
            const char *u = fpeg_dim_si_unit(pi->dim);
            double v = fpeg_param_value(&s->base, (fpeg_param_id)i);
            const char *choice = fpeg_param_choice_str((fpeg_param_id)i, v);
            if (choice)
                fprintf(f, "%s%s = %s", nfixed ? ", " : "fixed       ",
                        pi->name, choice);
            else
                fprintf(f, "%s%s = %.6g%s%s", nfixed ? ", " : "fixed       ",
                        pi->name, v, strcmp(u, "1") ? " " : "",
                        strcmp(u, "1") ? u : "");
            nfixed++;
        }
    if (nfixed)
        fputc('\n', f);
}
