/* fpeg: sweep and optimisation specs (include/fpeg/spec.h), the top level:
 * parse and load, the keys every spec has (model, title, output,
 * parameters, integrator), which section runs, and the case accessors.  The
 * module's files are listed in spec_impl.h.
 *
 * All checks happen at load time, before anything runs: unknown keys and
 * names (with a suggestion), wrong types, units of the wrong dimension,
 * empty or inverted ranges, names given twice. */
#define _POSIX_C_SOURCE 200809L

#include "fpeg/spec.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <yaml.h>

#include "sha256.h"
#include "spec_impl.h"

/* -------------------------------------------------------------- top level */

static int fpeg_spec_read_model(fpeg_spec_ctx *c, yaml_node_t *root)
{
    const char *names[FPEG_MODEL_COUNT];
    char hint[256];
    yaml_node_t *v = fpeg_sy_find(c, root, "model", NULL);
    const char *t;
    int m;
    for (int i = 0; i < FPEG_MODEL_COUNT; i++)
        names[i] = fpeg_model_str((fpeg_model)i);
    if (!v)
        return fpeg_sy_fail(c, root,
                            "missing key 'model' (one of: linear, ideal, "
                            "otto, realgas)");
    t = fpeg_sy_scalar(c, v, "model");
    if (!t)
        return -1;
    m = fpeg_model_find(t);
    if (m < 0) {
        fpeg_sy_hint(t, names, FPEG_MODEL_COUNT, hint, sizeof hint);
        return fpeg_sy_fail(c, v, "unknown model '%s' %s", t, hint);
    }
    c->s->model = (fpeg_model)m;
    return 0;
}

static int fpeg_spec_read_parameters(fpeg_spec_ctx *c, yaml_node_t *v)
{
    yaml_node_pair_t *p;
    if (fpeg_sy_is_null(v))
        return 0;
    if (fpeg_sy_check_keys(c, v, "parameters", NULL, 0, fpeg_sy_param_key))
        return -1;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_sy_node(c, p->key),
                    *val = fpeg_sy_node(c, p->value);
        int id = fpeg_sy_param(c, k);
        double x;
        if (id < 0)
            return -1;
        if (fpeg_sy_value(c, val, id, &x))
            return -1;
        if (fpeg_sy_claim(c, id, k, "fixed under parameters"))
            return -1;
        *fpeg_param_ref(&c->s->base, (fpeg_param_id)id) = x;
        c->s->fixed[id] = 1;
    }
    return 0;
}

static int fpeg_spec_read_integrator(fpeg_spec_ctx *c, yaml_node_t *v)
{
    static const char *const keys[] = {
        "steps_per_cycle", "rtol",           "max_cycles", "t_max",
        "accelerate",      "time_transform", "gamma_model"};
    fpeg_integrator *in = &c->s->integ;
    yaml_node_pair_t *p;
    char msg[256];
    if (fpeg_sy_is_null(v))
        return 0;
    if (fpeg_sy_check_mapping(c, v, "integrator", keys,
                              (int)(sizeof keys / sizeof keys[0])))
        return -1;
    for (p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        yaml_node_t *k = fpeg_sy_node(c, p->key),
                    *val = fpeg_sy_node(c, p->value);
        const char *name = fpeg_sy_text(k);
        long l;
        if (strcmp(name, "steps_per_cycle") == 0) {
            if (fpeg_sy_integer(c, val, name, 1, FPEG_INTEG_MAX_STEPS, &l))
                return -1;
            in->steps_per_cycle = (int)l;
        } else if (strcmp(name, "max_cycles") == 0) {
            if (fpeg_sy_integer(c, val, name, 1, FPEG_INTEG_MAX_CYCLES, &l))
                return -1;
            in->max_cycles = (int)l;
        } else if (strcmp(name, "rtol") == 0) {
            if (fpeg_sy_quantity(c, val, FPEG_DIM_NONE, name, &in->rtol))
                return -1;
        } else if (strcmp(name, "t_max") == 0) {
            if (fpeg_sy_quantity(c, val, FPEG_DIM_TIME, name, &in->t_max))
                return -1;
        } else if (strcmp(name, "accelerate") == 0) {
            if (fpeg_sy_bool(c, val, name, &in->accelerate))
                return -1;
        } else if (strcmp(name, "time_transform") == 0) {
            if (fpeg_sy_bool(c, val, name, &in->time_transform))
                return -1;
        } else { /* gamma_model */
            static const char *const kinds[] = {"nasa", "constant"};
            const char *t = fpeg_sy_scalar(c, val, name);
            if (!t)
                return -1;
            /* the older spelling of the realgas parameter gamma_model */
            if (strcmp(t, "nasa") == 0)
                c->s->base.gamma_model = FPEG_GAMMA_MODEL_NASA;
            else if (strcmp(t, "constant") == 0)
                c->s->base.gamma_model = FPEG_GAMMA_MODEL_CONSTANT;
            else {
                fpeg_sy_hint(t, kinds, 2, msg, sizeof msg);
                return fpeg_sy_fail(c, val, "gamma_model: unknown '%s' %s", t,
                                    msg);
            }
            if (c->s->model != FPEG_MODEL_REALGAS)
                return fpeg_sy_fail(c, k,
                                    "gamma_model applies to model realgas "
                                    "only (this spec's model is %s)",
                                    fpeg_model_str(c->s->model));
        }
        /* Defaults pass, so the first failure belongs to this key. */
        if (fpeg_integrator_check(in, msg, sizeof msg))
            return fpeg_sy_fail(c, val, "integrator: %s", msg);
    }
    return 0;
}

/* ------------------------------------------------------------------- files */

/* Reads a whole regular file of at most max bytes; 0, or -1 with the reason
 * in why.  A FIFO, device or directory is refused before anything is read
 * (O_NONBLOCK: opening a FIFO does not wait for a writer), so `/dev/zero`
 * or a pipe cannot make the reader grow until memory runs out. */
int fpeg_spec_read_file(const char *path, size_t max, char **text,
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

/* ---------------------------------------------------------------- the spec */

/* The node to blame for parameter id: its key under `parameters:`, else
 * its axis key, else `model:` (the model is what refuses it). */
static yaml_node_t *fpeg_spec_blame(fpeg_spec_ctx *c, yaml_node_t *root, int id)
{
    const fpeg_param_info *info = fpeg_param_info_get((fpeg_param_id)id);
    const char *name = info ? info->name : "";
    yaml_node_t *k = NULL, *sec;
    if (info && (sec = fpeg_sy_find(c, root, "parameters", NULL)) &&
        sec->type == YAML_MAPPING_NODE && fpeg_sy_find(c, sec, name, &k) && k)
        return k;
    if (info && (sec = fpeg_sy_find(c, root, "axes", NULL)) &&
        sec->type == YAML_MAPPING_NODE && fpeg_sy_find(c, sec, name, &k) && k)
        return k;
    if (fpeg_sy_find(c, root, "model", &k) && k)
        return k;
    return root;
}

/* The parameter a model check's message starts with ("combustion = ...",
 * "burn_duration = ...", "load: ..."), or -1. */
static int fpeg_spec_msg_param(const char *msg)
{
    char name[64];
    size_t n = strcspn(msg, " :=");
    if (n == 0 || n >= sizeof name)
        return -1;
    memcpy(name, msg, n);
    name[n] = '\0';
    return fpeg_param_find(name);
}

/* Sub-model rules the spec can check at load: the combinations given
 * explicitly (load with generator: circuit), and the model's own checks
 * of the base case with each value of every choice axis. */
static int fpeg_spec_check_model(fpeg_spec_ctx *c, yaml_node_t *root)
{
    fpeg_spec *s = c->s;
    char msg[512];
    fpeg_params p = s->base;
    int nchoice = 0;
    if (fpeg_params_check_given(&p, s->fixed, msg, sizeof msg))
        return fpeg_sy_fail(c, fpeg_spec_blame(c, root, FPEG_PARAM_LOAD), "%s",
                            msg);
    for (int a = 0; a < s->naxes; a++) {
        const fpeg_spec_axis *ax = &s->axes[a];
        if (fpeg_param_info_get((fpeg_param_id)ax->param)->dim !=
            FPEG_DIM_CHOICE)
            continue;
        nchoice++;
        for (size_t j = 0; j < ax->n; j++) {
            fpeg_params q = p;
            *fpeg_param_ref(&q, (fpeg_param_id)ax->param) = ax->values[j];
            if (ax->param == FPEG_PARAM_GENERATOR &&
                fpeg_params_check_given(&q, s->fixed, msg, sizeof msg))
                return fpeg_sy_fail(c, fpeg_spec_blame(c, root, ax->param),
                                    "%s", msg);
            if (fpeg_model_check(s->model, &q, msg, sizeof msg)) {
                int id = fpeg_spec_msg_param(msg);
                return fpeg_sy_fail(
                    c, fpeg_spec_blame(c, root, id >= 0 ? id : ax->param), "%s",
                    msg);
            }
        }
    }
    /* The base case itself is resolved per case (a swept parameter may
     * complete it); only what the model refuses is reported here. */
    if (nchoice == 0 && fpeg_params_resolve(&p, NULL, 0) == 0 &&
        fpeg_model_check(s->model, &p, msg, sizeof msg)) {
        int id = fpeg_spec_msg_param(msg);
        return fpeg_sy_fail(c, fpeg_spec_blame(c, root, id >= 0 ? id : -1),
                            "%s", msg);
    }
    return 0;
}

static int fpeg_spec_build(fpeg_spec_ctx *c, yaml_node_t *root, int expect)
{
    static const char *const keys[] = {"model",      "title",      "output",
                                       "parameters", "integrator", "axes",
                                       "design",     "cases",      "optimize"};
    fpeg_spec *s = c->s;
    yaml_node_pair_t *p;
    yaml_node_t *sec_key = NULL, *sec_val = NULL, *x;

    if (fpeg_sy_check_mapping(c, root, NULL, keys,
                              (int)(sizeof keys / sizeof keys[0])))
        return -1;
    if (fpeg_spec_read_model(c, root))
        return -1;
    if ((x = fpeg_sy_find(c, root, "title", NULL)) && !fpeg_sy_is_null(x) &&
        fpeg_sy_string(c, x, "title", &s->title))
        return -1;
    if ((x = fpeg_sy_find(c, root, "output", NULL)) &&
        fpeg_sy_string(c, x, "output", &s->output))
        return -1;
    if ((x = fpeg_sy_find(c, root, "parameters", NULL)) &&
        fpeg_spec_read_parameters(c, x))
        return -1;
    if ((x = fpeg_sy_find(c, root, "integrator", NULL)) &&
        fpeg_spec_read_integrator(c, x))
        return -1;

    /* Exactly one of axes, design, cases (a sweep) or optimize. */
    for (p = root->data.mapping.pairs.start; p < root->data.mapping.pairs.top;
         p++) {
        yaml_node_t *k = fpeg_sy_node(c, p->key);
        const char *name = fpeg_sy_text(k);
        if (strcmp(name, "axes") && strcmp(name, "design") &&
            strcmp(name, "cases") && strcmp(name, "optimize"))
            continue;
        if (sec_key) {
            const char *first = fpeg_sy_text(sec_key);
            int opt = !strcmp(name, "optimize") || !strcmp(first, "optimize");
            return fpeg_sy_fail(
                c, k, "'%s' cannot be combined with '%s' (line %zu): %s", name,
                first, fpeg_sy_line(sec_key),
                opt ? "a spec either sweeps (axes, design or cases) or "
                      "optimizes"
                    : "a sweep has exactly one of axes, design or cases");
        }
        sec_key = k;
        sec_val = fpeg_sy_node(c, p->value);
    }
    if (!sec_key) {
        const char *need = expect == FPEG_SPEC_EXPECT_OPTIMIZE
                               ? "missing key 'optimize'"
                           : expect == FPEG_SPEC_EXPECT_SWEEP
                               ? "missing one of 'axes', 'design' or 'cases'"
                               : "missing one of 'axes', 'design', 'cases' or "
                                 "'optimize'";
        return fpeg_sy_fail(c, root, "nothing to run: %s", need);
    }
    if (!strcmp(fpeg_sy_text(sec_key), "optimize")) {
        if (!(expect & FPEG_SPEC_EXPECT_OPTIMIZE))
            return fpeg_sy_fail(c, sec_key,
                                "this is an optimize spec ('optimize:'); run "
                                "it with fpeg optimize, or give a sweep "
                                "(axes, design or cases)");
        return fpeg_spec_sec_optimize(c, sec_key, sec_val) ||
                       fpeg_spec_check_model(c, root)
                   ? -1
                   : 0;
    }
    if (!(expect & FPEG_SPEC_EXPECT_SWEEP))
        return fpeg_sy_fail(c, sec_key,
                            "this is a sweep spec ('%s:'); run it with fpeg "
                            "sweep, or give an 'optimize:' section",
                            fpeg_sy_text(sec_key));
    int rc;
    if (!strcmp(fpeg_sy_text(sec_key), "axes"))
        rc = fpeg_spec_sec_axes(c, sec_key, sec_val);
    else if (!strcmp(fpeg_sy_text(sec_key), "design"))
        rc = fpeg_spec_sec_design(c, sec_key, sec_val);
    else
        rc = fpeg_spec_sec_cases(c, sec_val);
    return rc || fpeg_spec_check_model(c, root) ? -1 : 0;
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
        return fpeg_sy_fail_at(c, 1, 1, "out of memory reading the spec");
    case YAML_READER_ERROR:
        fpeg_offset_pos(c->s->text, c->s->text_len, yp->problem_offset, &line,
                        &col);
        return fpeg_sy_fail_at(c, line, col, "unreadable text: %s", problem);
    default:
        break;
    }
    line = yp->problem_mark.line + 1;
    col = yp->problem_mark.column + 1;
    if (yp->context)
        return fpeg_sy_fail_at(c, line, col,
                               "YAML syntax error: %s (%s at line %zu, "
                               "column %zu)",
                               problem, yp->context,
                               (size_t)yp->context_mark.line + 1,
                               (size_t)yp->context_mark.column + 1);
    return fpeg_sy_fail_at(c, line, col, "YAML syntax error: %s", problem);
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
                rc = fpeg_sy_fail_at(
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
        fpeg_sy_fail_at(&c, 1, 1, "no spec text");
        return NULL;
    }
    if (!(expect & (FPEG_SPEC_EXPECT_SWEEP | FPEG_SPEC_EXPECT_OPTIMIZE)))
        expect = FPEG_SPEC_EXPECT_SWEEP | FPEG_SPEC_EXPECT_OPTIMIZE;
    s = calloc(1, sizeof *s);
    if (!s) {
        fpeg_sy_fail_at(&c, 1, 1, "out of memory");
        return NULL;
    }
    c.s = s;
    fpeg_spec_defaults(s);
    s->path = strdup(c.path);
    s->text = malloc(len + 1);
    if (!s->path || !s->text) {
        fpeg_sy_fail_at(&c, 1, 1, "out of memory");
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
        fpeg_sy_fail_at(&c, 1, 1, "out of memory");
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
        fpeg_sy_fail_at(&c, 1, 1,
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
                fpeg_sy_fail_at(&c, r2->start_mark.line + 1,
                                r2->start_mark.column + 1,
                                "a second YAML document: a spec file holds "
                                "one (remove the '---' line)");
            else if ((rc = fpeg_spec_build(&c, root, expect)) == 0)
                rc = fpeg_sy_index(&c, root);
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
    if (fpeg_spec_read_file(path, FPEG_SPEC_MAX_FILE_BYTES, &text, &len, why,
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
    free(s->nodes);
    free(s->node_keys);
    free(s->warnings);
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

fpeg_spec_kind fpeg_spec_get_kind(const fpeg_spec *s)
{
    return s->kind;
}

fpeg_model fpeg_spec_model(const fpeg_spec *s)
{
    return s->model;
}

const char *fpeg_spec_path(const fpeg_spec *s)
{
    return s->path;
}

const char *fpeg_spec_text(const fpeg_spec *s)
{
    return s->text;
}

const char *fpeg_spec_sha256(const fpeg_spec *s)
{
    return s->sha256;
}

const char *fpeg_spec_title(const fpeg_spec *s)
{
    return s->title;
}

const char *fpeg_spec_output(const fpeg_spec *s)
{
    return s->output;
}

const char *fpeg_spec_warnings(const fpeg_spec *s)
{
    return s && s->warnings ? s->warnings : "";
}

void fpeg_spec_warn_at(fpeg_spec *s, const char *file, size_t line, size_t col,
                       const char *msg)
{
    char head[64];
    size_t old = s->warnings ? strlen(s->warnings) : 0, n;
    char *w;
    snprintf(head, sizeof head, ":%zu:%zu: warning: ", line, col);
    n = old + strlen(file) + strlen(head) + strlen(msg) + 2;
    w = realloc(s->warnings, n);
    if (!w)
        return; /* a warning lost to a full memory is no error */
    snprintf(w + old, n - old, "%s%s%s\n", file, head, msg);
    s->warnings = w;
}

const fpeg_integrator *fpeg_spec_integrator(const fpeg_spec *s)
{
    return &s->integ;
}
