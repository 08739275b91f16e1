/* fpeg: sweep and optimisation spec files (YAML), and the cases they name.
 *
 *   model: otto
 *   parameters: {mass: 5 kg, eta_comb: 0.5}
 *   axes:                      # or design: {...}, or cases: file.csv
 *     p_intake: {from: 1.2 bar, to: 2.0 bar, num: 41}
 *     load:     {values: [200, 395, 600]}
 *   integrator: {steps_per_cycle: 200}
 *   output: fig3.h5
 *
 * Every problem is found at load time and reported as
 * "FILE:LINE:COLUMN: message" (1-based, the node the user wrote), e.g.
 * "sweeps/fig3.yaml:12:5: unknown parameter 'strok' (did you mean 'stroke'?)".
 * Values are SI inside the struct; parameters stay unresolved (derived fields
 * NAN unless given), so each case goes through fpeg_params_resolve later. */
#ifndef FPEG_SPEC_H
#define FPEG_SPEC_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "fpeg/engine.h"
#include "fpeg/params.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FPEG_SPEC_GRID,    /* axes: the full grid */
    FPEG_SPEC_DESIGN,  /* design: lhs | sobol | random */
    FPEG_SPEC_CASES,   /* cases: a CSV file */
    FPEG_SPEC_OPTIMIZE /* optimize: */
} fpeg_spec_kind;

/* What the caller accepts (bit flags). */
enum { FPEG_SPEC_EXPECT_SWEEP = 1, FPEG_SPEC_EXPECT_OPTIMIZE = 2 };

/* Upper bounds, checked at load time. */
/* Grid cases.  A sweep holds no results in memory (1 bit a case, plus its
 * slabs); its journal needs 296 bytes a case on disk and the output up to
 * 8 bytes an output variable and 1 for status a case (less, compressed), so
 * the practical limit is the disk's: 10^9 cases need about 296 GB of
 * journal. */
#define FPEG_SPEC_MAX_CASES     1000000000u
#define FPEG_SPEC_MAX_ROWS      10000000u /* design samples, CSV rows */
#define FPEG_OPT_MAX_EVALS      10000000L /* optimize: max_evals */
#define FPEG_SPEC_SOBOL_MAX_DIM 40        /* GSL's Sobol generator */
/* Input files: regular files only (no FIFO, device or directory), at most
 * these sizes in bytes. */
#define FPEG_SPEC_MAX_FILE_BYTES ((size_t)64 << 20) /* the spec: 64 MiB */
#define FPEG_SPEC_MAX_CSV_BYTES  ((size_t)1 << 30)  /* cases: CSV: 1 GiB */

/* One grid axis: SI values in the order they were written (from .. to
 * ascending; a `values:` list as listed, without duplicates). */
typedef struct {
    int param; /* fpeg_param_id */
    size_t n;
    double *values;
    int log_spacing; /* 1 for spacing: log */
} fpeg_spec_axis;

/* The objective id of a `fit:` (no output of its own). */
#define FPEG_OPT_FIT (-2)

/* The optimize: section.  Bounds and limits are SI. */
typedef struct fpeg_spec_opt {
    int objective; /* fpeg_output_id, or FPEG_OPT_FIT */
    int sense;     /* +1 maximize, -1 minimize */
    /* fit: (objective FPEG_OPT_FIT, sense -1) minimise
     * sum fit_weight ((output - fit_target) / fit_target)^2 over the nfit
     * outputs.  Each is also the last nfit entries of the constraint list,
     * unbounded (both NAN), so the optimizer logs its value per evaluation. */
    int nfit;
    int fit_output[FPEG_OUT_COUNT];
    double fit_target[FPEG_OUT_COUNT], fit_weight[FPEG_OUT_COUNT];
    int nvars;
    int var_param[FPEG_PARAM_COUNT];
    double lo[FPEG_PARAM_COUNT], hi[FPEG_PARAM_COUNT];
    double start[FPEG_PARAM_COUNT]; /* NAN where no start was given */
    int ncons;
    int con_output[FPEG_OUT_COUNT];
    double con_min[FPEG_OUT_COUNT], con_max[FPEG_OUT_COUNT]; /* NAN: absent */
    char algorithm[64]; /* "auto" unless given; validated by the optimizer */
    int starts;         /* multistart count, default 1 */
    long max_evals;     /* default 1000 */
    double max_time;    /* [s], 0 = no limit (default) */
    double xtol_rel;    /* default 1e-6; 0 = off */
    double ftol_rel;    /* default 0 = off */
    uint64_t seed;      /* default 1 */
} fpeg_spec_opt;

/* Where a node of the spec file starts: 1-based line and column (in
 * characters); line 0 where it is not known (a spec built in code). */
typedef struct {
    size_t line, col;
} fpeg_spec_pos;

/* One node of the spec's YAML document, in document order, so that
 * messages written after loading (the optimizer's checks) can name the
 * place without reading the text again (see fpeg_spec_where). */
typedef struct {
    size_t parent;   /* index in nodes of the enclosing node; SIZE_MAX: root */
    const char *key; /* the mapping key it is written under; NULL for a list
                      * item or the root */
    size_t item;     /* index in the enclosing list */
    fpeg_spec_pos key_pos; /* where the key starts ({0, 0}: no key) */
    fpeg_spec_pos pos;     /* where the value starts */
} fpeg_spec_node;

typedef struct {
    char *path; /* as given for messages */
    char *text; /* the spec text, NUL-terminated */
    size_t text_len;
    char sha256[65];       /* hex digest of text */
    char *cases_path;      /* CASES: the CSV as opened, else NULL */
    char cases_sha256[65]; /* CASES: hex digest of the CSV, else "" */
    char *title;           /* NULL when not given */
    char *output;          /* NULL when not given */
    fpeg_model model;
    fpeg_params base;                      /* defaults + `parameters:` */
    unsigned char fixed[FPEG_PARAM_COUNT]; /* 1 where `parameters:` set it */
    fpeg_integrator integ;                 /* defaults + `integrator:` */
    fpeg_spec_kind kind;

    /* GRID */
    int naxes;
    fpeg_spec_axis axes[FPEG_PARAM_COUNT];

    /* DESIGN */
    char design_kind[16]; /* "lhs", "sobol" or "random" */
    uint64_t seed;        /* default 1 */
    double range_lo[FPEG_PARAM_COUNT],
        range_hi[FPEG_PARAM_COUNT]; /* per vary */

    /* DESIGN and CASES: the varied parameters and the case table */
    int nvary;
    int vary_param[FPEG_PARAM_COUNT];
    size_t ncases;
    double *vary_values; /* ncases x nvary, row-major, SI */

    /* OPTIMIZE */
    fpeg_spec_opt opt;

    /* Every node of the document (an aliased node once), and the text of
     * their keys. */
    size_t nnodes;
    fpeg_spec_node *nodes;
    char *node_keys;

    /* "FILE:LINE:COLUMN: warning: ...\n" lines (see fpeg_spec_warnings);
     * NULL when there are none. */
    char *warnings;
} fpeg_spec;

/* Reads and checks a spec file.  `expect` is a mask of FPEG_SPEC_EXPECT_*
 * (0 takes either kind); a spec of the other kind is an error.  NULL on
 * error, with "FILE:LINE:COLUMN: message" in err (errlen bytes); a file that
 * cannot be read gives "FILE: cannot read the spec: REASON". */
fpeg_spec *fpeg_spec_load(const char *path, int expect, char *err,
                          size_t errlen);
/* The same from text; path_for_messages names it in messages and gives the
 * directory a `cases:` file is relative to (NULL: "<spec>", current dir). */
fpeg_spec *fpeg_spec_parse(const char *text, size_t len,
                           const char *path_for_messages, int expect, char *err,
                           size_t errlen);
void fpeg_spec_destroy(fpeg_spec *s); /* NULL is a no-op */

/* Number of cases: the product of the axis sizes for a grid, the rows for a
 * design or CSV, 0 for an optimize spec. */
size_t fpeg_spec_case_count(const fpeg_spec *s);
/* Case i's inputs: base plus this case's values (unresolved).  A grid runs in
 * C order, the last axis fastest.  For i out of range, or an optimize spec,
 * *out is the base. */
void fpeg_spec_case_params(const fpeg_spec *s, size_t i, fpeg_params *out);
/* Grid: case i's index along each axis (naxes entries).  Others: idx[0] = i. */
void fpeg_spec_case_index(const fpeg_spec *s, size_t i, size_t idx[]);

const char *fpeg_spec_kind_str(fpeg_spec_kind k);

/* Where the node at path starts.  path names the mapping keys and list
 * indices from the top, separated by '/': "optimize/algorithm",
 * "axes/load/values/2", "" for the whole document.  *pos gets where its
 * value starts and *key_pos (may be NULL) where its key does ({0, 0} for a
 * list item or the root).  1 if there is such a node, else 0 with both
 * {0, 0}. */
int fpeg_spec_where(const fpeg_spec *s, const char *path, fpeg_spec_pos *pos,
                    fpeg_spec_pos *key_pos);

/* Accessors: what the CLI reads of a spec. */
fpeg_spec_kind fpeg_spec_get_kind(const fpeg_spec *s);
fpeg_model fpeg_spec_model(const fpeg_spec *s);
const char *fpeg_spec_path(const fpeg_spec *s);   /* as given */
const char *fpeg_spec_text(const fpeg_spec *s);   /* NUL-terminated */
const char *fpeg_spec_sha256(const fpeg_spec *s); /* hex of the text */
const char *fpeg_spec_title(const fpeg_spec *s);  /* NULL: not given */
const char *fpeg_spec_output(const fpeg_spec *s); /* NULL: not given */
const fpeg_integrator *fpeg_spec_integrator(const fpeg_spec *s);
/* What loading found suspect but not wrong, one "FILE:LINE:COLUMN: warning:
 * ..." line each, newline-terminated ("" when none): a bare number that is
 * implausible for its quantity (a stroke of 30, i.e. 30 m), in the spec or
 * its cases file.  The spec is still valid; the CLI prints them to stderr. */
const char *fpeg_spec_warnings(const fpeg_spec *s);

/* Prints the plan of a sweep spec: its file, sha256, title, model, the
 * dimensions (axes with their values; design or cases with the varied
 * parameters and their ranges) and the fixed parameters, in the display
 * units (units.c), as `fpeg sweep check` shows them. */
void fpeg_spec_print_plan(const fpeg_spec *s, FILE *f);
/* "integrator  steps_per_cycle 200, rtol ..." and a newline. */
void fpeg_spec_print_integrator(const fpeg_spec *s, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
