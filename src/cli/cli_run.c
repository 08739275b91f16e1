/* fpeg run: one case. */
#define _DEFAULT_SOURCE

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "fileio.h"

static void run_usage(FILE *f)
{
    fprintf(
        f,
        "Usage: fpeg run [--model linear|ideal|otto|realgas] [--set "
        "NAME=VALUE]...\n"
        "                [--steps-per-cycle N] [--json] [--si] [--trace "
        "FILE.csv]\n"
        "Simulate one free-piston engine generator case to its limit cycle.\n"
        "\n"
        "  -m, --model NAME         model (default otto)\n"
        "  -s, --set NAME=VALUE     set a parameter; VALUE may carry a unit\n"
        "                           (35mm, 1.2bar, 120kPa, 25degC, 5kg, '395 N "
        "s/m')\n"
        "  -n, --steps-per-cycle N  RK4 steps per cycle (default 256)\n"
        "      --rtol TOL           limit-cycle tolerance (default 1e-10)\n"
        "      --max-cycles N       give up after N cycles (default 1000)\n"
        "      --t-max TIME         give up after TIME simulated (default "
        "2000/f_n)\n"
        "      --no-accelerate      wait for the transient instead of "
        "Steffensen\n"
        "      --no-time-transform  integrate in physical time\n"
        "      --gamma-model nasa|constant  realgas: cp(T) of air, or constant "
        "gamma\n"
        "  -j, --json               print one JSON object (SI units, NaN as "
        "null;\n"
        "                           \"message\" says why when status is not "
        "ok)\n"
        "      --si                 print the table in SI units, all digits "
        "(default:\n"
        "                           mm, bar, kW, %%, 6 significant digits)\n"
        "  -t, --trace FILE.csv     write t,x,v,p_l,p_r of the whole run\n"
        "  -h, --help               display this help and exit\n"
        "\n"
        "Parameters (SI defaults; MODEL.md):\n");
    for (int i = 0; i < FPEG_PARAM_COUNT; i++) {
        const fpeg_param_info *p = fpeg_param_info_get((fpeg_param_id)i);
        char def[32], choices[96] = "";
        int n;
        const char *const *names = fpeg_param_choices((fpeg_param_id)i, &n);
        if (isnan(p->def))
            snprintf(def, sizeof def, "derived");
        else if (names)
            snprintf(def, sizeof def, "%s",
                     fpeg_param_choice_str((fpeg_param_id)i, p->def));
        else
            snprintf(def, sizeof def, "%g", p->def);
        for (int k = 0; k < n; k++) {
            size_t used = strlen(choices);
            snprintf(choices + used, sizeof choices - used, "%s%s",
                     k ? " | " : " (", names[k]);
        }
        if (n)
            strncat(choices, ")", sizeof choices - strlen(choices) - 1);
        const char *u = fpeg_dim_si_unit(p->dim);
        fprintf(f, "  %-18s %-10s %-6s %s%s\n", p->name, def,
                strcmp(u, "1") ? u : "", p->long_name, choices);
    }
    fprintf(f, "\nExit status: 0 when the case ran (whatever its status), 2 "
               "for invalid input.\n");
}

typedef struct {
    FILE *f;
} trace_ctx;

static int trace_row(void *user, const double row[5])
{
    trace_ctx *t = user;
    fprintf(t->f, "%.17g,%.17g,%.17g,%.17g,%.17g\n", row[0], row[1], row[2],
            row[3], row[4]);
    return 0;
}

static int parse_int(const char *s, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < -2147483647L || v > 2147483647L)
        return -1;
    *out = (int)v;
    return 0;
}

int fpeg_cli_run(int argc, char **argv)
{
    static const struct option opts[] = {
        {"model", required_argument, NULL, 'm'},
        {"set", required_argument, NULL, 's'},
        {"steps-per-cycle", required_argument, NULL, 'n'},
        {"json", no_argument, NULL, 'j'},
        {"trace", required_argument, NULL, 't'},
        {"help", no_argument, NULL, 'h'},
        {"rtol", required_argument, NULL, 1},
        {"max-cycles", required_argument, NULL, 2},
        {"t-max", required_argument, NULL, 3},
        {"no-accelerate", no_argument, NULL, 4},
        {"no-time-transform", no_argument, NULL, 5},
        {"gamma-model", required_argument, NULL, 6},
        {"no-split", no_argument, NULL, 7},
        {"paper-sign", no_argument, NULL, 8},
        {"si", no_argument, NULL, 9},
        {NULL, 0, NULL, 0}};
    fpeg_model model = FPEG_MODEL_OTTO;
    fpeg_params p;
    fpeg_integrator in;
    int json = 0, si = 0;
    const char *trace = NULL;
    char err[512];
    unsigned char given[FPEG_PARAM_COUNT] = {0};
    fpeg_params_default(&p);
    fpeg_integrator_default(&in);
    char optbuf[64]; /* the refused option, for messages */
    unsigned diag = 0; /* --no-split, --paper-sign: diagnostics (hidden) */
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, ":m:s:n:jt:h", opts, NULL)) != -1) {
        switch (c) {
        case 'm': {
            int m = fpeg_model_find(optarg);
            if (m < 0) {
                fprintf(stderr,
                        "fpeg: run: unknown model '%s' (models: linear, ideal, "
                        "otto, realgas)\n",
                        optarg);
                return FPEG_EXIT_USAGE;
            }
            model = (fpeg_model)m;
            break;
        }
        case 's':
            if (fpeg_cli_set(&p, optarg, given, err, sizeof err) != 0) {
                fprintf(stderr, "fpeg: run: %s\n", err);
                return FPEG_EXIT_USAGE;
            }
            break;
        case 'n':
            if (parse_int(optarg, &in.steps_per_cycle)) {
                fprintf(stderr,
                        "fpeg: run: --steps-per-cycle: not an integer: '%s'\n",
                        optarg);
                return FPEG_EXIT_USAGE;
            }
            break;
        case 'j':
            json = 1;
            break;
        case 't':
            trace = optarg;
            break;
        case 'h':
            run_usage(stdout);
            return FPEG_EXIT_OK;
        case 1:
        case 3: {
            double v;
            if (fpeg_unit_parse(optarg, c == 1 ? FPEG_DIM_NONE : FPEG_DIM_TIME,
                                &v, err, sizeof err)) {
                fprintf(stderr, "fpeg: run: --%s: %s\n",
                        c == 1 ? "rtol" : "t-max", err);
                return FPEG_EXIT_USAGE;
            }
            if (c == 1)
                in.rtol = v;
            else
                in.t_max = v;
            break;
        }
        case 2:
            if (parse_int(optarg, &in.max_cycles)) {
                fprintf(stderr,
                        "fpeg: run: --max-cycles: not an integer: '%s'\n",
                        optarg);
                return FPEG_EXIT_USAGE;
            }
            break;
        case 4:
            in.accelerate = 0;
            break;
        case 5:
            in.time_transform = 0;
            break;
        case 6:
            /* the same as --set gamma_model=... */
            if (!strcmp(optarg, "constant"))
                p.gamma_model = FPEG_GAMMA_MODEL_CONSTANT;
            else if (!strcmp(optarg, "nasa"))
                p.gamma_model = FPEG_GAMMA_MODEL_NASA;
            else {
                fprintf(
                    stderr,
                    "fpeg: run: --gamma-model: '%s' is not nasa or constant\n",
                    optarg);
                return FPEG_EXIT_USAGE;
            }
            break;
        case 7:
            diag |= FPEG_DIAG_NO_SPLIT;
            break;
        case 8:
            diag |= FPEG_DIAG_PAPER_SIGN;
            break;
        case 9:
            si = 1;
            break;
        case ':':
            fprintf(stderr, "fpeg: run: option '%s' requires an argument\n",
                    fpeg_cli_bad_option(argv, optbuf, sizeof optbuf));
            fprintf(stderr, "Try 'fpeg run --help' for more information.\n");
            return FPEG_EXIT_USAGE;
        default:
            fprintf(stderr, "fpeg: run: unrecognized option '%s'\n",
                    fpeg_cli_bad_option(argv, optbuf, sizeof optbuf));
            fprintf(stderr, "Try 'fpeg run --help' for more information.\n");
            return FPEG_EXIT_USAGE;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "fpeg: run: unexpected argument '%s'\n", argv[optind]);
        return FPEG_EXIT_USAGE;
    }
    if (fpeg_integrator_check(&in, err, sizeof err)) {
        fprintf(stderr, "fpeg: run: %s\n", err);
        return FPEG_EXIT_USAGE;
    }
    fpeg_params resolved = p;
    if (fpeg_params_check_given(&p, given, err, sizeof err) ||
        fpeg_model_check(model, &p, err, sizeof err) ||
        fpeg_params_resolve(&resolved, err, sizeof err)) {
        fprintf(stderr, "fpeg: run: %s\n", err);
        return FPEG_EXIT_USAGE;
    }

    fpeg_result r;
    if (trace) {
        /* A fresh temporary file beside the trace (never through a
         * symbolic link), renamed over it once written and synced. */
        fpeg_fileio_tmp tmp;
        if (fpeg_fileio_tmp_open(&tmp, trace, err, sizeof err) != 0) {
            fprintf(stderr, "fpeg: run: cannot write trace: %s\n", err);
            return FPEG_EXIT_FAIL;
        }
        int fd = dup(tmp.fd);
        trace_ctx t = {fd >= 0 ? fdopen(fd, "w") : NULL};
        if (!t.f) {
            fprintf(stderr, "fpeg: run: cannot write trace '%s': %s\n", tmp.tmp,
                    strerror(errno));
            if (fd >= 0)
                close(fd);
            fpeg_fileio_tmp_discard(&tmp);
            return FPEG_EXIT_FAIL;
        }
        fprintf(t.f, "# fpeg %s (%s)\n# model: %s\n# params:", fpeg_version(),
                fpeg_git_describe(), fpeg_model_str(model));
        for (int i = 0; i < FPEG_PARAM_COUNT; i++)
            fprintf(t.f, " %s=%.10g",
                    fpeg_param_info_get((fpeg_param_id)i)->name,
                    fpeg_param_value(&resolved, (fpeg_param_id)i));
        fprintf(t.f, "\n# steps_per_cycle: %d\nt,x,v,p_l,p_r\n",
                in.steps_per_cycle);
        fpeg_run_case_diag(model, &in, diag, &p, &r, trace_row, &t);
        fprintf(t.f, "# status: %s\n", fpeg_status_str(r.status));
        if (fclose(t.f) != 0) {
            fprintf(stderr, "fpeg: run: cannot write trace '%s': %s\n", tmp.tmp,
                    strerror(errno));
            fpeg_fileio_tmp_discard(&tmp);
            return FPEG_EXIT_FAIL;
        }
        if (fpeg_fileio_tmp_commit(&tmp, err, sizeof err) != 0) {
            fprintf(stderr, "fpeg: run: cannot write trace: %s\n", err);
            return FPEG_EXIT_FAIL;
        }
    } else {
        fpeg_run_case_diag(model, &in, diag, &p, &r, NULL, NULL);
    }
    char why[512];
    fpeg_cli_explain(why, sizeof why, model, &in, &resolved, &r);
    if (json) {
        fpeg_cli_json_result(stdout, model, &r, "", why[0] ? why : NULL);
        fputc('\n', stdout);
    } else {
        fpeg_cli_print_result(stdout, model, &r, si);
        if (why[0])
            printf("note: %s: %s\n", fpeg_status_str(r.status), why);
    }
    return FPEG_EXIT_OK;
}
