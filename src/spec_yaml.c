/* fpeg: libyaml access for the spec reader (src/spec_impl.h): messages at
 * a node, mapping keys, values, parameter and output names, and the table
 * of node positions kept in the spec (fpeg_spec_where).
 *
 * The YAML is read with libyaml's document API (yaml_parser_load), so every
 * node keeps its start mark and every message can point at what the user
 * wrote: "FILE:LINE:COLUMN: message", 1-based. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spec_impl.h"

/* ---------------------------------------------------------------- messages */

int fpeg_sy_fail_at(const fpeg_spec_ctx *c, size_t line, size_t col,
                    const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fpeg_vfailf_at(c->err, c->errlen, FPEG_EINVAL, c->path, line, col, fmt, ap);
    va_end(ap);
    return FPEG_EINVAL;
}

/* A message at node n's first character. */
int fpeg_sy_fail(const fpeg_spec_ctx *c, const yaml_node_t *n, const char *fmt,
                 ...)
{
    va_list ap;
    size_t line = n ? n->start_mark.line + 1 : 1;
    size_t col = n ? n->start_mark.column + 1 : 1;
    va_start(ap, fmt);
    fpeg_vfailf_at(c->err, c->errlen, FPEG_EINVAL, c->path, line, col, fmt, ap);
    va_end(ap);
    return FPEG_EINVAL;
}

size_t fpeg_sy_line(const yaml_node_t *n)
{
    return n->start_mark.line + 1;
}

const char *fpeg_sy_node_what(const yaml_node_t *n)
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
void fpeg_sy_hint(const char *word, const char *const *names, int n, char *buf,
                  size_t len)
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

yaml_node_t *fpeg_sy_node(const fpeg_spec_ctx *c, int index)
{
    return yaml_document_get_node(c->doc, index);
}

const char *fpeg_sy_text(const yaml_node_t *n)
{
    return (const char *)n->data.scalar.value;
}

/* YAML's null: an empty plain scalar, ~ or null. */
int fpeg_sy_is_null(const yaml_node_t *n)
{
    const char *t;
    if (n->type != YAML_SCALAR_NODE ||
        n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        return 0;
    t = fpeg_sy_text(n);
    return t[0] == '\0' || strcmp(t, "~") == 0 || strcmp(t, "null") == 0 ||
           strcmp(t, "Null") == 0 || strcmp(t, "NULL") == 0;
}

const char *fpeg_sy_scalar(const fpeg_spec_ctx *c, yaml_node_t *n,
                           const char *what)
{
    if (n->type != YAML_SCALAR_NODE) {
        fpeg_sy_fail(c, n, "%s: expected a single value, found %s", what,
                     fpeg_sy_node_what(n));
        return NULL;
    }
    if (strlen(fpeg_sy_text(n)) != n->data.scalar.length) {
        fpeg_sy_fail(c, n, "%s: the value contains a NUL character", what);
        return NULL;
    }
    return fpeg_sy_text(n);
}

/* A key's position in its mapping, for the duplicate scan. */
typedef struct {
    const char *name;
    size_t i;
} fpeg_spec_key;

static int fpeg_spec_key_cmp(const void *a, const void *b)
{
    const fpeg_spec_key *x = a, *y = b;
    int d = strcmp(x->name, y->name);
    if (d)
        return d;
    return (x->i > y->i) - (x->i < y->i);
}

/* Names written twice in mapping n: sorts (name, position) pairs, O(n log
 * n).  Reports the earliest-written repeat against the name's first
 * occurrence, as a pairwise scan in document order would. */
static int fpeg_check_duplicates(const fpeg_spec_ctx *c, yaml_node_t *n,
                                 const char *where)
{
    yaml_node_pair_t *pairs = n->data.mapping.pairs.start;
    size_t np = (size_t)(n->data.mapping.pairs.top - pairs), dup = 0, first = 0;
    int found = 0;
    fpeg_spec_key *k;
    if (np < 2)
        return 0;
    k = malloc(np * sizeof *k);
    if (!k)
        return fpeg_sy_fail(c, n, "out of memory");
    for (size_t i = 0; i < np; i++) {
        k[i].name = fpeg_sy_text(fpeg_sy_node(c, pairs[i].key));
        k[i].i = i;
    }
    qsort(k, np, sizeof *k, fpeg_spec_key_cmp);
    for (size_t j = 1, g = 0; j < np; j++) {
        if (strcmp(k[j].name, k[g].name) != 0) {
            g = j;
            continue;
        }
        if (j == g + 1 && (!found || k[j].i < dup)) {
            first = k[g].i;
            dup = k[j].i;
            found = 1;
        }
    }
    free(k);
    if (found) {
        yaml_node_t *kd = fpeg_sy_node(c, pairs[dup].key);
        yaml_node_t *k0 = fpeg_sy_node(c, pairs[first].key);
        return fpeg_sy_fail(c, kd, "duplicate key '%s'%s%s (first at line %zu)",
                            fpeg_sy_text(kd), where ? " in " : "",
                            where ? where : "", fpeg_sy_line(k0));
    }
    return 0;
}

/* Checks that n is a mapping whose keys are names, each one of allowed
 * (when allowed is not NULL) and accepted by check (when not NULL), then
 * that no name is written twice: a wrong name is reported before a
 * repeated one.  where: "in axis 'stroke'" or NULL at the top level. */
int fpeg_sy_check_keys(const fpeg_spec_ctx *c, yaml_node_t *n,
                       const char *where, const char *const *allowed,
                       int nallowed, fpeg_spec_key_check check)
{
    yaml_node_pair_t *a;
    char hint[256];
    if (n->type != YAML_MAPPING_NODE) {
        if (where)
            return fpeg_sy_fail(c, n,
                                "%s: expected a mapping (NAME: value, ...), "
                                "found %s",
                                where, fpeg_sy_node_what(n));
        return fpeg_sy_fail(c, n,
                            "a spec is a mapping of keys (model:, axes:, "
                            "...), found %s",
                            fpeg_sy_node_what(n));
    }
    for (a = n->data.mapping.pairs.start; a < n->data.mapping.pairs.top; a++) {
        yaml_node_t *k = fpeg_sy_node(c, a->key);
        const char *name;
        if (k->type != YAML_SCALAR_NODE)
            return fpeg_sy_fail(c, k, "a key must be a name, found %s",
                                fpeg_sy_node_what(k));
        name = fpeg_sy_text(k);
        if (check && check(c, k) < 0)
            return -1;
        if (allowed) {
            int found = 0;
            for (int i = 0; i < nallowed && !found; i++)
                found = strcmp(name, allowed[i]) == 0;
            if (!found) {
                fpeg_sy_hint(name, allowed, nallowed, hint, sizeof hint);
                return fpeg_sy_fail(c, k, "unknown key '%s'%s%s %s", name,
                                    where ? " in " : "", where ? where : "",
                                    hint);
            }
        }
    }
    return fpeg_check_duplicates(c, n, where);
}

int fpeg_sy_check_mapping(const fpeg_spec_ctx *c, yaml_node_t *n,
                          const char *where, const char *const *allowed,
                          int nallowed)
{
    return fpeg_sy_check_keys(c, n, where, allowed, nallowed, NULL);
}

/* The value under key `name` of mapping n, or NULL; *key gets the key node. */
yaml_node_t *fpeg_sy_find(const fpeg_spec_ctx *c, yaml_node_t *n,
                          const char *name, yaml_node_t **key)
{
    yaml_node_pair_t *p;
    for (p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_sy_node(c, p->key);
        if (k->type == YAML_SCALAR_NODE && strcmp(fpeg_sy_text(k), name) == 0) {
            if (key)
                *key = k;
            return fpeg_sy_node(c, p->value);
        }
    }
    if (key)
        *key = NULL;
    return NULL;
}

size_t fpeg_sy_mapping_size(const yaml_node_t *n)
{
    return (size_t)(n->data.mapping.pairs.top - n->data.mapping.pairs.start);
}

/* ------------------------------------------------------------------ values */

/* A quantity of dimension dim ("35 mm", "1.2bar", 0.5) into SI. */
int fpeg_sy_quantity(const fpeg_spec_ctx *c, yaml_node_t *n, fpeg_dim dim,
                     const char *what, double *out)
{
    char msg[256];
    const char *t = fpeg_sy_scalar(c, n, what);
    if (!t)
        return -1;
    if (fpeg_sy_is_null(n))
        return fpeg_sy_fail(c, n,
                            "%s: a value is needed (a number, with a "
                            "unit or in %s)",
                            what, fpeg_dim_si_unit(dim));
    if (fpeg_unit_parse(t, dim, out, msg, sizeof msg))
        return fpeg_sy_fail(c, n, "%s: %s", what, msg);
    return 0;
}

int fpeg_sy_integer(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                    long lo, long hi, long *out)
{
    const char *t = fpeg_sy_scalar(c, n, what), *d;
    char *end;
    long v;
    if (!t)
        return -1;
    d = (*t == '+' || *t == '-') ? t + 1 : t;
    if (*d < '0' || *d > '9')
        return fpeg_sy_fail(c, n, "%s: expected a whole number, found '%s'",
                            what, t);
    errno = 0;
    v = strtol(t, &end, 10);
    if (*end != '\0')
        return fpeg_sy_fail(c, n, "%s: expected a whole number, found '%s'",
                            what, t);
    if (errno == ERANGE || v < lo || v > hi)
        return fpeg_sy_fail(c, n, "%s: must be between %ld and %ld, found %s",
                            what, lo, hi, t);
    *out = v;
    return 0;
}

int fpeg_sy_seed(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                 uint64_t *out)
{
    const char *t = fpeg_sy_scalar(c, n, what);
    char *end;
    unsigned long long v;
    if (!t)
        return -1;
    if (*t < '0' || *t > '9')
        return fpeg_sy_fail(
            c, n, "%s: expected a whole number >= 0, found '%s'", what, t);
    errno = 0;
    v = strtoull(t, &end, 10);
    if (*end != '\0')
        return fpeg_sy_fail(
            c, n, "%s: expected a whole number >= 0, found '%s'", what, t);
    if (errno == ERANGE)
        return fpeg_sy_fail(c, n, "%s: %s is larger than 2^64 - 1", what, t);
    *out = (uint64_t)v;
    return 0;
}

int fpeg_sy_bool(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                 int *out)
{
    static const char *const yes[] = {"true", "True", "TRUE", "yes",
                                      "Yes",  "YES",  "on",   "On"};
    static const char *const no[] = {"false", "False", "FALSE", "no",
                                     "No",    "NO",    "off",   "Off"};
    const char *t = fpeg_sy_scalar(c, n, what);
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
    return fpeg_sy_fail(c, n, "%s: expected true or false, found '%s'", what,
                        t);
}

/* A non-empty string, copied. */
int fpeg_sy_string(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                   char **out)
{
    const char *t = fpeg_sy_scalar(c, n, what);
    if (!t)
        return -1;
    if (t[0] == '\0' || fpeg_sy_is_null(n))
        return fpeg_sy_fail(c, n, "%s: a non-empty text is needed", what);
    *out = strdup(t);
    if (!*out)
        return fpeg_sy_fail(c, n, "%s: out of memory", what);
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
int fpeg_sy_param(const fpeg_spec_ctx *c, yaml_node_t *k)
{
    const char *names[FPEG_PARAM_COUNT];
    char hint[512];
    const char *name = fpeg_sy_text(k);
    int id = fpeg_param_find(name);
    if (id >= 0)
        return id;
    fpeg_sy_hint(name, names, fpeg_param_names(names), hint, sizeof hint);
    fpeg_sy_fail(c, k, "unknown parameter '%s' %s", name, hint);
    return -1;
}

/* An output name at node n (a scalar); -1 with a message if unknown or not
 * defined for the spec's model. */
int fpeg_sy_output(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what)
{
    const char *names[FPEG_OUT_COUNT];
    char hint[512];
    const char *name = fpeg_sy_scalar(c, n, what);
    int id;
    if (!name)
        return -1;
    id = fpeg_output_find(name);
    if (id < 0) {
        fpeg_sy_hint(name, names, fpeg_output_names(names), hint, sizeof hint);
        fpeg_sy_fail(c, n, "unknown output '%s' %s", name, hint);
        return -1;
    }
    if (!fpeg_output_defined(c->s->model, (fpeg_output_id)id)) {
        fpeg_sy_fail(c, n, "output '%s' is not defined for model %s", name,
                     fpeg_model_str(c->s->model));
        return -1;
    }
    return id;
}

/* Key checks for fpeg_sy_check_keys: a parameter's or an output's name. */
int fpeg_sy_param_key(const fpeg_spec_ctx *c, yaml_node_t *k)
{
    return fpeg_sy_param(c, k);
}

int fpeg_sy_output_key(const fpeg_spec_ctx *c, yaml_node_t *k)
{
    return fpeg_sy_output(c, k, "constraint");
}

/* Gives parameter id the role `role` (e.g. "an axis"), or fails if it has
 * one already. */
int fpeg_sy_claim(fpeg_spec_ctx *c, int id, yaml_node_t *key, const char *role)
{
    if (c->claim_key[id])
        return fpeg_sy_fail(c, key, "'%s' is both %s (line %zu) and %s",
                            fpeg_sy_text(key), c->claim_role[id],
                            fpeg_sy_line(c->claim_key[id]), role);
    c->claim_key[id] = key;
    c->claim_role[id] = role;
    return 0;
}

/* A {from, to} pair of parameter or output `name`, checked from < to
 * (strict) or from <= to.  Messages point at the `to` node. */
int fpeg_sy_check_order(const fpeg_spec_ctx *c, yaml_node_t *lo_node,
                        yaml_node_t *hi_node, double lo, double hi,
                        const char *what, const char *lo_key,
                        const char *hi_key, int allow_equal)
{
    if (lo > hi)
        return fpeg_sy_fail(
            c, hi_node, "%s: inverted range: %s '%s' is above %s '%s'", what,
            lo_key, fpeg_sy_text(lo_node), hi_key, fpeg_sy_text(hi_node));
    if (lo == hi && !allow_equal)
        return fpeg_sy_fail(
            c, hi_node, "%s: empty range: %s '%s' equals %s '%s'", what, lo_key,
            fpeg_sy_text(lo_node), hi_key, fpeg_sy_text(hi_node));
    return 0;
}

/* A parameter's range entry (spec_impl.h). */
int fpeg_sy_param_range(fpeg_spec_ctx *c, const yaml_node_pair_t *p,
                        const char *noun, const char *role, const char *form,
                        const char *const *keys, int nkeys, double *lo,
                        double *hi)
{
    yaml_node_t *k = fpeg_sy_node(c, p->key), *val = fpeg_sy_node(c, p->value);
    yaml_node_t *vfrom, *vto;
    const fpeg_param_info *info;
    char where[96];
    int id = fpeg_sy_param(c, k);
    if (id < 0)
        return -1;
    info = fpeg_param_info_get((fpeg_param_id)id);
    snprintf(where, sizeof where, "%s '%s'", noun, info->name);
    if (fpeg_sy_claim(c, id, k, role) ||
        fpeg_sy_check_mapping(c, val, where, keys, nkeys))
        return -1;
    vfrom = fpeg_sy_find(c, val, "from", NULL);
    vto = fpeg_sy_find(c, val, "to", NULL);
    if (!vfrom || !vto)
        return fpeg_sy_fail(c, k, "%s: missing key '%s' (a %s is %s)", where,
                            !vfrom ? "from" : "to", noun, form);
    if (fpeg_sy_quantity(c, vfrom, info->dim, info->name, lo) ||
        fpeg_sy_quantity(c, vto, info->dim, info->name, hi) ||
        fpeg_sy_check_order(c, vfrom, vto, *lo, *hi, where, "from", "to", 0))
        return -1;
    return id;
}

/* -------------------------------------------------------- node positions */

typedef struct {
    fpeg_spec_ctx *c;
    unsigned char *seen; /* per libyaml node: indexed once (aliases) */
    size_t n, bytes;     /* counted, then filled */
    fpeg_spec_node *nodes;
    char *keys;
} fpeg_sy_walk;

static size_t fpeg_sy_node_id(const fpeg_spec_ctx *c, const yaml_node_t *n)
{
    return (size_t)(n - c->doc->nodes.start);
}

static fpeg_spec_pos fpeg_sy_pos(const yaml_node_t *n)
{
    fpeg_spec_pos p;
    p.line = n->start_mark.line + 1;
    p.col = n->start_mark.column + 1;
    return p;
}

/* Visits n and what it holds, depth first in document order: counts (when
 * w->nodes is NULL) or fills.  An aliased node is visited once, so an alias
 * bomb costs nothing; depth is bounded by the depth check at parse time. */
static void fpeg_sy_visit(fpeg_sy_walk *w, yaml_node_t *n, size_t parent,
                          const yaml_node_t *key, size_t item)
{
    size_t id = fpeg_sy_node_id(w->c, n), self = w->n;
    if (w->seen[id])
        return;
    w->seen[id] = 1;
    if (w->nodes) {
        fpeg_spec_node *e = &w->nodes[self];
        e->parent = parent;
        e->item = item;
        e->key = NULL;
        e->key_pos.line = e->key_pos.col = 0;
        e->pos = fpeg_sy_pos(n);
        if (key && key->type == YAML_SCALAR_NODE) {
            size_t len = strlen(fpeg_sy_text(key)) + 1;
            memcpy(w->keys + w->bytes, fpeg_sy_text(key), len);
            e->key = w->keys + w->bytes;
            e->key_pos = fpeg_sy_pos(key);
            w->bytes += len;
        }
    } else if (key && key->type == YAML_SCALAR_NODE) {
        w->bytes += strlen(fpeg_sy_text(key)) + 1;
    }
    w->n++;
    if (n->type == YAML_MAPPING_NODE) {
        for (yaml_node_pair_t *p = n->data.mapping.pairs.start;
             p < n->data.mapping.pairs.top; p++)
            fpeg_sy_visit(w, fpeg_sy_node(w->c, p->value), self,
                          fpeg_sy_node(w->c, p->key), 0);
    } else if (n->type == YAML_SEQUENCE_NODE) {
        size_t k = 0;
        for (yaml_node_item_t *it = n->data.sequence.items.start;
             it < n->data.sequence.items.top; it++, k++)
            fpeg_sy_visit(w, fpeg_sy_node(w->c, *it), self, NULL, k);
    }
}

int fpeg_sy_index(fpeg_spec_ctx *c, yaml_node_t *root)
{
    size_t total = (size_t)(c->doc->nodes.top - c->doc->nodes.start);
    fpeg_sy_walk w;
    memset(&w, 0, sizeof w);
    w.c = c;
    w.seen = calloc(total ? total : 1, 1);
    if (!w.seen)
        return fpeg_sy_fail_at(c, 1, 1, "out of memory");
    fpeg_sy_visit(&w, root, SIZE_MAX, NULL, 0);
    w.nodes = malloc((w.n ? w.n : 1) * sizeof *w.nodes);
    w.keys = malloc(w.bytes ? w.bytes : 1);
    if (!w.nodes || !w.keys) {
        free(w.seen);
        free(w.nodes);
        free(w.keys);
        return fpeg_sy_fail_at(c, 1, 1, "out of memory");
    }
    memset(w.seen, 0, total ? total : 1);
    w.n = w.bytes = 0;
    fpeg_sy_visit(&w, root, SIZE_MAX, NULL, 0);
    free(w.seen);
    c->s->nodes = w.nodes;
    c->s->node_keys = w.keys;
    c->s->nnodes = w.n;
    return 0;
}

/* The child of node `parent` named by the n characters at name: a key of a
 * mapping or an index of a list.  SIZE_MAX if none.  Children follow their
 * parent in the table. */
static size_t fpeg_sy_child(const fpeg_spec *s, size_t parent, const char *name,
                            size_t n)
{
    char *end;
    unsigned long long item = strtoull(name, &end, 10);
    int is_index =
        n > 0 && (size_t)(end - name) == n && name[0] != '-' && name[0] != '+';
    for (size_t i = parent + 1; i < s->nnodes; i++) {
        const fpeg_spec_node *e = &s->nodes[i];
        if (e->parent != parent)
            continue;
        if (e->key ? strlen(e->key) == n && strncmp(e->key, name, n) == 0
                   : is_index && e->item == item)
            return i;
    }
    return SIZE_MAX;
}

int fpeg_spec_where(const fpeg_spec *s, const char *path, fpeg_spec_pos *pos,
                    fpeg_spec_pos *key_pos)
{
    fpeg_spec_pos none = {0, 0};
    size_t at = 0;
    *pos = none;
    if (key_pos)
        *key_pos = none;
    if (!s || !path || s->nnodes == 0)
        return 0;
    while (*path) {
        const char *slash = strchr(path, '/');
        size_t n = slash ? (size_t)(slash - path) : strlen(path);
        at = fpeg_sy_child(s, at, path, n);
        if (at == SIZE_MAX)
            return 0;
        path += n + (slash ? 1 : 0);
    }
    *pos = s->nodes[at].pos;
    if (key_pos)
        *key_pos = s->nodes[at].key_pos;
    return 1;
}
