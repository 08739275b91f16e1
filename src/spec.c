/* fpeg: sweep and optimisation specs (include/fpeg/spec.h).
 *
 * The YAML is read with libyaml's document API (yaml_parser_load), so every
 * node keeps its start mark and every message can point at what the user
 * wrote: "FILE:LINE:COLUMN: message", 1-based.  All checks happen here, before
 * anything runs: unknown keys and names (with a suggestion), wrong types,
 * units of the wrong dimension, empty or inverted ranges, names given twice.
 * Grid values: linear from + (to - from) i / (num - 1), log
 * from (to / from)^(i / (num - 1)), the end points exact. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/spec.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <yaml.h>

#include "fail.h"
#include "sha256.h"
#include "spec_impl.h"

#if defined(__GNUC__)
#define FPEG_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define FPEG_PRINTF(f, a)
#endif

/* Optimizer defaults (documented in spec.h). */
#define FPEG_OPT_DEFAULT_STARTS    1
#define FPEG_OPT_DEFAULT_MAX_EVALS 1000
#define FPEG_OPT_DEFAULT_XTOL_REL  1e-6
#define FPEG_OPT_MAX_STARTS        1000000
#define FPEG_DEFAULT_SEED          1
#define FPEG_INTEG_MAX_STEPS       100000000L
#define FPEG_INTEG_MAX_CYCLES      100000000L

/* Who holds a parameter: fixed, an axis, a design range, a column, a
 * variable.  A parameter may have one role only. */
typedef struct {
    const char *path;
    yaml_document_t *doc;
    char *err;
    size_t errlen;
    fpeg_spec *s;
    yaml_node_t *claim_key[FPEG_PARAM_COUNT];
    const char *claim_role[FPEG_PARAM_COUNT];
    double grid_count; /* cases of the axes parsed so far */
} fpeg_spec_ctx;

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

/* ---------------------------------------------------------------- messages */

FPEG_PRINTF(4, 0)
static int fpeg_spec_vfail(const fpeg_spec_ctx *c, size_t line, size_t col,
                           const char *fmt, va_list ap)
{
    int used;
    if (!c->err || c->errlen == 0)
        return -1;
    used = snprintf(c->err, c->errlen, "%s:%zu:%zu: ", c->path, line, col);
    if (used < 0 || (size_t)used >= c->errlen)
        return -1;
    vsnprintf(c->err + used, c->errlen - (size_t)used, fmt, ap);
    return -1;
}

FPEG_PRINTF(4, 5)
static int fpeg_spec_fail_at(const fpeg_spec_ctx *c, size_t line, size_t col,
                             const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fpeg_spec_vfail(c, line, col, fmt, ap);
    va_end(ap);
    return -1;
}

/* A message at node n's first character. */
FPEG_PRINTF(3, 4)
static int fpeg_spec_fail(const fpeg_spec_ctx *c, const yaml_node_t *n,
                          const char *fmt, ...)
{
    va_list ap;
    size_t line = n ? n->start_mark.line + 1 : 1;
    size_t col = n ? n->start_mark.column + 1 : 1;
    va_start(ap, fmt);
    fpeg_spec_vfail(c, line, col, fmt, ap);
    va_end(ap);
    return -1;
}

static size_t fpeg_line(const yaml_node_t *n)
{
    return n->start_mark.line + 1;
}

static const char *fpeg_node_what(const yaml_node_t *n)
{
    switch (n->type) {
    case YAML_MAPPING_NODE:
        return "a mapping";
    case YAML_SEQUENCE_NODE:
        return "a list";
    case YAML_SCALAR_NODE:
        return "a single value";
    case YAML_NO_NODE:
        break;
    }
    return "nothing";
}

/* "(did you mean 'x'?)" or "(expected one of: a, b, c)". */
static void fpeg_hint(const char *word, const char *const *names, int n,
                      char *buf, size_t len)
{
    const char *near = fpeg_suggest(word, names, n);
    size_t used;
    if (near) {
        snprintf(buf, len, "(did you mean '%s'?)", near);
        return;
    }
    snprintf(buf, len, "(expected one of:");
    for (int i = 0; i < n; i++) {
        used = strlen(buf);
        snprintf(buf + used, len - used, "%s %s", i ? "," : "", names[i]);
    }
    used = strlen(buf);
    snprintf(buf + used, len - used, ")");
}

/* ------------------------------------------------------------- YAML access */

static yaml_node_t *fpeg_node(const fpeg_spec_ctx *c, int index)
{
    return yaml_document_get_node(c->doc, index);
}

static const char *fpeg_text(const yaml_node_t *n)
{
    return (const char *)n->data.scalar.value;
}

/* YAML's null: an empty plain scalar, ~ or null. */
static int fpeg_is_null(const yaml_node_t *n)
{
    const char *t;
    if (n->type != YAML_SCALAR_NODE ||
        n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        return 0;
    t = fpeg_text(n);
    return t[0] == '\0' || strcmp(t, "~") == 0 || strcmp(t, "null") == 0 ||
           strcmp(t, "Null") == 0 || strcmp(t, "NULL") == 0;
}

static const char *fpeg_scalar(const fpeg_spec_ctx *c, yaml_node_t *n,
                               const char *what)
{
    if (n->type != YAML_SCALAR_NODE) {
        fpeg_spec_fail(c, n, "%s: expected a single value, found %s", what,
                       fpeg_node_what(n));
        return NULL;
    }
    if (strlen(fpeg_text(n)) != n->data.scalar.length) {
        fpeg_spec_fail(c, n, "%s: the value contains a NUL character", what);
        return NULL;
    }
    return fpeg_text(n);
}

/* Checks that n is a mapping whose keys are names, each once, and (when
 * allowed is not NULL) each one of allowed.  where: "in axis 'stroke'" or
 * NULL at the top level. */
static int fpeg_check_mapping(const fpeg_spec_ctx *c, yaml_node_t *n,
                              const char *where, const char *const *allowed,
                              int nallowed)
{
    yaml_node_pair_t *a, *b;
    char hint[256];
    if (n->type != YAML_MAPPING_NODE) {
        if (where)
            return fpeg_spec_fail(c, n,
                                  "%s: expected a mapping (NAME: value, ...), "
                                  "found %s",
                                  where, fpeg_node_what(n));
        return fpeg_spec_fail(c, n,
                              "a spec is a mapping of keys (model:, axes:, "
                              "...), found %s",
                              fpeg_node_what(n));
    }
    for (a = n->data.mapping.pairs.start; a < n->data.mapping.pairs.top; a++) {
        yaml_node_t *k = fpeg_node(c, a->key);
        const char *name;
        if (k->type != YAML_SCALAR_NODE)
            return fpeg_spec_fail(c, k, "a key must be a name, found %s",
                                  fpeg_node_what(k));
        name = fpeg_text(k);
        for (b = n->data.mapping.pairs.start; b < a; b++) {
            yaml_node_t *k0 = fpeg_node(c, b->key);
            if (strcmp(fpeg_text(k0), name) == 0)
                return fpeg_spec_fail(c, k,
                                      "duplicate key '%s'%s%s (first at line "
                                      "%zu)",
                                      name, where ? " in " : "",
                                      where ? where : "", fpeg_line(k0));
        }
        if (allowed) {
            int found = 0;
            for (int i = 0; i < nallowed && !found; i++)
                found = strcmp(name, allowed[i]) == 0;
            if (!found) {
                fpeg_hint(name, allowed, nallowed, hint, sizeof hint);
                return fpeg_spec_fail(c, k, "unknown key '%s'%s%s %s", name,
                                      where ? " in " : "", where ? where : "",
                                      hint);
            }
        }
    }
    return 0;
}

/* The value under key `name` of mapping n, or NULL; *key gets the key node. */
static yaml_node_t *fpeg_find(const fpeg_spec_ctx *c, yaml_node_t *n,
                              const char *name, yaml_node_t **key)
{
    yaml_node_pair_t *p;
    for (p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_node(c, p->key);
        if (k->type == YAML_SCALAR_NODE && strcmp(fpeg_text(k), name) == 0) {
            if (key)
                *key = k;
            return fpeg_node(c, p->value);
        }
    }
    if (key)
        *key = NULL;
    return NULL;
}

static size_t fpeg_mapping_size(const yaml_node_t *n)
{
    return (size_t)(n->data.mapping.pairs.top - n->data.mapping.pairs.start);
}

/* ------------------------------------------------------------------ values */

/* A quantity of dimension dim ("35 mm", "1.2bar", 0.5) into SI. */
static int fpeg_quantity(const fpeg_spec_ctx *c, yaml_node_t *n, fpeg_dim dim,
                         const char *what, double *out)
{
    char msg[256];
    const char *t = fpeg_scalar(c, n, what);
    if (!t)
        return -1;
    if (fpeg_is_null(n))
        return fpeg_spec_fail(c, n,
                              "%s: a value is needed (a number, with a "
                              "unit or in %s)",
                              what, fpeg_dim_si_unit(dim));
    if (fpeg_unit_parse(t, dim, out, msg, sizeof msg))
        return fpeg_spec_fail(c, n, "%s: %s", what, msg);
    return 0;
}

static int fpeg_integer(const fpeg_spec_ctx *c, yaml_node_t *n,
                        const char *what, long lo, long hi, long *out)
{
    const char *t = fpeg_scalar(c, n, what), *d;
    char *end;
    long v;
    if (!t)
        return -1;
    d = (*t == '+' || *t == '-') ? t + 1 : t;
    if (*d < '0' || *d > '9')
        return fpeg_spec_fail(c, n, "%s: expected a whole number, found '%s'",
                              what, t);
    errno = 0;
    v = strtol(t, &end, 10);
    if (*end != '\0')
        return fpeg_spec_fail(c, n, "%s: expected a whole number, found '%s'",
                              what, t);
    if (errno == ERANGE || v < lo || v > hi)
        return fpeg_spec_fail(c, n, "%s: must be between %ld and %ld, found %s",
                              what, lo, hi, t);
    *out = v;
    return 0;
}

static int fpeg_seed(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                     uint64_t *out)
{
    const char *t = fpeg_scalar(c, n, what);
    char *end;
    unsigned long long v;
    if (!t)
        return -1;
    if (*t < '0' || *t > '9')
        return fpeg_spec_fail(
            c, n, "%s: expected a whole number >= 0, found '%s'", what, t);
    errno = 0;
    v = strtoull(t, &end, 10);
    if (*end != '\0')
        return fpeg_spec_fail(
            c, n, "%s: expected a whole number >= 0, found '%s'", what, t);
    if (errno == ERANGE)
        return fpeg_spec_fail(c, n, "%s: %s is larger than 2^64 - 1", what, t);
    *out = (uint64_t)v;
    return 0;
}

static int fpeg_bool(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                     int *out)
{
    static const char *const yes[] = {"true", "True", "TRUE", "yes",
                                      "Yes",  "YES",  "on",   "On"};
    static const char *const no[] = {"false", "False", "FALSE", "no",
                                     "No",    "NO",    "off",   "Off"};
    const char *t = fpeg_scalar(c, n, what);
    if (!t)
        return -1;
    for (size_t i = 0; i < sizeof yes / sizeof yes[0]; i++) {
        if (strcmp(t, yes[i]) == 0) {
            *out = 1;
            return 0;
        }
        if (strcmp(t, no[i]) == 0) {
            *out = 0;
            return 0;
        }
    }
    return fpeg_spec_fail(c, n, "%s: expected true or false, found '%s'", what,
                          t);
}

/* A non-empty string, copied. */
static int fpeg_string(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                       char **out)
{
    const char *t = fpeg_scalar(c, n, what);
    if (!t)
        return -1;
    if (t[0] == '\0' || fpeg_is_null(n))
        return fpeg_spec_fail(c, n, "%s: a non-empty text is needed", what);
    *out = strdup(t);
    if (!*out)
        return fpeg_spec_fail(c, n, "%s: out of memory", what);
    return 0;
}

/* ------------------------------------------------------------------- names */

static int fpeg_param_names(const char **names)
{
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        names[i] = fpeg_param_info_get((fpeg_param_id)i)->name;
    return FPEG_PARAM_COUNT;
}

static int fpeg_output_names(const char **names)
{
    for (int i = 0; i < FPEG_OUT_COUNT; i++)
        names[i] = fpeg_output_info_get((fpeg_output_id)i)->name;
    return FPEG_OUT_COUNT;
}

/* A parameter name at key node k; -1 with a message if unknown. */
static int fpeg_spec_param(const fpeg_spec_ctx *c, yaml_node_t *k)
{
    const char *names[FPEG_PARAM_COUNT];
    char hint[512];
    const char *name = fpeg_text(k);
    int id = fpeg_param_find(name);
    if (id >= 0)
        return id;
    fpeg_hint(name, names, fpeg_param_names(names), hint, sizeof hint);
    fpeg_spec_fail(c, k, "unknown parameter '%s' %s", name, hint);
    return -1;
}

/* An output name at node n (a scalar); -1 with a message if unknown or not
 * defined for the spec's model. */
static int fpeg_spec_output(const fpeg_spec_ctx *c, yaml_node_t *n,
                            const char *what)
{
    const char *names[FPEG_OUT_COUNT];
    char hint[512];
    const char *name = fpeg_scalar(c, n, what);
    int id;
    if (!name)
        return -1;
    id = fpeg_output_find(name);
    if (id < 0) {
        fpeg_hint(name, names, fpeg_output_names(names), hint, sizeof hint);
        fpeg_spec_fail(c, n, "unknown output '%s' %s", name, hint);
        return -1;
    }
    if (!fpeg_output_defined(c->s->model, (fpeg_output_id)id)) {
        fpeg_spec_fail(c, n, "output '%s' is not defined for model %s", name,
                       fpeg_model_str(c->s->model));
        return -1;
    }
    return id;
}

/* Gives parameter id the role `role` (e.g. "an axis"), or fails if it has
 * one already. */
static int fpeg_claim(fpeg_spec_ctx *c, int id, yaml_node_t *key,
                      const char *role)
{
    if (c->claim_key[id])
        return fpeg_spec_fail(c, key, "'%s' is both %s (line %zu) and %s",
                              fpeg_text(key), c->claim_role[id],
                              fpeg_line(c->claim_key[id]), role);
    c->claim_key[id] = key;
    c->claim_role[id] = role;
    return 0;
}

/* A {from, to} pair of parameter or output `name`, checked from < to
 * (strict) or from <= to.  Messages point at the `to` node. */
static int fpeg_check_order(const fpeg_spec_ctx *c, yaml_node_t *lo_node,
                            yaml_node_t *hi_node, double lo, double hi,
                            const char *what, const char *lo_key,
                            const char *hi_key, int allow_equal)
{
    if (lo > hi)
        return fpeg_spec_fail(
            c, hi_node, "%s: inverted range: %s '%s' is above %s '%s'", what,
            lo_key, fpeg_text(lo_node), hi_key, fpeg_text(hi_node));
    if (lo == hi && !allow_equal)
        return fpeg_spec_fail(
            c, hi_node, "%s: empty range: %s '%s' equals %s '%s'", what, lo_key,
            fpeg_text(lo_node), hi_key, fpeg_text(hi_node));
    return 0;
}

/* -------------------------------------------------------------- top level */

static int fpeg_spec_model(fpeg_spec_ctx *c, yaml_node_t *root)
{
    const char *names[FPEG_MODEL_COUNT];
    char hint[256];
    yaml_node_t *v = fpeg_find(c, root, "model", NULL);
    const char *t;
    int m;
    for (int i = 0; i < FPEG_MODEL_COUNT; i++)
        names[i] = fpeg_model_str((fpeg_model)i);
    if (!v)
        return fpeg_spec_fail(c, root,
                              "missing key 'model' (one of: linear, ideal, "
                              "otto, realgas)");
    t = fpeg_scalar(c, v, "model");
    if (!t)
        return -1;
    m = fpeg_model_find(t);
    if (m < 0) {
        fpeg_hint(t, names, FPEG_MODEL_COUNT, hint, sizeof hint);
        return fpeg_spec_fail(c, v, "unknown model '%s' %s", t, hint);
    }
    c->s->model = (fpeg_model)m;
    return 0;
}

static int fpeg_spec_parameters(fpeg_spec_ctx *c, yaml_node_t *v)
{
    yaml_node_pair_t *p;
    if (fpeg_is_null(v))
        return 0;
    if (fpeg_check_mapping(c, v, "parameters", NULL, 0))
        return -1;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_node(c, p->key), *val = fpeg_node(c, p->value);
        int id = fpeg_spec_param(c, k);
        const fpeg_param_info *info;
        double x;
        if (id < 0)
            return -1;
        info = fpeg_param_info_get((fpeg_param_id)id);
        if (fpeg_quantity(c, val, info->dim, info->name, &x))
            return -1;
        if (fpeg_claim(c, id, k, "fixed under parameters"))
            return -1;
        *fpeg_param_ref(&c->s->base, (fpeg_param_id)id) = x;
        c->s->fixed[id] = 1;
    }
    return 0;
}

static int fpeg_spec_integrator(fpeg_spec_ctx *c, yaml_node_t *v)
{
    static const char *const keys[] = {
        "steps_per_cycle", "rtol",           "max_cycles", "t_max",
        "accelerate",      "time_transform", "gamma_model"};
    fpeg_integrator *in = &c->s->integ;
    yaml_node_pair_t *p;
    char msg[256];
    if (fpeg_is_null(v))
        return 0;
    if (fpeg_check_mapping(c, v, "integrator", keys,
                           (int)(sizeof keys / sizeof keys[0])))
        return -1;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_node(c, p->key), *val = fpeg_node(c, p->value);
        const char *name = fpeg_text(k);
        long l;
        if (strcmp(name, "steps_per_cycle") == 0) {
            if (fpeg_integer(c, val, name, 1, FPEG_INTEG_MAX_STEPS, &l))
                return -1;
            in->steps_per_cycle = (int)l;
        } else if (strcmp(name, "max_cycles") == 0) {
            if (fpeg_integer(c, val, name, 1, FPEG_INTEG_MAX_CYCLES, &l))
                return -1;
            in->max_cycles = (int)l;
        } else if (strcmp(name, "rtol") == 0) {
            if (fpeg_quantity(c, val, FPEG_DIM_NONE, name, &in->rtol))
                return -1;
        } else if (strcmp(name, "t_max") == 0) {
            if (fpeg_quantity(c, val, FPEG_DIM_TIME, name, &in->t_max))
                return -1;
        } else if (strcmp(name, "accelerate") == 0) {
            if (fpeg_bool(c, val, name, &in->accelerate))
                return -1;
        } else if (strcmp(name, "time_transform") == 0) {
            if (fpeg_bool(c, val, name, &in->time_transform))
                return -1;
        } else { /* gamma_model */
            static const char *const kinds[] = {"nasa", "constant"};
            const char *t = fpeg_scalar(c, val, name);
            if (!t)
                return -1;
            if (strcmp(t, "nasa") == 0)
                in->gamma_constant = 0;
            else if (strcmp(t, "constant") == 0)
                in->gamma_constant = 1;
            else {
                fpeg_hint(t, kinds, 2, msg, sizeof msg);
                return fpeg_spec_fail(c, val, "gamma_model: unknown '%s' %s", t,
                                      msg);
            }
            if (c->s->model != FPEG_MODEL_REALGAS)
                return fpeg_spec_fail(c, k,
                                      "gamma_model applies to model realgas "
                                      "only (this spec's model is %s)",
                                      fpeg_model_str(c->s->model));
        }
        /* Defaults pass, so the first failure belongs to this key. */
        if (fpeg_integrator_check(in, msg, sizeof msg))
            return fpeg_spec_fail(c, val, "integrator: %s", msg);
    }
    return 0;
}

/* ------------------------------------------------------------------- grids */

/* Refuses a grid whose case count would pass the limit, before the axis
 * of n points is allocated. */
static int fpeg_spec_grid_room(fpeg_spec_ctx *c, yaml_node_t *at,
                               const char *name, double n)
{
    if (c->grid_count * n > (double)FPEG_SPEC_MAX_CASES)
        return fpeg_spec_fail(c, at,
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
        return fpeg_spec_fail(c, v,
                              "axis '%s': expected {from: A, to: B, num: N} or "
                              "{values: [...]}, found %s",
                              info->name, fpeg_node_what(v));
    if (fpeg_check_mapping(c, v, where, keys, 5))
        return -1;
    vvals = fpeg_find(c, v, "values", &kv);
    if (vvals) {
        yaml_node_item_t *it;
        size_t n;
        static const char *const others[] = {"from", "to", "num", "spacing"};
        for (int i = 0; i < 4; i++) {
            yaml_node_t *ko;
            if (fpeg_find(c, v, others[i], &ko))
                return fpeg_spec_fail(c, ko,
                                      "axis '%s': '%s' cannot be combined "
                                      "with 'values' (line %zu)",
                                      info->name, others[i], fpeg_line(kv));
        }
        if (vvals->type != YAML_SEQUENCE_NODE)
            return fpeg_spec_fail(c, vvals,
                                  "axis '%s': values: expected a list [a, b, "
                                  "...], found %s",
                                  info->name, fpeg_node_what(vvals));
        n = (size_t)(vvals->data.sequence.items.top -
                     vvals->data.sequence.items.start);
        if (n == 0)
            return fpeg_spec_fail(
                c, vvals, "axis '%s': values: the list is empty", info->name);
        if (fpeg_spec_grid_room(c, vvals, info->name, (double)n))
            return -1;
        ax->values = malloc(n * sizeof *ax->values);
        if (!ax->values)
            return fpeg_spec_fail(c, vvals, "out of memory");
        ax->n = 0;
        for (it = vvals->data.sequence.items.start;
             it < vvals->data.sequence.items.top; it++) {
            yaml_node_t *e = fpeg_node(c, *it);
            double x;
            if (fpeg_quantity(c, e, info->dim, info->name, &x))
                return -1;
            ax->values[ax->n++] = x;
        }
        /* duplicates: sort (value, position) pairs, O(n log n) */
        fpeg_spec_vi *vi = malloc(n * sizeof *vi);
        if (!vi)
            return fpeg_spec_fail(c, vvals, "out of memory");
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
                fpeg_node(c, vvals->data.sequence.items.start[dup]);
            yaml_node_t *e0 =
                fpeg_node(c, vvals->data.sequence.items.start[first]);
            return fpeg_spec_fail(
                c, e,
                "axis '%s': duplicate value '%s' (the same as '%s' at "
                "line %zu, column %zu)",
                info->name, fpeg_text(e), fpeg_text(e0), fpeg_line(e0),
                (size_t)e0->start_mark.column + 1);
        }
        return 0;
    }

    vfrom = fpeg_find(c, v, "from", NULL);
    vto = fpeg_find(c, v, "to", NULL);
    vnum = fpeg_find(c, v, "num", NULL);
    vsp = fpeg_find(c, v, "spacing", &kv);
    if (!vfrom || !vto || !vnum)
        return fpeg_spec_fail(c, key,
                              "axis '%s': missing key '%s' (an axis is "
                              "{from: A, to: B, num: N} or {values: [...]})",
                              info->name,
                              !vfrom ? "from"
                              : !vto ? "to"
                                     : "num");
    if (fpeg_quantity(c, vfrom, info->dim, info->name, &from) ||
        fpeg_quantity(c, vto, info->dim, info->name, &to))
        return -1;
    if (fpeg_integer(c, vnum, "num", 1, (long)FPEG_SPEC_MAX_CASES, &num))
        return -1;
    if (vsp) {
        static const char *const kinds[] = {"linear", "log"};
        char hint[96];
        const char *t = fpeg_scalar(c, vsp, "spacing");
        if (!t)
            return -1;
        if (strcmp(t, "log") == 0)
            ax->log_spacing = 1;
        else if (strcmp(t, "linear") != 0) {
            fpeg_hint(t, kinds, 2, hint, sizeof hint);
            return fpeg_spec_fail(c, vsp, "axis '%s': unknown spacing '%s' %s",
                                  info->name, t, hint);
        }
    }
    if (from > to)
        return fpeg_check_order(c, vfrom, vto, from, to, where, "from", "to",
                                0);
    if (from == to && num > 1)
        return fpeg_spec_fail(c, vto,
                              "axis '%s': empty range: from '%s' equals to "
                              "'%s' but num is %ld (use num: 1, or values:)",
                              info->name, fpeg_text(vfrom), fpeg_text(vto),
                              num);
    if (ax->log_spacing && !(from > 0))
        return fpeg_spec_fail(c, vfrom,
                              "axis '%s': log spacing needs from and to above "
                              "zero, found from '%s'",
                              info->name, fpeg_text(vfrom));
    if (fpeg_spec_grid_room(c, vnum, info->name, (double)num))
        return -1;
    ax->n = (size_t)num;
    ax->values = malloc(ax->n * sizeof *ax->values);
    if (!ax->values)
        return fpeg_spec_fail(c, v, "out of memory");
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
            return fpeg_spec_fail(
                c, vnum,
                "axis '%s': the %ld points from %s to %s repeat the value %s "
                "(points %zu and %zu): the range is too narrow for a double; "
                "use fewer points or a wider range",
                info->name, num, fpeg_num(from).s, fpeg_num(to).s,
                fpeg_num(ax->values[i]).s, i, i + 1);
    return 0;
}

static int fpeg_spec_axes(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v)
{
    fpeg_spec *s = c->s;
    yaml_node_pair_t *p;
    double count = 1.0;
    if (fpeg_check_mapping(c, v, "axes", NULL, 0))
        return -1;
    if (fpeg_mapping_size(v) == 0)
        return fpeg_spec_fail(c, key,
                              "axes: at least one axis is needed, e.g. "
                              "stroke: {from: 30 mm, to: 36 mm, num: 7}");
    s->kind = FPEG_SPEC_GRID;
    c->grid_count = 1.0;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_node(c, p->key), *val = fpeg_node(c, p->value);
        int id = fpeg_spec_param(c, k);
        if (id < 0)
            return -1;
        if (fpeg_claim(c, id, k, "an axis"))
            return -1;
        s->naxes++;
        if (fpeg_spec_grid_axis(c, k, val, id, &s->axes[s->naxes - 1]))
            return -1;
        count *= (double)s->axes[s->naxes - 1].n;
        c->grid_count = count;
    }
    if (count > (double)FPEG_SPEC_MAX_CASES)
        return fpeg_spec_fail(c, key,
                              "axes: the grid has %.0f cases, more than the "
                              "limit of %u",
                              count, FPEG_SPEC_MAX_CASES);
    return 0;
}

/* ----------------------------------------------------------------- designs */

static int fpeg_spec_design(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v)
{
    static const char *const keys[] = {"kind", "samples", "seed", "ranges"};
    static const char *const kinds[] = {"lhs", "sobol", "random"};
    fpeg_spec *s = c->s;
    yaml_node_t *vkind, *vsamples, *vseed, *vranges, *kranges;
    yaml_node_pair_t *p;
    const char *kind;
    char hint[128];
    long samples;
    if (fpeg_check_mapping(c, v, "design", keys, 4))
        return -1;
    s->kind = FPEG_SPEC_DESIGN;
    vkind = fpeg_find(c, v, "kind", NULL);
    vsamples = fpeg_find(c, v, "samples", NULL);
    vseed = fpeg_find(c, v, "seed", NULL);
    vranges = fpeg_find(c, v, "ranges", &kranges);
    if (!vkind || !vsamples || !vranges)
        return fpeg_spec_fail(c, key,
                              "design: missing key '%s' (a design is {kind: "
                              "lhs | sobol | random, samples: N, seed: S, "
                              "ranges: {NAME: {from: A, to: B}, ...}})",
                              !vkind      ? "kind"
                              : !vsamples ? "samples"
                                          : "ranges");
    kind = fpeg_scalar(c, vkind, "kind");
    if (!kind)
        return -1;
    if (!fpeg_design_kind_known(kind)) {
        fpeg_hint(kind, kinds, 3, hint, sizeof hint);
        return fpeg_spec_fail(c, vkind, "design: unknown kind '%s' %s", kind,
                              hint);
    }
    snprintf(s->design_kind, sizeof s->design_kind, "%s", kind);
    if (fpeg_integer(c, vsamples, "samples", 1, (long)FPEG_SPEC_MAX_ROWS,
                     &samples))
        return -1;
    if (vseed && fpeg_seed(c, vseed, "seed", &s->seed))
        return -1;
    if (fpeg_check_mapping(c, vranges, "ranges", NULL, 0))
        return -1;
    if (fpeg_mapping_size(vranges) == 0)
        return fpeg_spec_fail(c, kranges,
                              "ranges: at least one parameter range is "
                              "needed, e.g. stroke: {from: 30 mm, to: 36 mm}");
    for (p = vranges->data.mapping.pairs.start;
         p < vranges->data.mapping.pairs.top; p++) {
        static const char *const rkeys[] = {"from", "to"};
        yaml_node_t *k = fpeg_node(c, p->key), *val = fpeg_node(c, p->value);
        yaml_node_t *vfrom, *vto;
        int id = fpeg_spec_param(c, k);
        const fpeg_param_info *info;
        char where[96];
        if (id < 0)
            return -1;
        info = fpeg_param_info_get((fpeg_param_id)id);
        snprintf(where, sizeof where, "range '%s'", info->name);
        if (fpeg_claim(c, id, k, "a design range"))
            return -1;
        if (fpeg_check_mapping(c, val, where, rkeys, 2))
            return -1;
        vfrom = fpeg_find(c, val, "from", NULL);
        vto = fpeg_find(c, val, "to", NULL);
        if (!vfrom || !vto)
            return fpeg_spec_fail(c, k,
                                  "range '%s': missing key '%s' (a range is "
                                  "{from: A, to: B})",
                                  info->name, !vfrom ? "from" : "to");
        if (fpeg_quantity(c, vfrom, info->dim, info->name,
                          &s->range_lo[s->nvary]) ||
            fpeg_quantity(c, vto, info->dim, info->name,
                          &s->range_hi[s->nvary]) ||
            fpeg_check_order(c, vfrom, vto, s->range_lo[s->nvary],
                             s->range_hi[s->nvary], where, "from", "to", 0))
            return -1;
        s->vary_param[s->nvary++] = id;
    }
    if (strcmp(kind, "sobol") == 0 && s->nvary > FPEG_SPEC_SOBOL_MAX_DIM)
        return fpeg_spec_fail(c, kranges,
                              "design: sobol supports at most %d ranges, "
                              "found %d",
                              FPEG_SPEC_SOBOL_MAX_DIM, s->nvary);
    s->ncases = (size_t)samples;
    s->vary_values = malloc(s->ncases * (size_t)s->nvary * sizeof(double));
    if (!s->vary_values ||
        fpeg_design_fill(kind, s->ncases, s->nvary, s->range_lo, s->range_hi,
                         s->seed, s->vary_values))
        return fpeg_spec_fail(c, v, "design: out of memory for %zu samples",
                              s->ncases);
    return 0;
}

/* ------------------------------------------------------------------- files */

/* Reads a whole regular file of at most max bytes; 0, or -1 with the reason
 * in why.  A FIFO, device or directory is refused before anything is read
 * (O_NONBLOCK: opening a FIFO does not wait for a writer), so `/dev/zero`
 * or a pipe cannot make the reader grow until memory runs out. */
static int fpeg_read_file(const char *path, size_t max, char **text,
                          size_t *len, char *why, size_t whylen)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st = {0};
    char *buf = NULL;
    size_t n = 0, cap = 0;
    if (fd < 0) {
        snprintf(why, whylen, "%s", strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(why, whylen, "%s",
                 S_ISDIR(st.st_mode) ? "is a directory"
                                     : "not a regular file");
        close(fd);
        return -1;
    }
    if ((uintmax_t)st.st_size > (uintmax_t)max) {
        snprintf(why, whylen, "larger than the limit of %zu MiB",
                 max >> 20);
        close(fd);
        return -1;
    }
    for (;;) {
        ssize_t got;
        if (cap - n < 4096) {
            size_t ncap = cap ? 2 * cap : 65536;
            char *nb = realloc(buf, ncap + 1);
            if (!nb) {
                free(buf);
                close(fd);
                snprintf(why, whylen, "out of memory");
                return -1;
            }
            buf = nb;
            cap = ncap;
        }
        got = read(fd, buf + n, cap - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            snprintf(why, whylen, "%s", strerror(errno));
            free(buf);
            close(fd);
            return -1;
        }
        if (got == 0)
            break;
        n += (size_t)got;
        if (n > max) { /* it grew while being read */
            snprintf(why, whylen, "larger than the limit of %zu MiB",
                     max >> 20);
            free(buf);
            close(fd);
            return -1;
        }
    }
    close(fd);
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return 0;
}

static int fpeg_spec_cases(fpeg_spec_ctx *c, yaml_node_t *v)
{
    fpeg_spec *s = c->s;
    const char *file = fpeg_scalar(c, v, "cases");
    const char *slash;
    char *text = NULL, why[128];
    size_t len, dirlen, flen;
    int rc;
    if (!file)
        return -1;
    if (file[0] == '\0' || fpeg_is_null(v))
        return fpeg_spec_fail(c, v,
                              "cases: the name of a CSV file is needed "
                              "(relative to the spec's folder)");
    s->kind = FPEG_SPEC_CASES;
    slash = strrchr(c->path, '/');
    dirlen = (file[0] == '/' || !slash) ? 0 : (size_t)(slash - c->path) + 1;
    flen = strlen(file);
    s->cases_path = malloc(dirlen + flen + 1);
    if (!s->cases_path)
        return fpeg_spec_fail(c, v, "out of memory");
    memcpy(s->cases_path, c->path, dirlen);
    memcpy(s->cases_path + dirlen, file, flen + 1);
    if (fpeg_read_file(s->cases_path, FPEG_SPEC_MAX_CSV_BYTES, &text, &len,
                       why, sizeof why))
        return fpeg_spec_fail(c, v, "cases: cannot read '%s': %s",
                              s->cases_path, why);
    fpeg_sha256_hex(text, len, s->cases_sha256);
    rc = fpeg_spec_csv_parse(text, len, s->cases_path, s->fixed,
                             FPEG_SPEC_MAX_ROWS, &s->nvary, s->vary_param,
                             &s->ncases, &s->vary_values, c->err, c->errlen);
    free(text);
    return rc;
}

/* ---------------------------------------------------------------- optimize */

static int fpeg_spec_variables(fpeg_spec_ctx *c, yaml_node_t *key,
                               yaml_node_t *v)
{
    static const char *const keys[] = {"from", "to", "start"};
    fpeg_spec_opt *o = &c->s->opt;
    yaml_node_pair_t *p;
    if (fpeg_check_mapping(c, v, "variables", NULL, 0))
        return -1;
    if (fpeg_mapping_size(v) == 0)
        return fpeg_spec_fail(c, key,
                              "variables: at least one variable is needed, "
                              "e.g. stroke: {from: 25 mm, to: 45 mm}");
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_node(c, p->key), *val = fpeg_node(c, p->value);
        yaml_node_t *vfrom, *vto, *vstart;
        int id = fpeg_spec_param(c, k), j = o->nvars;
        const fpeg_param_info *info;
        char where[96];
        if (id < 0)
            return -1;
        info = fpeg_param_info_get((fpeg_param_id)id);
        snprintf(where, sizeof where, "variable '%s'", info->name);
        if (fpeg_claim(c, id, k, "a variable"))
            return -1;
        if (fpeg_check_mapping(c, val, where, keys, 3))
            return -1;
        vfrom = fpeg_find(c, val, "from", NULL);
        vto = fpeg_find(c, val, "to", NULL);
        vstart = fpeg_find(c, val, "start", NULL);
        if (!vfrom || !vto)
            return fpeg_spec_fail(c, k,
                                  "variable '%s': missing key '%s' (a "
                                  "variable is {from: A, to: B, start: X})",
                                  info->name, !vfrom ? "from" : "to");
        if (fpeg_quantity(c, vfrom, info->dim, info->name, &o->lo[j]) ||
            fpeg_quantity(c, vto, info->dim, info->name, &o->hi[j]) ||
            fpeg_check_order(c, vfrom, vto, o->lo[j], o->hi[j], where, "from",
                             "to", 0))
            return -1;
        o->start[j] = NAN;
        if (vstart) {
            if (fpeg_quantity(c, vstart, info->dim, info->name, &o->start[j]))
                return -1;
            if (o->start[j] < o->lo[j] || o->start[j] > o->hi[j])
                return fpeg_spec_fail(c, vstart,
                                      "variable '%s': start '%s' lies outside "
                                      "[from '%s', to '%s']",
                                      info->name, fpeg_text(vstart),
                                      fpeg_text(vfrom), fpeg_text(vto));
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
    if (fpeg_is_null(v))
        return 0;
    if (fpeg_check_mapping(c, v, "constraints", NULL, 0))
        return -1;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_node(c, p->key), *val = fpeg_node(c, p->value);
        yaml_node_t *vmin, *vmax;
        int id = fpeg_spec_output(c, k, "constraint"), j = o->ncons;
        const fpeg_output_info *info;
        char where[96];
        if (id < 0)
            return -1;
        info = fpeg_output_info_get((fpeg_output_id)id);
        snprintf(where, sizeof where, "constraint '%s'", info->name);
        if (fpeg_check_mapping(c, val, where, keys, 2))
            return -1;
        vmin = fpeg_find(c, val, "min", NULL);
        vmax = fpeg_find(c, val, "max", NULL);
        if (!vmin && !vmax)
            return fpeg_spec_fail(c, k,
                                  "constraint '%s': give min, max or both, "
                                  "e.g. {min: 1 mm}",
                                  info->name);
        o->con_min[j] = NAN;
        o->con_max[j] = NAN;
        if (vmin &&
            fpeg_quantity(c, vmin, info->dim, info->name, &o->con_min[j]))
            return -1;
        if (vmax &&
            fpeg_quantity(c, vmax, info->dim, info->name, &o->con_max[j]))
            return -1;
        if (vmin && vmax &&
            fpeg_check_order(c, vmin, vmax, o->con_min[j], o->con_max[j], where,
                             "min", "max", 1))
            return -1;
        o->con_output[o->ncons++] = id;
    }
    return 0;
}

static int fpeg_spec_optimize(fpeg_spec_ctx *c, yaml_node_t *key,
                              yaml_node_t *v)
{
    static const char *const keys[] = {"maximize",    "minimize",  "variables",
                                       "constraints", "algorithm", "starts",
                                       "max_evals",   "max_time",  "xtol_rel",
                                       "ftol_rel",    "seed"};
    fpeg_spec_opt *o = &c->s->opt;
    yaml_node_t *kmax, *kmin, *vmax, *vmin, *kvars, *vvars, *x;
    long l;
    if (fpeg_check_mapping(c, v, "optimize", keys,
                           (int)(sizeof keys / sizeof keys[0])))
        return -1;
    c->s->kind = FPEG_SPEC_OPTIMIZE;
    vmax = fpeg_find(c, v, "maximize", &kmax);
    vmin = fpeg_find(c, v, "minimize", &kmin);
    if (vmax && vmin) {
        yaml_node_t *later =
            kmin->start_mark.index > kmax->start_mark.index ? kmin : kmax;
        return fpeg_spec_fail(c, later,
                              "optimize: give maximize or minimize, not both");
    }
    if (!vmax && !vmin)
        return fpeg_spec_fail(c, key,
                              "optimize: missing key 'maximize' or "
                              "'minimize' (the output to optimise, e.g. "
                              "maximize: power)");
    o->sense = vmax ? 1 : -1;
    o->objective =
        fpeg_spec_output(c, vmax ? vmax : vmin, vmax ? "maximize" : "minimize");
    if (o->objective < 0)
        return -1;
    vvars = fpeg_find(c, v, "variables", &kvars);
    if (!vvars)
        return fpeg_spec_fail(
            c, key,
            "optimize: missing key 'variables' (the inputs "
            "to vary, e.g. stroke: {from: 25 mm, to: 45 mm})");
    if (fpeg_spec_variables(c, kvars, vvars))
        return -1;
    if ((x = fpeg_find(c, v, "constraints", NULL)) &&
        fpeg_spec_constraints(c, x))
        return -1;
    if ((x = fpeg_find(c, v, "algorithm", NULL))) {
        const char *t = fpeg_scalar(c, x, "algorithm");
        if (!t)
            return -1;
        if (t[0] == '\0' || fpeg_is_null(x))
            return fpeg_spec_fail(c, x,
                                  "algorithm: a name is needed (auto, "
                                  "or an NLopt algorithm)");
        if (strlen(t) >= sizeof o->algorithm)
            return fpeg_spec_fail(c, x,
                                  "algorithm: name longer than %zu "
                                  "characters",
                                  sizeof o->algorithm - 1);
        snprintf(o->algorithm, sizeof o->algorithm, "%s", t);
    }
    if ((x = fpeg_find(c, v, "starts", NULL))) {
        if (fpeg_integer(c, x, "starts", 1, FPEG_OPT_MAX_STARTS, &l))
            return -1;
        o->starts = (int)l;
    }
    if ((x = fpeg_find(c, v, "max_evals", NULL))) {
        if (fpeg_integer(c, x, "max_evals", 1, FPEG_OPT_MAX_EVALS, &l))
            return -1;
        o->max_evals = l;
    }
    if ((x = fpeg_find(c, v, "max_time", NULL))) {
        if (fpeg_quantity(c, x, FPEG_DIM_TIME, "max_time", &o->max_time))
            return -1;
        if (o->max_time < 0)
            return fpeg_spec_fail(c, x,
                                  "max_time: must be >= 0 (0: no "
                                  "limit), found '%s'",
                                  fpeg_text(x));
    }
    if ((x = fpeg_find(c, v, "xtol_rel", NULL))) {
        if (fpeg_quantity(c, x, FPEG_DIM_NONE, "xtol_rel", &o->xtol_rel))
            return -1;
        if (o->xtol_rel < 0)
            return fpeg_spec_fail(c, x,
                                  "xtol_rel: must be >= 0 (0: off), "
                                  "found '%s'",
                                  fpeg_text(x));
    }
    if ((x = fpeg_find(c, v, "ftol_rel", NULL))) {
        if (fpeg_quantity(c, x, FPEG_DIM_NONE, "ftol_rel", &o->ftol_rel))
            return -1;
        if (o->ftol_rel < 0)
            return fpeg_spec_fail(c, x,
                                  "ftol_rel: must be >= 0 (0: off), "
                                  "found '%s'",
                                  fpeg_text(x));
    }
    if ((x = fpeg_find(c, v, "seed", NULL)) &&
        fpeg_seed(c, x, "seed", &o->seed))
        return -1;
    return 0;
}

/* ---------------------------------------------------------------- the spec */

static int fpeg_spec_build(fpeg_spec_ctx *c, yaml_node_t *root, int expect)
{
    static const char *const keys[] = {"model",      "title",      "output",
                                       "parameters", "integrator", "axes",
                                       "design",     "cases",      "optimize"};
    fpeg_spec *s = c->s;
    yaml_node_pair_t *p;
    yaml_node_t *sec_key = NULL, *sec_val = NULL, *x;

    if (fpeg_check_mapping(c, root, NULL, keys,
                           (int)(sizeof keys / sizeof keys[0])))
        return -1;
    if (fpeg_spec_model(c, root))
        return -1;
    if ((x = fpeg_find(c, root, "title", NULL)) && !fpeg_is_null(x) &&
        fpeg_string(c, x, "title", &s->title))
        return -1;
    if ((x = fpeg_find(c, root, "output", NULL)) &&
        fpeg_string(c, x, "output", &s->output))
        return -1;
    if ((x = fpeg_find(c, root, "parameters", NULL)) &&
        fpeg_spec_parameters(c, x))
        return -1;
    if ((x = fpeg_find(c, root, "integrator", NULL)) &&
        fpeg_spec_integrator(c, x))
        return -1;

    /* Exactly one of axes, design, cases (a sweep) or optimize. */
    for (p = root->data.mapping.pairs.start; p < root->data.mapping.pairs.top;
         p++) {
        yaml_node_t *k = fpeg_node(c, p->key);
        const char *name = fpeg_text(k);
        if (strcmp(name, "axes") && strcmp(name, "design") &&
            strcmp(name, "cases") && strcmp(name, "optimize"))
            continue;
        if (sec_key) {
            const char *first = fpeg_text(sec_key);
            int opt = !strcmp(name, "optimize") || !strcmp(first, "optimize");
            return fpeg_spec_fail(
                c, k, "'%s' cannot be combined with '%s' (line %zu): %s", name,
                first, fpeg_line(sec_key),
                opt ? "a spec either sweeps (axes, design or cases) or "
                      "optimizes"
                    : "a sweep has exactly one of axes, design or cases");
        }
        sec_key = k;
        sec_val = fpeg_node(c, p->value);
    }
    if (!sec_key) {
        const char *need = expect == FPEG_SPEC_EXPECT_OPTIMIZE
                               ? "missing key 'optimize'"
                           : expect == FPEG_SPEC_EXPECT_SWEEP
                               ? "missing one of 'axes', 'design' or 'cases'"
                               : "missing one of 'axes', 'design', 'cases' or "
                                 "'optimize'";
        return fpeg_spec_fail(c, root, "nothing to run: %s", need);
    }
    if (!strcmp(fpeg_text(sec_key), "optimize")) {
        if (!(expect & FPEG_SPEC_EXPECT_OPTIMIZE))
            return fpeg_spec_fail(c, sec_key,
                                  "this is an optimize spec ('optimize:'); run "
                                  "it with fpeg optimize, or give a sweep "
                                  "(axes, design or cases)");
        return fpeg_spec_optimize(c, sec_key, sec_val);
    }
    if (!(expect & FPEG_SPEC_EXPECT_SWEEP))
        return fpeg_spec_fail(c, sec_key,
                              "this is a sweep spec ('%s:'); run it with fpeg "
                              "sweep, or give an 'optimize:' section",
                              fpeg_text(sec_key));
    if (!strcmp(fpeg_text(sec_key), "axes"))
        return fpeg_spec_axes(c, sec_key, sec_val);
    if (!strcmp(fpeg_text(sec_key), "design"))
        return fpeg_spec_design(c, sec_key, sec_val);
    return fpeg_spec_cases(c, sec_val);
}

/* Line and column (1-based, in characters) of byte offset off. */
static void fpeg_offset_pos(const char *text, size_t len, size_t off,
                            size_t *line, size_t *col)
{
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < off && i < len; i++) {
        if (text[i] == '\n') {
            ++*line;
            *col = 1;
        } else if (((unsigned char)text[i] & 0xC0) != 0x80) {
            ++*col;
        }
    }
}

static int fpeg_spec_yaml_error(const fpeg_spec_ctx *c, const yaml_parser_t *yp)
{
    const char *problem = yp->problem ? yp->problem : "unknown problem";
    size_t line, col;
    switch (yp->error) {
    case YAML_MEMORY_ERROR:
        return fpeg_spec_fail_at(c, 1, 1, "out of memory reading the spec");
    case YAML_READER_ERROR:
        fpeg_offset_pos(c->s->text, c->s->text_len, yp->problem_offset, &line,
                        &col);
        return fpeg_spec_fail_at(c, line, col, "unreadable text: %s", problem);
    default:
        break;
    }
    line = yp->problem_mark.line + 1;
    col = yp->problem_mark.column + 1;
    if (yp->context)
        return fpeg_spec_fail_at(c, line, col,
                                 "YAML syntax error: %s (%s at line %zu, "
                                 "column %zu)",
                                 problem, yp->context,
                                 (size_t)yp->context_mark.line + 1,
                                 (size_t)yp->context_mark.column + 1);
    return fpeg_spec_fail_at(c, line, col, "YAML syntax error: %s", problem);
}

static void fpeg_spec_defaults(fpeg_spec *s)
{
    fpeg_params_default(&s->base);
    fpeg_integrator_default(&s->integ);
    s->model = FPEG_MODEL_OTTO;
    s->seed = FPEG_DEFAULT_SEED;
    s->opt.objective = -1;
    snprintf(s->opt.algorithm, sizeof s->opt.algorithm, "auto");
    s->opt.starts = FPEG_OPT_DEFAULT_STARTS;
    s->opt.max_evals = FPEG_OPT_DEFAULT_MAX_EVALS;
    s->opt.max_time = 0.0;
    s->opt.xtol_rel = FPEG_OPT_DEFAULT_XTOL_REL;
    s->opt.ftol_rel = 0.0;
    s->opt.seed = FPEG_DEFAULT_SEED;
}

/* libyaml's loader is slow (quadratic) on deeply nested input; no spec
 * nests deeper than a few levels, so an event pass refuses anything past
 * FPEG_SPEC_MAX_DEPTH before the document is built.  Syntax errors are
 * left to the loader, which reports them with its own marks. */
#define FPEG_SPEC_MAX_DEPTH 64

static int fpeg_spec_depth_check(fpeg_spec_ctx *c, const char *text, size_t len)
{
    yaml_parser_t p;
    yaml_event_t e;
    int depth = 0, rc = 0, done = 0;
    if (!yaml_parser_initialize(&p))
        return 0;
    yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
    while (!done && rc == 0) {
        if (!yaml_parser_parse(&p, &e))
            break;
        if (e.type == YAML_SEQUENCE_START_EVENT ||
            e.type == YAML_MAPPING_START_EVENT) {
            if (++depth > FPEG_SPEC_MAX_DEPTH)
                rc = fpeg_spec_fail_at(
                    c, e.start_mark.line + 1, e.start_mark.column + 1,
                    "nested deeper than %d levels", FPEG_SPEC_MAX_DEPTH);
        } else if (e.type == YAML_SEQUENCE_END_EVENT ||
                   e.type == YAML_MAPPING_END_EVENT) {
            depth--;
        }
        done = e.type == YAML_STREAM_END_EVENT;
        yaml_event_delete(&e);
    }
    yaml_parser_delete(&p);
    return rc ? -1 : 0;
}

fpeg_spec *fpeg_spec_parse(const char *text, size_t len,
                           const char *path_for_messages, int expect, char *err,
                           size_t errlen)
{
    fpeg_spec_ctx c;
    fpeg_spec *s;
    yaml_parser_t yp;
    yaml_document_t doc;
    yaml_node_t *root;
    int rc = -1;

    memset(&c, 0, sizeof c);
    c.path = path_for_messages ? path_for_messages : "<spec>";
    c.err = err;
    c.errlen = errlen;
    if (err && errlen)
        err[0] = '\0';
    if (!text) {
        fpeg_spec_fail_at(&c, 1, 1, "no spec text");
        return NULL;
    }
    if (!(expect & (FPEG_SPEC_EXPECT_SWEEP | FPEG_SPEC_EXPECT_OPTIMIZE)))
        expect = FPEG_SPEC_EXPECT_SWEEP | FPEG_SPEC_EXPECT_OPTIMIZE;
    s = calloc(1, sizeof *s);
    if (!s) {
        fpeg_spec_fail_at(&c, 1, 1, "out of memory");
        return NULL;
    }
    c.s = s;
    fpeg_spec_defaults(s);
    s->path = strdup(c.path);
    s->text = malloc(len + 1);
    if (!s->path || !s->text) {
        fpeg_spec_fail_at(&c, 1, 1, "out of memory");
        fpeg_spec_destroy(s);
        return NULL;
    }
    c.path = s->path;
    memcpy(s->text, text, len);
    s->text[len] = '\0';
    s->text_len = len;
    fpeg_sha256_hex(s->text, len, s->sha256);

    if (fpeg_spec_depth_check(&c, s->text, len)) {
        fpeg_spec_destroy(s);
        return NULL;
    }
    if (!yaml_parser_initialize(&yp)) {
        fpeg_spec_fail_at(&c, 1, 1, "out of memory");
        fpeg_spec_destroy(s);
        return NULL;
    }
    yaml_parser_set_input_string(&yp, (const unsigned char *)s->text, len);
    if (!yaml_parser_load(&yp, &doc)) {
        fpeg_spec_yaml_error(&c, &yp);
        yaml_parser_delete(&yp);
        fpeg_spec_destroy(s);
        return NULL;
    }
    c.doc = &doc;
    root = yaml_document_get_root_node(&doc);
    if (!root) {
        fpeg_spec_fail_at(&c, 1, 1,
                          "the spec is empty: it needs at least 'model:' and "
                          "one of 'axes:', 'design:', 'cases:' or "
                          "'optimize:'");
    } else {
        yaml_document_t doc2;
        if (!yaml_parser_load(&yp, &doc2)) {
            fpeg_spec_yaml_error(&c, &yp);
        } else {
            yaml_node_t *r2 = yaml_document_get_root_node(&doc2);
            if (r2)
                fpeg_spec_fail_at(&c, r2->start_mark.line + 1,
                                  r2->start_mark.column + 1,
                                  "a second YAML document: a spec file holds "
                                  "one (remove the '---' line)");
            else
                rc = fpeg_spec_build(&c, root, expect);
            yaml_document_delete(&doc2);
        }
    }
    yaml_document_delete(&doc);
    yaml_parser_delete(&yp);
    if (rc) {
        fpeg_spec_destroy(s);
        return NULL;
    }
    return s;
}

fpeg_spec *fpeg_spec_load(const char *path, int expect, char *err,
                          size_t errlen)
{
    char *text, why[128];
    size_t len;
    fpeg_spec *s;
    if (err && errlen)
        err[0] = '\0';
    if (!path) {
        if (err && errlen)
            snprintf(err, errlen, "no spec file given");
        return NULL;
    }
    if (fpeg_read_file(path, FPEG_SPEC_MAX_FILE_BYTES, &text, &len, why,
                       sizeof why)) {
        if (err && errlen)
            snprintf(err, errlen, "%s: cannot read the spec: %s", path, why);
        return NULL;
    }
    s = fpeg_spec_parse(text, len, path, expect, err, errlen);
    free(text);
    return s;
}

void fpeg_spec_destroy(fpeg_spec *s)
{
    if (!s)
        return;
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        free(s->axes[i].values);
    free(s->vary_values);
    free(s->cases_path);
    free(s->title);
    free(s->output);
    free(s->text);
    free(s->path);
    free(s);
}

size_t fpeg_spec_case_count(const fpeg_spec *s)
{
    size_t n = 1;
    if (!s)
        return 0;
    switch (s->kind) {
    case FPEG_SPEC_GRID:
        for (int k = 0; k < s->naxes; k++)
            n *= s->axes[k].n;
        return s->naxes ? n : 0;
    case FPEG_SPEC_DESIGN:
    case FPEG_SPEC_CASES:
        return s->ncases;
    case FPEG_SPEC_OPTIMIZE:
        break;
    }
    return 0;
}

void fpeg_spec_case_index(const fpeg_spec *s, size_t i, size_t idx[])
{
    if (s->kind != FPEG_SPEC_GRID) {
        idx[0] = i;
        return;
    }
    for (int k = s->naxes - 1; k >= 0; k--) {
        idx[k] = i % s->axes[k].n;
        i /= s->axes[k].n;
    }
}

void fpeg_spec_case_params(const fpeg_spec *s, size_t i, fpeg_params *out)
{
    *out = s->base;
    if (i >= fpeg_spec_case_count(s))
        return;
    if (s->kind == FPEG_SPEC_GRID) {
        size_t idx[FPEG_PARAM_COUNT];
        fpeg_spec_case_index(s, i, idx);
        for (int k = 0; k < s->naxes; k++)
            *fpeg_param_ref(out, (fpeg_param_id)s->axes[k].param) =
                s->axes[k].values[idx[k]];
        return;
    }
    for (int j = 0; j < s->nvary; j++)
        *fpeg_param_ref(out, (fpeg_param_id)s->vary_param[j]) =
            s->vary_values[i * (size_t)s->nvary + (size_t)j];
}

const char *fpeg_spec_kind_str(fpeg_spec_kind k)
{
    switch (k) {
    case FPEG_SPEC_GRID:
        return "grid";
    case FPEG_SPEC_DESIGN:
        return "design";
    case FPEG_SPEC_CASES:
        return "cases";
    case FPEG_SPEC_OPTIMIZE:
        return "optimize";
    }
    return "unknown";
}
