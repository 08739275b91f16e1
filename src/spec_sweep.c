/* fpeg: the sweep sections of a spec: axes (a grid), design (lhs, sobol,
 * random through src/design.h) and cases (a CSV file, src/spec_csv.c).
 * Grid values: linear from + (to - from) i / (num - 1), log
 * from (to / from)^(i / (num - 1)), the end points exact. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "design.h"
#include "fail.h"
#include "sha256.h"
#include "spec_impl.h"

typedef struct {
    double v;
    size_t i;
} fpeg_spec_vi;

static int fpeg_spec_vi_cmp(const void *a, const void *b)
{
    const fpeg_spec_vi *x = a, *y = b;
    if (x->v != y->v)
        return x->v < y->v ? -1 : 1;
    return (x->i > y->i) - (x->i < y->i);
}

/* ------------------------------------------------------------------- grids */

/* Refuses a grid whose case count would pass the limit, before the axis
 * of n points is allocated. */
static int fpeg_spec_grid_room(fpeg_spec_ctx *c, yaml_node_t *at,
                               const char *name, double n)
{
    if (c->grid_count * n > (double)FPEG_SPEC_MAX_CASES)
        return fpeg_sy_fail(c, at,
                            "axis '%s': the grid would have %.0f cases, "
                            "more than the limit of %u",
                            name, c->grid_count * n, FPEG_SPEC_MAX_CASES);
    return 0;
}

static int fpeg_spec_grid_axis(fpeg_spec_ctx *c, yaml_node_t *key,
                               yaml_node_t *v, int id, fpeg_spec_axis *ax)
{
    static const char *const keys[] = {"from", "to", "num", "spacing",
                                       "values"};
    const fpeg_param_info *info = fpeg_param_info_get((fpeg_param_id)id);
    char where[96];
    yaml_node_t *kv, *vfrom, *vto, *vnum, *vsp, *vvals;
    double from, to;
    long num;
    snprintf(where, sizeof where, "axis '%s'", info->name);
    ax->param = id;
    if (v->type != YAML_MAPPING_NODE)
        return fpeg_sy_fail(c, v,
                            "axis '%s': expected {from: A, to: B, num: N} or "
                            "{values: [...]}, found %s",
                            info->name, fpeg_sy_node_what(v));
    if (fpeg_sy_check_mapping(c, v, where, keys, 5))
        return -1;
    vvals = fpeg_sy_find(c, v, "values", &kv);
    if (vvals) {
        yaml_node_item_t *it;
        size_t n;
        static const char *const others[] = {"from", "to", "num", "spacing"};
        for (int i = 0; i < 4; i++) {
            yaml_node_t *ko;
            if (fpeg_sy_find(c, v, others[i], &ko))
                return fpeg_sy_fail(c, ko,
                                    "axis '%s': '%s' cannot be combined "
                                    "with 'values' (line %zu)",
                                    info->name, others[i], fpeg_sy_line(kv));
        }
        if (vvals->type != YAML_SEQUENCE_NODE)
            return fpeg_sy_fail(c, vvals,
                                "axis '%s': values: expected a list [a, b, "
                                "...], found %s",
                                info->name, fpeg_sy_node_what(vvals));
        n = (size_t)(vvals->data.sequence.items.top -
                     vvals->data.sequence.items.start);
        if (n == 0)
            return fpeg_sy_fail(
                c, vvals, "axis '%s': values: the list is empty", info->name);
        if (fpeg_spec_grid_room(c, vvals, info->name, (double)n))
            return -1;
        ax->values = malloc(n * sizeof *ax->values);
        if (!ax->values)
            return fpeg_sy_fail(c, vvals, "out of memory");
        ax->n = 0;
        for (it = vvals->data.sequence.items.start;
             it < vvals->data.sequence.items.top; it++) {
            yaml_node_t *e = fpeg_sy_node(c, *it);
            double x;
            if (fpeg_sy_value(c, e, ax->param, &x))
                return -1;
            ax->values[ax->n++] = x;
        }
        /* duplicates: sort (value, position) pairs, O(n log n) */
        fpeg_spec_vi *vi = malloc(n * sizeof *vi);
        if (!vi)
            return fpeg_sy_fail(c, vvals, "out of memory");
        for (size_t j = 0; j < n; j++) {
            vi[j].v = ax->values[j];
            vi[j].i = j;
        }
        qsort(vi, n, sizeof *vi, fpeg_spec_vi_cmp);
        size_t first = 0, dup = 0;
        int found = 0;
        for (size_t j = 1; j < n; j++)
            if (vi[j].v == vi[j - 1].v && (!found || vi[j].i < dup)) {
                /* the earliest-written repeat, named against its first */
                size_t k = j - 1;
                while (k > 0 && vi[k - 1].v == vi[j].v)
                    k--;
                first = vi[k].i;
                dup = vi[j].i;
                found = 1;
            }
        free(vi);
        if (found) {
            yaml_node_t *e =
                fpeg_sy_node(c, vvals->data.sequence.items.start[dup]);
            yaml_node_t *e0 =
                fpeg_sy_node(c, vvals->data.sequence.items.start[first]);
            return fpeg_sy_fail(
                c, e,
                "axis '%s': duplicate value '%s' (the same as '%s' at "
                "line %zu, column %zu)",
                info->name, fpeg_sy_text(e), fpeg_sy_text(e0), fpeg_sy_line(e0),
                (size_t)e0->start_mark.column + 1);
        }
        return 0;
    }

    vfrom = fpeg_sy_find(c, v, "from", NULL);
    vto = fpeg_sy_find(c, v, "to", NULL);
    vnum = fpeg_sy_find(c, v, "num", NULL);
    vsp = fpeg_sy_find(c, v, "spacing", &kv);
    if (!vfrom || !vto || !vnum)
        return fpeg_sy_fail(c, key,
                            "axis '%s': missing key '%s' (an axis is "
                            "{from: A, to: B, num: N} or {values: [...]})",
                            info->name,
                            !vfrom ? "from"
                            : !vto ? "to"
                                   : "num");
    if (fpeg_sy_not_choice(c, key, ax->param, "axis") ||
        fpeg_sy_quantity(c, vfrom, info->dim, info->name, &from) ||
        fpeg_sy_quantity(c, vto, info->dim, info->name, &to))
        return -1;
    if (fpeg_sy_integer(c, vnum, "num", 1, (long)FPEG_SPEC_MAX_CASES, &num))
        return -1;
    if (vsp) {
        static const char *const kinds[] = {"linear", "log"};
        char hint[96];
        const char *t = fpeg_sy_scalar(c, vsp, "spacing");
        if (!t)
            return -1;
        if (strcmp(t, "log") == 0)
            ax->log_spacing = 1;
        else if (strcmp(t, "linear") != 0) {
            fpeg_sy_hint(t, kinds, 2, hint, sizeof hint);
            return fpeg_sy_fail(c, vsp, "axis '%s': unknown spacing '%s' %s",
                                info->name, t, hint);
        }
    }
    if (from > to)
        return fpeg_sy_check_order(c, vfrom, vto, from, to, where, "from", "to",
                                   0);
    if (from == to && num > 1)
        return fpeg_sy_fail(c, vto,
                            "axis '%s': empty range: from '%s' equals to "
                            "'%s' but num is %ld (use num: 1, or values:)",
                            info->name, fpeg_sy_text(vfrom), fpeg_sy_text(vto),
                            num);
    if (ax->log_spacing && !(from > 0))
        return fpeg_sy_fail(c, vfrom,
                            "axis '%s': log spacing needs from and to above "
                            "zero, found from '%s'",
                            info->name, fpeg_sy_text(vfrom));
    if (fpeg_spec_grid_room(c, vnum, info->name, (double)num))
        return -1;
    ax->n = (size_t)num;
    ax->values = malloc(ax->n * sizeof *ax->values);
    if (!ax->values)
        return fpeg_sy_fail(c, v, "out of memory");
    ax->values[0] = from;
    for (size_t i = 1; i < ax->n; i++) {
        double t = (double)i / (double)(ax->n - 1);
        ax->values[i] =
            ax->log_spacing ? from * pow(to / from, t) : from + (to - from) * t;
    }
    if (ax->n > 1)
        ax->values[ax->n - 1] = to;
    /* A range narrower than num steps of a double repeats coordinates (a
     * `values:` list with duplicates is refused the same way). */
    for (size_t i = 1; i < ax->n; i++)
        if (!(ax->values[i] > ax->values[i - 1]))
            return fpeg_sy_fail(
                c, vnum,
                "axis '%s': the %ld points from %s to %s repeat the value %s "
                "(points %zu and %zu): the range is too narrow for a double; "
                "use fewer points or a wider range",
                info->name, num, fpeg_num(from).s, fpeg_num(to).s,
                fpeg_num(ax->values[i]).s, i, i + 1);
    return 0;
}

int fpeg_spec_sec_axes(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v)
{
    fpeg_spec *s = c->s;
    yaml_node_pair_t *p;
    double count = 1.0;
    if (fpeg_sy_check_keys(c, v, "axes", NULL, 0, fpeg_sy_param_key))
        return -1;
    if (fpeg_sy_mapping_size(v) == 0)
        return fpeg_sy_fail(c, key,
                            "axes: at least one axis is needed, e.g. "
                            "stroke: {from: 30 mm, to: 36 mm, num: 7}");
    s->kind = FPEG_SPEC_GRID;
    c->grid_count = 1.0;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_sy_node(c, p->key),
                    *val = fpeg_sy_node(c, p->value);
        int id = fpeg_sy_param(c, k);
        if (id < 0)
            return -1;
        if (fpeg_sy_claim(c, id, k, "an axis"))
            return -1;
        s->naxes++;
        if (fpeg_spec_grid_axis(c, k, val, id, &s->axes[s->naxes - 1]))
            return -1;
        count *= (double)s->axes[s->naxes - 1].n;
        c->grid_count = count;
    }
    if (count > (double)FPEG_SPEC_MAX_CASES)
        return fpeg_sy_fail(c, key,
                            "axes: the grid has %.0f cases, more than the "
                            "limit of %u",
                            count, FPEG_SPEC_MAX_CASES);
    return 0;
}

/* ----------------------------------------------------------------- designs */

int fpeg_spec_sec_design(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v)
{
    static const char *const keys[] = {"kind", "samples", "seed", "ranges"};
    static const char *const kinds[] = {"lhs", "sobol", "random"};
    fpeg_spec *s = c->s;
    yaml_node_t *vkind, *vsamples, *vseed, *vranges, *kranges;
    yaml_node_pair_t *p;
    const char *kind;
    char hint[128];
    long samples;
    if (fpeg_sy_check_mapping(c, v, "design", keys, 4))
        return -1;
    s->kind = FPEG_SPEC_DESIGN;
    vkind = fpeg_sy_find(c, v, "kind", NULL);
    vsamples = fpeg_sy_find(c, v, "samples", NULL);
    vseed = fpeg_sy_find(c, v, "seed", NULL);
    vranges = fpeg_sy_find(c, v, "ranges", &kranges);
    if (!vkind || !vsamples || !vranges)
        return fpeg_sy_fail(c, key,
                            "design: missing key '%s' (a design is {kind: "
                            "lhs | sobol | random, samples: N, seed: S, "
                            "ranges: {NAME: {from: A, to: B}, ...}})",
                            !vkind      ? "kind"
                            : !vsamples ? "samples"
                                        : "ranges");
    kind = fpeg_sy_scalar(c, vkind, "kind");
    if (!kind)
        return -1;
    if (!fpeg_design_kind_known(kind)) {
        fpeg_sy_hint(kind, kinds, 3, hint, sizeof hint);
        return fpeg_sy_fail(c, vkind, "design: unknown kind '%s' %s", kind,
                            hint);
    }
    snprintf(s->design_kind, sizeof s->design_kind, "%s", kind);
    if (fpeg_sy_integer(c, vsamples, "samples", 1, (long)FPEG_SPEC_MAX_ROWS,
                        &samples))
        return -1;
    if (vseed && fpeg_sy_seed(c, vseed, "seed", &s->seed))
        return -1;
    if (fpeg_sy_check_keys(c, vranges, "ranges", NULL, 0, fpeg_sy_param_key))
        return -1;
    if (fpeg_sy_mapping_size(vranges) == 0)
        return fpeg_sy_fail(c, kranges,
                            "ranges: at least one parameter range is "
                            "needed, e.g. stroke: {from: 30 mm, to: 36 mm}");
    for (p = vranges->data.mapping.pairs.start;
         p < vranges->data.mapping.pairs.top; p++) {
        static const char *const rkeys[] = {"from", "to"};
        int id = fpeg_sy_param_range(
            c, p, "range", "a design range", "{from: A, to: B}", rkeys, 2,
            &s->range_lo[s->nvary], &s->range_hi[s->nvary]);
        if (id < 0)
            return -1;
        s->vary_param[s->nvary++] = id;
    }
    if (strcmp(kind, "sobol") == 0 && s->nvary > FPEG_SPEC_SOBOL_MAX_DIM)
        return fpeg_sy_fail(c, kranges,
                            "design: sobol supports at most %d ranges, "
                            "found %d",
                            FPEG_SPEC_SOBOL_MAX_DIM, s->nvary);
    s->ncases = (size_t)samples;
    s->vary_values = malloc(s->ncases * (size_t)s->nvary * sizeof(double));
    if (!s->vary_values ||
        fpeg_design_fill(kind, s->ncases, s->nvary, s->range_lo, s->range_hi,
                         s->seed, s->vary_values))
        return fpeg_sy_fail(c, v, "design: out of memory for %zu samples",
                            s->ncases);
    return 0;
}

/* ------------------------------------------------------------------- cases */

int fpeg_spec_sec_cases(fpeg_spec_ctx *c, yaml_node_t *v)
{
    fpeg_spec *s = c->s;
    const char *file = fpeg_sy_scalar(c, v, "cases");
    const char *slash;
    char *text = NULL, why[128];
    size_t len, dirlen, flen;
    int rc;
    if (!file)
        return -1;
    if (file[0] == '\0' || fpeg_sy_is_null(v))
        return fpeg_sy_fail(c, v,
                            "cases: the name of a CSV file is needed "
                            "(relative to the spec's folder)");
    s->kind = FPEG_SPEC_CASES;
    slash = strrchr(c->path, '/');
    dirlen = (file[0] == '/' || !slash) ? 0 : (size_t)(slash - c->path) + 1;
    flen = strlen(file);
    s->cases_path = malloc(dirlen + flen + 1);
    if (!s->cases_path)
        return fpeg_sy_fail(c, v, "out of memory");
    memcpy(s->cases_path, c->path, dirlen);
    memcpy(s->cases_path + dirlen, file, flen + 1);
    if (fpeg_spec_read_file(s->cases_path, FPEG_SPEC_MAX_CSV_BYTES, &text, &len,
                            why, sizeof why))
        return fpeg_sy_fail(c, v, "cases: cannot read '%s': %s", s->cases_path,
                            why);
    fpeg_sha256_hex(text, len, s->cases_sha256);
    rc = fpeg_spec_csv_parse(text, len, s->cases_path, s->fixed,
                             FPEG_SPEC_MAX_ROWS, &s->nvary, s->vary_param,
                             &s->ncases, &s->vary_values, c->err, c->errlen, s);
    free(text);
    return rc;
}
