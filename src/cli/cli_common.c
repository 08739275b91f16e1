/* Helpers shared by the subcommands: --set, JSON and table printing. */
#define _DEFAULT_SOURCE

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "fpeg/error.h"
#ifdef FPEG_HAVE_MPI
#include "mpi/sweep_mpi.h"
#endif

volatile sig_atomic_t fpeg_cli_signal = 0;

int fpeg_cli_with_mpi(const char *name, int (*fn)(int, char **), int argc,
                      char **argv)
{
#ifdef FPEG_HAVE_MPI
    if (fpeg_mpi_begin() != 0) {
        fprintf(stderr, "fpeg: %s: MPI_Init failed\n", name);
        return FPEG_EXIT_FAIL;
    }
    int rc = fn(argc, argv);
    fpeg_mpi_end();
    return rc;
#else
    (void)name;
    return fn(argc, argv);
#endif
}

static void fpeg_cli_on_signal(int sig)
{
    fpeg_cli_signal = sig;
}

void fpeg_cli_signals_catch(fpeg_cli_signals *s)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = fpeg_cli_on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART | SA_RESETHAND;
    fpeg_cli_signal = 0;
    sigaction(SIGINT, &sa, &s->old_int);
    sigaction(SIGTERM, &sa, &s->old_term);
}

void fpeg_cli_signals_restore(const fpeg_cli_signals *s)
{
    sigaction(SIGINT, &s->old_int, NULL);
    sigaction(SIGTERM, &s->old_term, NULL);
}

int fpeg_cli_signal_status(int sig)
{
    return sig == SIGTERM ? 143 : 130;
}

int fpeg_cli_exit_status(int rc)
{
    switch (rc) {
    case FPEG_OK:
        return FPEG_EXIT_OK;
    case FPEG_EINVAL:
    case FPEG_EBADFILE:
    case FPEG_EBUSY:
    case FPEG_ESTATE:
        return FPEG_EXIT_USAGE;
    default:
        return FPEG_EXIT_FAIL;
    }
}

int fpeg_cli_set(fpeg_params *p, const char *assignment,
                 unsigned char given[FPEG_PARAM_COUNT], char *err,
                 size_t errlen)
{
    const char *eq = strchr(assignment, '=');
    char name[64];
    if (!eq || eq == assignment) {
        snprintf(err, errlen, "--set expects NAME=VALUE (got '%s')",
                 assignment);
        return -1;
    }
    size_t n = (size_t)(eq - assignment);
    if (n >= sizeof name)
        n = sizeof name - 1;
    memcpy(name, assignment, n);
    name[n] = '\0';
    int id = fpeg_param_find(name);
    if (id < 0) {
        const char *s = fpeg_param_suggest(name);
        if (s)
            snprintf(err, errlen, "unknown parameter '%s' (did you mean '%s'?)",
                     name, s);
        else
            snprintf(err, errlen,
                     "unknown parameter '%s' (see 'fpeg run --help' for the "
                     "list)",
                     name);
        return -1;
    }
    char uerr[256];
    double v;
    if (fpeg_param_parse_value((fpeg_param_id)id, eq + 1, &v, uerr,
                               sizeof uerr) != 0) {
        snprintf(err, errlen, "%s: %s", name, uerr);
        return -1;
    }
    const fpeg_param_info *info = fpeg_param_info_get((fpeg_param_id)id);
    if (fpeg_unit_plausible(eq + 1, info->dim, info->name, uerr, sizeof uerr))
        fprintf(stderr, "fpeg: warning: --set %s: %s\n", assignment, uerr);
    *fpeg_param_ref(p, (fpeg_param_id)id) = v;
    if (given)
        given[id] = 1;
    return 0;
}

void fpeg_cli_json_number(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
    else
        fputs("null", f);
}

/* Prints s as a JSON string. */
void fpeg_cli_json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c == '\n')
            fputs("\\n", f);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

void fpeg_cli_json_result(FILE *f, fpeg_model m, const fpeg_result *r,
                          const char *indent, const char *message)
{
    fprintf(f, "{\n%s  \"model\": \"%s\",\n%s  \"status\": \"%s\"", indent,
            fpeg_model_str(m), indent, fpeg_status_str(r->status));
    for (int i = 0; i < FPEG_OUT_COUNT; i++) {
        if (!fpeg_output_defined(m, (fpeg_output_id)i))
            continue;
        fprintf(f, ",\n%s  \"%s\": ", indent,
                fpeg_output_info_get((fpeg_output_id)i)->name);
        fpeg_cli_json_number(f, r->v[i]);
    }
    if (message) {
        fprintf(f, ",\n%s  \"message\": ", indent);
        fpeg_cli_json_string(f, message);
    }
    fprintf(f, "\n%s}", indent);
}

/* The table's unit for an output: the display unit of params.h, and those
 * of optimize and fpeg-plot beyond it (kW from 1 kW, % for efficiency). */
static const char *table_unit(const fpeg_output_info *o, double si,
                              double *scale, double *offset)
{
    const char *u = fpeg_display_unit(o->dim, o->name, scale, offset);
    if (u)
        return u;
    if (o->dim == FPEG_DIM_POWER && fabs(si) >= 1e3) {
        *scale = 1e-3;
        return "kW";
    }
    if (o->dim == FPEG_DIM_NONE && (strcmp(o->name, "efficiency") == 0 ||
                                    strcmp(o->name, "eta_indicated") == 0)) {
        *scale = 100.0;
        return "%";
    }
    return o->dim == FPEG_DIM_NONE ? "" : fpeg_dim_si_unit(o->dim);
}

void fpeg_cli_print_result(FILE *f, fpeg_model m, const fpeg_result *r, int si)
{
    fprintf(f, "%-14s %s\n", "model", fpeg_model_str(m));
    fprintf(f, "%-14s %s\n", "status", fpeg_status_str(r->status));
    for (int i = 0; i < FPEG_OUT_COUNT; i++) {
        if (!fpeg_output_defined(m, (fpeg_output_id)i))
            continue;
        const fpeg_output_info *o = fpeg_output_info_get((fpeg_output_id)i);
        double v = r->v[i], sc = 1.0, off = 0.0;
        const char *unit;
        char num[40];
        if (si) {
            unit = fpeg_dim_si_unit(o->dim);
            if (!strcmp(unit, "1"))
                unit = "";
            snprintf(num, sizeof num, "%.17g", v);
        } else {
            unit = table_unit(o, v, &sc, &off);
            /* counts are whole numbers, not six digits */
            snprintf(num, sizeof num, i == FPEG_OUT_cycles ? "%.0f" : "%.6g",
                     v * sc + off);
        }
        if (isnan(v))
            snprintf(num, sizeof num, "nan");
        fprintf(f, "%-14s %-*s %-6s %s\n", o->name, si ? 24 : 12, num, unit,
                o->long_name);
    }
}

int fpeg_cli_parse_threads(const char *s, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < 1 || v > 4096)
        return -1;
    *out = (int)v;
    return 0;
}

int fpeg_cli_file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int fpeg_cli_check_output(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "output '%s' exists and is not a regular file",
                 path);
        return -1;
    }
    return 0;
}

/* Appends word to buf, single-quoted for the shell when it needs it. */
void fpeg_cli_append_shell_word(char *buf, size_t len, const char *word)
{
    size_t at = strlen(buf);
    int plain = word[0] != '\0';
    for (const char *p = word; *p; p++)
        if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                    "0123456789_-./=+,:@%",
                    *p))
            plain = 0;
    if (at && at + 1 < len)
        buf[at++] = ' ';
    if (plain) {
        snprintf(buf + at, len - at, "%s", word);
        return;
    }
    if (at + 1 < len)
        buf[at++] = '\'';
    for (const char *p = word; *p && at + 5 < len; p++) {
        if (*p == '\'') {
            memcpy(buf + at, "'\\''", 4);
            at += 4;
        } else
            buf[at++] = *p;
    }
    if (at + 1 < len)
        buf[at++] = '\'';
    buf[at < len ? at : len - 1] = '\0';
}

char *fpeg_cli_output_path(const char *opt, const char *spec_output,
                           const char *spec_path, const char *suffix)
{
    if (opt)
        return strdup(opt);
    if (spec_output && spec_output[0])
        return strdup(spec_output);
    const char *base = strrchr(spec_path, '/');
    base = base ? base + 1 : spec_path;
    size_t n = strlen(base), ns = strlen(suffix);
    const char *dot = strrchr(base, '.');
    if (dot && dot != base)
        n = (size_t)(dot - base);
    char *out = malloc(n + ns + 1);
    if (out) {
        memcpy(out, base, n);
        memcpy(out + n, suffix, ns + 1);
    }
    return out;
}

const char *fpeg_cli_bad_option(char **argv, char *buf, size_t len)
{
    /* A long option is the last word getopt took; a short one may sit
     * inside a cluster ("-Zq") that optind has not moved past yet, so the
     * word before optind can be an earlier argument: name it by optopt. */
    const char *w = optind > 0 ? argv[optind - 1] : NULL;
    if (w && w[0] == '-' && w[1] == '-' && w[2]) {
        size_t n = strcspn(w, "=");
        snprintf(buf, len, "%.*s", (int)n, w);
    } else if (optopt > 0 && optopt < 256) {
        snprintf(buf, len, "-%c", optopt);
    } else {
        snprintf(buf, len, "%s", w ? w : "?");
    }
    return buf;
}
