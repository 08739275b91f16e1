/* fpeg: private parts of the spec module (src/spec*.c).
 *
 *   spec.c        the top level: parse / load / destroy, model, parameters,
 *                 integrator, which section runs, the case accessors
 *   spec_yaml.c   libyaml access: messages at a node, keys, values, names,
 *                 and the position table of every node (fpeg_spec_where)
 *   spec_sweep.c  the sweep sections: axes, design, cases
 *   spec_opt.c    the optimize section
 *   spec_csv.c    the cases file
 *   spec_print.c  the plan of a sweep spec (fpeg_spec_print_plan)
 *
 * Every reader takes the parse context, reports the first problem as
 * "FILE:LINE:COLUMN: message" into c->err (through fail.c) and returns
 * FPEG_EINVAL (-1), or 0. */
#ifndef FPEG_SPEC_IMPL_H
#define FPEG_SPEC_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include <yaml.h>

#include "fail.h"
#include "fpeg/error.h"
#include "fpeg/params.h"
#include "fpeg/spec.h"

/* Optimizer defaults (documented in spec.h) and integrator limits. */
#define FPEG_OPT_DEFAULT_STARTS    1
#define FPEG_OPT_DEFAULT_MAX_EVALS 1000
#define FPEG_OPT_DEFAULT_XTOL_REL  1e-6
#define FPEG_OPT_MAX_STARTS        1000000
#define FPEG_DEFAULT_SEED          1
#define FPEG_INTEG_MAX_STEPS       100000000L
#define FPEG_INTEG_MAX_CYCLES      100000000L

/* The parse of one spec.  Who holds a parameter: fixed, an axis, a design
 * range, a column, a variable; a parameter may have one role only. */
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

/* ------------------------------------------------------ spec_yaml.c */

/* A message at line, col (1-based) or at node n's first character; -1. */
int fpeg_sy_fail_at(const fpeg_spec_ctx *c, size_t line, size_t col,
                    const char *fmt, ...) FPEG_FAIL_PRINTF(4, 5);
int fpeg_sy_fail(const fpeg_spec_ctx *c, const yaml_node_t *n, const char *fmt,
                 ...) FPEG_FAIL_PRINTF(3, 4);
size_t fpeg_sy_line(const yaml_node_t *n);
/* "a mapping", "a list", "a single value" */
const char *fpeg_sy_node_what(const yaml_node_t *n);
/* "(did you mean 'x'?)" or "(expected one of: a, b, c)". */
void fpeg_sy_hint(const char *word, const char *const *names, int n, char *buf,
                  size_t len);

yaml_node_t *fpeg_sy_node(const fpeg_spec_ctx *c, int index);
const char *fpeg_sy_text(const yaml_node_t *n);
/* YAML's null: an empty plain scalar, ~ or null. */
int fpeg_sy_is_null(const yaml_node_t *n);
/* n's text if n is a scalar without NUL characters, else NULL (message). */
const char *fpeg_sy_scalar(const fpeg_spec_ctx *c, yaml_node_t *n,
                           const char *what);

/* How a mapping's keys are checked besides being names (see
 * fpeg_sy_check_keys): fpeg_sy_param_key, fpeg_sy_output_key. */
typedef int (*fpeg_spec_key_check)(const fpeg_spec_ctx *c, yaml_node_t *k);
/* Checks that n is a mapping whose keys are names, each one of allowed
 * (when not NULL) and accepted by check (when not NULL), then that no name
 * is written twice (sorted, O(n log n)): a wrong name is reported before a
 * repeated one.  where: "axis 'stroke'", or NULL at the top level. */
int fpeg_sy_check_keys(const fpeg_spec_ctx *c, yaml_node_t *n,
                       const char *where, const char *const *allowed,
                       int nallowed, fpeg_spec_key_check check);
int fpeg_sy_check_mapping(const fpeg_spec_ctx *c, yaml_node_t *n,
                          const char *where, const char *const *allowed,
                          int nallowed);
int fpeg_sy_param_key(const fpeg_spec_ctx *c, yaml_node_t *k);
int fpeg_sy_output_key(const fpeg_spec_ctx *c, yaml_node_t *k);
/* The value under key `name` of mapping n, or NULL; *key gets the key. */
yaml_node_t *fpeg_sy_find(const fpeg_spec_ctx *c, yaml_node_t *n,
                          const char *name, yaml_node_t **key);
size_t fpeg_sy_mapping_size(const yaml_node_t *n);

/* Values: a quantity of dimension dim into SI (a bare number implausible
 * for the quantity named `what` gets a warning, fpeg_unit_plausible), a
 * whole number in [lo, hi],
 * a seed, a boolean, a non-empty string (copied). */
int fpeg_sy_quantity(const fpeg_spec_ctx *c, yaml_node_t *n, fpeg_dim dim,
                     const char *what, double *out);
/* Parameter id's value from node n: a quantity, or a choice's name. */
int fpeg_sy_value(const fpeg_spec_ctx *c, yaml_node_t *n, int id, double *out);
/* -1 with a message at n when parameter id is a sub-model choice, which
 * has no range (what: "axis", "range", "variable"). */
int fpeg_sy_not_choice(const fpeg_spec_ctx *c, yaml_node_t *n, int id,
                       const char *what);
int fpeg_sy_integer(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                    long lo, long hi, long *out);
int fpeg_sy_seed(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                 uint64_t *out);
int fpeg_sy_bool(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                 int *out);
int fpeg_sy_string(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what,
                   char **out);

/* Names: a parameter at key node k, an output at node n (defined for the
 * spec's model); the id, or -1 with a message. */
int fpeg_sy_param(const fpeg_spec_ctx *c, yaml_node_t *k);
int fpeg_sy_output(const fpeg_spec_ctx *c, yaml_node_t *n, const char *what);
/* Gives parameter id the role `role`, or fails if it has one already. */
int fpeg_sy_claim(fpeg_spec_ctx *c, int id, yaml_node_t *key, const char *role);
/* from < to (or <=, allow_equal); messages point at hi_node. */
int fpeg_sy_check_order(const fpeg_spec_ctx *c, yaml_node_t *lo_node,
                        yaml_node_t *hi_node, double lo, double hi,
                        const char *what, const char *lo_key,
                        const char *hi_key, int allow_equal);

/* One `NAME: {from: A, to: B, ...}` entry of a mapping of parameter ranges
 * (design ranges, optimizer variables): the parameter id, claimed for role,
 * and its bounds in SI (from < to), or -1.  noun ("range") and form
 * ("{from: A, to: B}") name the entry in messages; keys, the keys allowed. */
int fpeg_sy_param_range(fpeg_spec_ctx *c, const yaml_node_pair_t *p,
                        const char *noun, const char *role, const char *form,
                        const char *const *keys, int nkeys, double *lo,
                        double *hi);

/* Fills c->s->nodes with the position of every node under root. */
int fpeg_sy_index(fpeg_spec_ctx *c, yaml_node_t *root);

/* ------------------------------------------------ spec.c, sections */

/* Appends "FILE:LINE:COL: warning: msg" to s's warnings
 * (fpeg_spec_warnings); out of memory drops it. */
void fpeg_spec_warn_at(fpeg_spec *s, const char *file, size_t line, size_t col,
                       const char *msg);
/* Reads a whole regular file of at most max bytes (a FIFO, device or
 * directory is refused before anything is read); 0, or -1 with the reason
 * in why. */
int fpeg_spec_read_file(const char *path, size_t max, char **text,
                        size_t *len, char *why, size_t whylen);
int fpeg_spec_sec_axes(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v);
int fpeg_spec_sec_design(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v);
int fpeg_spec_sec_cases(fpeg_spec_ctx *c, yaml_node_t *v);
int fpeg_spec_sec_optimize(fpeg_spec_ctx *c, yaml_node_t *key, yaml_node_t *v);

/* ------------------------------------------------------- spec_csv.c */

/* A cases table read from CSV text.  `path` names the file in messages
 * ("path:LINE:COL: ..."); a column naming a parameter with taken[id] set is an
 * error (it is fixed or varied elsewhere in the spec).  Bare cells that are
 * implausible for their parameter give one warning per column into warn
 * (when not NULL).  On success returns 0
 * and a malloc'ed table in *values (nrows x ncols, SI) that the caller frees;
 * -1 with a message in err otherwise. */
int fpeg_spec_csv_parse(const char *text, size_t len, const char *path,
                        const unsigned char taken[FPEG_PARAM_COUNT],
                        size_t max_rows, int *ncols,
                        int param[FPEG_PARAM_COUNT], size_t *nrows,
                        double **values, char *err, size_t errlen,
                        fpeg_spec *warn);

#endif
