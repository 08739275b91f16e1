/* fpeg optimize: search an optimize spec's box for the best design
 * (include/fpeg/optimize.h) and write every evaluation to HDF5. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cli.h"
#include "fpeg/h5out.h"
#include "fpeg/optimize.h"
#include "fpeg/spec.h"
#include "fpeg/sweep.h"
#ifdef FPEG_HAVE_MPI
#include "mpi/opt_mpi.h"
#include "mpi/sweep_mpi.h"
#endif

static void optimize_usage(FILE *f)
{
    fprintf(
        f,
        "Usage: fpeg optimize SPEC [-o OUT.h5] [-T N] [--json] [--force]\n"
        "Search the box of an optimize spec (sweeps/optimize_*.yaml) for the "
        "design\n"
        "that maximises (or minimises) one output under bounds on others.\n"
        "\n"
        "  -o, --output OUT.h5  evaluations file (default: the spec's "
        "'output:', else\n"
        "                       the spec's name with _opt.h5, in the current "
        "directory)\n"
        "  -T, --threads N      OpenMP threads (default: all, or "
        "OMP_NUM_THREADS);\n"
        "                       the answer does not depend on it\n"
        "  -j, --json           print one JSON object (SI units, NaN as null)\n"
        "  -f, --force          overwrite an existing OUT.h5\n"
        "  -v, --verbose        also list every start and what NLopt returned\n"
        "  -h, --help           display this help and exit\n"
        "\n"
        "The best design is simulated again at 4x steps_per_cycle; a relative\n"
        "change above 1e-6 (or a status change) is reported as a warning.\n"
        "max_time (in the spec) and SIGINT/SIGTERM stop the search cleanly: "
        "the\n"
        "best design so far is reported and the file written.  max_time is\n"
        "checked after the first batch of evaluations, which always "
        "completes.\n"
        "\n"
        "Algorithms (optimize: algorithm:): auto (default: a Sobol sample of "
        "the\n"
        "box, then LN_COBYLA from its best points), or an NLopt "
        "derivative-free\n"
        "name: LN_COBYLA, LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, "
        "AUGLAG+LN_SBPLX,\n"
        "GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, G_MLSL_LDS+LN_COBYLA, ...\n"
        "\n"
        "Exit status: 0 when a feasible design was found, 1 when none was "
        "(the\n"
        "evaluations are still written) or on a failure, 2 for invalid input,\n"
        "130 or 143 when interrupted by SIGINT or SIGTERM (results still "
        "written).\n");
}

static const char *var_name(const fpeg_opt_result *r, int j)
{
    return fpeg_param_info_get((fpeg_param_id)r->opt.var_param[j])->name;
}

static const char *con_name(const fpeg_opt_result *r, int j)
{
    return fpeg_output_info_get((fpeg_output_id)r->opt.con_output[j])->name;
}

static void print_json(FILE *f, const fpeg_opt_result *r, const char *out,
                       double active_rtol)
{
    const fpeg_spec_opt *o = &r->opt;
    int j, first = 1;
    fprintf(f, "{\n  \"objective\": ");
    fpeg_cli_json_string(f, fpeg_opt_output_info(o->objective)->name);
    fprintf(f, ",\n  \"sense\": \"%s\",\n  \"algorithm\": ",
            o->sense > 0 ? "maximize" : "minimize");
    fpeg_cli_json_string(f, o->algorithm);
    fprintf(f, ",\n  \"plan\": ");
    fpeg_cli_json_string(f, r->plan);
    fprintf(f, ",\n  \"feasible\": %s", r->found ? "true" : "false");
    if (r->found) {
        fprintf(f, ",\n  \"best\": {");
        for (j = 0; j < o->nvars; j++) {
            fprintf(f, "%s\n    ", j ? "," : "");
            fpeg_cli_json_string(f, var_name(r, j));
            fputs(": ", f);
            fpeg_cli_json_number(f, r->best_x[j]);
        }
        fprintf(f, "\n  },\n  \"objective_value\": ");
        fpeg_cli_json_number(f, fpeg_opt_objective_value(o, &r->best));
        if (o->nfit) {
            /* each fitted output against its target */
            fprintf(f, ",\n  \"fit\": {");
            for (j = 0; j < o->nfit; j++) {
                double v = r->best.v[o->fit_output[j]], t = o->fit_target[j];
                fprintf(f, "%s\n    ", j ? "," : "");
                fpeg_cli_json_string(
                    f, fpeg_output_info_get((fpeg_output_id)o->fit_output[j])
                           ->name);
                fputs(": {\"target\": ", f);
                fpeg_cli_json_number(f, t);
                fputs(", \"weight\": ", f);
                fpeg_cli_json_number(f, o->fit_weight[j]);
                fputs(", \"value\": ", f);
                fpeg_cli_json_number(f, v);
                fputs(", \"rel_error\": ", f);
                fpeg_cli_json_number(f, (v - t) / t);
                fputs("}", f);
            }
            fputs("\n  }", f);
        }
        fprintf(f, ",\n  \"outputs\": ");
        fpeg_cli_json_result(f, r->model, &r->best, "  ", NULL);
        fprintf(f, ",\n  \"refined\": ");
        fpeg_cli_json_result(f, r->model, &r->refined, "  ", NULL);
        fprintf(f,
                ",\n  \"steps_per_cycle\": %d,\n  \"refined_steps_per_cycle\": "
                "%d,\n  \"refine_rel\": ",
                r->best_steps, r->refine_steps);
        fpeg_cli_json_number(f, r->refine_rel);
        fprintf(f, ",\n  \"active_constraints\": [");
        for (j = 0; j < o->ncons - o->nfit; j++)
            if (fpeg_opt_active(r, j, &r->best, active_rtol)) {
                fputs(first ? "" : ", ", f);
                fpeg_cli_json_string(f, con_name(r, j));
                first = 0;
            }
        fputs("]", f);
        fprintf(f, ",\n  \"start\": %d,\n  \"eval\": %zu",
                (int)r->evals.start[r->best_eval], r->best_eval);
    } else {
        fprintf(f, ",\n  \"best\": null,\n  \"outputs\": null,\n  \"refined\": "
                   "null,\n  \"active_constraints\": [],\n  \"failure\": ");
        fpeg_cli_json_string(f, r->failure);
    }
    fprintf(f,
            ",\n  \"evaluations\": %zu,\n  \"starts\": %d,\n  "
            "\"stop_reason\": \"%s\",\n  \"wall_s\": ",
            r->evals.n, r->nstarts, fpeg_opt_stop_str(r->stop));
    fpeg_cli_json_number(f, r->wall_s);
    fprintf(f, ",\n  \"output\": ");
    if (out)
        fpeg_cli_json_string(f, out);
    else
        fputs("null", f);
    fputs("\n}\n", f);
}

/* "  gap     1.00012 mm   >= 1 mm            active" */
static void print_constraints(FILE *f, const fpeg_opt_result *r,
                              double active_rtol)
{
    const fpeg_spec_opt *o = &r->opt;
    int j;
    for (j = 0; j < o->nfit; j++) {
        const fpeg_output_info *ci =
            fpeg_output_info_get((fpeg_output_id)o->fit_output[j]);
        char v[64], t[64];
        double val = r->best.v[o->fit_output[j]], tg = o->fit_target[j];
        fprintf(f, "%s  %-12s %-16s target %-16s %+.3g %% (weight %g)\n",
                j ? "" : "fit:\n", ci->name,
                fpeg_opt_format(v, sizeof v, ci->dim, val),
                fpeg_opt_format(t, sizeof t, ci->dim, tg),
                100.0 * (val - tg) / tg, o->fit_weight[j]);
    }
    if (o->ncons - o->nfit == 0)
        return;
    fprintf(f, "constraints:\n");
    for (j = 0; j < o->ncons - o->nfit; j++) {
        const fpeg_output_info *ci =
            fpeg_output_info_get((fpeg_output_id)o->con_output[j]);
        char v[64], lo[64], hi[64], bounds[160];
        int act = fpeg_opt_active(r, j, &r->best, active_rtol);
        fpeg_opt_format(v, sizeof v, ci->dim, r->best.v[o->con_output[j]]);
        fpeg_opt_format(lo, sizeof lo, ci->dim, o->con_min[j]);
        fpeg_opt_format(hi, sizeof hi, ci->dim, o->con_max[j]);
        if (!isnan(o->con_min[j]) && !isnan(o->con_max[j]))
            snprintf(bounds, sizeof bounds, "in [%s, %s]", lo, hi);
        else if (!isnan(o->con_min[j]))
            snprintf(bounds, sizeof bounds, ">= %s", lo);
        else
            snprintf(bounds, sizeof bounds, "<= %s", hi);
        fprintf(f, "  %-12s %-16s %-26s %s\n", ci->name, v, bounds,
                act == 1   ? "active (at min)"
                : act == 2 ? "active (at max)"
                : act == 3 ? "active"
                           : "inactive");
    }
}

static void print_starts(FILE *f, const fpeg_opt_result *r)
{
    const fpeg_spec_opt *o = &r->opt;
    const fpeg_output_info *oi = fpeg_opt_output_info(o->objective);
    int i;
    size_t sample = 0, k;
    for (k = 0; k < r->evals.n; k++)
        if (r->evals.start[k] < 0)
            sample++;
    if (sample)
        fprintf(f, "global sample: %zu evaluations\n", sample);
    fprintf(f, "starts:\n");
    for (i = 0; i < r->nstarts; i++) {
        const fpeg_opt_start_info *si = &r->starts[i];
        char b[64];
        fpeg_opt_format(b, sizeof b, oi->dim, si->best);
        fprintf(f, "  %3d  %-26s %6ld evals %2d run%s  %-18s  best %s\n",
                si->id, fpeg_opt_origin_str(si->origin), si->evals,
                si->segments, si->segments == 1 ? " " : "s",
                fpeg_opt_nlopt_str(si->nlopt_result), si->found ? b : "-");
    }
}

static void print_human(FILE *f, const fpeg_spec *s, const fpeg_opt_result *r,
                        double active_rtol, int verbose)
{
    const fpeg_spec_opt *o = &r->opt;
    const fpeg_output_info *oi = fpeg_opt_output_info(o->objective);
    char a[64], b[64];
    size_t sample = 0, k;
    int j;
    for (k = 0; k < r->evals.n; k++)
        if (r->evals.start[k] < 0)
            sample++;
    fprintf(f, "spec         %s (model %s)\n", fpeg_spec_path(s),
            fpeg_model_str(fpeg_spec_model(s)));
    fprintf(f, "plan         %s\n", r->plan);
    if (verbose)
        print_starts(f, r);
    if (r->found) {
        fprintf(f, "%-12s %s = %s (at %d steps/cycle; %s at %d)\n",
                o->sense > 0 ? "maximum" : "minimum", oi->name,
                fpeg_opt_format(a, sizeof a, oi->dim,
                                fpeg_opt_objective_value(o, &r->best)),
                r->best_steps,
                fpeg_opt_format(b, sizeof b, oi->dim,
                                fpeg_opt_objective_value(o, &r->refined)),
                r->refine_steps);
        fprintf(f, "best design:\n");
        for (j = 0; j < o->nvars; j++) {
            const fpeg_param_info *pi =
                fpeg_param_info_get((fpeg_param_id)o->var_param[j]);
            const char *si = fpeg_dim_si_unit(pi->dim);
            char lo[64], hi[64];
            fpeg_opt_format(a, sizeof a, pi->dim, r->best_x[j]);
            fpeg_opt_format(lo, sizeof lo, pi->dim, o->lo[j]);
            fpeg_opt_format(hi, sizeof hi, pi->dim, o->hi[j]);
            fprintf(f, "  %-12s %-16s (%.10g %s; range %s .. %s)\n", pi->name,
                    a, r->best_x[j], strcmp(si, "1") ? si : "", lo, hi);
        }
        print_constraints(f, r, active_rtol);
        fprintf(f, "outputs of the best design:\n");
        for (j = 0; j < FPEG_OUT_COUNT; j++) {
            const fpeg_output_info *info =
                fpeg_output_info_get((fpeg_output_id)j);
            if (!fpeg_output_defined(r->model, (fpeg_output_id)j))
                continue;
            fprintf(f, "  %-12s %-16s %s\n", info->name,
                    fpeg_opt_format(a, sizeof a, info->dim, r->best.v[j]),
                    info->long_name);
        }
        fprintf(f, "status       %s\n", fpeg_status_str(r->best.status));
    }
    fprintf(f, "evaluations  %zu", r->evals.n);
    if (sample)
        fprintf(f, " (%zu in the global sample, %zu in %d start%s)", sample,
                r->evals.n - sample, r->nstarts, r->nstarts == 1 ? "" : "s");
    else
        fprintf(f, " (%d start%s)", r->nstarts, r->nstarts == 1 ? "" : "s");
    fprintf(f, " in %.2f s\n", r->wall_s);
    fprintf(f, "stop         %s", fpeg_opt_stop_str(r->stop));
    if (r->stop == FPEG_OPT_STOP_INTERRUPTED ||
        r->stop == FPEG_OPT_STOP_MAX_TIME)
        fprintf(f, " (search cut short%s)",
                r->found ? ": the best design so far" : "");
    fputc('\n', f);
}

static int optimize_main(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, NULL, 'o'},
        {"threads", required_argument, NULL, 'T'},
        {"json", no_argument, NULL, 'j'},
        {"force", no_argument, NULL, 'f'},
        {"verbose", no_argument, NULL, 'v'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    const char *out_opt = NULL, *spec_path;
    int threads = 0, json = 0, force = 0, verbose = 0, c, i, rc, status;
    char err[2048], cmdline[4096] = "fpeg", start[40], end[40];
    char history[4200];
    fpeg_spec *s;
    fpeg_opt_options op;
    fpeg_opt_result *r = NULL;
    fpeg_h5_meta meta;
    fpeg_cli_signals sigs;
    char *out;
    FILE *probe;

    char optbuf[64]; /* the refused option, for messages */
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":o:T:jfvh", opts, NULL)) != -1) {
        switch (c) {
        case 'o':
            if (!optarg[0]) {
                fprintf(stderr, "fpeg: optimize: --output: empty file name\n");
                return FPEG_EXIT_USAGE;
            }
            out_opt = optarg;
            break;
        case 'T':
            if (fpeg_cli_parse_threads(optarg, &threads)) {
                fprintf(stderr,
                        "fpeg: optimize: --threads: '%s' is not a whole "
                        "number from 1 to 4096\n",
                        optarg);
                return FPEG_EXIT_USAGE;
            }
            break;
        case 'j':
            json = 1;
            break;
        case 'f':
            force = 1;
            break;
        case 'v':
            verbose = 1;
            break;
        case 'h':
            optimize_usage(stdout);
            return FPEG_EXIT_OK;
        case ':':
            fprintf(stderr,
                    "fpeg: optimize: option '%s' requires an argument\n",
                    fpeg_cli_bad_option(argv, optbuf, sizeof optbuf));
            fprintf(stderr,
                    "Try 'fpeg optimize --help' for more information.\n");
            return FPEG_EXIT_USAGE;
        default:
            fprintf(stderr, "fpeg: optimize: unrecognized option '%s'\n",
                    fpeg_cli_bad_option(argv, optbuf, sizeof optbuf));
            fprintf(stderr,
                    "Try 'fpeg optimize --help' for more information.\n");
            return FPEG_EXIT_USAGE;
        }
    }
    if (optind >= argc) {
        fprintf(stderr, "fpeg: optimize: missing SPEC (an optimize spec, e.g. "
                        "sweeps/optimize_prototype.yaml)\n");
        fprintf(stderr, "Try 'fpeg optimize --help' for more information.\n");
        return FPEG_EXIT_USAGE;
    }
    if (optind + 1 < argc) {
        fprintf(stderr, "fpeg: optimize: unexpected argument '%s'\n",
                argv[optind + 1]);
        return FPEG_EXIT_USAGE;
    }
    spec_path = argv[optind];
    s = fpeg_spec_load(spec_path, FPEG_SPEC_EXPECT_OPTIMIZE, err, sizeof err);
    if (!s) {
        fprintf(stderr, "%s\n", err);
        return FPEG_EXIT_USAGE;
    }
    fputs(fpeg_spec_warnings(s), stderr);
    if (fpeg_opt_check(s, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        fpeg_spec_destroy(s);
        return FPEG_EXIT_USAGE;
    }
#ifdef FPEG_HAVE_MPI
    if (fpeg_mpi_rank() > 0) {
        /* A worker: the sample's batches and the searches rank 0 hands out;
         * a SIGINT or SIGTERM (mpirun forwards it) stops its searches as it
         * stops rank 0's. */
        fpeg_opt_options_default(&op);
        op.threads = threads;
        op.interrupt = &fpeg_cli_signal;
        fpeg_cli_signals_catch(&sigs);
        rc = fpeg_mpi_opt_serve(s, &op);
        fpeg_cli_signals_restore(&sigs);
        fpeg_spec_destroy(s);
        return fpeg_cli_exit_status(rc);
    }
#endif
    out = fpeg_cli_output_path(out_opt, fpeg_spec_output(s), spec_path,
                               "_opt.h5");
    if (!out) {
        fprintf(stderr, "fpeg: optimize: out of memory\n");
        fpeg_spec_destroy(s);
        return FPEG_EXIT_FAIL;
    }
    char oerr[4200];
    if (fpeg_cli_check_output(out, oerr, sizeof oerr)) {
        fprintf(stderr, "fpeg: optimize: %s\n", oerr);
        free(out);
        fpeg_spec_destroy(s);
        return FPEG_EXIT_USAGE;
    }
    if (!force && fpeg_cli_file_exists(out)) {
        fprintf(stderr,
                "fpeg: optimize: '%s' exists; use --force to "
                "overwrite it\n",
                out);
        free(out);
        fpeg_spec_destroy(s);
        return FPEG_EXIT_USAGE;
    }
    /* Fail before the search, not after it, when OUT cannot be written. */
    snprintf(err, sizeof err, "%s.tmp", out);
    probe = fopen(err, "wb");
    if (!probe) {
        fprintf(stderr, "fpeg: optimize: cannot write '%s': %s\n", err,
                strerror(errno));
        free(out);
        fpeg_spec_destroy(s);
        return FPEG_EXIT_FAIL;
    }
    fclose(probe);
    remove(err);

    for (i = 0; i < argc; i++)
        fpeg_cli_append_shell_word(cmdline, sizeof cmdline, argv[i]);
    fpeg_sweep_utc_now(start, sizeof start);

    fpeg_opt_options_default(&op);
    op.threads = threads;
    op.interrupt = &fpeg_cli_signal; /* polled at every evaluation */
#ifdef FPEG_HAVE_MPI
    if (fpeg_mpi_size() > 1) {
        op.batch = fpeg_mpi_batch; /* the sample over every rank */
        op.searches = fpeg_mpi_searches; /* and the local searches */
        op.searches_user = s;
    }
#endif
    fpeg_cli_signals_catch(&sigs); /* a second signal kills */
    rc = fpeg_optimize(s, &op, &r, err, sizeof err);
#ifdef FPEG_HAVE_MPI
    if (fpeg_mpi_size() > 1)
        fpeg_mpi_opt_release();
#endif
    /* The handlers stay through the file's write: a signal then lets it
     * finish (no temporary file is left), a second one kills. */
    if (rc != FPEG_OK) {
        fpeg_cli_signals_restore(&sigs);
        fprintf(stderr, "%s\n", err);
        free(out);
        fpeg_spec_destroy(s);
        return fpeg_cli_exit_status(rc);
    }
    fpeg_sweep_utc_now(end, sizeof end);

    snprintf(history, sizeof history, "%s %s", start, cmdline);
    memset(&meta, 0, sizeof meta);
    meta.title = fpeg_spec_title(s);
    meta.history = history;
    meta.spec_text = fpeg_spec_text(s);
    meta.spec_sha256 = fpeg_spec_sha256(s);
    meta.spec_path = fpeg_spec_path(s);
    meta.integ = fpeg_spec_integrator(s);
    meta.threads = r->threads;
#ifdef FPEG_HAVE_MPI
    meta.ranks = fpeg_mpi_size();
#endif
    meta.start_time = start;
    meta.end_time = end;
    status = FPEG_EXIT_OK;
    if (fpeg_opt_write_h5(out, r, &meta, err, sizeof err)) {
        fprintf(stderr, "fpeg: optimize: %s\n", err);
        status = FPEG_EXIT_FAIL;
    }

    if (json)
        print_json(stdout, r, status == FPEG_EXIT_OK ? out : NULL,
                   op.active_rtol);
    else {
        print_human(stdout, s, r, op.active_rtol, verbose);
        if (status == FPEG_EXIT_OK)
            printf("wrote        %s\n", out);
    }
    fflush(stdout);

    if (r->found && r->refine_warn) {
        const fpeg_output_info *oi = fpeg_opt_output_info(r->refine_output);
        if (r->refined.status != r->best.status)
            fprintf(stderr,
                    "fpeg: optimize: warning: the best design's status "
                    "changes from %s to %s at %d steps/cycle; raise "
                    "integrator: steps_per_cycle\n",
                    fpeg_status_str(r->best.status),
                    fpeg_status_str(r->refined.status), r->refine_steps);
        else
            fprintf(stderr,
                    "fpeg: optimize: warning: the best design's %s moves "
                    "by %.3g (relative, above %g) from %d to %d "
                    "steps/cycle; the optimum may be an integration "
                    "artefact: raise integrator: steps_per_cycle\n",
                    oi->name, r->refine_rel, op.refine_rtol, r->best_steps,
                    r->refine_steps);
    }
    if (r->stop == FPEG_OPT_STOP_INTERRUPTED ||
        r->stop == FPEG_OPT_STOP_MAX_TIME)
        fprintf(stderr, "fpeg: optimize: %s after %zu evaluations%s\n",
                r->stop == FPEG_OPT_STOP_INTERRUPTED ? "interrupted"
                                                     : "max_time reached",
                r->evals.n,
                r->found ? "; the best design so far is reported" : "");
    if (!r->found && r->evals.n == 0) {
        fprintf(stderr, "fpeg: optimize: no design was evaluated\n");
        if (status == FPEG_EXIT_OK)
            status = FPEG_EXIT_FAIL;
    } else if (!r->found) {
        fprintf(stderr,
                "fpeg: optimize: no feasible design found in %zu evaluations: "
                "most common failure: %s%s%s%s\n",
                r->evals.n, r->failure,
                status == FPEG_EXIT_OK ? "; every evaluation is in '" : "",
                status == FPEG_EXIT_OK ? out : "",
                status == FPEG_EXIT_OK ? "'" : "");
        if (status == FPEG_EXIT_OK)
            status = FPEG_EXIT_FAIL;
    }
    if (r->stop == FPEG_OPT_STOP_INTERRUPTED && fpeg_cli_signal)
        status = fpeg_cli_signal_status(fpeg_cli_signal);
    fpeg_cli_signals_restore(&sigs);
    fpeg_opt_result_destroy(r);
    free(out);
    fpeg_spec_destroy(s);
    return status;
}

int fpeg_cli_optimize(int argc, char **argv)
{
    /* Under mpirun/srun rank 0 runs the search; the other ranks run the
     * global sample and the local searches with it (mpi/opt_mpi.h). */
    return fpeg_cli_with_mpi("optimize", optimize_main, argc, argv);
}
