/* fpeg: the `cases:` file of a sweep spec, a small CSV dialect.
 *
 *   # comment lines and blank lines are skipped
 *   stroke[mm], load, p_intake [bar]
 *   30, 395, 1.2
 *
 * The first other line is the header: parameter names, each with an optional
 * unit in brackets.  Every later line is a case: one value per column.  A
 * value may carry its own unit ("30 mm", "1.2bar"), which is what it means;
 * a bare number is in the column's unit, or SI when the header gives none
 * (so "30mm" under "stroke", "30" under "stroke[mm]" and "3 cm" under
 * "stroke[mm]" are all 30 mm).  Cells are separated by commas;
 * spaces around a cell are ignored, and a cell wrapped in double quotes is
 * unwrapped (no commas inside quotes).  Messages are "path:LINE:COL: ...",
 * 1-based, the column counted in characters. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fail.h"
#include "fpeg/error.h"
#include "spec_impl.h"

#define FPEG_CSV_CELL_MAX 256 /* longest cell or header we take */

typedef struct {
    const char *path;
    char *err;
    size_t errlen;
    fpeg_spec *warn; /* where warnings go; NULL: nowhere */
} fpeg_csv_ctx;

typedef struct {
    const char *p; /* first character, after trimming */
    size_t n;      /* length after trimming */
    size_t col;    /* 1-based column of p */
} fpeg_csv_cell;

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int
fpeg_csv_fail(const fpeg_csv_ctx *c, size_t line, size_t col, const char *fmt,
              ...);

static int fpeg_csv_fail(const fpeg_csv_ctx *c, size_t line, size_t col,
                         const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fpeg_vfailf_at(c->err, c->errlen, FPEG_EINVAL, c->path, line, col, fmt, ap);
    va_end(ap);
    return FPEG_EINVAL;
}

static int fpeg_csv_space(char ch)
{
    return ch == ' ' || ch == '\t';
}

/* Characters (not bytes: UTF-8 continuation bytes are skipped) in [a, b). */
static size_t fpeg_csv_chars(const char *a, const char *b)
{
    size_t n = 0;
    for (; a < b; a++)
        if (((unsigned char)*a & 0xC0) != 0x80)
            n++;
    return n;
}

/* Line ends: LF, CRLF or a lone CR (old Mac files), as the YAML reader
 * takes them.  fpeg_csv_eol gives the end of the line that starts at p,
 * fpeg_csv_next_line the start of the next one. */
static const char *fpeg_csv_eol(const char *p, const char *end)
{
    while (p < end && *p != '\n' && *p != '\r')
        p++;
    return p;
}

static const char *fpeg_csv_next_line(const char *le, const char *end)
{
    if (le < end && *le == '\r') {
        le++;
        if (le < end && *le == '\n')
            le++; /* CRLF */
    } else if (le < end) {
        le++; /* LF */
    }
    return le;
}

static int fpeg_csv_has_nul(const char *a, const char *b)
{
    for (; a < b; a++)
        if (*a == '\0')
            return 1;
    return 0;
}

/* Splits [line, end) at commas into at most max cells; returns the count
 * found (which may exceed max: the rest are not stored). */
static size_t fpeg_csv_split(const char *line, const char *end,
                             fpeg_csv_cell *cells, size_t max)
{
    size_t n = 0;
    const char *p = line;
    for (;;) {
        const char *q = p, *a, *b;
        while (q < end && *q != ',')
            q++;
        a = p;
        b = q;
        while (a < b && fpeg_csv_space(*a))
            a++;
        while (b > a && fpeg_csv_space(b[-1]))
            b--;
        if (b - a >= 2 && *a == '"' && b[-1] == '"') {
            a++;
            b--;
        }
        if (n < max) {
            cells[n].p = a;
            cells[n].n = (size_t)(b - a);
            cells[n].col = fpeg_csv_chars(line, a) + 1;
        }
        n++;
        if (q >= end)
            return n;
        p = q + 1;
    }
}

/* A bounded copy of a cell as a C string. */
static int fpeg_csv_copy(const fpeg_csv_ctx *c, size_t line,
                         const fpeg_csv_cell *cell, char *buf)
{
    if (cell->n >= FPEG_CSV_CELL_MAX)
        return fpeg_csv_fail(c, line, cell->col,
                             "cell longer than %d characters",
                             FPEG_CSV_CELL_MAX - 1);
    memcpy(buf, cell->p, cell->n);
    buf[cell->n] = '\0';
    return 0;
}

typedef struct {
    int param;
    char unit[FPEG_CSV_CELL_MAX]; /* "" when SI */
    size_t col;
    size_t suspect; /* bare cells implausible for the parameter */
    size_t suspect_line, suspect_col;
    char suspect_msg[256]; /* the first one's warning */
} fpeg_csv_column;

static int fpeg_csv_header(const fpeg_csv_ctx *c, size_t line,
                           const fpeg_csv_cell *cells, size_t ncells,
                           const unsigned char *taken, fpeg_csv_column *cols)
{
    char buf[FPEG_CSV_CELL_MAX], msg[256];
    int seen_col[FPEG_PARAM_COUNT];
    for (int i = 0; i < FPEG_PARAM_COUNT; i++)
        seen_col[i] = 0;
    for (size_t k = 0; k < ncells; k++) {
        const fpeg_csv_cell *cell = &cells[k];
        char *open, *name_end;
        int id;
        const fpeg_param_info *info;
        if (fpeg_csv_copy(c, line, cell, buf))
            return -1;
        if (cell->n == 0)
            return fpeg_csv_fail(c, line, cell->col,
                                 "empty column name in the header: each column "
                                 "needs a parameter name");
        cols[k].unit[0] = '\0';
        cols[k].suspect = 0;
        cols[k].col = cell->col;
        open = strchr(buf, '[');
        name_end = open ? open : buf + strlen(buf);
        while (name_end > buf && fpeg_csv_space(name_end[-1]))
            name_end--;
        if (open) {
            char *close = strchr(open, ']');
            char *u = open + 1, *ue;
            size_t ucol = cell->col + fpeg_csv_chars(buf, u);
            if (!close || close[1] != '\0')
                return fpeg_csv_fail(
                    c, line, cell->col,
                    "column '%s': a unit is written as NAME[UNIT], e.g. "
                    "'stroke[mm]'",
                    buf);
            *close = '\0';
            while (fpeg_csv_space(*u))
                u++, ucol++;
            ue = u + strlen(u);
            while (ue > u && fpeg_csv_space(ue[-1]))
                ue--;
            *ue = '\0';
            if (*u == '\0')
                return fpeg_csv_fail(c, line, ucol,
                                     "empty unit in brackets: write the unit "
                                     "or leave the brackets out for SI");
            snprintf(cols[k].unit, sizeof cols[k].unit, "%s", u);
            *name_end = '\0';
            id = fpeg_param_find(buf);
            if (id >= 0) {
                char probe[FPEG_CSV_CELL_MAX + 8];
                double v;
                info = fpeg_param_info_get((fpeg_param_id)id);
                snprintf(probe, sizeof probe, "1 %s", cols[k].unit);
                if (fpeg_unit_parse(probe, info->dim, &v, msg, sizeof msg))
                    return fpeg_csv_fail(c, line, ucol, "%s: %s", info->name,
                                         msg);
            }
        } else {
            *name_end = '\0';
            id = fpeg_param_find(buf);
        }
        if (id < 0) {
            const char *near = fpeg_param_suggest(buf);
            if (near)
                return fpeg_csv_fail(
                    c, line, cell->col,
                    "unknown parameter '%s' in the header (did you mean '%s'?)",
                    buf, near);
            return fpeg_csv_fail(c, line, cell->col,
                                 "unknown parameter '%s' in the header (the "
                                 "names are MODEL.md's, e.g. stroke, p_intake)",
                                 buf);
        }
        if (seen_col[id])
            return fpeg_csv_fail(c, line, cell->col,
                                 "column '%s' appears twice (first in column "
                                 "%d of the header)",
                                 buf, seen_col[id]);
        if (taken && taken[id])
            return fpeg_csv_fail(c, line, cell->col,
                                 "'%s' is both a column here and fixed under "
                                 "parameters: in the spec",
                                 buf);
        seen_col[id] = (int)k + 1;
        cols[k].param = id;
    }
    return 0;
}

static int fpeg_csv_number(const fpeg_csv_ctx *c, size_t line,
                           const fpeg_csv_cell *cell, fpeg_csv_column *col,
                           double *out)
{
    char buf[FPEG_CSV_CELL_MAX], msg[256];
    const fpeg_param_info *info =
        fpeg_param_info_get((fpeg_param_id)col->param);
    const char *name = info->name;
    char *end;
    double v;
    if (cell->n == 0)
        return fpeg_csv_fail(c, line, cell->col, "empty cell in column '%s'",
                             name);
    if (fpeg_csv_copy(c, line, cell, buf))
        return -1;
    if (fpeg_param_info_get((fpeg_param_id)col->param)->dim ==
        FPEG_DIM_CHOICE) { /* a sub-model choice, by name */
        if (fpeg_param_parse_value((fpeg_param_id)col->param, buf, out, msg,
                                   sizeof msg))
            return fpeg_csv_fail(c, line, cell->col, "%s: %s", name, msg);
        return 0;
    }
    v = strtod(buf, &end);
    if (end == buf)
        return fpeg_csv_fail(c, line, cell->col,
                             "'%s' is not a number (column '%s'%s%s%s)", buf,
                             name, col->unit[0] ? ", in " : "", col->unit,
                             col->unit[0] ? "" : ", in SI");
    if (*end != '\0') {
        /* The cell's own unit ("30mm"): it overrides the column's.  Text
         * that is no unit of any quantity ("3O") is a malformed number. */
        int d, known = 0;
        double ignored;
        for (d = 0; d < FPEG_DIM_COUNT && !known; d++)
            known = fpeg_unit_parse(buf, (fpeg_dim)d, &ignored, NULL, 0) == 0;
        if (!known)
            return fpeg_csv_fail(c, line, cell->col,
                                 "'%s' is not a number (column '%s'%s%s%s)",
                                 buf, name, col->unit[0] ? ", in " : "",
                                 col->unit, col->unit[0] ? "" : ", in SI");
        if (fpeg_unit_parse(buf, info->dim, &v, msg, sizeof msg))
            return fpeg_csv_fail(c, line, cell->col, "%s: %s", name, msg);
        *out = v;
        return 0;
    }
    if (!isfinite(v))
        return fpeg_csv_fail(c, line, cell->col,
                             "'%s' is not a finite number (column '%s')", buf,
                             name);
    if (col->unit[0]) {
        char with_unit[2 * FPEG_CSV_CELL_MAX + 2];
        snprintf(with_unit, sizeof with_unit, "%s %s", buf, col->unit);
        if (fpeg_unit_parse(with_unit, info->dim, &v, msg, sizeof msg))
            return fpeg_csv_fail(c, line, cell->col, "%s: %s", name, msg);
    } else if (c->warn &&
               fpeg_unit_plausible(buf, info->dim, name, msg, sizeof msg) &&
               col->suspect++ == 0) {
        snprintf(col->suspect_msg, sizeof col->suspect_msg, "%s", msg);
        col->suspect_line = line;
        col->suspect_col = cell->col;
    }
    *out = v;
    return 0;
}

/* One warning per column with implausible bare cells, at the first. */
static void fpeg_csv_warn(const fpeg_csv_ctx *c, const fpeg_csv_column *col)
{
    char msg[600];
    const char *name = fpeg_param_info_get((fpeg_param_id)col->param)->name;
    if (!c->warn || col->suspect == 0)
        return;
    if (col->suspect > 1)
        snprintf(msg, sizeof msg,
                 "%s (and %zu more bare value%s in column '%s'; a header "
                 "'%s [UNIT]' gives the column a unit)",
                 col->suspect_msg, col->suspect - 1,
                 col->suspect == 2 ? "" : "s", name, name);
    else
        snprintf(msg, sizeof msg, "%s", col->suspect_msg);
    fpeg_spec_warn_at(c->warn, c->path, col->suspect_line, col->suspect_col,
                      msg);
}

int fpeg_spec_csv_parse(const char *text, size_t len, const char *path,
                        const unsigned char taken[FPEG_PARAM_COUNT],
                        size_t max_rows, int *ncols,
                        int param[FPEG_PARAM_COUNT], size_t *nrows,
                        double **values, char *err, size_t errlen,
                        fpeg_spec *warn)
{
    fpeg_csv_ctx c = {path ? path : "<cases>", err, errlen, warn};
    fpeg_csv_column cols[FPEG_PARAM_COUNT];
    fpeg_csv_cell cells[FPEG_PARAM_COUNT + 1];
    const char *p = text, *end = text + len;
    size_t line = 0, ncol = 0, rows = 0, cap = 0, header_line = 0;
    double *vals = NULL;

    *values = NULL;
    *nrows = 0;
    *ncols = 0;
    if (err && errlen)
        err[0] = '\0';
    if (len >= 3 && (unsigned char)p[0] == 0xEF &&
        (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
        p += 3; /* UTF-8 byte-order mark */

    while (p < end) {
        const char *le = fpeg_csv_eol(p, end), *s = p;
        const char *next = fpeg_csv_next_line(le, end);
        size_t n;
        line++;
        if (fpeg_csv_has_nul(p, le)) {
            free(vals);
            return fpeg_csv_fail(&c, line, 1,
                                 "NUL byte in the line: not a text file?");
        }
        while (s < le && (fpeg_csv_space(*s) || *s == '\r'))
            s++;
        if (s == le || *s == '#') {
            p = next;
            continue;
        }
        n = fpeg_csv_split(p, le, cells, FPEG_PARAM_COUNT + 1);
        if (header_line == 0) {
            if (n > FPEG_PARAM_COUNT)
                return fpeg_csv_fail(&c, line, cells[FPEG_PARAM_COUNT].col,
                                     "the header has %zu columns, more than "
                                     "the %d parameters there are",
                                     n, FPEG_PARAM_COUNT);
            if (fpeg_csv_header(&c, line, cells, n, taken, cols))
                return -1;
            ncol = n;
            header_line = line;
        } else {
            if (n != ncol) {
                size_t col;
                if (n > ncol)
                    col = cells[ncol].col; /* the first extra cell */
                else
                    col = fpeg_csv_chars(p, le) + 1; /* where one is missing */
                free(vals);
                return fpeg_csv_fail(&c, line, col,
                                     "this row has %zu cell%s, but the header "
                                     "(line %zu) has %zu columns",
                                     n, n == 1 ? "" : "s", header_line, ncol);
            }
            if (rows >= max_rows) {
                free(vals);
                return fpeg_csv_fail(&c, line, 1,
                                     "more than %zu cases; split the file",
                                     max_rows);
            }
            if (rows == cap) {
                size_t ncap = cap ? 2 * cap : 64;
                double *nv = realloc(vals, ncap * ncol * sizeof *nv);
                if (!nv) {
                    free(vals);
                    return fpeg_csv_fail(&c, line, 1, "out of memory");
                }
                vals = nv;
                cap = ncap;
            }
            for (size_t k = 0; k < ncol; k++)
                if (fpeg_csv_number(&c, line, &cells[k], &cols[k],
                                    &vals[rows * ncol + k])) {
                    free(vals);
                    return -1;
                }
            rows++;
        }
        p = next;
    }
    if (header_line == 0)
        return fpeg_csv_fail(&c, line ? line : 1, 1,
                             "no header: the first line that is not blank or "
                             "a # comment names the parameters, e.g. "
                             "'stroke[mm], load'");
    if (rows == 0)
        return fpeg_csv_fail(&c, header_line, 1,
                             "no cases: the header is not followed by any row");
    for (size_t k = 0; k < ncol; k++) {
        param[k] = cols[k].param;
        fpeg_csv_warn(&c, &cols[k]);
    }
    *ncols = (int)ncol;
    *nrows = rows;
    *values = vals;
    return 0;
}
